"""What the LAMMPS comparison commands (validation/lammps/compare_*.py, divergence.py) share:
their command line and exit statuses, crash handling, the result table, the kinetic part of the
bulk stress from LAMMPS's dumps, one state's forces and stresses from LAMMPS, and that state
judged against both granshear engines.

A comparison's result is a list of rows (what, quantity, value, tolerance, ok): a row with a
tolerance passes or fails; a row whose tolerance is None reports a figure ("info"), counted
apart, neither pass nor fail.
"""

import argparse
import json
import math
import os
import shlex
import shutil
import struct
import subprocess
import sys
import traceback

import numpy as np

from .. import _core
from ..files import mean_se
from ..scenes import full_scene, write_scene
from .data import diameters_by_type, read_data, read_dump
from .inputs import STATE_COLUMNS, WALL_COLUMNS, read_back, state_forces
from .runner import (
    BAD_ARGUMENTS,
    CRASHED,
    DISAGREED,
    EXIT_STATUSES,
    LMP_HELP,
    PASSED,
    BadArguments,
    LammpsError,
    granshear,
    program_path,
    refused_scene,
    run_input,
    run_thermo,
    tail_of,
)


def arguments(doc, extra=(), argv=None):
    """The comparison commands' command line: GRANSHEAR LMP WORKDIR, then `extra` positionals
    (name, type or choices, default, help), all after WORKDIR optional, in that order. --help
    prints `doc` and the exit statuses; bad arguments exit 2: argparse's own, or one line (bad)
    when GRANSHEAR is not an executable program or an `n0` is outside the range granshear's
    scene schema allows. GRANSHEAR comes back as an absolute path."""
    p = argparse.ArgumentParser(
        description=doc, formatter_class=argparse.RawDescriptionHelpFormatter, epilog=EXIT_STATUSES
    )
    p.add_argument("granshear", metavar="GRANSHEAR", help="the granshear program")
    p.add_argument("lmp", metavar="LMP", help=LMP_HELP)
    p.add_argument("work", metavar="WORKDIR", help="scratch directory (created)")
    for name, kind, default, text in extra:
        kw = dict(choices=kind) if isinstance(kind, (list, tuple)) else dict(type=kind)
        if "choices" in kw:
            text += f": {' or '.join(kind)}"
        p.add_argument(
            name,
            nargs="?",
            default=default,
            metavar=name.upper(),
            help=f"{text} (default {default})",
            **kw,
        )
    a = p.parse_args(argv)
    try:
        a.granshear = program_path(a.granshear)
        if getattr(a, "n0", None) is not None:
            full_scene({"packing": {"N0": a.n0}}, "N0")
    except (BadArguments, _core.BadInput) as e:
        bad(p.prog, e)
    return a


def bad(who, message):
    """Reports the bad arguments or input `message` as one line, `who`: bad input: ..., and exits
    2."""
    sys.stdout.flush()
    sys.stderr.write(f"{who}: bad input: {message}\n")
    sys.stderr.flush()
    sys.exit(BAD_ARGUMENTS)


def crash(case, message, tail=""):
    """Reports `case` crashed (with the failed program's last lines) and exits 3."""
    sys.stdout.flush()
    sys.stderr.write(f"{case}: crashed: {message}\n")
    if tail:
        sys.stderr.write("".join(f"  | {ln}\n" for ln in tail.split("\n")))
    sys.stderr.flush()
    sys.exit(CRASHED)


def _first_missing(work):
    """The outermost directory of the path `work` that does not exist yet (what makedirs(work)
    creates), or None when `work` is None or exists."""
    if work is None or os.path.exists(work):
        return None
    path = os.path.abspath(work)
    while not os.path.exists(os.path.dirname(path)):
        path = os.path.dirname(path)
    return path


def _forget(created):
    """Removes the directory `created` (_first_missing's, before the run) if the run made it."""
    if created is not None:
        shutil.rmtree(created, ignore_errors=True)


def _last_line(text):
    lines = [ln for ln in (text or "").splitlines() if ln.strip()]
    return lines[-1].strip() if lines else "(no message)"


