#!/usr/bin/python3
"""Size dependence across several reported studies (report.py fits one study at a time): reads
each REPORT_DIR/size.csv and fits Σ_y − Σ_y∞ = B N0^(−η) to Σ_yf and to Σ_yv (standard errors as
weights; parameter errors from the fit's covariance), and the slope of log u_c against log N0.
usage: combine_sizes.py REPORT_DIR [REPORT_DIR ...]"""
import argparse
import csv
import math
import os
import sys

import numpy as np
from scipy.optimize import curve_fit


def model(n, sinf, b, eta):
    return sinf + b * n ** (-eta)


ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
ap.add_argument(
    "report_dirs",
    metavar="REPORT_DIR",
    nargs="*",
    help="a study's report directory (report.py's output, holding size.csv)",
)
args = ap.parse_args()
rows = {}
for d in args.report_dirs:
    path = os.path.join(d, "size.csv")
    if not os.path.exists(path):
        sys.exit(f"combine_sizes.py: {path} not found (run report.py on that study first)")
    for r in csv.DictReader(open(path)):
        rows[int(r["N0"])] = {k: float(v) for k, v in r.items()}  # a later study wins a size
if len(rows) < 4:
    sys.exit(f"combine_sizes.py: {len(rows)} sizes; the fits need at least 4")
sizes = sorted(rows)
print("| N0 | Σ_yv | Σ_yf | u_c/L_y |\n|---:|---:|---:|---:|")
for n in sizes:
    r = rows[n]
    print(
        f"| {n} | {r['sigma_yv']:.3e} ± {r['sigma_yv_se']:.1e} | {r['sigma_yf']:.3e} ± "
        f"{r['sigma_yf_se']:.1e} | {r['u_c']:.2e} |"
    )
for key, name in (("sigma_yf", "f"), ("sigma_yv", "v")):
    use = [n for n in sizes if not math.isnan(rows[n][key])]
    x = np.array(use, float)
    y = np.array([rows[n][key] for n in use])
    e = np.array([max(rows[n][key + "_se"], 1e-9) for n in use])
    p, c = curve_fit(
        model,
        x,
        y,
        p0=(0.8 * y.min(), 0.05, 0.8),
        sigma=e,
        absolute_sigma=True,
        bounds=([0, 0, 0.05], [1, 100, 5]),
        maxfev=20000,
    )
    s = np.sqrt(np.diag(c))
    print(
        f"\nΣ_y{name}: Σ_y∞ = {p[0]:.3e} ± {s[0]:.1e}, B_{name} = {p[1]:.3g} ± {s[1]:.2g}, "
        f"η_{name} = {p[2]:.3g} ± {s[2]:.2g} (N0 {use[0]}–{use[-1]})"
    )
uc = [(n, rows[n]["u_c"]) for n in sizes if rows[n]["u_c"] > 0]
if len(uc) >= 2:
    slope = np.polyfit(np.log([a for a, _ in uc]), np.log([b for _, b in uc]), 1)[0]
    print(f"\nu_c/L_y ~ N0^{slope:.3g} (N0 {uc[0][0]}–{uc[-1][0]})")
