#!/usr/bin/python3
"""Regenerates granshear's golden reference data (tests/golden/): named states as granshear data
files, and per state a JSON of reference answers that tests/test_golden.cpp checks both engines
against without LAMMPS.

Sources (each quantity in the JSON names its own):
  - LAMMPS (pair granular hooke, damping velocity; SPEC section 7, set up by
    validation/lammps/lammps_common.py): per-disk forces, the all-pairs and the bulk virial
    (compute stress/atom NULL pair summed over all / over group bulk: W = -S), the wall forces
    (f_ID of fix setforce NULL NULL NULL on groups top and bottom), a 100-step damped trajectory
    (fix nve), 200 steps of constant-velocity and of constant-force shear
    (lammps_common.shear_script).
  - The analytic law, evaluated here over all pairs in double precision: the potential energy
    V = sum (eps/2)(1 - r/sigma_ij)^2 and the contacts (pair granular tallies no energy), and every
    quantity of the coincident-pair state (LAMMPS gives NaN at r = 0; granshear gives that pair
    zero force but counts its energy eps/2 and its contact, src/engine/Engine.hpp). The analytic
    forces and virials are checked against LAMMPS on every other state (regeneration fails
    otherwise) and the largest difference is stored under "checks".

Deterministic: fixed seeds for `granshear prepare` and for the velocities, so re-running with the
same lmp and granshear gives byte-identical files.

--check DIR compares the regenerated JSON files with those in DIR at the tolerances stated in DIR's
files and exits 1 naming every file and quantity that drifted (the ctest golden_drift, which also
passes --states-from DIR so that only LAMMPS's answers, not granshear's preparation, are redone)."""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "validation", "lammps"))
import lammps_common as lc  # noqa: E402

EPSILON, DAMPING, DT = 1.0, 0.0375, 0.05  # SPEC section 1 defaults, dt of record
DUMP_STATE = ["x", "y", "ix", "iy", "vx", "vy"]
N0 = 64
SHEAR_RATE, SHEAR_STRESS = 1e-3, 4e-4
TRAJ_STEPS, TRAJ_EVERY, SHEAR_STEPS = 100, 10, 200
MADE_BY = "/usr/bin/python3 tests/golden/regenerate.py --lmp lmp --granshear build/granshear"
NEAR = 1e-12  # distance from contact of the near-contact pairs (sigma)

PERIODIC = (
    '[packing]\nN0 = {n0}\nphi = {phi}\nseed = {seed}\nwalls = false\nminimizer = "{mini}"\n'
    '[shear]\nmode = "none"\n[run]\ntime = 1\n'
)
WALLED = "[packing]\nN0 = {n0}\nphi = {phi}\nseed = {seed}\n"

# name: (description, scene, velocity seed); coincident and near_contact are edits of dilute_random.
PREPARED = {
    "dilute_random": (
        "periodic, random placement at phi = 0.3 without a quench (overlaps of any "
        "depth), random velocities r.m.s. 1e-2",
        PERIODIC.format(n0=N0, phi=0.3, seed=11, mini="none"),
        101,
    ),
    "quenched_085": (
        "periodic packing quenched by CG at phi = 0.85, random velocities r.m.s. 1e-2",
        PERIODIC.format(n0=N0, phi=0.85, seed=12, mini="cg"),
        102,
    ),
    "compressed_110": (
        "periodic packing quenched by CG at phi = 1.1, random velocities r.m.s. 1e-2",
        PERIODIC.format(n0=N0, phi=1.1, seed=13, mini="cg"),
        103,
    ),
    "walled": (
        "walled packing at phi = 0.85 (h = 2) with top and bottom boundary disks; bulk "
        "velocities r.m.s. 1e-2, top moving at 0.01, bottom at rest",
        WALLED.format(n0=N0, phi=0.85, seed=14),
        104,
    ),
}
EDITED = {
    "coincident": "dilute_random with one isolated disk moved exactly onto another isolated disk "
    "(r = 0, both keep their different velocities)",
    "near_contact": f"dilute_random with two isolated pairs placed {NEAR:g} inside and {NEAR:g} "
    "outside contact, at an oblique angle, each pair's two disks moving with the "
    "same velocity (the inside pair's force, ~1e-12 eps/sigma, is the spring's)",
}
# Made by `granshear test-state` (issue 23 §2): positions jittered, velocities its own.
TEST_STATE = (
    "test_state",
    "walled packing at phi = 0.85 made discriminating by granshear test-state (positions "
    "jittered within 0.05, bulk velocities r.m.s. 0.01, 4 pairs within 1e-12 of contact)",
    WALLED.format(n0=N0, phi=0.85, seed=15),
)
STATES = list(PREPARED) + list(EDITED) + [TEST_STATE[0]]


