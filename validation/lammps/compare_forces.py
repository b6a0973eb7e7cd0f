#!/usr/bin/python3
"""LAMMPS as oracle, case 1 of issue 5: forces, pair virial and bulk stress of the same states
from LAMMPS (pair granular, hooke with velocity damping; SPEC §7) and from both granshear
engines. States: dilute random, quenched phi = 0.85, compressed phi = 1.1, and a walled packing
with boundary disks; all with random velocities so the damping term is exercised.

Tolerance: 1e-10 of the largest pair force for forces; 1e-10 of (largest pair force x largest
diameter) for the bulk virial, and that over the volume for the bulk stress.
Prints a table."""
import os
import random
import subprocess

from lammps_common import (
    arguments,
    box_of,
    compare_state,
    finish,
    guarded,
    read_data,
    with_velocities,
    write_state,
)

a = arguments(__doc__, [("n0", int, 256, "N0 of the packings")])
granshear, lmp, work = a.granshear, a.lmp, a.work
n0 = a.n0


def main():
    os.makedirs(work, exist_ok=True)

    def prepare(name, scene, seed):
        path = os.path.join(work, name + ".toml")
        open(path, "w").write(scene)
        data = os.path.join(work, name + "_quenched.data")
        subprocess.run(
            [granshear, "prepare", path, "-o", data], check=True, stdout=subprocess.DEVNULL
        )
        final = os.path.join(work, name + ".data")
        with_velocities(data, final, 1e-2, seed)
        return final

    states = {
        "dilute random": None,
        "quenched phi 0.85": prepare(
            "q085",
            f'[packing]\nN0 = {n0}\nwalls = false\n[shear]\nmode = "none"\n[run]\ntime = 1\n',
            1,
        ),
        "compressed phi 1.1": prepare(
            "c110",
            f'[packing]\nN0 = {n0}\nphi = 1.1\nwalls = false\n[shear]\nmode = "none"\n[run]\ntime = 1\n',
            2,
        ),
        "walled packing": prepare("walled", f"[packing]\nN0 = {n0}\n", 3),
    }
    # Dilute random: a prepared packing's disks moved to random places (overlaps without a quench).
    q = states["quenched phi 0.85"]
    _, atoms, vel = read_data(q)
    rng = random.Random(5)
    L, _ = box_of(q)
    frame = {
        i: [rng.uniform(0, L), rng.uniform(0, L), 0, 0, float(vel[i][1]), float(vel[i][2])]
        for i in atoms
    }
    dilute = os.path.join(work, "dilute.data")
    write_state(q, frame, dilute)
    states["dilute random"] = dilute

    finish(
        "1 forces",
        [
            (f"{name}, {engine}", quantity, diff, tol, diff <= tol)
            for name, data in states.items()
            for engine, quantity, diff, tol in compare_state(granshear, lmp, data)
        ],
    )


guarded("1 forces", main)
