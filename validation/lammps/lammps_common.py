"""What the LAMMPS comparisons share: reading and editing granshear's packing files (SPEC §2b),
the LAMMPS set-up of this model (SPEC §7), running `lmp`, and the scripts' common command line
and exit statuses (0 every comparison passed, 1 one disagreed, 2 bad arguments, 3 crashed: LAMMPS
or granshear failed, or nothing was compared)."""
import argparse
import json
import math
import os
import random
import shlex
import shutil
import signal
import subprocess
import sys
import traceback

DAMPING = 0.0375
PASSED, DISAGREED, BAD_ARGUMENTS, CRASHED = 0, 1, 2, 3
TAIL = 20  # lines of a failed program's output shown
EXIT_STATUSES = """exit status:
  0  every comparison passed
  1  a comparison ran and disagreed (its rows say which)
  2  bad arguments
  3  crashed: LAMMPS or granshear failed or timed out, or nothing was compared (the failed
     program's last lines of output are printed)"""
LMP_HELP = (
    "LAMMPS command, split as a shell would: a path, or a launcher such as "
    "'mpirun -np 2 lmp_mpi'; '-' takes $LMP (default: lmp on PATH)"
)


class LammpsError(RuntimeError):
    """lmp failed (non-zero exit, an ERROR line, or none of the output asked for); `tail` is the
    last lines of what it printed."""

    def __init__(self, message, tail=""):
        super().__init__(message)
        self.tail = tail


def tail_of(text, n=TAIL):
    lines = (text or "").rstrip("\n").split("\n")
    return "\n".join(lines[-n:])


def lmp_command(lmp=None):
    """The argument list of the LAMMPS command `lmp`: a list as it is; a string naming an existing
    file as one word; else split with shlex (a launcher and its arguments). None, '' or '-' take
    $LMP, default lmp. A relative program path is made absolute (lmp runs in other directories)."""
    if isinstance(lmp, (list, tuple)):
        words = list(lmp)
    else:
        if lmp in (None, "", "-"):
            lmp = os.environ.get("LMP") or "lmp"
        words = [lmp] if os.path.isfile(lmp) else shlex.split(lmp)
    if not words:
        raise LammpsError("empty LAMMPS command")
    if os.sep in words[0] and os.path.exists(words[0]):
        words[0] = os.path.abspath(words[0])
    return words


def lmp_found(lmp=None):
    """Whether the program of the LAMMPS command `lmp` exists (the launcher's, for mpirun ...)."""
    w = lmp_command(lmp)[0]
    return os.access(w, os.X_OK) if os.sep in w else shutil.which(w) is not None


def run_lmp(lmp, args, cwd, timeout=None):
    """Runs the LAMMPS command `lmp` with `args` in `cwd`; returns its screen output. Raises
    LammpsError, with the output's last lines, if it cannot start, exits non-zero, prints an
    ERROR line or prints no 'LAMMPS (version)' banner (keep the screen on: no -screen none)."""
    cmd = lmp_command(lmp) + list(args)
    try:
        r = run_group(cmd, cwd, timeout)
    except OSError as e:
        raise LammpsError(f"cannot run {shlex.join(cmd)}: {e}") from e
    return checked_lmp(cmd, cwd, r.returncode, r.stdout, r.stderr)


def checked_lmp(cmd, cwd, returncode, stdout, stderr=""):
    """The screen output `stdout` of the finished LAMMPS command `cmd` (run in `cwd`); raises
    LammpsError, with the output's last lines, if it exited non-zero, printed an ERROR line or
    printed no 'LAMMPS (version)' banner."""
    out = "\n".join(x.rstrip("\n") for x in (stdout, stderr) if x.strip())
    what = f"{shlex.join(cmd)} (in {cwd})"
    if returncode != 0:
        raise LammpsError(f"{what} exited {returncode}", tail_of(out))
    errors = [ln for ln in out.splitlines() if ln.startswith("ERROR")]
    if errors:
        raise LammpsError(f"{what} exited 0 but printed {errors[0]}", tail_of(out))
    if not any(ln.startswith("LAMMPS (") for ln in stdout.splitlines()):
        raise LammpsError(
            f"{what} exited 0 without LAMMPS's banner 'LAMMPS (version)': "
            "not LAMMPS, or its screen output is off",
            tail_of(out),
        )
    return stdout


