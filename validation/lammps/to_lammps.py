#!/usr/bin/python3
"""The LAMMPS input script equivalent to a granshear scene run from a packing file (MODEL.md §7):
pair granular with the scene's ε and b, the walls of its shear mode, its dt, run length (granshear's
own step count) and sampling interval (thermo: step, top and bottom wall forces, bulk pair stress
sum, the top's x and v_x). The linear-profile constraint has no LAMMPS counterpart and is refused.
The scene is read by granshear's own parser (the Python bindings), every default filled in.

exit status: 0 written; 2 bad arguments or input (one line naming this command and the file: a
scene or packing missing or refused, OUT not writable); nothing is written then."""
import argparse
import sys

from granshear.files import atomic_write
from granshear.lammps.inputs import scene_input
from granshear.scenes import full_scene, plan


def refuse(prog, message):
    """One line, `prog`: `message`, and exit 2 (bad arguments or input)."""
    sys.stderr.write(f"{prog}: {message}\n")
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser(
        prog="to_lammps.py",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "granshear",
        metavar="GRANSHEAR",
        help="the granshear program (the scene is read through the bindings of the same code)",
    )
    ap.add_argument("scene_path", metavar="SCENE.toml", help="the granshear scene")
    ap.add_argument("data", metavar="PACKING.data", help="the packing it runs from")
    ap.add_argument("out", metavar="OUT.in", help="the LAMMPS input written")
    a = ap.parse_args()
    try:
        with open(a.scene_path) as f:
            text = f.read()
        scene = full_scene(text, a.scene_path)
        steps = plan(text, a.data, a.scene_path)["steps"]
        script = scene_input(scene, a.data, steps, a.scene_path)
    except OSError as e:
        refuse(ap.prog, f"{e.filename}: {e.strerror or e}")
    except ValueError as e:  # granshear.BadInput is a ValueError; its message names the file
        refuse(ap.prog, e)
    try:
        atomic_write(a.out, script)
    except OSError as e:  # the temporary beside OUT: name OUT
        refuse(ap.prog, f"{a.out}: cannot write: {e.strerror or e}")
    dt, mode = scene["run"]["dt"], scene["shear"]["mode"]
    print(f"wrote {a.out}: {steps} steps of dt {dt:g}, shear mode {mode}")


if __name__ == "__main__":
    main()
