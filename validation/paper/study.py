#!/usr/bin/python3
"""Runs a study of the paper's measurements (issue 6) from a study file: for every N0 and
realization r one packing (seed = study seed + r, prepared once, used unsheared as the start of
every rate, applied stress and overshoot run), then every run of the flow curve, the
constant-force scan and the overshoot, each in its own run directory under OUT.

Validated first: before anything is written or anything is prepared or run, every key of the
study file is checked (type, range, unknown keys; a value that becomes a scene key is checked
against that key's range in `granshear scene --schema`, validation/schema/scene_schema.py).
Bad input of any kind (the study file, OUT, the options, a granshear without a results version)
exits 2 with one line on stderr naming the file, the key, the value given and what is allowed,
and writes nothing.

Cached by content: every run directory (OUT/runs/KEY/) and packing (OUT/packings/KEY.data) is
named by KEY, the first 16 hex digits of the SHA-256 of its scene's result-changing keys (those
the schema marks changes_results; canonical JSON, reals as floats) and granshear's results
version (`granshear --version`); a run's key also covers its packing's key. A run is "done
before" only when OUT/runs/KEY/summary.json says "complete"; an interrupted one with a
checkpoint is resumed; anything else is rerun. A changed study (seed, dt, a rate...) or a new
results version therefore never reuses a stale run or packing, and a study run into an OUT that
holds another one keeps the other one's record under OUT/studies/ID/ (said on stderr).
OUT/study.json is the record of the current study: its sections, its text and, per task, the
key of its run and packing (report.py reads the runs through it); OUT/study.toml is the text.
Every file this script writes is written to a temporary in the same directory, fsynced and
renamed, so a killed study never leaves a half-written file under its final name.

Parallel: --jobs K local workers (default: all cores), tasks longest first (cost ~ N0 x
simulated time), each to the next free worker. Beyond one machine: --task i/n runs only every
n-th task starting at i (Slurm job arrays), and under `mpirun -n K` (Open MPI's environment;
needs mpi4py, Debian's python3-mpi4py) a dynamic task farm: rank 0 hands out the packings, then
the next-longest run whose packing is ready, to whichever of the K - 1 worker ranks asks; each
worker runs one task at a time, its granshear with OMP_NUM_THREADS=1 (so give K = cores + 1).
`report.py OUT` merges whatever has finished. Progress: one line per finished task on stderr
(done/total, elapsed, time left estimated from the finished runs' seconds per unit of cost,
shared over the workers). At the end, the farm's efficiency: the CPU time of the tasks (their
granshear processes' user + system time, from os.wait4) over workers x wall time, printed and
recorded in OUT/study.json ("farm"; the record is otherwise the study's, and a rerun of the same
study is still the same study). Exit status: 0 every task done, 1 a task failed, 2 bad input.
usage: study.py STUDY.toml -o OUT [--jobs K] [--task i/n] [--granshear PATH] [--list]"""
import argparse
import copy
import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor, as_completed

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "schema"))
import scene_schema  # noqa: E402

DEFAULTS = {
    "study": {"seed": 1000, "realizations": 4, "N0": [256], "phi": 0.85, "dt": 0.05},
    "flow_curve": {
        "rates": [],
        "transient": 10.0,
        "transient_at": {},
        "window": 100.0,
        "sample_every": 20,
    },
    "constant_force": {
        "stresses": [],
        "flow_strain": 10.0,
        "t_max": 1e5,
        "stop_window": 1000.0,
        "stop_strain": 1e-4,
        "sample_every": 100,
    },
    "overshoot": {
        "phi": [],
        "rate": 1e-3,
        "strain": 1.0,
        "constraint": [False, True],
        "sample_every": 10,
    },
}


# ---- what each key of a study file may hold ----
def scene(table, key, within=None):
    """The range of the scene key [table] key (from the schema), optionally narrowed."""
    return {"scene": (table, key), "within": within}


def list_of(rule, nonempty=False):
    """A list of distinct values, each allowed by rule."""
    return {"list": rule, "nonempty": nonempty}


