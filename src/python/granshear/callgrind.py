"""Instruction counts of a program's functions, from valgrind's callgrind (valgrind.org's
callgrind format, version 1): what a profile of a benchmark row reports, stable on a noisy
machine where timings are not.

`run` runs a command under callgrind (with --branch-sim=yes: valgrind's own model of a branch
predictor, so mispredictions are simulated, not the CPU's) and `parse` reads its output file;
`into` sums the calls into the functions whose names hold a pattern: how often they were called
and what those calls cost, callees included (calls among such functions themselves are not
counted twice).
"""

import dataclasses
import os
import re
import shutil
import subprocess

_NAMED = re.compile(r"^\((\d+)\)(?: (.*))?$")


class CallgrindError(RuntimeError):
    """valgrind is absent, failed, or wrote an output this module cannot read."""


@dataclasses.dataclass
class Profile:
    """events: the event names (Ir, Bc, Bcm, ...); totals: {event: count} of the whole program;
    calls: {(caller, callee): [calls, {event: inclusive count}]} over every call site."""

    events: list
    totals: dict
    calls: dict


@dataclasses.dataclass
class Calls:
    """The calls into some functions: how many, and their inclusive {event: count}."""

    count: int
    cost: dict

    def per(self, n):
        """{event: count per call per n} (None when there was no call or n is 0)."""
        if not self.count or not n:
            return None
        return {k: v / (self.count * n) for k, v in self.cost.items()}


def valgrind(program=None):
    """The valgrind program: `program`, or valgrind on PATH; None when absent."""
    if program:
        return program if os.access(program, os.X_OK) else None
    return shutil.which("valgrind")


def run(cmd, out_file, valgrind_program, env=None, cwd=None):
    """Runs `cmd` under callgrind with the branch simulator, its profile to `out_file`; returns
    the program's output. CallgrindError naming the command's last lines when it fails."""
    full = [
        valgrind_program,
        "--tool=callgrind",
        "--branch-sim=yes",
        f"--callgrind-out-file={out_file}",
        *cmd,
    ]
    p = subprocess.run(
        full, env=env, cwd=cwd, stdin=subprocess.DEVNULL, capture_output=True, text=True
    )
    if p.returncode != 0 or not os.path.exists(out_file):
        last = "\n".join((p.stdout + p.stderr).strip().splitlines()[-5:])
        raise CallgrindError(f"callgrind of {cmd[0]} exited {p.returncode}:\n{last}")
    return p.stdout


def _costs(fields, n):
    """The event counts of a cost line's fields after its position (absent trailing ones 0)."""
    out = [0] * n
    for k, f in enumerate(fields[:n]):
        out[k] = int(f)
    return out


def parse(path):
    """The Profile of callgrind output file `path` (name compression understood)."""
    names = {"fn": {}, "cfn": {}}
    events, totals, calls = None, None, {}
    fn = cfn = None
    pending = None  # a calls= line's count, waiting for its cost line
    with open(path, errors="replace") as f:
        for line in f:
            line = line.rstrip("\n")
            if not line or line.startswith("#"):
                continue
            key, eq, value = line.partition("=")
            if eq and key in ("fn", "cfn", "cfi", "cfl", "fl", "fi", "fe", "ob", "cob"):
                if key in ("fn", "cfn"):
                    m = _NAMED.match(value)
                    if not m:
                        raise CallgrindError(f"{path}: unreadable {key}= line: {line[:80]}")
                    table = names["fn"]  # fn and cfn share one name table
                    if m.group(2) is not None:
                        table[m.group(1)] = m.group(2)
                    name = table.get(m.group(1))
                    if name is None:
                        raise CallgrindError(f"{path}: {key}=({m.group(1)}) used before named")
                    if key == "fn":
                        fn = name
                    else:
                        cfn = name
                continue
            if eq and key == "calls":
                pending = int(value.split()[0])
                continue
            if line.startswith("events:"):
                events = line.split()[1:]
                continue
            if line.startswith("totals:") or line.startswith("summary:"):
                totals = dict(zip(events or [], map(int, line.split()[1:])))
                continue
            if ":" in line.split()[0]:
                continue  # other header lines (version:, cmd:, positions:, ...)
            if pending is not None:
                if events is None:
                    raise CallgrindError(f"{path}: a cost before the events line")
                entry = calls.setdefault((fn, cfn), [0, [0] * len(events)])
                entry[0] += pending
                entry[1] = [a + b for a, b in zip(entry[1], _costs(line.split()[1:], len(events)))]
                pending = None
    if events is None or totals is None:
        raise CallgrindError(f"{path}: no events or totals: not a callgrind profile")
    return Profile(
        events=events,
        totals=totals,
        calls={k: [c, dict(zip(events, v))] for k, (c, v) in calls.items()},
    )


def into(profile, pattern):
    """Calls: the calls into functions whose names contain `pattern`, from functions whose names
    do not (so nested calls among them count once)."""
    count, cost = 0, {e: 0 for e in profile.events}
    for (caller, callee), (n, c) in profile.calls.items():
        if pattern in (callee or "") and pattern not in (caller or ""):
            count += n
            for e, v in c.items():
                cost[e] += v
    return Calls(count=count, cost=cost)
