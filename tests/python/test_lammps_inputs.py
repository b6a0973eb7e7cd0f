"""granshear.lammps.inputs: every LAMMPS input writer against stored expected text
(tests/python/expected/lammps/*.in), written from the committed golden states, plus the writers'
refusals; with LAMMPS present, the inputs also run.

The expected files are regenerated (after a deliberate change of a writer, and reviewed as a
diff) by running this file with GRANSHEAR_REGENERATE_EXPECTED=1:
    GRANSHEAR_REGENERATE_EXPECTED=1 PYTHONPATH=build/python python3 -m pytest -q \
        tests/python/test_lammps_inputs.py
"""

import os
import shutil
import subprocess
import sys

import pytest

from granshear.facts import type_roles
from granshear.lammps import golden as G
from granshear.lammps import inputs
from granshear.lammps.data import DUMP_STATE, box_of, read_data
from granshear.lammps.runner import run_input
from granshear.scenes import full_scene

HERE = os.path.dirname(os.path.abspath(__file__))
EXPECTED = os.path.join(HERE, "expected", "lammps")
GOLDEN = os.path.join(HERE, "..", "golden")
REGENERATE = os.environ.get("GRANSHEAR_REGENERATE_EXPECTED") == "1"
B, EPS = 0.0375, 1.0


@pytest.fixture
def golden(monkeypatch):
    """The golden states' directory as the working directory: inputs name their data files
    relatively (read_data walled.data), so the expected text is the same in every checkout."""
    monkeypatch.chdir(GOLDEN)


def expect(name, text):
    """`text` is the stored expected/lammps/`name` (rewritten instead when regenerating)."""
    path = os.path.join(EXPECTED, name)
    if REGENERATE:
        os.makedirs(EXPECTED, exist_ok=True)
        with open(path, "w") as f:
            f.write(text)
    with open(path) as f:
        assert text == f.read(), f"{name} differs from the writer's output"


def writers():
    """(expected file, the writer's text) of every writer and variant, in the golden directory."""
    shear = dict(dt=0.05, steps=200, rate=1e-3, stress=4e-4, damping=B, epsilon=EPS)
    bulk = [("bulk", 1, "bulk.dump", ["y", "vx", "vy"])]
    default = full_scene({})
    periodic = full_scene({"packing": {"walls": False}, "shear": {"mode": "none"}})
    return {
        "pair_setup_periodic.in": inputs.pair_setup("quenched_085.data", B, EPS),
        "pair_setup_walled.in": inputs.pair_setup("walled.data", B, EPS),
        "periodic_nve.in": inputs.periodic_nve(
            "quenched_085.data",
            dt=0.05,
            steps=100,
            damping=B,
            epsilon=EPS,
            thermo=0,
            dumps=[("all", 10, "trajectory.dump", DUMP_STATE)],
            final_dump=("final.dump", ["x", "y", "vx", "vy"]),
        ),
        "periodic_nve_default_thermo.in": inputs.periodic_nve(
            "quenched_085.data", dt=0.04, steps=2000, damping=0.05, epsilon=2.0
        ),
        "walled_shear_velocity.in": inputs.walled_shear(
            "walled.data", mode="velocity", dumps=bulk, **shear
        ),
        "walled_shear_force.in": inputs.walled_shear("walled.data", mode="force", every=7, **shear),
        "walled_shear_profile.in": inputs.walled_shear(
            "walled.data", mode="velocity", every=10, profile_bins=7, **shear
        ),
        "state_forces_periodic.in": inputs.state_forces(
            "quenched_085.data", damping=B, epsilon=EPS, dump="forces.dump"
        ),
        "state_forces_walled.in": inputs.state_forces(
            "walled.data", damping=B, epsilon=EPS, dump="forces.dump"
        ),
        "harmonic.in": inputs.harmonic_input(
            "quenched_085.data", "harmonic.table", 5, ["run 0", 'print "ENERGY $(pe)"']
        ),
        "harmonic.table": inputs.harmonic_table([1.0, 1.2], 5, 1.0),
        "read_back.in": inputs.read_back("walled.data", "walled.dump", ["diameter", "mass"]),
        "scene_walled.in": inputs.scene_input(default, "walled.data", 20000, "default"),
        "scene_periodic.in": inputs.scene_input(periodic, "quenched_085.data", 123, "periodic"),
    }


def test_writers_give_the_expected_text(golden):
    for name, text in writers().items():
        expect(name, text)


def test_every_lammps_scene_checks_its_list_every_step(golden):
    # LAMMPS 29 Sep 2021 waits 10 steps after a build before it checks: stale lists in fast scenes.
    for name, text in writers().items():
        if "neighbor 0.3 bin" in text:
            assert inputs.NEIGHBOUR_CHECK in text.splitlines(), name
    assert inputs.NEIGHBOUR_CHECK == "neigh_modify delay 0 every 1 check yes"


def test_every_expected_file_has_a_writer(golden):
    assert sorted(os.listdir(EXPECTED)) == sorted(writers())


