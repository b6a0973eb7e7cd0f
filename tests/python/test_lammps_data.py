"""granshear.lammps.data: granshear data files, LAMMPS dumps and thermo output read and
written, on small synthetic files (and the committed golden states)."""

import math
import os
import statistics

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granshear.facts import type_roles
from granshear.lammps import data as D

GOLDEN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "golden")
TITLE = "LAMMPS data file: granshear 0.1.0 N0 3 Lx 10 Ly 8 h 0 phi 0.1 seed 1 walls 0 mass1 1"


def periodic_file(path, rows, vel=None, title=TITLE):
    """A periodic file of `rows` (id, type, d, x, y) at rest unless `vel` {id: (vx, vy)}."""
    atoms = [
        [str(i), str(t), repr(d), "1.9", repr(x), repr(y), "0", "0", "0", "0"]
        for i, t, d, x, y in rows
    ]
    v = [(r[0], *(vel or {}).get(r[0], (0.0, 0.0))) for r in rows]
    D.write_packing(path, title, 10.0, 8.0, 2, atoms, v)
    return path


@pytest.fixture
def three(tmp_path):
    rows = [(1, 1, 1.0, 1.0, 2.0), (2, 2, 1.4, 3.0, 4.0), (3, 1, 1.0, 9.5, 7.5)]
    return periodic_file(str(tmp_path / "three.data"), rows, {2: (0.5, -0.25)})


def test_read_data(three):
    d = D.read_data(three)
    assert d.lines[0] == TITLE
    assert list(d.atoms) == [1, 2, 3]
    assert d.atoms[2][:2] == ["2", "2"]
    assert d.velocities[2][1:3] == ["0.5", "-0.25"]
    assert D.box_of(three) == (10.0, 8.0)
    assert not D.is_walled(three)
    assert D.natoms_of(three) == 3
    assert D.diameters_by_type(d.atoms) == {1: 1.0, 2: 1.4}
    assert D.frame_of(d)[2] == [3.0, 4.0, 0, 0, 0.5, -0.25]


def test_comments_and_missing_velocities(tmp_path):
    p = tmp_path / "c.data"
    p.write_text(
        TITLE + "\n\n1 atoms\n1 atom types\n\nAtoms # sphere\n\n"
        "1 1 1 1.9 0.5 0.5 0 0 0 0 # a comment\n"
    )
    d = D.read_data(str(p))
    assert list(d.atoms) == [1] and d.velocities == {}
    assert D.frame_of(d)[1] == [0.5, 0.5, 0, 0, 0.0, 0.0]


def test_title_errors(tmp_path):
    with pytest.raises(ValueError, match="no 'Lz'"):
        D.title_value(TITLE.split(), "Lz")
    p = tmp_path / "x.data"
    p.write_text("nothing here\n")
    with pytest.raises(ValueError, match="no atoms count"):
        D.natoms_of(str(p))
    assert D.title_with(["a", "N0", "3", "Lx", "1"], N0=12, Lx="2.5") == "a N0 12 Lx 2.5"


def test_golden_walled_file():
    path = os.path.join(GOLDEN, "walled.data")
    assert D.is_walled(path)
    d = D.read_data(path)
    roles = D.roles_by_type()
    assert {roles[int(w[1])] for w in d.atoms.values()} == {"bulk", "bottom", "top"}
    assert roles == {t: r for r, ts in type_roles().items() for t in ts}


def test_write_state_round_trip(three, tmp_path):
    frame = {
        1: [0.1, 0.2, 1, -1, 1e-3, 2e-3],
        2: [1 / 3, 2 / 3, 0, 2, -0.5, 0.25],
        3: [9.0, 7.0, 0, 0, 0.0, 0.0],
    }
    out = str(tmp_path / "s.data")
    D.write_state(three, frame, out)
    assert D.frame_of(D.read_data(out)) == frame
    # Every other line is kept: the header, the types, diameters and densities.
    a, b = D.read_data(three), D.read_data(out)
    assert a.lines[:11] == b.lines[:11]
    assert [w[:4] for w in a.atoms.values()] == [w[:4] for w in b.atoms.values()]


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=12, max_size=12))
def test_write_state_keeps_every_double(tmp_path_factory, values):
    d = tmp_path_factory.mktemp("w")
    src = periodic_file(str(d / "a.data"), [(1, 1, 1.0, 1.0, 1.0), (2, 2, 1.4, 2.0, 2.0)])
    frame = {1: values[0:2] + [0, 0] + values[2:4], 2: values[6:8] + [3, -2] + values[8:10]}
    D.write_state(src, frame, str(d / "b.data"))
    assert D.frame_of(D.read_data(str(d / "b.data"))) == frame


