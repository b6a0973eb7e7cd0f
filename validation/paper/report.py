#!/usr/bin/python3
"""Reports a study (study.py) from its per-run records (records.py): tables (CSV), fits with
uncertainties (bootstrap over realizations: realization r is one packing shared by every rate
and stress, so resampling realizations keeps their correlation), plots in the style of the
paper's Figs. 1-6 (PNG) and report.md with the table against the paper, the commits the runs
were made with and the study file's SHA-256 (granshear.paper.report, .figures).

SOURCE is a study's output directory (its finished runs are first merged into
REPORT_DIR/records.jsonl, which keeps the runs of earlier slices) or a records file (the report
is then made from the records alone, REPORT_DIR defaulting to the file's directory).
Exit status 0 reported, 2 bad input (one line naming the file).
usage: report.py SOURCE [REPORT_DIR (STUDY_OUT/report)]"""
import argparse
import os
import sys

from granshear.files import atomic_write
from granshear.paper import figures, records, report


def refuse(why):
    print(f"report.py: {why}", file=sys.stderr)
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
    ap.add_argument(
        "source",
        metavar="SOURCE",
        help="a study's output directory (study.py -o) or its records file (records.jsonl)",
    )
    ap.add_argument(
        "rep",
        metavar="REPORT_DIR",
        nargs="?",
        help="where to write the report (default: STUDY_OUT/report, or the records' directory)",
    )
    args = ap.parse_args()
    from_runs = os.path.isdir(args.source)
    if from_runs and not os.path.isfile(os.path.join(args.source, "study.json")):
        refuse(f"{args.source}: no study.json (not a study.py output directory)")
    if not from_runs and not os.path.isfile(args.source):
        refuse(f"{args.source}: no such directory or records file")
    where = os.path.dirname(os.path.abspath(args.source))
    rep_dir = args.rep or (os.path.join(args.source, "report") if from_runs else where)
    records_path = os.path.join(rep_dir, "records.jsonl") if from_runs else args.source
    try:
        if from_runs:
            kept, added, dropped = records.collect(args.source, records_path)
            print(
                f"report.py: {records_path}: {added} runs from {args.source}, {kept} kept from "
                f"earlier slices, {dropped} dropped",
                file=sys.stderr,
            )
        header, recorded = records.read_records(records_path)
    except records.RecordError as e:
        refuse(e)  # before anything is created: a refusal leaves no (empty) REPORT_DIR
    os.makedirs(rep_dir, exist_ok=True)
    rep = report.build(header["study"], recorded)
    report.write_tables(rep, rep_dir)
    figures.draw_report(rep, rep_dir)
    out = os.path.dirname(os.path.abspath(records_path))
    title = os.path.basename(os.path.abspath(args.source if from_runs else out))
    pngs = [f for f in os.listdir(rep_dir) if f.endswith(".png")]
    text = report.markdown(rep, header, title, os.path.basename(records_path), pngs)
    atomic_write(os.path.join(rep_dir, "report.md"), text)
    print(text, end="")


if __name__ == "__main__":
    main()
