#!/usr/bin/python3
"""LAMMPS as oracle, the long runs of cases 2-4 of issue 5: where do granshear's and LAMMPS's
trajectories part, and is it chaos or a bias?

Each case (2: damped periodic packing with random velocities; 3: constant-velocity shear; 4:
constant-force shear) runs `steps` steps in LAMMPS and in both granshear engines, every disk's
state dumped every `every` steps at full precision. Per frame: D(t) = max over disks of the
position difference (nearest image), granshear cells vs LAMMPS, and — the round-off twin —
cells vs reference, whose sums differ only in order. Reported: the first dumped step where
D > 1e-8, and over the growth range (1e-12 < D < 1e-4) the fits log D = a + lambda t
(exponential: chaos amplifying round-off) and log D = a + p log t (a power law: what a drift from
a systematic difference would give). Chaos passes when the exponential fits at least as well as
the power law and lambda agrees with the twin's (within a factor 2): LAMMPS's difference then
grows like round-off does. A case whose D never leaves round-off (the damped packing relaxes to
its minimum) passes by staying below 1e-8. Finally the forces and stress of LAMMPS's own last
state are evaluated by both engines (case 1's comparison, 1e-10 of the largest pair force)."""
import os
import subprocess

import numpy as np

from lammps_common import (
    DUMP_STATE,
    arguments,
    box_of,
    compare_state,
    finish,
    guarded,
    lammps_header,
    read_dump,
    run_thermo,
    shear_script,
    with_velocities,
    write_state,
)

a = arguments(
    __doc__,
    [
        ("n0", int, 256, "N0 of the packings"),
        ("steps", int, 20000, "steps"),
        ("every", int, 100, "steps between dumped frames"),
    ],
)
granshear, lmp, work = a.granshear, a.lmp, a.work
n0, steps, every = a.n0, a.steps, a.every
dt, rate, stress = 0.05, 1e-3, 4e-4


