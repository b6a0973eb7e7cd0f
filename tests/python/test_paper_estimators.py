"""The paper study's estimators (granshear.paper.estimators) on synthetic data of known
parameters, with the real studies' structure: realization r is one packing whose offset shifts
every rate and stress made from it (points correlated, resampled jointly), runs scatter about
it, constant-force runs above a realization's own yield stress flow and are censored as the
studies censor them. Each estimator must recover its parameters, and over many data sets (fixed
seeds) its stated one-sigma intervals must cover the truth about 68% of the time: Σ_y∞ and η
60-76% of 200 sets; the bootstrapped Σ_yv and α, Σ_yf and β 58.3-74% of 300 sets of 12 draws
each (the former 60-76% of 60 draws, mapped to fewer draws' noisier errors: see LOW). Then the
smaller estimators one by one with exact answers: force_yield and the stop criterion's verdicts,
steady groups, the second-half rate, the rate jump and u_c's slope, the overshoot and its noise.
(Moved here from validation/paper/test_analysis.py.)"""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from granshear.paper import estimators as E

SETS = 200
# Bootstrap coverage: BOOT_SETS synthetic sets of DRAWS bootstrap draws each (the report uses
# estimators.BOOT draws). A coverage's own error is binomial over the sets: sqrt(.68 * .32 / n)
# = 0.033 for the former 200 sets, 0.027 for 300. DRAWS only adds noise to each set's stated
# error (relative 1/sqrt(2 (DRAWS - 1)): 21% at 12 draws), which turns |est - truth| / se from
# normal to about Student's t with DRAWS - 1 degrees of freedom and lowers the coverage a
# little: 68.3% with exact errors is 67.9% at the former 60 draws, 66.1% at 12. [LOW, HIGH] is
# the former band, 60-76% at 60 draws, mapped through that t from 59 to 11 degrees of freedom
# (58.5-74.0%) and rounded outwards to whole counts of 300 (175-222 sets). Against the former
# 200 sets x 60 draws (12200 fits per test), 300 x 12 (3900 fits) is 3x faster, and whatever an
# estimator's coverage at 60 draws it passes with a higher probability when inside the band (at
# 68%: 0.997, was 0.988; at 64%, about what these bootstraps of 8 realizations give: 0.934, was
# 0.894) and a lower one outside (53%, errors 20% too small: 0.013, was 0.028; 80%: 0.064, was
# 0.094).
BOOT_SETS = 300
DRAWS = 12  # E.bootstrap needs more than 10 of them to fit (0 of 1600 trial fits failed)
LOW, HIGH = 0.583, 0.74
RATES = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4]
TRUE_FLOW = (2.5e-4, 0.044, 0.7)  # Σ_yv, A_v, α: Σ(1e-2) ≈ 2e-3, as N0 = 256 measures
TRUE_FORCE = (4.5e-4, 2.0e-4, 0.25)  # Σ_yf, A_f, β
STRESSES = [2e-4, 2.5e-4, 3e-4, 3.5e-4, 4e-4, 5e-4]


def flow_set(rng, realizations=8, packing=1.5e-5, run=2e-5):
    """{realization: {rate: Σ}}: a packing offset shared by all rates plus run noise."""
    g = {}
    for r in range(realizations):
        d = rng.normal(0, packing)
        g[r] = {q: E.flow_model(q, *TRUE_FLOW) + d + rng.normal(0, run) for q in RATES}
    return g


def force_set(rng, realizations=8, spread=0.3):
    """{realization: {stress: γ_s}} of stopped runs and the ceiling: ln γ_s scatters by
    `spread` about the model (a packing part shared by the realization's stresses and a run
    part); a run whose stress is at or above the model's Σ_yf flows (censored: no γ_s)."""
    g, flowed = {}, set()
    for r in range(realizations):
        d = rng.normal(0, spread / math.sqrt(2))
        for q in STRESSES:
            if q >= TRUE_FORCE[0]:
                flowed.add(q)
                continue
            ln = E.log_stop_strain(q, *TRUE_FORCE) + d + rng.normal(0, spread / math.sqrt(2))
            g.setdefault(r, {})[q] = math.exp(ln)
    return g, min(flowed) if flowed else 1.0


