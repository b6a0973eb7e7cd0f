"""The LAMMPS oracle's cases (issue 5), each a function returning its result rows (what,
quantity, value, tolerance, ok) for compare.finish; validation/lammps/compare_*.py and
divergence.py are their commands.

Every case prepares its packings with granshear from scenes built as dicts, runs LAMMPS on
inputs.py's inputs with granshear's own step counts (granshear.scenes.plan) and interaction
(granshear.scenes.full_scene), and runs granshear on the same start. `program` is the granshear
command, `lmp` the LAMMPS command, `work` a scratch directory (created).
"""

import csv
import json
import math
import os
import random
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..facts import columns
from ..files import atomic_write
from ..scenes import full_scene, plan
from .compare import (
    compare_state,
    ensembles,
    growth_fits,
    kinetic_xy,
    max_distance,
    positions,
    printed,
    within,
)
from .data import (
    DUMP_STATE,
    box_of,
    read_data,
    read_dump,
    two_disks,
    with_velocities,
    write_state,
)
from .inputs import (
    SHEAR_COLUMNS,
    harmonic_input,
    harmonic_table,
    periodic_nve,
    table_sigmas,
    walled_shear,
)
from .runner import granshear, prepare, run_input, run_scene, run_thermo

# τ: every case's time step, written into each granshear scene and LAMMPS input (today's default
# dt, but fixed here: a change of granshear's defaults must not change what the oracle checks).
DT = 0.05
RATE, STRESS, WIDTH = 1e-3, 4e-4, 1.4  # 1/τ, ε/σ², σ: the shear cases' drive and stress bins


def periodic(n0, **packing):
    """A periodic packing's scene without shear (all `granshear prepare` needs)."""
    return {
        "packing": {"N0": n0, "walls": False, **packing},
        "shear": {"mode": "none"},
        "run": {"time": 1},
    }


# validation/lammps/mass_ulps.py: the size ratios and masses whose LAMMPS masses it measures (the
# default scene's 1.4 and 1.0 among them), each on a periodic random placement of MASS_N0 disks.
MASS_RATIOS = sorted({1.0 + 0.05 * k for k in range(21)} | {1.4, 3.0, 7.5})
MASS_MASSES = [0.5, 0.7, 1.0, 2.5, 3.3]
MASS_N0 = 64


def mass_scene(ratio, mass):
    """mass_ulps' scene of one size ratio and mass: periodic (masses do not depend on walls, and a
    walled N0 = 64 at phi 0.85 has too few boundary disks from size ratio 3 on), placed at random
    (`minimizer = "none"`)."""
    return dict(
        periodic(MASS_N0, minimizer="none"), interaction={"size_ratio": ratio, "mass": mass}
    )


def interaction(scene):
    """(damping b, epsilon ε) of a scene, defaults filled in by granshear."""
    inter = full_scene(scene)["interaction"]
    return inter["damping"], inter["epsilon"]


def _mkdir(work):
    os.makedirs(work, exist_ok=True)
    return work


# ------------------------------------------------------------------------------ case 1: forces


def forces(program, lmp, work, n0):
    """Case 1: forces, bulk virial and bulk Σ of four states (dilute random, quenched φ = 0.85,
    compressed φ = 1.1, walled), with random velocities, from both engines against LAMMPS."""
    _mkdir(work)

    def state(name, scene, seed):
        """The scene's packing given random velocities (r.m.s. 1e-2, seed `seed`)."""
        quenched = os.path.join(work, name + "_quenched.data")
        prepare(program, scene, os.path.join(work, name + ".toml"), quenched)
        final = os.path.join(work, name + ".data")
        with_velocities(quenched, final, 1e-2, seed)
        return final

    q = state("q085", periodic(n0), 1)
    states = {
        "dilute random": os.path.join(work, "dilute.data"),
        "quenched phi 0.85": q,
        "compressed phi 1.1": state("c110", periodic(n0, phi=1.1), 2),
        "walled packing": state("walled", {"packing": {"N0": n0}}, 3),
    }
    # Dilute random: the quenched packing's disks moved to random places (overlaps, no quench).
    _, atoms, vel = read_data(q)
    rng = random.Random(5)
    L, _ = box_of(q)
    frame = {
        i: [rng.uniform(0, L), rng.uniform(0, L), 0, 0, float(vel[i][1]), float(vel[i][2])]
        for i in atoms
    }
    write_state(q, frame, states["dilute random"])
    return [
        (f"{name}, {engine}", quantity, diff, tol, diff <= tol)
        for name, data in states.items()
        for engine, quantity, diff, tol in compare_state(program, lmp, data)
    ]


