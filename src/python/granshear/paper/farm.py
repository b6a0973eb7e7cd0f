"""Running a study's tasks: local workers, --task slices and the MPI task farm.

Local: K worker threads, each running one granshear at a time (OMP_NUM_THREADS=1 when K > 1),
the packings first (each distinct one once), then the runs longest first (tasks.cost: N0 ×
simulated time), each to the next free worker. Slices: --task i/n runs only every n-th task
starting at i (Slurm job arrays). Under `mpirun -n K` (Open MPI's environment; needs mpi4py) a
dynamic task farm: rank 0 hands out the packings, then the next-longest run whose packing is
ready, to whichever of the K − 1 worker ranks asks; each worker runs one task at a time, its
granshear with OMP_NUM_THREADS=1.

Progress: one stdout line per finished task and one stderr line with done/total, elapsed and the
time left, estimated from the finished runs' seconds per unit of cost shared over the workers.
At the end the farm's efficiency, the CPU time of the tasks (their granshear processes' user +
system time, from os.wait4) over workers × wall time, is printed and recorded in OUT/study.json
("farm")."""

import os
import re
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed

from . import cache
from .cache import TaskError, Usage, execute, prepare, say, status
from .spec import BadInput
from .tasks import cost

TAG = 7  # the MPI tag of the farm's messages


def slice_of(task, env):
    """(i, n) of this process: --task i/n, else Open MPI's rank and size, else (0, 1)."""
    if task:
        m = re.fullmatch(r"(\d+)/(\d+)", task)
        if not m or not int(m.group(1)) < int(m.group(2)):
            raise BadInput(f"--task {task!r}: expected i/n with 0 <= i < n")
        return int(m.group(1)), int(m.group(2))
    if "OMPI_COMM_WORLD_RANK" in env:
        try:
            i, n = int(env["OMPI_COMM_WORLD_RANK"]), int(env["OMPI_COMM_WORLD_SIZE"])
        except (KeyError, ValueError):
            raise BadInput("OMPI_COMM_WORLD_RANK/OMPI_COMM_WORLD_SIZE: not integers")
        if not 0 <= i < n:
            raise BadInput(f"OMPI_COMM_WORLD_RANK {i} of size {n}: expected 0 <= rank < size")
        return i, n
    return 0, 1


def mpi_world(i, n):
    """mpi4py's MPI and its world communicator, whose rank and size must be Open MPI's i and
    n; BadInput without mpi4py (under mpirun the study is a task farm, never a static split)."""
    try:
        from mpi4py import MPI
    except ImportError as e:
        raise BadInput(
            f"under mpirun (OMPI_COMM_WORLD_RANK is set) the task farm needs mpi4py, which "
            f"cannot be imported ({e}): install Debian's python3-mpi4py (bash ci/deps.sh), or "
            f"run without mpirun (--jobs K, --task i/n)"
        )
    comm = MPI.COMM_WORLD
    if (comm.Get_rank(), comm.Get_size()) != (i, n):
        raise BadInput(
            f"mpi4py gives rank {comm.Get_rank()} of {comm.Get_size()}, Open MPI's environment "
            f"{i} of {n}: mpi4py is not built for this mpirun's MPI"
        )
    return MPI, comm


def abort_on_exception(farm):
    """An uncaught exception in a rank ends the whole job (MPI_Abort) instead of leaving the
    other ranks waiting for its messages."""
    comm = farm[1]
    hook = sys.excepthook

    def aborting(*exc):
        hook(*exc)
        sys.stderr.flush()
        comm.Abort(1)

    sys.excepthook = aborting


def stop(farm, msg, code):
    """msg said and exit with code; in the farm's coordinator by MPI_Abort after the message,
    since the workers wait for its messages."""
    say(msg)
    if farm:
        farm[1].Abort(code)
    sys.exit(code)


# ---- the MPI task farm: rank 0 hands out tasks, ranks 1 ... K-1 run them ----
def receive(farm, source):
    """The next message from source (MPI.ANY_SOURCE: any rank) as (sender, message), polled for
    with short sleeps: a blocking receive in Open MPI spins, taking a core from the tasks."""
    MPI, comm = farm
    st, nap = MPI.Status(), 1e-4
    while not comm.iprobe(source=source, tag=TAG, status=st):
        time.sleep(nap)
        nap = min(2 * nap, 5e-3)
    return st.Get_source(), comm.recv(source=st.Get_source(), tag=TAG)