def coverage(fitter, make, truth, seed):
    """(fraction of the sets whose stated one-sigma interval covers each parameter's truth,
    sets whose bootstrap gave errors) over BOOT_SETS synthetic sets."""
    rng = np.random.default_rng(seed)
    hits, tried = np.zeros(len(truth)), 0
    for _ in range(BOOT_SETS):
        est, se = E.bootstrap(fitter, make(rng), rng, DRAWS)
        if est is None or not np.all(np.isfinite(se)):
            continue
        tried += 1
        hits += np.abs(est - np.array(truth)) <= se
    return hits / tried, tried


# ---- the flow curve ----
def test_flow_fit_recovers_the_parameters():
    rng = np.random.default_rng(1)
    est, se = E.bootstrap(E.fit_flow, flow_set(rng, 32, 3e-6, 4e-6), rng, 100)
    for k, truth in enumerate(TRUE_FLOW):
        assert abs(est[k] - truth) < 4 * se[k], (k, est[k], se[k], truth)


def test_fewer_than_four_rates_fit_nothing():
    g = {r: {q: 1e-3 for q in RATES[:3]} for r in range(4)}
    assert E.fit_flow(g) is None
    assert E.bootstrap(E.fit_flow, g, np.random.default_rng(0)) == (None, None)


def test_one_realization_fits_with_five_percent_weights():
    # One run per rate has no error of its own: 5% of its mean weights it, and the exact
    # curve is found.
    g = {0: {q: E.flow_model(q, *TRUE_FLOW) for q in RATES}}
    p = E.fit_flow(g)
    assert p is not None and np.allclose(p, TRUE_FLOW, rtol=1e-4)


def test_the_stated_errors_of_sigma_yv_and_alpha_cover_the_truth():
    frac, n = coverage(E.fit_flow, flow_set, TRUE_FLOW, 2)
    assert n >= 0.9 * BOOT_SETS
    for k, name in ((0, "Σ_yv"), (2, "α")):
        assert LOW <= frac[k] <= HIGH, f"{name} covered {frac[k]:.3f} of {n}"


def test_a_rate_mostly_unsteady_stays_out():
    pts = [(0, 1e-2, 1.0, False), (1, 1e-2, 1.1, True), (2, 1e-2, 1.2, False)]
    pts += [(r, 1e-3, 0.5, True) for r in range(3)] + [(0, 1e-4, 0.4, False), (1, 1e-4, 0.4, True)]
    g, out = E.steady_groups(pts)
    assert out == [1e-2]  # 1 of 3 steady; 1e-4 has half steady: kept
    assert g == {0: {1e-3: 0.5, 1e-4: 0.4}, 1: {1e-3: 0.5, 1e-4: 0.4}, 2: {1e-3: 0.5}}


def test_rates_left_out_are_listed_fastest_first():
    pts = [(0, q, 1.0, False) for q in (1e-3, 1e-2, 3e-3)] + [(0, 1e-4, 1.0, True)]
    g, out = E.steady_groups(pts)
    assert out == [1e-2, 3e-3, 1e-3] and g == {0: {1e-4: 1.0}}


@settings(max_examples=30, deadline=None, database=None)
@given(st.permutations(list(range(12))))
def test_steady_groups_do_not_depend_on_the_order_of_the_points(order):
    rng = np.random.default_rng(3)
    pts = [(r, q, float(rng.normal()), bool(rng.integers(2))) for r in range(3) for q in RATES[:4]]
    assert E.steady_groups([pts[k] for k in order]) == E.steady_groups(pts)


# ---- constant force: the γ_s fit, the half-flowing stress, force_yield ----
def test_stop_strain_fit_recovers_the_parameters():
    rng = np.random.default_rng(3)
    g, ceiling = force_set(rng, 64, 0.1)
    est, se = E.bootstrap(lambda x: E.fit_force(x, ceiling), g, rng, 100)
    for k, truth in enumerate(TRUE_FORCE):
        assert abs(est[k] - truth) < 4 * se[k], (k, est[k], se[k], truth)