def guarded(case, main, *args, work=None):
    """Runs a comparison's `main(*args)`; a failure of LAMMPS, granshear or the script is
    reported as `case` crashed, with the failed program's last lines of output, and exits 3 (not
    1, which is a comparison that ran and disagreed). Bad input -- BadArguments, granshear's
    BadInput, or granshear refusing a scene (exit 2 of prepare, run, ...) -- is one line and exit
    2; the directory `work`, if given and created by this run, is then removed, so a refused
    command leaves nothing behind."""
    created = _first_missing(work)
    try:
        return main(*args)
    except (BadArguments, _core.BadInput) as e:
        _forget(created)
        bad(case, e)
    except subprocess.CalledProcessError as e:
        if refused_scene(e):
            _forget(created)
            bad(case, f"granshear {e.cmd[1]} refused a scene: {_last_line(e.stderr or e.stdout)}")
        out = "".join(x for x in (e.stdout, e.stderr) if isinstance(x, str))
        crash(case, f"{shlex.join(map(str, e.cmd))} exited {e.returncode}", tail_of(out))
    except LammpsError as e:
        crash(case, f"LAMMPS failed: {e}", e.tail)
    except subprocess.TimeoutExpired as e:
        crash(case, f"{e.cmd} timed out after {e.timeout} s")
    except KeyboardInterrupt:
        raise
    except Exception as e:  # noqa: BLE001 -- every other failure is a crash too, with its trace
        crash(case, f"{type(e).__name__}: {e}", tail_of(traceback.format_exc()))


def result(tolerance, ok):
    """A row's result: info (a figure reported without a tolerance), pass or fail."""
    return "info" if tolerance is None else "pass" if ok else "fail"


def counts(results):
    """'N passed, M failed, K info' of a list of results."""
    return (
        f"{results.count('pass')} passed, {results.count('fail')} failed, "
        f"{results.count('info')} info"
    )


def value_text(value, missing="-"):
    """A row's value as the tables print it: an integer whole, a float to 3 digits."""
    return missing if value is None else str(value) if isinstance(value, int) else f"{value:.2e}"


def tolerance_text(tol, missing="-"):
    """A row's tolerance as the tables print it."""
    return missing if tol is None else f"{tol:.1e}"


def table(case, rows):
    """The printed table of a comparison's rows and the rows' results."""
    res = [result(r[3], r[4]) for r in rows]
    out = [f"{'case':20} {'what':24} {'quantity':34} {'value':>10} {'tolerance':>10}  result"]
    for (what, quantity, value, tol, _), r in zip(rows, res):
        v, t = value_text(value), tolerance_text(tol)
        out.append(
            f"{case:20} {what:24} {quantity:34} {v:>10} {t:>10}  {r.upper() if r == 'fail' else r}"
        )
    return out, res


def finish(case, rows):
    """Prints a comparison's rows (what, quantity, value, tolerance, ok) as a table, appends them
    to the file named by $GRANSHEAR_LAMMPS_TABLE (compare_all.py's summary) and exits: 1 if any
    failed, 3 if none was compared, else 0."""
    lines, res = table(case, rows)
    print("\n".join(lines))
    path = os.environ.get("GRANSHEAR_LAMMPS_TABLE")
    if path:
        with open(path, "a") as f:
            for (what, quantity, value, tol, ok), r in zip(rows, res):
                d = dict(case=case, what=what, quantity=quantity, value=value, tolerance=tol)
                f.write(json.dumps(dict(d, ok=bool(ok), result=r)) + "\n")
    print(counts(res))
    if res.count("fail"):
        sys.exit(DISAGREED)
    if not res.count("pass"):
        crash(case, "nothing was compared (no row with a tolerance)")
    sys.exit(PASSED)


