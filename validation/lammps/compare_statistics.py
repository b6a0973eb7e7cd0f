#!/usr/bin/python3
"""LAMMPS as oracle, case 6 of issue 5: statistics. Constant-velocity shear (u/L_y = 1e-2) of
walled N0 ~ 256 packings to strain 20, one packing per realization (seeds 1..R) sheared by both
codes; Sigma sampled every 100 steps and averaged over strain 5-20 (transient 5) on the same
sample steps. Chaos makes the two codes' runs independent realizations of the same flow, so the
ensemble means must agree within two combined standard errors (with fewer than two
realizations the errors cannot be stated: the difference is reported, not judged)."""
from granshear.lammps import cases
from granshear.lammps.compare import arguments, finish, guarded

CASE = "6 statistics"


def main():
    a = arguments(
        __doc__,
        [("n0", int, 256, "N0 of the packings"), ("realizations", int, 8, "realizations")],
    )
    guarded(
        CASE,
        lambda: finish(CASE, cases.statistics(a.granshear, a.lmp, a.work, a.n0, a.realizations)),
        work=a.work,
    )


if __name__ == "__main__":
    main()
