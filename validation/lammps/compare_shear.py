#!/usr/bin/python3
"""LAMMPS as oracle, cases 3 and 4 of issue 5: shear of a walled packing at constant velocity
(mode velocity) or under constant force (mode force: the top starts at rest, LAMMPS's
fix aveforce F0/N_top per atom plus setforce NULL 0 0). Every step: bulk Sigma (SPEC §4) and both
wall stresses, and in force mode the top's position and velocity, from LAMMPS and from granshear
(both engines) must agree to 1e-8 of their scale for the first `steps` steps.

LAMMPS: top and bottom held by fix setforce (the top moving at u), whose f_ID[1] is the wall's
contact force (with thermo_modify norm no: in lj units LAMMPS otherwise divides extensive thermo
output by the atom count); the bulk stress is the pair part of compute stress/atom summed over the bulk
(S = -W) plus SPEC §4's profile-subtracted kinetic part, computed here from dumped velocities
with the same stress bins (width 1.4 over [0, L_y), the last narrower, outside -> nearest).
usage: compare_shear.py GRANSHEAR LMP WORKDIR [N0 (256)] [steps (500)] [velocity|force]"""
import csv
import math
import os
import subprocess
import sys

from lammps_common import lammps_header

granshear, lmp, work = sys.argv[1], sys.argv[2], sys.argv[3]
n0 = int(sys.argv[4]) if len(sys.argv) > 4 else 256
steps = int(sys.argv[5]) if len(sys.argv) > 5 else 500
mode = sys.argv[6] if len(sys.argv) > 6 else "velocity"
dt, rate, stress, width = 0.05, 1e-3, 4e-4, 1.4
os.makedirs(work, exist_ok=True)


def scene(engine):
    # Velocity mode: strain = steps * dt * rate gives `steps` steps; force mode: time. Sample every step.
    shear = (f"rate = {rate}" if mode == "velocity" else f"mode = \"force\"\nstress = {stress}")
    length = (f"strain = {steps * dt * rate!r}" if mode == "velocity" else f"time = {steps * dt!r}")
    return (f"[packing]\nN0 = {n0}\n[shear]\n{shear}\n[run]\n{length}\n"
            f"dt = {dt}\nsample_every = 1\nbin_width = {width}\nprogress = false\nengine = \"{engine}\"\n")


prep = os.path.join(work, "prep.toml")
open(prep, "w").write(scene("cells"))
start = os.path.join(work, "start.data")
subprocess.run([granshear, "prepare", prep, "-o", start], check=True, stdout=subprocess.DEVNULL)
header = open(start).readline().split()
Lx = float(header[header.index("Lx") + 1])
Ly = float(header[header.index("Ly") + 1])
u = rate * Ly

ntop = sum(1 for ln in open(start) if len(ln.split()) == 10 and ln.split()[1] in ("5", "6"))
if mode == "velocity":
    top = [f"velocity top set {u!r} 0 0 units box", "fix 2 top setforce 0 0 0"]
else:  # F0 = Sigma L_x, given per atom; NULL leaves x alone in setforce (SPEC §7)
    top = ["velocity top set 0 0 0 units box", f"fix 2 top aveforce {stress * Lx / ntop!r} NULL NULL",
           "fix 5 top setforce NULL 0.0 0.0"]
inp = os.path.join(work, "in.shear")
open(inp, "w").write(lammps_header(start) + "\n".join([
    "group bulk type 1 2", "group bottom type 3 4", "group top type 5 6"] + top + [
    "velocity bottom set 0 0 0 units box",
    "fix 1 all nve", "fix 3 bottom setforce 0 0 0", "fix 4 all enforce2d",
    f"timestep {dt}", "compute sa bulk stress/atom NULL pair", "compute sxy bulk reduce sum c_sa[4]",
    "variable tx equal xcm(top,x)", "variable tv equal vcm(top,x)",
    "thermo 1", "thermo_style custom step f_2[1] f_3[1] c_sxy v_tx v_tv",
    "thermo_modify norm no format float %.17g",
    "dump d bulk custom 1 bulk.dump id y vx vy", "dump_modify d format float %.17g sort id",
    f"run {steps}"]) + "\n")
