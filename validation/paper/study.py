#!/usr/bin/python3
"""Runs a study of the paper's measurements (issue 6) from a study file: for every N0 and
realization r one packing (seed = study seed + r, prepared once, used unsheared as the start of
every rate, applied stress and overshoot run), then every run of the flow curve, the
constant-force scan and the overshoot, each in its own run directory under OUT.

Resumable: a run whose summary.json says "complete" is never redone, an interrupted one with a
checkpoint is resumed, anything else is rerun. Parallel: --jobs K local workers (default: all
cores). Beyond one machine: --task i/n runs only every n-th task starting at i (Slurm job
arrays), and under `mpirun -n K` each rank takes its own slice (rank/size from Open MPI's
environment), a static task farm. `report.py OUT` merges whatever has finished.

Scenes are built as dicts and written with tomli_w after checking every key against
`granshear scene --schema` (validation/schema/scene_schema.py), so a misspelt key is refused by
name before anything runs. Progress: one line per finished task on stderr (done/total, elapsed,
time left estimated from the finished runs' seconds per unit of cost, cost ~ N0 x simulated
time, shared over the workers).
usage: study.py STUDY.toml -o OUT [--jobs K] [--task i/n] [--granshear PATH] [--list]"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor, as_completed

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "schema"))
import scene_schema  # noqa: E402

DEFAULTS = {
    "study": {"seed": 1000, "realizations": 4, "N0": [256], "phi": 0.85, "dt": 0.05},
    "flow_curve": {"rates": [], "transient": 10.0, "window": 100.0, "sample_every": 20},
    "constant_force": {"stresses": [], "flow_strain": 10.0, "t_max": 1e5, "stop_window": 1000.0,
                       "stop_strain": 1e-4, "sample_every": 100},
    "overshoot": {"phi": [], "rate": 1e-3, "strain": 1.0, "constraint": [False, True],
                  "sample_every": 10},
}


def fail(msg):
    sys.exit(f"study.py: {msg}")


def load(path):
    try:
        raw = tomllib.load(open(path, "rb"))
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{path}: {e}")
    study = {}
    for section, defaults in DEFAULTS.items():
        given = raw.pop(section, {})
        unknown = set(given) - set(defaults) - {"N0", "realizations"}
        if unknown:
            fail(f"{path}: [{section}] unknown keys {sorted(unknown)}; allowed {sorted(defaults)}")
        study[section] = {**defaults, **given}
    if raw:
        fail(f"{path}: unknown sections {sorted(raw)}; allowed {sorted(DEFAULTS)}")
    s = study["study"]
    if not (isinstance(s["realizations"], int) and 1 <= s["realizations"] <= 100000):
        fail(f"{path}: [study] realizations = {s['realizations']!r}: allowed integer 1 ... 100000")
    if not all(isinstance(n, int) and 2 <= n <= 10**8 for n in s["N0"]):
        fail(f"{path}: [study] N0 = {s['N0']!r}: allowed a list of integers 2 ... 1e8")
    for section in ("flow_curve", "constant_force", "overshoot"):
        # A part may override the study's sizes and realization count.
        study[section].setdefault("N0", s["N0"])
        study[section].setdefault("realizations", s["realizations"])
    for r in study["flow_curve"]["rates"]:
        if not (isinstance(r, (int, float)) and 0 < r <= 10):
            fail(f"{path}: [flow_curve] rates: {r!r} outside the allowed (0, 10]")
    cf = study["constant_force"]
    # One list for every N0, or a table N0 -> list (the yield stress falls with N0).
    if isinstance(cf["stresses"], list):
        cf["stresses"] = {str(n0): cf["stresses"] for n0 in cf["N0"]}
    for n0 in cf["N0"] if any(cf["stresses"].values()) else []:
        if str(n0) not in cf["stresses"]:
            fail(f"{path}: [constant_force] stresses has no list for N0 = {n0}")
        for x in cf["stresses"][str(n0)]:
            if not (isinstance(x, (int, float)) and 0 < x < 1):
                fail(f"{path}: [constant_force] stresses: {x!r} outside the allowed (0, 1)")
    for p in study["overshoot"]["phi"]:
        if not (isinstance(p, (int, float)) and 0 < p <= 2):
            fail(f"{path}: [overshoot] phi: {p!r} outside the allowed (0, 2]")
    return study


def packing_section(study, n0, r, phi):
    """Realization r's packing: the same for every run that starts from it."""
    return {"N0": n0, "phi": phi, "seed": study["study"]["seed"] + r}