def test_the_stated_errors_of_sigma_yf_and_beta_cover_the_truth():
    def make(rng):
        g, ceiling = force_set(rng)
        make.ceiling = ceiling
        return g

    frac, n = coverage(lambda g: E.fit_force(g, make.ceiling), make, TRUE_FORCE, 4)
    assert n >= 0.9 * BOOT_SETS
    for k, name in ((0, "Σ_yf"), (2, "β")):
        assert LOW <= frac[k] <= HIGH, f"{name} covered {frac[k]:.3f} of {n}"


def test_the_stop_strain_model_and_its_inverse_agree():
    gs = np.exp(E.log_stop_strain(np.array(STRESSES[:4]), *TRUE_FORCE))
    assert np.allclose(E.force_model(gs, *TRUE_FORCE), STRESSES[:4], rtol=1e-12)


def test_fewer_than_three_stopped_stresses_fit_nothing():
    assert E.fit_force({0: {1e-4: 0.1, 2e-4: 0.2}}, 1.0) is None


def test_half_flowing_interpolates_where_half_the_decided_runs_flow():
    g = {0: {1.0: "stopped", 2.0: "flowing", 3.0: "flowing"},
         1: {1.0: "stopped", 2.0: "stopped", 3.0: "flowing"},
         2: {1.0: "undecided", 2.0: "flowing", 3.0: "flowing"}}  # fmt: skip
    # fractions 0, 2/3, 1: half at 1 + (0.5 - 0) / (2/3) = 1.75
    s, spacing = E.half_flowing(g)
    assert s == pytest.approx(1.75) and spacing == 1.0
    assert E.half_flowing({0: {1.0: "flowing", 2.0: "flowing"}}) is None
    # A stress where every run is undecided lies inside the interval, not across it.
    g = {r: {1.0: "stopped", 2.0: "undecided", 3.0: "flowing"} for r in range(4)}
    assert E.half_flowing(g) == (2.0, 2.0)


def verdicts_at(yield_stress, stresses, realizations):
    """The stop criterion's classification of exact runs: below a realization's own yield
    stress a run stops, at or above it flows."""
    return {
        r: {q: "stopped" if q < yield_stress[r] else "flowing" for q in stresses}
        for r in range(realizations)
    }


def test_force_yield_falls_back_to_the_half_flowing_stress_and_says_so():
    # Every realization yields between 3e-4 and 4e-4: half flowing half way, with the grid's
    # error spacing/√12 (the bootstrap's is 0: every resampling crosses at the same place).
    stresses = [2e-4, 3e-4, 4e-4, 5e-4]
    verdicts = verdicts_at([3.5e-4] * 4, stresses, 4)
    stopped = {r: {2e-4: 0.01, 3e-4: 0.05} for r in range(4)}  # two stresses: no γ_s fit
    f = E.force_yield(stopped, verdicts, 4e-4, np.random.default_rng(0), draws=20)
    assert f["sigma_yf_from"] == "half flowing"
    assert f["sigma_yf"] == pytest.approx(3.5e-4) and f["sigma_half"] == f["sigma_yf"]
    assert f["sigma_half_boot_se"] < 1e-15
    assert f["sigma_yf_se"] == pytest.approx(1e-4 / math.sqrt(12))
    assert math.isnan(f["fit_sigma_yf"]) and math.isnan(f["beta"])


def test_force_yield_takes_a_resolved_fit():
    rng = np.random.default_rng(11)
    stopped, ceiling = force_set(rng, 32, 0.05)
    verdicts = {
        r: {q: ("stopped" if q in stopped[r] else "flowing") for q in STRESSES} for r in stopped
    }
    f = E.force_yield(stopped, verdicts, ceiling, rng, draws=40)
    assert f["sigma_yf_from"] == "fit"
    assert f["sigma_yf"] == f["fit_sigma_yf"]
    assert abs(f["sigma_yf"] - TRUE_FORCE[0]) < 4 * f["sigma_yf_se"]
    assert f["sigma_half"] == pytest.approx(4.5e-4)  # half way from 4e-4 (all stop) to 5e-4