def header_box(data):
    """Periods (L_x, L_y or None when y is open) and whether the file is walled."""
    first = open(data).readline()
    lx, ly = lc.box_of(data)
    walled = " walls 1" in first
    return lx, (None if walled else ly), walled


def analytic(data, eps=EPSILON, b=DAMPING):
    """SPEC section 1's law over all pairs (ids ascending, boundary-boundary pairs skipped),
    r = 0 giving zero force but energy eps/2 and a contact (src/engine/Engine.hpp)."""
    _, atoms, vel = lc.read_data(data)
    lx, ly, _ = header_box(data)
    ids = sorted(atoms)
    t = {i: int(atoms[i][1]) for i in ids}
    d = {i: float(atoms[i][2]) for i in ids}
    x = {i: (float(atoms[i][4]), float(atoms[i][5])) for i in ids}
    v = {i: (float(vel[i][1]), float(vel[i][2])) for i in ids}
    f = {i: [0.0, 0.0] for i in ids}
    contacts = {i: 0 for i in ids}
    w_all, w_bulk = [0.0] * 4, [0.0] * 4  # xx xy yx yy
    walls = [0.0] * 4  # top x, top y, bottom x, bottom y (force on the boundary from the bulk)
    energy, pairs = 0.0, 0
    for a, i in enumerate(ids):
        for j in ids[a + 1 :]:
            if t[i] >= 3 and t[j] >= 3:
                continue
            dx = x[i][0] - x[j][0]
            dx -= lx * round(dx / lx)
            dy = x[i][1] - x[j][1]
            if ly is not None:
                dy -= ly * round(dy / ly)
            r = math.sqrt(dx * dx + dy * dy)
            sig = 0.5 * (d[i] + d[j])
            if r >= sig:
                continue
            pairs += 1
            contacts[i] += 1
            contacts[j] += 1
            energy += 0.5 * eps * (1.0 - r / sig) ** 2
            if r == 0.0:
                continue
            nx, ny = dx / r, dy / r
            vn = (v[i][0] - v[j][0]) * nx + (v[i][1] - v[j][1]) * ny
            mag = (eps / sig) * (1.0 - r / sig) - b * vn
            fx, fy = mag * nx, mag * ny
            f[i][0] += fx
            f[i][1] += fy
            f[j][0] -= fx
            f[j][1] -= fy
            tens = (dx * fx, dx * fy, dy * fx, dy * fy)
            weight = (t[i] <= 2) * 0.5 + (t[j] <= 2) * 0.5
            for k in range(4):
                w_all[k] += tens[k]
                w_bulk[k] += weight * tens[k]
            for on, sign, other in ((i, 1.0, j), (j, -1.0, i)):
                if t[other] <= 2 and t[on] >= 3:
                    k = 0 if t[on] >= 5 else 2
                    walls[k] += sign * fx
                    walls[k + 1] += sign * fy
    return dict(
        ids=ids,
        f=f,
        contacts=contacts,
        w_all=w_all,
        w_bulk=w_bulk,
        walls=walls,
        energy=energy,
        pairs=pairs,
    )


