#!/usr/bin/python3
"""Plots of the integrator study: error against run time (one panel per case, b = 0.0375 and
b = 1) from work_precision.csv (granshear.paper.integrators.draw_work_precision).
usage: plot.py OUTPUT_DIR"""
import argparse
import csv
import os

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
    with open(os.path.join(out, "work_precision.csv")) as f:
        rows = list(csv.DictReader(f))
    path = os.path.join(out, "work_precision.png")
    draw_work_precision(rows, path)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