def test_walled_inputs_name_granshears_roles(golden):
    """Groups and exclusions come from granshear.facts: bulk 1 2, bottom 3 4, top 5 6."""
    text = inputs.state_forces("walled.data", damping=B, epsilon=EPS, dump="f.dump")
    for line in ("group bulk type 1 2", "group bottom type 3 4", "group top type 5 6"):
        assert line in text
    setup = inputs.pair_setup("walled.data", B, EPS)
    excluded = [ln for ln in setup.splitlines() if ln.startswith("neigh_modify exclude")]
    assert len(excluded) == 10  # every pair of the four boundary types, I <= J
    assert "neigh_modify exclude type 1" not in setup


def test_force_mode_spreads_the_force_over_the_top(golden):
    text = inputs.walled_shear(
        "walled.data", mode="force", dt=0.05, steps=1, rate=0, stress=1.0, damping=B, epsilon=EPS
    )
    line = next(ln for ln in text.splitlines() if "aveforce" in ln)
    per_atom = float(line.split()[4])
    lx, _ = box_of("walled.data")
    top = type_roles()["top"]
    ntop = sum(1 for w in read_data("walled.data").atoms.values() if int(w[1]) in top)
    assert per_atom == pytest.approx(lx / ntop)
    assert inputs.top_count(read_data("walled.data").atoms) == ntop > 0


def test_golden_counts_the_top_as_walled_shear_does():
    """The golden shear JSON's N_top is inputs.top_count, the count walled_shear divides the force
    by (golden.py kept a copy of it)."""
    assert G.top_count is inputs.top_count
    assert 'type_roles()["top"]' not in open(G.__file__).read()


def test_refusals(golden):
    with pytest.raises(ValueError, match="shear mode 'sideways'"):
        inputs.walled_shear(
            "walled.data",
            mode="sideways",
            dt=0.05,
            steps=1,
            rate=1,
            stress=1,
            damping=B,
            epsilon=EPS,
        )
    scene = full_scene({"shear": {"linear_profile": True}})
    with pytest.raises(ValueError, match="linear_profile = true has no LAMMPS equivalent"):
        inputs.scene_input(scene, "walled.data", 10, "s.toml")


def test_table_sigmas(golden):
    assert inputs.table_sigmas("quenched_085.data") == {
        (1, 1): 1.0,
        (1, 2): pytest.approx(1.2),
        (2, 2): pytest.approx(1.4),
    }


def test_harmonic_table_is_exact():
    lines = inputs.harmonic_table([2.0], 4, 3.0).split("\n")
    assert lines[1:3] == ["S2.000000", "N 4"]
    k, r, v, f = lines[4].split()
    assert (k, float(r), float(v), float(f)) == ("1", 0.5, 1.5 * 0.75**2, 3.0 * 0.75 / 2.0)
    assert lines[7].split()[2:] == ["0", "0"]  # at contact


def test_the_inputs_run_in_lammps(lmp, tmp_path, monkeypatch):
    """Every input LAMMPS can run alone runs (screen banner, no ERROR)."""
    for name in ("walled.data", "quenched_085.data"):
        shutil.copy(os.path.join(GOLDEN, name), tmp_path)
    monkeypatch.chdir(tmp_path)
    texts = writers()
    for name in (
        "periodic_nve.in",
        "walled_shear_velocity.in",
        "walled_shear_force.in",
        "walled_shear_profile.in",
        "state_forces_periodic.in",
        "state_forces_walled.in",
        "scene_periodic.in",
        "scene_walled.in",
        "read_back.in",
    ):
        text = texts[name].replace("run 20000", "run 20").replace("run 2000", "run 20")
        assert "LAMMPS (" in run_input(lmp, text, str(tmp_path), name)


TO_LAMMPS = os.path.join(HERE, "..", "..", "validation", "lammps", "to_lammps.py")


def test_to_lammps_bad_input_is_one_line_and_exit_2(program, tmp_path):
    """to_lammps.py on a missing scene or packing, a refused scene or an unwritable OUT: exit 2
    (was 1, from sys.exit(message)), one line naming the command and the file, nothing written."""
    scene, data = tmp_path / "s.toml", tmp_path / "p.data"
    scene.write_text("[packing]\nN0 = 64\n")
    subprocess.run(
        [program, "prepare", str(scene), "-o", str(data)], check=True, capture_output=True
    )
    (tmp_path / "bad.toml").write_text("[packing]\nN0 = 1\n")
    out = tmp_path / "o.in"
    cases = [
        ("none.toml", "p.data", "o.in", "none.toml: No such file or directory"),
        ("s.toml", "none.data", "o.in", "none.data"),
        ("bad.toml", "p.data", "o.in", "bad.toml: [packing] N0 = 1 is out of range"),
        ("s.toml", "p.data", "no/o.in", "no/o.in: cannot write: No such file or directory"),
    ]
    for s, d, o, want in cases:
        cmd = [sys.executable, TO_LAMMPS, program, s, d, o]
        r = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True)
        assert r.returncode == 2, (cmd, r.stderr)
        assert r.stderr.startswith("to_lammps.py: ") and want in r.stderr, r.stderr
        assert len(r.stderr.splitlines()) == 1 and "Traceback" not in r.stderr
        assert not out.exists() and not (tmp_path / "no").exists()
        assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]
    r = subprocess.run(
        [sys.executable, TO_LAMMPS, program, "s.toml", "p.data", "o.in"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert "pair_style granular" in out.read_text()
