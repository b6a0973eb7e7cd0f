"""The sheared-scene part of the integrator study (issue 4; validation/work_precision): a
flow-curve point of the paper's study (N0 ~ 256, u/L_y = 1e-3, transient strain 10, window
strain 20) run with velocity Verlet at several dt from the same prepared packings (one per
realization), and the work-precision figure of the unsheared cases.

Direct (the first DIRECT realizations): each dt against a run at the smallest dt / 8. Per dt: the
bias of the mean shear stress (mean over realizations of Σ_dt − Σ_ref, with its SE), the
statistical error of one point (granshear's block-averaged SE of Σ, mean over realizations), the
RMS error of the top-wall stress series over t ≤ 25 τ (runs still correlated: it follows dt) and
over the first strain unit (chaos has decorrelated them: it no longer does), and the run time.

Extrapolation (FIT realizations, dt up to the stability bound, MODEL.md §3, as granshear's plan
states it): the ensemble mean Σ(dt) fitted as Σ_0 + c dt (velocity Verlet with half-step damping
is first order) and, as a check, with a dt² term; uncertainties by bootstrap over realizations
(the same packings serve every dt, so the means are correlated). The default dt is the largest
tested dt whose bias bound |c| dt + 2 SE(c) dt stays below 10% of one point's statistical error.
Stresses in ε/σ², times in τ, run times in seconds."""

import json
import math
import os
import random
import subprocess
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from granshear import scenes
from granshear.files import mean_se

from .records import series

DIRECT_DTS = [0.2, 0.1, 0.05, 0.025]
REF_DT = min(DIRECT_DTS) / 8
FIT_DTS = [0.5, 0.4, 0.3, 0.2, 0.1, 0.05, 0.025]
STRAIN, TRANSIENT, RATE = 30.0, 10.0, 1e-3
BOOTSTRAP = 2000
SEED = 12345


def scene(dt, seed):
    """The flow-curve point's scene at time step dt from packing seed `seed`."""
    # Samples every 0.5 τ whatever dt is, so series share their sample times.
    every = max(1, round(0.5 / dt))
    return {
        "packing": {"N0": 256, "seed": seed},
        "shear": {"rate": RATE},
        "run": {
            "strain": STRAIN,
            "average_from": TRANSIENT,
            "dt": dt,
            "sample_every": every,
            "progress": False,
        },
    }


def stable(dts, seed=1):
    """The dts within the stability bound granshear's plan states for this scene (MODEL.md §3;
    granshear refuses a scene above it)."""
    bound = scenes.plan(scene(min(dts), seed))["dt_bound"]
    return [dt for dt in dts if dt <= bound]


def prepare(binary, work, seed):
    path = os.path.join(work, f"prep{seed}.toml")
    scenes.write_scene(path, scene(0.05, seed))
    subprocess.run(
        [binary, "prepare", path, "-o", os.path.join(work, f"packing{seed}.data")],
        check=True,
        stdout=subprocess.DEVNULL,
    )


def run(binary, work, dt, seed):
    """(dt, seed, summary.json, {time: top-wall stress}) of one run (a rerun keeps a finished
    one)."""
    d = os.path.join(work, f"r{seed}_dt{dt:g}")
    if not os.path.exists(os.path.join(d, "summary.json")):
        path = d + ".toml"
        scenes.write_scene(path, scene(dt, seed))
        packing = os.path.join(work, f"packing{seed}.data")
        subprocess.run(
            [binary, "run", path, "--overwrite", "--from", packing, "-o", d],
            check=True,
            stdout=subprocess.DEVNULL,
        )
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    s = series(d, ["time", "top_wall_stress"])
    return dt, seed, summary, {round(float(t), 6): float(v) for t, v in zip(*s.values())}


