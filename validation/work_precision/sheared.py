#!/usr/bin/python3
"""The sheared-scene part of the integrator study (issue 4): a flow-curve point (N0 ~ 256,
u/L_y = 1e-3, transient strain 10, window strain 20) run with velocity Verlet at several dt,
from the same prepared packings (one per realization). Two parts:

Direct (the first DIRECT realizations): each dt against a run at the smallest dt / 8. Per dt: the
bias of the mean shear stress (mean over realizations of Sigma_dt - Sigma_ref, with its SE), the
statistical error of one point (block-averaged SE of Sigma, mean over realizations), the RMS error
of the top-wall stress series over t <= 25 tau (runs still correlated: it follows dt) and over the
first strain unit (chaos has decorrelated them: it no longer does), and the run time.

Extrapolation (FIT realizations, dt up to the stability bound): the direct bias at dt = 0.05 is far
below what any affordable ensemble resolves, so the ensemble mean Sigma(dt) is fitted as
Sigma_0 + c dt (velocity Verlet with half-step damping is first order) and, as a check, with a dt^2
term; uncertainties by bootstrap over realizations (the same packings serve every dt, so the means
are correlated). The default dt is the largest tested dt whose bias bound |c| dt + 2 SE(c) dt stays
below 10% of one point's statistical error.

Writes sheared.csv, sheared_fit.csv and sheared.md.
usage: sheared.py GRANSHEAR OUTPUT_DIR [DIRECT [FIT]]"""
import argparse
import csv
import json
import math
import os
import random
import subprocess
from concurrent.futures import ThreadPoolExecutor

import numpy as np

ap = argparse.ArgumentParser(
    description=__doc__.split("\n\n")[0],
    formatter_class=argparse.RawDescriptionHelpFormatter,
    epilog=__doc__.split("\n\n", 1)[1].split("\nusage:")[0],
)
ap.add_argument("binary", metavar="GRANSHEAR", help="the granshear binary")
ap.add_argument(
    "out", metavar="OUTPUT_DIR", help="where to write the tables (runs in OUTPUT_DIR/sheared_runs)"
)
ap.add_argument(
    "direct_n",
    metavar="DIRECT",
    type=int,
    nargs="?",
    default=6,
    help="realizations of the direct comparison (default 6)",
)
ap.add_argument(
    "fit_n",
    metavar="FIT",
    type=int,
    nargs="?",
    default=0,
    help="realizations of the extrapolation fit (default 0: none)",
)
args = ap.parse_args()
binary, out, direct_n, fit_n = args.binary, args.out, args.direct_n, args.fit_n
direct_dts = [0.2, 0.1, 0.05, 0.025]
ref_dt = min(direct_dts) / 8
fit_dts = [0.5, 0.4, 0.3, 0.2, 0.1, 0.05, 0.025]  # SPEC §3 bound here: 0.541
strain, transient, u_over_ly = 30.0, 10.0, 1e-3
work = os.path.join(out, "sheared_runs")
os.makedirs(work, exist_ok=True)


def scene(dt, seed):
    # Samples every 0.5 tau whatever dt is, so series share their sample times.
    every = max(1, round(0.5 / dt))
    return (
        f"[packing]\nN0 = 256\nseed = {seed}\n[shear]\nrate = {u_over_ly:g}\n"
        f"[run]\nstrain = {strain}\naverage_from = {transient}\ndt = {dt}\n"
        f"sample_every = {every}\nprogress = false\n"
    )


def prepare(seed):
    path = os.path.join(work, f"prep{seed}.toml")
    with open(path, "w") as f:
        f.write(scene(0.05, seed))
    subprocess.run(
        [binary, "prepare", path, "-o", os.path.join(work, f"packing{seed}.data")],
        check=True,
        stdout=subprocess.DEVNULL,
    )


def run(dt, seed):
    d = os.path.join(work, f"r{seed}_dt{dt:g}")
    if not os.path.exists(os.path.join(d, "summary.json")):  # a rerun keeps finished runs
        path = d + ".toml"
        with open(path, "w") as f:
            f.write(scene(dt, seed))
        packing = os.path.join(work, f"packing{seed}.data")
        subprocess.run(
            [binary, "run", path, "--overwrite", "--from", packing, "-o", d],
            check=True,
            stdout=subprocess.DEVNULL,
        )
    summary = json.load(open(os.path.join(d, "summary.json")))
    rows = list(csv.DictReader(open(os.path.join(d, "timeseries.csv"))))
    series = {round(float(r["time"]), 6): float(r["top_wall_stress"]) for r in rows}
    return dt, seed, summary, series