def lammps_version(lmp):
    out = subprocess.run([lmp, "-h"], check=True, capture_output=True, text=True).stdout
    for ln in out.splitlines():
        if "Large-scale Atomic/Molecular Massively Parallel Simulator" in ln:
            return "LAMMPS (" + ln.split(" - ", 1)[1].strip() + ")"
    raise SystemExit(f"{lmp} -h: no version line")


def lammps_state(lmp, data, work):
    """One `run 0` of the state: forces by id, the bulk and all-pairs S sums (xx, yy, xy) and,
    walled, the x, y forces on top and bottom from fix setforce NULL NULL NULL (which changes
    nothing; its f_ID is the group's force sum)."""
    walled = header_box(data)[2]
    s = [
        "group bulk type 1 2",
        "compute sa all stress/atom NULL pair",
        "compute sb bulk reduce sum c_sa[1] c_sa[2] c_sa[4]",
        "compute st all reduce sum c_sa[1] c_sa[2] c_sa[4]",
    ]
    cols = "c_sb[1] c_sb[2] c_sb[3] c_st[1] c_st[2] c_st[3]"
    if walled:
        s += [
            "group top type 5 6",
            "group bottom type 3 4",
            "fix ft top setforce NULL NULL NULL",
            "fix fb bottom setforce NULL NULL NULL",
        ]
        cols += " f_ft[1] f_ft[2] f_fb[1] f_fb[2]"
    dump = os.path.join(work, "forces.dump")
    s += [
        f"thermo_style custom step {cols}",
        "thermo_modify norm no format float %.17g",
        f"dump d all custom 1 {dump} id fx fy",
        "dump_modify d format float %.17g sort id",
        "run 0",
    ]
    rows, _ = lc.run_thermo(
        lmp, lc.lammps_header(data, DAMPING, EPSILON) + "\n".join(s) + "\n", work, "in.state"
    )
    frame = next(iter(lc.read_dump(dump, ["fx", "fy"]).values()))
    return frame, rows[0]


def tensor(source, xx, xy, yx, yy):
    return {"source": source, "unit": "epsilon", "xx": xx, "xy": xy, "yx": yx, "yy": yy}


def tolerance(abs_value, meaning):
    return {"abs": abs_value, "meaning": meaning}