def test_force_yield_refuses_a_fit_pinned_to_its_ceiling():
    # γ_s grows without bound toward the ceiling: the fit's Σ_yf sits on it, not resolved.
    stresses = [1e-4, 2e-4, 3e-4]
    stopped = {r: {q: 0.01 * (1 + r * 0.01) for q in stresses} for r in range(6)}
    verdicts = {r: {**{q: "stopped" for q in stresses}, 4e-4: "flowing"} for r in range(6)}
    f = E.force_yield(stopped, verdicts, 4e-4, np.random.default_rng(2), draws=20)
    assert f["sigma_yf_from"] == "half flowing"
    assert f["sigma_yf"] == pytest.approx(3.5e-4)


def test_force_yield_is_none_when_nothing_can_be_said():
    verdicts = {r: {1e-4: "flowing", 2e-4: "flowing"} for r in range(3)}
    assert E.force_yield({}, verdicts, 1e-4, np.random.default_rng(0), draws=5) is None


@settings(max_examples=20, deadline=None, database=None)
@given(st.floats(0.1, 10.0), st.permutations(list(range(6))))
def test_half_flowing_scales_with_the_stresses_and_ignores_the_realizations_order(scale, order):
    stresses = [1e-4, 2e-4, 3e-4, 4e-4]
    yields = [1.5e-4, 2.5e-4, 2.5e-4, 3.5e-4, 2.5e-4, 1.5e-4]
    v = verdicts_at(yields, stresses, 6)
    s, spacing = E.half_flowing(v)
    shuffled = {k: v[order[k]] for k in range(6)}
    assert E.half_flowing(shuffled) == (s, spacing)
    scaled = {r: {q * scale: x for q, x in g.items()} for r, g in v.items()}
    s2, spacing2 = E.half_flowing(scaled)
    assert s2 == pytest.approx(s * scale, rel=1e-12)
    assert spacing2 == pytest.approx(spacing * scale, rel=1e-12)


# ---- the rate jump and u_c's slope ----
def test_the_rate_jump_is_where_the_flow_curve_reaches_the_yield_stress():
    # Exact flow curves and verdicts that cross at Σ_yf = 1e-3 (half way, 0.9e-3 → 1.1e-3).
    flow = {q: E.flow_model(q, *TRUE_FLOW) for q in RATES}
    verdicts = {0.9e-3: "stopped", 1.1e-3: "flowing"}
    joint = {r: (dict(flow), {}, dict(verdicts)) for r in range(4)}
    (uc,) = E.rate_jump(joint, "half", 1.0)
    want = ((1e-3 - TRUE_FLOW[0]) / TRUE_FLOW[1]) ** (1 / TRUE_FLOW[2])
    assert uc / want == pytest.approx(1.0, abs=1e-4)
    below = {r: (dict(flow), {}, {1e-4: "stopped", 2e-4: "flowing"}) for r in range(4)}
    assert E.rate_jump(below, "half", 1.0) is None  # Σ_yf below Σ_yv: no jump
    assert E.rate_jump({0: ({1e-3: 1.0}, {}, verdicts)}, "half", 1.0) is None  # no flow fit


def test_the_rate_jump_from_the_stop_strain_fit():
    rng = np.random.default_rng(5)
    stopped, ceiling = force_set(rng, 16, 0.01)
    flow = {q: E.flow_model(q, *TRUE_FLOW) for q in RATES}
    joint = {r: (dict(flow), stopped[r], {}) for r in stopped}
    (uc,) = E.rate_jump(joint, "fit", ceiling)
    assert uc == pytest.approx(E.jump_rate(E.fit_force(stopped, ceiling)[0], TRUE_FLOW))
    assert E.jump_rate(None, TRUE_FLOW) is None and E.jump_rate(1e-4, TRUE_FLOW) is None


