#!/usr/bin/python3
"""The paper study's estimators (analysis.py) on synthetic data of known parameters, with the
real studies' structure: realization r is one packing whose offset shifts every rate and
stress made from it (points correlated, resampled jointly), runs scatter about it, constant-
force runs above a realization's own yield stress flow and are censored as the studies censor
them. Each estimator must recover its parameters, and over many data sets (fixed seeds) its
stated one-sigma intervals must cover the truth about 68% of the time: Σ_y∞ and η 60-76% of 200
sets; the bootstrapped Σ_yv and α, Σ_yf and β 58.3-74% of 300 sets of 12 draws each (the former
60-76% of 60 draws, mapped to fewer draws' noisier errors: see LOW).
usage: test_analysis.py [-v]  (unittest)"""
import math
import os
import sys
import unittest
from unittest import mock

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analysis as A  # noqa: E402
import protocol_cost as P  # noqa: E402
import reproduce  # noqa: E402

SETS = 200
# Bootstrap coverage: BOOT_SETS synthetic sets of DRAWS bootstrap draws each (the report uses
# analysis.BOOT draws). A coverage's own error is binomial over the sets: sqrt(.68 * .32 / n) =
# 0.033 for the former 200 sets, 0.027 for 300. DRAWS only adds noise to each set's stated error
# (relative 1/sqrt(2 (DRAWS - 1)): 21% at 12 draws), which turns |est - truth| / se from normal
# to about Student's t with DRAWS - 1 degrees of freedom and lowers the coverage a little: 68.3%
# with exact errors is 67.9% at the former 60 draws, 66.1% at 12. [LOW, HIGH] is the former band,
# 60-76% at 60 draws, mapped through that t from 59 to 11 degrees of freedom (58.5-74.0%) and
# rounded outwards to whole counts of 300 (175-222 sets). Against the former 200 sets x 60 draws
# (12200 fits per test), 300 x 12 (3900 fits) is 3x faster, and whatever an estimator's coverage
# at 60 draws it passes with a higher probability when inside the band (at 68%: 0.997, was 0.988;
# at 64%, about what these bootstraps of 8 realizations give: 0.934, was 0.894) and a lower one
# outside (53%, errors 20% too small: 0.013, was 0.028; 80%: 0.064, was 0.094).
BOOT_SETS = 300
DRAWS = 12  # A.bootstrap needs more than 10 of them to fit (0 of 1600 trial fits failed)
LOW, HIGH = 0.583, 0.74
RATES = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4]
TRUE_FLOW = (2.5e-4, 0.044, 0.7)  # Σ_yv, A_v, α: Σ(1e-2) ≈ 2e-3, as N0 = 256 measures


def flow_set(rng, realizations=8, packing=1.5e-5, run=2e-5):
    """{realization: {rate: Σ}}: a packing offset shared by all rates plus run noise."""
    g = {}
    for r in range(realizations):
        d = rng.normal(0, packing)
        g[r] = {q: A.flow_model(q, *TRUE_FLOW) + d + rng.normal(0, run) for q in RATES}
    return g


TRUE_FORCE = (4.5e-4, 2.0e-4, 0.25)  # Σ_yf, A_f, β
STRESSES = [2e-4, 2.5e-4, 3e-4, 3.5e-4, 4e-4, 5e-4]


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
            ln = A.log_stop_strain(q, *TRUE_FORCE) + d + rng.normal(0, spread / math.sqrt(2))
            g.setdefault(r, {})[q] = math.exp(ln)
    return g, min(flowed) if flowed else 1.0


def coverage(fitter, make, truth, seed):
    """(fraction of the sets whose stated one-sigma interval covers each parameter's truth,
    sets whose bootstrap gave errors) over BOOT_SETS synthetic sets."""
    rng = np.random.default_rng(seed)
    hits, tried = np.zeros(len(truth)), 0
    for _ in range(BOOT_SETS):
        est, se = A.bootstrap(fitter, make(rng), rng, DRAWS)
        if est is None or not np.all(np.isfinite(se)):
            continue
        tried += 1
        hits += np.abs(est - np.array(truth)) <= se
    return hits / tried, tried


class FlowCurve(unittest.TestCase):
    def test_recovers_the_parameters(self):
        rng = np.random.default_rng(1)
        est, se = A.bootstrap(A.fit_flow, flow_set(rng, 32, 3e-6, 4e-6), rng, 100)
        for k, truth in enumerate(TRUE_FLOW):
            self.assertLess(abs(est[k] - truth), 4 * se[k], (k, est[k], se[k], truth))

    def test_fewer_than_four_rates_fit_nothing(self):
        g = {r: {q: 1e-3 for q in RATES[:3]} for r in range(4)}
        self.assertIsNone(A.fit_flow(g))

    def test_the_stated_errors_of_sigma_yv_and_alpha_cover_the_truth(self):
        frac, n = coverage(A.fit_flow, flow_set, TRUE_FLOW, 2)
        self.assertGreaterEqual(n, 0.9 * BOOT_SETS)
        for k, name in ((0, "Σ_yv"), (2, "α")):
            self.assertTrue(LOW <= frac[k] <= HIGH, f"{name} covered {frac[k]:.3f} of {n}")


