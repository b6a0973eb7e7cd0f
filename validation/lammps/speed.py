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
threads: OMP_NUM_THREADS=K, and `[run] threads = K` in the scene when `granshear scene --schema`
lists that key. Rates are atom-steps/s from each code's own timer of its run loop (LAMMPS "Loop
time", granshear summary.json); peak RSS is that of the whole command (GNU time's ru_maxrss of
the program alone: a child of this script would inherit the script's own peak), per disk.
Before the rows, a STREAM-like triad (validation/benchmark/triad.cpp, target granshear_triad)
measures the memory bandwidth at 1 and 2 threads: the two-thread ceiling of a memory-bound code.

Writes speed.md (also printed) and speed.json in WORKDIR; packings and every measurement are
kept there (speed-cache.json), so a killed run continues where it stopped and a rerun with other
--sizes/--cases/--only adds rows to the same table (measurements of another granshear or lmp
binary are discarded). Slices: --sizes 1024,4096 --cases periodic --temps hot --only 'periodic/
4096/*'; --list prints the row ids a selection measures."""
import argparse
import datetime
import fnmatch
import hashlib
import json
import multiprocessing
import os
import random
import re
import resource
import shlex
import shutil
import statistics
import subprocess
import sys
import traceback

from lammps_common import (
    LMP_HELP,
    LammpsError,
    box_of,
    checked_lmp,
    guarded,
    lammps_header,
    lmp_command,
    lmp_version,
    shear_script,
    tail_of,
    thermo_of,
)

SIZES = [1024, 4096, 16384, 65536, 262144, 1048576]
PREPARE_MAX, TILE_FROM = 16384, 4096
TEMPS = {"cold": 1e-3, "hot": 0.05}
ORDERS = ["spatial", "shuffled"]
CASES = ["periodic", "shear", "shear65536"]
DT, VELOCITY_SEED, SHUFFLE_SEED = 0.05, 7, 13
SHEAR_RATE, SHEAR_EVERY, BIG_SHEAR_N0, BIG_SHEAR_STEPS = 1e-3, 10, 65536, 200
CACHE_VERSION = 1
EXIT_STATUSES = """exit status:
  0  every selected row measured
  2  bad arguments
  3  crashed: LAMMPS, granshear or the triad failed (the failed program's last lines of output
     are printed); what was measured before stays in WORKDIR/speed-cache.json"""


def steps_of(n):
    return 2000 if n < 65536 else 200


def sizes_arg(text):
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
    try:
        got = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        got = []
    if not got or min(got) < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: a comma-separated list of thread counts >= 1")
    return got


def parse_arguments(argv=None):
    p = argparse.ArgumentParser(
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=EXIT_STATUSES,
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
    p.add_argument(
        "--cases", type=choices_arg(CASES), default=CASES, help=f"default {','.join(CASES)}"
    )
    p.add_argument(
        "--orders", type=choices_arg(ORDERS), default=ORDERS, help=f"default {','.join(ORDERS)}"
    )
    p.add_argument(
        "--temps", type=choices_arg(list(TEMPS)), default=list(TEMPS), help="default cold,hot"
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
        help="the triad program (default granshear_triad beside GRANSHEAR; 'none': skip the bandwidth)",
    )
    p.add_argument(
        "--gnu-time",
        default="/usr/bin/time",
        help="GNU time, which reports a command's own peak RSS (default /usr/bin/time; if absent the "
        "RSS of a direct child is used and flagged: it includes this script's own peak)",
    )
    p.add_argument("--fresh", action="store_true", help="discard the cached measurements")
    a = p.parse_args(argv)
    if a.repeats < 1:
        p.error("--repeats must be >= 1")
    return a


ARGS = parse_arguments()
WORK = os.path.abspath(ARGS.work)


# ---------------------------------------------------------------- data files (in a child process)


def atomic_write(path, text):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def read_packing(path):
    """(title words, atoms [[fields]], velocities {id: [fields]}) of a periodic granshear file."""
    title, atoms, vel, section = None, [], {}, None
    with open(path) as f:
        for ln in f:
            if title is None:
                title = ln.split()
                continue
            w = ln.split("#")[0].split()
            if not w:
                continue
            if w[0] in ("Atoms", "Velocities"):
                section = w[0]
            elif section == "Atoms" and len(w) == 10:
                atoms.append(w)
            elif section == "Velocities" and len(w) == 7:
                vel[int(w[0])] = w
    return title, atoms, vel


def title_with(title, **values):
    w = list(title)
    for key, value in values.items():
        w[w.index(key) + 1] = str(value)
    return " ".join(w)


def write_packing(path, title, lx, ly, ntypes, atoms, vel):
    """A periodic data file in granshear's layout: `atoms` rows [id, type, d, rho, x, y, z, ix,
    iy, iz] (strings), `vel` rows [id, vx, vy] in the same order."""
    out = [title, "", f"{len(atoms)} atoms", f"{ntypes} atom types", ""]
    out += [f"0 {lx!r} xlo xhi", f"0 {ly!r} ylo yhi", "-0.5 0.5 zlo zhi", "", "Atoms # sphere", ""]
    out += [" ".join(a) for a in atoms]
    out += ["", "Velocities", ""]
    out += [f"{i} {vx!r} {vy!r} 0 0 0 0" for i, vx, vy in vel]
    atomic_write(path, "\n".join(out) + "\n")


def tile(src, k, dst):
    """k x k copies of the periodic packing `src`, shifted by multiples of L_x, L_y, new ids."""
    title, atoms, _ = read_packing(src)
    lx, ly = box_of(src)
    n, out = len(atoms), []
    for b in range(k):
        for a in range(k):
            base = (b * k + a) * n
            for w in atoms:
                x, y = float(w[4]) + a * lx, float(w[5]) + b * ly
                out.append([str(base + int(w[0])), w[1], w[2], w[3], repr(x), repr(y), *w[6:]])
    ntypes = max(int(w[1]) for w in atoms)
    zero = [(int(w[0]), 0.0, 0.0) for w in out]
    big = title_with(title, N0=n * k * k, Lx=repr(k * lx), Ly=repr(k * ly))
    write_packing(dst, big, k * lx, k * ly, ntypes, out, zero)


def starts(quenched, n, temps, orders, stem):
    """The start files of one N: velocities (r.m.s. per component) drawn in spatial order, then
    the same state in shuffled order (lines permuted, ids renumbered); LAMMPS inputs beside."""
    title, atoms, _ = read_packing(quenched)
    lx, ly = box_of(quenched)
    ntypes = max(int(w[1]) for w in atoms)
    for temp in temps:
        rng = random.Random(VELOCITY_SEED)
        vel = [(int(w[0]), rng.gauss(0, TEMPS[temp]), rng.gauss(0, TEMPS[temp])) for w in atoms]
        for order in orders:
            name = f"{stem}_{temp}_{order}"
            data = os.path.join(WORK, name + ".data")
            if not os.path.exists(os.path.join(WORK, name + ".in")):
                if order == "spatial":
                    write_packing(data, " ".join(title), lx, ly, ntypes, atoms, vel)
                else:
                    perm = list(range(len(atoms)))
                    random.Random(SHUFFLE_SEED).shuffle(perm)
                    at = [[str(j + 1), *atoms[i][1:]] for j, i in enumerate(perm)]
                    vv = [(j + 1, vel[i][1], vel[i][2]) for j, i in enumerate(perm)]
                    write_packing(data, " ".join(title), lx, ly, ntypes, at, vv)
                steps = steps_of(n)
                script = lammps_header(data) + "\n".join(
                    [
                        "fix 1 all nve",
                        "fix 2 all enforce2d",
                        f"timestep {DT}",
                        f"thermo {steps}",
                        f"run {steps}",
                    ]
                )
                atomic_write(os.path.join(WORK, name + ".in"), script + "\n")


def shear_input(start, steps, name):
    """LAMMPS's input of a shear scene run (as issue 5's speed.py): Sigma every 10 steps with the
    kinetic part about the binned velocity profile (SPEC §4)."""
    _, ly = box_of(start)
    script = shear_script(start, "velocity", DT, steps, SHEAR_RATE, 0.0, SHEAR_EVERY)
    script = script.replace(
        "compute sa bulk stress/atom NULL pair",
        f"compute tp bulk temp/profile 1 0 0 y {max(1, round(ly / 1.4))}\n"
        "compute sa bulk stress/atom tp ke pair",
    )
    atomic_write(os.path.join(WORK, name + ".in"), script)


def in_child(target, *args):
    """Runs a data-file step in a forked process: its memory (a million-disk file as Python lists)
    is returned to the system, not kept as this script's peak (which children would inherit)."""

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


# ------------------------------------------------------------------------------- running commands


def file_sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def measured(cmd, log, cwd=None, env_threads=1):
    """Runs `cmd` with OMP_NUM_THREADS=env_threads, its output to `log`; returns (exit status,
    output, peak RSS in kB of the program alone)."""
    env = {**os.environ, "OMP_NUM_THREADS": str(env_threads)}
    rss_file = log + ".rss"
    full = [GNU_TIME, "-f", "%M", "-o", rss_file, *cmd] if GNU_TIME else list(cmd)
    with open(log, "w") as out:
        p = subprocess.Popen(
            full, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT
        )
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
    text = open(log, errors="replace").read()
    rss = usage.ru_maxrss
    if GNU_TIME:
        try:  # "Command exited with non-zero status N" may come first: the figure is the last line
            rss = int(open(rss_file).read().split()[-1])
        except (OSError, ValueError, IndexError):
            rss = None
    return p.returncode, text, rss


def granshear_ok(cmd, rc, text):
    if rc != 0:
        raise subprocess.CalledProcessError(rc, cmd, output=text)


def capture(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if r.returncode != 0:
        raise subprocess.CalledProcessError(r.returncode, cmd, r.stdout, r.stderr)
    return r.stdout


# ------------------------------------------------------------------------------------------- rows


def selected_rows(everything=False):
    """[(row id, dataset, code, threads)]: LAMMPS and granshear rows of each dataset together;
    `everything`: all of them, whatever --sizes, --cases, --orders, --temps and --only say."""
    cases, sizes, temps, orders = ARGS.cases, ARGS.sizes, ARGS.temps, ARGS.orders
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
        codes = [("lammps", 1)] + [(f"granshear{k}t", k) for k in ARGS.threads]
        for code, k in codes:
            rid = f"{stem}/{code}"
            if (
                everything
                or not ARGS.only
                or any(fnmatch.fnmatchcase(rid, pat) for pat in ARGS.only)
            ):
                rows.append((rid, d, code, k))
    return rows


def name_of(d):
    if d["case"] == "periodic":
        return f"periodic{d['n']}_{d['temp']}_{d['order']}"
    return d["case"]


def prepare(rows):
    """Every data file, scene and LAMMPS input the selected rows need (kept in WORKDIR)."""
    need = {}
    for _, d, _, _ in rows:
        need.setdefault((d["case"], d["n"]), set()).add((d["temp"], d["order"]))
    for (case, n), variants in sorted(need.items()):
        if case == "periodic":
            temps = sorted({t for t, _ in variants})
            orders = sorted({o for _, o in variants})
            if all(
                os.path.exists(os.path.join(WORK, f"periodic{n}_{t}_{o}.in"))
                for t in temps
                for o in orders
            ):
                continue
            quenched = (
                quench_periodic(n) if n <= PREPARE_MAX else os.path.join(WORK, f"tiled{n}.data")
            )
            if n > PREPARE_MAX and not os.path.exists(quenched):
                k = round((n / TILE_FROM) ** 0.5)
                print(f"speed: tiling {k} x {k} copies of the {TILE_FROM}-disk packing", flush=True)
                in_child(tile, quench_periodic(TILE_FROM), k, quenched)
            print(f"speed: writing the start files of N = {n}", flush=True)
            in_child(starts, quenched, n, temps, orders, f"periodic{n}")
        else:
            prepare_shear(case, n)


def quench_periodic(n):
    quenched = os.path.join(WORK, f"quenched{n}.data")
    if not os.path.exists(quenched):
        prep = os.path.join(WORK, f"prep{n}.toml")
        atomic_write(prep, periodic_scene(n, 1, 1) + "")
        print(f"speed: quenching N = {n} (granshear prepare)", flush=True)
        capture([GRANSHEAR, "prepare", prep, "-o", quenched + ".tmp"])
        os.replace(quenched + ".tmp", quenched)
    return quenched


def periodic_scene(n, steps, threads):
    text = (
        f'[packing]\nN0 = {n}\nwalls = false\nforce_tolerance = 1e-6\n[shear]\nmode = "none"\n'
        f"[run]\ntime = {steps * DT!r}\ndt = {DT}\nsample_every = {steps}\nprogress = false\n"
        'engine = "cells"\n'
    )
    return text + (f"threads = {threads}\n" if THREADS_KEY else "")


def shear_scene(case, threads):
    """`scene --default`, quiet; N0 = 65,536, quenched to 1e-6 and run 200 steps for shear65536."""
    text = DEFAULT_SCENE.replace("\nprogress = true", "\nprogress = false")
    if case == "shear65536":
        text = re.sub(r"\nN0 = \d+", f"\nN0 = {BIG_SHEAR_N0}", text)
        text = re.sub(r"\nforce_tolerance = [^\n#]*", "\nforce_tolerance = 1e-6 ", text)
        text = re.sub(r"\nstrain = [^\n]*", "\n# strain: unset", text)
        text = re.sub(r"\n# time: [^\n]*", f"\ntime = {BIG_SHEAR_STEPS * DT!r}", text)
    if THREADS_KEY:  # `scene --default` names every key: replace its threads line, else add one
        text, n = re.subn(r"\nthreads = [^\n]*", f"\nthreads = {threads}", text)
        if not n:
            text = text.replace("\n[run]\n", f"\n[run]\nthreads = {threads}\n")
    return text


def shear_steps(case):
    return BIG_SHEAR_STEPS if case == "shear65536" else round(1.0 / SHEAR_RATE / DT)


def prepare_shear(case, n0):
    data = os.path.join(WORK, case + ".data")
    if os.path.exists(os.path.join(WORK, case + ".in")):
        return
    scene = os.path.join(WORK, case + "_prepare.toml")
    atomic_write(scene, shear_scene(case, 1))
    print(f"speed: preparing the {case} scene's packing (granshear prepare)", flush=True)
    capture([GRANSHEAR, "prepare", scene, "-o", data + ".tmp"])
    os.replace(data + ".tmp", data)
    in_child(shear_input, data, shear_steps(case), case)


def natoms_of(data):
    with open(data) as f:
        for ln in f:
            w = ln.split()
            if len(w) == 2 and w[1] == "atoms":
                return int(w[0])
    raise RuntimeError(f"{data}: no atoms count")


def measure(rid, d, code, k):
    """One run of a row: {rate, seconds, steps, natoms, rss_kB, list_builds}."""
    name = name_of(d)
    data = os.path.join(WORK, name + ".data")
    natoms = natoms_of(data)
    logs = os.path.join(WORK, "logs")
    os.makedirs(logs, exist_ok=True)
    log = os.path.join(logs, rid.replace("/", "_") + ".log")
    if code == "lammps":
        cmd = lmp_command(LMP) + ["-in", os.path.join(WORK, name + ".in"), "-log", "none"]
        rc, text, rss = measured(cmd, log, cwd=WORK, env_threads=1)
        out = checked_lmp(cmd, WORK, rc, text)
        rows, seconds = thermo_of(out, f"lmp printed no thermo rows for {name}.in")
        steps = max(rows)
        builds = None
        m = re.search(r"Neighbor list builds = (\d+)", out)
        if m:
            builds = int(m.group(1))
    else:
        if d["case"] == "periodic":
            scene_text = periodic_scene(d["n"], steps_of(d["n"]), k)
        else:
            scene_text = shear_scene(d["case"], k)
        scene = os.path.join(WORK, f"{name}_{code}.toml")
        atomic_write(scene, scene_text)
        run_dir = os.path.join(WORK, "runs", f"{name}_{code}")
        os.makedirs(os.path.dirname(run_dir), exist_ok=True)
        cmd = [GRANSHEAR, "run", scene, "--overwrite", "--from", data, "-o", run_dir]
        rc, text, rss = measured(cmd, log, env_threads=k)
        granshear_ok(cmd, rc, text)
        perf = json.load(open(os.path.join(run_dir, "summary.json")))["performance"]
        seconds, steps, builds = perf["seconds"], perf["steps"], perf.get("list_builds")
    want = steps_of(d["n"]) if d["case"] == "periodic" else shear_steps(d["case"])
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


# ------------------------------------------------------------------------------------------ cache


def load_cache():
    path = os.path.join(WORK, "speed-cache.json")
    if ARGS.fresh or not os.path.exists(path):
        return {"version": CACHE_VERSION, "rows": {}}
    c = json.load(open(path))
    if c.get("version") != CACHE_VERSION:
        return {"version": CACHE_VERSION, "rows": {}}
    return c


def save_cache(cache):
    atomic_write(os.path.join(WORK, "speed-cache.json"), json.dumps(cache, indent=1) + "\n")


def fingerprint(code, k):
    """What a cached measurement must share to be reused: the program's bytes and how it runs."""
    if code == "lammps":
        return dict(lmp=LMP_ID, rss=bool(GNU_TIME))
    return dict(granshear=GRANSHEAR_SHA, threads=k, threads_key=THREADS_KEY, rss=bool(GNU_TIME))


# ---------------------------------------------------------------------------------- the report


def fmt(x, kind="rate"):
    if x is None:
        return "—"
    if kind == "rate":
        return f"{x:.2e}".replace("e+0", "e").replace("e+", "e")
    if kind == "ratio":
        return f"{x:.2f}"
    if kind == "int":
        return f"{round(x):,}"
    return f"{x:.1f}"


def triad(threads):
    if TRIAD is None:
        return None, "not measured (--triad none)"
    if not os.access(TRIAD, os.X_OK):
        return (
            None,
            f"not measured: no triad program at {TRIAD} (build target granshear_triad, or --triad PATH)",
        )
    env = {**os.environ, "OMP_NUM_THREADS": str(threads)}
    r = subprocess.run([TRIAD], capture_output=True, text=True, env=env, stdin=subprocess.DEVNULL)
    if r.returncode != 0:
        raise subprocess.CalledProcessError(r.returncode, [TRIAD], r.stdout, r.stderr)
    m = re.search(r"([0-9.]+) GB/s", r.stdout)
    if not m:
        raise RuntimeError(f"{TRIAD} printed no GB/s figure: {tail_of(r.stdout)}")
    return float(m.group(1)), r.stdout.strip()


def machine():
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
        kb = int(next(ln for ln in open("/proc/meminfo") if ln.startswith("MemTotal")).split()[1])
        mem = f", {kb / 1048576:.1f} GiB RAM"
    except (OSError, StopIteration, ValueError):
        pass
    return f"{model}, {cpus} CPUs, {len(os.sched_getaffinity(0))} allowed{mem}"


def row_stats(cache, rid):
    """Median rate and the rest of a row's cached runs, or None."""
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


def get(s, key):
    return s[key] if s else None


def ratio(a, b):
    return a / b if a and b else None


def report(cache, bandwidth, started):
    """speed.md and speed.json from every cached row of these binaries (this selection's and
    earlier slices'), printed."""
    rows = [r for r in selected_rows(everything=True) if r[0] in cache["rows"]]
    rows = [r for r in rows if cache["rows"][r[0]].get("fingerprint") == fingerprint(r[2], r[3])]
    k1 = ARGS.threads[0]
    k2 = ARGS.threads[1] if len(ARGS.threads) > 1 else None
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
    head += ["ns/atom-step LAMMPS", "list builds LAMMPS / granshear", "runs, spread (max/min − 1)"]
    table = ["| " + " | ".join(head) + " |", "|" + "---|" * 4 + "---:|" * (len(head) - 4)]
    lines_of, cost = {}, {}
    for rid, d, _, _ in rows:
        lines_of.setdefault(rid.rsplit("/", 1)[0], d)
    for stem, d in lines_of.items():
        lam = row_stats(cache, stem + "/lammps")
        g1 = row_stats(cache, f"{stem}/granshear{k1}t")
        g2 = row_stats(cache, f"{stem}/granshear{k2}t") if k2 else None
        orders = [d["order"]]
        if d["case"] == "periodic":
            orders = ORDERS
        known = []
        for o in orders:
            s = row_stats(cache, f"{d['case']}/{d['n']}/{o}/{d['temp']}/lammps")
            if s:
                known.append((s["rate"], o))
        base, base_order = max(known) if known else (None, None)
        base_text = fmt(base)
        if base and d["case"] == "periodic":
            base_text += f" ({base_order}" + (
                ")" if len(known) == len(ORDERS) else ", the only order measured)"
            )
        some = lam or g1 or g2
        cells = [d["case"], fmt(get(some, "natoms") or d["n"], "int"), d["order"], d["temp"]]
        cells += [fmt(get(some, "steps"), "int"), base_text, fmt(get(lam, "rate"))]
        cells += [fmt(get(g1, "rate")), fmt(ratio(get(g1, "rate"), base), "ratio")]
        if k2:
            cells += [fmt(get(g2, "rate")), fmt(ratio(get(g2, "rate"), get(g1, "rate")), "ratio")]
            cells += [fmt(ratio(get(g2, "rate"), base), "ratio")]
        cells += [fmt(get(lam, "rss_per_disk"), "int"), fmt(get(g1, "rss_per_disk"), "int")]
        cells += [fmt(get(g1, "ns"), "ns")] + ([fmt(get(g2, "ns"), "ns")] if k2 else [])
        cells += [
            fmt(get(lam, "ns"), "ns"),
            f"{fmt(get(lam, 'builds'), 'int')} / {fmt(get(g1, 'builds'), 'int')}",
        ]
        cells += [
            " / ".join(
                f"{s['runs']}, {100 * s['spread']:.0f}%" if s else "—"
                for s in (lam, g1, g2)[: 3 if k2 else 2]
            )
        ]
        table.append("| " + " | ".join(cells) + " |")
        if d["case"] == "periodic":
            cost.setdefault(d["n"], {})[(d["temp"], d["order"])] = (
                get(g1, "ns"),
                get(g2, "ns"),
                get(lam, "ns"),
            )

    now = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    threads = (
        "threads set by `[run] threads = K` and OMP_NUM_THREADS=K"
        if THREADS_KEY
        else "no `[run] threads` key in its schema: K threads set by OMP_NUM_THREADS=K alone"
    )
    rss_how = (
        "alone, by GNU time"
        if GNU_TIME
        else "as this script's child: includes this script's own peak"
    )
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out = [
        "# granshear and LAMMPS, side by side (validation/lammps/speed.py, issue 13)",
        "",
        f"- command: `{shlex.join([sys.executable, *sys.argv])}`",
        f"- date: {started} to {now}",
        f"- granshear: `{GRANSHEAR}`, {GRANSHEAR_VERSION} (sha256 {GRANSHEAR_SHA[:12]}); {threads}",
        f"- LAMMPS: `{shlex.join(lmp_command(LMP))}`, {LMP_VERSION}; one rank, OMP_NUM_THREADS=1",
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
        f"- each row: median of its runs ({ARGS.repeats} asked), interleaved (round-robin over the rows); "
        "atom-steps/s = all disks (walls included) x steps / each code's own run-loop time",
        "- LAMMPS baseline: for periodic rows the faster of its two orders at that N and temperature",
        f"- RSS: peak resident set of the whole command (ru_maxrss of the program {rss_how}), bytes per "
        f"disk; this script's own peak {own:.0f} MB",
        "",
    ]
    out += table
    if cost:
        keys = [(t, o) for t in TEMPS for o in ORDERS if any((t, o) in v for v in cost.values())]
        legend = f"granshear {k1}t" + (f" · {k2}t" if k2 else "") + " · LAMMPS"
        out += ["", f"Cost per atom-step against N (ns; {legend}):", ""]
        out.append("| N | " + " | ".join(f"{t}, {o}" for t, o in keys) + " |")
        out.append("|---:|" + "---:|" * len(keys))
        for n in sorted(cost):
            cells = []
            for key in keys:
                v = cost[n].get(key)
                cells.append(" · ".join(fmt(x, "ns") for x in (v if k2 else v[::2])) if v else "—")
            out.append(f"| {n:,} | " + " | ".join(cells) + " |")
    text = "\n".join(out) + "\n"
    atomic_write(os.path.join(WORK, "speed.md"), text)
    full = {rid: dict(median=row_stats(cache, rid), **cache["rows"][rid]) for rid, *_ in rows}
    atomic_write(os.path.join(WORK, "speed.json"), json.dumps(full, indent=1) + "\n")
    print(text, end="")


# ----------------------------------------------------------------------------------------- main


def main():
    global GRANSHEAR, LMP, GNU_TIME, TRIAD, THREADS_KEY, GRANSHEAR_SHA, GRANSHEAR_VERSION, LMP_ID, LMP_VERSION
    global DEFAULT_SCENE
    started = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    GRANSHEAR = (
        os.path.abspath(ARGS.granshear)
        if os.sep in ARGS.granshear
        else shutil.which(ARGS.granshear)
    )
    if not GRANSHEAR or not os.access(GRANSHEAR, os.X_OK):
        raise RuntimeError(f"no granshear program {ARGS.granshear}")
    LMP = ARGS.lmp
    rows = selected_rows()
    if ARGS.list:
        print("\n".join(r[0] for r in rows))
        return
    if not rows:
        raise RuntimeError("no row selected (see --list)")
    os.makedirs(WORK, exist_ok=True)
    GNU_TIME = ARGS.gnu_time if ARGS.gnu_time and os.access(ARGS.gnu_time, os.X_OK) else None
    if not GNU_TIME:
        print(
            f"speed: warning: no GNU time at {ARGS.gnu_time!r}: RSS includes this script's own peak",
            flush=True,
        )
    TRIAD = (
        None
        if ARGS.triad == "none"
        else ARGS.triad or os.path.join(os.path.dirname(GRANSHEAR), "granshear_triad")
    )
    GRANSHEAR_VERSION = capture([GRANSHEAR, "--version"]).strip()
    GRANSHEAR_SHA = file_sha256(GRANSHEAR)
    schema = json.loads(capture([GRANSHEAR, "scene", "--schema"]))
    THREADS_KEY = any(e.get("table") == "run" and e.get("key") == "threads" for e in schema)
    DEFAULT_SCENE = capture([GRANSHEAR, "scene", "--default"])
    words = lmp_command(LMP)
    program = words[0] if os.sep in words[0] else shutil.which(words[0])
    LMP_VERSION = lmp_version(LMP, cwd=WORK)[0]
    LMP_ID = dict(
        command=words, sha256=file_sha256(program) if program and os.path.isfile(program) else None
    )
    if not (program and os.access(program, os.X_OK)):
        raise LammpsError(f"no LAMMPS program {words[0]}")

    bandwidth = {}
    for k in (1, 2):
        bandwidth[k] = triad(k)
        print(f"speed: memory bandwidth, {k} thread(s): {bandwidth[k][1]}", flush=True)

    prepare(rows)
    cache = load_cache()
    for rid, _, code, k in rows:  # measurements of other binaries or settings are dropped
        entry = cache["rows"].get(rid)
        if entry and entry.get("fingerprint") != fingerprint(code, k):
            del cache["rows"][rid]
    for r in range(ARGS.repeats):
        for rid, d, code, k in rows:
            entry = cache["rows"].setdefault(rid, dict(fingerprint=fingerprint(code, k), runs=[]))
            if len(entry["runs"]) > r:
                continue
            m = measure(rid, d, code, k)
            entry["runs"].append(m)
            save_cache(cache)
            rss = "—" if m["rss_kB"] is None else f"{m['rss_kB'] / 1024:.0f} MB"
            print(
                f"speed: [{r + 1}/{ARGS.repeats}] {rid}: {m['rate']:.3e} atom-steps/s, peak RSS {rss}",
                flush=True,
            )
    report(cache, bandwidth, started)


GRANSHEAR = LMP = GNU_TIME = TRIAD = THREADS_KEY = GRANSHEAR_SHA = GRANSHEAR_VERSION = None
LMP_ID = LMP_VERSION = DEFAULT_SCENE = None
guarded("speed", main)
