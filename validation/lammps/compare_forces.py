#!/usr/bin/python3
"""LAMMPS as oracle, case 1 of issue 5: forces, pair virial and bulk stress of the same states
from LAMMPS (pair granular, hooke with velocity damping; MODEL.md §7) and from both granshear
engines. States: dilute random, quenched phi = 0.85, compressed phi = 1.1, and a walled packing
with boundary disks; all with random velocities so the damping term is exercised.

Tolerance: 1e-10 of the largest pair force for forces; 1e-10 of (largest pair force x largest
diameter) for the bulk virial, and that over the volume for the bulk stress.
Prints a table."""
from granshear.lammps import cases
from granshear.lammps.compare import arguments, finish, guarded

CASE = "1 forces"


def main():
    a = arguments(
        __doc__,
        [("n0", int, 256, "N0 of the packings")],
    )
    guarded(CASE, lambda: finish(CASE, cases.forces(a.granshear, a.lmp, a.work, a.n0)), work=a.work)


if __name__ == "__main__":
    main()
