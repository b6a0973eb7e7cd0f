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

Prints one line per run and a verdict; --json FILE writes the verdict as JSON. Exit status 0
every run agrees, 1 a run differs or failed, 2 bad input.
usage: reproduce.py RECORDS.jsonl --granshear PATH [--per-kind K] [--budget S] [--task NAME ...]
       [--work DIR]"""
import argparse
import hashlib
import json
import math
import os
import subprocess
import sys
import tempfile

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


def rerun(granshear, study, entry, rec, work):
    """The differences of one rerun from its record ([] when it agrees)."""
    text, ptext = entry["text"], entry["packing_text"]
    if entry["run"] != rec["run_key"]:
        return [f"run key: recorded {rec['run_key']}, study.py now makes {entry['run']}"]
    sha = hashlib.sha256(text.encode()).hexdigest()
    if sha != rec["scene_sha256"]:
        return [f"scene text: SHA-256 recorded {rec['scene_sha256'][:16]}, now {sha[:16]}"]
    d = tempfile.mkdtemp(dir=work, prefix="run.")
    with open(os.path.join(d, "packing.toml"), "w") as f:
        f.write(ptext)
    with open(os.path.join(d, "run.toml"), "w") as f:
        f.write(text)
    pk = os.path.join(d, "packing.data")
    for cmd in (
        [granshear, "prepare", os.path.join(d, "packing.toml"), "-o", pk],
        [granshear, "run", os.path.join(d, "run.toml"), "--from", pk, "-o", os.path.join(d, "run")],
    ):
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            last = (p.stderr.strip().splitlines() or ["(nothing on stderr)"])[-1]
            return [f"`{' '.join(cmd[1:2])}` exit {p.returncode}: {last}"]
    psha = records.sha256_file(pk)
    if psha != rec["packing_sha256"]:
        return [f"packing: SHA-256 recorded {rec['packing_sha256'][:16]}, now {psha[:16]}"]
    with open(os.path.join(d, "run", "summary.json")) as f:
        j = json.load(f)
    now = records.measured(study, rec["kind"], j, os.path.join(d, "run"))
    return differences({"numbers": rec["numbers"], "curve": rec["curve"]}, now)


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
    a = ap.parse_args()
    if a.per_kind < 1:
        ap.error(f"--per-kind {a.per_kind}: allowed an integer >= 1")
    try:
        header, recorded = records.read_records(a.records)
        chosen = picked(recorded, a.per_kind, a.task, a.budget)
        version = studies.results_version(a.granshear)
        schema = studies.load_schema(a.granshear)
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
        for rec in chosen:
            diff = rerun(a.granshear, study, entries[rec["task"]], rec, work)
            print(
                f"{rec['task']}: "
                + ("same bits" if not diff else "DIFFERS: " + "; ".join(diff[:3])),
                flush=True,
            )
            verdict["runs"].append(dict(task=rec["task"], same=not diff, differences=diff))
        bad = sum(not r["same"] for r in verdict["runs"])
        verdict["passed"] = bad == 0
        print(
            f"reproduce.py: {'PASS' if not bad else 'FAIL'}: {len(chosen) - bad} of "
            f"{len(chosen)} recorded runs reproduced bit for bit"
        )
    if a.json:
        with open(a.json, "w") as f:
            json.dump(verdict, f, indent=1)
    return 0 if verdict["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
