"""A study's report (granshear.paper.report), its figures (granshear.paper.figures) and the size
dependence over reports (granshear.paper.sizes) from synthetic records of known parameters:
the tables' rows, the fits near their truth, the rates left out, report.md's table against the
paper, the CSVs (an absent mean an empty cell), every figure drawn; two reports compared row by
row; combined_sizes.md and its headline figure. Properties: the report does not depend on the
order of the records or the labels of the realizations, and stresses scale through it."""

import csv
import json
import math
import os
import subprocess
import sys
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from granshear.paper import estimators as E
from granshear.paper import figures, report, sizes, spec
from granshear.paper.tasks import tasks

DRAWS = 12  # bootstrap draws in these tests (the report's 300 are for the committed studies)
SIZES = [32, 64, 128, 256]
RATES = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4]
STUDY = f"""
[study]
seed = 1
realizations = 4
N0 = {SIZES}
[flow_curve]
rates = {RATES}
transient = 10.0
window = 20.0
[constant_force]
t_max = 2e4
[constant_force.stresses]
"32" = [1e-3, 1.5e-3, 2e-3, 2.5e-3, 3e-3]
"64" = [8e-4, 1.1e-3, 1.4e-3, 1.7e-3, 2e-3]
"128" = [5e-4, 7e-4, 9e-4, 1.1e-3, 1.3e-3]
"256" = [4e-4, 5e-4, 6e-4, 7e-4, 8e-4]
[overshoot]
N0 = [256]
phi = [0.85, 1.1]
strain = 1.0
"""


def sigma_yv(n):
    return 1.6e-4 + 3e-3 * n**-0.5


def sigma_yf(n):
    return 1.6e-4 + 8e-3 * n**-0.6


def synthetic(scale=1.0, seed=0):
    """(study, {task: record}) with Σ_yv(N0), Σ_yf(N0) above and a 20% overshoot when
    constrained; every stress (and Σ) times `scale`."""
    study = spec.validate(tomllib.loads(STUDY), spec.load_schema())
    for n0, qs in study["constant_force"]["stresses"].items():
        study["constant_force"]["stresses"][n0] = [q * scale for q in qs]
    rng = np.random.default_rng(seed)
    offsets = {(n, r): rng.normal(0, 0.02) for n in SIZES for r in range(4)}
    grid = np.linspace(0, 1.0, 201)
    recs = {}
    for t in tasks(study):
        base = dict(task=t.name, kind=t.kind, N0=t.N0, phi=t.phi, r=t.r, param=t.param,
                    run_key=f"k{len(recs)}", packing_key=f"p{t.N0}_{t.r}", scene_sha256="s",
                    packing_sha256="p", commit="abc123", results_version=5, cpu_seconds=1.5,
                    packing_seconds=0.25)  # fmt: skip
        o = offsets[(t.N0, t.r)]
        if t.kind == "flow_curve":
            s = scale * E.flow_model(t.param, sigma_yv(t.N0), 0.044, 0.7) * (1 + o)
            blocks = list(s * (1 + rng.normal(0, 0.01, 20)))
            numbers = dict(sigma=s, top_wall=s * 1.01, bottom_wall=s * 0.99, steady=t.param < 5e-3)
            curve = dict(strain=list(10 + np.arange(1, 21.0)), sigma=blocks)
        elif t.kind == "constant_force":
            y = scale * sigma_yf(t.N0) * (1 + o)
            time = list(np.geomspace(5.0, 2e4, 60))
            if abs(t.param / y - 1) < 0.03:
                numbers = dict(verdict="undecided", strain=2.0)
                curve = dict(time=time, strain=list(1e-4 * np.array(time)))
            elif t.param < y:
                gs = math.exp(E.log_stop_strain(t.param, y, 2e-4 * scale, 0.25))
                numbers = dict(verdict="stopped", strain=gs)
                curve = dict(time=time[:40], strain=list(np.minimum(time[:40], 1e3) * gs / 1e3))
            else:
                rate = 1e-3 * (t.param / y - 1)
                numbers = dict(verdict="flowing", strain=10.0, flowing_rate=rate)
                curve = dict(time=time[:50], strain=list(rate * np.array(time[:50])))
        else:
            d = 0.2 if t.param == "constrained" else 0.0
            c = (
                scale
                * 1e-3
                * (1 - np.exp(-grid / 0.02))
                * (1 + d * np.exp(-(((grid - 0.1) / 0.05) ** 2)))
            )
            numbers, curve = {}, dict(sigma=list(c + rng.normal(0, 1e-5 * scale, len(grid))))
        recs[t.name] = dict(base, numbers=numbers, curve=curve)
    return study, recs


