#!/usr/bin/python3
"""LAMMPS as oracle, case 6 of issue 5: statistics. Constant-velocity shear (u/L_y = 1e-2) of
walled N0 ~ 256 packings to strain 20, one packing per realization (seeds 1..R) sheared by both
codes; Sigma sampled every 100 steps and averaged over strain 5-20 (transient 5) on the same
sample steps. Chaos makes the two codes' runs independent realizations of the same flow, so the
ensemble means must agree within two combined standard errors."""
import csv
import math
import os
import subprocess
from concurrent.futures import ThreadPoolExecutor

from lammps_common import (
    arguments,
    box_of,
    finish,
    guarded,
    kinetic_xy,
    mean_se,
    read_dump,
    run_thermo,
    shear_script,
)

a = arguments(
    __doc__, [("n0", int, 256, "N0 of the packings"), ("realizations", int, 8, "realizations")]
)
granshear, lmp, work = a.granshear, a.lmp, a.work
n0, realizations = a.n0, a.realizations
dt, rate, strain, transient, every, width = 0.05, 1e-2, 20.0, 5.0, 100, 1.4
steps = round(strain / rate / dt)
first = round(transient / rate / dt)


def main():
    os.makedirs(work, exist_ok=True)

    def scene(seed):
        return (
            f"[packing]\nN0 = {n0}\nseed = {seed}\n[shear]\nrate = {rate}\n[run]\nstrain = {strain}\n"
            f"average_from = {transient}\ndt = {dt}\nsample_every = {every}\nbin_width = {width}\n"
            f"progress = false\n"
        )

    def realization(seed):
        d = os.path.join(work, f"r{seed}")
        os.makedirs(d, exist_ok=True)
        path = os.path.join(d, "scene.toml")
        open(path, "w").write(scene(seed))
        start = os.path.join(d, "start.data")
        subprocess.run(
            [granshear, "prepare", path, "-o", start], check=True, stdout=subprocess.DEVNULL
        )
        subprocess.run(
            [
                granshear,
                "run",
                path,
                "--overwrite",
                "--from",
                start,
                "-o",
                os.path.join(d, "granshear"),
            ],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        ours = {
            int(r["step"]): float(r["sigma"])
            for r in csv.DictReader(open(os.path.join(d, "granshear", "timeseries.csv")))
        }
        lx, ly = box_of(start)
        script = shear_script(
            start,
            "velocity",
            dt,
            steps,
            rate,
            0.0,
            every,
            [("bulk", every, "bulk.dump", ["y", "vx", "vy"])],
        )
        thermo, _ = run_thermo(lmp, script, d)
        kxy = kinetic_xy(read_dump(os.path.join(d, "bulk.dump"), ["y", "vx", "vy"]), ly, width)
        window = [s for s in range(first + every, steps + 1, every)]
        missing = [s for s in window if s not in ours or s not in thermo or s not in kxy]
        if missing:
            raise RuntimeError(f"realization {seed}: no sample at steps {missing[:5]}")
        g = sum(ours[s] for s in window) / len(window)
        lam = sum((thermo[s][2] - kxy[s]) / (lx * ly) for s in window) / len(window)
        return seed, g, lam

    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        results = list(pool.map(realization, range(1, realizations + 1)))

    (mg, sg), (ml, sl) = mean_se([r[1] for r in results]), mean_se([r[2] for r in results])
    print(f"{'seed':>4} {'granshear Sigma':>16} {'LAMMPS Sigma':>14}")
    for seed, g, lam in results:
        print(f"{seed:4d} {g:16.6e} {lam:14.6e}")
    diff = abs(mg - ml) / math.hypot(sg, sl)
    what = f"{realizations} realizations"
    finish(
        "6 statistics",
        [
            (what, "granshear mean Sigma", mg, None, True),
            (what, "granshear SE", sg, None, True),
            (what, "LAMMPS mean Sigma", ml, None, True),
            (what, "LAMMPS SE", sl, None, True),
            (what, "|difference| / combined SE", diff, 2.0, diff <= 2.0),
        ],
    )


guarded("6 statistics", main)
