#!/usr/bin/python3
"""LAMMPS as oracle, case 1 of issue 5: forces, pair virial and bulk stress of the same states
from LAMMPS (pair granular, hooke with velocity damping; SPEC §7) and from both granshear
engines. States: dilute random, quenched phi = 0.85, compressed phi = 1.1, and a walled packing
with boundary disks; all with random velocities so the damping term is exercised.

Tolerance: 1e-10 of the largest pair force for forces; 1e-10 of (largest pair force x largest
diameter) for the bulk virial, and that over the volume for the bulk stress.
usage: compare_forces.py GRANSHEAR LMP WORKDIR [N0 (256)]
Prints a table and exits 1 if any comparison fails."""
import json
import math
import os
import random
import subprocess
import sys

granshear, lmp, work = sys.argv[1], sys.argv[2], sys.argv[3]
n0 = int(sys.argv[4]) if len(sys.argv) > 4 else 256
os.makedirs(work, exist_ok=True)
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
    """Rewrites the Velocities section: bulk disks random (rms per component), top u, bottom 0."""
    lines, atoms, _ = read_data(src)
    rng = random.Random(seed)
    out, section = [], None
    for ln in lines:
        w = ln.split()
        if w and w[0] == "Velocities":
            section = "Velocities"
            out.append(ln)
            continue
        if section == "Velocities" and len(w) == 7:
            t = int(atoms[int(w[0])][1])
            vx, vy = (rng.gauss(0, rms), rng.gauss(0, rms)) if t <= 2 else ((top_u, 0.0) if t >= 5 else (0.0, 0.0))
            out.append(f"{w[0]} {vx:.17g} {vy:.17g} 0 0 0 0")
        else:
            out.append(ln)
    open(dst, "w").write("\n".join(out))


def prepare(name, scene):
    path = os.path.join(work, name + ".toml")
    open(path, "w").write(scene)
    data = os.path.join(work, name + "_quenched.data")
    subprocess.run([granshear, "prepare", path, "-o", data], check=True, stdout=subprocess.DEVNULL)
    final = os.path.join(work, name + ".data")
    with_velocities(data, final, 1e-2, hash(name) % 1000)
    return final


def lammps_input(data, walled, diam):
    types = sorted(diam)
    s = ["units lj", "dimension 2", "atom_style sphere", "comm_modify vel yes",
         f"read_data {data}"]
    if walled:
        s.append("change_box all boundary p f p")
    s += ["pair_style granular"]
    for i in types:
        for j in types:
            if j < i:
                continue
            sig = 0.5 * (diam[i] + diam[j])
            s.append(f"pair_coeff {i} {j} hooke {1.0 / sig**2:.17g} {DAMPING} tangential "
                     f"linear_nohistory 0 0 damping velocity")
    if walled:  # boundary disks never see each other
        b = [t for t in types if t >= 3]
        s += [f"neigh_modify exclude type {i} {j}" for i in b for j in b if j >= i]
    s += ["neighbor 0.3 bin", "group bulk type 1 2",
          "compute sa all stress/atom NULL pair"]
    s += [f"compute s{c} bulk reduce sum c_sa[{k}]" for c, k in (("xx", 1), ("yy", 2), ("xy", 4))]
    s += ["thermo_style custom step c_sxx c_syy c_sxy", "thermo_modify format float %.17g",
          f"dump d all custom 1 {data}.forces id fx fy", "dump_modify d format float %.17g sort id",
          "run 0",
          'print "BULK_STRESS $(c_sxx:%.17g) $(c_syy:%.17g) $(c_sxy:%.17g)"']
    return "\n".join(s) + "\n"


def run_lammps(data):
    _, atoms, _ = read_data(data)
    diam = {}
    for w in atoms.values():
        diam[int(w[1])] = float(w[2])
    walled = " walls 1" in open(data).readline()
    inp = data + ".in"
    open(inp, "w").write(lammps_input(data, walled, diam))
    out = subprocess.run([lmp, "-in", inp, "-log", "none"], check=True, capture_output=True,
                         text=True, cwd=work).stdout
    stress = next(ln for ln in out.splitlines() if ln.startswith("BULK_STRESS")).split()[1:]
    forces = {}
    lines = open(data + ".forces").read().split("\n")
    start = lines.index("ITEM: ATOMS id fx fy") + 1
    for ln in lines[start:]:
        w = ln.split()
        if len(w) == 3:
            forces[int(w[0])] = (float(w[1]), float(w[2]))
    return forces, [float(x) for x in stress]


states = {
    "dilute random": None,
    "quenched phi 0.85": prepare("q085", f"[packing]\nN0 = {n0}\nwalls = false\n[shear]\nmode = \"none\"\n[run]\ntime = 1\n"),
    "compressed phi 1.1": prepare("c110", f"[packing]\nN0 = {n0}\nphi = 1.1\nwalls = false\n[shear]\nmode = \"none\"\n[run]\ntime = 1\n"),
    "walled packing": prepare("walled", f"[packing]\nN0 = {n0}\n"),
}
# Dilute random: a prepared packing's disks moved to random places (overlaps without a quench).
q = states["quenched phi 0.85"]
lines, atoms, _ = read_data(q)
rng = random.Random(5)
L = float(lines[0].split(" Lx ")[1].split()[0])
out, section = [], None
for ln in lines:
    w = ln.split()
    if w and w[0] in ("Atoms", "Velocities"):
        section = w[0]
    if section == "Atoms" and len(w) == 10:
        w[4], w[5] = f"{rng.uniform(0, L):.17g}", f"{rng.uniform(0, L):.17g}"
        w[7] = w[8] = "0"
        ln = " ".join(w)
    out.append(ln)
dilute = os.path.join(work, "dilute.data")
open(dilute, "w").write("\n".join(out))
states["dilute random"] = dilute

failures = 0
print(f"{'case':22} {'engine':10} {'quantity':12} {'max diff':>10} {'tolerance':>10}  result")
for name, data in states.items():
    lf, ls = run_lammps(data)
    for engine in ("reference", "cells"):
        fj = os.path.join(work, f"{os.path.basename(data)}.{engine}.json")
        subprocess.run([granshear, "forces", data, "--engine", engine, "-o", fj], check=True)
        g = json.load(open(fj))
        fmax = g["max_pair_force"]
        dmax = 1.4
        df = max(max(abs(g["fx"][i - 1] - lf[i][0]), abs(g["fy"][i - 1] - lf[i][1])) for i in lf)
        wb = g["virial_bulk"]
        # LAMMPS's per-atom stress is minus the virial: S_ab = -W_ab (pair part).
        dw = max(abs(ls[0] + wb["xx"]), abs(ls[1] + wb["yy"]), abs(ls[2] + wb["xy"]))
        V = g["Lx"] * g["Ly"]
        dsigma = abs(ls[2] / V - (-wb["xy"] / V))
        for quantity, diff, tol in (("forces", df, 1e-10 * fmax),
                                    ("bulk virial", dw, 1e-10 * fmax * dmax),
                                    ("bulk Sigma", dsigma, 1e-10 * fmax * dmax / V)):
            ok = diff <= tol
            failures += not ok
            print(f"{name:22} {engine:10} {quantity:12} {diff:10.2e} {tol:10.2e}  {'pass' if ok else 'FAIL'}")
print(f"{sum(1 for _ in states) * 6 - failures} passed, {failures} failed")
sys.exit(1 if failures else 0)