def state_json(name, data, lmp, version, work):
    a = analytic(data)
    walled = header_box(data)[2]
    law = (
        "analytic: V = (eps/2)(1 - r/sigma_ij)^2 summed over overlapping pairs (r < sigma_ij), "
        "evaluated in double by tests/golden/regenerate.py"
    )
    near = name == "near_contact"
    ftol = 1e-13
    doc = {
        "state": name,
        "description": (
            PREPARED[name][0]
            if name in PREPARED
            else EDITED[name]
            if name in EDITED
            else TEST_STATE[1]
        ),
        "data_file": os.path.basename(data),
        "made_by": MADE_BY,
        "interaction": {"epsilon": EPSILON, "damping": DAMPING},
        "tolerance": {
            "forces": tolerance(
                ftol,
                "absolute, per disk and component, in units of "
                "eps/sigma_ij (sigma_ij >= 1 here, so in eps/sigma)"
                + (
                    ": absolute because near contact LAMMPS's k(sigma - r) and "
                    "granshear's (eps/sigma)(1 - r/sigma) differ by rounding, "
                    "~1e-16, a large part of the ~1e-12 force"
                    if near
                    else ""
                ),
            ),
            "virial_all": tolerance(1e-12, "absolute, per component, in units of eps"),
            "virial_bulk": tolerance(1e-12, "absolute, per component, in units of eps"),
            "potential_energy": tolerance(1e-13, "absolute, in units of eps"),
            "contacts": tolerance(
                0, "exact: number of overlapping pairs and of each disk's " "overlapping partners"
            ),
        },
        "contacts": {
            "source": "analytic: pairs with r < sigma_ij (r = 0 included)",
            "pairs": a["pairs"],
            "per_disk": [a["contacts"][i] for i in a["ids"]],
        },
        "potential_energy": {"source": law, "unit": "epsilon", "value": a["energy"]},
    }
    if walled:
        doc["tolerance"]["wall_forces"] = tolerance(
            1e-13, "absolute, per component, in units " "of eps/sigma"
        )
    if name == "coincident":
        src = (
            "analytic: F_ij = [(eps/sigma_ij)(1 - r/sigma_ij) - b v_ij.rhat] rhat for r < "
            "sigma_ij, zero at r = 0 (LAMMPS gives NaN there: SPEC section 7)"
        )
        doc["forces"] = {
            "source": src,
            "unit": "epsilon/sigma",
            "id": a["ids"],
            "fx": [a["f"][i][0] for i in a["ids"]],
            "fy": [a["f"][i][1] for i in a["ids"]],
        }
        doc["virial_all"] = tensor(src + "; W_ab = sum_pairs (r_ij)_a (F_ij)_b", *a["w_all"])
        doc["virial_bulk"] = tensor(
            src + "; SPEC section 4 (bulk-boundary pairs half)", *a["w_bulk"]
        )
        return doc
    frame, row = lammps_state(lmp, data, work)
    pair = f"{version}, pair granular hooke k = eps/sigma_ij^2, damping velocity b"
    doc["forces"] = {
        "source": f"{pair}: dump fx fy after run 0",
        "unit": "epsilon/sigma",
        "id": sorted(frame),
        "fx": [frame[i][0] for i in sorted(frame)],
        "fy": [frame[i][1] for i in sorted(frame)],
    }
    sb, st = row[0:3], row[3:6]
    doc["virial_all"] = tensor(
        f"{pair}: -(compute stress/atom NULL pair summed over all); "
        "yx = xy (LAMMPS's tensor is symmetric)",
        -st[0],
        -st[2],
        -st[2],
        -st[1],
    )
    doc["virial_bulk"] = tensor(
        f"{pair}: -(compute stress/atom NULL pair summed over group " "bulk), S = -W; yx = xy",
        -sb[0],
        -sb[2],
        -sb[2],
        -sb[1],
    )
    if walled:
        doc["wall_forces"] = {
            "source": f"{pair}: f_ID[1], f_ID[2] of fix setforce NULL NULL NULL on groups top "
            "(types 5 6) and bottom (types 3 4), thermo_modify norm no",
            "unit": "epsilon/sigma",
            "top_x": row[6],
            "top_y": row[7],
            "bottom_x": row[8],
            "bottom_y": row[9],
        }
    # The analytic evaluator against LAMMPS: what makes it fit for the energy and r = 0.
    df = max(max(abs(a["f"][i][0] - frame[i][0]), abs(a["f"][i][1] - frame[i][1])) for i in frame)
    dw = max(
        abs(a["w_all"][k] - doc["virial_all"][c]) for k, c in enumerate(("xx", "xy", "yx", "yy"))
    )
    dw = max(
        dw,
        max(
            abs(a["w_bulk"][k] - doc["virial_bulk"][c])
            for k, c in enumerate(("xx", "xy", "yx", "yy"))
        ),
    )
    dwall = (
        max(
            abs(a["walls"][k] - doc["wall_forces"][c])
            for k, c in enumerate(("top_x", "top_y", "bottom_x", "bottom_y"))
        )
        if walled
        else 0.0
    )
    if df > ftol or dw > 1e-12 or dwall > 1e-13:
        raise SystemExit(
            f"{name}: the analytic law disagrees with LAMMPS: forces {df:.3g}, "
            f"virials {dw:.3g}, wall forces {dwall:.3g}"
        )
    doc["checks"] = {
        "analytic_vs_lammps": {
            "max_force_difference": df,
            "max_virial_difference": dw,
            "max_wall_force_difference": dwall,
        }
    }
    return doc


