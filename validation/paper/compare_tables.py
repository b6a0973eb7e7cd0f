#!/usr/bin/python3
"""Checks one study report against another row by row within their combined errors (issue 14
§1b): after a change that moves every run by chaos (a new rounding), rerun the whole study at
HEAD, report it, and compare with the committed report, to see whether the stated errors cover
the spread. Bit-for-bit agreement is reproduce.py's check; this one is statistical.

For each table (flow_curve.csv Σ, constant_force.csv γ_s, size.csv Σ_yv and Σ_yf,
overshoot.csv Δ) and each row both reports hold with finite errors: z = (b − a) / √(se_a² +
se_b²). Prints every row with |z| > 2, the fraction of rows within |z| ≤ 1 and ≤ 2 (about 68%
and 95% when the errors are right), and a verdict: FAIL when some |z| > 4 or fewer than half the
rows lie within |z| ≤ 1 (errors that do not cover the spread), else PASS. Exit status 0 PASS,
1 FAIL, 2 bad input.
usage: compare_tables.py COMMITTED_REPORT_DIR NEW_REPORT_DIR"""
import argparse
import csv
import math
import os
import sys

TABLES = (
    ("flow_curve.csv", ("N0", "rate"), (("sigma", "sigma_se"),)),
    ("constant_force.csv", ("N0", "stress"), (("gamma_s", "gamma_s_se"),)),
    ("size.csv", ("N0",), (("sigma_yv", "sigma_yv_se"), ("sigma_yf", "sigma_yf_se"))),
    ("overshoot.csv", ("N0", "phi", "constraint"), (("delta", "delta_se"),)),
)


def read(d, name, key):
    path = os.path.join(d, name)
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        return {tuple(r[k] for k in key): r for r in csv.DictReader(f)}


def number(v):
    try:
        x = float(v)
    except (TypeError, ValueError):
        return math.nan
    return x


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
    ap.add_argument("a", metavar="COMMITTED_REPORT_DIR")
    ap.add_argument("b", metavar="NEW_REPORT_DIR")
    args = ap.parse_args()
    for d in (args.a, args.b):
        if not os.path.isdir(d):
            print(f"compare_tables.py: {d}: not a directory", file=sys.stderr)
            return 2
    zs = []
    for name, key, values in TABLES:
        a, b = read(args.a, name, key), read(args.b, name, key)
        if a is None or b is None:
            continue
        for k in sorted(set(a) & set(b)):
            for v, e in values:
                x, y = number(a[k][v]), number(b[k][v])
                se = math.hypot(number(a[k][e]), number(b[k][e]))
                if not (math.isfinite(x) and math.isfinite(y) and se > 0):
                    continue
                z = (y - x) / se
                zs.append(z)
                if abs(z) > 2:
                    where = ", ".join(f"{n} {w}" for n, w in zip(key, k))
                    print(f"{name} [{where}] {v}: {x:.4g} -> {y:.4g}, z = {z:+.1f}")
    if not zs:
        print("compare_tables.py: no row with errors in both reports", file=sys.stderr)
        return 2
    one = sum(abs(z) <= 1 for z in zs) / len(zs)
    two = sum(abs(z) <= 2 for z in zs) / len(zs)
    worst = max(abs(z) for z in zs)
    ok = worst <= 4 and one >= 0.5
    print(
        f"compare_tables.py: {'PASS' if ok else 'FAIL'}: {len(zs)} rows, {one:.0%} within 1 "
        f"combined error (68% expected), {two:.0%} within 2 (95%), largest |z| {worst:.1f}"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
