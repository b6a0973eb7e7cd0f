#!/usr/bin/python3
"""Reruns recorded runs of a study (records.py) and checks that they come out the same bits
(issue 14): a change that alters any number a run writes fails here until the records are
renewed with a new results version.

For the K cheapest recorded runs of each kind (flow curve, constant force, overshoot; by their
recorded CPU time, ties by task name; beyond each kind's cheapest only while the picked runs'
recorded CPU seconds stay within --budget), or the runs named by --task: the scene is made again from
the study in the records' header by study.py (its cache key and its text's SHA-256 must be the
recorded ones, so study.py still writes the same scenes), the packing is prepared (its SHA-256
must be the recorded one) and the run is made with this granshear; its numbers (17 digits) and
curves (8 digits) must equal the record's. A granshear of another results version than the
records' fails at once: its runs are not expected to agree, and the records must be renewed.

Pinned prefixes (what ctest checks, issue 22 §0: a full N0 4096 run costs minutes): with
--pin STEPS --pinned FILE the chosen runs are rerun whole and must agree with their records as
above; then each is run again cut to its first STEPS steps ([run] time = STEPS·dt, nothing else
changed) and FILE records, per run, the SHA-256 of that run's final.data (17 digits, its first
comment line left out: it names the version) and of its timeseries.csv, whose rows must be the
full run's first rows. With --pinned FILE alone, the pinned runs are run cut to their prefix and
must give the same two SHA-256s: a change that moves any bit of the first STEPS steps fails.

Prints one line per run and a verdict; --json FILE writes the verdict as JSON. Exit status 0
every run agrees, 1 a run differs or failed, 2 bad input.
usage: reproduce.py RECORDS.jsonl --granshear PATH [--per-kind K] [--budget S] [--task NAME ...]
       [--work DIR] [--pin STEPS] [--pinned FILE]"""
import argparse
import hashlib
import json
import math
import os
import subprocess
import sys
import tempfile
import tomllib

import tomli_w

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import records  # noqa: E402
import study as studies  # noqa: E402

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
        return None, [f"run key: recorded {rec['run_key']}, study.py now makes {entry['run']}"]
    sha = hashlib.sha256(entry["text"].encode()).hexdigest()
    if sha != rec["scene_sha256"]:
        return None, [f"scene text: SHA-256 recorded {rec['scene_sha256'][:16]}, now {sha[:16]}"]
    d = tempfile.mkdtemp(dir=work, prefix="run.")
    with open(os.path.join(d, "packing.toml"), "w") as f:
        f.write(entry["packing_text"])
    with open(os.path.join(d, "run.toml"), "w") as f:
        f.write(text or entry["text"])
    pk = os.path.join(d, "packing.data")
    for cmd in (
        [granshear, "prepare", os.path.join(d, "packing.toml"), "-o", pk],
        [granshear, "run", os.path.join(d, "run.toml"), "--from", pk, "-o", os.path.join(d, "run")],
    ):
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            last = (p.stderr.strip().splitlines() or ["(nothing on stderr)"])[-1]
            return None, [f"`{' '.join(cmd[1:2])}` exit {p.returncode}: {last}"]
    psha = records.sha256_file(pk)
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
    or time. Nothing else changes, so its steps are the full run's first ones."""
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
    return tomli_w.dumps(doc)


def timeseries_rows(run, steps=None):
    """timeseries.csv's lines (header first), those of steps <= `steps` when given."""
    with open(os.path.join(run, "timeseries.csv")) as f:
        lines = f.read().splitlines(keepends=True)
    return lines[:1] + [x for x in lines[1:] if steps is None or int(x.split(",")[0]) <= steps]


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


def pin(granshear, study, entries, chosen, work, steps):
    """Pins of the chosen runs: each rerun whole must agree with its record, and its prefix run's
    time series must be the full run's first rows. (pins, []) or (None, what went wrong)."""
    pins = []
    for rec in chosen:
        diff, full = rerun(granshear, study, entries[rec["task"]], rec, work)
        if diff:
            return None, [f"{rec['task']}: the full run DIFFERS: " + "; ".join(diff[:3])]
        fp, run, diff = prefix_run(granshear, entries[rec["task"]], rec, work, steps)
        if diff:
            return None, [f"{rec['task']}: prefix run: " + "; ".join(diff[:3])]
        if timeseries_rows(run) != timeseries_rows(full, steps):
            return None, [f"{rec['task']}: the prefix run's time series is not the full run's"]
        print(f"{rec['task']}: full run same bits; first {steps} steps pinned", flush=True)
        pins.append(dict(task=rec["task"], kind=rec["kind"], **fp))
    return pins, []