def run_group(cmd, cwd=None, timeout=None):
    """subprocess.run(cmd, capture_output=True, text=True) in a process group of its own, all of
    which (an MPI launcher's ranks too) is killed if `timeout` (s) runs out."""
    p = subprocess.Popen(
        cmd,
        cwd=cwd,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=timeout is not None,
    )
    try:
        out, err = p.communicate(timeout=timeout)
    except BaseException:
        if timeout is not None:
            os.killpg(p.pid, signal.SIGKILL)
        p.kill()
        p.communicate()
        raise
    return subprocess.CompletedProcess(cmd, p.returncode, out, err)


def lmp_version(lmp=None, timeout=60, cwd=None):
    """(version line, installed packages) of the LAMMPS command `lmp`, from `lmp -h`; on failure
    the reason as version and None as packages."""
    try:
        r = run_group(lmp_command(lmp) + ["-h"], cwd, timeout)
    except (OSError, subprocess.TimeoutExpired, LammpsError) as e:
        return f"lmp -h failed: {e}", None
    lines = r.stdout.splitlines()
    version = next((ln.strip() for ln in lines if ln.strip()), "")
    if r.returncode != 0:
        version = f"lmp -h exited {r.returncode}: {version or tail_of(r.stderr, 1)}"
    packages, on = [], False
    for ln in lines:
        if ln.startswith("Installed packages:"):
            on = True
        elif on and ln.strip():
            packages += ln.split()
        elif on and packages:
            break
    return version, (packages if on else None)


def arguments(doc, extra=(), argv=None):
    """The comparison scripts' command line: GRANSHEAR LMP WORKDIR, then `extra` positionals
    (name, type, default, help), all after WORKDIR optional, in that order. --help prints `doc`;
    bad arguments exit 2."""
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
    return p.parse_args(argv)


def guarded(case, main):
    """Runs a comparison's `main`; a failure of LAMMPS, granshear or this script is reported as
    `case` crashed, with the failed program's last lines of output, and exits 3 (not 1, which is
    a comparison that ran and disagreed)."""
    try:
        main()
    except LammpsError as e:
        crash(case, f"LAMMPS failed: {e}", e.tail)
    except subprocess.CalledProcessError as e:
        out = "".join(x for x in (e.stdout, e.stderr) if isinstance(x, str))
        crash(case, f"{shlex.join(map(str, e.cmd))} exited {e.returncode}", tail_of(out))
    except subprocess.TimeoutExpired as e:
        crash(case, f"{e.cmd} timed out after {e.timeout} s")
    except KeyboardInterrupt:
        raise
    except Exception as e:  # noqa: BLE001 -- every other failure is a crash too, with its trace
        crash(case, f"{type(e).__name__}: {e}", tail_of(traceback.format_exc()))


def crash(case, message, tail=""):
    sys.stdout.flush()
    sys.stderr.write(f"{case}: crashed: {message}\n")
    if tail:
        sys.stderr.write("".join(f"  | {ln}\n" for ln in tail.split("\n")))
    sys.stderr.flush()
    sys.exit(CRASHED)


def read_data(path):
    lines = open(path).read().split("\n")
    atoms, vel, section = {}, {}, None
    for ln in lines[1:]:
        w = ln.split("#")[0].split()
        if not w:
            continue
        if w[0] in ("Atoms", "Velocities"):
            section = w[0]
            continue
        if section == "Atoms" and len(w) == 10:
            atoms[int(w[0])] = w
        elif section == "Velocities" and len(w) == 7:
            vel[int(w[0])] = w
    return lines, atoms, vel


