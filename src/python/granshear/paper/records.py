"""Per-run records of a study (issue 14): for every finished run, the few numbers the report
uses, with where they came from, so that a study run in slices at different times is reported
from its records alone and a recorded run can be rerun and checked bit for bit
(granshear.paper.reproduce).

RECORDS.jsonl is JSON lines. Line 1 is the header: the study as OUT/study.json records it (the
resolved study file, its text, the results version and every task's run and packing cache key)
and the SHA-256 of the study file's text. Then one line per run, sorted by task name:
  task, kind, N0, phi, r, param        which run of the study it is (tasks.tasks())
  run_key, packing_key                 the cache keys (they cover the results version)
  scene_sha256                         of the scene text the run ran (OUT/runs/KEY.toml)
  packing_sha256                       of the packing file the run started from
  commit, results_version              granshear's, from the run's summary.json
  cpu_seconds                          the run loop's time (summary.json performance.seconds)
  packing_seconds                      preparing its packing (shared by the runs of one packing)
  numbers                              the summary numbers the report uses, floats as 17 digits
  curve                                what the figures draw (8 digits: not compared bit for bit)
numbers: flow_curve {sigma, top_wall, bottom_wall, steady} (Σ and the wall stresses in ε/σ²)
and curve {strain, sigma}: the mean Σ of the time series' samples in each of WINDOW_BLOCKS equal
blocks of the averaging window (strain at the block's end; null for a block without samples),
so a shorter window's mean is the mean of its first blocks (granshear.paper.cost);
constant_force {verdict, strain, flowing_rate (estimators.second_half_rate of the time series,
strain per τ, flowing runs)}; overshoot {} and curve.sigma: Σ on the GRID_POINTS-point grid of
strain 0 ... study strain. constant_force curve: (time, strain) at up to CURVE_TIMES times spaced
evenly in log t.

Merging (collect): the finished runs of OUT are added; a record already in RECORDS is kept when
OUT does not hold its run, so slices accumulate. Records whose task is not in OUT's study, or
whose run key differs from the study's (another study, a results version since), are dropped
and counted: the header is always OUT's study."""

import csv
import hashlib
import json
import os

import numpy as np

from granshear import facts
from granshear.files import atomic_write, sha256_file

from .estimators import second_half_rate
from .tasks import tasks

GRID_POINTS = 201
CURVE_TIMES = 60
WINDOW_BLOCKS = 20
HEADER = "granshear study records"
# What every record must hold for the report, the cost study and reproduce.py to read it.
RECORD_KEYS = ["task", "kind", "N0", "r", "param", "numbers", "curve", "cpu_seconds"]


class RecordError(Exception):
    """Records that cannot be read or made; the message names the file."""


