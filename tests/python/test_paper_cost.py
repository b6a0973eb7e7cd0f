"""granshear.paper.cost (error against CPU time along each protocol knob) on synthetic records
with known answers: a shorter t_max makes a later verdict undecided and costs in proportion, a
shorter window takes its first blocks, the same runs shift by nothing, a biased cheap setting is
never recommended, the realizations count follows the target error; and the whole table,
markdown and figure from small synthetic studies (protocol_cost.py's library part)."""

import json
import math
import os
from unittest import mock

import numpy as np
import pytest

from granshear.paper import cost as P
from granshear.paper import estimators as E
from granshear.paper import figures
from granshear.paper.records import RecordError, WINDOW_BLOCKS

RATES = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4]
TRUE_FLOW = (2.5e-4, 0.044, 0.7)


def flow_set(rng, realizations=8):
    g = {}
    for r in range(realizations):
        d = rng.normal(0, 1.5e-5)
        g[r] = {q: E.flow_model(q, *TRUE_FLOW) + d + rng.normal(0, 2e-5) for q in RATES}
    return g


def force_run(r, stress, verdict, end, cpu):
    return dict(kind="constant_force", N0=256, r=r, param=stress, packing_key=f"p{r}",
                packing_seconds=1.0, cpu_seconds=cpu, numbers=dict(verdict=verdict, strain=0.1),
                curve=dict(time=[1.0, end], strain=[0.0, 0.1]), commit="c1")  # fmt: skip


def test_a_shorter_t_max_makes_a_later_verdict_undecided_and_costs_in_proportion():
    study = {"study": {"dt": 0.05}, "constant_force": {"t_max": 1e5}}
    recs = [force_run(0, 3e-4, "stopped", 3e4, 30.0), force_run(0, 5e-4, "flowing", 5e3, 5.0)]
    out, ref = P.force_settings([(study, recs)])
    assert ref == ("t_max", "t_max 100000")
    g, cpu = out[("t_max", "t_max 20000")]
    assert sorted(g[0]) == [(3e-4, "undecided", 0.1), (5e-4, "flowing", 0.1)]
    assert cpu == pytest.approx(1.0 + 30.0 * 2e4 / 3e4 + 5.0)
    g, cpu = out[("t_max", "t_max 100000")]
    assert sorted(g[0])[0][1] == "stopped"
    assert cpu == pytest.approx(36.0)
    assert out[("dt", "dt 0.05")] == out[("t_max", "t_max 100000")]


def test_the_same_runs_shift_by_nothing():
    rng = np.random.default_rng(9)
    g = flow_set(rng)
    # Any number of draws shows a resampling that differs between the two (more than 10 are
    # needed for an error): 20, not the module's 300, for speed.
    with mock.patch.object(P, "DRAWS", 20):
        d, de = P.shift(lambda x: (E.fit_flow(x)[0],), g, g, rng)
    assert (d, de) == (0.0, 0.0)


def test_a_shift_of_a_failing_estimate_is_unknown():
    rng = np.random.default_rng(1)
    d, de = P.shift(lambda x: None, {0: 1}, {0: 1}, rng)
    assert math.isnan(d) and math.isnan(de)
    assert P.stat(lambda x: None, {0: 1}, rng) == (pytest.approx(math.nan, nan_ok=True),) * 2


def row(knob, setting, cpu, se, shift, shift_se, ref=False, n=8, home=None):
    return dict(quantity="sigma_yv", case="", knob=knob, setting=setting, reference=ref,
                home=ref if home is None else home, realizations=n, cpu_seconds=cpu,
                estimate=1.0, stat_error=se, shift=shift, shift_error=shift_se)  # fmt: skip


def test_a_biased_cheap_setting_is_not_recommended():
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
    assert rec["choice"] == {"window": "window 50", "dt": "dt 0.025"}
    # one realization's variance 8 (2e-5)², times (2.2/2)² for the window, over 1e-5²; its CPU
    # 100/8 s, times 55/100 for the window and 100/50 for dt 0.025 against 0.05
    n = math.ceil(8 * 4 * 1.21 - 1e-9)
    assert rec["realizations"] == n
    assert rec["cpu_seconds"] == pytest.approx(n * 100.0 / 8 * 0.55 * 2)


def test_no_recommendation_without_the_reference_error_and_at_least_four_realizations():
    assert P.recommend([row("window", "window 20", 1.0, 1e-5, 0, 0)], "sigma_yv", "") is None
    rec = P.recommend(
        [row("realizations", "8 realizations", 80.0, 1e-9, 0, 0, True)], "sigma_yv", ""
    )
    assert rec["realizations"] == P.MIN_REALIZATIONS and rec["cpu_seconds"] == 40.0


def test_setting_labels_name_their_value():
    assert P.value("realizations", "16 realizations") == 16
    assert P.value("window", "window 20") == 20 and P.value("dt", "dt 0.025") == 0.025
    assert P.unbiased(dict(shift=1e-5, shift_error=1e-5))
    assert not P.unbiased(dict(shift=3e-5, shift_error=1e-5))
    assert not P.unbiased(dict(shift=0.0, shift_error=math.nan))
    assert P.fmt(None) == "—" and P.fmt(math.inf) == "—" and P.fmt(1.5e-5) == "1.50e-05"


