#!/usr/bin/python3
"""Every LAMMPS comparison of issue 5 in one go, then one table: case, what, quantity, value
(max difference, or a reported figure), tolerance, result. A row with a tolerance passes or
fails; a figure reported without one is `info`, counted apart. Each case is one script run in
its own process (and process group, killed on timeout); a case that crashes, times out or adds
no rows is a failure of its own, with its last lines of output printed. The table, headed by the
LAMMPS command, its version and packages, granshear's `git describe`, N0 and the date, is
written to WORKDIR/comparison.md, its rows to WORKDIR/table.jsonl, each case's output to
WORKDIR/logs/CASE.log."""
import os
import sys

from granshear.lammps import oracle

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    a = oracle.parse(__doc__)
    if os.sep in a.granshear:
        a.granshear = os.path.abspath(a.granshear)
    work = os.path.abspath(a.work)
    scratch = os.path.abspath(a.scratch or os.path.join(work, "cases"))
    logs = os.path.join(work, "logs")
    os.makedirs(scratch, exist_ok=True)
    os.makedirs(logs, exist_ok=True)
    head = oracle.header(a, work, HERE)
    print("\n".join(head), flush=True)

    status, rows = {}, []
    for key in a.cases:
        word, _, seconds, case_rows, tail = oracle.run_case(key, a, HERE, scratch, logs)
        name = f"{key} ({oracle.CASES[key][0]})"
        status[name] = word
        rows += case_rows
        print(f"{name}: {word} ({seconds:.0f} s)", flush=True)
        if word not in ("ok", "disagreed"):
            print(f"  last lines of its output ({os.path.join(logs, key + '.log')}):")
            print("".join(f"  | {ln}\n" for ln in tail.split("\n")), end="", flush=True)

    lines = oracle.write_tables(work, head, rows, status)
    print("\n".join(lines[len(head) + 3 :]))
    print(f"table: {os.path.join(work, 'comparison.md')} (rows: table.jsonl)")
    return oracle.exit_status(rows, status)


if __name__ == "__main__":
    sys.exit(main())