def trajectory_json(data, lmp, version, work):
    dump = os.path.join(work, "trajectory.dump")
    s = [
        "fix 1 all nve",
        "fix 2 all enforce2d",
        f"timestep {DT}",
        "thermo 0",
        f"dump d all custom {TRAJ_EVERY} {dump} id {' '.join(DUMP_STATE)}",
        "dump_modify d format float %.17g sort id",
        f"run {TRAJ_STEPS}",
    ]
    lc.run_thermo(
        lmp, lc.lammps_header(data, DAMPING, EPSILON) + "\n".join(s) + "\n", work, "in.trajectory"
    )
    frames = lc.read_dump(dump, DUMP_STATE)
    steps = sorted(frames)
    ids = sorted(frames[steps[0]])
    col = {c: k for k, c in enumerate(DUMP_STATE)}
    series = {
        c: [[frames[st][i][col[c]] for i in ids] for st in steps] for c in ("x", "y", "vx", "vy")
    }
    return {
        "name": "trajectory",
        "description": f"{TRAJ_STEPS} steps of dt = {DT} of the damped periodic state quenched_085 "
        "(velocity Verlet as LAMMPS fix nve), state every "
        f"{TRAJ_EVERY} steps (step 0 is the data file)",
        "data_file": os.path.basename(data),
        "made_by": MADE_BY,
        "interaction": {"epsilon": EPSILON, "damping": DAMPING},
        "dt": DT,
        "steps": TRAJ_STEPS,
        "tolerance": {
            "frames": tolerance(
                1e-12,
                "absolute, per disk and component: positions "
                "in sigma (nearest image), velocities in sigma/tau",
            )
        },
        "frames": {
            "source": f"{version}, pair granular hooke, damping velocity; fix nve, "
            f"fix enforce2d, dump x y vx vy every {TRAJ_EVERY} steps",
            "step": steps,
            "id": ids,
            **series,
        },
    }


def shear_json(mode, data, lmp, version, work):
    lx, ly = lc.box_of(data)
    _, atoms, _ = lc.read_data(data)
    ntop = sum(1 for w in atoms.values() if w[1] in ("5", "6"))
    rows, _ = lc.run_thermo(
        lmp,
        lc.shear_script(data, mode, DT, SHEAR_STEPS, SHEAR_RATE, SHEAR_STRESS, 1),
        work,
        f"in.shear_{mode}",
    )
    steps = sorted(rows)
    src = (
        f"{version}, pair granular hooke, damping velocity; "
        f"lammps_common.shear_script(mode {mode!r}), thermo every step"
    )
    doc = {
        "name": f"shear_{mode}",
        "data_file": os.path.basename(data),
        "made_by": MADE_BY,
        "interaction": {"epsilon": EPSILON, "damping": DAMPING},
        "dt": DT,
        "steps": SHEAR_STEPS,
        "Lx": lx,
        "Ly": ly,
        "N_top": ntop,
        "step": steps,
    }
    if mode == "velocity":
        u = SHEAR_RATE * ly
        doc.update(
            {
                "description": f"constant-velocity shear of the walled state: top at u = {SHEAR_RATE:g}"
                " L_y, bottom fixed, from the data file's bulk velocities; every step",
                "rate": SHEAR_RATE,
                "u": u,
                "tolerance": {
                    "top_wall_stress": tolerance(1e-13, "absolute, per step, in eps/sigma^2"),
                    "bottom_wall_stress": tolerance(1e-13, "absolute, per step, in eps/sigma^2"),
                    "bulk_pair_virial_xy": tolerance(1e-12, "absolute, per step, in eps"),
                },
                "top_wall_stress": {
                    "source": src + ": -f_2[1]/L_x (fix setforce 0 0 0 on top)",
                    "unit": "epsilon/sigma^2",
                    "values": [-rows[s][0] / lx for s in steps],
                },
                "bottom_wall_stress": {
                    "source": src + ": +f_3[1]/L_x (fix setforce 0 0 0 on bottom)",
                    "unit": "epsilon/sigma^2",
                    "values": [rows[s][1] / lx for s in steps],
                },
                "bulk_pair_virial_xy": {
                    "source": src + ": -c_sxy (stress/atom NULL pair over bulk)",
                    "unit": "epsilon",
                    "values": [-rows[s][2] for s in steps],
                },
            }
        )
    else:
        doc.update(
            {
                "description": f"constant-force shear of the walled state: Sigma = F0/L_x = "
                f"{SHEAR_STRESS:g} on the top from rest, bottom fixed; every step",
                "stress": SHEAR_STRESS,
                "F0": SHEAR_STRESS * lx,
                "tolerance": {
                    "top_x": tolerance(
                        1e-12, "absolute, per step, in sigma (mean unwrapped x of the " "top disks)"
                    ),
                    "top_vx": tolerance(1e-13, "absolute, per step, in sigma/tau"),
                },
                "top_x": {
                    "source": src + ": xcm(top,x) (fix aveforce F0/N_top per atom)",
                    "unit": "sigma",
                    "values": [rows[s][3] for s in steps],
                },
                "top_vx": {
                    "source": src + ": vcm(top,x)",
                    "unit": "sigma/tau",
                    "values": [rows[s][4] for s in steps],
                },
            }
        )
    return doc


