#!/usr/bin/python3
"""Merges a study's finished runs into per-run records (granshear.paper.records: one JSON line
per run with its task, cache keys, scene and packing SHA-256, commit, results version, CPU time
and the numbers the report uses), so that a study run in slices at different times is reported
from its records alone and a recorded run can be rerun bit for bit (reproduce.py).

A record already in RECORDS is kept when OUT does not hold its run, so slices accumulate;
records of tasks no longer in OUT's study, or with another run key, are dropped and counted.
Written to a temporary and renamed.
Exit status 0 merged, 2 bad input (one line naming the file; RECORDS unchanged).
usage: records.py STUDY_OUT RECORDS.jsonl"""
import argparse
import os
import sys

from granshear.paper.records import RecordError, collect


def refuse(why):
    print(f"records.py: {why}", file=sys.stderr)
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
    ap.add_argument("out", metavar="STUDY_OUT", help="a study's output directory (study.py -o)")
    ap.add_argument("records", metavar="RECORDS.jsonl", help="the records to merge into")
    a = ap.parse_args()
    if not os.path.isfile(os.path.join(a.out, "study.json")):
        refuse(f"{a.out}: no study.json (not a study.py output directory)")
    try:
        kept, added, dropped = collect(a.out, a.records)
    except RecordError as e:
        refuse(e)
    print(f"records.py: {a.records}: {added} runs from {a.out}, {kept} kept, {dropped} dropped")


if __name__ == "__main__":
    main()