def series(run_dir, columns):
    """{column: array} of the run's timeseries.csv, for columns granshear states it writes."""
    known = facts.columns("timeseries.csv")
    unknown = [c for c in columns if c not in known]
    if unknown:
        raise RecordError(f"timeseries.csv has no column {unknown[0]!r}: granshear writes {known}")
    with open(os.path.join(run_dir, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    return {c: np.array([float(r[c]) for r in rows]) for c in columns}


def packing_seconds(run_dir, pkey):
    """The wall time of preparing the run's packing (OUT/packings/PKEY.time.json), if known."""
    path = os.path.join(os.path.dirname(os.path.dirname(run_dir)), "packings", f"{pkey}.time.json")
    try:
        with open(path) as f:
            return json.load(f)["seconds"]
    except (OSError, ValueError, KeyError):
        return None


def eight(v):
    """Numbers to 8 significant digits (a curve's, for drawing)."""
    return [float(f"{x:.8g}") for x in v]


def run_record(study, task, entry, run_dir):
    """The record of one finished run (summary.json status complete), else None."""
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            j = json.load(f)
    except (OSError, ValueError):
        return None
    if j.get("status") != "complete":
        return None
    rec = dict(
        task=task.name,
        kind=task.kind,
        N0=task.N0,
        phi=task.phi,
        r=task.r,
        param=task.param,
        run_key=entry["run"],
        packing_key=entry["packing"],
        scene_sha256=sha256_file(run_dir + ".toml"),
        packing_sha256=j["provenance"]["sha256"],
        commit=j["program"]["git_commit"],
        results_version=j["program"]["results_version"],
        cpu_seconds=j["performance"]["seconds"],
        packing_seconds=packing_seconds(run_dir, entry["packing"]),
    )
    rec.update(measured(study, task.kind, j, run_dir))
    return rec


def window_blocks(strain, sigma, start, window):
    """(block ends, the samples of Σ in each of WINDOW_BLOCKS equal blocks of the averaging
    window start ... start + window of strain)."""
    edges = start + window * np.arange(WINDOW_BLOCKS + 1) / WINDOW_BLOCKS
    block = np.searchsorted(edges, strain, side="right") - 1
    block[strain == edges[-1]] = WINDOW_BLOCKS - 1  # the window's last sample
    return edges[1:], [sigma[block == k] for k in range(WINDOW_BLOCKS)]


def measured(study, kind, j, run_dir):
    """The numbers and curve of a run (j: its summary.json): what record and reproduction
    compare."""
    if kind == "flow_curve":
        means = j["means"]
        s = series(run_dir, ["strain", "sigma"])
        start = j["scene"]["run"]["average_from"]  # the run's transient
        ends, blocks = window_blocks(s["strain"], s["sigma"], start, study["flow_curve"]["window"])
        return dict(
            numbers=dict(
                sigma=means["sigma"]["mean"],
                top_wall=means["top_wall_stress"]["mean"],
                bottom_wall=means["bottom_wall_stress"]["mean"],
                steady=bool(j["momentum_balance"].get("steady")),
            ),
            curve=dict(
                strain=eight(ends),
                sigma=[float(f"{v.mean():.8g}") if len(v) else None for v in blocks],
            ),
        )
    if kind == "constant_force":
        o = j["outcome"]
        s = series(run_dir, ["time", "strain"])
        numbers = dict(verdict=o["verdict"], strain=o["strain"])
        if o["verdict"] == "flowing":
            numbers["flowing_rate"] = second_half_rate(s["time"], s["strain"])
        t = s["time"][s["time"] > 0]
        at = np.unique(np.geomspace(t[0], t[-1], CURVE_TIMES)) if len(t) else np.array([])
        return dict(
            numbers=numbers,
            curve=dict(time=eight(at), strain=eight(np.interp(at, s["time"], s["strain"]))),
        )
    s = series(run_dir, ["strain", "sigma"])
    grid = np.linspace(0.0, study["overshoot"]["strain"], GRID_POINTS)
    sigma = np.interp(
        grid, np.concatenate([[0.0], s["strain"]]), np.concatenate([[0.0], s["sigma"]])
    )
    return dict(numbers={}, curve=dict(sigma=eight(sigma)))


def header_of(study_json):
    """The records' header line for a study record (OUT/study.json without its farm)."""
    study = {k: v for k, v in study_json.items() if k != "farm"}
    return dict(
        record=HEADER,
        study_sha256=hashlib.sha256(study["source"].encode()).hexdigest(),
        study=study,
    )


def read_records(path):
    """(header, {task: record}) of a records file; RecordError naming it when malformed."""
    try:
        with open(path) as f:
            lines = [json.loads(x) for x in f if x.strip()]
    except (OSError, ValueError) as e:
        raise RecordError(f"{path}: cannot read the records: {e}")
    if not lines or not isinstance(lines[0], dict) or lines[0].get("record") != HEADER:
        raise RecordError(f"{path}: line 1 is not a records header")
    if not isinstance(lines[0].get("study"), dict):
        raise RecordError(f"{path}: the records header has no study")
    for k, x in enumerate(lines[1:], start=2):
        lacking = [key for key in RECORD_KEYS if not isinstance(x, dict) or key not in x]
        if lacking:
            raise RecordError(f"{path}: record {k} has no {lacking[0]!r}: expected {RECORD_KEYS}")
    return lines[0], {x["task"]: x for x in lines[1:]}


def records_text(header, recs):
    """The records file's text: the header, then the records sorted by task."""
    lines = [json.dumps(header, ensure_ascii=False)]
    lines += [json.dumps(recs[t], ensure_ascii=False, allow_nan=False) for t in sorted(recs)]
    return "".join(x + "\n" for x in lines)


def write_records(path, header, recs):
    atomic_write(path, records_text(header, recs))


def collect(out, path):
    """Merges OUT's finished runs into the records at path; returns (kept, added, dropped). The
    records' directory is created only after every check passed (RecordError leaves none)."""
    try:
        with open(os.path.join(out, "study.json")) as f:
            study = json.load(f)
    except (OSError, ValueError) as e:
        raise RecordError(f"{out}/study.json: cannot read: {e}")
    keys = study.get("cache", {}).get("runs", {})
    if not keys:
        raise RecordError(f"{out}/study.json has no cache keys: rerun study.py on it first")
    header = header_of(study)
    old = read_records(path)[1] if os.path.exists(path) else {}
    recs, added = {}, 0
    for task in tasks(study):
        entry = keys[task.name]
        rec = run_record(study, task, entry, os.path.join(out, "runs", entry["run"]))
        if rec is not None:
            recs[task.name] = rec
            added += 1
        elif task.name in old and old[task.name]["run_key"] == entry["run"]:
            recs[task.name] = old[task.name]
    dropped = sum(1 for t in old if t not in recs)
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)  # only once every check passed
    write_records(path, header, recs)
    return len(recs) - added, added, dropped