class StopStrain(unittest.TestCase):
    def test_recovers_the_parameters(self):
        rng = np.random.default_rng(3)
        g, ceiling = force_set(rng, 64, 0.1)
        est, se = A.bootstrap(lambda x: A.fit_force(x, ceiling), g, rng, 100)
        for k, truth in enumerate(TRUE_FORCE):
            self.assertLess(abs(est[k] - truth), 4 * se[k], (k, est[k], se[k], truth))

    def test_the_stated_errors_of_sigma_yf_and_beta_cover_the_truth(self):
        def make(rng):
            g, ceiling = force_set(rng)
            make.ceiling = ceiling
            return g

        frac, n = coverage(lambda g: A.fit_force(g, make.ceiling), make, TRUE_FORCE, 4)
        self.assertGreaterEqual(n, 0.9 * BOOT_SETS)
        for k, name in ((0, "Σ_yf"), (2, "β")):
            self.assertTrue(LOW <= frac[k] <= HIGH, f"{name} covered {frac[k]:.3f} of {n}")


class RateJump(unittest.TestCase):
    def test_is_where_the_flow_curve_reaches_the_yield_stress(self):
        # Exact flow curves and verdicts that cross at Σ_yf = 1e-3 (half way, 0.9e-3 → 1.1e-3).
        flow = {q: A.flow_model(q, *TRUE_FLOW) for q in RATES}
        verdicts = {0.9e-3: "stopped", 1.1e-3: "flowing"}
        joint = {r: (dict(flow), {}, dict(verdicts)) for r in range(4)}
        (uc,) = A.rate_jump(joint, "half", 1.0)
        want = ((1e-3 - TRUE_FLOW[0]) / TRUE_FLOW[1]) ** (1 / TRUE_FLOW[2])
        self.assertAlmostEqual(uc / want, 1.0, places=4)
        below = {r: (dict(flow), {}, {1e-4: "stopped", 2e-4: "flowing"}) for r in range(4)}
        self.assertIsNone(A.rate_jump(below, "half", 1.0))  # Σ_yf below Σ_yv: no jump


class HalfFlowing(unittest.TestCase):
    def test_interpolates_where_half_the_decided_runs_flow(self):
        g = {0: {1.0: "stopped", 2.0: "flowing", 3.0: "flowing"},
             1: {1.0: "stopped", 2.0: "stopped", 3.0: "flowing"},
             2: {1.0: "undecided", 2.0: "flowing", 3.0: "flowing"}}  # fmt: skip
        # fractions 0, 2/3, 1: half at 1 + (0.5 - 0) / (2/3) = 1.75
        s, spacing = A.half_flowing(g)
        self.assertAlmostEqual(s, 1.75)
        self.assertEqual(spacing, 1.0)
        self.assertIsNone(A.half_flowing({0: {1.0: "flowing", 2.0: "flowing"}}))
        # A stress where every run is undecided lies inside the interval, not across it.
        g = {r: {1.0: "stopped", 2.0: "undecided", 3.0: "flowing"} for r in range(4)}
        self.assertEqual(A.half_flowing(g), (2.0, 2.0))


class SizeFits(unittest.TestCase):
    NS = np.array([32, 64, 128, 256, 512, 1024, 2048, 4096], float)

    def sizes(self, rng, sinf, b, eta, rel=0.03):
        ys = A.size_model(self.NS, sinf, b, eta)
        es = rel * ys
        return self.NS, ys + rng.normal(0, es), es

    def test_the_stated_errors_of_the_asymptote_and_eta_cover_the_truth(self):
        rng = np.random.default_rng(5)
        truth = np.array([1.7e-4, 3e-3, 0.75])
        hits, n = np.zeros(3), 0
        for _ in range(SETS):
            p, se = A.fit_size(*self.sizes(rng, *truth))
            if p is None:
                continue
            n += 1
            hits += np.abs(p - truth) <= se
        self.assertGreaterEqual(n, 0.9 * SETS)
        for k, name in ((0, "Σ_y∞"), (2, "η")):
            self.assertTrue(0.60 <= hits[k] / n <= 0.76, f"{name} covered {hits[k] / n:.2f} of {n}")

    def test_aic_prefers_one_asymptote_when_there_is_one_and_two_when_there_are_two(self):
        # With one asymptote, Δχ² of the shared constraint is χ²(1): above AIC's 2 in 16% of
        # the sets. So over 50 sets the shared model is preferred in most, not all.
        rng = np.random.default_rng(6)
        shared = apart = 0
        for _ in range(50):
            one = A.compare_asymptotes(
                self.sizes(rng, 1.7e-4, 3e-3, 0.75, 0.01), self.sizes(rng, 1.7e-4, 1e-3, 1.1, 0.01)
            )
            shared += one["prefers"] == "shared"
            two = A.compare_asymptotes(
                self.sizes(rng, 3.0e-4, 3e-3, 0.75, 0.01), self.sizes(rng, 1.5e-4, 1e-3, 1.1, 0.01)
            )
            apart += two["prefers"] == "apart"
        self.assertGreaterEqual(shared, 35)
        self.assertGreaterEqual(apart, 48)

    def test_three_sizes_fit_nothing(self):
        self.assertEqual(A.fit_size([32, 64, 128], [1e-3, 8e-4, 6e-4], [1e-5] * 3), (None, None))