@pytest.fixture(scope="module")
def built():
    study, recs = synthetic()
    return study, recs, report.build(study, recs, np.random.default_rng(1), DRAWS)


def test_the_tables_of_a_synthetic_study(built):
    study, recs, rep = built
    assert len(rep.flow_rows) == 4 * 5 and len(rep.force_rows) == 4 * 5 and len(rep.over_rows) == 4
    assert rep.expected == {"flow_curve": 80, "constant_force": 80, "overshoot": 16}
    for n0, f in rep.flow_fits.items():
        assert f["excluded"] == [1e-2]  # not steady: left out, fastest first
        assert f["sigma_yv"] == pytest.approx(sigma_yv(n0), rel=0.1)
    row = rep.flow_rows[0]
    assert row["realizations"] == 4 and row["top_wall"] == pytest.approx(row["sigma"] * 1.01)
    for n0, f in rep.force_fits.items():
        assert f["sigma_yf"] == pytest.approx(sigma_yf(n0), rel=0.25)
    assert [r["N0"] for r in rep.size_rows] == SIZES
    assert all(r["u_c"] > 0 and r["u_c_se"] > 0 for r in rep.size_rows)
    slope, se = rep.uc_slope
    assert math.isfinite(slope) and se > 0
    over = {(r["phi"], r["constraint"]): r for r in rep.over_rows}
    assert over[(0.85, "constrained")]["delta"] == pytest.approx(0.2, abs=0.05)
    assert abs(over[(0.85, "free")]["delta_corrected"]) < 0.05


def test_absent_means_and_errors(built):
    _, _, rep = built
    # A stress where every run flowed has no γ_s; one where one run stopped has no error.
    none = [r for r in rep.force_rows if r["stopped"] == 0]
    assert none and all(r["gamma_s"] is None and r["gamma_s_se"] is None for r in none)
    assert all(r["undecided_rate"] is None for r in rep.force_rows if not r["undecided"])
    undecided = [r for r in rep.force_rows if r["undecided"]]
    assert undecided and all(
        r["undecided_rate"] == pytest.approx(1e-4, rel=1e-6) for r in undecided
    )


def test_the_force_row_of_no_runs():
    r = report.force_row(32, 1e-3, [])
    assert r["realizations"] == 0 and r["gamma_s"] is None and r["flow_rate"] is None


def test_report_md_and_the_tables(built, tmp_path):
    study, recs, rep = built
    report.write_tables(rep, str(tmp_path))
    figures.draw_report(rep, str(tmp_path))
    pngs = sorted(f for f in os.listdir(tmp_path) if f.endswith(".png"))
    assert pngs == ["fig1_flow_curve.png", "fig2_strain_under_force.png", "fig3_stop_strain.png",
                    "fig4_size_dependence.png", "fig5_protocols.png", "fig6_overshoot.png"]  # fmt: skip
    header = dict(study_sha256="f" * 64)
    text = report.markdown(rep, header, "synthetic", "records.jsonl", pngs)
    assert text.startswith("# Study report: synthetic\n")
    assert "runs made by granshear commit abc123 (results version 5)" in text
    assert "Runs finished: flow curve 80/80, constant force 80/80, overshoot 16/16." in text
    assert "| Σ_yv | 0.00021 (N0 1024) |" in text and "N0 256, 4 real., rates 0.0001–0.01" in text
    assert "| u_c/L_y slope against N0 (weighted by the errors of ln u_c) | -1.2 |" in text
    assert "(not steady, left out of the fit: u/L_y = 0.01)" in text
    assert "| Δ, φ 0.85, constrained | 0.09 |" in text and "Figures: fig1_flow_curve.png" in text
    with open(tmp_path / "constant_force.csv") as f:
        rows = list(csv.DictReader(f))
    assert any(r["gamma_s"] == "" for r in rows)  # absent, not nan
    with open(tmp_path / "fits.csv") as f:
        fits = list(csv.DictReader(f))
    assert [r["fit"] for r in fits].count("flow_curve") == 4 and fits[-1]["fit"] == "size_sigma_yv"
    # The same report compared with itself: every z is 0, PASS; one table moved: FAIL.
    zs = report.compare(str(tmp_path), str(tmp_path))
    assert zs and all(z == 0 for *_, z in zs) and report.judged([z for *_, z in zs])[0]
    moved = tmp_path / "moved"
    moved.mkdir()
    with open(tmp_path / "flow_curve.csv") as f:
        flow = list(csv.DictReader(f))
    for r in flow:
        r["sigma"] = str(float(r["sigma"]) + 10 * float(r["sigma_se"]))
    (moved / "flow_curve.csv").write_text(report.csv_text(flow))
    zs = report.compare(str(tmp_path), str(moved))
    ok, line = report.judged([z for *_, z in zs])
    assert not ok and line.startswith("FAIL: 20 rows, 0% within 1 combined error")
    assert report.compare(str(tmp_path), str(tmp_path / "none")) == []
    assert math.isnan(report.number("")) and report.number("2.5") == 2.5