def kinetic_xy(frames, ly, width, mass):
    """MODEL.md §4's profile-subtracted kinetic part Σ_i m (v_x − <v_x>_bin)(v_y − <v_y>_bin)
    (`mass` m, every disk's: the scene's [interaction] mass) per frame of a bulk dump with
    columns y vx vy: bins of `width` over [0, L_y), the last narrower, disks outside go to the
    nearest bin. An independent binning of LAMMPS's dump (the oracle's own, not granshear's
    StressBins)."""
    nbins = max(1, math.ceil(ly / width))
    out = {}
    for step, rows in frames.items():
        sums = [[0.0, 0.0, 0] for _ in range(nbins)]
        binned = []
        for y, vx, vy in rows.values():
            b = min(max(int(math.floor(y / width)), 0), nbins - 1)
            sums[b][0] += vx
            sums[b][1] += vy
            sums[b][2] += 1
            binned.append((b, vx, vy))
        out[step] = mass * sum(
            (vx - sums[b][0] / sums[b][2]) * (vy - sums[b][1] / sums[b][2]) for b, vx, vy in binned
        )
    return out


def lammps_state(lmp, data, damping, epsilon, cwd=None):
    """LAMMPS's answers for one state (inputs.state_forces, run beside `data` unless `cwd`):
    {"forces": {id: (fx, fy)}, "bulk": (S_xx, S_yy, S_xy), "all": (...), "walls": {top_x, top_y,
    bottom_x, bottom_y} or None}; S = −W, the pair stress sums."""
    cwd = cwd or os.path.dirname(os.path.abspath(data))
    name = os.path.basename(data)
    dump = os.path.join(cwd, name + ".forces")
    script = state_forces(data, damping=damping, epsilon=epsilon, dump=dump)
    rows, _ = run_thermo(lmp, script, cwd, name + ".in")
    row = rows.get(0)
    if row is None or len(row) not in (len(STATE_COLUMNS), len(STATE_COLUMNS) + len(WALL_COLUMNS)):
        raise LammpsError(f"{name}.in: no step-0 thermo row of {' '.join(STATE_COLUMNS)}")
    frame = next(iter(read_dump(dump, ["fx", "fy"]).values()))
    walls = row[len(STATE_COLUMNS) :]
    return {
        "forces": {i: tuple(f) for i, f in frame.items()},
        "bulk": tuple(row[0:3]),
        "all": tuple(row[3:6]),
        "walls": dict(zip(WALL_COLUMNS, walls)) if walls else None,
    }


def compare_state(program, lmp, data, scene=None):
    """Case 1's comparison of one state: rows (engine, quantity, max difference, tolerance) for
    forces, bulk virial and bulk Σ from both granshear engines against LAMMPS, with the
    interaction (ε, b) of `scene` (a dict; default granshear's). Tolerances: 1e-10 of the
    largest pair force; times the largest diameter (1.4 by default) for the virial; over the
    volume for Σ."""
    inter = full_scene(scene or {})["interaction"]
    write_scene(f"{data}.scene.toml", {"interaction": scene_interaction(inter)})
    lam = lammps_state(lmp, data, inter["damping"], inter["epsilon"])
    lf, ls = lam["forces"], lam["bulk"]
    dmax = max(diameters_by_type(read_data(data).atoms).values())
    rows = []
    for engine in ("reference", "cells"):
        fj = f"{data}.{engine}.json"
        granshear(program, "forces", data, f"{data}.scene.toml", "--engine", engine, "-o", fj)
        with open(fj) as f:
            g = json.load(f)
        fmax, volume = g["max_pair_force"], g["Lx"] * g["Ly"]
        df = max(max(abs(g["fx"][i - 1] - lf[i][0]), abs(g["fy"][i - 1] - lf[i][1])) for i in lf)
        wb = g["virial_bulk"]
        # LAMMPS's per-atom stress is minus the virial: S_ab = -W_ab (pair part).
        dw = max(abs(ls[0] + wb["xx"]), abs(ls[1] + wb["yy"]), abs(ls[2] + wb["xy"]))
        dsigma = abs(ls[2] / volume + wb["xy"] / volume)
        rows += [
            (engine, "forces", df, 1e-10 * fmax),
            (engine, "bulk virial", dw, 1e-10 * fmax * dmax),
            (engine, "bulk Sigma", dsigma, 1e-10 * fmax * dmax / volume),
        ]
    return rows


