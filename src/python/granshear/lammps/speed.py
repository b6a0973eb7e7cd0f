"""The speed benchmark against LAMMPS (validation/lammps/speed.py, issue 13), as a library: its
command line's parsers, the rows a selection measures, the start files (quenched, tiled,
shuffled, given velocities) and LAMMPS inputs, one measured run, the cache of measurements and
the report tables, and the callgrind profile of each granshear row (instructions per listed pair
of the pair loop, per atom-step of the whole step, per disk of a list build).

Rates are atom-steps/s (every disk, walls included, times steps over each code's own run-loop
time); peak RSS is in kB as GNU time reports it, per disk in bytes in the tables; times in s.
Nothing here keeps state between calls: what a run needs travels in a Settings.
"""

import argparse
import dataclasses
import datetime
import fnmatch
import json
import multiprocessing
import os
import random
import re
import resource
import shlex
import statistics
import subprocess
import sys
import traceback

from .. import callgrind
from ..files import atomic_write, atomic_write_json, sha256_file
from ..scenes import full_scene, plan, write_scene
from .data import box_of, natoms_of, read_data, tile, write_packing
from .inputs import periodic_nve, walled_shear
from .runner import (
    LMP_HELP,
    LammpsError,
    capture,
    checked_lmp,
    granshear,
    lmp_command,
    lmp_program,
    lmp_version,
    program_path,
    tail_of,
    thermo,
)

SIZES = [1024, 4096, 16384, 65536, 262144, 1048576]
PREPARE_MAX, TILE_FROM = 16384, 4096  # quenched by granshear up to PREPARE_MAX, tiled above
TEMPS = {"cold": 1e-3, "hot": 0.05}  # r.m.s. velocity per component (σ/τ)
ORDERS = ["spatial", "shuffled"]
CASES = ["periodic", "shear", "shear65536"]
# The periodic rows' own time step, written into their scenes and LAMMPS inputs (fixed here: the
# rows measure the same steps whatever granshear's default dt becomes).
DT, VELOCITY_SEED, SHUFFLE_SEED = 0.05, 7, 13
SHEAR_RATE, SHEAR_EVERY, BIG_SHEAR_N0, BIG_SHEAR_STEPS = 1e-3, 10, 65536, 200
CACHE_VERSION = 1
# A row's profile runs granshear on one thread under callgrind (about 50 times slower), for about
# PROFILE_ATOM_STEPS atom-steps but at least PROFILE_MIN_STEPS steps and at most the row's own;
# rows above --profile-max disks are not profiled (reading a million-disk file alone would take
# minutes under valgrind).
PROFILE_ATOM_STEPS, PROFILE_MIN_STEPS, PROFILE_MAX_N = 2_000_000, 20, 262144
EXIT_STATUSES = """exit status:
  0  every selected row measured
  2  bad arguments: argparse's own, or one line (no granshear program, no row selected)
  3  crashed: LAMMPS, granshear or the triad failed (the failed program's last lines of output
     are printed); what was measured before stays in WORKDIR/speed-cache.json"""


@dataclasses.dataclass
class Settings:
    """What one benchmark run knows: the selection (as parsed), the programs and how they are
    identified (a cached measurement is reused only for the same bytes and settings)."""

    args: argparse.Namespace
    work: str
    granshear: str = None
    lmp: str = None
    gnu_time: str = None  # GNU time, or None: RSS of a direct child
    triad: str = None  # the bandwidth program, or None: not measured
    valgrind: str = None  # valgrind for the profiles, or None: not profiled
    valgrind_version: str = None
    granshear_version: str = None
    granshear_sha: str = None
    lmp_version: str = None
    lmp_id: dict = None


def settings(a):
    """The Settings of the parsed command line `a`: the granshear program found (BadArguments,
    exit 2 through compare.guarded, if there is none), WORKDIR absolute; nothing run yet."""
    program = program_path(a.granshear)
    return Settings(args=a, work=os.path.abspath(a.work), granshear=program, lmp=a.lmp)


def identify(s):
    """Fills in how the programs are run and identified: GNU time (a warning if absent), the
    triad, granshear's version and SHA-256, LAMMPS's version and program; LammpsError if there
    is no LAMMPS program, CalledProcessError if granshear --version fails."""
    a = s.args
    s.gnu_time = a.gnu_time if a.gnu_time and os.access(a.gnu_time, os.X_OK) else None
    if not s.gnu_time:
        print(
            f"speed: warning: no GNU time at {a.gnu_time!r}: RSS includes this script's own peak",
            flush=True,
        )
    default_triad = os.path.join(os.path.dirname(s.granshear), "granshear_triad")
    s.triad = None if a.triad == "none" else a.triad or default_triad
    s.valgrind = None if a.valgrind == "none" else callgrind.valgrind(a.valgrind)
    if a.valgrind != "none" and not s.valgrind:
        print(
            f"speed: warning: no valgrind ({a.valgrind or 'none on PATH'}): rows not profiled",
            flush=True,
        )
    s.valgrind_version = capture([s.valgrind, "--version"]).strip() if s.valgrind else None
    s.granshear_version = capture([s.granshear, "--version"]).strip()
    s.granshear_sha = sha256_file(s.granshear)
    words = lmp_command(s.lmp)
    program = lmp_program(s.lmp)
    s.lmp_version = lmp_version(s.lmp, cwd=s.work)[0]
    s.lmp_id = dict(command=words, sha256=sha256_file(program) if program else None)
    if not program:
        raise LammpsError(f"no LAMMPS program {words[0]}")
    return s


