#!/usr/bin/python3
"""Reruns recorded runs of a study (records.py) and checks that they come out the same bits
(issue 14; granshear.paper.reproduce): a change that alters any number a run writes fails here
until the records are renewed with a new results version.

For the K cheapest recorded runs of each kind (flow curve, constant force, overshoot; by their
recorded CPU time, ties by task name; beyond each kind's cheapest only while the picked runs'
recorded CPU seconds stay within --budget), or the runs named by --task: the scene is made again
from the study in the records' header (its cache key and its text's SHA-256 must be the
recorded ones), the packing is prepared (its SHA-256 must be the recorded one) and the run is
made with this granshear; its numbers (17 digits) and curves (8 digits) must equal the record's.
A granshear of another results version than the records' fails at once.

Pinned prefixes (what ctest checks, issue 22 §0: a full N0 4096 run costs minutes): with
--pin STEPS --pinned FILE the chosen runs are rerun whole and must agree with their records as
above; then each is run again cut to its first STEPS steps and FILE records, per run, the
SHA-256 of that run's final.data and of its timeseries.csv, whose rows must be the full run's
first rows. With --pinned FILE alone, the pinned runs are run cut to their prefix and must give
the same two SHA-256s: a change that moves any bit of the first STEPS steps fails.

Prints one line per run and a verdict; --json FILE writes the verdict as JSON. Exit status 0
every run agrees, 1 a run differs or failed, 2 bad input.
usage: reproduce.py RECORDS.jsonl --granshear PATH [--per-kind K] [--budget S] [--task NAME ...]
       [--work DIR] [--pin STEPS] [--pinned FILE]"""
import argparse
import math
import sys

from granshear.files import atomic_write_json
from granshear.paper.records import RecordError
from granshear.paper.reproduce import check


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
        verdict = check(
            a.records, a.granshear, a.per_kind, a.budget, a.task, a.work, a.pin, a.pinned
        )
    except (RecordError, ValueError) as e:
        print(f"reproduce.py: {e}", file=sys.stderr)
        return 2
    if a.json:
        atomic_write_json(a.json, verdict)
    return 0 if verdict["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