def test_uc_slope_recovers_a_power_law_and_weights_by_the_errors_of_ln_uc():
    ns = np.array([32, 64, 128, 256, 512, 1024])
    ucs = 0.2 * ns**-1.2
    slope, se = E.uc_slope(ns, ucs, 0.1 * ucs)
    assert slope == pytest.approx(-1.2, abs=1e-12)
    # Unscaled covariance: the slope's error from the stated errors alone (0.1 in ln u_c).
    x = np.log(ns)
    assert se == pytest.approx(0.1 / math.sqrt(np.sum((x - x.mean()) ** 2)), rel=1e-9)
    # A point ten times as uncertain pulls the slope less than a well-measured one would.
    off = ucs.copy()
    off[-1] *= 2
    loose = E.uc_slope(ns, off, np.r_[0.1 * ucs[:-1], 1.0 * off[-1]])[0]
    tight = E.uc_slope(ns, off, 0.1 * off)[0]
    assert -1.2 > loose > tight - 1e-12 or abs(loose + 1.2) < abs(tight + 1.2)


def test_uc_slope_is_not_stated_without_errors_or_with_one_size():
    assert E.uc_slope([32], [1e-3], [1e-4]) is None
    assert E.uc_slope([32, 64], [1e-3, 5e-4], [1e-4, math.nan]) is None
    assert E.uc_slope([32, 64], [1e-3, 5e-4], [1e-4, None]) is None
    assert E.uc_slope([32, 64], [1e-3, 5e-4], [0.0, 1e-4]) is None
    slope, se = E.uc_slope([32, 64], [1e-3, 5e-4], [1e-4, 5e-5])
    assert slope == pytest.approx(-1.0) and se > 0


@settings(max_examples=25, deadline=None, database=None)
@given(st.floats(1e-3, 1e3), st.permutations(list(range(5))))
def test_uc_slope_ignores_the_unit_of_rate_and_the_order_of_the_sizes(scale, order):
    ns = np.array([32, 128, 512, 2048, 4096], float)
    rng = np.random.default_rng(7)
    ucs = 0.1 * ns**-1.0 * np.exp(rng.normal(0, 0.1, 5))
    ses = ucs * rng.uniform(0.05, 0.5, 5)
    slope, se = E.uc_slope(ns, ucs, ses)
    o = list(order)
    s2, e2 = E.uc_slope(ns[o], ucs[o] * scale, ses[o] * scale)
    assert s2 == pytest.approx(slope, rel=1e-9, abs=1e-12) and e2 == pytest.approx(se, rel=1e-9)


# ---- the second-half rate ----
def test_the_second_half_rate_of_a_steady_flow_and_of_one_come_to_rest():
    t = np.geomspace(5.0, 1e5, 60)
    assert E.second_half_rate(t, 3e-5 * t) == pytest.approx(3e-5, abs=1e-15)
    stopped = np.minimum(3e-5 * t, 3e-5 * 2e4)  # at rest from t = 2e4 on
    assert abs(E.second_half_rate(t, stopped)) < 1e-18
    assert E.second_half_rate([1.0], [0.0]) is None
    assert E.second_half_rate([], []) is None
    assert E.second_half_rate([1.0, 2.0, 3.0], [0.0, 1.0, 2.0]) is None  # 2 samples in the half


def test_the_second_half_rate_takes_only_the_second_half():
    t = np.linspace(0.0, 100.0, 101)
    g = np.where(t < 50, 0.0, 2.0 * (t - 50))  # at rest, then flowing from t_end/2 on
    assert E.second_half_rate(t, g) == pytest.approx(2.0, rel=1e-12)


@settings(max_examples=30, deadline=None, database=None)
@given(st.floats(1e-6, 1e-1), st.floats(0.01, 1e3), st.floats(-10.0, 10.0))
def test_the_second_half_rate_scales_with_strain_and_time(rate, time_scale, offset):
    t = np.geomspace(1.0, 1e4, 60)
    base = E.second_half_rate(t, rate * t)
    assert base == pytest.approx(rate, rel=1e-9)
    # Strain offset: no change; time in other units: the rate in those units.
    assert E.second_half_rate(t, rate * t + offset) == pytest.approx(rate, rel=1e-6, abs=1e-12)
    assert E.second_half_rate(t * time_scale, rate * t) == pytest.approx(
        rate / time_scale, rel=1e-9
    )


