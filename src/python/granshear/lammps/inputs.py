"""The LAMMPS inputs of this model (MODEL.md §7), written once for every user: the oracle
comparisons, the speed benchmark, to_lammps.py and the golden data (tests/golden/regenerate.py).

- pair_setup: units lj, 2D spheres, the packing, pair granular hooke with velocity damping and
  every type pair explicit (left out, LAMMPS would mix k geometrically), k_IJ = ε/σ_IJ², and in
  a walled packing y open and boundary-boundary pairs excluded;
- periodic_nve: a damped velocity-Verlet run (fix nve, fix enforce2d) of a periodic packing;
- walled_shear: a shear run of a walled packing, the top driven at constant velocity or force;
- state_forces: one state's forces, virial sums and wall forces by `run 0`;
- harmonic_table / harmonic_input: the quench's potential V = (ε/2)(1 − r/σ)² as pair_style
  table (pair granular tallies no energy);
- scene_input: the input equivalent to a granshear scene run (to_lammps.py).

Every writer returns the input's text; none reads more than the data file it is given. Units are
LAMMPS lj: lengths σ, time τ, energies ε. Sign conventions: LAMMPS's per-atom stress is minus the
virial, S_ab = −W_ab; the wall forces f_ID[1] of fix setforce are the x forces the walls feel.
"""

from ..facts import type_roles
from .data import box_of, diameters_by_type, is_walled, read_data, roles_by_type

FULL = "%.17g"  # every float LAMMPS prints for a comparison: round-trip precision


def _num(x):
    """A float as LAMMPS reads it back exactly (repr)."""
    return repr(float(x))


def _dump_lines(dumps):
    """Custom dumps d0, d1, ... of (group, every, file, columns), full precision, sorted by id."""
    s = []
    for k, (group, every, path, cols) in enumerate(dumps):
        s += [
            f"dump d{k} {group} custom {every} {path} id {' '.join(cols)}",
            f"dump_modify d{k} format float {FULL} sort id",
        ]
    return s


# Rebuild whenever a disk has moved more than half the skin, checked every step (granshear checks
# every step too, by a rule never stricter: MODEL.md §7). LAMMPS 29 Sep 2021's default waits 10
# steps after a build before it checks ("delay 10"): where lists go stale sooner (the 66,412-disk
# shear scene of speed.py, its wall moving 0.015 σ a step) it then computes some steps with stale
# lists, which its log counts as dangerous builds (16 of 19 there). Where every build comes 10 or
# more steps after the last, both rules rebuild at the same steps.
NEIGHBOUR_CHECK = "neigh_modify delay 0 every 1 check yes"
# The neighbour list of every input: skin 0.3 σ (granshear's default), checked as above.
_NEIGHBOUR = ["neighbor 0.3 bin", NEIGHBOUR_CHECK]


def _groups():
    """One group per role, of the types granshear writes for it."""
    return [f"group {role} type {' '.join(map(str, t))}" for role, t in type_roles().items()]


def pair_setup(data, damping, epsilon):
    """units, atom style, the packing `data`, and pair granular with every type pair explicit
    and boundary pairs excluded in walled packings; `damping` b (√(mε)/σ), `epsilon` ε."""
    _, atoms, _ = read_data(data)
    diam = diameters_by_type(atoms)
    walled = is_walled(data)
    types = sorted(diam)
    s = ["units lj", "dimension 2", "atom_style sphere", "comm_modify vel yes", f"read_data {data}"]
    if walled:
        s.append("change_box all boundary p f p")
    s.append("pair_style granular")
    for i in types:
        for j in types:
            if j >= i:
                sig = 0.5 * (diam[i] + diam[j])
                s.append(
                    f"pair_coeff {i} {j} hooke {epsilon / sig**2:.17g} {damping} tangential "
                    f"linear_nohistory 0 0 damping velocity"
                )
    if walled:
        role = roles_by_type()
        b = [t for t in types if role[t] != "bulk"]
        s += [f"neigh_modify exclude type {i} {j}" for i in b for j in b if j >= i]
    s += _NEIGHBOUR
    return "\n".join(s) + "\n"


