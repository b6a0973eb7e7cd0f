"""granshear.paper.integrators (the sheared-scene dt study of validation/work_precision): its
scenes checked by granshear's parser and its dts by granshear's plan, the direct table and the
extrapolation on runs of known bias (a stand-in granshear that writes what a run would), the
markdown, and the work-precision figure."""


import os
import subprocess
import sys

import pytest

import granshear
from granshear.paper import integrators as wp

FAKE = r"""#!/usr/bin/python3
# A stand-in granshear: prepare touches its output; run writes a summary whose mean Σ is
# 7e-4 + 1e-5 dt + the seed's offset, and a top-wall series that follows dt.
import json, os, sys, tomllib
cmd = sys.argv[1]
if cmd == "prepare":
    open(sys.argv[sys.argv.index("-o") + 1], "w").write("packing\n")
    sys.exit(0)
scene = tomllib.load(open(sys.argv[2], "rb"))
out = sys.argv[sys.argv.index("-o") + 1]
os.makedirs(out, exist_ok=True)
dt, seed = scene["run"]["dt"], scene["packing"]["seed"]
sigma = 7e-4 + 1e-5 * dt + 1e-6 * seed
json.dump({"means": {"sigma": {"mean": sigma, "error": 1e-5}},
           "performance": {"seconds": 1.0 / dt}}, open(os.path.join(out, "summary.json"), "w"))
with open(os.path.join(out, "timeseries.csv"), "w") as f:
    f.write("step,time,top_wall_stress\n")
    for k in range(60):
        f.write(f"{k},{0.5 * k},{sigma + 1e-4 * dt * k}\n")
"""


@pytest.fixture(scope="module")
def by(tmp_path_factory):
    d = tmp_path_factory.mktemp("wp")
    fake = d / "granshear"
    fake.write_text(FAKE)
    fake.chmod(0o755)
    dts = [0.2, 0.1, 0.05, 0.025]
    return wp.run_all(str(fake), str(d / "runs"), 2, 3, dts), dts, str(fake), d


def test_the_scene_is_granshears_and_every_dt_is_stable():
    text = granshear.scenes.scene_text(wp.scene(0.05, 3))
    full = granshear.scenes.full_scene(text)
    assert full["run"]["sample_every"] == 10 and full["packing"]["seed"] == 3
    assert wp.stable(wp.FIT_DTS) == wp.FIT_DTS  # all below the bound at N0 256 (0.541)
    assert wp.stable([0.05, 5.0]) == [0.05]


def test_the_direct_table_finds_the_known_bias(by):
    runs, dts, _, _ = by
    rows = wp.direct_rows(runs, 2)
    assert [r["dt"] for r in rows] == wp.DIRECT_DTS
    for r in rows:
        assert r["bias"] == pytest.approx(1e-5 * (r["dt"] - wp.REF_DT), rel=1e-6)
        assert r["bias_se"] < 1e-15 and r["point_se"] == 1e-5
        assert r["early_series_rms"] > 0 and r["seconds"] == pytest.approx(1 / r["dt"])


def test_the_extrapolation_recovers_the_slope_and_chooses_a_dt(by):
    runs, dts, _, _ = by
    rows, coef, err, point_se, chosen = wp.fit_rows(runs, 3, dts)
    assert coef[1][1] == pytest.approx(1e-5, rel=1e-6) and coef[1][0] == pytest.approx(7.02e-4)
    assert point_se == 1e-5
    assert [r["dt"] for r in rows] == dts and rows[0]["sem"] > 0
    # bound (|c| + 2 SE(c)) dt below 0.1 of one point's SE (1e-6): dt below 0.1
    assert chosen == 0.05
    text = wp.markdown(runs, 2, wp.direct_rows(runs, 2), (rows, coef, err, point_se, chosen), 3)
    assert text.startswith("Direct: flow-curve point N0 ~ 256, u/L_y = 0.001, window strain 10-30")
    assert "Largest tested dt with bound < 0.1 SE of one point: 0.05" in text
    assert "- linear: Sigma_0 = 7.0200e-04" in text
    assert "Extrapolation" not in wp.markdown(runs, 2, wp.direct_rows(runs, 2))


def test_a_rerun_keeps_finished_runs(by):
    runs, dts, fake, d = by
    os.chmod(fake, 0o644)  # not executable: any new run would fail
    try:
        assert wp.run(fake, str(d / "runs"), 0.1, 1)[2] == runs[(0.1, 1)][0]
    finally:
        os.chmod(fake, 0o755)


def test_the_work_precision_figure(tmp_path):
    rows = [
        dict(
            case=c,
            damping=b,
            integrator=i,
            dt=str(dt),
            error=str(dt**2),
            seconds=str(1 / dt),
            cvode_seconds="0.01",
        )  # fmt: skip
        for c in ("head-on", "cluster")
        for b in ("0.0375", "1")
        for i in ("velocity-verlet", "rk4", "other")
        for dt in (0.1, 0.05)
    ]
    wp.draw_work_precision(rows, str(tmp_path / "wp.png"))
    assert os.path.getsize(tmp_path / "wp.png") > 10000


SHEARED = os.path.join(os.path.dirname(__file__), "..", "..", "validation", "work_precision")


def test_sheared_refuses_a_file_as_output_dir_and_no_program(program, tmp_path):
    """sheared.py with OUTPUT_DIR an existing file (was a NotADirectoryError traceback) or no
    granshear program: one line, exit 2, the file untouched and nothing else written."""
    out = tmp_path / "out"
    out.write_text("mine\n")
    for gs, want in ((program, "OUTPUT_DIR"), (str(tmp_path / "none"), "GRANSHEAR")):
        cmd = [sys.executable, os.path.join(SHEARED, "sheared.py"), gs, str(out), "1"]
        r = subprocess.run(cmd, capture_output=True, text=True)
        assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr
        assert r.stderr.startswith(f"sheared.py: {want} ") and "Traceback" not in r.stderr
        assert out.read_text() == "mine\n" and os.listdir(tmp_path) == ["out"]
