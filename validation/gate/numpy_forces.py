#!/usr/bin/python3
"""A user's own force code, gated on granshear (README "Quick start"): MODEL.md §1's law in 40 lines
of numpy, O(N²). With --bug (or bug=True) the small-large spring constant is the geometric mean
of the like pairs', the mistake of a LAMMPS input without `pair_coeff 1 2`.
A STATE that cannot be read or is not such a data file, or a FORCES it cannot write, is one line
naming the file and exit 2.
usage: numpy_forces.py STATE.data FORCES.csv [--bug]"""
import argparse
import sys

import numpy as np


# A user's own code, standalone: eps and b are the default scene's as MODEL.md §1 states them.
def forces(pos, diam, vel, box, walled=False, roles=None, eps=1.0, b=0.0375, bug=False):
    """Per-disk forces (fx, fy) of 2D disks: F = k (σ_ij − r) − b v_n along r̂_ij for r < σ_ij,
    k = ε/σ_ij²; boundary-boundary pairs (roles != 0 on both) do not interact."""
    d = pos[:, None, :] - pos[None, :, :]
    d[..., 0] -= box[0] * np.round(d[..., 0] / box[0])
    if not walled:
        d[..., 1] -= box[1] * np.round(d[..., 1] / box[1])
    r = np.hypot(d[..., 0], d[..., 1])
    sigma = 0.5 * (diam[:, None] + diam[None, :])
    k = eps / sigma**2
    if bug:
        k = np.where(diam[:, None] != diam[None, :], eps / (diam[:, None] * diam[None, :]), k)
    boundary = np.zeros(len(diam), bool) if roles is None else np.asarray(roles) != 0
    touch = (r < sigma) & (r > 0) & ~(boundary[:, None] & boundary[None, :])
    rr = np.where(touch, r, 1.0)
    vn = np.einsum("ijk,ijk->ij", vel[:, None, :] - vel[None, :, :], d) / rr
    f = np.where(touch, k * (sigma - r) - b * vn, 0.0) / rr
    return (f * d[..., 0]).sum(axis=1), (f * d[..., 1]).sum(axis=1)


def read_data(path):
    """A granshear (LAMMPS atom_style sphere) data file: ids, types, diameters, positions and
    velocities in id order, the box (Lx, Ly) and whether it is walled (ylo < 0: MODEL.md §2b)."""
    lines = open(path).read().splitlines()
    lo = {ln.split()[2]: [float(x) for x in ln.split()[:2]] for ln in lines if ln.endswith("hi")}
    n = int(lines[2].split()[0])
    a = lines.index("Atoms # sphere") + 2
    atoms = np.array([ln.split()[:6] for ln in lines[a : a + n]], float)
    v = lines.index("Velocities") + 2
    vel = np.array([ln.split()[:3] for ln in lines[v : v + n]], float)
    atoms, vel = atoms[np.argsort(atoms[:, 0])], vel[np.argsort(vel[:, 0])]
    (xlo, xhi), (ylo, yhi) = lo["xlo"], lo["ylo"]
    walled = ylo < 0
    pos = atoms[:, 4:6] - [xlo, 0.0 if walled else ylo]
    box = (xhi - xlo, yhi + ylo if walled else yhi - ylo)  # walled: L_y = yhi − h, h = −ylo
    return (
        atoms[:, 0].astype(int),
        atoms[:, 1].astype(int),
        atoms[:, 2],
        pos,
        vel[:, 1:],
        box,
        walled,
    )


def refuse(message):
    """One line naming the file, and exit 2 (bad input)."""
    sys.stderr.write(f"numpy_forces.py: {message}\n")
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("state", help="the data file to evaluate (granshear test-state writes one)")
    ap.add_argument("forces", help="the CSV to write: id,fx,fy at 17 digits")
    ap.add_argument("--bug", action="store_true", help="plant the geometric-mean k")
    a = ap.parse_args()
    try:
        ids, types, diam, pos, vel, box, walled = read_data(a.state)
    except OSError as e:
        refuse(f"{a.state}: cannot read: {e.strerror or e}")
    except (ValueError, IndexError, KeyError) as e:
        refuse(f"{a.state}: not a granshear data file ({type(e).__name__}: {e})")
    # A user's own code, standalone (no granshear import): it knows the data-file convention of
    # MODEL.md §2b, types 3-6 boundary disks, as any code reading these files must.
    roles = np.where(types >= 3, 1, 0)
    fx, fy = forces(pos, diam, vel, box, walled, roles, bug=a.bug)
    text = "id,fx,fy\n" + "".join(f"{i},{x:.17g},{y:.17g}\n" for i, x, y in zip(ids, fx, fy))
    try:
        with open(a.forces, "w") as f:
            f.write(text)
    except OSError as e:
        refuse(f"{a.forces}: cannot write: {e.strerror or e}")


if __name__ == "__main__":
    main()
