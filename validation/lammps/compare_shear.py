#!/usr/bin/python3
"""LAMMPS as oracle, cases 3 and 4 of issue 5: shear of a walled packing at constant velocity
(mode velocity) or under constant force (mode force: the top starts at rest, LAMMPS's
fix aveforce F0/N_top per atom plus setforce NULL 0 0). Every step: bulk Sigma (MODEL.md §4) and
both wall stresses, and in force mode the top's position and velocity, from LAMMPS and from
granshear (both engines) must agree to 1e-8 of their scale for the first `steps` steps.

LAMMPS's set-up is granshear.lammps.inputs.walled_shear; the bulk stress is its pair stress sum
plus MODEL.md §4's profile-subtracted kinetic part, computed from dumped velocities with
granshear's stress bins (width 1.4). The comparison is granshear.lammps.cases.shear."""
from granshear.lammps import cases
from granshear.lammps.compare import arguments, finish, guarded


def main():
    a = arguments(
        __doc__,
        [
            ("n0", int, 256, "N0 of the packing"),
            ("steps", int, 500, "steps compared"),
            ("mode", ["velocity", "force"], "velocity", "shear mode"),
        ],
    )
    case = "3 velocity shear" if a.mode == "velocity" else "4 force shear"
    guarded(
        case,
        lambda: finish(case, cases.shear(a.granshear, a.lmp, a.work, a.n0, a.steps, a.mode)),
        work=a.work,
    )


if __name__ == "__main__":
    main()
