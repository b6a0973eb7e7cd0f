"""granshear from Python: the engines and the gate (`granshear check`) in process.

    import granshear
    f = granshear.forces(positions, diameters, box=(Lx, Ly))          # numpy arrays in
    v = granshear.check("run.dump", half_step_dt=0.05)                 # the command's inputs
    v = granshear.check(frames=[dict(positions=..., diameters=..., box=(Lx, Ly), fx=..., fy=...)])
    v.verdict, v.exit_code, v.table, v.json                            # as `granshear check`

Units and signs are the command's (MODEL.md §1 and §4): lengths in small diameters σ, forces in
ε/σ, r_ij = r_i − r_j, virial W_ab = Σ_pairs r_a F_b. Roles are "bulk", "bottom", "top" (or 0, 1,
2). Bad arrays raise ValueError (granshear.BadInput) naming the array, the index and the rule.

The package's modules: `testing` (pytest helpers), `formats` (GSD and extended XYZ), `files`
(whole-file writes, mean_se), `scenes` (scene files checked by granshear's parser, run plans),
`facts` (type roles, output columns as the C++ states them), `lammps` (the LAMMPS oracle: inputs,
runs, comparisons, the speed benchmark) and `paper` (the paper's studies: specs, tasks, records,
estimators, reports). The commands in validation/ are thin main()s over them.
"""

from dataclasses import dataclass
import json as _json

import numpy as np

from . import _core

__all__ = ["BadInput", "Verdict", "check", "forces", "version"]

BadInput = _core.BadInput
version = _core.version
ROLES = {"bulk": 0, "bottom": 1, "top": 2}


def _roles(roles):
    """Roles as the core's integers (names or 0/1/2), or None."""
    if roles is None:
        return None
    r = np.asarray(roles)
    if r.dtype.kind in "UO":
        bad = [x for x in r.tolist() if x not in ROLES]
        if bad:
            raise BadInput(f"roles: {bad[0]!r} is not a role: allowed {sorted(ROLES)}")
        return np.array([ROLES[x] for x in r.tolist()], dtype=np.int64)
    return r.astype(np.int64)


def _opt(a, dtype=float):
    return None if a is None else np.asarray(a, dtype=dtype)


def forces(
    positions,
    diameters,
    *,
    box,
    walled=False,
    velocities=None,
    roles=None,
    ids=None,
    # The default scene's ε, b, engine and skin, as literals of a public signature (test_bindings
    # holds them to granshear.scenes.full_scene's).
    epsilon=1.0,
    damping=0.0375,
    engine="cells",
    skin=0.3,
):
    """granshear's answer for one state: a dict with fx, fy (numpy, in the input's order),
    energy, virial_all and virial_bulk ({xx, xy, yx, yy}), the wall forces (top/bottom_force_x/y,
    on each wall from the bulk), contacts (per disk), contact_pairs and max_pair_force.
    box = (Lx, Ly); walled: y is not periodic and roles may name boundary disks; engine
    "cells" (fast) or "reference" (O(N²))."""
    Lx, Ly = box
    return _core.forces(
        np.asarray(positions, dtype=float),
        np.asarray(diameters, dtype=float),
        float(Lx),
        float(Ly),
        bool(walled),
        _opt(velocities),
        _roles(roles),
        _opt(ids, np.int64),
        float(epsilon),
        float(damping),
        str(engine),
        float(skin),
    )


@dataclass(frozen=True)
class Verdict:
    """What `granshear check` judged: verdict "agree", "disagree", "not_judged" or "bad_input";
    exit_code 0, 1 or 2 as the command's; the table it prints; its JSON (a dict, with the power
    columns, and json_text: the command's --json file byte for byte) and JUnit XML; error: why
    the input could not be judged ("" otherwise)."""

    exit_code: int
    table: str
    json: dict
    json_text: str
    junit: str
    error: str

    @property
    def verdict(self):
        return self.json["verdict"]

    @property
    def agree(self):
        return self.exit_code == 0

    def __str__(self):
        return self.table


def _verdict(d):
    text = d["json"]
    return Verdict(d["exit_code"], d["table"], _json.loads(text), text, d["junit"], d["error"])


def _tolerances(tol):
    """{"force": 1e-5} or ["force=1e-5"] as the command's --tol items."""
    if isinstance(tol, dict):
        return [f"{k}={v!r}" for k, v in tol.items()]
    return [str(t) for t in tol or ()]


def check(
    state=None,
    scene=None,
    *,
    frames=None,
    forces=None,
    values=None,
    value=(),
    role=(),
    roles_by_y=False,
    half_step_dt=0.0,
    tol=None,
    reference_max=5000,
):
    """Judges another code's answers, as `granshear check` does (the same C++, in process).

    Files: `state` a LAMMPS dump or data file, with the command's options (forces: the CSV of a
    data file; values: a values table; value: ["QUANTITY=[-]COLUMN", ...]; role: ["top=5,6",
    ...]; tol: {"force": 1e-5, ...} or ["force=1e-5", ...]). Or arrays: frames, a list of dicts with positions (N, 2),
    diameters, box (Lx, Ly), and optionally walled, velocities (those the other code's damping
    saw, or with half_step_dt those after the step), roles, ids, step, fx, fy, values
    ({quantity: number}) and round_position / round_velocity / round_force / round_diameter (what storage or
    printing moved them: one number or one per disk; granshear.formats fills them). scene: a scene file (the
    model), default the embedded one. Returns a Verdict; never raises for bad input (the
    Verdict says bad_input, exit code 2)."""
    if (state is None) == (frames is None):
        raise BadInput("check: give a state file or frames, not both and not neither")
    if frames is not None:
        prepared = []
        for f in frames:
            g = dict(f)
            if "roles" in g:
                g["roles"] = _roles(g["roles"])
            prepared.append(g)
        return _verdict(
            _core.check_frames(
                prepared,
                str(scene or ""),
                _tolerances(tol),
                int(reference_max),
                float(half_step_dt),
            )
        )
    return _verdict(
        _core.check_files(
            str(state),
            str(scene or ""),
            str(forces or ""),
            str(values or ""),
            list(value),
            list(role),
            bool(roles_by_y),
            float(half_step_dt),
            _tolerances(tol),
            int(reference_max),
        )
    )