# ------------------------------------------------------------------------------- command line


def steps_of(n):
    """The periodic rows' step count at N disks (fewer for the largest)."""
    return 2000 if n < 65536 else 200


def sizes_arg(text):
    """--sizes: comma-separated N, each at least 16 and above PREPARE_MAX a square number of
    TILE_FROM-disk tiles."""
    try:
        sizes = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: a comma-separated list of integers")
    for n in sizes:
        k = round((n / TILE_FROM) ** 0.5)
        if n < 16 or (n > PREPARE_MAX and k * k * TILE_FROM != n):
            raise argparse.ArgumentTypeError(
                f"N = {n}: at least 16, and above {PREPARE_MAX} a square number of "
                f"{TILE_FROM}-disk tiles (4096 k^2)"
            )
    return sizes


def choices_arg(allowed):
    """A parser of a comma-separated non-empty list of words from `allowed`."""

    def parse(text):
        got = [x.strip() for x in text.split(",") if x.strip()]
        bad = [x for x in got if x not in allowed]
        if bad or not got:
            raise argparse.ArgumentTypeError(
                f"{text!r}: a comma-separated list of {', '.join(allowed)}"
            )
        return got

    return parse


def threads_arg(text):
    """--threads: comma-separated thread counts >= 1."""
    try:
        got = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        got = []
    if not got or min(got) < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: a comma-separated list of thread counts >= 1")
    return got


def parser(doc):
    """The benchmark's argument parser (--help prints `doc` and the exit statuses)."""
    p = argparse.ArgumentParser(
        description=doc, formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EXIT_STATUSES
    )
    p.add_argument("granshear", metavar="GRANSHEAR", help="the granshear program")
    p.add_argument("lmp", metavar="LMP", help=LMP_HELP)
    p.add_argument(
        "work", metavar="WORKDIR", help="working directory (created); packings, runs and the cache"
    )
    p.add_argument(
        "--sizes",
        type=sizes_arg,
        default=SIZES,
        help=f"periodic N (default {','.join(map(str, SIZES))})",
    )
    for name, allowed in (("cases", CASES), ("orders", ORDERS), ("temps", list(TEMPS))):
        p.add_argument(
            f"--{name}",
            type=choices_arg(allowed),
            default=allowed,
            help=f"default {','.join(allowed)}",
        )
    p.add_argument(
        "--threads", type=threads_arg, default=[1, 2], help="granshear thread counts (default 1,2)"
    )
    p.add_argument(
        "--repeats", type=int, default=3, help="runs of each row, median reported (default 3)"
    )
    p.add_argument(
        "--only",
        action="append",
        default=[],
        metavar="PATTERN",
        help="measure only rows whose id matches this shell pattern (repeatable; see --list)",
    )
    p.add_argument("--list", action="store_true", help="print the selected row ids and exit")
    p.add_argument(
        "--triad",
        help="the triad program (default granshear_triad beside GRANSHEAR; 'none': skip the "
        "bandwidth)",
    )
    p.add_argument(
        "--gnu-time",
        default="/usr/bin/time",
        help="GNU time, which reports a command's own peak RSS (default /usr/bin/time; if absent "
        "the RSS of a direct child is used and flagged: it includes this script's own peak)",
    )
    p.add_argument(
        "--valgrind",
        help="valgrind, for each granshear row's callgrind profile (default valgrind on PATH; "
        "'none': no profile)",
    )
    p.add_argument(
        "--profile-max",
        type=int,
        default=PROFILE_MAX_N,
        metavar="N",
        help=f"profile rows of at most N disks (default {PROFILE_MAX_N:,})",
    )
    p.add_argument("--fresh", action="store_true", help="discard the cached measurements")
    return p


def parse(doc, argv=None):
    """The parsed command line (bad arguments exit 2)."""
    p = parser(doc)
    a = p.parse_args(argv)
    if a.repeats < 1:
        p.error("--repeats must be >= 1")
    return a


# ------------------------------------------------------------------------------------- rows


def selected_rows(a, everything=False):
    """[(row id, dataset, code, threads)] of the parsed selection `a`: LAMMPS and granshear rows
    of each dataset together; `everything`: all of them, whatever --sizes, --cases, --orders,
    --temps and --only say (the sizes asked included)."""
    cases, sizes, temps, orders = a.cases, a.sizes, a.temps, a.orders
    if everything:
        cases, sizes, temps, orders = CASES, sorted(set(SIZES) | set(sizes)), list(TEMPS), ORDERS
    datasets = []
    if "periodic" in cases:
        for n in sorted(sizes):
            for temp in temps:
                for order in orders:
                    datasets.append(dict(case="periodic", n=n, temp=temp, order=order))
    for case, n0 in (("shear", 1024), ("shear65536", BIG_SHEAR_N0)):
        if case in cases:
            datasets.append(dict(case=case, n=n0, temp="-", order="spatial"))
    rows = []
    for d in datasets:
        stem = f"{d['case']}/{d['n']}/{d['order']}/{d['temp']}"
        for code, k in [("lammps", 1)] + [(f"granshear{k}t", k) for k in a.threads]:
            rid = f"{stem}/{code}"
            if everything or not a.only or any(fnmatch.fnmatchcase(rid, pat) for pat in a.only):
                rows.append((rid, d, code, k))
    return rows