# ---- the size fits ----
NS = np.array([32, 64, 128, 256, 512, 1024, 2048, 4096], float)


def sizes(rng, sinf, b, eta, rel=0.03):
    ys = E.size_model(NS, sinf, b, eta)
    es = rel * ys
    return NS, ys + rng.normal(0, es), es


def test_the_stated_errors_of_the_asymptote_and_eta_cover_the_truth():
    rng = np.random.default_rng(5)
    truth = np.array([1.7e-4, 3e-3, 0.75])
    hits, n = np.zeros(3), 0
    for _ in range(SETS):
        p, se = E.fit_size(*sizes(rng, *truth))
        if p is None:
            continue
        n += 1
        hits += np.abs(p - truth) <= se
    assert n >= 0.9 * SETS
    for k, name in ((0, "Σ_y∞"), (2, "η")):
        assert 0.60 <= hits[k] / n <= 0.76, f"{name} covered {hits[k] / n:.2f} of {n}"


def test_aic_prefers_one_asymptote_when_there_is_one_and_two_when_there_are_two():
    # With one asymptote, Δχ² of the shared constraint is χ²(1): above AIC's 2 in 16% of the
    # sets. So over 50 sets the shared model is preferred in most, not all.
    rng = np.random.default_rng(6)
    shared = apart = 0
    for _ in range(50):
        one = E.compare_asymptotes(
            sizes(rng, 1.7e-4, 3e-3, 0.75, 0.01), sizes(rng, 1.7e-4, 1e-3, 1.1, 0.01)
        )
        shared += one["prefers"] == "shared"
        two = E.compare_asymptotes(
            sizes(rng, 3.0e-4, 3e-3, 0.75, 0.01), sizes(rng, 1.5e-4, 1e-3, 1.1, 0.01)
        )
        apart += two["prefers"] == "apart"
    assert shared >= 35 and apart >= 48


def test_exact_sizes_fit_exactly_and_chi2_is_zero():
    truth = (1.7e-4, 3e-3, 0.75)
    ys = E.size_model(NS, *truth)
    p, se = E.fit_size(NS, ys, 0.01 * ys)
    assert np.allclose(p, truth, rtol=1e-5)
    assert E.chi2(E.size_model, truth, NS, ys, 0.01 * ys) == 0.0
    c = E.compare_asymptotes((NS, ys, 0.01 * ys), (NS, E.size_model(NS, 1.7e-4, 1e-3, 1.1), ys))
    assert c["shared"]["p"][0] == pytest.approx(1.7e-4, rel=1e-3)
    assert c["shared"]["chi2"] < 1e-6 and c["prefers"] == "shared"


def test_three_sizes_fit_nothing():
    assert E.fit_size([32, 64, 128], [1e-3, 8e-4, 6e-4], [1e-5] * 3) == (None, None)
    three = (NS[:3], E.size_model(NS[:3], 1.7e-4, 3e-3, 0.75), np.full(3, 1e-5))
    assert E.compare_asymptotes(three, three) is None


@settings(max_examples=10, deadline=None, database=None)
@given(st.floats(0.5, 2.0))
def test_the_asymptote_scales_with_the_stresses(scale):
    rng = np.random.default_rng(8)
    ns, ys, es = sizes(rng, 1.7e-4, 3e-3, 0.75)
    p, se = E.fit_size(ns, ys, es)
    q, qe = E.fit_size(ns, ys * scale, es * scale)
    assert q[0] == pytest.approx(p[0] * scale, rel=1e-4)
    assert q[2] == pytest.approx(p[2], rel=1e-4)


# ---- the overshoot ----
GRID = np.linspace(0.0, 1.0, 201)


def curves(rng, delta, n, noise=0.15):
    """Σ rising to a peak (1 + delta) Σ_p at strain 0.1 and relaxing to Σ_p = 1e-3, each
    realization with noise of `noise` Σ_p per point."""
    g = GRID
    base = 1e-3 * (1 - np.exp(-g / 0.02)) * (1 + delta * np.exp(-(((g - 0.1) / 0.05) ** 2)))
    return base + rng.normal(0, noise * 1e-3, (n, len(g)))


