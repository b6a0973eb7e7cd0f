"""The package's shared modules: granshear.files (whole-file writes, the one mean_se),
granshear.scenes (scenes from dicts checked by granshear's own parser, its plan) and
granshear.facts (what the C++ states: type roles, output columns), each against the command."""

import json
import math
import os
import stat
import subprocess
import tomllib

import pytest
from hypothesis import given, strategies as st

import granshear
from granshear import facts, files, scenes

GRANSHEAR = os.environ.get("GRANSHEAR", "granshear")


def command(*args):
    return subprocess.run([GRANSHEAR, *args], capture_output=True, text=True, check=True).stdout


# ---- files ----


def test_atomic_write_replaces_whole_file_with_umask_mode(tmp_path):
    p = tmp_path / "t.txt"
    p.write_text("old")
    files.atomic_write(str(p), "new text")
    assert p.read_text() == "new text"
    files.atomic_write(str(p), b"\x00bytes")
    assert p.read_bytes() == b"\x00bytes"
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask
    assert [q.name for q in tmp_path.iterdir()] == ["t.txt"]  # no temporary left


def test_atomic_write_failure_leaves_old_file_and_no_temporary(tmp_path):
    p = tmp_path / "t.txt"
    p.write_text("old")
    with pytest.raises(TypeError):
        files.atomic_write(str(p), 12345)  # neither str nor bytes: refused before anything moves
    assert p.read_text() == "old"
    assert [q.name for q in tmp_path.iterdir()] == ["t.txt"]
    with pytest.raises(FileNotFoundError):
        files.atomic_write(str(tmp_path / "missing" / "t.txt"), "x")


def test_atomic_write_into_a_directory_path_removes_its_temporary(tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    (d / "f").write_text("keep")
    with pytest.raises(OSError):
        files.atomic_write(str(d), "x")  # a directory cannot be replaced by a file
    assert sorted(q.name for q in tmp_path.iterdir()) == ["d"]


def test_atomic_write_json_and_sha256(tmp_path):
    p = tmp_path / "a.json"
    files.atomic_write_json(str(p), {"a": [1, 2]})
    assert p.read_text().endswith("\n") and json.loads(p.read_text()) == {"a": [1, 2]}
    # sha256 of a file bigger than one read piece equals hashlib's of its bytes
    big = tmp_path / "big"
    big.write_bytes(b"x" * ((1 << 20) + 17))
    import hashlib

    assert files.sha256_file(str(big)) == hashlib.sha256(big.read_bytes()).hexdigest()


def test_mean_se_edge_cases():
    assert files.mean_se([]) == (None, None)
    assert files.mean_se([2.5]) == (2.5, None)
    m, se = files.mean_se([1.0, 2.0, 3.0])
    assert m == 2.0 and se == pytest.approx(1.0 / math.sqrt(3.0))
    for bad in (math.nan, math.inf):
        with pytest.raises(ValueError, match="not a finite"):
            files.mean_se([1.0, bad])


@given(st.lists(st.floats(-1e6, 1e6), min_size=2, max_size=40), st.floats(0.5, 4.0))
def test_mean_se_is_order_free_and_scales(values, c):
    m, se = files.mean_se(values)
    m2, se2 = files.mean_se(list(reversed(values)))
    assert m2 == pytest.approx(m, abs=1e-9) and se2 == pytest.approx(se, abs=1e-9)
    ms, ses = files.mean_se([c * v for v in values])
    assert ms == pytest.approx(c * m, rel=1e-9, abs=1e-6)
    assert ses == pytest.approx(c * se, rel=1e-6, abs=1e-6)


# ---- scenes ----


def test_scene_text_checked_by_granshears_parser(tmp_path):
    text = scenes.scene_text({"packing": {"N0": 64}, "run": {"strain": 0.1}, "shear": {}})
    assert tomllib.loads(text) == {"packing": {"N0": 64}, "run": {"strain": 0.1}}
    with pytest.raises(granshear.BadInput, match="bogus"):
        scenes.scene_text({"packing": {"bogus": 1}}, "mine.toml")
    with pytest.raises(granshear.BadInput, match=r"mine\.toml.*phi"):
        scenes.scene_text({"packing": {"phi": -1.0}}, "mine.toml")
    # granshear's rules for the whole scene, as `scene` and `run` apply them: N0 = 2 is within
    # [packing] N0's range but too small a box for the engine
    with pytest.raises(granshear.BadInput, match="N0 >= 9"):
        scenes.scene_text({"packing": {"N0": 2}})
    with pytest.raises(TypeError, match="table"):
        scenes.scene_text({"packing": 3})
    p = tmp_path / "s.toml"
    assert scenes.write_scene(str(p), {"packing": {"N0": 64}}) == p.read_text()


def test_full_scene_is_the_commands(tmp_path):
    p = tmp_path / "s.toml"
    scenes.write_scene(str(p), {"packing": {"N0": 64}})
    assert scenes.full_scene({"packing": {"N0": 64}}) == tomllib.loads(command("scene", str(p)))
    assert scenes.full_scene(p.read_text()) == scenes.full_scene({"packing": {"N0": 64}})


def test_schema_is_the_commands():
    assert scenes.schema() == json.loads(command("scene", "--schema"))


def test_plan_is_the_commands(tmp_path):
    scene = {"packing": {"N0": 64}, "run": {"strain": 0.05, "dt": 0.05}, "shear": {"rate": 1e-3}}
    scenes.write_scene(str(tmp_path / "s.toml"), scene)
    p = scenes.plan(scene)
    # `granshear run` prints the same plan before any work: "<disks> disks, <steps> steps ..."
    r = subprocess.run(
        [GRANSHEAR, "run", str(tmp_path / "s.toml"), "-o", str(tmp_path / "run")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[0].startswith(f"plan: {p['disks']} disks, {p['steps']} steps")
    assert p["steps"] == math.ceil(0.05 * p["Ly"] / (1e-3 * p["Ly"] * 0.05))
    assert p["dt_bound"] > 0.05 and not p["unstable_dt"]
    # from a packing file: its own box and disks
    packing = str(tmp_path / "run" / "packing.data")
    q = scenes.plan(scene, packing=packing)
    assert q["disks"] == p["disks"] and q["quench_seconds"] == 0.0
    with pytest.raises(granshear.BadInput, match="rate"):
        scenes.plan({"packing": {"N0": 64}, "shear": {"rate": 1e3}})
    with pytest.raises(granshear.BadInput):
        scenes.plan(scene, packing=str(tmp_path / "missing.data"))


# ---- facts ----


def test_type_roles():
    assert facts.type_roles() == {"bulk": [1, 2], "bottom": [3, 4], "top": [5, 6]}
    assert [facts.role_of_type(t) for t in range(1, 7)] == ["bulk"] * 2 + ["bottom"] * 2 + [
        "top"
    ] * 2
    with pytest.raises(ValueError, match="type 7"):
        facts.role_of_type(7)


def test_outputs_and_columns_are_the_commands():
    assert facts.outputs() == json.loads(command("outputs"))
    rows = json.loads(command("outputs"))
    ts = [r["name"] for r in rows if r["file"] == "timeseries.csv"]
    assert facts.columns("timeseries.csv") == ts and ts[0] == "step"
    assert facts.summary_keys() == [r["name"] for r in rows if r["file"] == "summary.json"]
    with pytest.raises(ValueError, match="not a run output"):
        facts.columns("nope.csv")