def name_of(d):
    """The file stem of a dataset's data file and LAMMPS input in WORKDIR."""
    if d["case"] == "periodic":
        return f"periodic{d['n']}_{d['temp']}_{d['order']}"
    return d["case"]


# ----------------------------------------------------------------------------------- scenes


def periodic_scene(n, steps, threads):
    """The periodic rows' scene: N0 = n at φ = 0.85, quenched to a max force of 1e-6, run
    `steps` steps of DT without shear, quiet, the cell engine at `threads` threads."""
    return {
        "packing": {"N0": n, "walls": False, "force_tolerance": 1e-6},
        "shear": {"mode": "none"},
        "run": {
            "time": steps * DT,
            "dt": DT,
            "sample_every": steps,
            "progress": False,
            "engine": "cells",
            "threads": threads,
        },
    }


def shear_scene(case, threads):
    """The default scene, quiet, at `threads` threads; for shear65536 N0 = 65,536 quenched to
    1e-6 and run BIG_SHEAR_STEPS steps of the default scene's dt."""
    scene = {"run": {"progress": False, "threads": threads}}
    if case == "shear65536":
        scene["packing"] = {"N0": BIG_SHEAR_N0, "force_tolerance": 1e-6}
        scene["run"]["time"] = BIG_SHEAR_STEPS * full_scene(scene)["run"]["dt"]
    return scene


def scene_of(d, threads):
    """The scene of a dataset's granshear row."""
    if d["case"] == "periodic":
        return periodic_scene(d["n"], steps_of(d["n"]), threads)
    return shear_scene(d["case"], threads)


# ------------------------------------------------------------- data files (in a child process)


def in_child(target, *args):
    """Runs a data-file step in a forked process: its memory (a million-disk file as Python
    lists) is returned to the system, not kept as this script's peak (which children would
    inherit)."""

    def body():
        try:
            target(*args)
        except BaseException:
            traceback.print_exc()
            os._exit(1)
        os._exit(0)

    p = multiprocessing.get_context("fork").Process(target=body)
    p.start()
    p.join()
    if p.exitcode != 0:
        raise RuntimeError(
            f"writing the data files ({target.__name__}{args[1:3]}) failed, exit {p.exitcode}"
        )


def write_starts(work, quenched, n, temps, orders, stem):
    """The start files of one N: velocities (TEMPS r.m.s. per component) drawn in spatial order,
    then the same state in shuffled order (Atoms and Velocities lines permuted with a fixed seed,
    ids renumbered: granshear orders disks by id when it reads a file); LAMMPS inputs beside,
    with granshear's own step count and interaction."""
    lines, atoms, _ = read_data(quenched)
    atoms = list(atoms.values())
    lx, ly = box_of(quenched)
    ntypes = max(int(w[1]) for w in atoms)
    scene = periodic_scene(n, steps_of(n), 1)
    inter = full_scene(scene)["interaction"]
    for temp in temps:
        rng = random.Random(VELOCITY_SEED)
        vel = [(int(w[0]), rng.gauss(0, TEMPS[temp]), rng.gauss(0, TEMPS[temp])) for w in atoms]
        for order in orders:
            name = f"{stem}_{temp}_{order}"
            data = os.path.join(work, name + ".data")
            if os.path.exists(os.path.join(work, name + ".in")):
                continue
            if order == "spatial":
                write_packing(data, lines[0], lx, ly, ntypes, atoms, vel)
            else:
                perm = list(range(len(atoms)))
                random.Random(SHUFFLE_SEED).shuffle(perm)
                at = [[str(j + 1), *atoms[i][1:]] for j, i in enumerate(perm)]
                vv = [(j + 1, vel[i][1], vel[i][2]) for j, i in enumerate(perm)]
                write_packing(data, lines[0], lx, ly, ntypes, at, vv)
            steps = plan(scene, data)["steps"]
            script = periodic_nve(
                data, dt=DT, steps=steps, damping=inter["damping"], epsilon=inter["epsilon"]
            )
            atomic_write(os.path.join(work, name + ".in"), script)


def write_shear_input(work, start, case):
    """LAMMPS's input of a shear scene run (`case`): Σ every SHEAR_EVERY steps with the kinetic
    part about the velocity profile in bins of the scene's bin width (MODEL.md §4)."""
    scene = shear_scene(case, 1)
    full = full_scene(scene)
    _, ly = box_of(start)
    script = walled_shear(
        start,
        mode=full["shear"]["mode"],
        dt=full["run"]["dt"],
        steps=plan(scene, start)["steps"],
        rate=full["shear"]["rate"],
        stress=full["shear"]["stress"],
        damping=full["interaction"]["damping"],
        epsilon=full["interaction"]["epsilon"],
        every=SHEAR_EVERY,
        profile_bins=max(1, round(ly / full["run"]["bin_width"])),
    )
    atomic_write(os.path.join(work, case + ".in"), script)


def quench_periodic(s, n):
    """The quenched periodic packing of N = n in WORKDIR (granshear prepare, once)."""
    quenched = os.path.join(s.work, f"quenched{n}.data")
    if not os.path.exists(quenched):
        print(f"speed: quenching N = {n} (granshear prepare)", flush=True)
        prep = os.path.join(s.work, f"prep{n}.toml")
        write_scene(prep, periodic_scene(n, 1, 1))
        granshear(s.granshear, "prepare", prep, "-o", quenched)  # prepare writes atomically
    return quenched


