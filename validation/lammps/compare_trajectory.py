#!/usr/bin/python3
"""LAMMPS as oracle, case 2 of issue 5: a quenched periodic packing at phi = 0.85 given random
velocities (r.m.s. 1e-3), damped (b = 0.0375), run 1000 steps of dt = 0.05 by LAMMPS (fix nve,
fix enforce2d) and by granshear (velocity Verlet, both engines). Final positions (nearest image)
and velocities must agree to 1e-9."""
import os
import subprocess

from lammps_common import (
    arguments,
    box_of,
    finish,
    guarded,
    lammps_header,
    read_data,
    read_dump,
    run_lmp,
    with_velocities,
)

a = arguments(__doc__, [("n0", int, 256, "N0 of the packing"), ("steps", int, 1000, "steps")])
granshear, lmp, work = a.granshear, a.lmp, a.work
n0, steps = a.n0, a.steps
dt = 0.05


def main():
    os.makedirs(work, exist_ok=True)

    def scene(engine):
        return (
            f'[packing]\nN0 = {n0}\nwalls = false\n[shear]\nmode = "none"\n'
            f"[run]\ntime = {steps * dt}\ndt = {dt}\nsample_every = {steps}\nprogress = false\n"
            f'engine = "{engine}"\n'
        )

    scene_path = os.path.join(work, "scene.toml")
    open(scene_path, "w").write(scene("cells"))
    quenched = os.path.join(work, "quenched.data")
    subprocess.run(
        [granshear, "prepare", scene_path, "-o", quenched], check=True, stdout=subprocess.DEVNULL
    )
    start = os.path.join(work, "start.data")
    with_velocities(quenched, start, 1e-3, 11)

    # LAMMPS
    inp = os.path.join(work, "in.trajectory")
    open(inp, "w").write(
        lammps_header(start)
        + "\n".join(
            [
                "fix 1 all nve",
                "fix 2 all enforce2d",
                f"timestep {dt}",
                "thermo 0",
                f"run {steps}",
                "write_dump all custom lammps_final.dump id x y vx vy modify format float %.17g sort id",
            ]
        )
        + "\n"
    )
    run_lmp(lmp, ["-in", inp, "-log", "none"], work)
    lmp_state = next(
        iter(read_dump(os.path.join(work, "lammps_final.dump"), ["x", "y", "vx", "vy"]).values())
    )
    L, _ = box_of(start)

    def nearest(d):
        return d - L * round(d / L)

    rows = []
    for engine in ("cells", "reference"):
        d = os.path.join(work, engine)
        path = os.path.join(work, f"scene_{engine}.toml")
        open(path, "w").write(scene(engine))
        subprocess.run(
            [granshear, "run", path, "--overwrite", "--from", start, "-o", d],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        _, atoms, vel = read_data(os.path.join(d, "final.data"))
        dx = max(
            max(
                abs(nearest(float(atoms[i][4]) - lmp_state[i][0])),
                abs(nearest(float(atoms[i][5]) - lmp_state[i][1])),
            )
            for i in lmp_state
        )
        dv = max(
            max(abs(float(vel[i][1]) - lmp_state[i][2]), abs(float(vel[i][2]) - lmp_state[i][3]))
            for i in lmp_state
        )
        rows += [
            (engine, f"positions, step {steps}", dx, 1e-9, dx <= 1e-9),
            (engine, f"velocities, step {steps}", dv, 1e-9, dv <= 1e-9),
        ]
    finish("2 damped trajectory", rows)


guarded("2 damped trajectory", main)