# -------------------------------------------------------------------------- case 2: trajectory


def _periodic_run(n0, steps, engine, every=None, dump_every=0):
    """A periodic packing run `steps` steps of DT without shear, sampled every `every`."""
    run = dict(time=steps * DT, dt=DT, sample_every=every or steps, progress=False, engine=engine)
    if dump_every:
        run["dump_every"] = dump_every
    return {"packing": {"N0": n0, "walls": False}, "shear": {"mode": "none"}, "run": run}


def trajectory(program, lmp, work, n0, steps):
    """Case 2: a quenched periodic packing given random velocities (r.m.s. 1e-3), damped, run
    `steps` steps by LAMMPS (fix nve) and both engines: final positions (nearest image) and
    velocities within 1e-9."""
    _mkdir(work)
    sc = _periodic_run(n0, steps, "cells")
    quenched = os.path.join(work, "quenched.data")
    prepare(program, sc, os.path.join(work, "scene.toml"), quenched)
    start = os.path.join(work, "start.data")
    with_velocities(quenched, start, 1e-3, 11)
    n, (b, eps) = plan(sc, start)["steps"], interaction(sc)
    final = ("lammps_final.dump", ["x", "y", "vx", "vy"])
    script = periodic_nve(start, dt=DT, steps=n, damping=b, epsilon=eps, thermo=0, final_dump=final)
    run_input(lmp, script, work, "in.trajectory")
    theirs = next(iter(read_dump(os.path.join(work, final[0]), final[1]).values()))
    lx, ly = box_of(start)
    rows = []
    for engine in ("cells", "reference"):
        d = os.path.join(work, engine)
        run_scene(program, _periodic_run(n0, steps, engine), f"{d}.toml", start, d)
        _, atoms, vel = read_data(os.path.join(d, "final.data"))
        ours = {i: (float(w[4]), float(w[5])) for i, w in atoms.items()}
        dx = max_distance(ours, theirs, lx, ly)
        dv = max(
            max(abs(float(vel[i][1]) - theirs[i][2]), abs(float(vel[i][2]) - theirs[i][3]))
            for i in theirs
        )
        rows += [
            (engine, f"positions, step {n}", dx, 1e-9, dx <= 1e-9),
            (engine, f"velocities, step {n}", dv, 1e-9, dv <= 1e-9),
        ]
    return rows


# ------------------------------------------------------------------------ cases 3, 4: shear


def _shear_scene(n0, steps, mode, engine):
    """Velocity mode: strain = steps DT RATE gives `steps` steps; force mode: time. A sample
    every step."""
    if mode == "velocity":
        shear, length = {"rate": RATE}, {"strain": steps * DT * RATE}
    else:
        shear, length = {"mode": "force", "stress": STRESS}, {"time": steps * DT}
    run = dict(length, dt=DT, sample_every=1, bin_width=WIDTH, progress=False, engine=engine)
    return {"packing": {"N0": n0}, "shear": shear, "run": run}