def prepare_shear(s, case):
    """The shear case's packing (granshear prepare) and LAMMPS input in WORKDIR, once."""
    data = os.path.join(s.work, case + ".data")
    if os.path.exists(os.path.join(s.work, case + ".in")):
        return
    scene = os.path.join(s.work, case + "_prepare.toml")
    write_scene(scene, shear_scene(case, 1))
    print(f"speed: preparing the {case} scene's packing (granshear prepare)", flush=True)
    granshear(s.granshear, "prepare", scene, "-o", data)  # prepare writes atomically
    in_child(write_shear_input, s.work, data, case)


def prepare(s, rows):
    """Every data file, scene and LAMMPS input the selected rows need (kept in WORKDIR)."""
    need = {}
    for _, d, _, _ in rows:
        need.setdefault((d["case"], d["n"]), set()).add((d["temp"], d["order"]))
    for (case, n), variants in sorted(need.items()):
        if case != "periodic":
            prepare_shear(s, case)
            continue
        temps = sorted({t for t, _ in variants})
        orders = sorted({o for _, o in variants})
        if all(
            os.path.exists(os.path.join(s.work, f"periodic{n}_{t}_{o}.in"))
            for t in temps
            for o in orders
        ):
            continue
        if n <= PREPARE_MAX:
            quenched = quench_periodic(s, n)
        else:
            quenched = os.path.join(s.work, f"tiled{n}.data")
            if not os.path.exists(quenched):
                k = round((n / TILE_FROM) ** 0.5)
                print(f"speed: tiling {k} x {k} copies of the {TILE_FROM}-disk packing", flush=True)
                in_child(tile, quench_periodic(s, TILE_FROM), k, quenched)
        print(f"speed: writing the start files of N = {n}", flush=True)
        in_child(write_starts, s.work, quenched, n, temps, orders, f"periodic{n}")


# -------------------------------------------------------------------------------- measuring


def measured(cmd, log, gnu_time, cwd=None, env_threads=1):
    """Runs `cmd` with OMP_NUM_THREADS=env_threads, its output to `log`; returns (exit status,
    output, peak RSS in kB of the program alone: GNU time's, or this process's child's when
    `gnu_time` is None; None if GNU time reported none)."""
    env = {**os.environ, "OMP_NUM_THREADS": str(env_threads)}
    rss_file = log + ".rss"
    full = [gnu_time, "-f", "%M", "-o", rss_file, *cmd] if gnu_time else list(cmd)
    with open(log, "w") as out:
        p = subprocess.Popen(
            full, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT
        )
        _, status, usage = os.wait4(p.pid, 0)
    with open(log, errors="replace") as f:
        text = f.read()
    rss = usage.ru_maxrss
    if gnu_time:
        try:  # "Command exited with non-zero status N" may come first: the figure is the last line
            with open(rss_file) as f:
                rss = int(f.read().split()[-1])
        except (OSError, ValueError, IndexError):
            rss = None
    return os.waitstatus_to_exitcode(status), text, rss


def neighbour_builds(out, what):
    """The list builds LAMMPS's output `out` reports. LammpsError when it reports a dangerous one
    (a disk had moved more than half the skin before that build: some steps ran on a stale list,
    which is not the scene granshear runs) or does not say."""
    builds = re.search(r"Neighbor list builds = (\d+)", out)
    dangerous = re.search(r"Dangerous builds = (\d+)", out)
    if builds is None or dangerous is None:
        raise LammpsError(f"{what}: LAMMPS printed no count of its (dangerous) list builds")
    if int(dangerous.group(1)) > 0:
        raise LammpsError(
            f"{what}: {dangerous.group(1)} of LAMMPS's {builds.group(1)} list builds were "
            "dangerous (some steps ran on a stale neighbour list): not measured"
        )
    return int(builds.group(1))


def measure(s, rid, d, code, k):
    """One run of a row: {rate, seconds, steps, natoms, rss_kB, list_builds}."""
    name = name_of(d)
    data = os.path.join(s.work, name + ".data")
    natoms = natoms_of(data)
    logs = os.path.join(s.work, "logs")
    os.makedirs(logs, exist_ok=True)
    log = os.path.join(logs, rid.replace("/", "_") + ".log")
    scene = scene_of(d, k)
    if code == "lammps":
        cmd = lmp_command(s.lmp) + ["-in", os.path.join(s.work, name + ".in"), "-log", "none"]
        rc, text, rss = measured(cmd, log, s.gnu_time, cwd=s.work, env_threads=1)
        out = checked_lmp(cmd, s.work, rc, text)
        rows, seconds = thermo(out, f"lmp printed no thermo rows for {name}.in")
        steps = max(rows)
        builds = neighbour_builds(out, f"{rid} ({log})")
    else:
        toml = os.path.join(s.work, f"{name}_{code}.toml")
        write_scene(toml, scene)
        run_dir = os.path.join(s.work, "runs", f"{name}_{code}")
        os.makedirs(os.path.dirname(run_dir), exist_ok=True)
        cmd = [s.granshear, "run", toml, "--overwrite", "--from", data, "-o", run_dir]
        rc, text, rss = measured(cmd, log, s.gnu_time, env_threads=k)
        if rc != 0:
            raise subprocess.CalledProcessError(rc, cmd, output=text)
        with open(os.path.join(run_dir, "summary.json")) as f:
            perf = json.load(f)["performance"]
        seconds, steps, builds = perf["seconds"], perf["steps"], perf.get("list_builds")
    want = plan(scene, data)["steps"]
    if steps != want:
        print(f"speed: warning: {rid} ran {steps} steps, not {want}", flush=True)
    if not seconds > 0:
        raise RuntimeError(f"{rid}: no run-loop time in its output ({log})")
    return dict(
        rate=natoms * steps / seconds,
        seconds=seconds,
        steps=steps,
        natoms=natoms,
        rss_kB=rss,
        list_builds=builds,
    )


