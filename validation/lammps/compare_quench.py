#!/usr/bin/python3
"""LAMMPS as oracle, case 5 of issue 5: the quench. pair granular tallies no energy, so LAMMPS
sees the harmonic potential V = (1/2)(1 - r/sigma)^2 through pair_style table (linear, N points,
interpolated in r^2). First the table's own interpolation error is measured on single pairs; then
LAMMPS evaluates energy and max force at granshear's CG minimum, which must agree within that
error, and LAMMPS's max force there must be at the table's error level. Then LAMMPS's own CG
(min_style cg with the force-only line search: the energy line search stalls on the table's
noise at max force ~1e-5; max-norm force tolerance 1e-12 as ours) quenches the same random
placements (granshear's minimizer = "none"), one per seed."""
import json
import math
import os
import subprocess

from lammps_common import (
    DUMP_STATE,
    LammpsError,
    arguments,
    finish,
    guarded,
    mean_se,
    read_data,
    read_dump,
    run_lmp,
    tail_of,
    write_state,
)

a = arguments(
    __doc__,
    [
        ("n0", int, 256, "N0 of the packings"),
        ("npts", int, 20000, "points of the table"),
        ("seeds", int, 8, "seeds of LAMMPS's own CG"),
    ],
)
granshear, lmp, work = a.granshear, a.lmp, a.work
n0, npts, seeds = a.n0, a.npts, a.seeds