def shear(program, lmp, work, n0, steps, mode):
    """Cases 3 (mode velocity) and 4 (force): every step's bulk Σ (LAMMPS's pair stress sum plus
    MODEL.md §4's kinetic part from its dumped velocities, granshear's bins), both wall stresses
    and in force mode the top's x and v_x, both engines against LAMMPS within 1e-8 of their
    scale for the first `steps` steps."""
    _mkdir(work)
    sc = _shear_scene(n0, steps, mode, "cells")
    start = os.path.join(work, "start.data")
    prepare(program, sc, os.path.join(work, "prep.toml"), start)
    lx, ly = box_of(start)
    b, eps = interaction(sc)
    script = walled_shear(
        start,
        mode=mode,
        dt=DT,
        steps=plan(sc, start)["steps"],
        rate=RATE,
        stress=STRESS,
        damping=b,
        epsilon=eps,
        dumps=[("bulk", 1, "bulk.dump", ["y", "vx", "vy"])],
    )
    thermo, _ = run_thermo(lmp, script, work, "in.shear")
    col = {c: k for k, c in enumerate(SHEAR_COLUMNS)}
    mass = full_scene(sc)["interaction"]["mass"]
    kxy = kinetic_xy(read_dump(os.path.join(work, "bulk.dump"), ["y", "vx", "vy"]), ly, WIDTH, mass)
    theirs = {  # quantity: (granshear's column, LAMMPS's value at a step)
        "bulk Sigma": ("sigma", lambda s: (thermo[s][col["bulk_stress_xy"]] - kxy[s]) / (lx * ly)),
        "top wall stress": ("top_wall_stress", lambda s: -thermo[s][col["top_force_x"]] / lx),
        "bottom wall stress": (
            "bottom_wall_stress",
            lambda s: thermo[s][col["bottom_force_x"]] / lx,
        ),
    }
    if mode == "force":
        theirs["top x"] = ("top_x", lambda s: thermo[s][col["top_x"]])
        theirs["top velocity"] = ("top_vx", lambda s: thermo[s][col["top_vx"]])
    rows = []
    for engine in ("cells", "reference"):
        d = os.path.join(work, engine)
        run_scene(program, _shear_scene(n0, steps, mode, engine), f"{d}.toml", start, d)
        with open(os.path.join(d, "timeseries.csv")) as f:
            ours = {int(r["step"]): r for r in csv.DictReader(f)}
        common = [s for s in sorted(ours) if s in thermo and s in kxy and s <= steps]
        for q, (column, value) in theirs.items():
            x = [float(ours[s][column]) for s in common]
            y = [value(s) for s in common]
            scale = max(max((abs(v) for v in y), default=0.0), 1e-300)
            rel = max((abs(u - v) / scale for u, v in zip(x, y)), default=math.inf)
            ok = rel <= 1e-8 and len(common) >= steps
            rows.append((engine, f"{q}, {len(common)} steps", rel, 1e-8, ok))
    return rows


# ----------------------------------------------------------------------------- case 5: quench

ENERGY_AND_FORCE = [
    "compute pe all pe",
    "variable ff atom fx*fx+fy*fy",
    "compute fm all reduce max v_ff",
    "thermo_style custom step c_pe c_fm",
    "run 0",
    'print "ENERGY $(c_pe:%.17g)"',
    'print "FMAX2 $(c_fm:%.17g)"',
]
CG = [
    "compute pe all pe",
    "thermo_style custom step c_pe",
    "thermo 100000",
    "min_style cg",
    "min_modify norm max line forcezero",
    "minimize 0.0 1e-12 1000000 10000000",
    'print "ENERGY $(c_pe:%.17g)"',
    f"write_dump all custom lammps_minimum.dump id {' '.join(DUMP_STATE)} "
    "modify format float %.17g sort id",
]


def _evaluated(program, data):
    """granshear forces' JSON of a data file."""
    granshear(program, "forces", data, "-o", data + ".json")
    with open(data + ".json") as f:
        return json.load(f)


