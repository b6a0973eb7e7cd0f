"""Every LAMMPS comparison in one go (validation/lammps/compare_all.py, run.sh): the cases and
their commands, one case run in a process group of its own (killed at its timeout), the header
naming LAMMPS and granshear, and the one table of every case's rows.

A case that crashes, times out or adds no rows is a failure of its own; the exit status is
runner's (0 passed, 1 disagreed, 2 bad arguments, 3 crashed or nothing compared; 3 takes
precedence over 1: the table is incomplete).
"""

import argparse
import datetime
import json
import os
import shlex
import signal
import subprocess
import sys
import time

from ..files import atomic_write
from .compare import counts, result, tolerance_text, value_text
from .runner import CRASHED, DISAGREED, EXIT_STATUSES, LMP_HELP, PASSED, lmp_command, lmp_version
from .runner import tail_of

# Case key: the command (in validation/lammps/) and its arguments after N0.
CASES = {
    "forces": ("compare_forces.py", []),
    "trajectory": ("compare_trajectory.py", ["1000"]),
    "velocity-shear": ("compare_shear.py", ["500", "velocity"]),
    "force-shear": ("compare_shear.py", ["500", "force"]),
    "divergence": ("divergence.py", ["20000", "100"]),
    "quench": ("compare_quench.py", ["20000", "8"]),
    "statistics": ("compare_statistics.py", ["8"]),
}