def test_a_study_of_one_size_reports_what_it_can(tmp_path):
    study, recs = synthetic()
    one = {k: x for k, x in recs.items() if x["N0"] == 256}
    rep = report.build(study, one, np.random.default_rng(2), DRAWS)
    text = report.markdown(rep, dict(study_sha256="0"), "one", "r.jsonl", [])
    assert "| Σ_y∞, η_f | 0.00017, 0.75 | — (needs Σ_yf at ≥ 4 sizes) |" in text
    assert "| η_v | 1.1 (N0 > 300) | — (needs Σ_yv at ≥ 4 sizes) |" in text
    assert "Runs finished: flow curve 20/80" in text
    assert rep.uc_slope is None and "| — | N0 256: " in text
    figures.draw_report(rep, str(tmp_path))
    assert os.path.exists(tmp_path / "fig4_size_dependence.png")
    # No flow curve: no u_c, the constant force alone; no runs at all: nothing but the header.
    force = {k: x for k, x in one.items() if x["kind"] == "constant_force"}
    rep = report.build(study, force, np.random.default_rng(2), DRAWS)
    assert rep.flow_fits == {} and all(math.isnan(r["u_c"]) for r in rep.size_rows)
    rep = report.build(study, {}, np.random.default_rng(2), DRAWS)
    text = report.markdown(rep, dict(study_sha256="0"), "none", "r.jsonl", [])
    assert "records: r.jsonl" in text and "## Flow curve" in text


def test_the_force_protocol_without_a_fit_says_so():
    study, recs = synthetic()
    # Every run flows: no Σ_yf estimate at any size, the brackets alone.
    flowing = {k: dict(x, numbers=dict(verdict="flowing", strain=10.0, flowing_rate=1e-4))
               for k, x in recs.items() if x["kind"] == "constant_force"}  # fmt: skip
    rep = report.build(study, flowing, np.random.default_rng(0), DRAWS)
    assert rep.force_fits == {}
    text = report.markdown(rep, dict(study_sha256="0"), "t", "r", [])
    assert (
        "| Σ_yf | 0.00044 (N0 1024) | fit failed; all stopped ≤ —, all flowing ≥ 4.00e-04 | N0 256"
        in text
    )


def test_fmt():
    assert report.fmt(None) == "—" and report.fmt(math.nan) == "—"
    assert report.fmt(2.5e-4, 1e-5) == "2.50e-04 ± 1.0e-05"
    assert (
        report.fmt(0.731, 0.0087) == "0.731 ± 8.7e-03" and report.fmt(0.73, 0.05) == "0.73 ± 0.05"
    )
    assert report.fmt(1.5, None) == "1.5"


# ---- properties ----
@settings(max_examples=4, deadline=None, database=None)
@given(st.randoms(use_true_random=False))
def test_the_report_does_not_depend_on_the_order_of_the_records(built, rand):
    study, recs, rep = built
    names = list(recs)
    rand.shuffle(names)
    again = report.build(study, {k: recs[k] for k in names}, np.random.default_rng(1), DRAWS)
    assert again.flow_rows == rep.flow_rows and again.force_rows == rep.force_rows
    assert again.size_rows == rep.size_rows and again.over_rows == rep.over_rows