def run_all(binary, work, direct_n, fit_n, fit_dts):
    """{(dt, seed): (summary, series)} of every run the study needs, prepared and run on all
    cores, longest first (cost ~ 1/dt)."""
    os.makedirs(work, exist_ok=True)
    seeds = range(1, max(direct_n, fit_n) + 1)
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        list(pool.map(lambda s: prepare(binary, work, s), seeds))
        jobs = {(dt, s) for s in range(1, direct_n + 1) for dt in DIRECT_DTS + [REF_DT]}
        jobs |= {(dt, s) for s in range(1, fit_n + 1) for dt in fit_dts}
        results = list(pool.map(lambda j: run(binary, work, *j), sorted(jobs, key=lambda j: j[0])))
    return {(dt, s): (summ, ser) for dt, s, summ, ser in results}


def sigma(by, dt, s):
    return by[(dt, s)][0]["means"]["sigma"]["mean"]


def seconds(by, dt, seeds):
    """The mean run time (s) at dt over the seeds."""
    return sum(by[(dt, s)][0]["performance"]["seconds"] for s in seeds) / len(seeds)


def direct_rows(by, direct_n):
    """One row per direct dt: bias against the reference dt, errors, series RMS, run time."""
    first_unit = 1.0 / RATE  # time to strain 1
    seeds = range(1, direct_n + 1)
    rows = []
    for dt in DIRECT_DTS:
        diffs, ses, series_err, early_err = [], [], [], []
        for s in seeds:
            summ, ser = by[(dt, s)]
            rser = by[(REF_DT, s)][1]
            diffs.append(sigma(by, dt, s) - sigma(by, REF_DT, s))
            ses.append(summ["means"]["sigma"]["error"])
            for limit, sink in ((first_unit, series_err), (25.0, early_err)):
                common = [t for t in ser if t in rser and t <= limit]
                sink.append(
                    math.sqrt(sum((ser[t] - rser[t]) ** 2 for t in common) / max(1, len(common)))
                )
        bias, bias_se = mean_se(diffs)
        se = mean_se(ses)[0]
        rows.append(
            dict(
                dt=dt,
                bias=bias,
                bias_se=bias_se,
                point_se=se,
                bias_over_se=bias / se,
                early_series_rms=mean_se(early_err)[0],
                series_rms=mean_se(series_err)[0],
                seconds=seconds(by, dt, seeds),
            )
        )
    return rows


def fit_rows(by, fit_n, fit_dts):
    """The extrapolation: (rows per dt, {degree: coefficients}, {degree: their errors}, one
    point's mean SE, the chosen dt or None)."""
    seeds = list(range(1, fit_n + 1))
    values = np.array([[sigma(by, dt, s) for dt in fit_dts] for s in seeds])  # realization x dt
    dts = np.array(fit_dts)
    point_se = mean_se(
        [by[(dt, s)][0]["means"]["sigma"]["error"] for dt in fit_dts for s in seeds]
    )[0]

    def fit(rows, degree):  # least squares on the ensemble means: [Σ_0, c_1, (c_2)]
        return np.polynomial.polynomial.polyfit(dts, rows.mean(axis=0), degree)

    rng = random.Random(SEED)
    boot = {1: [], 2: []}
    for _ in range(BOOTSTRAP):
        pick = values[[rng.randrange(fit_n) for _ in seeds]]
        for degree in boot:
            boot[degree].append(fit(pick, degree))
    coef = {d: fit(values, d) for d in boot}
    err = {d: np.std(np.array(boot[d]), axis=0, ddof=1) for d in boot}
    c, dc = coef[1][1], err[1][1]
    rows = []
    for j, dt in enumerate(fit_dts):
        mean, sem = mean_se(values[:, j])
        bound = (abs(c) + 2 * dc) * dt
        rows.append(
            dict(
                dt=dt,
                mean_sigma=mean,
                sem=sem,
                fitted_bias=c * dt,
                bias_bound=bound,
                bound_over_point_se=bound / point_se,
                seconds=seconds(by, dt, seeds),
            )
        )
    ok = [r["dt"] for r in rows if r["bound_over_point_se"] < 0.1]
    return rows, coef, err, point_se, max(ok) if ok else None


