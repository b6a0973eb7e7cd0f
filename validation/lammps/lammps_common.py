"""What the LAMMPS comparisons share: reading and editing granshear's packing files (SPEC §2b)
and the LAMMPS set-up of this model (SPEC §7)."""
import json
import math
import os
import random
import subprocess
import sys

DAMPING = 0.0375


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
        v = (rng.gauss(0, rms), rng.gauss(0, rms)) if t <= 2 else ((top_u, 0.0) if t >= 5 else (0.0, 0.0))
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
                s.append(f"pair_coeff {i} {j} hooke {epsilon / sig**2:.17g} {damping} tangential "
                         f"linear_nohistory 0 0 damping velocity")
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


def shear_script(start, mode, dt, steps, rate, stress, every=1, dumps=(), damping=DAMPING, epsilon=1.0):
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
        top = ["velocity top set 0 0 0 units box",
               f"fix 2 top aveforce {stress * lx / ntop!r} NULL NULL", "fix 5 top setforce NULL 0.0 0.0"]
    s = ["group bulk type 1 2", "group bottom type 3 4", "group top type 5 6"] + top + [
        "velocity bottom set 0 0 0 units box",
        "fix 1 all nve", "fix 3 bottom setforce 0 0 0", "fix 4 all enforce2d",
        f"timestep {dt}", "compute sa bulk stress/atom NULL pair", "compute sxy bulk reduce sum c_sa[4]",
        "variable tx equal xcm(top,x)", "variable tv equal vcm(top,x)",
        f"thermo {every}", "thermo_style custom step f_2[1] f_3[1] c_sxy v_tx v_tv",
        "thermo_modify norm no format float %.17g"]
    for k, (group, n, path, cols) in enumerate(dumps):
        s += [f"dump d{k} {group} custom {n} {path} id {' '.join(cols)}",
              f"dump_modify d{k} format float %.17g sort id"]
    return lammps_header(start, damping, epsilon) + "\n".join(s + [f"run {steps}"]) + "\n"


def run_thermo(lmp, script, cwd, name="in.lammps"):
    """Runs `script` in `cwd`; returns thermo rows {step: [values after step]} and the wall time
    LAMMPS reports for its run loop (s)."""
    path = os.path.join(cwd, name)
    open(path, "w").write(script)
    out = subprocess.run([lmp, "-in", path, "-log", "none"], check=True, capture_output=True,
                         text=True, cwd=cwd).stdout.splitlines()
    rows, on, seconds = {}, False, float("nan")
    for ln in out:
        w = ln.split()
        if w[:1] == ["Step"]:
            on, ncol = True, len(w)
        elif on and len(w) == ncol and w[0].isdigit():
            rows[int(w[0])] = [float(x) for x in w[1:]]
        elif w[:2] == ["Loop", "time"]:
            on, seconds = False, float(w[3])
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
        out[step] = sum((vx - sums[b][0] / sums[b][2]) * (vy - sums[b][1] / sums[b][2])
                        for b, vx, vy in binned)
    return out


def lammps_forces(lmp, data):
    """LAMMPS's forces {id: (fx, fy)} and bulk pair stress sums (S_xx, S_yy, S_xy) of one state,
    by run 0 (velocities enter through the damping term)."""
    body = ["group bulk type 1 2", "compute sa all stress/atom NULL pair"]
    body += [f"compute s{c} bulk reduce sum c_sa[{k}]" for c, k in (("xx", 1), ("yy", 2), ("xy", 4))]
    body += ["thermo_style custom step c_sxx c_syy c_sxy", "thermo_modify format float %.17g",
             f"dump d all custom 1 {data}.forces id fx fy", "dump_modify d format float %.17g sort id",
             "run 0", 'print "BULK_STRESS $(c_sxx:%.17g) $(c_syy:%.17g) $(c_sxy:%.17g)"']
    inp = data + ".in"
    open(inp, "w").write(lammps_header(data) + "\n".join(body) + "\n")
    out = subprocess.run([lmp, "-in", inp, "-log", "none"], check=True, capture_output=True,
                         text=True, cwd=os.path.dirname(os.path.abspath(data))).stdout
    stress = next(ln for ln in out.splitlines() if ln.startswith("BULK_STRESS")).split()[1:]
    frame = next(iter(read_dump(data + ".forces", ["fx", "fy"]).values()))
    return {i: tuple(f) for i, f in frame.items()}, [float(x) for x in stress]


def compare_state(granshear, lmp, data):
    """Case 1's comparison of one state: rows (engine, quantity, max difference, tolerance) for
    forces, bulk virial and bulk Sigma from both engines against LAMMPS. Tolerances: 1e-10 of the
    largest pair force; times the largest diameter (1.4) for the virial; over the volume for Sigma."""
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
        rows += [(engine, "forces", df, 1e-10 * fmax),
                 (engine, "bulk virial", dw, 1e-10 * fmax * dmax),
                 (engine, "bulk Sigma", dsigma, 1e-10 * fmax * dmax / volume)]
    return rows


def finish(case, rows):
    """Prints a comparison's rows (what, quantity, value, tolerance, ok) as a table, appends them
    to the file named by $GRANSHEAR_LAMMPS_TABLE (compare_all.py's summary) and exits 1 if any
    failed. A value of None is a report without a tolerance (always ok)."""
    print(f"{'case':20} {'what':24} {'quantity':34} {'value':>10} {'tolerance':>10}  result")
    for what, quantity, value, tol, ok in rows:
        v = "-" if value is None else str(value) if isinstance(value, int) else f"{value:.2e}"
        t = "-" if tol is None else f"{tol:.1e}"
        print(f"{case:20} {what:24} {quantity:34} {v:>10} {t:>10}  {'pass' if ok else 'FAIL'}")
    path = os.environ.get("GRANSHEAR_LAMMPS_TABLE")
    if path:
        with open(path, "a") as f:
            for what, quantity, value, tol, ok in rows:
                f.write(json.dumps(dict(case=case, what=what, quantity=quantity, value=value,
                                        tolerance=tol, ok=bool(ok))) + "\n")
    failed = sum(1 for r in rows if not r[4])
    print(f"{len(rows) - failed} passed, {failed} failed")
    sys.exit(1 if failed else 0)
