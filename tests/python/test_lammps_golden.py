"""granshear.lammps.golden: the analytic law on states with known answers, the drift check on
synthetic documents, and, with LAMMPS and granshear, the committed golden data regenerated
(states byte for byte, answers within their stated tolerances)."""

import json
import math
import os
import shutil
import subprocess
import sys

import pytest

from granshear.lammps import golden as G
from granshear.lammps.data import write_packing

GOLDEN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "golden")
TITLE = "LAMMPS data file: granshear 0.1.0 N0 2 Lx 10 Ly 10 h 0 phi 0.1 seed 1 walls 0"


def pair(tmp_path, x2, v2=(0.0, 0.0), types=(1, 2)):
    """Two disks (diameters 1 and 1.4: σ = 1.2) at (1, 5) and (x2, 5), the second moving."""
    atoms = [
        ["1", str(types[0]), "1.0", "1.9", "1.0", "5.0", "0", "0", "0", "0"],
        ["2", str(types[1]), "1.4", "0.7", repr(x2), "5.0", "0", "0", "0", "0"],
    ]
    path = str(tmp_path / "pair.data")
    write_packing(path, TITLE, 10.0, 10.0, 2, atoms, [(1, 0.0, 0.0), (2, *v2)])
    return path


def test_analytic_pair(tmp_path):
    # r = 0.9 < σ = 1.2: overlap 1/4, F on 1 = -(ε/σ)(1/4) - b v_n along r̂_12 = -x.
    a = G.analytic(pair(tmp_path, 1.9, v2=(0.1, 0.0)), eps=2.0, b=0.5)
    mag = (2.0 / 1.2) * 0.25 - 0.5 * 0.1  # r_12 = r_1 - r_2 = -0.9 x: v_12.r̂ = (-0.1)(-1)
    assert a["f"][1] == [pytest.approx(-mag), 0.0] and a["f"][2] == [pytest.approx(mag), 0.0]
    assert a["energy"] == pytest.approx(0.5 * 2.0 * 0.25**2)
    assert (a["pairs"], a["contacts"]) == (1, {1: 1, 2: 1})
    assert a["w_all"] == pytest.approx([-0.9 * -mag, 0.0, 0.0, 0.0]) == a["w_bulk"]
    assert a["walls"] == [0.0] * 4


def test_analytic_periodic_image_and_coincidence(tmp_path):
    a = G.analytic(pair(tmp_path, 9.5), eps=1.0, b=0.0375)  # 1.5 apart through the boundary
    assert a["pairs"] == 0
    a = G.analytic(pair(tmp_path, 10.5), eps=1.0, b=0.0375)  # 0.5 apart through it
    assert a["pairs"] == 1 and a["f"][1][0] > 0
    a = G.analytic(pair(tmp_path, 1.0, v2=(1.0, 0.0)), eps=1.0, b=0.0375)  # r = 0
    assert a["f"] == {1: [0.0, 0.0], 2: [0.0, 0.0]} and a["energy"] == 0.5 and a["pairs"] == 1


def test_analytic_walls(tmp_path):
    """A bulk disk pressed against a top disk: the top's force from the bulk; two boundary
    disks do not interact; the bulk virial counts the bulk-boundary pair half."""
    a = G.analytic(pair(tmp_path, 1.9, types=(1, 6)), eps=1.0, b=0.0)
    f = (1 / 1.2) * 0.25
    assert a["walls"] == [pytest.approx(f), 0.0, 0.0, 0.0]
    assert a["w_bulk"][0] == pytest.approx(0.5 * a["w_all"][0])
    assert G.analytic(pair(tmp_path, 1.9, types=(3, 6)), eps=1.0, b=0.0)["pairs"] == 0


def test_defaults_are_granshears():
    assert G.defaults() == (1.0, 0.0375, 0.05)


def doc(values, tol=1e-12, source="s"):
    return {
        "tolerance": {"q": {"abs": tol, "meaning": "m"}},
        "q": {"source": source, "unit": "u", "values": values},
    }


