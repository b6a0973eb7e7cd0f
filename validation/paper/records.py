#!/usr/bin/python3
"""Per-run records of a study (issue 14): for every finished run, the few numbers the report
uses, with where they came from, so that a study run in slices at different times is reported
from its records alone and a recorded run can be rerun and checked bit for bit (reproduce.py).

RECORDS.jsonl is JSON lines. Line 1 is the header: the study as study.py recorded it in
OUT/study.json (the resolved study file, its text, the results version and every task's run and
packing cache key) and the SHA-256 of the study file's text. Then one line per run, sorted by
task name:
  task, kind, N0, phi, r, param        which run of the study it is (study.py's tasks())
  run_key, packing_key                 study.py's cache keys (they cover the results version)
  scene_sha256                         of the scene text study.py ran (OUT/runs/KEY.toml)
  packing_sha256                       of the packing file the run started from
  commit, results_version              granshear's, from the run's summary.json
  cpu_seconds                          the run loop's time (summary.json performance.seconds)
  packing_seconds                      preparing its packing (shared by the runs of one packing)
  numbers                              the summary numbers the report uses, floats as 17 digits
  curve                                what the figures draw (8 digits: not compared bit for bit)
numbers: flow_curve {sigma, top_wall, bottom_wall, steady} and curve {strain, sigma}: the mean Σ
of the time series' samples in each of 20 equal blocks of the averaging window (strain at the
block's end; null for a block without samples), so a shorter window's mean is the mean of its
first blocks (protocol_cost.py); constant_force {verdict, strain,
flowing_rate (strain per tau over the second half, flowing runs)}; overshoot {} and curve.sigma:
Sigma on the 201-point grid of strain 0 ... study strain. constant_force curve: (time, strain)
at up to 60 times spaced evenly in log t.

Merging (`records.py OUT RECORDS.jsonl`): the finished runs of OUT are added; a record already
in RECORDS is kept when OUT does not hold its run, so slices accumulate. Records whose task is
not in OUT's study, or whose run key differs from the study's (another study, a results version
since), are dropped and counted on stderr: the header is always OUT's study. Written to a
temporary and renamed.
usage: records.py STUDY_OUT RECORDS.jsonl"""
import argparse
import csv
import hashlib
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from study import tasks  # noqa: E402

GRID_POINTS = 201
CURVE_TIMES = 60
WINDOW_BLOCKS = 20


class RecordError(Exception):
    pass


def sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for piece in iter(lambda: f.read(1 << 20), b""):
            h.update(piece)
    return h.hexdigest()