def measure_all(s, rows, cache):
    """--repeats rounds over the rows (round-robin, so that slow minutes of the machine spread
    over all of them), each run cached as soon as it is measured; a row with enough cached
    runs is not run again."""
    for rid, _, code, k in rows:  # measurements of other binaries or settings are dropped
        entry = cache["rows"].get(rid)
        if entry and entry.get("fingerprint") != fingerprint(s, code, k):
            del cache["rows"][rid]
    for r in range(s.args.repeats):
        for rid, d, code, k in rows:
            entry = cache["rows"].setdefault(
                rid, dict(fingerprint=fingerprint(s, code, k), runs=[])
            )
            if len(entry["runs"]) > r:
                continue
            m = measure(s, rid, d, code, k)
            entry["runs"].append(m)
            save_cache(s.work, cache)
            rss = "—" if m["rss_kB"] is None else f"{m['rss_kB'] / 1024:.0f} MB"
            print(
                f"speed: [{r + 1}/{s.args.repeats}] {rid}: {m['rate']:.3e} atom-steps/s, "
                f"peak RSS {rss}",
                flush=True,
            )


# ----------------------------------------------------------------------------------- profile

# What a profile counts: the calls into these functions, callees included.
PROFILED = {
    "pair_loop": "CellEngine::kernel<",  # every evaluation's pair loop, tallies included
    "step": "VelocityVerlet::step(",  # a whole step: kicks, drift, list checks, builds, forces
    "build": "NeighborList::build(",
}


