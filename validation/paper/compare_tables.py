#!/usr/bin/python3
"""Checks one study report against another row by row within their combined errors (issue 14
§1b): after a change that moves every run by chaos (a new rounding), rerun the whole study at
HEAD, report it, and compare with the committed report, to see whether the stated errors cover
the spread. Bit-for-bit agreement is reproduce.py's check; this one is statistical.

For each table (flow_curve.csv Σ, constant_force.csv γ_s, size.csv Σ_yv and Σ_yf,
overshoot.csv Δ) and each row both reports hold with finite errors: z = (b − a) / √(se_a² +
se_b²) (granshear.paper.report.compare). Prints every row with |z| > 2, the fraction of rows
within |z| ≤ 1 and ≤ 2 (about 68% and 95% when the errors are right), and a verdict: FAIL when
some |z| > 4 or fewer than half the rows lie within |z| ≤ 1, else PASS. Exit status 0 PASS,
1 FAIL, 2 bad input.
usage: compare_tables.py COMMITTED_REPORT_DIR NEW_REPORT_DIR"""
import argparse
import os
import sys

from granshear.paper.report import compare, judged


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
    ap.add_argument("a", metavar="COMMITTED_REPORT_DIR")
    ap.add_argument("b", metavar="NEW_REPORT_DIR")
    args = ap.parse_args()
    for d in (args.a, args.b):
        if not os.path.isdir(d):
            print(f"compare_tables.py: {d}: not a directory", file=sys.stderr)
            return 2
    rows = compare(args.a, args.b)
    for name, where, v, x, y, z in rows:
        if abs(z) > 2:
            print(f"{name} [{where}] {v}: {x:.4g} -> {y:.4g}, z = {z:+.1f}")
    if not rows:
        print("compare_tables.py: no row with errors in both reports", file=sys.stderr)
        return 2
    ok, line = judged([z for *_, z in rows])
    print(f"compare_tables.py: {line}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