def run_section(study, **more):
    return {"dt": study["study"]["dt"], "progress": False, **more}


def scene(packing, run, shear=None):
    """A scene as {table: {key: value}} (written by scene_schema.scene_text)."""
    return {"packing": packing, **({"shear": shear} if shear else {}), "run": run}


def tasks(study):
    """Every run of the study: (kind, N0, phi, realization, parameter, directory, scene dict)."""
    s, out = study["study"], []
    fc, cf, ov = study["flow_curve"], study["constant_force"], study["overshoot"]
    for n0 in fc["N0"]:
        for rate in fc["rates"]:
            for r in range(fc["realizations"]):
                sc = scene(packing_section(study, n0, r, s["phi"]),
                           run_section(study, strain=fc["transient"] + fc["window"],
                                       average_from=fc["transient"], sample_every=fc["sample_every"]),
                           {"rate": rate})
                out.append(("flow_curve", n0, s["phi"], r, rate, f"flow_curve/N{n0}/rate{rate:g}/r{r}", sc))
    for n0 in cf["N0"]:
        for stress in cf["stresses"].get(str(n0), []):
            for r in range(cf["realizations"]):
                sc = scene(packing_section(study, n0, r, s["phi"]),
                           run_section(study, time=cf["t_max"], sample_every=cf["sample_every"]),
                           {"mode": "force", "stress": stress, "stop_window": cf["stop_window"],
                            "stop_strain": cf["stop_strain"], "flow_strain": cf["flow_strain"]})
                out.append(("constant_force", n0, s["phi"], r, stress,
                            f"constant_force/N{n0}/stress{stress:g}/r{r}", sc))
    for n0 in ov["N0"]:
        for phi in ov["phi"]:
            for constrained in ov["constraint"]:
                for r in range(ov["realizations"]):
                    sc = scene(packing_section(study, n0, r, phi),
                               run_section(study, strain=ov["strain"], sample_every=ov["sample_every"]),
                               {"rate": ov["rate"], "linear_profile": bool(constrained)})
                    tag = "constrained" if constrained else "free"
                    out.append(("overshoot", n0, phi, r, tag, f"overshoot/N{n0}/phi{phi:g}/{tag}/r{r}", sc))
    return out


def scene_texts(schema, every):
    """Each task's scene as TOML, every key checked against the schema first (a typo in a study
    is refused by name before anything runs)."""
    try:
        return {t[5]: scene_schema.scene_text(schema, t[6], t[5]) for t in every}
    except scene_schema.SchemaError as e:
        fail(f"scene {e}")


def status(d):
    try:
        return json.load(open(os.path.join(d, "summary.json")))["status"]
    except (OSError, ValueError, KeyError):
        return None


def prepare(granshear, schema, out, study, n0, phi, r):
    path = os.path.join(out, "packings", f"N{n0}_phi{phi:g}_r{r}.data")
    if os.path.exists(path):
        return path
    scene = path[:-5] + ".toml"
    open(scene, "w").write(scene_schema.scene_text(
        schema, {"packing": packing_section(study, n0, r, phi), "run": run_section(study)}, scene))
    t0 = time.time()
    # Prepared under a name of this process's own, then renamed: two ranks preparing the same
    # packing at once write identical files, and no run ever sees half of one.
    mine = f"{path}.{os.getpid()}.data"
    subprocess.run([granshear, "prepare", scene, "-o", mine], check=True, stdout=subprocess.DEVNULL)
    json.dump({"seconds": time.time() - t0}, open(path[:-5] + ".time.json", "w"))
    os.replace(mine, path)
    return path


