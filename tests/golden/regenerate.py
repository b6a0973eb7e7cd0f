#!/usr/bin/python3
"""Regenerates granshear's golden reference data (tests/golden/): named states as granshear data
files, and per state a JSON of reference answers that tests/test_engine_golden.cpp checks both
engines against without LAMMPS. What each answer is and where it comes from (LAMMPS, set up by
granshear.lammps.inputs, or the analytic law) is granshear.lammps.golden's; each quantity in the
JSON names its own source.

Deterministic: fixed seeds for `granshear prepare` and for the velocities, so re-running with the
same lmp and granshear gives byte-identical files.

--check DIR compares the regenerated JSON files with those in DIR at the tolerances stated in DIR's
files and exits 1 naming every file and quantity that drifted (the ctest golden_drift, which also
passes --states-from DIR so that only LAMMPS's answers, not granshear's preparation, are redone).
Bad arguments -- no granshear program (without --states-from), no such --states-from directory,
no lmp -- are one line and exit 2, nothing written."""
import argparse
import os
import shutil
import sys
import tempfile

from granshear.files import atomic_write_json
from granshear.lammps import golden
from granshear.lammps.runner import BadArguments, lmp_program, lmp_release, program_path

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Without --states-from this runs granshear prepare "
        "(seeded) for the states; with it, only LAMMPS and the "
        "analytic law are redone on the given data files.",
    )
    p.add_argument("--lmp", default="lmp", help="LAMMPS executable (default: lmp)")
    p.add_argument(
        "--granshear",
        default="build/granshear",
        help="granshear executable, for `prepare` (default: build/granshear)",
    )
    p.add_argument(
        "-o", "--output", default=HERE, help="directory to write (default: tests/golden)"
    )
    p.add_argument(
        "--states-from",
        metavar="DIR",
        help="copy the states' .data files from DIR instead of preparing them",
    )
    p.add_argument(
        "--check",
        metavar="DIR",
        help="after writing, compare with DIR's JSON files at their stated tolerances; "
        "exit 1 naming every drifted file and quantity",
    )
    args = p.parse_args()
    try:
        if not args.states_from:
            program_path(args.granshear, "--granshear")
        elif not os.path.isdir(args.states_from):
            raise BadArguments(f"--states-from {args.states_from!r} is not a directory")
        if lmp_program(args.lmp) is None:
            raise BadArguments(f"--lmp {args.lmp!r} is not an executable program")
    except BadArguments as e:  # bad arguments: one line, exit 2, nothing written
        sys.stderr.write(f"regenerate.py: {e}\n")
        sys.exit(2)
    out = os.path.abspath(args.output)
    os.makedirs(out, exist_ok=True)
    version = lmp_release(args.lmp)
    with tempfile.TemporaryDirectory(prefix="golden.") as work:
        if args.states_from:
            for name in golden.STATES:
                src, dst = (os.path.join(d, name + ".data") for d in (args.states_from, out))
                if not os.path.samefile(os.path.dirname(src), out):
                    shutil.copyfile(src, dst)
        else:
            golden.make_states(args.granshear, out, work)
        docs = {
            name
            + ".json": golden.state_json(
                name, os.path.join(out, name + ".data"), args.lmp, version, work
            )
            for name in golden.STATES
        }
        docs["trajectory.json"] = golden.trajectory_json(
            os.path.join(out, "quenched_085.data"), args.lmp, version, work
        )
        for mode in ("velocity", "force"):
            docs[f"shear_{mode}.json"] = golden.shear_json(
                mode, os.path.join(out, "walled.data"), args.lmp, version, work
            )
    for f, doc in docs.items():
        doc["lammps"] = version
        atomic_write_json(os.path.join(out, f), doc)
    print(f"wrote {len(docs)} JSON files and {len(golden.STATES)} data files to {out} ({version})")
    if args.check:
        drift = golden.compare(out, args.check, sorted(docs))
        for d in drift:
            print("DRIFT", d)
        print(
            f"{len(docs)} files compared with {args.check}: "
            + (f"{len(drift)} quantities drifted" if drift else "no drift")
        )
        sys.exit(1 if drift else 0)


if __name__ == "__main__":
    main()
