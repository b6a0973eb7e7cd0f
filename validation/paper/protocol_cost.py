#!/usr/bin/python3
"""Error against CPU time of the paper's measurements (issue 14): for Σ_yv, Σ_yf and Δ, each
protocol knob's settings (realizations, window, t_max, dt) as (CPU seconds, statistical error,
systematic shift against the knob's reference setting), and the cheapest protocol for a target
error (granshear.paper.cost), from the records of studies that differ in one knob each
(studies/protocol256*.toml).

Writes OUT/error_vs_cpu.csv, .md (with the recommended protocol per quantity) and .png.
Exit status 0 written, 2 bad input (one line naming the file; nothing written).
usage: protocol_cost.py RECORDS.jsonl... [-o OUT]"""
import argparse
import os
import sys

from granshear.files import atomic_write
from granshear.paper import cost, figures
from granshear.paper.records import RecordError
from granshear.paper.report import csv_text


def refuse(why):
    print(f"protocol_cost.py: {why}", file=sys.stderr)
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
    ap.add_argument("records", nargs="+", metavar="RECORDS.jsonl")
    ap.add_argument("-o", "--out", help="where to write (default: the first records' directory)")
    ap.add_argument("--N0", type=int, default=256, help="the size compared (default 256)")
    a = ap.parse_args()
    out = a.out or os.path.dirname(os.path.abspath(a.records[0]))
    if not os.path.isdir(out):
        refuse(f"--out {out}: not a directory")
    try:
        studies = cost.load(a.records, a.N0)
    except RecordError as e:
        refuse(e)
    rows = cost.compute(studies)
    if not rows:
        refuse(f"{', '.join(a.records)}: the records hold no runs of N0 {a.N0} to compare")
    atomic_write(os.path.join(out, "error_vs_cpu.csv"), csv_text(rows))
    figures.draw_cost(rows, out)
    text = cost.markdown(rows, studies, a.records, out)
    atomic_write(os.path.join(out, "error_vs_cpu.md"), text)
    print(text)


if __name__ == "__main__":
    main()
