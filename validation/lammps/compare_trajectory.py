#!/usr/bin/python3
"""LAMMPS as oracle, case 2 of issue 5: a quenched periodic packing at phi = 0.85 given random
velocities (r.m.s. 1e-3), damped (granshear's default b), run 1000 steps of dt = 0.05 by LAMMPS
(fix nve, fix enforce2d) and by granshear (velocity Verlet, both engines). Final positions
(nearest image) and velocities must agree to 1e-9."""
from granshear.lammps import cases
from granshear.lammps.compare import arguments, finish, guarded

CASE = "2 damped trajectory"


def main():
    a = arguments(
        __doc__,
        [("n0", int, 256, "N0 of the packing"), ("steps", int, 1000, "steps")],
    )
    guarded(
        CASE,
        lambda: finish(CASE, cases.trajectory(a.granshear, a.lmp, a.work, a.n0, a.steps)),
        work=a.work,
    )


if __name__ == "__main__":
    main()
