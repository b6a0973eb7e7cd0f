"""granshear's data files (MODEL.md §2b), LAMMPS custom dumps and LAMMPS thermo output: read,
and for the comparisons edited (new velocities, another state on the same packing) or tiled.

A granshear data file is a LAMMPS atom_style sphere file: a title line of `key value` words
("... N0 64 Lx 9.35 Ly 9.35 h 0 ... walls 0 ..."), `Atoms # sphere` rows of ten fields (id type
diameter density x y z ix iy iz) and `Velocities` rows of seven (id vx vy vz wx wy wz). Lengths
are in small-disk diameters σ, velocities in σ/τ. Which role (bulk, bottom, top) a type stands
for is granshear's (granshear.facts.type_roles), never a number written here.
"""

import math
import random
from collections import namedtuple

from ..facts import type_roles
from ..files import atomic_write

# The state columns of a LAMMPS dump that write_state takes (after the id).
DUMP_STATE = ["x", "y", "ix", "iy", "vx", "vy"]
Data = namedtuple("Data", "lines atoms velocities")
Data.__doc__ = """A data file's lines (split on newlines, the last one '' after a final newline),
its Atoms rows {id: [ten words]} and Velocities rows {id: [seven words]}, both in file order."""


def roles_by_type():
    """{LAMMPS type: role} of every type granshear writes."""
    return {t: role for role, types in type_roles().items() for t in types}


def read_data(path):
    """The Data of the granshear data file `path` (comments after '#' ignored)."""
    with open(path) as f:
        lines = f.read().split("\n")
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
    return Data(lines, atoms, vel)


def title_of(path):
    """The words of a data file's title line."""
    with open(path) as f:
        return f.readline().split()


def title_value(title, key):
    """The word after `key` in a title line's words; ValueError naming the key if absent."""
    if key not in title[:-1]:
        raise ValueError(f"data file title has no {key!r}: {' '.join(title)}")
    return title[title.index(key) + 1]


def box_of(path):
    """L_x, L_y (σ) of a granshear data file, from its title line."""
    title = title_of(path)
    return float(title_value(title, "Lx")), float(title_value(title, "Ly"))


def is_walled(path):
    """Whether the data file is a walled packing (its title says walls 1)."""
    return title_value(title_of(path), "walls") == "1"


def diameters_by_type(atoms):
    """{type: diameter} of Atoms rows (every disk of a type has the type's diameter)."""
    return {int(w[1]): float(w[2]) for w in atoms.values()}


def natoms_of(path):
    """The atom count a data file's header states; ValueError if it states none."""
    with open(path) as f:
        for ln in f:
            w = ln.split()
            if len(w) == 2 and w[1] == "atoms":
                return int(w[0])
    raise ValueError(f"{path}: no atoms count")


def write_state(template, frame, dst):
    """granshear's data file `template` with positions, images and velocities from `frame`,
    {id: [x, y, ix, iy, vx, vy]}: a dump frame of DUMP_STATE (LAMMPS's own state, for granshear
    to evaluate) or a state made up here. Every other line is kept as it is."""
    lines, _, _ = read_data(template)
    out, section = [], None
    for ln in lines:
        w = ln.split()
        if w and w[0] in ("Atoms", "Velocities"):
            section = w[0]
        elif section == "Atoms" and len(w) == 10:
            x, y, ix, iy, _, _ = frame[int(w[0])]
            w[4], w[5], w[7], w[8] = f"{x:.17g}", f"{y:.17g}", str(int(ix)), str(int(iy))
            ln = " ".join(w)
        elif section == "Velocities" and len(w) == 7:
            vx, vy = frame[int(w[0])][4:6]
            ln = f"{w[0]} {vx:.17g} {vy:.17g} 0 0 0 0"
        out.append(ln)
    atomic_write(dst, "\n".join(out))


def frame_of(data):
    """The state of a Data as a write_state frame {id: [x, y, ix, iy, vx, vy]} (a disk without a
    Velocities row at rest)."""
    _, atoms, vel = data
    frame = {}
    for i, w in atoms.items():
        v = [float(x) for x in vel[i][1:3]] if i in vel else [0.0, 0.0]
        frame[i] = [float(w[4]), float(w[5]), int(w[7]), int(w[8]), *v]
    return frame


def with_velocities(src, dst, rms, seed, top_u=0.01):
    """`src` written to `dst` with new velocities: bulk disks Gaussian of r.m.s. `rms` per
    component (drawn in file order from random.Random(seed)), top disks (u, 0) with u = `top_u`,
    bottom disks at rest."""
    data = read_data(src)
    role = roles_by_type()
    rng = random.Random(seed)
    frame = frame_of(data)
    for i, w in data.atoms.items():  # file order, which is the Velocities section's
        r = role[int(w[1])]
        if r == "bulk":
            v = (rng.gauss(0, rms), rng.gauss(0, rms))
        else:
            v = (top_u, 0.0) if r == "top" else (0.0, 0.0)
        frame[i][4:6] = v
    write_state(src, frame, dst)