@settings(max_examples=3, deadline=None, database=None)
@given(st.permutations(list(range(4))))
def test_relabelled_realizations_give_the_same_estimates(built, perm):
    study, recs, rep = built
    # Realization r's runs (one packing) relabelled r -> perm[r]: the means and every fit's
    # estimate are the same; only which resampling the bootstrap draws changes.
    moved = {}
    for k, x in recs.items():
        t = x["task"].rsplit("/r", 1)[0] + f"/r{perm[x['r']]}"
        moved[t] = dict(x, task=t, r=perm[x["r"]])
    again = report.build(study, moved, np.random.default_rng(1), DRAWS)
    for a, b in zip(again.flow_rows, rep.flow_rows):
        assert a["sigma"] == pytest.approx(b["sigma"], rel=1e-12)
    for n0 in SIZES:
        assert again.flow_fits[n0]["sigma_yv"] == pytest.approx(
            rep.flow_fits[n0]["sigma_yv"], rel=1e-9
        )
        assert again.force_fits[n0]["sigma_yf"] == pytest.approx(
            rep.force_fits[n0]["sigma_yf"], rel=1e-9
        )


@settings(max_examples=3, deadline=None, database=None)
@given(st.sampled_from([0.5, 2.0, 3.0]))
def test_stresses_scale_through_the_report(built, scale):
    study, recs, rep = built
    s2, r2 = synthetic(scale)
    again = report.build(s2, r2, np.random.default_rng(1), DRAWS)
    for a, b in zip(again.flow_rows, rep.flow_rows):
        assert a["sigma"] == pytest.approx(scale * b["sigma"], rel=1e-9)
        assert a["sigma_se"] == pytest.approx(scale * b["sigma_se"], rel=1e-6)
    for n0 in SIZES:
        assert again.flow_fits[n0]["sigma_yv"] == pytest.approx(
            scale * rep.flow_fits[n0]["sigma_yv"], rel=1e-4
        )
        assert again.force_fits[n0]["sigma_half"] == pytest.approx(
            scale * rep.force_fits[n0]["sigma_half"], rel=1e-9
        )
    for a, b in zip(again.over_rows, rep.over_rows):
        assert a["delta"] == pytest.approx(b["delta"], rel=1e-9)


# ---- the size dependence over reports ----
@pytest.fixture(scope="module")
def report_dirs(built, tmp_path_factory):
    """One report directory per size (a later one winning), as the committed studies are."""
    study, recs, _ = built
    dirs = []
    for n0 in SIZES:
        d = tmp_path_factory.mktemp(f"N{n0}")
        mine = {k: x for k, x in recs.items() if x["N0"] == n0}
        report.write_tables(report.build(study, mine, np.random.default_rng(3), DRAWS), str(d))
        dirs.append(str(d))
    return dirs


def test_the_sizes_combined(report_dirs, tmp_path):
    rows = sizes.read_sizes(report_dirs)
    assert sorted(rows) == SIZES
    c = sizes.combine(rows)
    p, se = c.fits["v"]
    assert p[0] == pytest.approx(1.6e-4, abs=4 * se[0] + 3e-5)
    assert [what for what, _ in c.verdicts] == [
        "Σ_yf as reported",
        "Σ_yf as the half-flowing stress",
    ]
    text = sizes.markdown(c, "combined.png")
    assert text.startswith("| N0 | Σ_yv | Σ_yf (as reported) |")
    assert "\nΣ_yv: Σ_y∞ = " in text and "### Σ_yf as reported against Σ_yv" in text
    assert "Verdict on Σ_yf − Σ_yv → 0: the separate asymptotes differ by" in text
    assert "u_c/L_y ~ N0^(" in text and "weighted by the errors of ln u_c)" in text
    assert text.rstrip().endswith("](combined.png)")
    figures.draw_headline(c, str(tmp_path), "combined.png")
    assert os.path.getsize(tmp_path / "combined.png") > 10000


def test_too_few_sizes_or_a_missing_report_are_refused(report_dirs, tmp_path):
    with pytest.raises(sizes.SizesError, match="3 sizes; the fits need at least 4"):
        sizes.combine(sizes.read_sizes(report_dirs[:3]))
    with pytest.raises(sizes.SizesError, match="size.csv not found"):
        sizes.read_sizes([str(tmp_path)])


def test_the_verdict_and_the_fits_in_words():
    assert "not fitted" in "".join(sizes.verdict_lines("Σ_yf", None))
    ns = [32, 64, 128, 256, 512, 1024]
    rows = {n: dict(N0=n, sigma_yv=sigma_yv(n), sigma_yv_se=1e-6, sigma_yf=sigma_yf(n),
                    sigma_yf_se=1e-6, u_c=1e-3 / n, u_c_se=math.nan) for n in ns}  # fmt: skip
    c = sizes.combine(rows)
    assert (
        c.uc_slope is None
        and "no slope (it needs 2 sizes with finite u_c errors)" in sizes.markdown(c)
    )
    # Above N0 300 only two sizes: the 4 largest are fitted "over the largest sizes".
    assert "over the largest sizes (N0 128–1024)" in sizes.markdown(c)
    assert "f,half" not in c.data  # size.csv without the half-flowing columns