def main():
    os.makedirs(work, exist_ok=True)

    def table_file(path, sigmas):
        """One table per contact distance: r from sigma/npts to sigma, V and F = -dV/dr exact."""
        with open(path, "w") as f:
            for sig in sigmas:
                f.write(f"\nS{sig:.6f}\nN {npts}\n\n")
                for k in range(1, npts + 1):
                    r = sig * k / npts
                    f.write(
                        f"{k} {r:.17g} {0.5 * (1 - r / sig) ** 2:.17g} {(1 - r / sig) / sig:.17g}\n"
                    )

    def lammps(data, body):
        _, atoms, _ = read_data(data)
        diam = {int(w[1]): float(w[2]) for w in atoms.values()}
        types = sorted(diam)
        sig = {(i, j): 0.5 * (diam[i] + diam[j]) for i in types for j in types if j >= i}
        tab = os.path.join(work, "harmonic.table")
        table_file(tab, sorted(set(sig.values())))
        s = [
            "units lj",
            "dimension 2",
            "atom_style sphere",
            f"read_data {data}",
            f"pair_style table linear {npts}",
        ]
        s += [f"pair_coeff {i} {j} {tab} S{v:.6f} {v!r}" for (i, j), v in sig.items()]
        s += ["neighbor 0.3 bin", "thermo_modify norm no format float %.17g"] + body
        inp = data + ".in"
        open(inp, "w").write("\n".join(s) + "\n")
        return run_lmp(lmp, ["-in", inp, "-log", "none"], work)

    def value(out, key):
        line = next((ln for ln in out.splitlines() if ln.startswith(key)), None)
        if line is None:
            raise LammpsError(f"LAMMPS printed no {key} line", tail_of(out))
        return float(line.split()[1])

    scene = os.path.join(work, "scene.toml")
    open(scene, "w").write(
        f'[packing]\nN0 = {n0}\nwalls = false\n[shear]\nmode = "none"\n[run]\ntime = 1\n'
    )
    data = os.path.join(work, "minimum.data")
    subprocess.run([granshear, "prepare", scene, "-o", data], check=True, stdout=subprocess.DEVNULL)
    subprocess.run([granshear, "forces", data, "-o", data + ".json"], check=True)
    ours = json.load(open(data + ".json"))
    n = len(ours["fx"])
    body = [
        "compute pe all pe",
        "variable ff atom fx*fx+fy*fy",
        "compute fm all reduce max v_ff",
        "thermo_style custom step c_pe c_fm",
        "run 0",
        'print "ENERGY $(c_pe:%.17g)"',
        'print "FMAX2 $(c_fm:%.17g)"',
    ]
    out = lammps(data, body)
    e_lmp, fmax_lmp = value(out, "ENERGY"), value(out, "FMAX2") ** 0.5
    e_ours = ours["potential_energy"]

    # The table's own error on single pairs: energy at overlaps 0.001–0.3 of sigma = 1.2, relative
    # to the exact energy there (largest at small overlaps, where V is small).
    single = os.path.join(work, "pair.data")
    worst = 0.0
    for overlap in (0.001, 0.01, 0.1, 0.3):
        r = 1.2 * (1 - overlap)
        open(single, "w").write(
            f"LAMMPS data file: granshear N0 2 Lx 10 Ly 10 h 0 phi 0 seed 0 walls 0\n\n2 atoms\n2 atom types\n\n"
            f"0 10 xlo xhi\n0 10 ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n"
            f"1 1 1 1.9098593171027440 5 5 0 0 0 0\n2 2 1.4 0.69599829340 {5 + r!r} 5 0 0 0 0\n"
        )
        o = lammps(single, body)
        exact = 0.5 * overlap**2
        worst = max(worst, abs(value(o, "ENERGY") - exact) / exact)

    tol_e = 10 * worst * abs(e_ours) + 1e-15
    print(f"table interpolation error on single pairs (N = {npts}): {worst:.2e} relative")
    print(
        f"energy at granshear's minimum: granshear {e_ours:.12e}, LAMMPS {e_lmp:.12e}, "
        f"diff {abs(e_lmp - e_ours):.2e} (allowed {tol_e:.2e})"
    )
    print(
        f"max force at granshear's minimum: LAMMPS {fmax_lmp:.2e} (table error scale "
        f"{worst * ours['max_pair_force']:.2e})"
    )
    scale_f = 10 * worst * max(ours["max_pair_force"], 1e-12) + 1e-12
    table = [
        ("table on single pairs", "relative energy error", worst, None, True),
        (
            "granshear's minimum",
            "relative energy diff",
            abs(e_lmp - e_ours) / abs(e_ours),
            tol_e / abs(e_ours),
            abs(e_lmp - e_ours) <= tol_e,
        ),
        ("granshear's minimum", "LAMMPS max force", fmax_lmp, scale_f, fmax_lmp <= scale_f),
    ]

    # LAMMPS's own CG from granshear's random placements (the starts of granshear's quenches), one
    # per seed: different CG paths reach different minima, so the energies per disk are compared as
    # ensembles (means within 3 combined standard errors), and each LAMMPS minimum must be a minimum
    # of the exact model (granshear's max force there at the table's error level).
    rows = []
    for seed in range(1, seeds + 1):
        common = (
            f'N0 = {n0}\nwalls = false\nseed = {seed}\n[shear]\nmode = "none"\n[run]\ntime = 1\n'
        )
        open(scene, "w").write('[packing]\nminimizer = "none"\n' + common)
        placed = os.path.join(work, f"placement{seed}.data")
        subprocess.run(
            [granshear, "prepare", scene, "-o", placed], check=True, stdout=subprocess.DEVNULL
        )
        open(scene, "w").write("[packing]\n" + common)
        quenched = os.path.join(work, f"quenched{seed}.data")
        subprocess.run(
            [granshear, "prepare", scene, "-o", quenched], check=True, stdout=subprocess.DEVNULL
        )
        subprocess.run([granshear, "forces", quenched, "-o", quenched + ".json"], check=True)
        e_gs = json.load(open(quenched + ".json"))["potential_energy"]
        out = lammps(
            placed,
            [
                "compute pe all pe",
                "thermo_style custom step c_pe",
                "thermo 100000",
                "min_style cg",
                "min_modify norm max line forcezero",
                "minimize 0.0 1e-12 1000000 10000000",
                'print "ENERGY $(c_pe:%.17g)"',
                f"write_dump all custom lammps_minimum.dump id {' '.join(DUMP_STATE)} "
                "modify format float %.17g sort id",
            ],
        )
        criterion = next(
            (ln.split("=", 1)[1].strip() for ln in out.splitlines() if "Stopping criterion" in ln),
            "?",
        )
        frame = read_dump(os.path.join(work, "lammps_minimum.dump"), DUMP_STATE)
        lmp_min = os.path.join(work, f"lammps_minimum{seed}.data")
        write_state(placed, next(iter(frame.values())), lmp_min)
        subprocess.run([granshear, "forces", lmp_min, "-o", lmp_min + ".json"], check=True)
        at = json.load(open(lmp_min + ".json"))
        f_exact = max(math.hypot(fx, fy) for fx, fy in zip(at["fx"], at["fy"]))
        rows.append((seed, e_gs / n, value(out, "ENERGY") / n, criterion, f_exact))
    print(
        "LAMMPS CG (min_style cg, line forcezero, max-norm ftol 1e-12) from granshear's random placements:"
    )
    print(
        f"{'seed':>4} {'granshear U/N':>14} {'LAMMPS U/N':>14}  {'LAMMPS stopped on':18} {'exact max force':>15}"
    )
    for seed, a, b, c, f in rows:
        print(f"{seed:4d} {a:14.6e} {b:14.6e}  {c:18} {f:15.2e}")

    (mg, sg), (ml, sl) = mean_se([r[1] for r in rows]), mean_se([r[2] for r in rows])
    print(
        f"mean energy per disk: granshear {mg:.4e} ± {sg:.1e}, LAMMPS {ml:.4e} ± {sl:.1e}, "
        f"difference {abs(mg - ml) / math.hypot(sg, sl):.2f} combined SE (allowed 3)"
    )
    table += [
        (
            f"LAMMPS CG, seed {r[0]}",
            "exact max force",
            r[4],
            scale_f,
            r[3] == "force tolerance" and r[4] <= scale_f,
        )
        for r in rows
    ]
    diff = abs(mg - ml) / math.hypot(sg, sl)
    table += [
        (f"{seeds} seeds", "granshear U/N", mg, None, True),
        (f"{seeds} seeds", "LAMMPS U/N", ml, None, True),
        (f"{seeds} seeds", "U/N diff / combined SE", diff, 3.0, diff <= 3.0),
    ]
    finish("5 quench", table)


guarded("5 quench", main)
