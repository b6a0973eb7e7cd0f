#!/usr/bin/python3
"""The sheared-scene part of the integrator study (issue 4; granshear.paper.integrators): a
flow-curve point (N0 ~ 256, u/L_y = 1e-3, transient strain 10, window strain 20) run with
velocity Verlet at several dt, from the same prepared packings (one per realization).

Direct (the first DIRECT realizations): each dt against a run at the smallest dt / 8: the bias
of the mean shear stress with its SE, the statistical error of one point, the RMS error of the
top-wall stress series, and the run time.

Extrapolation (FIT realizations, dt up to the stability bound): the ensemble mean Sigma(dt)
fitted as Sigma_0 + c dt and, as a check, with a dt^2 term; uncertainties by bootstrap over
realizations. The default dt is the largest tested dt whose bias bound |c| dt + 2 SE(c) dt stays
below 10% of one point's statistical error.

Writes sheared.csv, sheared_fit.csv and sheared.md. Exit status 2, one line and nothing written,
when GRANSHEAR is not an executable program or OUTPUT_DIR is not a directory (an existing file).
usage: sheared.py GRANSHEAR OUTPUT_DIR [DIRECT [FIT]]"""
import argparse
import os
import sys

from granshear.files import atomic_write
from granshear.lammps.runner import BadArguments, program_path
from granshear.paper import integrators
from granshear.paper.report import csv_text


def main():
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=__doc__.split("\n\n", 1)[1].split("\nusage:")[0],
    )
    ap.add_argument("binary", metavar="GRANSHEAR", help="the granshear binary")
    ap.add_argument(
        "out",
        metavar="OUTPUT_DIR",
        help="where to write the tables (runs in OUTPUT_DIR/sheared_runs)",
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
    a = ap.parse_args()
    try:
        program_path(a.binary)
        if os.path.exists(a.out) and not os.path.isdir(a.out):
            raise BadArguments(f"OUTPUT_DIR {a.out!r} is not a directory")
    except BadArguments as e:
        sys.stderr.write(f"sheared.py: {e}\n")
        sys.exit(2)
    fit_dts = integrators.stable(integrators.FIT_DTS)
    by = integrators.run_all(
        a.binary, os.path.join(a.out, "sheared_runs"), a.direct_n, a.fit_n, fit_dts
    )
    table = integrators.direct_rows(by, a.direct_n)
    atomic_write(os.path.join(a.out, "sheared.csv"), csv_text(table))
    fit = integrators.fit_rows(by, a.fit_n, fit_dts) if a.fit_n > 1 else None
    if fit:
        atomic_write(os.path.join(a.out, "sheared_fit.csv"), csv_text(fit[0]))
    text = integrators.markdown(by, a.direct_n, table, fit, a.fit_n)
    atomic_write(os.path.join(a.out, "sheared.md"), text)
    print(text, end="")


if __name__ == "__main__":
    main()