def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def isolated(a, i):
    return a["contacts"][i] == 0


def make_states(granshear, out, work):
    """granshear prepare for each scene, velocities by lammps_common.with_velocities, and the
    two edited states by lammps_common.write_state."""
    for name, (_, scene, vseed) in PREPARED.items():
        toml = os.path.join(work, name + ".toml")
        open(toml, "w").write(scene)
        raw = os.path.join(work, name + "_prepared.data")
        run([granshear, "prepare", toml, "-o", raw])
        lc.with_velocities(raw, os.path.join(out, name + ".data"), 1e-2, vseed)
    name, _, scene = TEST_STATE
    toml = os.path.join(work, name + ".toml")
    open(toml, "w").write(scene)
    run([granshear, "test-state", toml, "-o", os.path.join(out, name + ".data")])
    base = os.path.join(out, "dilute_random.data")
    a = analytic(base)
    _, atoms, vel = lc.read_data(base)
    lx, ly, _ = header_box(base)
    frame = {
        i: [float(w[4]), float(w[5]), int(w[7]), int(w[8]), float(vel[i][1]), float(vel[i][2])]
        for i, w in atoms.items()
    }
    lonely = [i for i in a["ids"] if isolated(a, i)]
    # coincident: the second isolated disk exactly onto the first
    i, j = lonely[0], lonely[1]
    coinc = {k: list(v) for k, v in frame.items()}
    coinc[j][0:4] = coinc[i][0:4]
    lc.write_state(base, coinc, os.path.join(out, "coincident.data"))
    # near contact: partners of two isolated disks at sigma_ij - NEAR and sigma_ij + NEAR, each at
    # the first oblique angle where the partner touches nothing else
    near = {k: list(v) for k, v in frame.items()}
    path = os.path.join(out, "near_contact.data")
    for (i, j), gap in zip(((lonely[2], lonely[3]), (lonely[4], lonely[5])), (-NEAR, NEAR)):
        sig = 0.5 * (float(atoms[i][2]) + float(atoms[j][2]))
        near[j][4:6] = near[i][4:6]  # no damping in the pair: its force is the spring's alone
        for k in range(100):
            th = 0.3 + 0.7 * k
            px = near[i][0] + (sig + gap) * math.cos(th)
            py = near[i][1] + (sig + gap) * math.sin(th)
            near[j][0], near[j][1] = px % lx, py % ly
            lc.write_state(base, near, path)
            b = analytic(path)
            if b["contacts"][j] == (1 if gap < 0 else 0) and b["contacts"][i] == b["contacts"][j]:
                break
        else:
            raise SystemExit("near_contact: no free place found")