def work(farm, granshear, out):
    """A worker rank: asks rank 0 for a task, runs it (its granshear with OMP_NUM_THREADS=1),
    answers with the outcome and its CPU time, and asks again until told to stop. Its exit
    status."""
    comm = farm[1]
    verdict = comm.bcast(None, root=0)
    if verdict != "go":
        return 2 if verdict == "refused" else 0  # rank 0 said why, or listed the tasks
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    comm.send(("ready",), dest=0, tag=TAG)
    while True:
        _, msg = receive(farm, 0)
        usage, start = Usage(), time.time()
        if msg[0] == "stop":
            return 0
        if msg[0] == "packing":
            _, pkey, text = msg
            try:
                prepare(granshear, out, pkey, text, usage, env)
                failure = None
            except (TaskError, OSError) as e:
                failure = str(e)
            comm.send(("packing", pkey, failure, usage.seconds), dest=0, tag=TAG)
        else:
            _, rel, entry, packing, failure = msg
            packings = {entry["packing"]: TaskError(failure) if failure else packing}
            try:
                what = execute(granshear, out, rel, entry, packings, usage, env)
            except (TaskError, OSError) as e:
                what = f"FAILED ({e})"
            comm.send(("run", rel, what, time.time() - start, usage.seconds), dest=0, tag=TAG)


def coordinate(farm, out, mine, entries, needed, finished):
    """Rank 0: hands out the needed packings (each once), then to whichever worker asks the
    longest run not waiting for a packing still being prepared; finished(t, what, seconds) for
    every run. The CPU seconds of all the tasks."""
    MPI, comm = farm
    pending = list(needed.items())  # in the order of the longest run that needs each
    packings, preparing = {}, set()  # packing key -> path or failure; being prepared
    queue, idle, left, cpu = list(mine), [], len(mine), 0.0
    workers = comm.Get_size() - 1
    by_name = {t.name: t for t in mine}

    def next_task():
        if pending:
            pkey, text = pending.pop(0)
            preparing.add(pkey)
            return ("packing", pkey, text)
        for k, t in enumerate(queue):
            e = entries[t.name]
            if e["packing"] not in preparing:
                del queue[k]
                p = packings.get(e["packing"])
                failure = p[1] if isinstance(p, tuple) else None
                return ("run", t.name, e, None if failure else p, failure)
        return None

    while left or len(idle) < workers:  # to the end, every worker's last message received
        src, msg = receive(farm, MPI.ANY_SOURCE)
        if msg[0] == "packing":
            _, pkey, failure, seconds = msg
            path = os.path.join(out, "packings", f"{pkey}.data")
            packings[pkey] = ("failed", failure) if failure else path
            preparing.discard(pkey)
            cpu += seconds
        elif msg[0] == "run":
            _, rel, what, seconds, used = msg
            cpu += used
            left -= 1
            finished(by_name[rel], what, seconds)
        idle.append(src)
        while idle:
            task = next_task()
            if task is None:
                break
            comm.send(task, dest=idle.pop(0), tag=TAG)
    for w in idle:
        comm.send(("stop",), dest=w, tag=TAG)
    return cpu


def run_study(granshear, out, study, text, source, every, mine, entries, where, jobs, farm=None):
    """Runs the tasks `mine` (of all the study's `every`; entries: tasks.entries()) into OUT:
    records the study (text: cache.record_text's), prepares the needed packings, runs the
    tasks by the local pool of `jobs` workers or by the farm, prints progress and the farm's
    efficiency. where: this slice's (i, n). Exit status 0 every task done, 1 a task failed."""
    os.makedirs(os.path.join(out, "packings"), exist_ok=True)
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    cache.record(out, text, source)
    mine = sorted(mine, key=lambda t: -cost(study, t))
    total = sum(cost(study, t) for t in mine)
    if farm:
        workers = farm[1].Get_size() - 1
        print(
            f"farm: {len(mine)} of {len(every)} tasks, {workers} worker ranks (rank 0 hands "
            f"them out)",
            flush=True,
        )
    else:
        workers = jobs
        print(
            f"slice {where[0]}/{where[1]}: {len(mine)} of {len(every)} tasks, {jobs} workers",
            flush=True,
        )
    failed = 0
    t0 = time.time()
    progress = Progress(len(mine), workers, total, t0)
    used = []  # the CPU seconds of every task (packings and runs)

    def finished(t, what, seconds):
        nonlocal failed
        failed += what.startswith("FAILED")
        print(f"[{progress.done + 1}/{len(mine)}] {t.name}: {what}", flush=True)
        progress.finished(cost(study, t), seconds if what == "ran" else None)

    # Packings first (each distinct one once), then the runs that start from them.
    needed = {}
    for t in mine:
        e = entries[t.name]
        if status(os.path.join(out, "runs", e["run"])) != "complete":
            needed[e["packing"]] = e["packing_text"]
    if farm:
        used.append(coordinate(farm, out, mine, entries, needed, finished))
    else:
        used += _local(granshear, out, mine, entries, needed, jobs, finished)
    wall = time.time() - t0
    efficiency(out, text, farm, workers, sum(used), wall, len(mine), f"{where[0]}/{where[1]}")
    return 1 if failed else 0