class Overshoot(unittest.TestCase):
    GRID = np.linspace(0.0, 1.0, 201)

    def curves(self, rng, delta, n, noise=0.15):
        """Σ rising to a peak (1 + delta) Σ_p at strain 0.1 and relaxing to Σ_p = 1e-3, each
        realization with noise of `noise` Σ_p per point."""
        g = self.GRID
        base = 1e-3 * (1 - np.exp(-g / 0.02)) * (1 + delta * np.exp(-(((g - 0.1) / 0.05) ** 2)))
        return base + rng.normal(0, noise * 1e-3, (n, len(g)))

    def test_measures_a_known_overshoot_and_the_bias_of_noise(self):
        rng = np.random.default_rng(7)
        # The estimator on the noiseless curve (its running mean lowers the peak a little) is
        # the reference; noise biases the maximum upwards. At the studies' 64 realizations and
        # the noise of one run at N0 = 256 (about 15% of Σ_p per sample) the bias must stay
        # below the 0.03 the issue asks of Δ's error.
        for delta in (0.0, 0.2):
            exact = A.overshoot(self.curves(rng, delta, 1, 0.0), self.GRID, 1.0)[2]
            noisy = [A.overshoot(self.curves(rng, delta, 64), self.GRID, 1.0)[2] for _ in range(50)]
            bias = np.mean(noisy) - exact
            self.assertTrue(0.0 <= bias < 0.03, (delta, bias))
            self.assertAlmostEqual(exact, delta, delta=0.02 + 0.05 * delta)

    def test_the_noise_floor_measures_the_bias(self):
        rng = np.random.default_rng(8)
        exact = A.overshoot(self.curves(rng, 0.0, 1, 0.0), self.GRID, 1.0)[2]
        for noise in (0.15, 0.5):
            sets = [self.curves(rng, 0.0, 64, noise) for _ in range(40)]
            bias = np.mean([A.overshoot(c, self.GRID, 1.0)[2] - exact for c in sets])
            floor = np.mean([A.overshoot_noise(c, self.GRID, 1.0) for c in sets])
            self.assertLess(abs(floor - bias), 0.3 * bias, (noise, bias, floor))

    def test_the_corrected_overshoot_is_delta_less_its_noise(self):
        c = self.curves(np.random.default_rng(9), 0.2, 8)
        d = A.overshoot(c, self.GRID, 1.0)[2] - A.overshoot_noise(c, self.GRID, 1.0)
        self.assertAlmostEqual(A.overshoot_corrected(c, self.GRID, 1.0), d, delta=1e-12)


class ReproducePicks(unittest.TestCase):
    def test_each_kind_once_and_more_within_the_budget(self):
        rec = {
            f"{k}/{c}": dict(kind=k, cpu_seconds=c, task=f"{k}/{c}")
            for k, cs in (("flow_curve", (30, 5, 9)), ("constant_force", (60, 50)))
            for c in cs
        }
        tasks = [x["task"] for x in reproduce.picked(rec, 2, [], budget=64)]
        self.assertEqual(tasks, ["flow_curve/5", "flow_curve/9", "constant_force/50"])
        everything = [x["task"] for x in reproduce.picked(rec, 2, [])]
        self.assertEqual(len(everything), 4)


class LateRate(unittest.TestCase):
    def test_a_steady_flow_and_one_come_to_rest(self):
        t = np.geomspace(5.0, 1e5, 60)
        self.assertAlmostEqual(A.late_rate(t, 3e-5 * t), 3e-5, delta=1e-12)
        stopped = np.minimum(3e-5 * t, 3e-5 * 2e4)  # at rest from t = 2e4 on
        self.assertEqual(A.late_rate(t, stopped), 0.0)
        self.assertTrue(math.isnan(A.late_rate([1.0], [0.0])))


