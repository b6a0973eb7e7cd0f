"""Recorded runs of a study (granshear.paper.records) rerun and required to come out the same
bits (issue 14): a change that alters any number a run writes fails here until the records are
renewed with a new results version.

A rerun makes the scene again from the study in the records' header (granshear.paper.tasks:
its cache key and its text's SHA-256 must be the recorded ones, so the study machinery still
writes the same scenes), prepares the packing (its SHA-256 must be the recorded one) and makes
the run with the granshear given; its numbers (17 digits) and curves (8 digits) must equal the
record's. Pinned prefixes: a run cut to its first STEPS steps ([run] time = STEPS·dt, its step
count granshear's own plan, nothing else changed), fingerprinted by the SHA-256 of its
final.data (its first comment line, which names the version, left out) and of its
timeseries.csv, whose rows must be the full run's first rows."""

import hashlib
import json
import math
import os
import subprocess
import tempfile
import tomllib

import tomli_w

from granshear import facts, scenes
from granshear.files import atomic_write, sha256_file

from . import records
from .spec import load_schema
from .tasks import entries, results_version, tasks

KINDS = ("flow_curve", "constant_force", "overshoot")


def picked(recorded, per_kind, named, budget=math.inf):
    """The runs to rerun: the named ones, or the per_kind cheapest of each kind, the second and
    later of a kind only while the recorded CPU seconds of all picked stay within budget (the
    cheapest of every kind is always taken: each kind is checked)."""
    if named:
        missing = [t for t in named if t not in recorded]
        if missing:
            raise ValueError(f"--task {missing[0]}: not in the records")
        return [recorded[t] for t in named]
    by_kind = [
        sorted(
            (x for x in recorded.values() if x["kind"] == kind),
            key=lambda x: (x["cpu_seconds"], x["task"]),
        )
        for kind in KINDS
    ]
    out = [mine[0] for mine in by_kind if mine]
    spent = sum(x["cpu_seconds"] for x in out)
    for mine in by_kind:
        for x in mine[1:per_kind]:
            if spent + x["cpu_seconds"] > budget:
                break
            out.append(x)
            spent += x["cpu_seconds"]
    return sorted(out, key=lambda x: (KINDS.index(x["kind"]), x["cpu_seconds"], x["task"]))


def differences(want, got, path=""):
    """Where two records' numbers or curves differ, as 'path: recorded X, now Y' lines."""
    if isinstance(want, dict) and isinstance(got, dict):
        out = []
        for k in sorted(set(want) | set(got)):
            out += differences(want.get(k), got.get(k), f"{path}.{k}" if path else k)
        return out
    if isinstance(want, list) and isinstance(got, list) and len(want) == len(got):
        for i, (a, b) in enumerate(zip(want, got)):
            if a != b:
                return [f"{path}[{i}]: recorded {a!r}, now {b!r}"]
        return []
    return [] if want == got else [f"{path}: recorded {want!r}, now {got!r}"]


def make_run(granshear, entry, rec, work, text=None):
    """Prepares the run's packing and makes the run (its scene text, or `text` instead) in a new
    directory under work: (run directory, []) or (None, the differences from the record)."""
    if entry["run"] != rec["run_key"]:
        return None, [f"run key: recorded {rec['run_key']}, the study now makes {entry['run']}"]
    sha = hashlib.sha256(entry["text"].encode()).hexdigest()
    if sha != rec["scene_sha256"]:
        return None, [f"scene text: SHA-256 recorded {rec['scene_sha256'][:16]}, now {sha[:16]}"]
    d = tempfile.mkdtemp(dir=work, prefix="run.")
    atomic_write(os.path.join(d, "packing.toml"), entry["packing_text"])
    atomic_write(os.path.join(d, "run.toml"), text or entry["text"])
    pk = os.path.join(d, "packing.data")
    for cmd in (
        [granshear, "prepare", os.path.join(d, "packing.toml"), "-o", pk],
        [granshear, "run", os.path.join(d, "run.toml"), "--from", pk, "-o", os.path.join(d, "run")],
    ):
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            last = (p.stderr.strip().splitlines() or ["(nothing on stderr)"])[-1]
            return None, [f"`{' '.join(cmd[1:2])}` exit {p.returncode}: {last}"]
    psha = sha256_file(pk)
    if psha != rec["packing_sha256"]:
        return None, [f"packing: SHA-256 recorded {rec['packing_sha256'][:16]}, now {psha[:16]}"]
    return os.path.join(d, "run"), []


