#!/usr/bin/python3
"""The sheared-scene part of the integrator study (issue 4): a flow-curve point (N0 ~ 256,
u/L_y = 1e-3, transient strain 10, window strain 20) run with velocity Verlet at several dt
and at the smallest dt / 8, from the same prepared packings (one per realization).

For each dt it reports: the systematic error of the mean shear stress (mean over realizations of
Sigma_dt - Sigma_ref, with its standard error), the statistical error of one point (block-averaged
SE of Sigma, mean over realizations), the RMS error of the top-wall stress series over t <= 25 tau
(while the runs are still correlated: it follows dt) and over the first strain unit (by then
chaos has decorrelated them: it no longer depends on dt), and the run time. Writes sheared.csv and
sheared.md. usage: sheared.py GRANSHEAR OUTPUT_DIR [realizations] [dt ...]"""
import csv
import json
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

binary, out = sys.argv[1], sys.argv[2]
realizations = int(sys.argv[3]) if len(sys.argv) > 3 else 4
dts = [float(x) for x in sys.argv[4:]] or [0.2, 0.1, 0.05, 0.025]
ref_dt = min(dts) / 8
strain, transient = 30.0, 10.0
work = os.path.join(out, "sheared_runs")
os.makedirs(work, exist_ok=True)


def scene(dt, seed):
    # Samples every 0.5 tau whatever dt is, so series share their sample times.
    every = max(1, round(0.5 / dt))
    return (f"[packing]\nN0 = 256\nseed = {seed}\n[shear]\nrate = 1e-3\n"
            f"[run]\nstrain = {strain}\naverage_from = {transient}\ndt = {dt}\n"
            f"sample_every = {every}\nprogress = false\n")


def run(dt, seed):
    d = os.path.join(work, f"r{seed}_dt{dt:g}")
    path = d + ".toml"
    with open(path, "w") as f:
        f.write(scene(dt, seed))
    packing = os.path.join(work, f"packing{seed}.data")
    subprocess.run([binary, "run", path, "--from", packing, "-o", d], check=True,
                   stdout=subprocess.DEVNULL)
    summary = json.load(open(os.path.join(d, "summary.json")))
    rows = list(csv.DictReader(open(os.path.join(d, "timeseries.csv"))))
    series = {round(float(r["time"]), 6): float(r["top_wall_stress"]) for r in rows}
    return dt, seed, summary, series


for seed in range(1, realizations + 1):
    path = os.path.join(work, f"prep{seed}.toml")
    with open(path, "w") as f:
        f.write(scene(0.05, seed))
    subprocess.run([binary, "prepare", path, "-o", os.path.join(work, f"packing{seed}.data")],
                   check=True, stdout=subprocess.DEVNULL)

jobs = [(dt, s) for s in range(1, realizations + 1) for dt in dts + [ref_dt]]
with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
    results = list(pool.map(lambda j: run(*j), jobs))
by = {(dt, s): (summ, ser) for dt, s, summ, ser in results}

u_over_ly = 1e-3
first_unit = 1.0 / u_over_ly  # time to strain 1
table = []
for dt in dts:
    diffs, ses, series_err, early_err, seconds = [], [], [], [], []
    for s in range(1, realizations + 1):
        summ, ser = by[(dt, s)]
        rsumm, rser = by[(ref_dt, s)]
        diffs.append(summ["means"]["sigma"]["mean"] - rsumm["means"]["sigma"]["mean"])
        ses.append(summ["means"]["sigma"]["error"])
        for limit, sink in ((first_unit, series_err), (25.0, early_err)):
            common = [t for t in ser if t in rser and t <= limit]
            sink.append(math.sqrt(sum((ser[t] - rser[t]) ** 2 for t in common) / max(1, len(common))))
        seconds.append(summ["performance"]["seconds"])
    n = len(diffs)
    bias = sum(diffs) / n
    bias_se = math.sqrt(sum((x - bias) ** 2 for x in diffs) / (n - 1) / n) if n > 1 else float("nan")
    se = sum(ses) / n
    table.append(dict(dt=dt, bias=bias, bias_se=bias_se, point_se=se,
                      bias_over_se=bias / se, early_series_rms=sum(early_err) / n,
                      series_rms=sum(series_err) / n,
                      seconds=sum(seconds) / n))
ref_seconds = sum(by[(ref_dt, s)][0]["performance"]["seconds"] for s in range(1, realizations + 1)) / realizations

with open(os.path.join(out, "sheared.csv"), "w") as f:
    w = csv.DictWriter(f, fieldnames=list(table[0]))
    w.writeheader()
    w.writerows(table)
with open(os.path.join(out, "sheared.md"), "w") as f:
    f.write(f"Flow-curve point N0 ~ 256, u/L_y = 1e-3, window strain {transient:g}-{strain:g}, "
            f"{realizations} realizations, reference dt = {ref_dt:g} ({ref_seconds:.0f} s a run).\n\n")
    f.write("| dt | bias of mean Sigma (± SE) | SE of one point | bias / SE | top-wall series RMS error, t <= 25 | same, strain <= 1 | run time (s) |\n")
    f.write("|---:|---:|---:|---:|---:|---:|---:|\n")
    for r in table:
        f.write(f"| {r['dt']:g} | {r['bias']:.2e} ± {r['bias_se']:.1e} | {r['point_se']:.2e} | "
                f"{r['bias_over_se']:.2f} | {r['early_series_rms']:.2e} | {r['series_rms']:.2e} | "
                f"{r['seconds']:.1f} |\n")
print(open(os.path.join(out, "sheared.md")).read())