def compare(new_dir, old_dir, files):
    """Every quantity named in the old file's tolerance object, leaf by leaf."""
    drift = []

    def leaves(v, path):
        if isinstance(v, dict):
            for k, w in v.items():
                if k not in ("source", "unit"):
                    yield from leaves(w, f"{path}.{k}")
        elif isinstance(v, list):
            for k, w in enumerate(v):
                yield from leaves(w, f"{path}[{k}]")
        elif isinstance(v, (int, float)):
            yield path, v

    for f in files:
        old = json.load(open(os.path.join(old_dir, f)))
        new = json.load(open(os.path.join(new_dir, f)))
        for q, tol in old["tolerance"].items():
            a, b = dict(leaves(old.get(q), q)), dict(leaves(new.get(q), q))
            if a.keys() != b.keys():
                drift.append(f"{f}: {q}: different shape ({len(a)} values, now {len(b)})")
                continue

            def diff(k):  # NaN counts as the largest drift
                d = abs(a[k] - b[k])
                return d if d == d else math.inf

            worst = max(a, key=diff) if a else None
            if worst is not None and not diff(worst) <= tol["abs"]:
                drift.append(
                    f"{f}: {q} drifted: {worst} was {a[worst]!r}, now {b[worst]!r} "
                    f"(|diff| {abs(a[worst] - b[worst]):.3g} > {tol['abs']:g}, {tol['meaning']})"
                )
        src_old = json.dumps({k: v.get("source") for k, v in old.items() if isinstance(v, dict)})
        src_new = json.dumps({k: v.get("source") for k, v in new.items() if isinstance(v, dict)})
        if src_old != src_new:
            print(f"note: {f}: sources changed (e.g. another LAMMPS version)")
    return drift


def main():
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Without --states-from this runs granshear prepare "
        "(seeded) for the states; with it, only LAMMPS and the "
        "analytic law are redone on the given data files.",
    )
    p.add_argument("--lmp", default="lmp", help="LAMMPS executable (default: lmp)")
    p.add_argument(
        "--granshear",
        default="build/granshear",
        help="granshear executable, for `prepare` (default: build/granshear)",
    )
    p.add_argument(
        "-o", "--output", default=HERE, help="directory to write (default: tests/golden)"
    )
    p.add_argument(
        "--states-from",
        metavar="DIR",
        help="copy the states' .data files from DIR instead of preparing them",
    )
    p.add_argument(
        "--check",
        metavar="DIR",
        help="after writing, compare with DIR's JSON files at their stated tolerances; "
        "exit 1 naming every drifted file and quantity",
    )
    args = p.parse_args()
    out = os.path.abspath(args.output)
    os.makedirs(out, exist_ok=True)
    version = lammps_version(args.lmp)
    with tempfile.TemporaryDirectory(prefix="golden.") as work:
        if args.states_from:
            for name in STATES:
                src, dst = (os.path.join(d, name + ".data") for d in (args.states_from, out))
                if not os.path.samefile(os.path.dirname(src), out):
                    shutil.copyfile(src, dst)
        else:
            make_states(args.granshear, out, work)
        docs = {
            name
            + ".json": state_json(name, os.path.join(out, name + ".data"), args.lmp, version, work)
            for name in STATES
        }
        docs["trajectory.json"] = trajectory_json(
            os.path.join(out, "quenched_085.data"), args.lmp, version, work
        )
        for mode in ("velocity", "force"):
            docs[f"shear_{mode}.json"] = shear_json(
                mode, os.path.join(out, "walled.data"), args.lmp, version, work
            )
    for f, doc in docs.items():
        doc["lammps"] = version
        with open(os.path.join(out, f), "w") as fh:
            json.dump(doc, fh, indent=1)
            fh.write("\n")
    print(f"wrote {len(docs)} JSON files and {len(STATES)} data files to {out} ({version})")
    if args.check:
        drift = compare(out, args.check, sorted(docs))
        for d in drift:
            print("DRIFT", d)
        print(
            f"{len(docs)} files compared with {args.check}: "
            + (f"{len(drift)} quantities drifted" if drift else "no drift")
        )
        sys.exit(1 if drift else 0)


if __name__ == "__main__":
    main()