def with_velocities(src, dst, rms, seed, top_u=0.01):
    """Rewrites the velocities: bulk disks random (rms per component), top u, bottom 0."""
    _, atoms, _ = read_data(src)
    rng = random.Random(seed)
    frame = {}
    for i, w in atoms.items():  # file order, which is the Velocities section's
        t = int(w[1])
        v = (
            (rng.gauss(0, rms), rng.gauss(0, rms))
            if t <= 2
            else ((top_u, 0.0) if t >= 5 else (0.0, 0.0))
        )
        frame[i] = [float(w[4]), float(w[5]), int(w[7]), int(w[8]), *v]
    write_state(src, frame, dst)


def mean_se(values):
    """Mean and standard error of the mean of independent values."""
    m = sum(values) / len(values)
    return m, math.sqrt(sum((x - m) ** 2 for x in values) / (len(values) - 1) / len(values))


def lammps_header(data, damping=DAMPING, epsilon=1.0):
    """units, atom style, the packing, and pair granular with every type pair explicit (left out,
    LAMMPS would mix k geometrically) and boundary pairs excluded in walled scenes."""
    _, atoms, _ = read_data(data)
    diam = {}
    for w in atoms.values():
        diam[int(w[1])] = float(w[2])
    walled = " walls 1" in open(data).readline()
    types = sorted(diam)
    s = ["units lj", "dimension 2", "atom_style sphere", "comm_modify vel yes", f"read_data {data}"]
    if walled:
        s.append("change_box all boundary p f p")
    s.append("pair_style granular")
    for i in types:
        for j in types:
            if j >= i:
                sig = 0.5 * (diam[i] + diam[j])
                s.append(
                    f"pair_coeff {i} {j} hooke {epsilon / sig**2:.17g} {damping} tangential "
                    f"linear_nohistory 0 0 damping velocity"
                )
    if walled:
        b = [t for t in types if t >= 3]
        s += [f"neigh_modify exclude type {i} {j}" for i in b for j in b if j >= i]
    s.append("neighbor 0.3 bin")
    return "\n".join(s) + "\n"


def read_dump(path, columns):
    """Frames of a LAMMPS custom dump as {step: {id: [floats of `columns` after id]}}."""
    frames, lines, k = {}, open(path).read().split("\n"), 0
    while k < len(lines):
        if lines[k] == "ITEM: TIMESTEP":
            step, n = int(lines[k + 1]), int(lines[k + 3])
            head = lines[k + 8].split()[2:]
            assert head[0] == "id" and head[1:] == columns, f"{path}: columns {head}"
            rows = (lines[k + 9 + i].split() for i in range(n))
            frames[step] = {int(w[0]): [float(v) for v in w[1:]] for w in rows}
            k += 9 + n
        else:
            k += 1
    return frames


DUMP_STATE = ["x", "y", "ix", "iy", "vx", "vy"]


def write_state(template, frame, dst):
    """granshear's data file `template` with positions, images and velocities from `frame`,
    {id: [x, y, ix, iy, vx, vy]}: a dump frame of DUMP_STATE (LAMMPS's own state, for granshear
    to evaluate) or a state made up here."""
    lines, _, _ = read_data(template)
    out, section = [], None
    for ln in lines:
        w = ln.split()
        if w and w[0] in ("Atoms", "Velocities"):
            section = w[0]
        elif section == "Atoms" and len(w) == 10:
            x, y, ix, iy, _, _ = frame[int(w[0])]
            w[4], w[5], w[7], w[8] = f"{x:.17g}", f"{y:.17g}", str(int(ix)), str(int(iy))
            ln = " ".join(w)
        elif section == "Velocities" and len(w) == 7:
            vx, vy = frame[int(w[0])][4:6]
            ln = f"{w[0]} {vx:.17g} {vy:.17g} 0 0 0 0"
        out.append(ln)
    open(dst, "w").write("\n".join(out))


def box_of(data):
    """L_x, L_y of a granshear data file (from its header line)."""
    w = open(data).readline().split()
    return float(w[w.index("Lx") + 1]), float(w[w.index("Ly") + 1])


