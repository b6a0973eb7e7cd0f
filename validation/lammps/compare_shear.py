#!/usr/bin/python3
"""LAMMPS as oracle, cases 3 and 4 of issue 5: shear of a walled packing at constant velocity
(mode velocity) or under constant force (mode force: the top starts at rest, LAMMPS's
fix aveforce F0/N_top per atom plus setforce NULL 0 0). Every step: bulk Sigma (SPEC §4) and both
wall stresses, and in force mode the top's position and velocity, from LAMMPS and from granshear
(both engines) must agree to 1e-8 of their scale for the first `steps` steps.

LAMMPS's set-up is lammps_common.shear_script; the bulk stress is its pair stress sum plus SPEC
§4's profile-subtracted kinetic part, computed here from dumped velocities with granshear's stress
bins (width 1.4)."""
import csv
import os
import subprocess

from lammps_common import (
    arguments,
    box_of,
    finish,
    guarded,
    kinetic_xy,
    read_dump,
    run_thermo,
    shear_script,
)

a = arguments(
    __doc__,
    [
        ("n0", int, 256, "N0 of the packing"),
        ("steps", int, 500, "steps compared"),
        ("mode", ["velocity", "force"], "velocity", "shear mode"),
    ],
)
granshear, lmp, work = a.granshear, a.lmp, a.work
n0, steps, mode = a.n0, a.steps, a.mode
dt, rate, stress, width = 0.05, 1e-3, 4e-4, 1.4


def main():
    os.makedirs(work, exist_ok=True)

    def scene(engine):
        # Velocity mode: strain = steps * dt * rate gives `steps` steps; force mode: time. Sample every step.
        shear = f"rate = {rate}" if mode == "velocity" else f'mode = "force"\nstress = {stress}'
        length = (
            f"strain = {steps * dt * rate!r}" if mode == "velocity" else f"time = {steps * dt!r}"
        )
        return (
            f"[packing]\nN0 = {n0}\n[shear]\n{shear}\n[run]\n{length}\n"
            f'dt = {dt}\nsample_every = 1\nbin_width = {width}\nprogress = false\nengine = "{engine}"\n'
        )

    prep = os.path.join(work, "prep.toml")
    open(prep, "w").write(scene("cells"))
    start = os.path.join(work, "start.data")
    subprocess.run([granshear, "prepare", prep, "-o", start], check=True, stdout=subprocess.DEVNULL)
    Lx, Ly = box_of(start)
    script = shear_script(
        start, mode, dt, steps, rate, stress, 1, [("bulk", 1, "bulk.dump", ["y", "vx", "vy"])]
    )
    thermo, _ = run_thermo(lmp, script, work, "in.shear")
    kxy = kinetic_xy(read_dump(os.path.join(work, "bulk.dump"), ["y", "vx", "vy"]), Ly, width)

    V = Lx * Ly
    rows = []
    for engine in ("cells", "reference"):
        path = os.path.join(work, f"scene_{engine}.toml")
        open(path, "w").write(scene(engine))
        d = os.path.join(work, engine)
        subprocess.run(
            [granshear, "run", path, "--overwrite", "--from", start, "-o", d],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        ours = {int(r["step"]): r for r in csv.DictReader(open(os.path.join(d, "timeseries.csv")))}
        common = [s for s in sorted(ours) if s in thermo and s in kxy and s <= steps]
        series = {
            "bulk Sigma": (
                [float(ours[s]["sigma"]) for s in common],
                [(thermo[s][2] - kxy[s]) / V for s in common],
            ),
            "top wall stress": (
                [float(ours[s]["top_wall_stress"]) for s in common],
                [-thermo[s][0] / Lx for s in common],
            ),
            "bottom wall stress": (
                [float(ours[s]["bottom_wall_stress"]) for s in common],
                [thermo[s][1] / Lx for s in common],
            ),
        }
        if mode == "force":
            series["top x"] = (
                [float(ours[s]["top_x"]) for s in common],
                [thermo[s][3] for s in common],
            )
            series["top velocity"] = (
                [float(ours[s]["top_vx"]) for s in common],
                [thermo[s][4] for s in common],
            )
        for q, (a, b) in series.items():
            scale = max(max(abs(x) for x in b), 1e-300)
            rel = [abs(x - y) / scale for x, y in zip(a, b)]
            rows.append(
                (
                    engine,
                    f"{q}, {len(common)} steps",
                    max(rel),
                    1e-8,
                    max(rel) <= 1e-8 and len(common) >= steps,
                )
            )
    finish("3 velocity shear" if mode == "velocity" else "4 force shear", rows)


guarded("3 velocity shear" if mode == "velocity" else "4 force shear", main)
