#!/usr/bin/python3
"""LAMMPS as oracle, the long runs of cases 2-4 of issue 5: where do granshear's and LAMMPS's
trajectories part, and is it chaos or a bias?

Each case (2: damped periodic packing with random velocities; 3: constant-velocity shear; 4:
constant-force shear) runs `steps` steps in LAMMPS and in both granshear engines, every disk's
state dumped every `every` steps at full precision. Per frame: D(t) = max over disks of the
position difference (nearest image), granshear cells vs LAMMPS, and — the round-off twin —
cells vs reference, whose sums differ only in order. Reported: the first dumped step where
D > 1e-8, and over the growth range (1e-12 < D < 1e-4) the fits log D = a + lambda t
(exponential: chaos amplifying round-off) and log D = a + p log t (a power law: what a drift from
a systematic difference would give). Chaos passes when the exponential fits at least as well as
the power law and lambda agrees with the twin's (within a factor 2): LAMMPS's difference then
grows like round-off does. A case whose D never leaves round-off (the damped packing relaxes to
its minimum) passes by staying below 1e-8. Finally the forces and stress of LAMMPS's own last
state are evaluated by both engines (case 1's comparison, 1e-10 of the largest pair force)."""
from granshear.lammps import cases
from granshear.lammps.compare import arguments, finish, guarded

CASE = "2-4 divergence"


def main():
    a = arguments(
        __doc__,
        [
            ("n0", int, 256, "N0 of the packings"),
            ("steps", int, 20000, "steps"),
            ("every", int, 100, "steps between dumped frames"),
        ],
    )
    guarded(
        CASE,
        lambda: finish(CASE, cases.divergence(a.granshear, a.lmp, a.work, a.n0, a.steps, a.every)),
        work=a.work,
    )


if __name__ == "__main__":
    main()