def scene_interaction(inter):
    """The pair law's keys (ε, b) of a full scene's [interaction]: what `granshear forces`
    needs of a scene to evaluate as LAMMPS does."""
    return {"epsilon": inter["epsilon"], "damping": inter["damping"]}


def ensembles(ours, theirs):
    """Two independent samples compared: (mean_ours, se_ours, mean_theirs, se_theirs, |difference|
    / combined standard error). The last is None when either error cannot be stated (fewer
    than two values); with a combined error of 0 it is 0 for equal means, else infinite."""
    (mg, sg), (ml, sl) = mean_se(ours), mean_se(theirs)
    if sg is None or sl is None:
        return mg, sg, ml, sl, None
    se = math.hypot(sg, sl)
    diff = abs(mg - ml) / se if se > 0 else (0.0 if mg == ml else math.inf)
    return mg, sg, ml, sl, diff


def within(what, quantity, value, tol):
    """A row judged value <= tol; reported as a figure (info) when the value cannot be stated."""
    if value is None:
        return (what, f"{quantity} (not stated: fewer than 2 samples)", None, None, True)
    return (what, quantity, value, tol, value <= tol)


def printed(text, key):
    """The number after `key` on the first line of LAMMPS's screen output `text` that starts
    with it (a `print "KEY value"` of the input); LammpsError if there is none."""
    line = next((ln for ln in text.splitlines() if ln.startswith(key + " ")), None)
    if line is None:
        raise LammpsError(f"LAMMPS printed no {key} line", tail_of(text))
    return float(line.split()[1])


def max_distance(ours, theirs, lx, ly=None):
    """The largest |Δx| or |Δy| (σ) over the disks of `theirs` between two states {id: (x, y,
    ...)}, x to the nearest image of period `lx`, y too when `ly` is given (periodic in y)."""
    d = 0.0
    for i, b in theirs.items():
        dx, dy = ours[i][0] - b[0], ours[i][1] - b[1]
        dx -= lx * round(dx / lx)
        if ly is not None:
            dy -= ly * round(dy / ly)
        d = max(d, abs(dx), abs(dy))
    return d


def positions(frame, columns):
    """{id: (x, y)} of a dump frame {id: [values of `columns`]}."""
    kx, ky = columns.index("x"), columns.index("y")
    return {i: (r[kx], r[ky]) for i, r in frame.items()}


def growth_fits(t, d):
    """How a distance d(t) > 0 grows: ((R², λ) of log d = a + λ t, (R², p) of log d = a + p log
    t), the exponential of chaos amplifying round-off and the power law of a drift. A constant
    log d fits both perfectly (R² 1)."""
    out = []
    y = np.log(np.asarray(d, dtype=float))
    for x in (np.asarray(t, dtype=float), np.log(np.asarray(t, dtype=float))):
        slope, icpt = np.polyfit(x, y, 1)
        resid = y - (slope * x + icpt)
        # A constant (max = min: its variance is round-off) fits both exactly.
        out.append((float(1 - resid.var() / y.var()) if np.ptp(y) > 0 else 1.0, float(slope)))
    return out


def ulps(x, y):
    """The signed count of representable doubles from `y` to `x` (both finite, same sign)."""
    bits = struct.Struct("<q")
    return bits.unpack(struct.pack("<d", x))[0] - bits.unpack(struct.pack("<d", y))[0]


def lammps_read(lmp, data, work, columns=("diameter", "mass")):
    """What LAMMPS made of the data file `data`: {id: [floats of `columns`]} as it writes them
    back after read_data (inputs.read_back, run in `work`)."""
    dump = os.path.join(work, os.path.basename(data) + ".dump")
    run_input(lmp, read_back(data, dump, list(columns)), work, os.path.basename(data) + ".in")
    return next(iter(read_dump(dump, list(columns)).values()))