def parse(doc, argv=None):
    """compare_all's command line (bad arguments exit 2)."""
    p = argparse.ArgumentParser(
        description=doc,
        epilog=EXIT_STATUSES.replace(
            "bad arguments", "bad arguments\n  (3 takes precedence over 1: the table is incomplete)"
        ),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("granshear", metavar="GRANSHEAR", help="the granshear program")
    p.add_argument("lmp", metavar="LMP", help=LMP_HELP)
    p.add_argument(
        "work", metavar="WORKDIR", help="where comparison.md and table.jsonl go (created)"
    )
    p.add_argument(
        "n0",
        metavar="N0",
        nargs="?",
        type=int,
        default=256,
        help="N0 of every packing (default 256)",
    )
    p.add_argument(
        "--cases",
        default=",".join(CASES),
        help=f"comma-separated subset of {','.join(CASES)} (default all)",
    )
    p.add_argument("--scratch", help="the cases' working files (default WORKDIR/cases)")
    p.add_argument(
        "--timeout",
        type=float,
        default=3600,
        help="seconds a case may take before it is killed (default 3600)",
    )
    a = p.parse_args(argv)
    a.cases = [c.strip() for c in a.cases.split(",") if c.strip()]
    unknown = [c for c in a.cases if c not in CASES]
    if unknown or not a.cases:
        p.error(
            f"--cases: unknown {', '.join(unknown) or '(none given)'}; known: {', '.join(CASES)}"
        )
    if a.n0 <= 0 or a.timeout <= 0:
        p.error("N0 and --timeout must be positive")
    return a


def git_describe(where):
    """`git describe --always --dirty` of the tree at `where`, or 'unknown (why)'."""
    try:
        r = subprocess.run(
            ["git", "-C", where, "describe", "--always", "--dirty"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        return r.stdout.strip() if r.returncode == 0 else f"unknown ({r.stderr.strip()})"
    except (OSError, subprocess.TimeoutExpired) as e:
        return f"unknown ({e})"


def run_case(key, a, commands, scratch, logs):
    """Runs one case's command (from the directory `commands`) in its own session, its rows
    collected through $GRANSHEAR_LAMMPS_TABLE; returns (status word, return code or None when
    killed at the timeout, seconds, rows, output tail). Its output goes to logs/KEY.log."""
    script, extra = CASES[key]
    table = os.path.join(logs, f"{key}.jsonl")
    if os.path.exists(table):
        os.remove(table)
    cmd = [sys.executable, os.path.join(commands, script), a.granshear, a.lmp]
    cmd += [os.path.join(scratch, key), str(a.n0), *extra]
    t0 = time.time()
    p = subprocess.Popen(
        cmd,
        env=dict(os.environ, GRANSHEAR_LAMMPS_TABLE=table),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        out, _ = p.communicate(timeout=a.timeout)
        rc = p.returncode
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)  # the script and every lmp / granshear it started
        out, _ = p.communicate()
        rc = None
    except KeyboardInterrupt:  # the case runs in its own session: Ctrl-C does not reach it
        os.killpg(p.pid, signal.SIGKILL)
        raise
    seconds = time.time() - t0
    atomic_write(os.path.join(logs, f"{key}.log"), out)
    rows = []
    if os.path.exists(table):
        with open(table) as f:
            rows = [json.loads(ln) for ln in f]
    if rc is None:
        word = f"timed out after {a.timeout:g} s"
    elif rc not in (PASSED, DISAGREED):
        word = f"crashed (exit {rc})"
    elif not rows:
        word = f"produced no rows (exit {rc})"
    else:
        word = "ok" if rc == PASSED else "disagreed"
    return word, rc, seconds, rows, tail_of(out)


def header(a, work, source):
    """The table's header lines: the lmp command, LAMMPS's version and packages (warning when
    GRANULAR is missing), granshear and the `git describe` of `source`, N0, cases, UTC date."""
    version, packages = lmp_version(a.lmp, min(a.timeout, 60), work)
    pk = "unknown (no 'Installed packages:' in lmp -h)" if packages is None else " ".join(packages)
    if packages is not None and "GRANULAR" not in packages:
        pk += " (no GRANULAR: pair granular will fail)"
    return [
        f"- lmp: `{shlex.join(lmp_command(a.lmp))}`",
        f"- LAMMPS: {version}",
        f"- LAMMPS packages: {pk}",
        f"- granshear: `{a.granshear}`, git {git_describe(source)}",
        f"- N0: {a.n0}; cases: {', '.join(a.cases)}",
        f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}",
    ]


def results_of(rows):
    """Each row's result (its own, else from its tolerance and ok)."""
    return [r.get("result") or result(r["tolerance"], r["ok"]) for r in rows]


def markdown(head, rows, status):
    """comparison.md's lines: title, `head`, the table of every row, the counts and which cases
    did not finish (`status`: {case name: status word})."""
    results = results_of(rows)
    lines = ["# LAMMPS oracle: granshear against LAMMPS", ""] + head
    lines += [
        "",
        "| case | what | quantity | value | tolerance | result |",
        "|---|---|---|---:|---:|---|",
    ]
    for r, res in zip(rows, results):
        v, t = value_text(r["value"], "—"), tolerance_text(r["tolerance"], "—")
        lines.append(
            f"| {r['case']} | {r['what']} | {r['quantity']} | {v} | {t} | "
            f"{'**FAIL**' if res == 'fail' else res} |"
        )
    broken = [n for n, w in status.items() if w not in ("ok", "disagreed")]
    lines += [
        "",
        counts(results)
        + (f"; did not finish: {', '.join(f'{n} {status[n]}' for n in broken)}" if broken else ""),
    ]
    if results.count("pass") + results.count("fail") == 0:
        lines.append("nothing was compared: a failure")
    return lines


def exit_status(rows, status):
    """3 if a case did not finish or nothing was compared, else 1 if a row failed, else 0."""
    results = results_of(rows)
    broken = [w for w in status.values() if w not in ("ok", "disagreed")]
    if broken or results.count("pass") + results.count("fail") == 0:
        return CRASHED
    return DISAGREED if results.count("fail") else PASSED


def write_tables(work, head, rows, status):
    """table.jsonl (every row with its result) and comparison.md in `work`; returns the
    markdown's lines."""
    atomic_write(
        os.path.join(work, "table.jsonl"),
        "".join(json.dumps(dict(r, result=res)) + "\n" for r, res in zip(rows, results_of(rows))),
    )
    lines = markdown(head, rows, status)
    atomic_write(os.path.join(work, "comparison.md"), "\n".join(lines) + "\n")
    return lines