REALIZATIONS = {"type": "integer", "min": 1, "max": 100000}
N0_LIST = list_of(scene("packing", "N0"), nonempty=True)
PART = {"N0": N0_LIST, "realizations": REALIZATIONS}  # a part may override the study's
KEYS = {
    "study": {
        "seed": scene("packing", "seed"),
        "realizations": REALIZATIONS,
        "N0": N0_LIST,
        "phi": scene("packing", "phi"),
        "dt": scene("run", "dt"),
    },
    "flow_curve": {
        "rates": list_of(scene("shear", "rate")),
        "transient": scene("run", "average_from"),
        # A longer transient for some rates, a table rate -> strain ("0.003" = 40.0): where a
        # rate fails the momentum balance, lengthen its transient rather than drop it.
        "transient_at": {"rate_table": scene("run", "average_from")},
        "window": scene("run", "strain"),
        "sample_every": scene("run", "sample_every"),
        **PART,
    },
    "constant_force": {
        # A list for every N0, or a table N0 -> list (the yield stress falls with N0); the
        # report's analysis takes 0 < stress < 1.
        "stresses": {"list_or_table": list_of(scene("shear", "stress", within=(0, 1)))},
        "flow_strain": scene("shear", "flow_strain"),
        "t_max": scene("run", "time"),
        "stop_window": scene("shear", "stop_window"),
        "stop_strain": scene("shear", "stop_strain"),
        "sample_every": scene("run", "sample_every"),
        **PART,
    },
    "overshoot": {
        "phi": list_of(scene("packing", "phi")),
        "rate": scene("shear", "rate"),
        "strain": scene("run", "strain"),
        "constraint": list_of(scene("shear", "linear_profile")),
        "sample_every": scene("run", "sample_every"),
        **PART,
    },
}


class BadInput(Exception):
    """Input refused; the message is one line (exit status 2)."""


class TaskError(Exception):
    """A packing or run that could not be done; the message is one line."""


def fail(msg, code=2):
    print(f"study.py: {' '.join(str(msg).splitlines())}", file=sys.stderr, flush=True)
    sys.exit(code)


