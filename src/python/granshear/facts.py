"""Facts granshear's C++ states, asked of it rather than re-derived: the LAMMPS type of each role
and every output column and summary key (`granshear outputs`)."""

from . import _core


def type_roles():
    """{"bulk": [small, large], "bottom": [...], "top": [...]}: the LAMMPS atom types granshear
    writes (MODEL.md §2b). A disk's size comes from its diameter; the type only says its role and
    whether it is larger than the smallest disk."""
    return {role: list(types) for role, types in _core.type_roles().items()}


def role_of_type(t):
    """The role ("bulk", "bottom" or "top") of a LAMMPS type granshear writes; ValueError names
    the type and the allowed ones otherwise."""
    for role, types in type_roles().items():
        if int(t) in types:
            return role
    raise ValueError(f"type {t!r} is not one granshear writes: allowed {type_roles()}")


def outputs():
    """Every run output as granshear states it: [{"file", "name", "unit", "meaning"}], in the
    schema's order."""
    return [dict(f) for f in _core.outputs()]


def columns(file):
    """The column names of a run file ("timeseries.csv", "profiles.csv", "dump.lammpstrj"), in
    the order granshear writes them; ValueError for a file with none."""
    names = [f["name"] for f in outputs() if f["file"] == file]
    if not names:
        known = sorted({f["file"] for f in outputs()})
        raise ValueError(f"{file!r} is not a run output: allowed {known}")
    return names


def summary_keys():
    """Every key path of summary.json ("geometry.Lx", "means.sigma.error", ...) as granshear
    declares them; a section that may be null ("outcome") is listed beside its keys."""
    return columns("summary.json")