def rerun(granshear, study, entry, rec, work):
    """The differences of one full rerun from its record ([] when it agrees), and its directory."""
    run, diff = make_run(granshear, entry, rec, work)
    if diff:
        return diff, None
    with open(os.path.join(run, "summary.json")) as f:
        j = json.load(f)
    now = records.measured(study, rec["kind"], j, run)
    return differences({"numbers": rec["numbers"], "curve": rec["curve"]}, now), run


def prefix_text(text, steps):
    """The run scene cut to its first `steps` steps: [run] time = steps·dt instead of its strain
    or time. Nothing else changes, so its steps are the full run's first ones. The step count
    is granshear's (granshear.scenes.plan): where steps·dt rounds to one step more, the time is
    the next float below; ValueError where that still does not make `steps` steps, or where the
    prefix would not end on a sample of the full run."""
    doc = tomllib.loads(text)
    run = doc["run"]
    every = run.get("sample_every", 1)
    if steps % every:
        raise ValueError(
            f"--pin {steps}: allowed a multiple of every pinned run's sample_every ({every}), "
            "so that the prefix ends on a sample of the full run"
        )
    run.pop("strain", None)
    run["time"] = steps * run["dt"]
    if scenes.plan(doc)["steps"] != steps:
        run["time"] = math.nextafter(run["time"], 0.0)
        if scenes.plan(doc)["steps"] != steps:
            raise ValueError(f"--pin {steps}: no [run] time makes granshear run {steps} steps")
    return tomli_w.dumps(doc)


def timeseries_rows(run, steps=None):
    """timeseries.csv's lines (header first), those of steps <= `steps` when given."""
    col = facts.columns("timeseries.csv").index("step")
    with open(os.path.join(run, "timeseries.csv")) as f:
        lines = f.read().splitlines(keepends=True)
    return lines[:1] + [x for x in lines[1:] if steps is None or int(x.split(",")[col]) <= steps]


def fingerprint(run):
    """SHA-256s of a run's final state (without the comment line naming the version) and of its
    time series."""
    with open(os.path.join(run, "final.data"), "rb") as f:
        state = f.read().split(b"\n", 1)[1]
    series = "".join(timeseries_rows(run)).encode()
    return dict(
        final_sha256=hashlib.sha256(state).hexdigest(),
        timeseries_sha256=hashlib.sha256(series).hexdigest(),
    )


def prefix_run(granshear, entry, rec, work, steps):
    """The fingerprint of the run cut to `steps` steps, and its directory; or the differences."""
    run, diff = make_run(granshear, entry, rec, work, prefix_text(entry["text"], steps))
    return (None, None, diff) if diff else (fingerprint(run), run, [])


def pin(granshear, study, entries_, chosen, work, steps):
    """Pins of the chosen runs: each rerun whole must agree with its record, and its prefix run's
    time series must be the full run's first rows. (pins, []) or (None, what went wrong)."""
    pins = []
    for rec in chosen:
        diff, full = rerun(granshear, study, entries_[rec["task"]], rec, work)
        if diff:
            return None, [f"{rec['task']}: the full run DIFFERS: " + "; ".join(diff[:3])]
        fp, run, diff = prefix_run(granshear, entries_[rec["task"]], rec, work, steps)
        if diff:
            return None, [f"{rec['task']}: prefix run: " + "; ".join(diff[:3])]
        if timeseries_rows(run) != timeseries_rows(full, steps):
            return None, [f"{rec['task']}: the prefix run's time series is not the full run's"]
        print(f"{rec['task']}: full run same bits; first {steps} steps pinned", flush=True)
        pins.append(dict(task=rec["task"], kind=rec["kind"], **fp))
    return pins, []