def test_measures_a_known_overshoot_and_the_bias_of_noise():
    rng = np.random.default_rng(7)
    # The estimator on the noiseless curve (its running mean lowers the peak a little) is the
    # reference; noise biases the maximum upwards. At the studies' 64 realizations and the
    # noise of one run at N0 = 256 (about 15% of Σ_p per sample) the bias must stay below the
    # 0.03 the issue asks of Δ's error.
    for delta in (0.0, 0.2):
        exact = E.overshoot(curves(rng, delta, 1, 0.0), GRID, 1.0)[2]
        noisy = [E.overshoot(curves(rng, delta, 64), GRID, 1.0)[2] for _ in range(50)]
        bias = np.mean(noisy) - exact
        assert 0.0 <= bias < 0.03, (delta, bias)
        assert exact == pytest.approx(delta, abs=0.02 + 0.05 * delta)


def test_the_noise_floor_measures_the_bias():
    rng = np.random.default_rng(8)
    exact = E.overshoot(curves(rng, 0.0, 1, 0.0), GRID, 1.0)[2]
    for noise in (0.15, 0.5):
        sets = [curves(rng, 0.0, 64, noise) for _ in range(40)]
        bias = np.mean([E.overshoot(c, GRID, 1.0)[2] - exact for c in sets])
        floor = np.mean([E.overshoot_noise(c, GRID, 1.0) for c in sets])
        assert abs(floor - bias) < 0.3 * bias, (noise, bias, floor)


def test_the_corrected_overshoot_is_delta_less_its_noise():
    c = curves(np.random.default_rng(9), 0.2, 8)
    d = E.overshoot(c, GRID, 1.0)[2] - E.overshoot_noise(c, GRID, 1.0)
    assert E.overshoot_corrected(c, GRID, 1.0) == pytest.approx(d, abs=1e-12)


def test_the_overshoot_error_needs_two_realizations():
    rng = np.random.default_rng(10)
    assert all(math.isnan(x) for x in E.overshoot_se(curves(rng, 0.2, 1), GRID, 1.0, rng))
    e = E.overshoot_se(curves(rng, 0.2, 16), GRID, 1.0, rng, draws=50)
    assert np.all(np.isfinite(e)) and np.all(e > 0)


@settings(max_examples=20, deadline=None, database=None)
@given(st.floats(1e-3, 1e3), st.permutations(list(range(6))))
def test_the_overshoot_is_a_ratio_and_ignores_the_realizations_order(scale, order):
    c = curves(np.random.default_rng(12), 0.2, 6)
    sm, sp, d = E.overshoot(c, GRID, 1.0)
    sm2, sp2, d2 = E.overshoot(c[list(order)] * scale, GRID, 1.0)
    assert sm2 == pytest.approx(sm * scale, rel=1e-9) and sp2 == pytest.approx(sp * scale, rel=1e-9)
    assert d2 == pytest.approx(d, rel=1e-9, abs=1e-12)


# ---- the bootstrap ----
def test_the_bootstrap_resamples_whole_realizations():
    # Each realization's values share one offset: resampling realizations sees only the
    # offsets' spread, the standard error of their mean.
    offsets = np.array([-2.0, -1.0, 0.0, 1.0, 2.0])
    groups = {r: {q: float(o) + q for q in (1.0, 2.0)} for r, o in enumerate(offsets)}

    def mean_offset(g):
        return (np.mean([v[1.0] - 1.0 for v in g.values()]),)

    est, se = E.bootstrap(mean_offset, groups, np.random.default_rng(0), 2000)
    assert est[0] == pytest.approx(0.0)
    assert se[0] == pytest.approx(offsets.std() / math.sqrt(len(offsets)), rel=0.1)


def test_the_bootstrap_states_no_error_when_few_resamplings_fit():
    calls = []

    def once(g):
        calls.append(1)
        return (1.0,) if len(calls) < 5 else None

    est, se = E.bootstrap(once, {0: {}, 1: {}}, np.random.default_rng(0), 20)
    assert est[0] == 1.0 and math.isnan(se[0])