def periodic_nve(data, *, dt, steps, damping, epsilon, thermo=None, dumps=(), final_dump=None):
    """`steps` steps of `dt` (τ) of damped velocity Verlet (fix nve, fix enforce2d) from the
    packing `data`. thermo: LAMMPS's default row every so many steps (default, and 0: the
    first and the last); dumps: (group, every, file, columns) custom dumps; final_dump: (file,
    columns) of every disk after the run."""
    s = [
        "fix 1 all nve",
        "fix 2 all enforce2d",
        f"timestep {_num(dt)}",
        f"thermo {steps if thermo is None else thermo}",
    ]
    s += [f"thermo_modify norm no format float {FULL}"]
    s += _dump_lines(dumps) + [f"run {steps}"]
    if final_dump:
        path, cols = final_dump
        s.append(
            f"write_dump all custom {path} id {' '.join(cols)} modify format float {FULL} sort id"
        )
    return pair_setup(data, damping, epsilon) + "\n".join(s) + "\n"


# The thermo columns walled_shear prints after the step, in order: the walls' contact forces
# (ε/σ), the bulk stress sum S_xy = −W_xy (ε; with the kinetic part if asked), the top's mean x
# (σ) and x velocity (σ/τ).
SHEAR_COLUMNS = ["top_force_x", "bottom_force_x", "bulk_stress_xy", "top_x", "top_vx"]


def top_count(atoms):
    """N_top: how many of the Atoms rows `atoms` are top-wall disks (granshear's top types)."""
    top_types = set(type_roles()["top"])
    return sum(1 for w in atoms.values() if int(w[1]) in top_types)


def walled_shear(
    data,
    *,
    mode,
    dt,
    steps,
    rate,
    stress,
    damping,
    epsilon,
    every=1,
    dumps=(),
    profile_bins=None,
):
    """A shear run of granshear's walled packing `data`: top and bottom held by fix setforce,
    the top moving at u = rate L_y (mode "velocity", rate in 1/τ) or driven by fix aveforce
    F0/N_top per atom from rest (mode "force", F0 = stress L_x, stress in ε/σ²). Thermo every
    `every` steps: step and SHEAR_COLUMNS, the top and bottom walls' contact forces f_2[1],
    f_3[1] (thermo_modify norm no: in lj units LAMMPS otherwise divides extensive output by the
    atom count), the bulk stress sum c_sxy (compute stress/atom: S = −W), the top's x and v_x. The stress sum is
    the pair part alone, or with profile_bins = n the kinetic part too, about the velocity
    profile of n bins in y (compute temp/profile). dumps: (group, every, file, columns)."""
    if mode not in ("velocity", "force"):
        raise ValueError(f"shear mode {mode!r}: allowed velocity or force")
    lx, ly = box_of(data)
    ntop = top_count(read_data(data).atoms)
    if mode == "velocity":
        top = [f"velocity top set {rate * ly!r} 0 0 units box", "fix 2 top setforce 0 0 0"]
    else:  # F0 = Sigma L_x, given per atom; NULL leaves x alone in setforce
        top = [
            "velocity top set 0 0 0 units box",
            f"fix 2 top aveforce {stress * lx / ntop!r} NULL NULL",
            "fix 5 top setforce NULL 0.0 0.0",
        ]
    if profile_bins is None:
        stress_atom = ["compute sa bulk stress/atom NULL pair"]
    else:
        stress_atom = [
            f"compute tp bulk temp/profile 1 0 0 y {profile_bins}",
            "compute sa bulk stress/atom tp ke pair",
        ]
    s = (
        _groups()
        + top
        + [
            "velocity bottom set 0 0 0 units box",
            "fix 1 all nve",
            "fix 3 bottom setforce 0 0 0",
            "fix 4 all enforce2d",
            f"timestep {_num(dt)}",
        ]
        + stress_atom
        + [
            "compute sxy bulk reduce sum c_sa[4]",
            "variable tx equal xcm(top,x)",
            "variable tv equal vcm(top,x)",
            f"thermo {every}",
            "thermo_style custom step f_2[1] f_3[1] c_sxy v_tx v_tv",
            f"thermo_modify norm no format float {FULL}",
        ]
    )
    s += _dump_lines(dumps) + [f"run {steps}"]
    return pair_setup(data, damping, epsilon) + "\n".join(s) + "\n"


# The thermo columns state_forces prints after the step, in order.
STATE_COLUMNS = ["bulk_xx", "bulk_yy", "bulk_xy", "all_xx", "all_yy", "all_xy"]
WALL_COLUMNS = ["top_x", "top_y", "bottom_x", "bottom_y"]


