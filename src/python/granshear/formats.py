"""Other codes' trajectories as granshear.check frames, and frames as their files: HOOMD-blue
GSD (python3-gsd) and extended XYZ as ASE writes it (python3-ase). Each frame becomes a dict of arrays with what
storage or printing moved its numbers (round_position, round_velocity, round_force), so that
check judges precision as it does for LAMMPS dumps.

Roles: a per-particle type name (GSD types, or an extended-XYZ `role` column) of "bulk",
"bottom" or "top", or a `roles` mapping {type name: role}; without either every disk is bulk.
Walled: a GSD box is periodic in every direction unless `walled=True` (then y is open and the
box's Ly is the bulk's); an extended-XYZ frame is walled when its pbc is False along y.
"""

import numpy as np

from . import BadInput

__all__ = ["read", "read_extxyz", "read_gsd", "write", "write_extxyz", "write_gsd"]


def _role_of(names, roles):
    """Per-particle role names from type names and an optional mapping."""
    roles = roles or {}
    out = []
    for n in names:
        r = roles.get(n, n if n in ("bulk", "bottom", "top") else None)
        if r is None:
            if roles:
                raise BadInput(f"type {n!r} has no role: map it with roles={{{n!r}: 'bulk'}}")
            r = "bulk"
        out.append(r)
    return out


def _stored(a):
    """What storing a as its dtype moved each number: half a unit in its last place."""
    a = np.asarray(a)
    if a.dtype == np.float64:
        return np.zeros(a.shape)
    return 0.5 * np.abs(np.spacing(a)).astype(float)


def _decimals(a):
    """The fewest decimals (at most 17; None beyond) that give every value of a back: what a
    fixed-point writer (ASE prints %16.8f) kept."""
    a = np.asarray(a, dtype=float)
    for d in range(18):
        if np.all(np.round(a, d) == a):
            return d
    return None


def _printed(columns):
    """Half a unit of the last decimal every column of one file was printed with: the columns of
    a file share its writer's format, so short numbers (a diameter 1.4) are as precise as the
    file's most precise column (positions); beyond 17 decimals, half a unit in each last place."""
    ds = [_decimals(c) for c in columns]
    if any(d is None for d in ds):
        return [0.5 * np.abs(np.spacing(np.asarray(c, dtype=float))) for c in columns]
    return [np.full(np.shape(c), 0.5 * 10.0 ** -max(ds)) for c in columns]


def _norm(u):
    return np.sqrt(np.sum(np.asarray(u) ** 2, axis=1))


def read_gsd(path, roles=None, walled=False, forces_key=None):
    """The frames of a HOOMD-blue GSD file. Positions, velocities and diameters from particles;
    the forces from the logged per-particle quantity `forces_key` (default: the one key of
    frame.log ending in "forces" or "net_force"). HOOMD's box is centred on 0: positions are
    shifted by half the box, so x is in [0, Lx)."""
    import gsd.hoomd

    frames = []
    with gsd.hoomd.open(str(path), "rb") as traj:
        for k, fr in enumerate(traj):
            p = fr.particles
            Lx, Ly = float(fr.configuration.box[0]), float(fr.configuration.box[1])
            pos = np.asarray(p.position, dtype=np.float64)[:, :2] + [0.5 * Lx, 0.5 * Ly]
            types = [p.types[t] for t in p.typeid]
            f = dict(
                positions=pos,
                diameters=np.asarray(p.diameter, dtype=float),
                velocities=np.asarray(p.velocity, dtype=float)[:, :2],
                box=(Lx, Ly),
                walled=bool(walled),
                roles=_role_of(types, roles),
                ids=np.arange(1, len(types) + 1),
                step=int(fr.configuration.step),
                round_position=_norm(_stored(p.position[:, :2])),
                round_velocity=_norm(_stored(p.velocity[:, :2])),
                round_diameter=_stored(p.diameter),
            )
            keys = (
                [forces_key]
                if forces_key
                else [x for x in fr.log if x.endswith("forces") or x.endswith("net_force")]
            )
            if len(keys) > 1:
                raise BadInput(f"{path}: frame {k}: several forces logged {keys}: pass forces_key")
            if keys:
                if keys[0] not in fr.log:
                    raise BadInput(f"{path}: frame {k}: no logged quantity {keys[0]!r}")
                forces = np.asarray(fr.log[keys[0]])
                f.update(fx=forces[:, 0].astype(float), fy=forces[:, 1].astype(float))
                f["round_force"] = _norm(_stored(forces[:, :2]))
            frames.append(f)
    if not frames:
        raise BadInput(f"{path}: no frames")
    return frames