def shown(v):
    """A value as the study file would spell it, on one line."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if math.isnan(v) else ("-inf" if v < 0 else "inf")
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(shown(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{name(k)} = {shown(x)}" for k, x in v.items()) + "}"
    return str(v)


def name(key):
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key, ensure_ascii=False)


def number(x):
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x) if isinstance(x, float) else str(x)


def resolve(schema, rule):
    """rule with its range filled in from the scene schema."""
    if "list" in rule:
        return {**rule, "list": resolve(schema, rule["list"])}
    if "list_or_table" in rule:
        return {"list_or_table": resolve(schema, rule["list_or_table"])}
    if "rate_table" in rule:
        return {"rate_table": resolve(schema, rule["rate_table"])}
    if "scene" not in rule:
        return {"min_open": False, "max_open": False, **rule}
    table, key = rule["scene"]
    row = schema.get((table, key))
    if row is None:
        raise BadInput(f"`granshear scene --schema` has no [{table}] {key}, which study.py needs")
    a = row["allowed"]
    r = {"type": row["type"], **{k: a.get(k) for k in ("min", "max", "min_open", "max_open")}}
    if rule["within"]:
        lo, hi = rule["within"]  # open bounds, intersected with the schema's
        if r["min"] is None or lo >= r["min"]:
            r["min"], r["min_open"] = lo, True
        if r["max"] is None or hi <= r["max"]:
            r["max"], r["max_open"] = hi, True
    return r


def interval(r):
    lo = "(-inf" if r["min"] is None else ("(" if r["min_open"] else "[") + number(r["min"])
    hi = "inf)" if r["max"] is None else number(r["max"]) + (")" if r["max_open"] else "]")
    return f"{lo}, {hi}"


def describe(r, plural=False):
    """What rule r allows, in words."""
    if "list_or_table" in r:
        inner = describe(r["list_or_table"])
        return f"{inner}, or a table N0 -> such a list with one for every N0 of the part"
    if "rate_table" in r:
        return f"a table rate -> {describe(r['rate_table'])}, its rates among flow_curve.rates"
    if "list" in r:
        least = " (at least one)" if r["nonempty"] else ""
        return f"a list{least} of distinct {describe(r['list'], plural=True)}"
    if r["type"] == "boolean":
        return "booleans (true, false)" if plural else "true or false"
    what = ("integers" if plural else "an integer") if r["type"] == "integer" else None
    what = what or ("numbers" if plural else "a number")
    return f"{what} in {interval(r)}"


def allowed(r, v):
    """Whether the single value v is allowed by rule r."""
    if r["type"] == "boolean":
        return isinstance(v, bool)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    if r["type"] == "integer" and not isinstance(v, int):
        return False
    if not math.isfinite(v):
        return False
    lo, hi = r["min"], r["max"]
    if lo is not None and (v <= lo if r["min_open"] else v < lo):
        return False
    if hi is not None and (v >= hi if r["max_open"] else v > hi):
        return False
    return True


def normal(r, v):
    return float(v) if r["type"] == "real" else v


def check(where, v, r):
    """v, normalized (reals as floats), if rule r allows it; else BadInput naming where."""
    if "list" in r:
        if not isinstance(v, list):
            raise BadInput(f"{where} = {shown(v)}: allowed {describe(r)}")
        seen = set()
        for x in v:
            if not allowed(r["list"], x):
                raise BadInput(f"{where} = {shown(v)}: allowed {describe(r)}; {shown(x)} is not")
            # Distinct as run directories name them (reals to 6 significant digits).
            tag = f"{x:g}" if r["list"]["type"] == "real" else shown(x)
            if tag in seen:
                raise BadInput(f"{where} = {shown(v)}: allowed {describe(r)}; {tag} is given twice")
            seen.add(tag)
        if r["nonempty"] and not v:
            raise BadInput(f"{where} = []: allowed {describe(r)}")
        return [normal(r["list"], x) for x in v]
    if not allowed(r, v):
        raise BadInput(f"{where} = {shown(v)}: allowed {describe(r)}")
    return normal(r, v)


def validate(raw, schema):
    """The study with defaults filled in, every value checked; BadInput names the first refusal."""
    rules = {s: {k: resolve(schema, r) for k, r in keys.items()} for s, keys in KEYS.items()}
    for section, given in raw.items():
        if section not in KEYS:
            raise BadInput(f"[{name(section)}]: unknown table; allowed tables: {', '.join(KEYS)}")
        if not isinstance(given, dict):
            raise BadInput(
                f"{name(section)} = {shown(given)}: allowed a table [{section}] of keys "
                f"{', '.join(KEYS[section])}"
            )
        for key, v in given.items():
            if key not in KEYS[section]:
                raise BadInput(
                    f"{section}.{name(key)} = {shown(v)}: unknown key; allowed keys of "
                    f"[{section}]: {', '.join(KEYS[section])}"
                )
    study = {}
    for section, defaults in DEFAULTS.items():
        given = raw.get(section, {})
        values = {}
        for key, r in rules[section].items():
            if key in given:
                if "list_or_table" in r or "rate_table" in r:
                    values[key] = given[key]  # below, once the part's N0 or rates are known
                else:
                    values[key] = check(f"{section}.{key}", given[key], r)
            elif key in defaults:
                values[key] = copy.deepcopy(defaults[key])
        study[section] = values
    s = study["study"]
    for section in ("flow_curve", "constant_force", "overshoot"):
        study[section].setdefault("N0", list(s["N0"]))
        study[section].setdefault("realizations", s["realizations"])
    cf = study["constant_force"]
    r = rules["constant_force"]["stresses"]["list_or_table"]
    where = "constant_force.stresses"
    if isinstance(cf["stresses"], list):
        cf["stresses"] = {str(n0): check(where, cf["stresses"], r) for n0 in cf["N0"]}
    elif isinstance(cf["stresses"], dict):
        table, n0s = cf["stresses"], [str(n) for n in cf["N0"]]
        for k, v in table.items():
            if k not in n0s:
                raise BadInput(
                    f"{where}.{name(k)} = {shown(v)}: unknown N0; allowed the N0 of "
                    f"[constant_force]: {', '.join(n0s)}"
                )
        cf["stresses"] = {k: check(f"{where}.{k}", v, r) for k, v in table.items()}
        missing = [k for k in n0s if k not in table]
        if any(cf["stresses"].values()) and missing:
            raise BadInput(
                f"{where} = {shown(table)}: allowed {describe(rules['constant_force']['stresses'])}"
                f"; N0 = {missing[0]} has none"
            )
    else:
        raise BadInput(
            f"{where} = {shown(cf['stresses'])}: allowed "
            f"{describe(rules['constant_force']['stresses'])}"
        )
    fc = study["flow_curve"]
    where, r = "flow_curve.transient_at", rules["flow_curve"]["transient_at"]
    if not isinstance(fc["transient_at"], dict):
        raise BadInput(f"{where} = {shown(fc['transient_at'])}: allowed {describe(r)}")
    rates = {f"{q:g}": q for q in fc["rates"]}
    for k, v in fc["transient_at"].items():
        try:
            known = f"{float(k):g}" in rates
        except ValueError:
            known = False
        if not known:
            raise BadInput(
                f"{where}.{name(k)} = {shown(v)}: not a rate of flow_curve.rates; allowed "
                f"{', '.join(rates) or 'none (no rates)'}"
            )
    fc["transient_at"] = {
        f"{float(k):g}": check(f"{where}.{name(k)}", v, r["rate_table"])
        for k, v in fc["transient_at"].items()
    }
    if not math.isfinite(max([fc["transient"], *fc["transient_at"].values()]) + fc["window"]):
        raise BadInput(
            f"flow_curve.window = {shown(fc['window'])}: allowed "
            f"{describe(rules['flow_curve']['window'])} with transient + window finite"
        )
    # Realization r is prepared with packing seed = seed + r: all of them in the seed's range.
    most = max(study[p]["realizations"] for p in study)
    seed = rules["study"]["seed"]
    top = seed["max"] - (most - 1) if seed["max"] is not None else None
    if top is not None and s["seed"] > top:
        narrowed = {**seed, "max": top, "max_open": False}
        raise BadInput(
            f"study.seed = {shown(s['seed'])}: allowed {describe(narrowed)} (seed + r for "
            f"{most} realizations must stay in {interval(seed)})"
        )
    return study


# ---- the tasks and their scenes ----
def packing_section(study, n0, r, phi):
    """Realization r's packing: the same for every run that starts from it."""
    return {"N0": n0, "phi": phi, "seed": study["study"]["seed"] + r}