def quench(program, lmp, work, n0, npts, seeds):
    """Case 5: the harmonic energy as pair_style table (`npts` points): its interpolation error
    on single pairs; LAMMPS's energy and max force at granshear's CG minimum within that error;
    LAMMPS's own CG from granshear's random placements (`seeds` of them), each a minimum of the
    exact model, the mean energies per disk within 3 combined standard errors. Prints what it
    measures."""
    _mkdir(work)
    eps = interaction(periodic(n0))[1]

    def lammps(data, body):
        tab = os.path.join(work, "harmonic.table")
        atomic_write(tab, harmonic_table(sorted(set(table_sigmas(data).values())), npts, eps))
        return run_input(
            lmp, harmonic_input(data, tab, npts, body), work, os.path.basename(data) + ".in"
        )

    scene = os.path.join(work, "scene.toml")
    data = prepare(program, periodic(n0), scene, os.path.join(work, "minimum.data"))
    ours = _evaluated(program, data)
    n = len(ours["fx"])
    out = lammps(data, ENERGY_AND_FORCE)
    e_lmp, fmax_lmp = printed(out, "ENERGY"), printed(out, "FMAX2") ** 0.5
    e_ours = ours["potential_energy"]

    # The table's own error on single pairs: energy at overlaps 0.001–0.3 of σ_12, relative to the
    # exact energy there (largest at small overlaps, where V is small).
    single = os.path.join(work, "pair.data")
    worst = 0.0
    for overlap in (0.001, 0.01, 0.1, 0.3):
        two_disks(data, overlap, single)
        exact = 0.5 * eps * overlap**2
        worst = max(worst, abs(printed(lammps(single, ENERGY_AND_FORCE), "ENERGY") - exact) / exact)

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
    # ensembles, and each LAMMPS minimum must be a minimum of the exact model (granshear's max
    # force there at the table's error level).
    rows = []
    for seed in range(1, seeds + 1):
        placed = os.path.join(work, f"placement{seed}.data")
        prepare(program, periodic(n0, seed=seed, minimizer="none"), scene, placed)
        quenched = os.path.join(work, f"quenched{seed}.data")
        e_gs = _evaluated(program, prepare(program, periodic(n0, seed=seed), scene, quenched))
        out = lammps(placed, CG)
        criterion = next(
            (ln.split("=", 1)[1].strip() for ln in out.splitlines() if "Stopping criterion" in ln),
            "?",
        )
        frame = read_dump(os.path.join(work, "lammps_minimum.dump"), DUMP_STATE)
        lmp_min = os.path.join(work, f"lammps_minimum{seed}.data")
        write_state(placed, next(iter(frame.values())), lmp_min)
        at = _evaluated(program, lmp_min)
        f_exact = max(math.hypot(fx, fy) for fx, fy in zip(at["fx"], at["fy"]))
        u_gs, u_lmp = e_gs["potential_energy"] / n, printed(out, "ENERGY") / n
        rows.append((seed, u_gs, u_lmp, criterion, f_exact))
    print(
        "LAMMPS CG (min_style cg, line forcezero, max-norm ftol 1e-12) from granshear's random "
        "placements:"
    )
    print(
        f"{'seed':>4} {'granshear U/N':>14} {'LAMMPS U/N':>14}  {'LAMMPS stopped on':18} "
        f"{'exact max force':>15}"
    )
    for seed, g, lam, c, f in rows:
        print(f"{seed:4d} {g:14.6e} {lam:14.6e}  {c:18} {f:15.2e}")
    mg, sg, ml, sl, diff = ensembles([r[1] for r in rows], [r[2] for r in rows])
    if diff is not None:
        print(
            f"mean energy per disk: granshear {mg:.4e} ± {sg:.1e}, LAMMPS {ml:.4e} ± {sl:.1e}, "
            f"difference {diff:.2f} combined SE (allowed 3)"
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
    return table + [
        (f"{seeds} seeds", "granshear U/N", mg, None, True),
        (f"{seeds} seeds", "LAMMPS U/N", ml, None, True),
        within(f"{seeds} seeds", "U/N diff / combined SE", diff, 3.0),
    ]


# ------------------------------------------------------------------------- case 6: statistics

STATS_RATE, STATS_STRAIN, TRANSIENT, STATS_EVERY = 1e-2, 20.0, 5.0, 100


def _stats_scene(n0, seed, strain=STATS_STRAIN):
    run = dict(strain=strain, dt=DT, sample_every=STATS_EVERY, bin_width=WIDTH, progress=False)
    if strain > TRANSIENT:
        run["average_from"] = TRANSIENT
    return {"packing": {"N0": n0, "seed": seed}, "shear": {"rate": STATS_RATE}, "run": run}


def realization(program, lmp, work, n0, seed):
    """(seed, granshear's mean Σ, LAMMPS's mean Σ) of one realization of case 6, averaged over
    the samples after the transient, the same sample steps in both codes."""
    d = _mkdir(os.path.join(work, f"r{seed}"))
    sc = _stats_scene(n0, seed)
    toml = os.path.join(d, "scene.toml")
    start = prepare(program, sc, toml, os.path.join(d, "start.data"))
    run_scene(program, sc, toml, start, os.path.join(d, "granshear"))
    with open(os.path.join(d, "granshear", "timeseries.csv")) as f:
        ours = {int(r["step"]): float(r["sigma"]) for r in csv.DictReader(f)}
    lx, ly = box_of(start)
    # The run's and the transient's step counts are granshear's own.
    steps = plan(sc, start)["steps"]
    first = plan(_stats_scene(n0, seed, TRANSIENT), start)["steps"]
    b, eps = interaction(sc)
    script = walled_shear(
        start,
        mode="velocity",
        dt=DT,
        steps=steps,
        rate=STATS_RATE,
        stress=0.0,
        damping=b,
        epsilon=eps,
        every=STATS_EVERY,
        dumps=[("bulk", STATS_EVERY, "bulk.dump", ["y", "vx", "vy"])],
    )
    thermo, _ = run_thermo(lmp, script, d)
    mass = full_scene(sc)["interaction"]["mass"]
    kxy = kinetic_xy(read_dump(os.path.join(d, "bulk.dump"), ["y", "vx", "vy"]), ly, WIDTH, mass)
    window = [s for s in range(STATS_EVERY, steps + 1, STATS_EVERY) if s > first]
    missing = [s for s in window if s not in ours or s not in thermo or s not in kxy]
    if missing or not window:
        raise RuntimeError(f"realization {seed}: no sample at steps {missing[:5]}")
    sxy = SHEAR_COLUMNS.index("bulk_stress_xy")
    g = sum(ours[s] for s in window) / len(window)
    lam = sum((thermo[s][sxy] - kxy[s]) / (lx * ly) for s in window) / len(window)
    return seed, g, lam


def statistics(program, lmp, work, n0, realizations):
    """Case 6: constant-velocity shear (u/L_y = 1e-2) to strain 20 of `realizations` walled
    packings (seeds 1..R) by both codes, Σ averaged over strain 5–20: the ensemble means within
    two combined standard errors (not judged with fewer than two realizations). Prints each
    realization's means."""
    _mkdir(work)
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        results = list(
            pool.map(
                lambda seed: realization(program, lmp, work, n0, seed),
                range(1, realizations + 1),
            )
        )
    mg, sg, ml, sl, diff = ensembles([r[1] for r in results], [r[2] for r in results])
    print(f"{'seed':>4} {'granshear Sigma':>16} {'LAMMPS Sigma':>14}")
    for seed, g, lam in results:
        print(f"{seed:4d} {g:16.6e} {lam:14.6e}")
    what = f"{realizations} realizations"
    return [
        (what, "granshear mean Sigma", mg, None, True),
        (what, "granshear SE", sg, None, True),
        (what, "LAMMPS mean Sigma", ml, None, True),
        (what, "LAMMPS SE", sl, None, True),
        within(what, "|difference| / combined SE", diff, 2.0),
    ]


# ------------------------------------------------------------------------ cases 2-4: divergence

DIVERGENCE = {  # case: (walled, [shear])
    "2 damped trajectory": (False, {"mode": "none"}),
    "3 velocity shear": (True, {"rate": RATE}),
    "4 force shear": (True, {"mode": "force", "stress": STRESS}),
}


def _divergence_scene(n0, steps, every, walls, shear_table, engine):
    run = dict(time=steps * DT, dt=DT, sample_every=every, dump_every=every)
    run.update(progress=False, engine=engine)
    return {"packing": {"N0": n0, "walls": walls}, "shear": shear_table, "run": run}


def divergence_case(program, lmp, work, n0, steps, every, case):
    """One case of the divergence study (a key of DIVERGENCE): D(t), the largest position
    difference granshear cells vs LAMMPS and vs its reference twin, every `every` steps, written
    to divergence.csv; its first step above 1e-8, the growth fits, and LAMMPS's last state judged
    by both engines."""
    walls, shear_table = DIVERGENCE[case]
    cdir = _mkdir(os.path.join(work, case.split()[0]))

    def scene(engine):
        return _divergence_scene(n0, steps, every, walls, shear_table, engine)

    start = os.path.join(cdir, "start.data")
    prepare(program, scene("cells"), os.path.join(cdir, "prep.toml"), start)
    if not walls:  # case 2's random velocities on the quenched packing
        with_velocities(start, start, 1e-3, 11)
    lx, ly = box_of(start)
    n, (b, eps) = plan(scene("cells"), start)["steps"], interaction(scene("cells"))
    common = dict(dt=DT, steps=n, damping=b, epsilon=eps)
    common["dumps"] = [("all", every, "lammps.dump", DUMP_STATE)]
    if walls:
        mode = full_scene(scene("cells"))["shear"]["mode"]
        script = walled_shear(start, mode=mode, rate=RATE, stress=STRESS, every=n, **common)
    else:
        script = periodic_nve(start, thermo=n, **common)
    run_thermo(lmp, script, cdir)
    theirs = read_dump(os.path.join(cdir, "lammps.dump"), DUMP_STATE)
    dump_columns = columns("dump.lammpstrj")[1:]  # granshear's dump, after the id
    ours = {}
    for engine in ("cells", "reference"):
        d = os.path.join(cdir, engine)
        run_scene(program, scene(engine), f"{d}.toml", start, d)
        frames = read_dump(os.path.join(d, "dump.lammpstrj"), dump_columns)
        ours[engine] = {s: positions(f, dump_columns) for s, f in frames.items()}
    frames = sorted(s for s in ours["cells"] if s in theirs and s in ours["reference"] and s > 0)
    period_y = None if walls else ly
    d_lmp = np.array([max_distance(ours["cells"][s], theirs[s], lx, period_y) for s in frames])
    d_twin = np.array(
        [max_distance(ours["cells"][s], ours["reference"][s], lx, period_y) for s in frames]
    )
    t = np.array(frames) * DT
    atomic_write(
        os.path.join(cdir, "divergence.csv"),
        "step,time,cells_vs_lammps,cells_vs_reference\n"
        + "".join(f"{s},{s * DT:g},{x:.6e},{y:.6e}\n" for s, x, y in zip(frames, d_lmp, d_twin)),
    )
    first = next((s for s, d in zip(frames, d_lmp) if d > 1e-8), None)
    rows = [(case, "first step D > 1e-8", first, None, True)]
    if first is None:
        worst = float(d_lmp.max()) if len(d_lmp) else math.inf
        rows.append((case, f"max D over {steps} steps", worst, 1e-8, worst <= 1e-8))
    else:
        growth = (d_lmp > 1e-12) & (d_lmp < 1e-4)
        grow_twin = (d_twin > 1e-12) & (d_twin < 1e-4)
        (r2_exp, lam), (r2_pow, _) = growth_fits(t[growth], d_lmp[growth])
        (_, lam_twin), _ = growth_fits(t[grow_twin], d_twin[grow_twin])
        rows += [
            (case, "lambda (1/tau), vs LAMMPS", lam, None, True),
            (case, "lambda (1/tau), vs twin", lam_twin, None, True),
            (case, "lambda ratio LAMMPS/twin", lam / lam_twin, 2.0, 0.5 <= lam / lam_twin <= 2.0),
            (case, "R^2 exponential fit", r2_exp, None, True),
            (case, "R^2 power-law fit", r2_pow, None, True),
            (case, "exponential >= power law", r2_exp - r2_pow, 0.0, r2_exp >= r2_pow),
        ]
    # granshear's forces and stress on LAMMPS's own last state.
    last = os.path.join(cdir, "lammps_last.data")
    write_state(start, theirs[max(theirs)], last)
    for engine, quantity, diff, tol in compare_state(program, lmp, last, scene("cells")):
        rows.append((case, f"LAMMPS state, {engine} {quantity}", diff, tol, diff <= tol))
    return rows


def divergence(program, lmp, work, n0, steps, every):
    """Every case of the divergence study (divergence_case), in order."""
    _mkdir(work)
    return [
        r
        for case in DIVERGENCE
        for r in divergence_case(program, lmp, work, n0, steps, every, case)
    ]