def shear_script(
    start, mode, dt, steps, rate, stress, every=1, dumps=(), damping=DAMPING, epsilon=1.0
):
    """The LAMMPS input of a shear run of granshear's walled packing `start` (SPEC §7): top and
    bottom held by fix setforce, the top moving at u = rate L_y (mode velocity) or driven by fix
    aveforce F0/N_top per atom from rest (mode force). Thermo every `every` steps: step, the top
    and bottom walls' contact forces f_ID[1] (thermo_modify norm no: in lj units LAMMPS otherwise
    divides extensive output by the atom count), the bulk pair stress sum (compute stress/atom,
    S = -W) and the top's x and v_x. `dumps`: (group, every, file, columns) custom dumps."""
    lx, ly = box_of(start)
    _, atoms, _ = read_data(start)
    ntop = sum(1 for w in atoms.values() if w[1] in ("5", "6"))
    if mode == "velocity":
        top = [f"velocity top set {rate * ly!r} 0 0 units box", "fix 2 top setforce 0 0 0"]
    else:  # F0 = Sigma L_x, given per atom; NULL leaves x alone in setforce
        top = [
            "velocity top set 0 0 0 units box",
            f"fix 2 top aveforce {stress * lx / ntop!r} NULL NULL",
            "fix 5 top setforce NULL 0.0 0.0",
        ]
    s = (
        ["group bulk type 1 2", "group bottom type 3 4", "group top type 5 6"]
        + top
        + [
            "velocity bottom set 0 0 0 units box",
            "fix 1 all nve",
            "fix 3 bottom setforce 0 0 0",
            "fix 4 all enforce2d",
            f"timestep {dt}",
            "compute sa bulk stress/atom NULL pair",
            "compute sxy bulk reduce sum c_sa[4]",
            "variable tx equal xcm(top,x)",
            "variable tv equal vcm(top,x)",
            f"thermo {every}",
            "thermo_style custom step f_2[1] f_3[1] c_sxy v_tx v_tv",
            "thermo_modify norm no format float %.17g",
        ]
    )
    for k, (group, n, path, cols) in enumerate(dumps):
        s += [
            f"dump d{k} {group} custom {n} {path} id {' '.join(cols)}",
            f"dump_modify d{k} format float %.17g sort id",
        ]
    return lammps_header(start, damping, epsilon) + "\n".join(s + [f"run {steps}"]) + "\n"


def run_thermo(lmp, script, cwd, name="in.lammps", timeout=None):
    """Runs `script` in `cwd`; returns thermo rows {step: [values after step]} and the wall time
    LAMMPS reports for its run loop (s). LammpsError if lmp fails or prints no thermo rows."""
    path = os.path.join(cwd, name)
    open(path, "w").write(script)
    text = run_lmp(lmp, ["-in", path, "-log", "none"], cwd, timeout)
    return thermo_of(text, f"{lmp} printed no thermo rows for {path}")


def thermo_of(text, what="lmp printed no thermo rows"):
    """Thermo rows {step: [values after step]} and the "Loop time" (s) of LAMMPS's screen output
    `text`; LammpsError(`what`) if it has no thermo rows."""
    rows, on, seconds = {}, False, float("nan")
    for ln in text.splitlines():
        w = ln.split()
        if w[:1] == ["Step"]:
            on, ncol = True, len(w)
        elif on and len(w) == ncol and w[0].isdigit():
            rows[int(w[0])] = [float(x) for x in w[1:]]
        elif w[:2] == ["Loop", "time"]:
            on, seconds = False, float(w[3])
    if not rows:
        raise LammpsError(what, tail_of(text))
    return rows, seconds


def kinetic_xy(frames, ly, width):
    """SPEC §4's profile-subtracted kinetic part sum_i (v_x - <v_x>_bin)(v_y - <v_y>_bin) per
    frame of a bulk dump with columns y vx vy; bins of `width` over [0, L_y), the last narrower,
    disks outside go to the nearest bin."""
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
        out[step] = sum(
            (vx - sums[b][0] / sums[b][2]) * (vy - sums[b][1] / sums[b][2]) for b, vx, vy in binned
        )
    return out