def state_forces(data, *, damping, epsilon, dump):
    """`run 0` of the state `data` (velocities enter through the damping): every disk's fx fy
    dumped to `dump`, and one thermo row of STATE_COLUMNS, the pair stress sums S = −W over the
    bulk and over all disks (compute stress/atom NULL pair), then for a walled state
    WALL_COLUMNS, the x and y forces on top and bottom from fix setforce NULL NULL NULL (which
    changes nothing; its f_ID is the group's force sum)."""
    s = _groups() + [
        "compute sa all stress/atom NULL pair",
        "compute sb bulk reduce sum c_sa[1] c_sa[2] c_sa[4]",
        "compute st all reduce sum c_sa[1] c_sa[2] c_sa[4]",
    ]
    cols = "c_sb[1] c_sb[2] c_sb[3] c_st[1] c_st[2] c_st[3]"
    if is_walled(data):
        s += ["fix ft top setforce NULL NULL NULL", "fix fb bottom setforce NULL NULL NULL"]
        cols += " f_ft[1] f_ft[2] f_fb[1] f_fb[2]"
    s += [
        f"thermo_style custom step {cols}",
        f"thermo_modify norm no format float {FULL}",
        *_dump_lines([("all", 1, dump, ["fx", "fy"])]),
        "run 0",
    ]
    return pair_setup(data, damping, epsilon) + "\n".join(s) + "\n"


def harmonic_table(sigmas, npts, epsilon):
    """A pair_style table file with one table per contact distance σ (keyword S<σ:.6f>): r from
    σ/npts to σ, the exact V = (ε/2)(1 − r/σ)² (ε) and F = −dV/dr = ε(1 − r/σ)/σ (ε/σ)."""
    out = []
    for sig in sigmas:
        out.append(f"\nS{sig:.6f}\nN {npts}\n\n")
        for k in range(1, npts + 1):
            r = sig * k / npts
            v, f = 0.5 * epsilon * (1 - r / sig) ** 2, epsilon * (1 - r / sig) / sig
            out.append(f"{k} {r:.17g} {v:.17g} {f:.17g}\n")
    return "".join(out)


def table_sigmas(data):
    """{(I, J): σ_IJ} of every type pair I <= J of the packing `data`."""
    diam = diameters_by_type(read_data(data).atoms)
    types = sorted(diam)
    return {(i, j): 0.5 * (diam[i] + diam[j]) for i in types for j in types if j >= i}


def harmonic_input(data, table, npts, body):
    """The packing `data` with the harmonic potential of the table file `table` (harmonic_table
    of table_sigmas(data), `npts` points, linear in r²), then the commands `body`."""
    s = [
        "units lj",
        "dimension 2",
        "atom_style sphere",
        f"read_data {data}",
        f"pair_style table linear {npts}",
    ]
    s += [f"pair_coeff {i} {j} {table} S{v:.6f} {v!r}" for (i, j), v in table_sigmas(data).items()]
    s += _NEIGHBOUR + [f"thermo_modify norm no format float {FULL}"] + list(body)
    return "\n".join(s) + "\n"


def read_back(data, dump, columns):
    """LAMMPS reads the packing `data` and writes `columns` of every disk to `dump` at full
    precision (what LAMMPS made of the file: its masses, diameters)."""
    return (
        f"units lj\ndimension 2\natom_style sphere\nread_data {data}\n"
        f"write_dump all custom {dump} id {' '.join(columns)} modify format float {FULL}\n"
    )


def scene_input(scene, data, steps, source="scene"):
    """The LAMMPS input equivalent to a run of the full scene `scene` (granshear.scenes
    .full_scene: every key present) from the packing `data`, `steps` steps (granshear's own
    count, granshear.scenes.plan): the scene's ε, b and dt, the walls of its shear mode, thermo
    every sample_every steps. ValueError for the linear-profile constraint, which LAMMPS lacks."""
    sh, run, inter = scene["shear"], scene["run"], scene["interaction"]
    if sh["linear_profile"]:
        raise ValueError(
            f"{source}: [shear] linear_profile = true has no LAMMPS equivalent: allowed false"
        )
    common = dict(dt=run["dt"], steps=steps, damping=inter["damping"], epsilon=inter["epsilon"])
    if sh["mode"] == "none":
        text = periodic_nve(data, thermo=run["sample_every"], **common)
    else:
        text = walled_shear(
            data,
            mode=sh["mode"],
            rate=sh["rate"],
            stress=sh["stress"],
            every=run["sample_every"],
            **common,
        )
    lx, ly = box_of(data)
    return f"# granshear scene {source} on {data}: L_x {lx!r}, L_y {ly!r}, {steps} steps\n" + text
