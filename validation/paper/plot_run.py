#!/usr/bin/python3
"""Draws one run directory (granshear run -o DIR): the bulk stress Σ and the two wall stresses
against strain, the time-averaged velocity profile, the energies against time and the energy
budget of summary.json (granshear.paper.figures.draw_run). Writes DIR/run.png (or -o FILE).
Units: stresses ε/σ², strain L_y, velocity σ/τ, y and lengths σ, energies ε.
Exit status 0 drawn, 2 bad input (a missing or malformed run file: one line, nothing written).
usage: plot_run.py DIR [-o FILE]"""
import argparse
import os
import sys

from granshear.paper.figures import draw_run


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
    ap.add_argument("dir", metavar="DIR", help="a run directory (granshear run -o DIR)")
    ap.add_argument("-o", "--output", metavar="FILE", help="the PNG to write (default DIR/run.png)")
    a = ap.parse_args()
    out = a.output or os.path.join(a.dir, "run.png")
    try:
        draw_run(a.dir, out)
    except (OSError, ValueError) as e:  # a missing or malformed run file
        print(f"plot_run.py: {' '.join(str(e).splitlines())}", file=sys.stderr)
        sys.exit(2)
    print(f"plot_run.py: wrote {out}")


if __name__ == "__main__":
    main()