def title_with(title, **values):
    """A title line (words) with the words after each key replaced by its value."""
    w = list(title)
    for key, value in values.items():
        w[w.index(key) + 1] = str(value)
    return " ".join(w)


def write_packing(path, title, lx, ly, ntypes, atoms, vel):
    """A periodic data file in granshear's layout: the `title` line, a box [0, L_x) x [0, L_y),
    `atoms` rows [id, type, d, rho, x, y, z, ix, iy, iz] (words), `vel` rows (id, vx, vy) in the
    same order."""
    out = [title, "", f"{len(atoms)} atoms", f"{ntypes} atom types", ""]
    out += [f"0 {lx!r} xlo xhi", f"0 {ly!r} ylo yhi", "-0.5 0.5 zlo zhi", "", "Atoms # sphere", ""]
    out += [" ".join(a) for a in atoms]
    out += ["", "Velocities", ""]
    out += [f"{i} {vx!r} {vy!r} 0 0 0 0" for i, vx, vy in vel]
    atomic_write(path, "\n".join(out) + "\n")


def tile(src, k, dst):
    """k x k copies of the periodic packing `src`, shifted by multiples of L_x, L_y, ids
    numbered copy after copy, at rest; the title's N0, Lx and Ly those of the tiled box."""
    lines, atoms, _ = read_data(src)
    lx, ly = box_of(src)
    n, out = len(atoms), []
    for b in range(k):
        for a in range(k):
            base = (b * k + a) * n
            for w in atoms.values():
                x, y = float(w[4]) + a * lx, float(w[5]) + b * ly
                out.append([str(base + int(w[0])), w[1], w[2], w[3], repr(x), repr(y), *w[6:]])
    ntypes = max(int(w[1]) for w in atoms.values())
    zero = [(int(w[0]), 0.0, 0.0) for w in out]
    big = title_with(lines[0].split(), N0=n * k * k, Lx=repr(k * lx), Ly=repr(k * ly))
    write_packing(dst, big, k * lx, k * ly, ntypes, out, zero)


def two_disks(template, overlap, dst, box=10.0):
    """A periodic data file of two disks at rest, a small and a large bulk disk of the packing
    `template` (their type, diameter and density as granshear wrote them), along x at the
    distance σ_12 (1 − overlap) in a box of side `box` (σ); returns σ_12 (σ)."""
    lines, atoms, _ = read_data(template)
    small, large = type_roles()["bulk"]
    pick = [next(w for w in atoms.values() if int(w[1]) == t) for t in (small, large)]
    sig = 0.5 * (float(pick[0][2]) + float(pick[1][2]))
    c = 0.5 * box
    rows = [
        ["1", *pick[0][1:4], repr(c), repr(c), "0", "0", "0", "0"],
        ["2", *pick[1][1:4], repr(c + sig * (1 - overlap)), repr(c), "0", "0", "0", "0"],
    ]
    title = title_with(lines[0].split(), N0=2, Lx=repr(box), Ly=repr(box))
    write_packing(dst, title, box, box, 2, rows, [(1, 0.0, 0.0), (2, 0.0, 0.0)])
    return sig


def read_dump(path, columns):
    """Frames of a LAMMPS custom dump as {step: {id: [floats of `columns` after id]}}; ValueError
    if a frame's columns are not id and then `columns`."""
    with open(path) as f:
        lines = f.read().split("\n")
    frames, k = {}, 0
    while k < len(lines):
        if lines[k] == "ITEM: TIMESTEP":
            step, n = int(lines[k + 1]), int(lines[k + 3])
            head = lines[k + 8].split()[2:]
            if head[:1] != ["id"] or head[1:] != list(columns):
                raise ValueError(f"{path}: columns {head}, expected id {' '.join(columns)}")
            rows = (lines[k + 9 + i].split() for i in range(n))
            frames[step] = {int(w[0]): [float(v) for v in w[1:]] for w in rows}
            k += 9 + n
        else:
            k += 1
    return frames


def thermo_of(text):
    """Thermo rows {step: [values after step]} and the "Loop time" (s, NaN if none) of LAMMPS's
    screen output `text`: the rows under each "Step ..." header with as many numbers."""
    rows, on, ncol, seconds = {}, False, 0, math.nan
    for ln in text.splitlines():
        w = ln.split()
        if w[:1] == ["Step"]:
            on, ncol = True, len(w)
        elif on and len(w) == ncol and w[0].isdigit():
            rows[int(w[0])] = [float(x) for x in w[1:]]
        elif w[:2] == ["Loop", "time"]:
            on, seconds = False, float(w[3])
    return rows, seconds