def run_section(study, **more):
    return {"dt": study["study"]["dt"], "progress": False, **more}


def make_scene(packing, run, shear=None):
    """A scene as {table: {key: value}} (written by scene_schema.scene_text)."""
    return {"packing": packing, **({"shear": shear} if shear else {}), "run": run}


def transient_of(fc, rate):
    """The strain before averaging of a flow-curve run at `rate` (u/L_y)."""
    return fc.get("transient_at", {}).get(f"{rate:g}", fc["transient"])  # (records before it)


def tasks(study):
    """Every run of the study: (kind, N0, phi, realization, parameter, name, scene dict)."""
    s, out = study["study"], []
    fc, cf, ov = study["flow_curve"], study["constant_force"], study["overshoot"]
    for n0 in fc["N0"]:
        for rate in fc["rates"]:
            for r in range(fc["realizations"]):
                transient = transient_of(fc, rate)
                run = run_section(
                    study,
                    strain=transient + fc["window"],
                    average_from=transient,
                    sample_every=fc["sample_every"],
                )
                sc = make_scene(packing_section(study, n0, r, s["phi"]), run, {"rate": rate})
                rel = f"flow_curve/N{n0}/rate{rate:g}/r{r}"
                out.append(("flow_curve", n0, s["phi"], r, rate, rel, sc))
    for n0 in cf["N0"]:
        for stress in cf["stresses"].get(str(n0), []):
            for r in range(cf["realizations"]):
                shear = {
                    "mode": "force",
                    "stress": stress,
                    "stop_window": cf["stop_window"],
                    "stop_strain": cf["stop_strain"],
                    "flow_strain": cf["flow_strain"],
                }
                run = run_section(study, time=cf["t_max"], sample_every=cf["sample_every"])
                sc = make_scene(packing_section(study, n0, r, s["phi"]), run, shear)
                rel = f"constant_force/N{n0}/stress{stress:g}/r{r}"
                out.append(("constant_force", n0, s["phi"], r, stress, rel, sc))
    for n0 in ov["N0"]:
        for phi in ov["phi"]:
            for constrained in ov["constraint"]:
                for r in range(ov["realizations"]):
                    run = run_section(study, strain=ov["strain"], sample_every=ov["sample_every"])
                    shear = {"rate": ov["rate"], "linear_profile": bool(constrained)}
                    sc = make_scene(packing_section(study, n0, r, phi), run, shear)
                    tag = "constrained" if constrained else "free"
                    rel = f"overshoot/N{n0}/phi{phi:g}/{tag}/r{r}"
                    out.append(("overshoot", n0, phi, r, tag, rel, sc))
    return out


# ---- the cache key ----
def canonical(schema, sc):
    """The result-changing part of scene sc in canonical form: only the keys the schema marks
    changes_results, reals as floats, tables and keys sorted, compact JSON."""
    doc = {}
    for table, keys in sc.items():
        for key, v in keys.items():
            row = schema[(table, key)]
            if row["changes_results"]:
                doc.setdefault(table, {})[key] = float(v) if row["type"] == "real" else v
    return json.dumps(doc, sort_keys=True, separators=(",", ":"), allow_nan=False)


def cache_key(version, text):
    blob = f"granshear results version {version}\n{text}\n".encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def plan(schema, version, study, every):
    """Per task (by name): its run's and packing's scene text and cache keys."""
    out, by_key = {}, {}
    for kind, n0, phi, r, param, rel, sc in every:
        packing = {"packing": sc["packing"], "run": run_section(study)}
        try:
            ptext = scene_schema.scene_text(schema, packing, f"packing of {rel}")
            text = scene_schema.scene_text(schema, sc, rel)
        except scene_schema.SchemaError as e:
            raise BadInput(f"scene {e}")
        pkey = cache_key(version, canonical(schema, packing))
        key = cache_key(version, f"{canonical(schema, sc)}\npacking {pkey}")
        if rel in out or key in by_key:
            raise BadInput(f"tasks {by_key.get(key, rel)} and {rel} are the same run")
        by_key[key] = rel
        out[rel] = {"run": key, "packing": pkey, "text": text, "packing_text": ptext}
    return out


