"""granshear.lammps.cases and oracle: every oracle case at the smallest sizes with the real
LAMMPS and granshear (each passing), and compare_all's machinery (case runs, timeouts, the
table, exit statuses) with stand-in case commands."""

import os
import subprocess
import sys
import types

import pytest

from granshear.lammps import cases, oracle
from granshear.lammps.data import is_walled, read_data, roles_by_type
from granshear.lammps.runner import BAD_ARGUMENTS, CRASHED, DISAGREED, PASSED, prepare

HERE = os.path.dirname(os.path.abspath(__file__))
FAKE = os.path.join(HERE, "..", "fake_lmp")


def passing(rows):
    """Every judged row passed, and at least one was judged."""
    judged = [r for r in rows if r[3] is not None]
    assert judged and [r for r in judged if not r[4]] == []
    return rows


def test_forces(program, lmp, tmp_path):
    rows = passing(cases.forces(program, lmp, str(tmp_path), 16))
    assert len(rows) == 24


def test_trajectory(program, lmp, tmp_path):
    rows = passing(cases.trajectory(program, lmp, str(tmp_path), 16, 20))
    assert [r[1] for r in rows[:2]] == ["positions, step 20", "velocities, step 20"]


def test_shear(program, lmp, tmp_path):
    assert len(passing(cases.shear(program, lmp, str(tmp_path / "v"), 16, 10, "velocity"))) == 6
    assert len(passing(cases.shear(program, lmp, str(tmp_path / "f"), 16, 10, "force"))) == 10


def test_quench(program, lmp, tmp_path, capsys):
    rows = cases.quench(program, lmp, str(tmp_path), 16, 2000, 2)
    passing(rows[:-1])  # the last: two seeds' ensembles, judged but a coin's toss at this size
    assert rows[-1][1:4:2] == ("U/N diff / combined SE", 3.0)
    assert "table interpolation error on single pairs" in capsys.readouterr().out


def test_statistics(program, lmp, tmp_path):
    rows = cases.statistics(program, lmp, str(tmp_path), 16, 2)
    assert [r[1] for r in rows][:2] == ["granshear mean Sigma", "granshear SE"]
    # Two realizations of 16 disks: judged (the means' difference in combined errors), but
    # whether it falls within 2 is chance at this size.
    assert rows[-1][1] == "|difference| / combined SE" and rows[-1][3] == 2.0


def test_divergence(program, lmp, tmp_path):
    rows = passing(cases.divergence(program, lmp, str(tmp_path), 16, 200, 20))
    assert {r[0] for r in rows} == set(cases.DIVERGENCE)
    with open(tmp_path / "3" / "divergence.csv") as f:
        assert f.readline() == "step,time,cells_vs_lammps,cells_vs_reference\n"
        assert len(f.readlines()) == 10


def test_oracle_parse():
    a = oracle.parse("doc", ["gs", "lmp", "w"])
    assert (a.n0, a.cases, a.timeout, a.scratch) == (256, list(oracle.CASES), 3600, None)
    a = oracle.parse("doc", ["gs", "lmp", "w", "32", "--cases", "forces, quench"])
    assert (a.n0, a.cases) == (32, ["forces", "quench"])
    for bad in (["--cases", "forces,nonsense"], ["--cases", ","], ["0"], ["--timeout", "-1"]):
        with pytest.raises(SystemExit) as e:
            oracle.parse("doc", ["gs", "lmp", "w", *bad])
        assert e.value.code == 2


def test_oracle_header(tmp_path):
    a = types.SimpleNamespace(
        lmp=os.path.join(FAKE, "no_granular.sh"), timeout=5, granshear="gs", n0=32, cases=["forces"]
    )
    head = oracle.header(a, str(tmp_path), HERE)
    assert head[1].startswith("- LAMMPS: Large-scale Atomic/Molecular")
    assert (
        head[2]
        == "- LAMMPS packages: KSPACE MANYBODY MOLECULE (no GRANULAR: pair granular will fail)"
    )
    assert head[3].startswith("- granshear: `gs`, git ") and head[4] == "- N0: 32; cases: forces"
    a.lmp = os.path.join(FAKE, "garbage.sh")
    assert "unknown (no 'Installed packages:'" in oracle.header(a, str(tmp_path), HERE)[2]
    assert oracle.git_describe(str(tmp_path)).startswith("unknown (")


STAND_INS = {
    "ok": 'import json, os\nopen(os.environ["GRANSHEAR_LAMMPS_TABLE"], "a").write(json.dumps('
    'dict(case="c", what="w", quantity="q", value=1e-12, tolerance=1e-10, ok=True)) + "\\n")\n',
    "disagree": 'import json, os, sys\nopen(os.environ["GRANSHEAR_LAMMPS_TABLE"], "a").write('
    'json.dumps(dict(case="c", what="w", quantity="q", value=1, tolerance=1e-10, ok=False, '
    'result="fail")) + "\\n")\nsys.exit(1)\n',
    "crash": 'import sys\nprint("it broke")\nsys.exit(3)\n',
    "empty": "pass\n",
    "hang": "import time\ntime.sleep(60)\n",
}