def markdown(by, direct_n, table, fit=None, fit_n=0):
    """sheared.md's text: the direct table, and the extrapolation when fitted."""
    seeds = range(1, direct_n + 1)
    md = [
        f"Direct: flow-curve point N0 ~ 256, u/L_y = {RATE:g}, window strain {TRANSIENT:g}-"
        f"{STRAIN:g}, {direct_n} realizations, reference dt = {REF_DT:g} "
        f"({seconds(by, REF_DT, seeds):.0f} s a run).\n",
        "| dt | bias of mean Sigma (± SE) | SE of one point | bias / SE "
        "| top-wall series RMS error, t <= 25 | same, strain <= 1 | run time (s) |",
        "|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in table:
        md.append(
            f"| {r['dt']:g} | {r['bias']:.2e} ± {r['bias_se']:.1e} | {r['point_se']:.2e} | "
            f"{r['bias_over_se']:.2f} | {r['early_series_rms']:.2e} | {r['series_rms']:.2e} | "
            f"{r['seconds']:.1f} |"
        )
    if fit is None:
        return "\n".join(md) + "\n"
    frows, coef, err, point_se, chosen = fit
    c, dc = coef[1][1], err[1][1]
    md += [
        "",
        f"Extrapolation: {fit_n} realizations at each dt (same packings), ensemble mean Sigma(dt) "
        f"fitted by least squares, errors by bootstrap over realizations ({BOOTSTRAP} resamples). "
        f"Mean SE of one point: {point_se:.2e}.",
        "",
        f"- linear: Sigma_0 = {coef[1][0]:.4e} ± {err[1][0]:.1e}, c = {c:.2e} ± {dc:.1e} (bias "
        f"= c dt)",
        f"- quadratic check: Sigma_0 = {coef[2][0]:.4e} ± {err[2][0]:.1e}, "
        f"c_1 = {coef[2][1]:.2e} ± {err[2][1]:.1e}, c_2 = {coef[2][2]:.2e} ± {err[2][2]:.1e}",
        "",
        "| dt | ensemble mean Sigma (± SE) | fitted bias c dt | bound (abs(c) + 2 SE(c)) dt "
        "| bound / SE of one point | run time (s) |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for r in frows:
        md.append(
            f"| {r['dt']:g} | {r['mean_sigma']:.4e} ± {r['sem']:.1e} | {r['fitted_bias']:.1e} | "
            f"{r['bias_bound']:.1e} | {r['bound_over_point_se']:.3f} | {r['seconds']:.1f} |"
        )
    md += [
        "",
        f"Largest tested dt with bound < 0.1 SE of one point: "
        f"{chosen if chosen is not None else 'none'}",
    ]
    return "\n".join(md) + "\n"


# ---- the work-precision figure of the unsheared cases (work_precision.csv) ----
MARKERS = {"velocity-verlet": "o", "rk4": "s", "gear5": "^"}


def draw_work_precision(rows, path):
    """Error against run time, one panel per case and damping b, from work_precision.csv's rows
    (dicts of strings), the CVODE reference time as a dotted line; written as the PNG path."""
    from .figures import pyplot

    plt = pyplot()
    cases = list(dict.fromkeys(r["case"] for r in rows))
    dampings = list(dict.fromkeys(r["damping"] for r in rows))
    fig, axes = plt.subplots(
        len(dampings), len(cases), figsize=(4 * len(cases), 3.6 * len(dampings)), squeeze=False
    )
    for j, case in enumerate(cases):
        for i, b in enumerate(dampings):
            ax = axes[i][j]
            points, cvode = defaultdict(list), None
            for r in rows:
                if r["case"] == case and r["damping"] == b:
                    points[r["integrator"]].append(
                        (float(r["seconds"]), float(r["error"]), float(r["dt"]))
                    )
                    cvode = float(r["cvode_seconds"])
            for name, pts in points.items():
                pts.sort()
                ax.loglog(
                    [p[0] for p in pts],
                    [max(p[1], 1e-16) for p in pts],
                    marker=MARKERS.get(name, "x"),
                    label=name,
                )
            if cvode:
                ax.axvline(cvode, color="grey", ls=":", label="CVODE reference time")
            ax.set_title(f"{case}, b = {b}", fontsize=9)
            ax.set_xlabel("run time per solve (s)")
            ax.set_ylabel("max position error at T")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
