#!/usr/bin/python3
"""Runs a study of the paper's measurements (issue 6) from a study file: for every N0 and
realization r one packing (seed = study seed + r, prepared once, used unsheared as the start of
every rate, applied stress and overshoot run), then every run of the flow curve, the
constant-force scan and the overshoot, each in its own run directory under OUT.

Validated first: before anything is written or anything is prepared or run, every key of the
study file is checked (granshear.paper.spec: type, range, unknown keys; a value that becomes a
scene key against that key's range in granshear's own scene schema, and every scene by
granshear's parser). Bad input of any kind (the study file, OUT, the options, a granshear
without a results version) exits 2 with one line on stderr naming the file, the key, the value
given and what is allowed, and writes nothing.

Cached by content (granshear.paper.tasks, .cache): every run directory (OUT/runs/KEY/) and
packing (OUT/packings/KEY.data) is named by the SHA-256 of its scene's result-changing keys and
granshear's results version (`granshear --version`); a run done before is not redone, an
interrupted one is resumed. OUT/study.json is the record of the current study (report.py reads
the runs through it); every file is written atomically.

Parallel (granshear.paper.farm): --jobs K local workers (default: all cores), tasks longest
first; --task i/n runs only every n-th task starting at i (Slurm job arrays); under
`mpirun -n K` (needs mpi4py, Debian's python3-mpi4py) a dynamic task farm over K − 1 worker
ranks (so give K = cores + 1). `report.py OUT` merges whatever has finished. Progress: one line
per finished task; at the end the farm's efficiency, also recorded in OUT/study.json ("farm").
Exit status: 0 every task done, 1 a task failed, 2 bad input.
usage: study.py STUDY.toml -o OUT [--jobs K] [--task i/n] [--granshear PATH] [--list]"""
import argparse
import os
import sys
import time

from granshear.paper import cache, farm as farming, tasks
from granshear.paper.spec import BadInput


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--jobs", type=int, default=0)
    ap.add_argument("--task", default="")
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--granshear", default=os.path.join(here, "..", "..", "build", "granshear"))
    ap.add_argument("--list", action="store_true", help="print the tasks of this slice and exit")
    a = ap.parse_args()
    under_mpirun = not a.task and "OMPI_COMM_WORLD_RANK" in os.environ
    try:
        if a.jobs < 0:
            raise BadInput(f"--jobs {a.jobs}: expected K >= 0 (0: all cores)")
        i, n = farming.slice_of(a.task, os.environ)
        mpi = farming.mpi_world(i, n) if under_mpirun else None
    except BadInput as e:
        if under_mpirun and os.environ["OMPI_COMM_WORLD_RANK"] != "0":
            # Rank 0 says why, once, and its exit ends the job (mpirun's default) before this
            # rank says it too; the line comes from here only if rank 0 went on.
            time.sleep(2)
        cache.say(e)
        sys.exit(2)
    # With more than one rank, rank 0 coordinates and the others work; an mpirun -n 1 is a
    # local run.
    farm = mpi if mpi and n > 1 else None
    if farm:
        farming.abort_on_exception(farm)
        if i > 0:
            sys.exit(farming.work(farm, a.granshear, a.out))
    try:
        if farm and a.jobs > 1:
            raise BadInput(
                f"--jobs {a.jobs}: under mpirun each worker rank runs one task at a time "
                f"(start more ranks instead)"
            )
        source, study, version, every, entries = tasks.planned(a.study, a.granshear)
        if not a.list:
            cache.check_out(a.out)
    except BadInput as e:
        cache.say(e)  # in the farm, said before the workers are let go: their exit may end the job
        if farm:
            farm[1].bcast("refused", root=0)
        sys.exit(2)
    if farm:
        farm[1].bcast("listed" if a.list else "go", root=0)
        i, n = 0, 1  # every task, handed out by this rank
    mine = every[i::n]
    if a.list:
        for t in mine:
            print(t.name)
        return
    jobs = a.jobs or (1 if n > 1 and "OMPI_COMM_WORLD_RANK" in os.environ else os.cpu_count() or 1)
    text = cache.record_text(study, source, version, every, entries)
    try:
        code = farming.run_study(
            a.granshear, a.out, study, text, source, every, mine, entries, (i, n), jobs, farm
        )
    except OSError as e:
        farming.stop(farm, f"{a.out}: {e}", 1)
    except KeyboardInterrupt:
        farming.stop(farm, "interrupted (rerun to resume)", 130)
    sys.exit(code)


if __name__ == "__main__":
    main()