def _local(granshear, out, mine, entries, needed, jobs, finished):
    """The local pool: the needed packings, then the runs; the CPU seconds of every task."""
    # Parallel jobs get one thread each (OpenMP would give every one all the cores).
    env = {**os.environ, "OMP_NUM_THREADS": "1"} if jobs > 1 else None
    packings, used = {}, []  # packing key -> path, or the TaskError preparing it gave

    def prepared(pkey, text):
        usage = Usage()
        try:
            packings[pkey] = prepare(granshear, out, pkey, text, usage, env)
        except (TaskError, OSError) as e:
            packings[pkey] = TaskError(str(e))
        used.append(usage.seconds)

    def timed(t):
        start, usage = time.time(), Usage()
        try:
            what = execute(granshear, out, t.name, entries[t.name], packings, usage, env)
        except (TaskError, OSError) as e:
            what = f"FAILED ({e})"
        return t, what, time.time() - start, usage.seconds

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        list(pool.map(lambda kv: prepared(*kv), sorted(needed.items())))
        futures = [pool.submit(timed, t) for t in mine]
        for f in as_completed(futures):
            t, what, seconds, cpu = f.result()
            used.append(cpu)
            finished(t, what, seconds)
    return used


def efficiency(out, text, farm, workers, cpu, wall, count, where):
    """The farm's efficiency, the CPU time of the tasks over workers × wall time: printed, and
    recorded in OUT/study.json under "farm"."""
    eff = cpu / (workers * wall) if wall > 0 else 0.0
    ranks = farm[1].Get_size() if farm else None
    how = f"{workers} worker ranks of {ranks}" if farm else f"{workers} workers"
    print(
        f"farm efficiency {eff:.3f}: {cpu:.2f} s CPU time of the tasks / ({how} x "
        f"{wall:.2f} s wall)",
        flush=True,
    )
    figures = {
        "mode": "mpi" if farm else "local",
        "workers": workers,
        **({"ranks": ranks} if farm else {"slice": where}),
        "tasks": count,
        "cpu_seconds": cpu,
        "wall_seconds": wall,
        "efficiency": eff,
    }
    cache.record_farm(out, text, figures)


class Progress:
    """One stderr line per finished task: done/total, elapsed, and the time left estimated from
    the finished runs' seconds per unit of cost, over the remaining cost shared by the workers
    (a task done before costs nothing and is not counted in the rate)."""

    def __init__(self, total, workers, cost, t0, clock_=time.time):
        self.total, self.workers, self.left, self.t0 = total, workers, cost, t0
        self.done, self.ran_cost, self.ran_seconds = 0, 0.0, 0.0
        self.now = clock_

    def line(self, elapsed):
        """The progress line at `elapsed` seconds."""
        if self.ran_cost > 0:
            eta = f"about {clock(self.left * self.ran_seconds / self.ran_cost / self.workers)} left"
        else:
            eta = "time left unknown (no run finished yet)"
        return f"{self.done}/{self.total} tasks done, {clock(elapsed)} elapsed, {eta}"

    def finished(self, cost, seconds):
        """A task of `cost` finished after `seconds` (None: done before, not run)."""
        self.done += 1
        self.left -= cost
        if seconds is not None:
            self.ran_cost += cost
            self.ran_seconds += seconds
        say(self.line(self.now() - self.t0))


def clock(seconds):
    """Seconds as h:mm:ss."""
    s = max(0, round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"