def test_the_headline_without_a_shared_asymptote(tmp_path):
    rows = {n: dict(N0=n, sigma_yv=sigma_yv(n), sigma_yv_se=1e-6, sigma_yf=math.nan,
                    sigma_yf_se=math.nan, u_c=math.nan) for n in [32, 64, 128, 256]}  # fmt: skip
    c = sizes.combine(rows)
    assert c.fits["f"] == (None, None) and dict(c.verdicts)["Σ_yf as reported"] is None
    assert "\nΣ_yf: measured at no size" in sizes.markdown(c)
    rows[32]["sigma_yf"], rows[32]["sigma_yf_se"] = 1e-3, 1e-5
    assert "\nΣ_yf: the fit failed (N0 32–32)" in sizes.markdown(sizes.combine(rows))
    figures.draw_headline(c, str(tmp_path), "h.png")
    assert os.path.getsize(tmp_path / "h.png") > 5000


def test_resolved_and_bars():
    assert figures.resolved(1.0, 0.1) and not figures.resolved(1.0, 0.6)
    assert not figures.resolved(None, 0.1) and not figures.resolved(1.0, None)
    assert figures.bar(None) == 0.0 and figures.bar(math.nan) == 0.0 and figures.bar(0.5) == 0.5
    assert math.isnan(figures.nan(None)) and figures.nan(0.1) == 0.1


def test_one_run_directory_drawn(tmp_path):
    d = tmp_path / "run"
    d.mkdir()
    (d / "summary.json").write_text(
        json.dumps({"status": "complete", "energy_budget": {"work": 1.0, "dissipated": -0.9}})
    )
    (d / "timeseries.csv").write_text(
        "step,time,strain,sigma,top_wall_stress,bottom_wall_stress,kinetic,potential\n"
        + "".join(f"{k},{k},{0.01 * k},1e-3,1e-3,1e-3,0.1,0.2\n" for k in range(10))
    )
    (d / "profiles.csv").write_text("y_center,vx_mean\n1,0.0\n2,0.1\n")
    figures.draw_run(str(d), str(tmp_path / "run.png"))
    assert os.path.getsize(tmp_path / "run.png") > 10000
    (d / "profiles.csv").unlink()
    (d / "summary.json").write_text("{}")
    figures.draw_run(str(d), str(tmp_path / "bare.png"))
    assert os.path.exists(tmp_path / "bare.png")
    with pytest.raises(FileNotFoundError, match="summary.json: no such file"):
        figures.draw_run(str(tmp_path), str(tmp_path / "x.png"))
    (d / "summary.json").write_text("{")
    with pytest.raises(ValueError, match="run/summary.json: not JSON"):
        figures.draw_run(str(d), str(tmp_path / "x.png"))
    (d / "summary.json").write_text("{}")
    (d / "timeseries.csv").write_text("step,time\n0,0\n")
    with pytest.raises(ValueError, match="run/timeseries.csv: no column 'strain'"):
        figures.draw_run(str(d), str(tmp_path / "x.png"))
    (d / "timeseries.csv").write_text("step,time\n0,x\n")
    with pytest.raises(ValueError, match="run/timeseries.csv: not a table of numbers"):
        figures.draw_run(str(d), str(tmp_path / "x.png"))
    assert not os.path.exists(tmp_path / "x.png")


REPORT_PY = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation", "paper", "report.py"
)


@pytest.mark.parametrize("rep", [None, "new/report"])
def test_a_refused_study_leaves_no_report_dir(tmp_path, rep):
    """report.py on a study directory whose records it refuses (study.json without cache keys):
    exit 2, one line, and no REPORT_DIR (it was created, empty, before the check)."""
    study = tmp_path / "study"
    study.mkdir()
    (study / "study.json").write_text(json.dumps({"source": ""}))
    cmd = [sys.executable, REPORT_PY, str(study)] + ([str(tmp_path / rep)] if rep else [])
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr
    assert "has no cache keys" in r.stderr
    assert os.listdir(study) == ["study.json"] and sorted(os.listdir(tmp_path)) == ["study"]