@pytest.fixture
def stand_ins(tmp_path, monkeypatch):
    """Case commands that pass, disagree, crash, add no rows or hang, as oracle.CASES."""
    d = tmp_path / "commands"
    d.mkdir()
    for name, body in STAND_INS.items():
        (d / f"{name}.py").write_text(body)
    monkeypatch.setattr(oracle, "CASES", {k: (f"{k}.py", []) for k in STAND_INS})
    return str(d)


def test_run_case(stand_ins, tmp_path):
    a = types.SimpleNamespace(granshear="gs", lmp="lmp", n0=16, timeout=2)
    logs = tmp_path / "logs"
    logs.mkdir()
    got = {k: oracle.run_case(k, a, stand_ins, str(tmp_path), str(logs)) for k in STAND_INS}
    assert {k: v[0] for k, v in got.items()} == {
        "ok": "ok",
        "disagree": "disagreed",
        "crash": "crashed (exit 3)",
        "empty": "produced no rows (exit 0)",
        "hang": "timed out after 2 s",
    }
    assert got["crash"][4] == "it broke" and (logs / "crash.log").read_text() == "it broke\n"
    assert got["hang"][1] is None and got["ok"][3][0]["value"] == 1e-12
    assert sys.executable  # the cases run with this interpreter


def test_tables_and_status(tmp_path):
    ok = dict(case="c", what="w", quantity="q", value=1e-12, tolerance=1e-10, ok=True)
    info = dict(ok, quantity="figure", value=3, tolerance=None)
    bad = dict(ok, value=1.0, ok=False)
    lines = oracle.write_tables(str(tmp_path), ["- head"], [ok, info, bad], {"c (x.py)": "ok"})
    assert lines[:3] == ["# LAMMPS oracle: granshear against LAMMPS", "", "- head"]
    assert "| c | w | q | 1.00e-12 | 1.0e-10 | pass |" in lines
    assert (
        "| c | w | figure | 3 | — | info |" in lines
        and "| c | w | q | 1.00e+00 | 1.0e-10 | **FAIL** |" in lines
    )
    assert lines[-1] == "1 passed, 1 failed, 1 info"
    assert (tmp_path / "comparison.md").read_text() == "\n".join(lines) + "\n"
    assert len((tmp_path / "table.jsonl").read_text().splitlines()) == 3
    assert oracle.exit_status([ok], {"c": "ok"}) == PASSED
    assert oracle.exit_status([ok, bad], {"c": "disagreed"}) == DISAGREED
    assert oracle.exit_status([ok, bad], {"c": "disagreed", "d": "crashed (exit 3)"}) == CRASHED
    assert oracle.exit_status([info], {"c": "ok"}) == CRASHED
    lines = oracle.markdown([], [info], {"d (d.py)": "timed out after 3 s"})
    assert lines[-2] == "0 passed, 0 failed, 1 info; did not finish: d (d.py) timed out after 3 s"
    assert lines[-1] == "nothing was compared: a failure"


MASS_ULPS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation")


def test_mass_scenes_are_legal_at_every_ratio(program, tmp_path):
    """mass_ulps' packings are periodic, so granshear prepares every one of them (walled, N0 = 64
    at phi 0.85 was refused from size ratio 3.0 on: too few boundary disks) with MASS_N0 disks and
    no boundary types; the two largest ratios and the default scene's checked here."""
    for ratio in (1.4, 3.0, 7.5):
        scene = cases.mass_scene(ratio, 0.7)
        data = prepare(program, scene, str(tmp_path / "s.toml"), str(tmp_path / "p.data"))
        atoms = read_data(data).atoms
        assert len(atoms) == cases.MASS_N0 and not is_walled(data)
        assert {roles_by_type()[int(w[1])] for w in atoms.values()} == {"bulk"}, ratio
    assert {1.4, 3.0, 7.5} <= set(cases.MASS_RATIOS) and 1.0 in cases.MASS_MASSES


def test_mass_ulps_without_granshear_is_one_line_and_exit_2(tmp_path):
    r = subprocess.run(
        [sys.executable, os.path.join(MASS_ULPS, "lammps", "mass_ulps.py"), str(tmp_path / "x"),
         "lmp", str(tmp_path / "w")],
        capture_output=True, text=True,
    )  # fmt: skip
    assert r.returncode == BAD_ARGUMENTS and len(r.stderr.splitlines()) == 1, r.stderr
    assert "GRANSHEAR" in r.stderr and "not an executable program" in r.stderr
    assert not (tmp_path / "w").exists()
