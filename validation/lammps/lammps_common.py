"""What the LAMMPS comparisons share: reading and editing granshear's packing files (SPEC §2b)
and the LAMMPS set-up of this model (SPEC §7)."""
import random

DAMPING = 0.0375


def read_data(path):
    lines = open(path).read().split("\n")
    atoms, vel, section = {}, {}, None
    for ln in lines[1:]:
        w = ln.split("#")[0].split()
        if not w:
            continue
        if w[0] in ("Atoms", "Velocities"):
            section = w[0]
            continue
        if section == "Atoms" and len(w) == 10:
            atoms[int(w[0])] = w
        elif section == "Velocities" and len(w) == 7:
            vel[int(w[0])] = w
    return lines, atoms, vel


def with_velocities(src, dst, rms, seed, top_u=0.01):
    """Rewrites the Velocities section: bulk disks random (rms per component), top u, bottom 0."""
    lines, atoms, _ = read_data(src)
    rng = random.Random(seed)
    out, section = [], None
    for ln in lines:
        w = ln.split()
        if w and w[0] == "Velocities":
            section = "Velocities"
            out.append(ln)
            continue
        if section == "Velocities" and len(w) == 7:
            t = int(atoms[int(w[0])][1])
            vx, vy = (rng.gauss(0, rms), rng.gauss(0, rms)) if t <= 2 else ((top_u, 0.0) if t >= 5 else (0.0, 0.0))
            out.append(f"{w[0]} {vx:.17g} {vy:.17g} 0 0 0 0")
        else:
            out.append(ln)
    open(dst, "w").write("\n".join(out))


def lammps_header(data, damping=DAMPING):
    """units, atom style, the packing, and pair granular with every type pair explicit (left out,
    LAMMPS would mix k geometrically) and boundary pairs excluded in walled scenes."""
    _, atoms, _ = read_data(data)
    diam = {}
    for w in atoms.values():
        diam[int(w[1])] = float(w[2])
    walled = " walls 1" in open(data).readline()
    types = sorted(diam)
    s = ["units lj", "dimension 2", "atom_style sphere", "comm_modify vel yes", f"read_data {data}"]
    if walled:
        s.append("change_box all boundary p f p")
    s.append("pair_style granular")
    for i in types:
        for j in types:
            if j >= i:
                sig = 0.5 * (diam[i] + diam[j])
                s.append(f"pair_coeff {i} {j} hooke {1.0 / sig**2:.17g} {damping} tangential "
                         f"linear_nohistory 0 0 damping velocity")
    if walled:
        b = [t for t in types if t >= 3]
        s += [f"neigh_modify exclude type {i} {j}" for i in b for j in b if j >= i]
    s.append("neighbor 0.3 bin")
    return "\n".join(s) + "\n"