def lammps_forces(lmp, data):
    """LAMMPS's forces {id: (fx, fy)} and bulk pair stress sums (S_xx, S_yy, S_xy) of one state,
    by run 0 (velocities enter through the damping term)."""
    body = ["group bulk type 1 2", "compute sa all stress/atom NULL pair"]
    body += [
        f"compute s{c} bulk reduce sum c_sa[{k}]" for c, k in (("xx", 1), ("yy", 2), ("xy", 4))
    ]
    body += [
        "thermo_style custom step c_sxx c_syy c_sxy",
        "thermo_modify format float %.17g",
        f"dump d all custom 1 {data}.forces id fx fy",
        "dump_modify d format float %.17g sort id",
        "run 0",
        'print "BULK_STRESS $(c_sxx:%.17g) $(c_syy:%.17g) $(c_sxy:%.17g)"',
    ]
    inp = data + ".in"
    open(inp, "w").write(lammps_header(data) + "\n".join(body) + "\n")
    out = run_lmp(lmp, ["-in", inp, "-log", "none"], os.path.dirname(os.path.abspath(data)))
    stress = next((ln for ln in out.splitlines() if ln.startswith("BULK_STRESS")), None)
    if stress is None or not os.path.exists(data + ".forces"):
        raise LammpsError(
            f"{lmp} printed no BULK_STRESS line or wrote no dump for {inp}", tail_of(out)
        )
    stress = stress.split()[1:]
    frame = next(iter(read_dump(data + ".forces", ["fx", "fy"]).values()))
    return {i: tuple(f) for i, f in frame.items()}, [float(x) for x in stress]


def compare_state(granshear, lmp, data):
    """Case 1's comparison of one state: rows (engine, quantity, max difference, tolerance) for
    forces, bulk virial and bulk Sigma from both engines against LAMMPS. Tolerances: 1e-10 of the
    largest pair force; times the largest diameter (1.4) for the virial; over the volume for Sigma.
    """
    lf, ls = lammps_forces(lmp, data)
    rows = []
    for engine in ("reference", "cells"):
        fj = f"{data}.{engine}.json"
        subprocess.run([granshear, "forces", data, "--engine", engine, "-o", fj], check=True)
        g = json.load(open(fj))
        fmax, dmax, volume = g["max_pair_force"], 1.4, g["Lx"] * g["Ly"]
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


def result(tolerance, ok):
    """A row's result: info (a figure reported without a tolerance), pass or fail."""
    return "info" if tolerance is None else "pass" if ok else "fail"


def counts(results):
    """'N passed, M failed, K info' of a list of results."""
    return (
        f"{results.count('pass')} passed, {results.count('fail')} failed, "
        f"{results.count('info')} info"
    )


def finish(case, rows):
    """Prints a comparison's rows (what, quantity, value, tolerance, ok) as a table, appends them
    to the file named by $GRANSHEAR_LAMMPS_TABLE (compare_all.py's summary) and exits: 1 if any
    failed, 3 if none was compared, else 0. A row whose tolerance is None reports a figure: info,
    counted apart, neither pass nor fail."""
    res = [result(r[3], r[4]) for r in rows]
    print(f"{'case':20} {'what':24} {'quantity':34} {'value':>10} {'tolerance':>10}  result")
    for (what, quantity, value, tol, ok), r in zip(rows, res):
        v = "-" if value is None else str(value) if isinstance(value, int) else f"{value:.2e}"
        t = "-" if tol is None else f"{tol:.1e}"
        print(
            f"{case:20} {what:24} {quantity:34} {v:>10} {t:>10}  {r.upper() if r == 'fail' else r}"
        )
    path = os.environ.get("GRANSHEAR_LAMMPS_TABLE")
    if path:
        with open(path, "a") as f:
            for (what, quantity, value, tol, ok), r in zip(rows, res):
                f.write(
                    json.dumps(
                        dict(
                            case=case,
                            what=what,
                            quantity=quantity,
                            value=value,
                            tolerance=tol,
                            ok=bool(ok),
                            result=r,
                        )
                    )
                    + "\n"
                )
    print(counts(res))
    if res.count("fail"):
        sys.exit(DISAGREED)
    if not res.count("pass"):
        crash(case, "nothing was compared (no row with a tolerance)")
    sys.exit(PASSED)
