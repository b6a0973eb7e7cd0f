#!/usr/bin/python3
"""LAMMPS as oracle, case 5 of issue 5: the quench. pair granular tallies no energy, so LAMMPS
sees the harmonic potential V = (1/2)(1 - r/sigma)^2 through pair_style table (linear, N points,
interpolated in r^2). First the table's own interpolation error is measured on single pairs; then
LAMMPS evaluates energy and max force at granshear's CG minimum, which must agree within that
error, and LAMMPS's max force there must be at the table's error level. Then LAMMPS's own CG
(min_style cg with the force-only line search: the energy line search stalls on the table's
noise at max force ~1e-5; max-norm force tolerance 1e-12 as ours) quenches the same random
placements (granshear's minimizer = "none"), one per seed."""
from granshear.lammps import cases
from granshear.lammps.compare import arguments, finish, guarded

CASE = "5 quench"


def main():
    a = arguments(
        __doc__,
        [
            ("n0", int, 256, "N0 of the packings"),
            ("npts", int, 20000, "points of the table"),
            ("seeds", int, 8, "seeds of LAMMPS's own CG"),
        ],
    )
    guarded(
        CASE,
        lambda: finish(CASE, cases.quench(a.granshear, a.lmp, a.work, a.n0, a.npts, a.seeds)),
        work=a.work,
    )


if __name__ == "__main__":
    main()