def test_realizations_are_taken_first_and_cost_in_proportion():
    settings = {("dt", "dt 0.05"): ({r: r for r in range(10)}, 100.0)}
    out = P.with_realizations(settings, ("dt", "dt 0.05"), (4, 8, 16))
    assert sorted(k[1] for k in out if k[0] == "realizations") == [
        "10 realizations",
        "4 realizations",
        "8 realizations",
    ]
    g, cpu = out[("realizations", "4 realizations")]
    assert g == {0: 0, 1: 1, 2: 2, 3: 3} and cpu == 40.0


# ---- whole studies of synthetic records ----
def flow_records(dt, realizations, window, bias=0.0):
    """Flow-curve records whose window blocks rise by `bias` per block (a creeping Σ)."""
    rng = np.random.default_rng(int(dt * 1000))
    recs = []
    for r in range(realizations):
        d = rng.normal(0, 1e-5)
        for q in RATES:
            s = E.flow_model(q, *TRUE_FLOW) + d
            blocks = [s + bias * (k - WINDOW_BLOCKS / 2) + rng.normal(0, 1e-6) for k in range(20)]
            recs.append(dict(kind="flow_curve", N0=256, r=r, phi=0.85, param=q,
                             packing_key=f"p{r}", packing_seconds=0.5, cpu_seconds=window / q * 1e-4,
                             numbers=dict(sigma=float(np.mean(blocks)), steady=True),
                             curve=dict(sigma=blocks), commit="abc"))  # fmt: skip
    return recs


def force_records(realizations, t_max):
    recs = []
    for r in range(realizations):
        for q, (verdict, end) in {
            2e-4: ("stopped", 1e3),
            3e-4: ("stopped", 3e3 + 100 * r),
            4e-4: ("stopped" if r % 2 else "flowing", 8e3),
            5e-4: ("flowing", 2e3),
        }.items():
            recs.append(force_run(r, q, verdict, min(end, t_max), 1.0))
    return recs


def overshoot_records(phi, tag, realizations, delta):
    rng = np.random.default_rng(3)
    g = np.linspace(0, 1.0, 201)
    base = 1e-3 * (1 - np.exp(-g / 0.02)) * (1 + delta * np.exp(-(((g - 0.1) / 0.05) ** 2)))
    return [
        dict(
            kind="overshoot",
            N0=256,
            r=r,
            phi=phi,
            param=tag,
            packing_key=f"p{r}",
            packing_seconds=0.5,
            cpu_seconds=0.1,
            numbers={},
            commit="abc",
            curve=dict(sigma=list(base + rng.normal(0, 1e-4, len(g)))),
        )  # fmt: skip
        for r in range(realizations)
    ]


def study(dt, window=100.0, t_max=1e5):
    return {
        "study": {"dt": dt},
        "flow_curve": {"window": window, "transient": 10.0, "transient_at": {}},
        "constant_force": {"t_max": t_max},
        "overshoot": {"strain": 1.0},
    }


def write_records(path, st, recs):
    header = dict(record="granshear study records", study_sha256="0" * 64, study=st)
    for k, x in enumerate(recs):
        x.setdefault("task", f"{x['kind']}/{k}")
        x.setdefault("results_version", 5)
    with open(path, "w") as f:
        f.write(json.dumps(header) + "\n" + "".join(json.dumps(x) + "\n" for x in recs))


@pytest.fixture(scope="module")
def three_studies(tmp_path_factory):
    d = tmp_path_factory.mktemp("cost")
    paths = []
    for dt, bias in ((0.05, 2e-6), (0.1, 2e-6), (0.025, 2e-6)):
        recs = flow_records(dt, 4, 100.0, bias) + force_records(8, 1e5)
        recs += overshoot_records(0.85, "constrained", 16, 0.2)
        path = str(d / f"dt{dt:g}.jsonl")
        write_records(path, study(dt), recs)
        paths.append(path)
    return d, paths


def test_the_whole_table_from_three_studies(three_studies):
    d, paths = three_studies
    studies = P.load(paths, 256)
    with mock.patch.object(P, "DRAWS", 20):
        rows = P.compute(studies, np.random.default_rng(0))
    knobs = {(r["quantity"], r["knob"]) for r in rows}
    assert ("sigma_yv", "window") in knobs and ("sigma_yv", "dt") in knobs
    assert ("sigma_yf", "t_max") in knobs and ("delta", "realizations") in knobs
    # The window knob: the blocks rise, so a shorter window reads lower, by the blocks' rise.
    w = {r["setting"]: r for r in rows if r["knob"] == "window"}
    assert w["window 100"]["reference"] and w["window 20"]["shift"] < -1e-5
    # Each knob has one reference, with no shift.
    for q, k in knobs:
        refs = [r for r in rows if (r["quantity"], r["knob"]) == (q, k) and r["reference"]]
        assert len(refs) == 1 and refs[0]["shift"] == 0.0
    text = P.markdown(rows, studies, paths, str(d))
    assert "# Error against CPU time" in text and "Recommended for an error of" in text
    assert "dt0.1.jsonl" in text and "granshear commits abc, c1" in text
    figures.draw_cost(rows, str(d))
    assert os.path.getsize(d / "error_vs_cpu.png") > 1000


def test_bad_records_are_refused_by_name(tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"not": "a header"}\n')
    with pytest.raises(RecordError, match="bad.jsonl: line 1 is not a records header"):
        P.load([str(bad)], 256)