seeds = range(1, max(direct_n, fit_n) + 1)
with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
    list(pool.map(prepare, seeds))
    jobs = {(dt, s) for s in range(1, direct_n + 1) for dt in direct_dts + [ref_dt]}
    jobs |= {(dt, s) for s in range(1, fit_n + 1) for dt in fit_dts}
    # Longest first (cost ~ 1/dt) keeps both cores busy to the end.
    results = list(pool.map(lambda j: run(*j), sorted(jobs, key=lambda j: j[0])))
by = {(dt, s): (summ, ser) for dt, s, summ, ser in results}


def sigma(dt, s):
    return by[(dt, s)][0]["means"]["sigma"]["mean"]


def seconds(dt, seeds):
    return sum(by[(dt, s)][0]["performance"]["seconds"] for s in seeds) / len(seeds)


first_unit = 1.0 / u_over_ly  # time to strain 1
table = []
for dt in direct_dts:
    diffs, ses, series_err, early_err = [], [], [], []
    for s in range(1, direct_n + 1):
        summ, ser = by[(dt, s)]
        rser = by[(ref_dt, s)][1]
        diffs.append(sigma(dt, s) - sigma(ref_dt, s))
        ses.append(summ["means"]["sigma"]["error"])
        for limit, sink in ((first_unit, series_err), (25.0, early_err)):
            common = [t for t in ser if t in rser and t <= limit]
            sink.append(
                math.sqrt(sum((ser[t] - rser[t]) ** 2 for t in common) / max(1, len(common)))
            )
    n = len(diffs)
    bias = sum(diffs) / n
    bias_se = (
        math.sqrt(sum((x - bias) ** 2 for x in diffs) / (n - 1) / n) if n > 1 else float("nan")
    )
    se = sum(ses) / n
    table.append(
        dict(
            dt=dt,
            bias=bias,
            bias_se=bias_se,
            point_se=se,
            bias_over_se=bias / se,
            early_series_rms=sum(early_err) / n,
            series_rms=sum(series_err) / n,
            seconds=seconds(dt, range(1, direct_n + 1)),
        )
    )

with open(os.path.join(out, "sheared.csv"), "w") as f:
    w = csv.DictWriter(f, fieldnames=list(table[0]))
    w.writeheader()
    w.writerows(table)
md = [
    f"Direct: flow-curve point N0 ~ 256, u/L_y = {u_over_ly:g}, window strain {transient:g}-{strain:g}, "
    f"{direct_n} realizations, reference dt = {ref_dt:g} ({seconds(ref_dt, range(1, direct_n + 1)):.0f} s a run).\n",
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

if fit_n > 1:
    fseeds = list(range(1, fit_n + 1))
    values = np.array([[sigma(dt, s) for dt in fit_dts] for s in fseeds])  # realization x dt
    dts = np.array(fit_dts)
    point_se = float(
        np.mean([by[(dt, s)][0]["means"]["sigma"]["error"] for dt in fit_dts for s in fseeds])
    )

    def fit(rows, degree):
        # Least squares on the ensemble means; returns [Sigma_0, c_1, (c_2)].
        return np.polynomial.polynomial.polyfit(dts, rows.mean(axis=0), degree)

    rng = random.Random(12345)
    boot = {1: [], 2: []}
    for _ in range(2000):
        pick = values[[rng.randrange(fit_n) for _ in fseeds]]
        for degree in boot:
            boot[degree].append(fit(pick, degree))
    coef = {d: fit(values, d) for d in boot}
    err = {d: np.std(np.array(boot[d]), axis=0, ddof=1) for d in boot}
    c, dc = coef[1][1], err[1][1]
    frows = []
    for j, dt in enumerate(fit_dts):
        mean = values[:, j].mean()
        sem = values[:, j].std(ddof=1) / math.sqrt(fit_n)
        bound = (abs(c) + 2 * dc) * dt
        frows.append(
            dict(
                dt=dt,
                mean_sigma=mean,
                sem=sem,
                fitted_bias=c * dt,
                bias_bound=bound,
                bound_over_point_se=bound / point_se,
                seconds=seconds(dt, fseeds),
            )
        )
    ok = [r["dt"] for r in frows if r["bound_over_point_se"] < 0.1]
    chosen = max(ok) if ok else None
    with open(os.path.join(out, "sheared_fit.csv"), "w") as f:
        w = csv.DictWriter(f, fieldnames=list(frows[0]))
        w.writeheader()
        w.writerows(frows)
    md += [
        "",
        f"Extrapolation: {fit_n} realizations at each dt (same packings), ensemble mean Sigma(dt) "
        f"fitted by least squares, errors by bootstrap over realizations (2000 resamples). "
        f"Mean SE of one point: {point_se:.2e}.",
        "",
        f"- linear: Sigma_0 = {coef[1][0]:.4e} ± {err[1][0]:.1e}, c = {c:.2e} ± {dc:.1e} (bias = c dt)",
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

with open(os.path.join(out, "sheared.md"), "w") as f:
    f.write("\n".join(md) + "\n")
print("\n".join(md))