class FlowGroups(unittest.TestCase):
    def test_a_rate_mostly_unsteady_stays_out(self):
        pts = [(0, 1e-2, 1.0, False), (1, 1e-2, 1.1, True), (2, 1e-2, 1.2, False)]
        pts += [(r, 1e-3, 0.5, True) for r in range(3)] + [
            (0, 1e-4, 0.4, False),
            (1, 1e-4, 0.4, True),
        ]
        g, out = A.steady_groups(pts)
        self.assertEqual(out, [1e-2])  # 1 of 3 steady; 1e-4 has half steady: kept
        self.assertEqual(g, {0: {1e-3: 0.5, 1e-4: 0.4}, 1: {1e-3: 0.5, 1e-4: 0.4}, 2: {1e-3: 0.5}})


class ProtocolCost(unittest.TestCase):
    def force_run(self, r, stress, verdict, end, cpu):
        return dict(kind="constant_force", N0=256, r=r, param=stress, packing_key=f"p{r}",
                    packing_seconds=1.0, cpu_seconds=cpu, numbers=dict(verdict=verdict, strain=0.1),
                    curve=dict(time=[1.0, end], strain=[0.0, 0.1]))  # fmt: skip

    def test_a_shorter_t_max_makes_a_later_verdict_undecided_and_costs_in_proportion(self):
        study = {"study": {"dt": 0.05}, "constant_force": {"t_max": 1e5}}
        recs = [
            self.force_run(0, 3e-4, "stopped", 3e4, 30.0),
            self.force_run(0, 5e-4, "flowing", 5e3, 5.0),
        ]
        out, ref = P.force_settings([(study, recs)])
        self.assertEqual(ref, ("t_max", "t_max 100000"))
        g, cpu = out[("t_max", "t_max 20000")]
        self.assertEqual(sorted(g[0]), [(3e-4, "undecided", 0.1), (5e-4, "flowing", 0.1)])
        self.assertAlmostEqual(cpu, 1.0 + 30.0 * 2e4 / 3e4 + 5.0)
        g, cpu = out[("t_max", "t_max 100000")]
        self.assertEqual(sorted(g[0])[0][1], "stopped")
        self.assertAlmostEqual(cpu, 36.0)

    def test_the_same_runs_shift_by_nothing(self):
        rng = np.random.default_rng(9)
        g = flow_set(rng)
        # Any number of draws shows a resampling that differs between the two (more than 10
        # are needed for an error): 20, not protocol_cost's 300, for speed.
        with mock.patch.object(P, "DRAWS", 20):
            d, de = P.shift(lambda x: (A.fit_flow(x)[0],), g, g, rng)
        self.assertEqual((d, de), (0.0, 0.0))

    def test_a_biased_cheap_setting_is_not_recommended(self):
        def row(knob, setting, cpu, se, shift, shift_se, ref=False, n=8, home=None):
            return dict(quantity="sigma_yv", case="", knob=knob, setting=setting, reference=ref,
                        home=ref if home is None else home, realizations=n, cpu_seconds=cpu,
                        estimate=1.0, stat_error=se, shift=shift, shift_error=shift_se)  # fmt: skip

        rows = [
            row("realizations", "8 realizations", 100.0, 2e-5, 0.0, 0.0, True),
            row("window", "window 20", 30.0, 3e-5, 2e-4, 1e-5),  # cheap, biased by 20 errors
            row("window", "window 50", 55.0, 2.2e-5, 1e-5, 1e-5),  # unbiased, least CPU × err²
            row("window", "window 100", 100.0, 2e-5, 0.0, 0.0, True),
            # dt 0.1 looks unbiased, but it lies beyond the biased 0.05: not trusted
            row("dt", "dt 0.025", 100.0, 2e-5, 0.0, 0.0, True, home=False),
            row("dt", "dt 0.05", 50.0, 2e-5, 1e-4, 1e-5, home=True),  # the realizations' dt
            row("dt", "dt 0.1", 25.0, 2e-5, 0.0, 1e-5),
        ]
        rec = P.recommend(rows, "sigma_yv", "")
        self.assertEqual(rec["choice"], {"window": "window 50", "dt": "dt 0.025"})
        # one realization's variance 8 (2e-5)², times (2.2/2)² for the window, over 1e-5²; its
        # CPU 100/8 s, times 55/100 for the window and 100/50 for dt 0.025 against 0.05
        n = math.ceil(8 * 4 * 1.21 - 1e-9)
        self.assertEqual(rec["realizations"], n)
        self.assertAlmostEqual(rec["cpu_seconds"], n * 100.0 / 8 * 0.55 * 2)


if __name__ == "__main__":
    unittest.main()
