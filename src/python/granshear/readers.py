"""Other codes' trajectories as granshear.check frames: HOOMD-blue GSD files (python3-gsd) and
extended XYZ as ASE writes it (python3-ase). Each frame becomes a dict of arrays with what
storage or printing moved its numbers (round_position, round_velocity, round_force), so that
check judges precision as it does for LAMMPS dumps.

Roles: a per-particle type name (GSD types, or an extended-XYZ `role` column) of "bulk",
"bottom" or "top", or a `roles` mapping {type name: role}; without either every disk is bulk.
Walled: a GSD box is periodic in every direction unless `walled=True` (then y is open and the
box's Ly is the bulk's); an extended-XYZ frame is walled when its pbc is False along y.
"""

import numpy as np

from . import BadInput

__all__ = ["read", "read_gsd", "read_extxyz"]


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


def _printed(a):
    """What printing with a fixed count of decimals (ASE writes %16.8f) moved each number: the
    fewest decimals (at most 17) that give every value back, as half a unit of the last."""
    a = np.asarray(a, dtype=float)
    for d in range(18):
        if np.all(np.round(a, d) == a):
            return np.full(a.shape, 0.5 * 10.0**-d)
    return 0.5 * np.abs(np.spacing(a))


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
        f = dict(
            positions=pos,
            diameters=d,
            box=(float(cell[0, 0]), float(cell[1, 1])),
            walled=not bool(at.pbc[1]),
            roles=_role_of(names, roles) if ("role" in at.arrays or roles) else None,
            ids=np.arange(1, len(at) + 1),
            step=int(at.info.get("step", k)),
            round_position=_norm(_printed(pos)),
            round_diameter=_printed(d),
        )
        if at.has("momenta"):  # ASE prints momenta; velocities are momenta over masses
            m = at.get_masses()
            v = at.get_velocities()[:, :2]
            f.update(velocities=v, round_velocity=_norm(_printed(at.get_momenta()[:, :2])) / m)
        if at.calc is not None and "forces" in at.calc.results:
            fo = at.get_forces()[:, :2]
            f.update(fx=fo[:, 0], fy=fo[:, 1], round_force=_norm(_printed(fo)))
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