def main():
    os.makedirs(work, exist_ok=True)

    CASES = {
        "2 damped trajectory": (False, '[shear]\nmode = "none"\n'),
        "3 velocity shear": (True, f"[shear]\nrate = {rate}\n"),
        "4 force shear": (True, f'[shear]\nmode = "force"\nstress = {stress}\n'),
    }

    def scene(walls, shear, engine, dump=True):
        return (
            f"[packing]\nN0 = {n0}\nwalls = {'true' if walls else 'false'}\n{shear}"
            f"[run]\ntime = {steps * dt!r}\ndt = {dt}\nsample_every = {every}\n"
            f'dump_every = {every if dump else 0}\nprogress = false\nengine = "{engine}"\n'
        )

    def fit(t, d):
        """R^2 and slope of log d against t (exponential) and against log t (power law)."""
        out = []
        for x in (t, np.log(t)):
            y = np.log(d)
            slope, icpt = np.polyfit(x, y, 1)
            resid = y - (slope * x + icpt)
            out.append((1 - resid.var() / y.var() if y.var() > 0 else 1.0, slope))
        return out

    rows = []
    for case, (walls, shear) in CASES.items():
        cdir = os.path.join(work, case.split()[0])
        os.makedirs(cdir, exist_ok=True)
        prep = os.path.join(cdir, "prep.toml")
        open(prep, "w").write(scene(walls, shear, "cells"))
        start = os.path.join(cdir, "start.data")
        subprocess.run(
            [granshear, "prepare", prep, "-o", start], check=True, stdout=subprocess.DEVNULL
        )
        if not walls:  # case 2's random velocities on the quenched packing
            with_velocities(start, start, 1e-3, 11)
        lx, ly = box_of(start)
        dump = [("all", every, "lammps.dump", DUMP_STATE)]
        if walls:
            script = shear_script(
                start,
                "velocity" if "velocity" in case else "force",
                dt,
                steps,
                rate,
                stress,
                steps,
                dump,
            )
        else:
            script = (
                lammps_header(start)
                + "\n".join(
                    [
                        "fix 1 all nve",
                        "fix 2 all enforce2d",
                        f"timestep {dt}",
                        f"thermo {steps}",
                        f"dump d0 all custom {every} lammps.dump id {' '.join(DUMP_STATE)}",
                        "dump_modify d0 format float %.17g sort id",
                        f"run {steps}",
                    ]
                )
                + "\n"
            )
        run_thermo(lmp, script, cdir)
        theirs = read_dump(os.path.join(cdir, "lammps.dump"), DUMP_STATE)
        ours = {}
        for engine in ("cells", "reference"):
            path = os.path.join(cdir, f"{engine}.toml")
            open(path, "w").write(scene(walls, shear, engine))
            subprocess.run(
                [
                    granshear,
                    "run",
                    path,
                    "--overwrite",
                    "--from",
                    start,
                    "-o",
                    os.path.join(cdir, engine),
                ],
                check=True,
                stdout=subprocess.DEVNULL,
            )
            ours[engine] = read_dump(
                os.path.join(cdir, engine, "dump.lammpstrj"),
                ["type", "x", "y", "z", "vx", "vy", "radius", "ix", "iy"],
            )

        def distance(a, b):
            d = 0.0
            for i, ra in a.items():
                dx = ra[1] - b[i][0]
                dy = ra[2] - b[i][1]
                dx -= lx * round(dx / lx)
                if not walls:
                    dy -= ly * round(dy / ly)
                d = max(d, abs(dx), abs(dy))
            return d

        def twin(a, b):  # both granshear dumps
            return distance(a, {i: r[1:3] for i, r in b.items()})

        frames = sorted(
            s for s in ours["cells"] if s in theirs and s in ours["reference"] and s > 0
        )
        d_lmp = np.array([distance(ours["cells"][s], theirs[s]) for s in frames])
        d_twin = np.array([twin(ours["cells"][s], ours["reference"][s]) for s in frames])
        t = np.array(frames) * dt
        with open(os.path.join(cdir, "divergence.csv"), "w") as f:
            f.write("step,time,cells_vs_lammps,cells_vs_reference\n")
            for s, a, b in zip(frames, d_lmp, d_twin):
                f.write(f"{s},{s * dt:g},{a:.6e},{b:.6e}\n")
        first = next((s for s, d in zip(frames, d_lmp) if d > 1e-8), None)
        rows.append((case, "first step D > 1e-8", first, None, True))
        if first is None:
            rows.append(
                (case, f"max D over {steps} steps", float(d_lmp.max()), 1e-8, d_lmp.max() <= 1e-8)
            )
        else:
            growth = (d_lmp > 1e-12) & (d_lmp < 1e-4)
            grow_twin = (d_twin > 1e-12) & (d_twin < 1e-4)
            (r2_exp, lam), (r2_pow, p) = fit(t[growth], d_lmp[growth])
            (_, lam_twin), _ = fit(t[grow_twin], d_twin[grow_twin])
            rows += [
                (case, "lambda (1/tau), vs LAMMPS", lam, None, True),
                (case, "lambda (1/tau), vs twin", lam_twin, None, True),
                (
                    case,
                    "lambda ratio LAMMPS/twin",
                    lam / lam_twin,
                    2.0,
                    0.5 <= lam / lam_twin <= 2.0,
                ),
                (case, "R^2 exponential fit", r2_exp, None, True),
                (case, "R^2 power-law fit", r2_pow, None, True),
                (case, "exponential >= power law", r2_exp - r2_pow, 0.0, r2_exp >= r2_pow),
            ]
        # granshear's forces and stress on LAMMPS's own last state.
        last = os.path.join(cdir, "lammps_last.data")
        write_state(start, theirs[max(theirs)], last)
        for engine, quantity, diff, tol in compare_state(granshear, lmp, last):
            rows.append((case, f"LAMMPS state, {engine} {quantity}", diff, tol, diff <= tol))
    finish("2-4 divergence", rows)


guarded("2-4 divergence", main)