log = subprocess.run([lmp, "-in", inp, "-log", "none"], check=True, capture_output=True, text=True,
                     cwd=work).stdout.splitlines()
thermo = {}
on = False
for ln in log:
    w = ln.split()
    if w[:1] == ["Step"]:
        on = True
        continue
    if on and len(w) == 6 and w[0].isdigit():
        thermo[int(w[0])] = [float(x) for x in w[1:]]
    elif on and w[:1] == ["Loop"]:
        break

# Profile-subtracted kinetic part per step from the dump.
nbins = max(1, math.ceil(Ly / width))
kxy = {}
with open(os.path.join(work, "bulk.dump")) as f:
    lines = f.read().split("\n")
k = 0
while k < len(lines):
    if lines[k] == "ITEM: TIMESTEP":
        step = int(lines[k + 1])
        n = int(lines[k + 3])
        first = k + 9
        rows = [lines[first + i].split() for i in range(n)]
        sums = [[0.0, 0.0, 0] for _ in range(nbins)]
        binned = []
        for r in rows:
            y, vx, vy = float(r[1]), float(r[2]), float(r[3])
            b = min(max(int(math.floor(y / width)), 0), nbins - 1)
            sums[b][0] += vx
            sums[b][1] += vy
            sums[b][2] += 1
            binned.append((b, vx, vy))
        kxy[step] = sum((vx - sums[b][0] / sums[b][2]) * (vy - sums[b][1] / sums[b][2])
                        for b, vx, vy in binned)
        k = first + n
    else:
        k += 1

V = Lx * Ly
failures = 0
print(f"{'engine':10} {'quantity':18} {'max rel diff':>12} {'tolerance':>10}  first step > 1e-8   result")
for engine in ("cells", "reference"):
    path = os.path.join(work, f"scene_{engine}.toml")
    open(path, "w").write(scene(engine))
    d = os.path.join(work, engine)
    subprocess.run([granshear, "run", path, "--from", start, "-o", d], check=True, stdout=subprocess.DEVNULL)
    ours = {int(r["step"]): r for r in csv.DictReader(open(os.path.join(d, "timeseries.csv")))}
    common = [s for s in sorted(ours) if s in thermo and s in kxy and s <= steps]
    series = {
        "bulk Sigma": ([float(ours[s]["sigma"]) for s in common],
                       [(thermo[s][2] - kxy[s]) / V for s in common]),
        "top wall stress": ([float(ours[s]["top_wall_stress"]) for s in common],
                            [-thermo[s][0] / Lx for s in common]),
        "bottom wall stress": ([float(ours[s]["bottom_wall_stress"]) for s in common],
                               [thermo[s][1] / Lx for s in common]),
    }
    if mode == "force":
        series["top x"] = ([float(ours[s]["top_x"]) for s in common], [thermo[s][3] for s in common])
        series["top velocity"] = ([float(ours[s]["top_vx"]) for s in common], [thermo[s][4] for s in common])
    for q, (a, b) in series.items():
        scale = max(max(abs(x) for x in b), 1e-300)
        rel = [abs(x - y) / scale for x, y in zip(a, b)]
        first = next((common[i] for i, r in enumerate(rel) if r > 1e-8), None)
        ok = max(rel) <= 1e-8 and len(common) >= steps
        failures += not ok
        print(f"{engine:10} {q:18} {max(rel):12.2e} {1e-8:10.0e}  {str(first):>16}   {'pass' if ok else 'FAIL'}")
print(f"{(6 if mode == 'velocity' else 10) - failures} passed, {failures} failed")
sys.exit(1 if failures else 0)
