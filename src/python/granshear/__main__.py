"""python3 -m granshear check STATE [SCENE] [options]: `granshear check` from Python, with the
command's options, table, JSON, JUnit and exit codes (0 agree, 1 disagree, 2 not judged).
STATE may also be a HOOMD-blue GSD file (.gsd) or extended XYZ as ASE writes it (.xyz): then
--role ROLE=NAME,... maps type names (or symbols) to roles and --walled opens a GSD box's y.
usage: python3 -m granshear check STATE [SCENE] [--forces CSV] [--values FILE]
       [--value Q=[-]COL ...] [--role ROLE=T,.. ...] [--roles-by-y] [--half-step-dt DT]
       [--tol CLASS=FACTOR ...] [--reference-max N] [--json FILE] [--junit FILE]"""

import argparse
import sys

from . import BadInput, _core, check, formats


def parser():
    ap = argparse.ArgumentParser(prog="python3 -m granshear", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check", help="judge another code's answers (see `granshear check --help`)")
    c.add_argument("state", help="LAMMPS dump (frames) or data file")
    c.add_argument("scene", nargs="?", default="", help="scene (default: the embedded one)")
    c.add_argument("--forces", default="", help="CSV id,fx,fy of the other code (data files)")
    c.add_argument("--values", default="", help="table of scalar quantities per frame")
    c.add_argument("--value", action="append", default=[], help="QUANTITY=[-]COLUMN")
    c.add_argument("--role", action="append", default=[], help="ROLE=TYPE,... (bulk, bottom, top)")
    c.add_argument("--roles-by-y", action="store_true", help="boundary walls by height")
    c.add_argument("--walled", action="store_true", help="a GSD box's y is open (walls)")
    c.add_argument("--half-step-dt", type=float, default=0.0, help="rebuild half-step velocities")
    c.add_argument("--tol", action="append", default=[], help="CLASS=FACTOR")
    c.add_argument("--reference-max", type=int, default=5000, help="reference engine's limit")
    c.add_argument("--json", default="", help="write the verdict as JSON ('-': stdout)")
    c.add_argument("--junit", default="", help="write the verdict as JUnit XML")
    return ap


def main(argv=None):
    a = parser().parse_args(argv)
    inputs = [x for x in (a.state, a.scene, a.forces, a.values) if x]
    try:  # outputs first: refused before anything is read, as the command does
        for out in (a.json, a.junit):
            if out:
                _core.check_output_path(out, inputs)
        if a.json and a.json == a.junit:
            raise ValueError("--json and --junit name the same file")
    except ValueError as e:
        print(f"granshear check: {e}", file=sys.stderr)
        return 2
    if a.state.endswith((".gsd", ".xyz", ".extxyz")):
        try:
            names = {
                n: r for item in a.role for r, _, ns in [item.partition("=")] for n in ns.split(",")
            }
            kw = dict(walled=a.walled) if a.state.endswith(".gsd") else {}
            frames = formats.read(a.state, roles=names or None, **kw)
        except (BadInput, OSError, KeyError, ValueError) as e:
            print(f"granshear check: {a.state}: {e}", file=sys.stderr)
            return 2
        v = check(
            scene=a.scene,
            frames=frames,
            half_step_dt=a.half_step_dt,
            tol=a.tol,
            reference_max=a.reference_max,
        )
        return report(a, v)
    return report(
        a,
        check(
            a.state,
            a.scene,
            forces=a.forces,
            values=a.values,
            value=a.value,
            role=a.role,
            roles_by_y=a.roles_by_y,
            half_step_dt=a.half_step_dt,
            tol=a.tol,
            reference_max=a.reference_max,
        ),
    )


def report(a, v):
    """The verdict's table, JSON and JUnit where asked; the exit code."""
    if v.error:
        print(f"granshear check: {v.error}", file=sys.stderr)
    print(v.table, end="", file=sys.stderr if a.json == "-" else sys.stdout)
    try:
        if a.json:
            _core.write_output(a.json, v.json_text)
        if a.junit:
            _core.write_output(a.junit, v.junit)
    except ValueError as e:
        print(f"granshear check: {e}", file=sys.stderr)
        return 2
    return v.exit_code


if __name__ == "__main__":
    sys.exit(main())
