#!/usr/bin/python3
"""Every LAMMPS comparison of issue 5 in one go, then one table: case, what, quantity, value
(max difference, or a reported figure), tolerance, result. A row with a tolerance passes or
fails; a figure reported without one is `info`, counted apart. Each case is one script run in
its own process (and process group, killed on timeout); a case that crashes, times out or adds
no rows is a failure of its own, with its last lines of output printed. The table, headed by the
LAMMPS command, its version and packages, granshear's `git describe`, N0 and the date, is
written to WORKDIR/comparison.md, its rows to WORKDIR/table.jsonl, each case's output to
WORKDIR/logs/CASE.log."""
import argparse
import datetime
import json
import os
import shlex
import signal
import subprocess
import sys
import time

from lammps_common import (
    BAD_ARGUMENTS,
    CRASHED,
    DISAGREED,
    EXIT_STATUSES,
    LMP_HELP,
    PASSED,
    counts,
    lmp_command,
    lmp_version,
    result,
    tail_of,
)

HERE = os.path.dirname(os.path.abspath(__file__))
# Case key: script and its arguments after N0.
CASES = {
    "forces": ("compare_forces.py", []),
    "trajectory": ("compare_trajectory.py", ["1000"]),
    "velocity-shear": ("compare_shear.py", ["500", "velocity"]),
    "force-shear": ("compare_shear.py", ["500", "force"]),
    "divergence": ("divergence.py", ["20000", "100"]),
    "quench": ("compare_quench.py", ["20000", "8"]),
    "statistics": ("compare_statistics.py", ["8"]),
}


def parse(argv=None):
    p = argparse.ArgumentParser(
        description=__doc__,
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


def git_describe():
    try:
        r = subprocess.run(
            ["git", "-C", HERE, "describe", "--always", "--dirty"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        return r.stdout.strip() if r.returncode == 0 else f"unknown ({r.stderr.strip()})"
    except (OSError, subprocess.TimeoutExpired) as e:
        return f"unknown ({e})"


def run_case(key, a, scratch, logs):
    """Runs one case; returns (status word, return code, seconds, rows, output tail)."""
    script, extra = CASES[key]
    table = os.path.join(logs, f"{key}.jsonl")
    if os.path.exists(table):
        os.remove(table)
    cmd = [
        sys.executable,
        os.path.join(HERE, script),
        a.granshear,
        a.lmp,
        os.path.join(scratch, key),
        str(a.n0),
    ] + extra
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
    open(os.path.join(logs, f"{key}.log"), "w").write(out)
    rows = [json.loads(ln) for ln in open(table)] if os.path.exists(table) else []
    if rc is None:
        word = f"timed out after {a.timeout:g} s"
    elif rc not in (PASSED, DISAGREED):
        word = f"crashed (exit {rc})"
    elif not rows:
        word = f"produced no rows (exit {rc})"
    else:
        word = "ok" if rc == PASSED else "disagreed"
    return word, rc, seconds, rows, tail_of(out)


def header(a, work):
    version, packages = lmp_version(a.lmp, min(a.timeout, 60), work)
    pk = "unknown (no 'Installed packages:' in lmp -h)" if packages is None else " ".join(packages)
    if packages is not None and "GRANULAR" not in packages:
        pk += " (no GRANULAR: pair granular will fail)"
    return [
        f"- lmp: `{shlex.join(lmp_command(a.lmp))}`",
        f"- LAMMPS: {version}",
        f"- LAMMPS packages: {pk}",
        f"- granshear: `{a.granshear}`, git {git_describe()}",
        f"- N0: {a.n0}; cases: {', '.join(a.cases)}",
        f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}",
    ]


def main():
    a = parse()
    if os.sep in a.granshear:
        a.granshear = os.path.abspath(a.granshear)
    work = os.path.abspath(a.work)
    scratch = os.path.abspath(a.scratch or os.path.join(work, "cases"))
    logs = os.path.join(work, "logs")
    os.makedirs(scratch, exist_ok=True)
    os.makedirs(logs, exist_ok=True)
    head = header(a, work)
    print("\n".join(head), flush=True)

    status, rows = {}, []
    for key in a.cases:
        word, rc, seconds, case_rows, tail = run_case(key, a, scratch, logs)
        name = f"{key} ({CASES[key][0]})"
        status[name] = word
        rows += case_rows
        print(f"{name}: {word} ({seconds:.0f} s)", flush=True)
        if word not in ("ok", "disagreed"):
            print(f"  last lines of its output ({os.path.join(logs, key + '.log')}):")
            print("".join(f"  | {ln}\n" for ln in tail.split("\n")), end="", flush=True)

    results = [r.get("result") or result(r["tolerance"], r["ok"]) for r in rows]
    with open(os.path.join(work, "table.jsonl"), "w") as f:
        for r, res in zip(rows, results):
            f.write(json.dumps(dict(r, result=res)) + "\n")
    lines = (
        ["# LAMMPS oracle: granshear against LAMMPS", ""]
        + head
        + [
            "",
            "| case | what | quantity | value | tolerance | result |",
            "|---|---|---|---:|---:|---|",
        ]
    )
    for r, res in zip(rows, results):
        v = r["value"]
        v = "—" if v is None else str(v) if isinstance(v, int) else f"{v:.2e}"
        t = "—" if r["tolerance"] is None else f"{r['tolerance']:.1e}"
        lines.append(
            f"| {r['case']} | {r['what']} | {r['quantity']} | {v} | {t} | "
            f"{'**FAIL**' if res == 'fail' else res} |"
        )
    broken = [n for n, w in status.items() if w not in ("ok", "disagreed")]
    compared = results.count("pass") + results.count("fail")
    lines += [
        "",
        counts(results)
        + (f"; did not finish: {', '.join(f'{n} {status[n]}' for n in broken)}" if broken else ""),
    ]
    if compared == 0:
        lines.append("nothing was compared: a failure")
    open(os.path.join(work, "comparison.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines[len(head) + 3 :]))
    print(f"table: {os.path.join(work, 'comparison.md')} (rows: table.jsonl)")
    if broken or compared == 0:
        return CRASHED
    return DISAGREED if results.count("fail") else PASSED


if __name__ == "__main__":
    assert BAD_ARGUMENTS == 2  # argparse's own exit status for bad arguments
    sys.exit(main())