def results_version(granshear):
    """granshear's results version from `--version`; BadInput if it prints none."""
    try:
        p = subprocess.run([granshear, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError) as e:
        raise BadInput(f"--granshear {granshear}: `--version` failed: {e}")
    m = re.search(r"results version (\d+)", p.stdout)
    if p.returncode != 0 or not m:
        said = p.stdout.strip().splitlines()[:1] or p.stderr.strip().splitlines()[-1:]
        raise BadInput(
            f"--granshear {granshear}: `--version` printed {said[0] if said else 'nothing'!r}, "
            f"no results version (exit {p.returncode}): the cache cannot be keyed without one"
        )
    return int(m.group(1))


def load_schema(granshear):
    try:
        schema = scene_schema.load_schema(granshear)
    except (OSError, subprocess.SubprocessError, ValueError, KeyError, TypeError) as e:
        raise BadInput(f"--granshear {granshear}: `scene --schema` failed: {e}")
    lacking = [f"[{t}] {k}" for (t, k), row in schema.items() if "changes_results" not in row]
    if lacking:
        raise BadInput(
            f"--granshear {granshear}: `scene --schema` gives no changes_results "
            f"for {lacking[0]}: the cache cannot be keyed"
        )
    return schema


# ---- files ----
_UMASK = os.umask(0o022)
os.umask(_UMASK)


def write_atomic(path, data):
    """data (str or bytes) into path: a temporary in the same directory, fsynced, renamed."""
    data = data.encode() if isinstance(data, str) else data
    d = os.path.dirname(path) or "."
    fd, tmp = tempfile.mkstemp(dir=d, prefix=f".{os.path.basename(path)}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    fsync_dir(d)


def fsync_dir(d):
    try:
        fd = os.open(d, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def read_bytes(path):
    try:
        with open(path, "rb") as f:
            return f.read()
    except FileNotFoundError:
        return None


def check_out(out):
    """BadInput unless OUT is, or can be made, a writable directory (nothing is created)."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise BadInput(f"-o {out}: exists and is not a directory")
    probe = os.path.abspath(out)
    while not os.path.exists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe):
        raise BadInput(f"-o {out}: {probe} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise BadInput(f"-o {out}: {probe} is not writable")


def record(out, record_text, source):
    """OUT/study.json (the record report.py reads) and OUT/study.toml (the study's text). A
    different study already recorded there is kept under OUT/studies/ID/ first, and said."""
    path = os.path.join(out, "study.json")
    old = read_bytes(path)
    if old is not None and not same_study(old, record_text):
        sid = hashlib.sha256(old).hexdigest()[:16]
        keep = os.path.join(out, "studies", sid)
        os.makedirs(keep, exist_ok=True)
        write_atomic(os.path.join(keep, "study.json"), old)
        old_toml = read_bytes(os.path.join(out, "study.toml"))
        if old_toml is not None:
            write_atomic(os.path.join(keep, "study.toml"), old_toml)
        print(
            f"study.py: {out} held another study: its record is kept in {keep}/ (its runs stay "
            f"in {out}/runs/, reused only by a run with the same key)",
            file=sys.stderr,
            flush=True,
        )
    write_atomic(path, record_text)
    write_atomic(os.path.join(out, "study.toml"), source)


def same_study(old, record_text):
    """Whether the record old (bytes) is record_text's study: the same record but for the farm
    figures a finished study run added to it."""
    if old == record_text.encode():
        return True
    try:
        j = json.loads(old)
    except ValueError:
        return False
    if not isinstance(j, dict) or "farm" not in j:
        return False
    j.pop("farm")
    return j == json.loads(record_text)


def record_farm(out, record_text, farm):
    """OUT/study.json with the farm figures of this study run added, unless OUT meanwhile holds
    another study's record."""
    path = os.path.join(out, "study.json")
    old = read_bytes(path)
    if old is None or not same_study(old, record_text):
        return
    j = json.loads(record_text)
    j["farm"] = farm
    write_atomic(path, json.dumps(j, indent=1, ensure_ascii=False) + "\n")


def status(d):
    try:
        with open(os.path.join(d, "summary.json")) as f:
            return json.load(f)["status"]
    except (OSError, ValueError, KeyError, TypeError):
        return None


def last_line(text):
    lines = text.strip().splitlines()
    return lines[-1] if lines else "no message"


class Usage:
    """The CPU time (user + system seconds) of one task's granshear processes."""

    def __init__(self):
        self.seconds = 0.0


def child(cmd, usage, env=None):
    """cmd run to its end, stdout discarded, as subprocess.run would: (exit status, stderr
    text). Reaped with os.wait4, so that its CPU time is added to usage."""
    with subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env
    ) as p:
        try:
            err = p.stderr.read()
            _, st, ru = os.wait4(p.pid, 0)
        except BaseException as e:
            if isinstance(e, KeyboardInterrupt):  # as subprocess.run: a moment to stop itself
                try:
                    p.wait(timeout=0.25)
                except subprocess.TimeoutExpired:
                    pass
            p.kill()
            raise
        p.returncode = os.waitstatus_to_exitcode(st)
    usage.seconds += ru.ru_utime + ru.ru_stime
    return p.returncode, err


def prepare(granshear, out, pkey, text, usage, env=None):
    """The packing OUT/packings/KEY.data, prepared unless it exists; TaskError if it fails."""
    path = os.path.join(out, "packings", f"{pkey}.data")
    if os.path.exists(path):
        return path
    scene_path = path[:-5] + ".toml"
    write_atomic(scene_path, text)
    t0 = time.time()
    # Prepared under a name of this process's and thread's own, then renamed: two ranks
    # preparing the same packing at once write identical files, and no run sees half of one.
    mine = os.path.join(out, "packings", f".{pkey}.{os.getpid()}.{threading.get_ident()}.data")
    code, err = child([granshear, "prepare", scene_path, "-o", mine], usage, env)
    if code != 0:
        try:
            os.unlink(mine)
        except OSError:
            pass
        raise TaskError(f"packing {pkey}: prepare exit {code}: {last_line(err)}")
    with open(mine, "rb") as f:
        os.fsync(f.fileno())
    write_atomic(path[:-5] + ".time.json", json.dumps({"seconds": time.time() - t0}))
    os.replace(mine, path)
    fsync_dir(os.path.dirname(path))
    return path


def execute(granshear, out, rel, entry, packings, usage, env=None):
    d = os.path.join(out, "runs", entry["run"])
    st = status(d)
    if st == "complete":
        return "done before"
    packing = packings.get(entry["packing"])
    if isinstance(packing, TaskError):
        raise packing
    packing = packing or prepare(
        granshear, out, entry["packing"], entry["packing_text"], usage, env
    )
    if st == "interrupted" and os.path.exists(os.path.join(d, "checkpoint.txt")):
        cmd = [granshear, "run", "--resume", d]
    else:
        shutil.rmtree(d, ignore_errors=True)
        path = d + ".toml"
        write_atomic(path, entry["text"])
        cmd = [granshear, "run", path, "--from", packing, "-o", d]
    code, err = child(cmd, usage, env)
    if code != 0:
        raise TaskError(f"exit {code}: {last_line(err)}")
    return "ran"


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--jobs", type=int, default=0)
    ap.add_argument("--task", default="")
    ap.add_argument(
        "--granshear",
        default=os.path.join(
            os.path.dirname(os.path.abspath(__file__)), "..", "..", "build", "granshear"
        ),
    )
    ap.add_argument("--list", action="store_true", help="print the tasks of this slice and exit")
    return ap.parse_args()


def slice_of(a):
    env = os.environ
    if a.task:
        m = re.fullmatch(r"(\d+)/(\d+)", a.task)
        if not m or not int(m.group(1)) < int(m.group(2)):
            raise BadInput(f"--task {a.task!r}: expected i/n with 0 <= i < n")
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


def read_study(path):
    """The study file's bytes and its TOML; BadInput naming the file otherwise."""
    try:
        with open(path, "rb") as f:
            source = f.read()
    except OSError as e:
        raise BadInput(f"{path}: cannot read: {e.strerror or e}")
    try:
        return source, tomllib.loads(source.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise BadInput(f"{path}: not UTF-8 text: {e}")
    except tomllib.TOMLDecodeError as e:
        raise BadInput(f"{path}: invalid TOML: {e}")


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


def main():
    a = parse_args()
    under_mpirun = not a.task and "OMPI_COMM_WORLD_RANK" in os.environ
    try:
        if a.jobs < 0:
            raise BadInput(f"--jobs {a.jobs}: expected K >= 0 (0: all cores)")
        i, n = slice_of(a)
        mpi = mpi_world(i, n) if under_mpirun else None
    except BadInput as e:
        if under_mpirun and os.environ["OMPI_COMM_WORLD_RANK"] != "0":
            # Rank 0 says why, once, and its exit ends the job (mpirun's default) before this
            # rank says it too; the line comes from here only if rank 0 went on.
            time.sleep(2)
        fail(str(e), 2)
    # With more than one rank, rank 0 coordinates and the others work; an mpirun -n 1 is a
    # local run.
    farm = mpi if mpi and n > 1 else None
    if farm:
        abort_on_exception(farm)
        if i > 0:
            sys.exit(work(farm, a))
    try:
        if farm and a.jobs > 1:
            raise BadInput(
                f"--jobs {a.jobs}: under mpirun each worker rank runs one task at a time "
                f"(start more ranks instead)"
            )
        source, raw = read_study(a.study)
        if not os.path.isfile(a.granshear) or not os.access(a.granshear, os.X_OK):
            raise BadInput(
                f"--granshear {a.granshear}: not an executable (build first: bash ci/build.sh)"
            )
        schema = load_schema(a.granshear)
        version = results_version(a.granshear)
        try:
            study = validate(raw, schema)
            every = tasks(study)
            entries = plan(schema, version, study, every)
        except BadInput as e:
            raise BadInput(f"{a.study}: {e}")
        if not a.list:
            check_out(a.out)
    except BadInput as e:
        if farm:  # said before the workers are let go: their exit may end the job
            print(f"study.py: {' '.join(str(e).splitlines())}", file=sys.stderr, flush=True)
            farm[1].bcast("refused", root=0)
            sys.exit(2)
        fail(str(e), 2)
    if farm:
        farm[1].bcast("listed" if a.list else "go", root=0)
        i, n = 0, 1  # every task, handed out by this rank
    mine = every[i::n]
    if a.list:
        for t in mine:
            print(t[5])
        return
    jobs = a.jobs or (1 if n > 1 and "OMPI_COMM_WORLD_RANK" in os.environ else os.cpu_count() or 1)
    try:
        code = run(a, study, version, source, every, mine, entries, i, n, jobs, farm)
    except OSError as e:
        stop(farm, f"{a.out}: {e}", 1)
    except KeyboardInterrupt:
        stop(farm, "interrupted (rerun to resume)", 130)
    sys.exit(code)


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
    """fail(msg, code); in the farm's coordinator by MPI_Abort after the message, since the
    workers wait for its messages."""
    if farm:
        print(f"study.py: {msg}", file=sys.stderr, flush=True)
        farm[1].Abort(code)
    fail(msg, code)


# ---- the MPI task farm: rank 0 hands out tasks, ranks 1 ... K-1 run them ----
TAG = 7


def receive(farm, source):
    """The next message from source (MPI.ANY_SOURCE: any rank) as (sender, message), polled for
    with short sleeps: a blocking receive in Open MPI spins, taking a core from the tasks."""
    MPI, comm = farm
    st, nap = MPI.Status(), 1e-4
    while not comm.iprobe(source=source, tag=TAG, status=st):
        time.sleep(nap)
        nap = min(2 * nap, 5e-3)
    return st.Get_source(), comm.recv(source=st.Get_source(), tag=TAG)


def work(farm, a):
    """A worker rank: asks rank 0 for a task, runs it (its granshear with OMP_NUM_THREADS=1),
    answers with the outcome and its CPU time, and asks again until told to stop."""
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
                prepare(a.granshear, a.out, pkey, text, usage, env)
                failure = None
            except (TaskError, OSError) as e:
                failure = str(e)
            comm.send(("packing", pkey, failure, usage.seconds), dest=0, tag=TAG)
        else:
            _, rel, entry, packing, failure = msg
            packings = {entry["packing"]: TaskError(failure) if failure else packing}
            try:
                what = execute(a.granshear, a.out, rel, entry, packings, usage, env)
            except (TaskError, OSError) as e:
                what = f"FAILED ({e})"
            comm.send(("run", rel, what, time.time() - start, usage.seconds), dest=0, tag=TAG)


def coordinate(farm, a, mine, entries, needed, finished):
    """Rank 0: hands out the needed packings (each once), then to whichever worker asks the
    longest run not waiting for a packing still being prepared; finished(t, what, seconds) for
    every run. The CPU seconds of all the tasks."""
    MPI, comm = farm
    pending = list(needed.items())  # in the order of the longest run that needs each
    packings, preparing = {}, set()  # packing key -> path or failure; being prepared
    queue, idle, left, cpu = list(mine), [], len(mine), 0.0
    workers = comm.Get_size() - 1
    by_name = {t[5]: t for t in mine}

    def next_task():
        if pending:
            pkey, text = pending.pop(0)
            preparing.add(pkey)
            return ("packing", pkey, text)
        for k, t in enumerate(queue):
            e = entries[t[5]]
            if e["packing"] not in preparing:
                del queue[k]
                p = packings.get(e["packing"])
                failure = p[1] if isinstance(p, tuple) else None
                return ("run", t[5], e, None if failure else p, failure)
        return None

    while left or len(idle) < workers:  # to the end, every worker's last message received
        src, msg = receive(farm, MPI.ANY_SOURCE)
        if msg[0] == "packing":
            _, pkey, failure, seconds = msg
            path = os.path.join(a.out, "packings", f"{pkey}.data")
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


def run(a, study, version, source, every, mine, entries, i, n, jobs, farm=None):
    out = a.out
    os.makedirs(os.path.join(out, "packings"), exist_ok=True)
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    cache = {
        "results_version": version,
        "runs": {t[5]: {k: entries[t[5]][k] for k in ("run", "packing")} for t in every},
    }
    text = json.dumps(
        {**study, "source": source.decode("utf-8"), "cache": cache}, indent=1, ensure_ascii=False
    )
    record(out, text + "\n", source)
    # Longest tasks first keeps every worker busy to the end (cost ~ N0 x simulated time;
    # constant-force runs may go to t_max).
    fc, cf, ov = study["flow_curve"], study["constant_force"], study["overshoot"]

    def cost(t):
        kind, n0, param = t[0], t[1], t[4]
        if kind == "flow_curve":
            return -n0 * (transient_of(fc, param) + fc["window"]) / param
        if kind == "constant_force":
            return -n0 * cf["t_max"]
        return -n0 * ov["strain"] / ov["rate"]

    mine.sort(key=cost)
    if farm:
        workers = farm[1].Get_size() - 1
        print(
            f"farm: {len(mine)} of {len(every)} tasks, {workers} worker ranks (rank 0 hands "
            f"them out)",
            flush=True,
        )
    else:
        workers = jobs
        print(f"slice {i}/{n}: {len(mine)} of {len(every)} tasks, {jobs} workers", flush=True)
    failed = 0
    t0 = time.time()
    packings = {}  # packing key -> path, or the TaskError preparing it gave
    used = []  # the CPU seconds of every task (packings and runs)
    progress = None

    def finished(t, what, seconds):
        nonlocal failed
        failed += what.startswith("FAILED")
        print(f"[{progress.done + 1}/{len(mine)}] {t[5]}: {what}", flush=True)
        progress.finished(-cost(t), seconds if what == "ran" else None)

    def needed_packings():
        # Packings first (each distinct one once), then the runs that start from them.
        needed = {}
        for t in mine:
            e = entries[t[5]]
            if status(os.path.join(out, "runs", e["run"])) != "complete":
                needed[e["packing"]] = e["packing_text"]
        return needed

    if farm:
        needed = needed_packings()
        progress = Progress(len(mine), workers, -sum(cost(t) for t in mine), t0)
        used.append(coordinate(farm, a, mine, entries, needed, finished))
    else:
        # Parallel jobs get one thread each (OpenMP would give every one all the cores).
        env = {**os.environ, "OMP_NUM_THREADS": "1"} if jobs > 1 else None

        def prepared(pkey, text):
            usage = Usage()
            try:
                packings[pkey] = prepare(a.granshear, out, pkey, text, usage, env)
            except (TaskError, OSError) as e:
                packings[pkey] = TaskError(str(e))
            used.append(usage.seconds)

        with ThreadPoolExecutor(max_workers=jobs) as pool:
            needed = needed_packings()
            list(pool.map(lambda kv: prepared(*kv), sorted(needed.items())))

            def timed(t):
                start, usage = time.time(), Usage()
                try:
                    what = execute(a.granshear, out, t[5], entries[t[5]], packings, usage, env)
                except (TaskError, OSError) as e:
                    what = f"FAILED ({e})"
                return t, what, time.time() - start, usage.seconds

            futures = [pool.submit(timed, t) for t in mine]
            progress = Progress(len(mine), jobs, -sum(cost(t) for t in mine), t0)
            for f in as_completed(futures):
                t, what, seconds, cpu = f.result()
                used.append(cpu)
                finished(t, what, seconds)
    wall = time.time() - t0
    efficiency(out, text + "\n", farm, workers, sum(used), wall, len(mine), f"{i}/{n}")
    return 1 if failed else 0


def efficiency(out, record_text, farm, workers, cpu, wall, count, where):
    """The farm's efficiency, the CPU time of the tasks over workers x wall time: printed, and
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
    record_farm(out, record_text, figures)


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
        print(
            f"study.py: {self.done}/{self.total} tasks done, {clock(elapsed)} elapsed, {eta}",
            file=sys.stderr,
            flush=True,
        )


def clock(seconds):
    s = max(0, round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


if __name__ == "__main__":
    main()