def test_drift():
    assert G.drift(doc([1.0, 2.0]), doc([1.0, 2.0 + 1e-13]), "f") == ([], False)
    found, changed = G.drift(doc([1.0, 2.0]), doc([1.0, 2.1], source="t"), "f")
    assert changed and len(found) == 1
    assert found[0].startswith("f: q drifted: q.values[1] was 2.0, now 2.1")
    found, _ = G.drift(doc([1.0]), doc([1.0, 2.0]), "f")
    assert found == ["f: q: different shape (1 values, now 2)"]
    found, _ = G.drift(doc([1.0]), doc([math.nan]), "f")
    assert len(found) == 1 and "now nan" in found[0]
    assert G.drift(doc([]), doc([]), "f") == ([], False)


def test_compare_files(tmp_path, capsys):
    for d, v, s in (("old", 1.0, "a"), ("new", 1.0, "b")):
        (tmp_path / d).mkdir()
        (tmp_path / d / "x.json").write_text(json.dumps(doc([v], source=s)))
    assert G.compare(str(tmp_path / "new"), str(tmp_path / "old"), ["x.json"]) == []
    assert "note: x.json: sources changed" in capsys.readouterr().out


def test_coincident_state_without_lammps(tmp_path):
    """The coincident state is the analytic law's alone: its document is the committed one."""
    data = str(tmp_path / "coincident.data")
    shutil.copy(os.path.join(GOLDEN, "coincident.data"), data)
    new = G.state_json("coincident", data, "no-lammps-needed", "LAMMPS (x)", str(tmp_path))
    with open(os.path.join(GOLDEN, "coincident.json")) as f:
        old = json.load(f)
    old.pop("lammps")
    assert new == old


def test_golden_data_regenerate(program, lmp, tmp_path):
    """granshear prepare makes the committed states byte for byte, and LAMMPS's answers on them
    are the committed ones within their tolerances."""
    out, work = tmp_path / "out", tmp_path / "work"
    out.mkdir()
    work.mkdir()
    G.make_states(program, str(out), str(work))
    for name in G.STATES:
        with open(os.path.join(GOLDEN, name + ".data")) as a, open(out / (name + ".data")) as b:
            assert a.read() == b.read(), name
    version = "LAMMPS (29 Sep 2021 - Update 2)"
    docs = {
        n + ".json": G.state_json(n, str(out / (n + ".data")), lmp, version, str(work))
        for n in ("walled", "near_contact")
    }
    docs["trajectory.json"] = G.trajectory_json(
        str(out / "quenched_085.data"), lmp, version, str(work)
    )
    for mode in ("velocity", "force"):
        docs[f"shear_{mode}.json"] = G.shear_json(
            mode, str(out / "walled.data"), lmp, version, str(work)
        )
    for f, d in docs.items():
        with open(os.path.join(GOLDEN, f)) as fh:
            found, _ = G.drift(json.load(fh), d, f)
        assert found == [], f


@pytest.mark.parametrize(
    "extra, want",
    [
        (["--granshear", "none/granshear"], "--granshear 'none/granshear' is not an executable"),
        (["--states-from", "none"], "--states-from 'none' is not a directory"),
        (["--states-from", GOLDEN, "--lmp", "none/lmp"], "--lmp 'none/lmp' is not an executable"),
    ],
)
def test_regenerate_bad_arguments_are_one_line_and_exit_2(tmp_path, extra, want):
    """regenerate.py without its programs or states: one line, exit 2, nothing written (a
    missing granshear was a FileNotFoundError traceback after creating the output directory)."""
    out = tmp_path / "out"
    cmd = [sys.executable, os.path.join(GOLDEN, "regenerate.py"), "-o", str(out), *extra]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith(f"regenerate.py: {want}"), r.stderr
    assert len(r.stderr.splitlines()) == 1 and not out.exists()