def read_pinned(path):
    """The pins file: (steps, [(task, final_sha256, timeseries_sha256)]); ValueError naming it."""
    try:
        with open(path) as f:
            pinned = json.load(f)
        steps, runs = pinned["steps"], pinned["runs"]
        if not (isinstance(steps, int) and steps >= 1 and runs):
            raise ValueError("steps must be an integer >= 1 and runs not empty")
        return steps, [(r["task"], r["final_sha256"], r["timeseries_sha256"]) for r in runs]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise ValueError(f"--pinned {path}: {e}")


def check_pinned(granshear, pinned, entries_, recorded, work, verdict):
    """Each pinned run cut to its prefix against its pins; a line printed and a verdict entry
    per run."""
    steps, pins = read_pinned(pinned)
    for task, final, series in pins:
        if task not in recorded:
            raise ValueError(f"--pinned {pinned}: {task} is not in the records")
        fp, _, diff = prefix_run(granshear, entries_[task], recorded[task], work, steps)
        if not diff:
            diff = [
                f"{k}: pinned {want[:16]}, now {fp[k][:16]}"
                for k, want in (("final_sha256", final), ("timeseries_sha256", series))
                if fp[k] != want
            ]
        print(
            f"{task}: first {steps} steps "
            + ("same bits" if not diff else "DIFFER: " + "; ".join(diff[:3])),
            flush=True,
        )
        verdict["runs"].append(dict(task=task, steps=steps, same=not diff, differences=diff))


def check(
    records_path,
    granshear,
    per_kind=2,
    budget=math.inf,
    named=(),
    work=None,
    pin_steps=None,
    pinned=None,
):
    """Reruns the chosen recorded runs and judges them: the verdict {records,
    granshear_results_version, runs: [{task, same, differences}], passed, ...}. Modes: full
    reruns (the default), pinning (pin_steps with pinned: the file written when every run agrees
    whole), checking the pins of `pinned`. ValueError (or RecordError, BadInput) for bad
    input; lines printed per run and a verdict line."""
    header, recorded = records.read_records(records_path)
    chosen = picked(recorded, per_kind, list(named), budget)
    version = results_version(granshear)
    schema = load_schema()
    if pinned and pin_steps is None:
        chosen = [recorded[t] for t, _, _ in read_pinned(pinned)[1] if t in recorded]
    if not chosen:
        raise ValueError(f"{records_path}: no recorded runs to rerun")
    study = header["study"]
    verdict = dict(records=records_path, granshear_results_version=version, runs=[])
    stale = sorted({x["results_version"] for x in chosen} - {version})
    if stale:
        msg = (
            f"the records are of results version {', '.join(map(str, stale))}; this granshear "
            f"is version {version}: rerun the study and renew the records"
        )
        print(f"reproduce.py: FAIL: {msg}")
        return dict(verdict, passed=False, reason=msg)
    entries_ = entries(schema, version, study, tasks(study))
    work = work or tempfile.mkdtemp(prefix="reproduce.")
    os.makedirs(work, exist_ok=True)
    if pin_steps is not None:
        pins, why = pin(granshear, study, entries_, chosen, work, pin_steps)
        if pins:
            atomic_write(pinned, json.dumps(dict(steps=pin_steps, runs=pins), indent=1) + "\n")
        said = (
            why[0]
            if why
            else (
                f"{len(pins)} runs reproduced whole and their first {pin_steps} steps pinned in "
                f"{pinned}"
            )
        )
        print(f"reproduce.py: {'PASS' if pins else 'FAIL'}: {said}")
        return dict(verdict, passed=bool(pins), pinned=pins, reason=why)
    if pinned:
        check_pinned(granshear, pinned, entries_, recorded, work, verdict)
    else:
        for rec in chosen:
            diff, _ = rerun(granshear, study, entries_[rec["task"]], rec, work)
            print(
                f"{rec['task']}: "
                + ("same bits" if not diff else "DIFFERS: " + "; ".join(diff[:3])),
                flush=True,
            )
            verdict["runs"].append(dict(task=rec["task"], same=not diff, differences=diff))
    bad = sum(not r["same"] for r in verdict["runs"])
    verdict["passed"] = bad == 0
    print(
        f"reproduce.py: {'PASS' if not bad else 'FAIL'}: {len(verdict['runs']) - bad} of "
        f"{len(verdict['runs'])} recorded runs reproduced bit for bit"
        + (" over their pinned prefix" if pinned else "")
    )
    return verdict
