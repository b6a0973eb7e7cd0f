#!/usr/bin/python3
"""Size dependence across several reported studies (report.py fits one study at a time): reads
each REPORT_DIR/size.csv (a later directory wins a size both hold) and fits
Σ_y = Σ_y∞ + B N0^(−η) to Σ_yf and to Σ_yv apart and with one shared Σ_y∞ (analysis.py;
standard errors as weights, parameter errors from the fit's covariance), compares the two by
AIC, and states the verdict on the paper's "Σ_yf − Σ_yv → 0": the difference of the separate
asymptotes with its error, and which model the AIC prefers. Also the slope of log u_c against
log N0. Writes markdown on stdout.
usage: combine_sizes.py REPORT_DIR [REPORT_DIR ...]"""
import argparse
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analysis as A  # noqa: E402


def main():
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
        with open(path) as f:
            for r in csv.DictReader(f):
                rows[int(r["N0"])] = {k: float(v) for k, v in r.items()}
    if len(rows) < 4:
        sys.exit(f"combine_sizes.py: {len(rows)} sizes; the fits need at least 4")
    sizes = sorted(rows)
    print("| N0 | Σ_yv | Σ_yf (as reported) | Σ_yf (half flowing) | u_c/L_y |")
    print("|---:|---:|---:|---:|---:|")
    for n in sizes:
        r = rows[n]
        half = r.get("sigma_half", math.nan), r.get("sigma_half_se", math.nan)
        print(
            f"| {n} | {r['sigma_yv']:.3e} ± {r['sigma_yv_se']:.1e} | {r['sigma_yf']:.3e} ± "
            f"{r['sigma_yf_se']:.1e} | {half[0]:.3e} ± {half[1]:.1e} | {r['u_c']:.2e} |"
        )
    data = {}
    named = (("sigma_yf", "f"), ("sigma_half", "f,half"), ("sigma_yv", "v"))
    for key, name in named:
        if not all(key in rows[n] for n in sizes):
            continue  # a size.csv written before the column existed
        use = [n for n in sizes if not math.isnan(rows[n][key])]
        data[name] = (
            np.array(use, float),
            np.array([rows[n][key] for n in use]),
            np.array([max(rows[n][key + "_se"], 1e-9) for n in use]),
        )
        p, s = A.fit_size(*data[name])
        if p is None:
            print(f"\nΣ_y{name}: the fit failed (N0 {use[0]}–{use[-1]})")
            continue
        print(
            f"\nΣ_y{name}: Σ_y∞ = {p[0]:.3e} ± {s[0]:.1e}, B_{name} = {p[1]:.3g} ± {s[1]:.2g}, "
            f"η_{name} = {p[2]:.3g} ± {s[2]:.2g} (N0 {use[0]}–{use[-1]}, "
            f"χ² = {A.chi2(A.size_model, p, *data[name]):.1f} over {len(use)} sizes)"
        )
        # The paper fits η over N0 > 300; with fewer than 4 such sizes, over the 4 largest.
        large = [k for k, n in enumerate(use) if n > 300]
        large = large if len(large) >= 4 else list(range(len(use)))[-4:]
        if len(large) < len(use):
            sub = tuple(v[large] for v in data[name])
            q, e = A.fit_size(*sub)
            if q is not None:
                print(
                    f"\nΣ_y{name} over the largest sizes (N0 {use[large[0]]}–{use[-1]}): Σ_y∞ = "
                    f"{q[0]:.3e} ± {e[0]:.1e}, η_{name} = {q[2]:.3g} ± {e[2]:.2g} "
                    f"(χ² = {A.chi2(A.size_model, q, *sub):.1f} over {len(large)} sizes)"
                )
    for f_name, what in (("f", "Σ_yf as reported"), ("f,half", "Σ_yf as the half-flowing stress")):
        if f_name in data:
            verdict(A.compare_asymptotes(data[f_name], data["v"]), what)
    # The same comparison over N0 > 300 alone (the paper's range for η), where both yield
    # stresses have at least 4 sizes.
    big = {k: tuple(v[d[0] > 300] for v in d) for k, d in data.items()}
    if "f" in big and "v" in big and min(len(big["f"][0]), len(big["v"][0])) >= 4:
        verdict(A.compare_asymptotes(big["f"], big["v"]), "Σ_yf as reported, N0 > 300,")
    uc = [(n, rows[n]["u_c"], rows[n].get("u_c_se", math.nan)) for n in sizes if rows[n]["u_c"] > 0]
    if len(uc) >= 2:
        x, y = np.log([a for a, _, _ in uc]), np.log([b for _, b, _ in uc])
        rel = np.array([e / b for _, b, e in uc])
        if len(uc) >= 3 and np.all(np.isfinite(rel) & (rel > 0)):
            # Weighted by the bootstrap errors of ln u_c (report.py), with the fit's error.
            p, cov = np.polyfit(x, y, 1, w=1 / rel, cov="unscaled")
            print(
                f"\nu_c/L_y ~ N0^({p[0]:.3g} ± {math.sqrt(cov[0][0]):.2g}) (N0 {uc[0][0]}–{uc[-1][0]}, "
                f"weighted by the errors of ln u_c; unweighted {np.polyfit(x, y, 1)[0]:.3g})"
            )
        else:
            slope = np.polyfit(x, y, 1)[0]
            print(f"\nu_c/L_y ~ N0^{slope:.3g} (N0 {uc[0][0]}–{uc[-1][0]})")


def verdict(c, what):
    """The shared-asymptote comparison of Σ_yf (as `what`) with Σ_yv, in words."""
    print(f"\n### {what} against Σ_yv")
    if c is None:
        print("\nShared Σ_y∞: not fitted (each yield stress needs a fit over at least 4 sizes)")
    else:
        sh, ap_ = c["shared"], c["apart"]
        d, de = c["difference"]
        print(
            f"\nShared Σ_y∞ = {sh['p'][0]:.3e} ± {sh['se'][0]:.1e} (η_f {sh['p'][2]:.3g}, "
            f"η_v {sh['p'][4]:.3g}): χ² {sh['chi2']:.1f}, AIC {sh['aic']:.1f}; apart: χ² "
            f"{ap_['chi2']:.1f}, AIC {ap_['aic']:.1f}.\n\nVerdict on Σ_yf − Σ_yv → 0: the "
            f"separate asymptotes differ by {d:.2e} ± {de:.1e} ({d / de:.1f} standard errors); "
            f"the AIC prefers {'one shared' if c['prefers'] == 'shared' else 'two separate'} "
            f"asymptote{'' if c['prefers'] == 'shared' else 's'} (ΔAIC = "
            f"{ap_['aic'] - sh['aic']:+.1f}, positive favouring the shared one)."
        )


if __name__ == "__main__":
    main()