def series(run_dir, columns):
    with open(os.path.join(run_dir, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    return {c: np.array([float(r[c]) for r in rows]) for c in columns}


def flowing_rate(s):
    """Mean shear rate (strain per tau) over the second half of a run's time series."""
    half = s["time"] >= 0.5 * s["time"][-1]
    if half.sum() <= 2:
        return None
    return float(np.polyfit(s["time"][half], s["strain"][half], 1)[0])


def packing_seconds(run_dir, pkey):
    """The wall time of preparing the run's packing (study.py's PKEY.time.json), if known."""
    path = os.path.join(os.path.dirname(os.path.dirname(run_dir)), "packings", f"{pkey}.time.json")
    try:
        with open(path) as f:
            return json.load(f)["seconds"]
    except (OSError, ValueError, KeyError):
        return None


def eight(v):
    return [float(f"{x:.8g}") for x in v]


def run_record(study, task, entry, run_dir):
    """The record of one finished run (summary.json status complete), else None."""
    kind, n0, phi, r, param, rel, _ = task
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            j = json.load(f)
    except (OSError, ValueError):
        return None
    if j.get("status") != "complete":
        return None
    rec = dict(
        task=rel,
        kind=kind,
        N0=n0,
        phi=phi,
        r=r,
        param=param,
        run_key=entry["run"],
        packing_key=entry["packing"],
        scene_sha256=sha256_file(run_dir + ".toml"),
        packing_sha256=j["provenance"]["sha256"],
        commit=j["program"]["git_commit"],
        results_version=j["program"]["results_version"],
        cpu_seconds=j["performance"]["seconds"],
        packing_seconds=packing_seconds(run_dir, entry["packing"]),
    )
    rec.update(measured(study, kind, j, run_dir))
    return rec


def measured(study, kind, j, run_dir):
    """The numbers and curve of a run: what record and reproduction compare."""
    if kind == "flow_curve":
        means = j["means"]
        fc = study["flow_curve"]
        s = series(run_dir, ["strain", "sigma"])
        start = j["scene"]["run"]["average_from"]  # the run's transient
        edges = start + fc["window"] * np.arange(WINDOW_BLOCKS + 1) / WINDOW_BLOCKS
        block = np.searchsorted(edges, s["strain"], side="right") - 1
        block[s["strain"] == edges[-1]] = WINDOW_BLOCKS - 1  # the window's last sample
        blocks = [s["sigma"][block == k] for k in range(WINDOW_BLOCKS)]
        return dict(
            numbers=dict(
                sigma=means["sigma"]["mean"],
                top_wall=means["top_wall_stress"]["mean"],
                bottom_wall=means["bottom_wall_stress"]["mean"],
                steady=bool(j["momentum_balance"].get("steady")),
            ),
            curve=dict(
                strain=eight(edges[1:]),
                sigma=[float(f"{v.mean():.8g}") if len(v) else None for v in blocks],
            ),
        )
    if kind == "constant_force":
        o = j["outcome"]
        s = series(run_dir, ["time", "strain"])
        numbers = dict(verdict=o["verdict"], strain=o["strain"])
        if o["verdict"] == "flowing":
            numbers["flowing_rate"] = flowing_rate(s)
        t = s["time"][s["time"] > 0]
        at = np.unique(np.geomspace(t[0], t[-1], CURVE_TIMES)) if len(t) else np.array([])
        return dict(
            numbers=numbers,
            curve=dict(time=eight(at), strain=eight(np.interp(at, s["time"], s["strain"]))),
        )
    ov = study["overshoot"]
    s = series(run_dir, ["strain", "sigma"])
    grid = np.linspace(0.0, ov["strain"], GRID_POINTS)
    sigma = np.interp(
        grid, np.concatenate([[0.0], s["strain"]]), np.concatenate([[0.0], s["sigma"]])
    )
    return dict(numbers={}, curve=dict(sigma=eight(sigma)))


def header_of(study_json):
    study = {k: v for k, v in study_json.items() if k != "farm"}
    return dict(
        record="granshear study records",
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
    if not lines or lines[0].get("record") != "granshear study records":
        raise RecordError(f"{path}: line 1 is not a records header")
    return lines[0], {x["task"]: x for x in lines[1:]}


def write_records(path, header, recs):
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        f.write(json.dumps(header, ensure_ascii=False) + "\n")
        for task in sorted(recs):
            f.write(json.dumps(recs[task], ensure_ascii=False, allow_nan=False) + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def collect(out, path):
    """Merges OUT's finished runs into the records at path; returns (kept, added, dropped)."""
    with open(os.path.join(out, "study.json")) as f:
        study = json.load(f)
    keys = study.get("cache", {}).get("runs", {})
    if not keys:
        raise RecordError(f"{out}/study.json has no cache keys: rerun study.py on it first")
    header = header_of(study)
    old = read_records(path)[1] if os.path.exists(path) else {}
    recs, added = {}, 0
    for task in tasks(study):
        rel = task[5]
        entry = keys[rel]
        rec = run_record(study, task, entry, os.path.join(out, "runs", entry["run"]))
        if rec is not None:
            recs[rel] = rec
            added += 1
        elif rel in old and old[rel]["run_key"] == entry["run"]:
            recs[rel] = old[rel]
    dropped = sum(1 for t, x in old.items() if t not in recs)
    write_records(path, header, recs)
    return len(recs) - added, added, dropped


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
    ap.add_argument("out", metavar="STUDY_OUT", help="a study's output directory (study.py -o)")
    ap.add_argument("records", metavar="RECORDS.jsonl", help="the records to merge into")
    a = ap.parse_args()
    if not os.path.isfile(os.path.join(a.out, "study.json")):
        sys.exit(f"records.py: {a.out}: no study.json (not a study.py output directory)")
    try:
        kept, added, dropped = collect(a.out, a.records)
    except RecordError as e:
        sys.exit(f"records.py: {e}")
    print(f"records.py: {a.records}: {added} runs from {a.out}, {kept} kept, {dropped} dropped")


if __name__ == "__main__":
    main()