def test_with_velocities(tmp_path):
    src = os.path.join(GOLDEN, "walled.data")
    out = str(tmp_path / "v.data")
    D.with_velocities(src, out, 0.2, seed=3, top_u=0.7)
    d = D.read_data(out)
    role = D.roles_by_type()
    by = {"bulk": [], "bottom": [], "top": []}
    for i, w in d.atoms.items():
        by[role[int(w[1])]].append(tuple(float(x) for x in d.velocities[i][1:3]))
    assert set(by["top"]) == {(0.7, 0.0)} and set(by["bottom"]) == {(0.0, 0.0)}
    comps = [c for v in by["bulk"] for c in v]
    assert statistics.pstdev(comps) == pytest.approx(0.2, rel=0.3)
    # Seeded: the same file twice; positions untouched.
    D.with_velocities(src, str(tmp_path / "w.data"), 0.2, seed=3, top_u=0.7)
    assert (tmp_path / "w.data").read_text() == (tmp_path / "v.data").read_text()
    assert [w[4:6] for w in d.atoms.values()] == [w[4:6] for w in D.read_data(src).atoms.values()]


def test_tile(three, tmp_path):
    out = str(tmp_path / "t.data")
    D.tile(three, 2, out)
    d = D.read_data(out)
    assert D.natoms_of(out) == 12 and list(d.atoms) == list(range(1, 13))
    assert D.box_of(out) == (20.0, 16.0)
    title = d.lines[0].split()
    assert D.title_value(title, "N0") == "12"
    src = D.read_data(three).atoms
    for copy in range(4):
        a, b = copy % 2, copy // 2
        for i, w in src.items():
            t = d.atoms[copy * 3 + i]
            assert t[1:4] == w[1:4]
            assert float(t[4]) == float(w[4]) + a * 10.0
            assert float(t[5]) == float(w[5]) + b * 8.0
    assert all(v[1:3] == ["0.0", "0.0"] for v in d.velocities.values())


def test_two_disks(tmp_path):
    out = str(tmp_path / "p.data")
    sig = D.two_disks(os.path.join(GOLDEN, "quenched_085.data"), 0.25, out)
    assert sig == pytest.approx(1.2)
    d = D.read_data(out)
    assert [w[1] for w in d.atoms.values()] == [str(t) for t in type_roles()["bulk"]]
    (x1, y1), (x2, y2) = [(float(w[4]), float(w[5])) for w in d.atoms.values()]
    assert (x2 - x1, y2 - y1) == (pytest.approx(0.9), 0.0)
    assert D.box_of(out) == (10.0, 10.0)


def dump_frame(step, cols, rows):
    head = [
        "ITEM: TIMESTEP",
        str(step),
        "ITEM: NUMBER OF ATOMS",
        str(len(rows)),
        "ITEM: BOX BOUNDS pp pp pp",
        "0 10",
        "0 10",
        "-0.5 0.5",
        "ITEM: ATOMS id " + " ".join(cols),
    ]
    return head + [" ".join(map(str, r)) for r in rows]


def test_read_dump(tmp_path):
    p = tmp_path / "d.dump"
    lines = dump_frame(0, ["fx", "fy"], [(2, 0.5, 1), (1, -1, 2e-3)])
    lines += dump_frame(10, ["fx", "fy"], [(1, 3, 4), (2, 5, 6)])
    p.write_text("\n".join(lines) + "\n")
    frames = D.read_dump(str(p), ["fx", "fy"])
    assert frames == {0: {2: [0.5, 1.0], 1: [-1.0, 2e-3]}, 10: {1: [3.0, 4.0], 2: [5.0, 6.0]}}
    with pytest.raises(ValueError, match="expected id x y"):
        D.read_dump(str(p), ["x", "y"])


THERMO = """LAMMPS (29 Sep 2021 - Update 2)
Step Temp c_x
       0   0.5  1e-3
     100   0.25 -2
Loop time of 0.125 on 1 procs for 100 steps with 3 atoms
Step c_x
     100  7
     150  8
Loop time of 0.5 on 1 procs for 50 steps with 3 atoms
WARNING: a line that is not a row
"""


def test_thermo_of():
    rows, seconds = D.thermo_of(THERMO)
    assert rows == {0: [0.5, 1e-3], 100: [7.0], 150: [8.0]}
    assert seconds == 0.5
    rows, seconds = D.thermo_of("no rows\n")
    assert rows == {} and math.isnan(seconds)
