#!/usr/bin/python3
"""Plots of the integrator study: error against run time (one panel per case, b = 0.0375 and
b = 1) from work_precision.csv (granshear.paper.integrators.draw_work_precision).
Exit status 0 drawn, 2 a missing or malformed work_precision.csv (one line naming it).
usage: plot.py OUTPUT_DIR"""
import argparse
import csv
import os
import sys

from granshear.paper.integrators import draw_work_precision


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
    ap.add_argument(
        "out",
        metavar="OUTPUT_DIR",
        nargs="?",
        default=".",
        help="the study's output directory, holding work_precision.csv (default: .)",
    )
    out = ap.parse_args().out
    table = os.path.join(out, "work_precision.csv")
    try:
        with open(table) as f:
            rows = list(csv.DictReader(f))
        if not rows:
            raise ValueError("no rows")
        path = os.path.join(out, "work_precision.png")
        draw_work_precision(rows, path)
    except (OSError, ValueError, KeyError) as e:
        why = f"no column {e}" if isinstance(e, KeyError) else getattr(e, "strerror", None) or e
        print(f"plot.py: {table}: cannot plot it: {why}", file=sys.stderr)
        sys.exit(2)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