def read_pinned(path):
    """The pins file: {steps, runs: [{task, kind, final_sha256, timeseries_sha256}]}."""
    try:
        with open(path) as f:
            pinned = json.load(f)
        steps, runs = pinned["steps"], pinned["runs"]
        if not (isinstance(steps, int) and steps >= 1 and runs):
            raise ValueError("steps must be an integer >= 1 and runs not empty")
        return steps, [(r["task"], r["final_sha256"], r["timeseries_sha256"]) for r in runs]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise ValueError(f"--pinned {path}: {e}")


def check_pinned(a, study, entries, recorded, work, verdict):
    """Each pinned run cut to its prefix against its pins."""
    steps, pins = read_pinned(a.pinned)
    for task, final, series in pins:
        if task not in recorded:
            raise ValueError(f"--pinned {a.pinned}: {task} is not in the records")
        fp, _, diff = prefix_run(a.granshear, entries[task], recorded[task], work, steps)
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
    ap.add_argument("records", metavar="RECORDS.jsonl")
    ap.add_argument("--granshear", required=True, help="the granshear binary to check")
    ap.add_argument(
        "--per-kind",
        type=int,
        default=2,
        metavar="K",
        help="the K cheapest recorded runs of each kind (default 2)",
    )
    ap.add_argument(
        "--budget",
        type=float,
        default=math.inf,
        metavar="SECONDS",
        help="take runs beyond each kind's cheapest only while their recorded CPU seconds "
        "stay within this (default: no limit)",
    )
    ap.add_argument(
        "--task",
        action="append",
        default=[],
        metavar="NAME",
        help="rerun this recorded task instead (repeatable)",
    )
    ap.add_argument("--work", help="where runs are made (default: a temporary directory)")
    ap.add_argument("--json", metavar="FILE", help="write the verdict as JSON")
    ap.add_argument(
        "--pin",
        type=int,
        metavar="STEPS",
        help="rerun the chosen runs whole, then write their first STEPS steps' pins to --pinned",
    )
    ap.add_argument(
        "--pinned",
        metavar="FILE",
        help="the pins file: with --pin written, else its runs' prefixes are checked",
    )
    a = ap.parse_args()
    if a.per_kind < 1:
        ap.error(f"--per-kind {a.per_kind}: allowed an integer >= 1")
    if a.pin is not None and (a.pin < 1 or not a.pinned):
        ap.error(f"--pin {a.pin}: allowed an integer >= 1, with --pinned FILE to write")
    try:
        header, recorded = records.read_records(a.records)
        chosen = picked(recorded, a.per_kind, a.task, a.budget)
        version = studies.results_version(a.granshear)
        schema = studies.load_schema(a.granshear)
        if a.pinned and a.pin is None:
            chosen = [recorded[t] for t, _, _ in read_pinned(a.pinned)[1] if t in recorded]
    except (records.RecordError, ValueError, studies.BadInput) as e:
        print(f"reproduce.py: {e}", file=sys.stderr)
        return 2
    if not chosen:
        print(f"reproduce.py: {a.records}: no recorded runs to rerun", file=sys.stderr)
        return 2
    study = header["study"]
    verdict = dict(records=a.records, granshear_results_version=version, runs=[])
    stale = sorted({x["results_version"] for x in chosen} - {version})
    if stale:
        msg = (
            f"the records are of results version {', '.join(map(str, stale))}; this granshear "
            f"is version {version}: rerun the study and renew the records"
        )
        print(f"reproduce.py: FAIL: {msg}")
        verdict.update(passed=False, reason=msg)
    else:
        entries = studies.plan(schema, version, study, studies.tasks(study))
        work = a.work or tempfile.mkdtemp(prefix="reproduce.")
        os.makedirs(work, exist_ok=True)
        if a.pin is not None:
            try:
                pins, why = pin(a.granshear, study, entries, chosen, work, a.pin)
            except ValueError as e:
                print(f"reproduce.py: {e}", file=sys.stderr)
                return 2
            if pins:
                studies.write_atomic(
                    a.pinned, json.dumps(dict(steps=a.pin, runs=pins), indent=1) + "\n"
                )
            print(
                f"reproduce.py: {'PASS' if pins else 'FAIL'}: "
                + (
                    why[0]
                    if why
                    else (
                        f"{len(pins)} runs reproduced whole and their first {a.pin} steps pinned "
                        f"in {a.pinned}"
                    )
                )
            )
            verdict.update(passed=bool(pins), pinned=pins, reason=why)
        else:
            if a.pinned:
                try:
                    check_pinned(a, study, entries, recorded, work, verdict)
                except ValueError as e:
                    print(f"reproduce.py: {e}", file=sys.stderr)
                    return 2
            else:
                for rec in chosen:
                    diff, _ = rerun(a.granshear, study, entries[rec["task"]], rec, work)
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
                + (" over their pinned prefix" if a.pinned else "")
            )
    if a.json:
        with open(a.json, "w") as f:
            json.dump(verdict, f, indent=1)
    return 0 if verdict["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
