"""The runs of a study and their scenes and cache keys.

Every N0 and realization r has one packing (packing seed = study seed + r), prepared once and
used unsheared as the start of every flow-curve, constant-force and overshoot run of that N0
and r. A task is one run: Task(kind, N0, phi, r, param, name, scene), param the rate (1/τ), the
stress (ε/σ²) or the overshoot's "free"/"constrained", name its run directory's path in the
study ("flow_curve/N32/rate0.01/r0"), scene the {table: {key: value}} it runs.

Cache keys: a run or packing is named by KEY, the first 16 hex digits of the SHA-256 of its
scene's result-changing keys (those granshear's schema marks changes_results; canonical JSON,
reals as floats) and granshear's results version; a run's key also covers its packing's key. A
changed study (seed, dt, a rate...) or a new results version therefore never reuses a stale run
or packing, and keys that change no result (progress output) do not move the key."""

import hashlib
import json
import os
import re
import subprocess
from typing import NamedTuple

import granshear
from granshear import scenes

from .spec import BadInput, load_schema, read_study, validate


class Task(NamedTuple):
    kind: str  # "flow_curve", "constant_force" or "overshoot"
    N0: int
    phi: float
    r: int  # the realization
    param: object  # the rate u/L_y (1/τ), the stress Σ (ε/σ²), or "free"/"constrained"
    name: str  # the run's path in the study, "flow_curve/N32/rate0.01/r0"
    scene: dict


def packing_section(study, n0, r, phi):
    """Realization r's packing: the same for every run that starts from it."""
    return {"N0": n0, "phi": phi, "seed": study["study"]["seed"] + r}


def run_section(study, **more):
    """The [run] table of every scene of the study, with `more` keys."""
    return {"dt": study["study"]["dt"], "progress": False, **more}


def make_scene(packing, run, shear=None):
    """A scene as {table: {key: value}} (written by granshear.scenes.scene_text)."""
    return {"packing": packing, **({"shear": shear} if shear else {}), "run": run}


def transient_of(fc, rate):
    """The strain before averaging of a flow-curve run at `rate` (u/L_y): the part's transient,
    or its transient_at entry for that rate."""
    return fc.get("transient_at", {}).get(f"{rate:g}", fc["transient"])


def tasks(study):
    """Every run of the study, as Tasks: the flow curve, the constant-force scan, the overshoot,
    each by N0, parameter and realization."""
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
                out.append(Task("flow_curve", n0, s["phi"], r, rate, rel, sc))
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
                out.append(Task("constant_force", n0, s["phi"], r, stress, rel, sc))
    for n0 in ov["N0"]:
        for phi in ov["phi"]:
            for constrained in ov["constraint"]:
                for r in range(ov["realizations"]):
                    run = run_section(study, strain=ov["strain"], sample_every=ov["sample_every"])
                    shear = {"rate": ov["rate"], "linear_profile": bool(constrained)}
                    sc = make_scene(packing_section(study, n0, r, phi), run, shear)
                    tag = "constrained" if constrained else "free"
                    rel = f"overshoot/N{n0}/phi{phi:g}/{tag}/r{r}"
                    out.append(Task("overshoot", n0, phi, r, tag, rel, sc))
    return out


def cost(study, task):
    """A task's cost for scheduling, N0 × its simulated time (τ; constant-force runs may go to
    t_max): the longest first keeps every worker busy to the end."""
    fc, cf, ov = study["flow_curve"], study["constant_force"], study["overshoot"]
    if task.kind == "flow_curve":
        return task.N0 * (transient_of(fc, task.param) + fc["window"]) / task.param
    if task.kind == "constant_force":
        return task.N0 * cf["t_max"]
    return task.N0 * ov["strain"] / ov["rate"]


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
    """The first 16 hex digits of the SHA-256 of the results version and text."""
    blob = f"granshear results version {version}\n{text}\n".encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def entries(schema, version, study, every):
    """Per task (by name): {"run": its key, "packing": its packing's key, "text": its scene's
    TOML, "packing_text": its packing scene's}, every scene checked by granshear's parser;
    BadInput for a scene it refuses or two tasks that are the same run."""
    out, by_key = {}, {}
    for t in every:
        packing = {"packing": t.scene["packing"], "run": run_section(study)}
        try:
            ptext = scenes.scene_text(packing, f"packing of {t.name}")
            text = scenes.scene_text(t.scene, t.name)
        except granshear.BadInput as e:
            raise BadInput(f"scene {e}")
        pkey = cache_key(version, canonical(schema, packing))
        key = cache_key(version, f"{canonical(schema, t.scene)}\npacking {pkey}")
        if t.name in out or key in by_key:
            raise BadInput(f"tasks {by_key.get(key, t.name)} and {t.name} are the same run")
        by_key[key] = t.name
        out[t.name] = {"run": key, "packing": pkey, "text": text, "packing_text": ptext}
    return out


def results_version(granshear_path):
    """The results version the granshear binary states (`--version`); BadInput if it states
    none (the cache cannot be keyed without one)."""
    try:
        p = subprocess.run(
            [granshear_path, "--version"], capture_output=True, text=True, timeout=60
        )
    except (OSError, subprocess.SubprocessError) as e:
        raise BadInput(f"--granshear {granshear_path}: `--version` failed: {e}")
    m = re.search(r"results version (\d+)", p.stdout)
    if p.returncode != 0 or not m:
        said = p.stdout.strip().splitlines()[:1] or p.stderr.strip().splitlines()[-1:]
        raise BadInput(
            f"--granshear {granshear_path}: `--version` printed "
            f"{said[0] if said else 'nothing'!r}, no results version (exit {p.returncode}): the "
            f"cache cannot be keyed without one"
        )
    return int(m.group(1))


def planned(study_path, granshear_path):
    """Everything a study run needs, all checked before anything is written: (the study file's
    bytes, the validated study, granshear's results version, every task, tasks.entries()).
    BadInput naming the study file, the key and what is allowed, or the granshear binary."""
    source, raw = read_study(study_path)
    if not os.path.isfile(granshear_path) or not os.access(granshear_path, os.X_OK):
        raise BadInput(
            f"--granshear {granshear_path}: not an executable (build first: bash ci/build.sh)"
        )
    version = results_version(granshear_path)
    try:
        schema = load_schema()
        study = validate(raw, schema)
        every = tasks(study)
        return source, study, version, every, entries(schema, version, study, every)
    except BadInput as e:
        raise BadInput(f"{study_path}: {e}")
