#!/usr/bin/python3
"""Speed side by side with LAMMPS (issue 13): the same data files, on this machine, in one go.

Rows, each run --repeats times (default 3) interleaved (round-robin over the rows, so that slow
minutes of the machine spread over all of them), the median reported:
  periodic  relaxed periodic packings at phi = 0.85, N = 1,024 ... 1,048,576 (powers of 4):
            quenched by `granshear prepare` (CG to max force 1e-6) up to 16,384, above that
            tiled from the quenched 4,096-disk packing (copies of its periodic box shifted by
            multiples of L_x, L_y, new ids); each in spatial order (as granshear writes it) and
            shuffled (the Atoms and Velocities lines permuted with a fixed seed and the ids
            renumbered in the new order: granshear orders disks by id when it reads a file, so
            permuting lines alone would leave its memory order spatial); cold (velocities
            r.m.s. 1e-3 per component) and hot (0.05: lists rebuild, LAMMPS sorts); damped
            velocity Verlet, dt = 0.05, 2,000 steps below N = 65,536 and 200 from there on.
  shear     the default shear scene (N0 ~ 1024, u/L_y = 1e-3, strain 1, Sigma every 10 steps:
            in LAMMPS compute stress/atom with a temp/profile bias and compute reduce).
  shear65536  the same scene with N0 = 65,536 (quenched to 1e-6), 200 steps.
LAMMPS runs one rank (OMP_NUM_THREADS=1); its baseline for a periodic N and temperature is the
faster of its two orders (it sorts atoms spatially every 1000 steps). granshear runs at 1 and 2
threads: OMP_NUM_THREADS=K and `[run] threads = K` in the scene. Step counts are granshear's own
(its run plan), LAMMPS running the same. Rates are atom-steps/s from each code's own timer of its run loop (LAMMPS "Loop
time", granshear summary.json); peak RSS is that of the whole command (GNU time's ru_maxrss of
the program alone: a child of this script would inherit the script's own peak), per disk.
After the timed runs, each granshear row is profiled once under valgrind's callgrind (one thread,
cut to about 2e6 atom-steps, rows up to --profile-max disks): the pair loop's instructions and
simulated mispredicted branches per listed pair, the whole step's instructions per atom-step and
a list build's per disk (--valgrind none skips it).
Before the rows, a STREAM-like triad (validation/benchmark/triad.cpp, target granshear_triad)
measures the memory bandwidth at 1 and 2 threads: the two-thread ceiling of a memory-bound code.

Writes speed.md (also printed) and speed.json in WORKDIR; packings and every measurement are
kept there (speed-cache.json), so a killed run continues where it stopped and a rerun with other
--sizes/--cases/--only adds rows to the same table (measurements of another granshear or lmp
binary are discarded). Slices: --sizes 1024,4096 --cases periodic --temps hot --only 'periodic/
4096/*'; --list prints the row ids a selection measures. The work is granshear.lammps.speed's."""
import datetime
import os

from granshear.lammps import speed
from granshear.lammps.compare import guarded
from granshear.lammps.runner import BadArguments


def run(a):
    started = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    s = speed.settings(a)
    rows = speed.selected_rows(a)
    if a.list:
        print("\n".join(r[0] for r in rows))
        return
    if not rows:
        raise BadArguments("no row selected (see --list)")
    os.makedirs(s.work, exist_ok=True)
    speed.identify(s)
    bandwidth = {}
    for k in (1, 2):
        bandwidth[k] = speed.triad(s.triad, k)
        print(f"speed: memory bandwidth, {k} thread(s): {bandwidth[k][1]}", flush=True)
    speed.prepare(s, rows)
    cache = speed.load_cache(s.work, a.fresh)
    speed.measure_all(s, rows, cache)
    speed.profile_all(s, rows, cache)
    print(speed.report(s, cache, bandwidth, started), end="")


def main():
    guarded("speed", run, speed.parse(__doc__))


if __name__ == "__main__":
    main()