def execute(granshear, schema, out, study, task, text):
    kind, n0, phi, r, param, rel, _ = task
    d = os.path.join(out, "runs", rel)
    st = status(d)
    if st == "complete":
        return rel, "done before"
    packing = prepare(granshear, schema, out, study, n0, phi, r)
    if st == "interrupted" and os.path.exists(os.path.join(d, "checkpoint.txt")):
        cmd = [granshear, "run", "--resume", d]
    else:
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(os.path.dirname(d), exist_ok=True)
        path = d + ".toml"
        open(path, "w").write(text)
        cmd = [granshear, "run", path, "--from", packing, "-o", d]
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        return rel, f"FAILED (exit {r.returncode}): {r.stderr.strip().splitlines()[-1:]}"
    return rel, "ran"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--jobs", type=int, default=0)
    ap.add_argument("--task", default="")
    ap.add_argument("--granshear", default=os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "..", "build", "granshear"))
    ap.add_argument("--list", action="store_true", help="print the tasks of this slice and exit")
    a = ap.parse_args()
    study = load(a.study)
    env = os.environ
    if a.task:
        try:
            i, n = (int(x) for x in a.task.split("/"))
            assert 0 <= i < n
        except (ValueError, AssertionError):
            fail(f"--task {a.task!r}: expected i/n with 0 <= i < n")
    elif "OMPI_COMM_WORLD_RANK" in env:
        i, n = int(env["OMPI_COMM_WORLD_RANK"]), int(env["OMPI_COMM_WORLD_SIZE"])
    else:
        i, n = 0, 1
    jobs = a.jobs or (1 if n > 1 and "OMPI_COMM_WORLD_RANK" in env else os.cpu_count() or 1)
    every = tasks(study)
    mine = every[i::n]
    if a.list:
        for t in mine:
            print(t[5])
        return
    if not os.access(a.granshear, os.X_OK):
        fail(f"--granshear {a.granshear}: not an executable (build first: bash ci/build.sh)")
    schema = scene_schema.load_schema(a.granshear)
    texts = scene_texts(schema, mine)
    os.makedirs(os.path.join(a.out, "packings"), exist_ok=True)
    os.makedirs(os.path.join(a.out, "runs"), exist_ok=True)
    shutil.copyfile(a.study, os.path.join(a.out, "study.toml"))
    json.dump(study, open(os.path.join(a.out, "study.json"), "w"), indent=1)
    # Longest tasks first keeps every worker busy to the end (cost ~ N0 x simulated time;
    # constant-force runs may go to t_max).
    fc, cf, ov = study["flow_curve"], study["constant_force"], study["overshoot"]

    def cost(t):
        kind, n0, param = t[0], t[1], t[4]
        if kind == "flow_curve":
            return -n0 * (fc["transient"] + fc["window"]) / param
        if kind == "constant_force":
            return -n0 * cf["t_max"]
        return -n0 * ov["strain"] / ov["rate"]

    mine.sort(key=cost)
    print(f"slice {i}/{n}: {len(mine)} of {len(every)} tasks, {jobs} workers", flush=True)
    failed = 0
    t0 = time.time()
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        # Packings first (each distinct one once), then the runs that start from them.
        needed = sorted({(t[1], t[2], t[3]) for t in mine if status(os.path.join(a.out, "runs", t[5])) != "complete"})
        list(pool.map(lambda p: prepare(a.granshear, schema, a.out, study, *p), needed))

        def timed(t):
            start = time.time()
            rel, what = execute(a.granshear, schema, a.out, study, t, texts[t[5]])
            return t, rel, what, time.time() - start

        futures = [pool.submit(timed, t) for t in mine]
        progress = Progress(len(mine), jobs, -sum(cost(t) for t in mine), t0)
        for k, f in enumerate(as_completed(futures)):
            t, rel, what, seconds = f.result()
            failed += what.startswith("FAILED")
            print(f"[{k + 1}/{len(mine)}] {rel}: {what}", flush=True)
            progress.finished(-cost(t), seconds if what == "ran" else None)
    sys.exit(1 if failed else 0)


class Progress:
    """One stderr line per finished task: done/total, elapsed, and the time left estimated from
    the finished runs' seconds per unit of cost, over the remaining cost shared by the workers
    (a task done before costs nothing and is not counted in the rate)."""

    def __init__(self, total, workers, cost, t0):
        self.total, self.workers, self.left, self.t0 = total, workers, cost, t0
        self.done, self.ran_cost, self.ran_seconds = 0, 0.0, 0.0

    def finished(self, cost, seconds):
        self.done += 1
        self.left -= cost
        if seconds is not None:
            self.ran_cost += cost
            self.ran_seconds += seconds
        elapsed = time.time() - self.t0
        if self.ran_cost > 0:
            eta = f"about {clock(self.left * self.ran_seconds / self.ran_cost / self.workers)} left"
        else:
            eta = "time left unknown (no run finished yet)"
        print(f"study.py: {self.done}/{self.total} tasks done, {clock(elapsed)} elapsed, {eta}",
              file=sys.stderr, flush=True)


def clock(seconds):
    s = max(0, round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


if __name__ == "__main__":
    main()