def read_extxyz(path, roles=None):
    """The frames of an extended-XYZ file as ase.io writes it: positions, a `diameter` or
    `radius` column, velocities (from momenta), forces (the calculator's, the `forces` column)."""
    import ase.io

    frames = []
    for k, at in enumerate(ase.io.read(str(path), index=":", format="extxyz")):
        if "diameter" in at.arrays:
            d = np.asarray(at.arrays["diameter"], dtype=float)
        elif "radius" in at.arrays:
            d = 2.0 * np.asarray(at.arrays["radius"], dtype=float)
        else:
            raise BadInput(f"{path}: frame {k}: no diameter or radius column")
        cell = at.get_cell()
        if abs(cell[0, 1]) + abs(cell[1, 0]) > 0:
            raise BadInput(f"{path}: frame {k}: a sheared cell; granshear's box is rectangular")
        names = (
            [str(x) for x in at.arrays["role"]]
            if "role" in at.arrays
            else at.get_chemical_symbols()
        )
        pos = at.get_positions()[:, :2]
        momenta = at.get_momenta()[:, :2] if at.has("momenta") else None
        forces = None
        if at.calc is not None and "forces" in at.calc.results:
            forces = at.get_forces()[:, :2]
        rounding = _printed([pos, d] + [x for x in (momenta, forces) if x is not None])
        f = dict(
            positions=pos,
            diameters=d,
            box=(float(cell[0, 0]), float(cell[1, 1])),
            walled=not bool(at.pbc[1]),
            roles=_role_of(names, roles) if ("role" in at.arrays or roles) else None,
            ids=np.arange(1, len(at) + 1),
            step=int(at.info.get("step", k)),
            round_position=_norm(rounding[0]),
            round_diameter=rounding[1],
        )
        if momenta is not None:  # ASE prints momenta; velocities are momenta over masses
            f.update(
                velocities=at.get_velocities()[:, :2],
                round_velocity=_norm(rounding[2]) / at.get_masses(),
            )
        if forces is not None:
            f.update(fx=forces[:, 0], fy=forces[:, 1], round_force=_norm(rounding[-1]))
        frames.append(f)
    return frames


def read(path, **kw):
    """Frames of a .gsd or an extended-XYZ (.xyz, .extxyz) file, by its name."""
    s = str(path)
    if s.endswith(".gsd"):
        return read_gsd(path, **kw)
    if s.endswith(".xyz") or s.endswith(".extxyz"):
        return read_extxyz(path, **kw)
    raise BadInput(f"{path}: not a .gsd or .xyz file")


ROLE_NAMES = ("bulk", "bottom", "top")


def _role_names(frame):
    r = frame.get("roles")
    n = len(frame["diameters"])
    if r is None:
        return ["bulk"] * n
    return [x if isinstance(x, str) else ROLE_NAMES[int(x)] for x in list(r)]


def write_gsd(path, frame):
    """One frame (granshear.testing.state's, or any check frame) as a HOOMD-blue GSD file with
    gsd's own writer: particle types the roles, the box centred on 0 as HOOMD has it. GSD keeps
    positions in float32: read back, they are judged from about --tol force=1e-4 on."""
    import gsd.hoomd

    snapshot = getattr(gsd.hoomd, "Frame", None) or gsd.hoomd.Snapshot
    f = snapshot()
    n = len(frame["diameters"])
    Lx, Ly = frame["box"]
    names = _role_names(frame)
    types = sorted(set(names), key=ROLE_NAMES.index)
    f.configuration.step = int(frame.get("step", 0))
    f.configuration.box = [Lx, Ly, 1.0, 0, 0, 0]
    f.configuration.dimensions = 2
    f.particles.N = n
    f.particles.types = types
    f.particles.typeid = np.array([types.index(x) for x in names], dtype=np.uint32)
    f.particles.position = np.c_[np.asarray(frame["positions"]) - [0.5 * Lx, 0.5 * Ly], np.zeros(n)]
    v = frame.get("velocities")
    f.particles.velocity = np.c_[np.zeros((n, 2)) if v is None else np.asarray(v), np.zeros(n)]
    f.particles.diameter = np.asarray(frame["diameters"])
    if frame.get("fx") is not None:
        f.log["particles/net_force"] = np.c_[frame["fx"], frame["fy"], np.zeros(n)]
    with gsd.hoomd.open(str(path), "wb") as t:
        t.append(f)


def write_extxyz(path, frame):
    """One frame as extended XYZ with ase.io's writer: a diameter and a role column, momenta of
    unit masses, the forces where given; pbc along y False for a walled frame. ASE prints
    %16.8f: read back, positions are judged from about --tol force=1e-5 on."""
    import ase
    import ase.io
    from ase.calculators.singlepoint import SinglePointCalculator

    n = len(frame["diameters"])
    Lx, Ly = frame["box"]
    at = ase.Atoms(
        "X" * n,
        positions=np.c_[np.asarray(frame["positions"]), np.zeros(n)],
        cell=[Lx, Ly, 1.0],
        pbc=[True, not frame.get("walled", False), False],
    )
    at.set_masses(np.ones(n))
    v = frame.get("velocities")
    if v is not None:
        at.set_velocities(np.c_[np.asarray(v), np.zeros(n)])
    at.arrays["diameter"] = np.asarray(frame["diameters"], dtype=float)
    at.arrays["role"] = np.array(_role_names(frame))
    at.info["step"] = int(frame.get("step", 0))
    if frame.get("fx") is not None:
        at.calc = SinglePointCalculator(at, forces=np.c_[frame["fx"], frame["fy"], np.zeros(n)])
    ase.io.write(str(path), at, format="extxyz")


def write(path, frame):
    """A frame as a .gsd or an extended-XYZ (.xyz, .extxyz) file, by its name."""
    s = str(path)
    if s.endswith(".gsd"):
        return write_gsd(path, frame)
    if s.endswith(".xyz") or s.endswith(".extxyz"):
        return write_extxyz(path, frame)
    raise BadInput(f"{path}: not a .gsd or .xyz file")