def profile_steps(natoms, steps):
    """The steps a row's profile runs: about PROFILE_ATOM_STEPS atom-steps, at least
    PROFILE_MIN_STEPS, never more than the row's own `steps`."""
    return min(steps, max(PROFILE_MIN_STEPS, PROFILE_ATOM_STEPS // max(natoms, 1)))


def profile_scene(d, steps):
    """A dataset's one-thread granshear scene cut to `steps` steps (periodic rows sample once)."""
    scene = scene_of(d, 1)
    scene["run"]["time"] = steps * full_scene(scene)["run"]["dt"]
    if d["case"] == "periodic":
        scene["run"]["sample_every"] = steps
    return scene


def profile(s, d):
    """One callgrind run of dataset `d`'s granshear row (one thread, profile_steps steps):
    {steps, natoms, listed_pairs, instructions (the set the engine ran on), and for each part of
    PROFILED {count: calls, cost: {event: inclusive count}}}. CallgrindError if it fails."""
    name = name_of(d)
    data = os.path.join(s.work, name + ".data")
    natoms = natoms_of(data)
    scene = profile_scene(d, profile_steps(natoms, plan(scene_of(d, 1), data)["steps"]))
    toml = os.path.join(s.work, f"{name}_profile.toml")
    write_scene(toml, scene)
    run_dir = os.path.join(s.work, "runs", f"{name}_profile")
    logs = os.path.join(s.work, "logs")
    os.makedirs(os.path.dirname(run_dir), exist_ok=True)
    os.makedirs(logs, exist_ok=True)
    out = os.path.join(logs, f"{name}_profile.callgrind")
    cmd = [s.granshear, "run", toml, "--overwrite", "--from", data, "-o", run_dir]
    callgrind.run(cmd, out, s.valgrind, env={**os.environ, "OMP_NUM_THREADS": "1"})
    prof = callgrind.parse(out)
    os.remove(out)  # megabytes per row; the counts kept are in the cache
    with open(os.path.join(run_dir, "summary.json")) as f:
        perf = json.load(f)["performance"]
    parts = {k: dataclasses.asdict(callgrind.into(prof, pat)) for k, pat in PROFILED.items()}
    return dict(
        steps=perf["steps"],
        natoms=natoms,
        listed_pairs=perf.get("listed_pairs"),
        instructions=perf.get("instructions"),
        **parts,
    )


def profile_fingerprint(s):
    """What a cached profile must share to be reused: granshear's bytes and valgrind's version."""
    return dict(granshear=s.granshear_sha, valgrind=s.valgrind_version)


def profile_all(s, rows, cache):
    """The profile of every dataset with a granshear row among `rows` and at most
    --profile-max disks, each cached as soon as it is made (none without valgrind)."""
    if not s.valgrind:
        return
    profiles = cache.setdefault("profiles", {})
    seen = set()
    for rid, d, code, _ in rows:
        stem = rid.rsplit("/", 1)[0]
        if code == "lammps" or stem in seen or d["n"] > s.args.profile_max:
            continue
        seen.add(stem)
        if profiles.get(stem, {}).get("fingerprint") == profile_fingerprint(s):
            continue
        print(f"speed: profiling {stem} under callgrind", flush=True)
        profiles[stem] = dict(fingerprint=profile_fingerprint(s), **profile(s, d))
        save_cache(s.work, cache)


def profile_stats(p):
    """A profile's figures, each None when unknown: listed pairs per disk; the pair loop's
    instructions and mispredicted conditional branches per listed pair per evaluation; the
    whole step's instructions per atom-step; a list build's instructions per disk; the
    evaluations and builds counted."""
    if not p:
        return None
    natoms, pairs = p["natoms"], p.get("listed_pairs")
    loop, step, build = (callgrind.Calls(**p[k]) for k in ("pair_loop", "step", "build"))
    per_pair = loop.per(pairs) or {}
    return dict(
        pairs_per_disk=pairs / natoms if pairs else None,
        ir_per_pair=per_pair.get("Ir"),
        misses_per_pair=per_pair.get("Bcm"),
        ir_per_atom_step=(step.per(natoms) or {}).get("Ir"),
        build_ir_per_disk=(build.per(natoms) or {}).get("Ir"),
        evaluations=loop.count,
        builds=build.count,
        steps=p["steps"],
        instructions=p.get("instructions"),
    )


def profile_table(profiles, rows):
    """The profile table's markdown lines for the datasets of `rows` that have a profile."""
    head = [
        "case",
        "N",
        "order",
        "temp",
        "steps profiled",
        "instruction set",
        "pairs listed per disk",
        "pair loop: instructions per listed pair",
        "pair loop: mispredicted branches per listed pair",
        "whole step: instructions per atom-step",
        "list build: instructions per disk",
        "evaluations / list builds",
    ]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * 4 + "---:|" + "---|" + "---:|" * 6]
    seen = set()
    for rid, d, _, _ in rows:
        stem = rid.rsplit("/", 1)[0]
        st = profile_stats(profiles.get(stem))
        if stem in seen or not st:
            continue
        seen.add(stem)
        cells = [d["case"], fmt(profiles[stem]["natoms"], "int"), d["order"], d["temp"]]
        cells += [fmt(st["steps"], "int"), st["instructions"] or "—"]
        cells += [fmt(st["pairs_per_disk"], "ratio"), fmt(st["ir_per_pair"], "ns")]
        cells += [fmt(st["misses_per_pair"], "ratio"), fmt(st["ir_per_atom_step"], "ns")]
        cells += [fmt(st["build_ir_per_disk"], "int"), f"{st['evaluations']:,} / {st['builds']:,}"]
        out.append("| " + " | ".join(cells) + " |")
    if len(out) == 2:
        return []
    return [
        "",
        "Profile of the granshear rows (callgrind, one thread, the row's scene cut to the steps "
        "shown; instructions are counted exactly, mispredicted conditional branches are those "
        "of valgrind's branch model, not the CPU's; a pair across blocks counts in both rows):",
        "",
        *out,
    ]


def triad(program, threads):
    """(GB/s, the triad's output) at `threads` threads; (None, why) when not measured."""
    if program is None:
        return None, "not measured (--triad none)"
    if not os.access(program, os.X_OK):
        return (
            None,
            f"not measured: no triad program at {program} (build target granshear_triad, or "
            "--triad PATH)",
        )
    env = {**os.environ, "OMP_NUM_THREADS": str(threads)}
    out = capture([program], env=env)
    m = re.search(r"([0-9.]+) GB/s", out)
    if not m:
        raise RuntimeError(f"{program} printed no GB/s figure: {tail_of(out)}")
    return float(m.group(1)), out.strip()


def machine():
    """'model, CPUs, allowed, RAM' of this machine (lscpu, /proc/meminfo), what is known."""
    model, cpus = "unknown", os.cpu_count()
    try:
        for ln in capture(["lscpu"]).splitlines():
            key, _, value = ln.partition(":")
            if key.strip() == "Model name":
                model = value.strip()
            elif key.strip() == "CPU(s)":
                cpus = value.strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    mem = ""
    try:
        with open("/proc/meminfo") as f:
            kb = int(next(ln for ln in f if ln.startswith("MemTotal")).split()[1])
        mem = f", {kb / 1048576:.1f} GiB RAM"
    except (OSError, StopIteration, ValueError):
        pass
    return f"{model}, {cpus} CPUs, {len(os.sched_getaffinity(0))} allowed{mem}"


# ------------------------------------------------------------------------------------- cache


def cache_path(work):
    return os.path.join(work, "speed-cache.json")


def load_cache(work, fresh=False):
    """The cached measurements of WORKDIR (empty when `fresh`, absent or of another version)."""
    path = cache_path(work)
    empty = {"version": CACHE_VERSION, "rows": {}}
    if fresh or not os.path.exists(path):
        return empty
    with open(path) as f:
        c = json.load(f)
    return c if c.get("version") == CACHE_VERSION else empty


def save_cache(work, cache):
    atomic_write_json(cache_path(work), cache)


def fingerprint(s, code, k):
    """What a cached measurement must share to be reused: the program's bytes and how it runs."""
    if code == "lammps":
        return dict(lmp=s.lmp_id, rss=bool(s.gnu_time))
    return dict(granshear=s.granshear_sha, threads=k, rss=bool(s.gnu_time))


# ------------------------------------------------------------------------------------ report


def fmt(x, kind="rate"):
    """A table cell: rate 1.23e6, ratio 0.97, int 1,024, else one decimal; None a dash."""
    if x is None:
        return "—"
    if kind == "rate":
        return f"{x:.2e}".replace("e+0", "e").replace("e+", "e")
    if kind == "ratio":
        return f"{x:.2f}"
    if kind == "int":
        return f"{round(x):,}"
    return f"{x:.1f}"


def row_stats(cache, rid):
    """Median rate (and ns per atom-step), run count, spread (max/min − 1), peak RSS per disk
    (bytes), median list builds, steps and disks of a row's cached runs, or None."""
    runs = cache["rows"].get(rid, {}).get("runs", [])
    if not runs:
        return None
    rates = [r["rate"] for r in runs]
    rss = [r["rss_kB"] for r in runs if r["rss_kB"] is not None]
    builds = [r["list_builds"] for r in runs if r["list_builds"] is not None]
    return dict(
        rate=statistics.median(rates),
        ns=1e9 / statistics.median(rates),
        runs=len(runs),
        spread=max(rates) / min(rates) - 1,
        rss_per_disk=max(rss) * 1024 / runs[0]["natoms"] if rss else None,
        builds=statistics.median(builds) if builds else None,
        steps=runs[0]["steps"],
        natoms=runs[0]["natoms"],
    )


def _get(stats, key):
    return stats[key] if stats else None


def _ratio(a, b):
    return a / b if a and b else None


def baseline(cache, d):
    """LAMMPS's baseline rate of a dataset and its text: for periodic rows the faster of its two
    orders at that N and temperature (saying so when only one was measured)."""
    orders = ORDERS if d["case"] == "periodic" else [d["order"]]
    known = []
    for o in orders:
        st = row_stats(cache, f"{d['case']}/{d['n']}/{o}/{d['temp']}/lammps")
        if st:
            known.append((st["rate"], o))
    base, order = max(known) if known else (None, None)
    text = fmt(base)
    if base and d["case"] == "periodic":
        text += f" ({order}" + (")" if len(known) == len(ORDERS) else ", the only order measured)")
    return base, text


# What a step streams at least, per disk: x, y, vx, vy, fx, fy read and written (6 arrays of
# 8 B, twice: 96 B) and a 4-byte id for each of ~6 listed pairs (24 B). At the triad's bandwidth
# this takes STREAMED_BYTES / (GB/s) ns: the floor of a memory-bound step.
STREAMED_BYTES = 120


def bandwidth_use(ns, gbps):
    """The share of a step's time `ns` the floor above takes at `gbps` (None when either is
    unknown): 1 would be a step bound by memory bandwidth alone."""
    if ns is None or not gbps:
        return None
    return STREAMED_BYTES / gbps / ns


def tables(cache, rows, threads, bandwidth=None, profiles=None):
    """The report's markdown: the rows' table, then (periodic rows) the cost per atom-step
    against N, then the profile table; `threads` the granshear thread counts asked (the first
    two are shown); `bandwidth` the triad's {threads: (GB/s or None, text)}, for the
    bandwidth-use columns; `profiles` {dataset: profile} of these binaries (the pair loop's
    instructions per listed pair)."""
    profiles = profiles or {}
    k1 = threads[0]
    k2 = threads[1] if len(threads) > 1 else None
    gbps = {k: v[0] for k, v in (bandwidth or {}).items()}
    head = [
        "case",
        "N",
        "order",
        "temp",
        "steps",
        "LAMMPS atom-steps/s (baseline)",
        "LAMMPS this order",
    ]
    head += [f"granshear {k1}t", f"{k1}t / LAMMPS"]
    if k2:
        head += [f"granshear {k2}t", f"{k2}t / {k1}t", f"{k2}t / LAMMPS"]
    head += ["RSS B/disk LAMMPS", f"RSS B/disk granshear {k1}t", f"ns/atom-step {k1}t"]
    head += [f"ns/atom-step {k2}t"] if k2 else []
    head += [f"bandwidth use {k1}t"] + ([f"bandwidth use {k2}t"] if k2 else [])
    head += ["instructions per listed pair"]
    head += ["ns/atom-step LAMMPS", "list builds LAMMPS / granshear", "runs, spread (max/min − 1)"]
    table = ["| " + " | ".join(head) + " |", "|" + "---|" * 4 + "---:|" * (len(head) - 4)]
    lines_of, cost = {}, {}
    for rid, d, _, _ in rows:
        lines_of.setdefault(rid.rsplit("/", 1)[0], d)
    for stem, d in lines_of.items():
        lam = row_stats(cache, stem + "/lammps")
        g1 = row_stats(cache, f"{stem}/granshear{k1}t")
        g2 = row_stats(cache, f"{stem}/granshear{k2}t") if k2 else None
        base, base_text = baseline(cache, d)
        some = lam or g1 or g2
        cells = [d["case"], fmt(_get(some, "natoms") or d["n"], "int"), d["order"], d["temp"]]
        cells += [fmt(_get(some, "steps"), "int"), base_text, fmt(_get(lam, "rate"))]
        cells += [fmt(_get(g1, "rate")), fmt(_ratio(_get(g1, "rate"), base), "ratio")]
        if k2:
            cells += [
                fmt(_get(g2, "rate")),
                fmt(_ratio(_get(g2, "rate"), _get(g1, "rate")), "ratio"),
            ]
            cells += [fmt(_ratio(_get(g2, "rate"), base), "ratio")]
        cells += [fmt(_get(lam, "rss_per_disk"), "int"), fmt(_get(g1, "rss_per_disk"), "int")]
        cells += [fmt(_get(g1, "ns"), "ns")] + ([fmt(_get(g2, "ns"), "ns")] if k2 else [])
        cells += [fmt(bandwidth_use(_get(g1, "ns"), gbps.get(k1)), "ratio")]
        cells += [fmt(bandwidth_use(_get(g2, "ns"), gbps.get(k2)), "ratio")] if k2 else []
        cells += [fmt(_get(profile_stats(profiles.get(stem)), "ir_per_pair"), "ns")]
        cells += [
            fmt(_get(lam, "ns"), "ns"),
            f"{fmt(_get(lam, 'builds'), 'int')} / {fmt(_get(g1, 'builds'), 'int')}",
        ]
        cells += [
            " / ".join(
                f"{st['runs']}, {100 * st['spread']:.0f}%" if st else "—"
                for st in (lam, g1, g2)[: 3 if k2 else 2]
            )
        ]
        table.append("| " + " | ".join(cells) + " |")
        if d["case"] == "periodic":
            cost.setdefault(d["n"], {})[(d["temp"], d["order"])] = (
                _get(g1, "ns"),
                _get(g2, "ns"),
                _get(lam, "ns"),
            )
    if cost:
        keys = [(t, o) for t in TEMPS for o in ORDERS if any((t, o) in v for v in cost.values())]
        legend = f"granshear {k1}t" + (f" · {k2}t" if k2 else "") + " · LAMMPS"
        table += ["", f"Cost per atom-step against N (ns; {legend}):", ""]
        table.append("| N | " + " | ".join(f"{t}, {o}" for t, o in keys) + " |")
        table.append("|---:|" + "---:|" * len(keys))
        for n in sorted(cost):
            cells = []
            for key in keys:
                v = cost[n].get(key)
                cells.append(" · ".join(fmt(x, "ns") for x in (v if k2 else v[::2])) if v else "—")
            table.append(f"| {n:,} | " + " | ".join(cells) + " |")
    return table + profile_table(profiles, rows)


def header(s, bandwidth, started, now=None, argv=None):
    """The report's header lines: command, dates, programs, machine, bandwidth, how rows are
    measured."""
    now = now or datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    argv = sys.argv if argv is None else argv
    threads = "threads set by `[run] threads = K` and OMP_NUM_THREADS=K"
    rss_how = (
        "alone, by GNU time"
        if s.gnu_time
        else "as this script's child: includes this script's own peak"
    )
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out = [
        "# granshear and LAMMPS, side by side (validation/lammps/speed.py, issue 13)",
        "",
        f"- command: `{shlex.join([sys.executable, *argv])}`",
        f"- date: {started} to {now}",
        f"- granshear: `{s.granshear}`, {s.granshear_version} (sha256 {s.granshear_sha[:12]}); "
        f"{threads}",
        f"- LAMMPS: `{shlex.join(lmp_command(s.lmp))}`, {s.lmp_version}; one rank, "
        "OMP_NUM_THREADS=1",
        f"- machine: {machine()}",
    ]
    for k, (_, text) in bandwidth.items():
        out.append(f"- memory bandwidth (STREAM-like triad), OMP_NUM_THREADS={k}: {text}")
    b1, b2 = bandwidth.get(1, (None,))[0], bandwidth.get(2, (None,))[0]
    if b1 and b2:
        out.append(
            f"- two-thread ceiling of a memory-bound code (triad 2 threads / 1 thread): {b2 / b1:.2f}"
        )
    out += [
        f"- each row: median of its runs ({s.args.repeats} asked), interleaved (round-robin over "
        "the rows); atom-steps/s = all disks (walls included) x steps / each code's own "
        "run-loop time",
        "- LAMMPS baseline: for periodic rows the faster of its two orders at that N and "
        "temperature",
        f"- RSS: peak resident set of the whole command (ru_maxrss of the program {rss_how}), "
        f"bytes per disk; this script's own peak {own:.0f} MB",
        "- profile: "
        + (
            f"{s.valgrind_version} (callgrind, --branch-sim=yes), rows of at most "
            f"{s.args.profile_max:,} disks"
            if s.valgrind
            else "not made (no valgrind); profiles cached for this granshear are shown"
        ),
        "",
    ]
    return out


def report(s, cache, bandwidth, started):
    """speed.md and speed.json in WORKDIR from every cached row of these binaries (this
    selection's and earlier slices'); returns the markdown."""
    rows = [r for r in selected_rows(s.args, everything=True) if r[0] in cache["rows"]]
    rows = [r for r in rows if cache["rows"][r[0]].get("fingerprint") == fingerprint(s, r[2], r[3])]
    profiles = {
        stem: p
        for stem, p in cache.get("profiles", {}).items()
        if p.get("fingerprint", {}).get("granshear") == s.granshear_sha
    }
    tables_ = tables(cache, rows, s.args.threads, bandwidth, profiles)
    text = "\n".join(header(s, bandwidth, started) + tables_)
    text += "\n"
    atomic_write(os.path.join(s.work, "speed.md"), text)
    full = {
        rid: dict(
            median=row_stats(cache, rid),
            profile=profile_stats(profiles.get(rid.rsplit("/", 1)[0]))
            if "granshear" in rid
            else None,
            **cache["rows"][rid],
        )
        for rid, *_ in rows
    }
    atomic_write_json(os.path.join(s.work, "speed.json"), full)
    return text
