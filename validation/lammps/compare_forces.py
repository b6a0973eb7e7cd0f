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
import os
import random
import subprocess
import sys

from lammps_common import read_data, with_velocities, lammps_header

granshear, lmp, work = sys.argv[1], sys.argv[2], sys.argv[3]
n0 = int(sys.argv[4]) if len(sys.argv) > 4 else 256
os.makedirs(work, exist_ok=True)


def prepare(name, scene):
    path = os.path.join(work, name + ".toml")
    open(path, "w").write(scene)
    data = os.path.join(work, name + "_quenched.data")
    subprocess.run([granshear, "prepare", path, "-o", data], check=True, stdout=subprocess.DEVNULL)
    final = os.path.join(work, name + ".data")
    with_velocities(data, final, 1e-2, hash(name) % 1000)
    return final


def run_lammps(data):
    inp = data + ".in"
    body = ["group bulk type 1 2", "compute sa all stress/atom NULL pair"]
    body += [f"compute s{c} bulk reduce sum c_sa[{k}]" for c, k in (("xx", 1), ("yy", 2), ("xy", 4))]
    body += ["thermo_style custom step c_sxx c_syy c_sxy", "thermo_modify format float %.17g",
             f"dump d all custom 1 {data}.forces id fx fy", "dump_modify d format float %.17g sort id",
             "run 0", 'print "BULK_STRESS $(c_sxx:%.17g) $(c_syy:%.17g) $(c_sxy:%.17g)"']
    open(inp, "w").write(lammps_header(data) + "\n".join(body) + "\n")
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
