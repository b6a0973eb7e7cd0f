"""granshear.lammps.compare: the comparison commands' command line, crash handling and result
table, and the figures they compute (kinetic stress part, ensembles, distances, growth fits,
ulps) on synthetic data with known answers; with LAMMPS, one state against both engines."""

import json
import math
import os
import shutil
import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granshear.lammps import compare as C
from granshear.lammps.runner import (
    BAD_ARGUMENTS,
    CRASHED,
    DISAGREED,
    PASSED,
    BadArguments,
    LammpsError,
)
from granshear.scenes import full_scene

GOLDEN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "golden")


def executable(tmp_path, name="gs"):
    path = tmp_path / name
    path.write_text("#!/bin/sh\n")
    path.chmod(0o755)
    return str(path)


def test_arguments(capsys, tmp_path):
    extra = [("n0", int, 256, "N0"), ("mode", ["velocity", "force"], "velocity", "shear mode")]
    gs = executable(tmp_path)
    a = C.arguments("doc", extra, [gs, "lmp", "w"])
    assert (a.granshear, a.lmp, a.work, a.n0, a.mode) == (gs, "lmp", "w", 256, "velocity")
    a = C.arguments("doc", extra, [gs, "lmp", "w", "32", "force"])
    assert (a.n0, a.mode) == (32, "force")
    with pytest.raises(SystemExit) as e:
        C.arguments("doc", extra, [gs, "lmp", "w", "32", "sideways"])
    assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        C.arguments("the doc", extra, ["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert "the doc" in out and "exit status:" in out and "velocity or force" in out


def bad_arguments(capsys, argv, extra=(("n0", int, 256, "N0"),)):
    with pytest.raises(SystemExit) as e:
        C.arguments("doc", list(extra), argv)
    assert e.value.code == BAD_ARGUMENTS
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    return err


def test_bad_arguments_are_one_line_and_exit_2(capsys, tmp_path):
    """A missing granshear program and an N0 out of the scene schema's range are bad arguments
    (2, one line naming them), not crashes (3)."""
    err = bad_arguments(capsys, [str(tmp_path / "none"), "lmp", "w"])
    assert "GRANSHEAR" in err and "none" in err and "not an executable program" in err
    err = bad_arguments(capsys, [str(tmp_path), "lmp", "w"])  # a directory
    assert "not an executable program" in err
    gs = executable(tmp_path)
    err = bad_arguments(capsys, [gs, "lmp", "w", "0"])
    assert "N0 = 0 is out of range: allowed integers in [2, 100000000]" in err
    err = bad_arguments(capsys, [gs, "lmp", "w", "-5"])
    assert "N0 = -5" in err
    assert C.arguments("doc", [], [gs, "lmp", "w"]).granshear == gs  # no N0: nothing to check
    assert not (tmp_path / "w").exists()


def test_result_and_counts():
    assert [C.result(None, False), C.result(1e-3, True), C.result(1e-3, False)] == [
        "info",
        "pass",
        "fail",
    ]
    assert C.counts(["pass", "info", "fail", "pass"]) == "2 passed, 1 failed, 1 info"
    assert (C.value_text(None), C.value_text(3), C.value_text(1.5e-9)) == ("-", "3", "1.50e-09")
    assert (C.tolerance_text(None, "—"), C.tolerance_text(1e-10)) == ("—", "1.0e-10")


def finished(rows, monkeypatch, tmp_path):
    table = tmp_path / "t.jsonl"
    monkeypatch.setenv("GRANSHEAR_LAMMPS_TABLE", str(table))
    with pytest.raises(SystemExit) as e:
        C.finish("x case", rows)
    return e.value.code, [json.loads(ln) for ln in table.read_text().splitlines()]


def test_finish(monkeypatch, tmp_path, capsys):
    rows = [
        ("a", "q", 1e-16, 1e-10, True),
        ("a", "figure", 3.0, None, True),
        ("a", "first", None, None, True),
    ]
    code, table = finished(rows, monkeypatch, tmp_path)
    assert code == PASSED
    assert [r["result"] for r in table] == ["pass", "info", "info"]
    assert table[0] == dict(
        case="x case", what="a", quantity="q", value=1e-16, tolerance=1e-10, ok=True, result="pass"
    )
    out = capsys.readouterr().out
    assert "1 passed, 0 failed, 2 info" in out and "x case" in out
    code, _ = finished([("a", "q", 1.0, 1e-10, False)], monkeypatch, tmp_path)
    assert code == DISAGREED
    assert "FAIL" in capsys.readouterr().out
    code, _ = finished([("a", "figure", 3.0, None, True)], monkeypatch, tmp_path)
    assert code == CRASHED
    assert "nothing was compared" in capsys.readouterr().err


def crashed(capsys, fn, *args):
    with pytest.raises(SystemExit) as e:
        C.guarded("case 9", fn, *args)
    assert e.value.code == CRASHED
    return capsys.readouterr().err


def test_guarded(capsys):
    assert C.guarded("case 9", lambda x: x + 1, 1) == 2

    def lammps():
        raise LammpsError("it broke", "last\nlines")

    err = crashed(capsys, lammps)
    assert "case 9: crashed: LAMMPS failed: it broke" in err and "  | lines" in err

    def called():
        raise subprocess.CalledProcessError(5, ["granshear", "run"], "out", "the reason")

    err = crashed(capsys, called)
    assert "granshear run exited 5" in err and "  | outthe reason" in err

    def slow():
        raise subprocess.TimeoutExpired(["lmp"], 3)

    assert "timed out after 3 s" in crashed(capsys, slow)

    def bug():
        raise KeyError("x")

    err = crashed(capsys, bug)
    assert "KeyError: 'x'" in err and "Traceback" in err

    def interrupted():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        C.guarded("case 9", interrupted)

    def refused_by_lmp_or_check():  # exit 2 of what reads no scene is a crash still
        raise subprocess.CalledProcessError(2, ["granshear", "check", "x"], "", "granshear: no")

    assert "granshear check x exited 2" in crashed(capsys, refused_by_lmp_or_check)


def refused(capsys, fn, work=None):
    with pytest.raises(SystemExit) as e:
        C.guarded("case 9", fn, work=work)
    assert e.value.code == BAD_ARGUMENTS
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "Traceback" not in err and "crashed" not in err
    return err


def test_guarded_bad_input_is_exit_2_and_leaves_no_directory(capsys, tmp_path):
    """granshear refusing a scene the arguments give (exit 2 of prepare/run), its BadInput and
    BadArguments are one line and exit 2; the WORKDIR the run created is removed, one that was
    there before is kept."""
    work = tmp_path / "new" / "work"

    def refuse():
        os.makedirs(work / "sub")
        (work / "sub" / "scene.toml").write_text("")
        msg = "granshear: s.toml: [packing] N0 = 2 ... too small for engine: N0 >= 9 here\n"
        raise subprocess.CalledProcessError(2, ["/x/granshear", "prepare", "s.toml"], "", msg)

    err = refused(capsys, refuse, str(work))
    assert err == (
        "case 9: bad input: granshear prepare refused a scene: granshear: s.toml: [packing] "
        "N0 = 2 ... too small for engine: N0 >= 9 here\n"
    )
    assert not (tmp_path / "new").exists()

    def schema():
        full_scene({"packing": {"N0": 1}})

    (tmp_path / "kept").mkdir()
    assert "N0 = 1 is out of range" in refused(capsys, schema, str(tmp_path / "kept"))
    assert (tmp_path / "kept").is_dir()

    def arguments():
        raise BadArguments("no row selected")

    assert refused(capsys, arguments) == "case 9: bad input: no row selected\n"


def test_a_small_n0_is_bad_input_end_to_end(program, capsys, tmp_path):
    """N0 = 2 passes [packing] N0's range but granshear refuses its box (as the scene is written,
    by the rules prepare applies): exit 2, one line, no WORKDIR."""
    with pytest.raises(SystemExit) as e:  # refused with the arguments, before any work
        C.arguments("doc", [("n0", int, 256, "N0")], [program, "lmp", str(tmp_path / "w"), "2"])
    assert e.value.code == BAD_ARGUMENTS
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "N0 = 2" in err and "N0 >= 9 here" in err
    assert not (tmp_path / "w").exists()


def test_kinetic_xy():
    # Two bins of width 1 over L_y = 2: bin 0 has v = (1, 1), (3, 3): means (2, 2), product sum
    # (-1)(-1) + (1)(1) = 2; bin 1 one disk (its own mean: 0); a disk below 0 goes to bin 0.
    frames = {5: {1: [0.5, 1.0, 1.0], 2: [-0.2, 3.0, 3.0], 3: [1.5, 7.0, -4.0]}}
    assert C.kinetic_xy(frames, 2.0, 1.0, 1.0) == {5: pytest.approx(2.0)}
    assert C.kinetic_xy(frames, 2.0, 1.0, 2.5) == {5: pytest.approx(5.0)}  # times the mass
    # One bin when the width exceeds the box; a uniform flow has no kinetic part.
    assert C.kinetic_xy({0: {1: [0.1, 2.0, 0.0], 2: [0.9, 2.0, 0.0]}}, 1.0, 5.0, 1.0) == {0: 0.0}


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0, 9.99), st.floats(-1, 1), st.floats(-1, 1)), min_size=1, max_size=20
    )
)
def test_kinetic_xy_ignores_a_uniform_drift(rows):
    """Adding one velocity to every disk leaves the profile-subtracted part unchanged."""
    a = {0: {i: list(r) for i, r in enumerate(rows)}}
    b = {0: {i: [y, vx + 0.5, vy - 0.25] for i, (y, vx, vy) in enumerate(rows)}}
    assert C.kinetic_xy(a, 10.0, 1.4, 1.0)[0] == pytest.approx(
        C.kinetic_xy(b, 10.0, 1.4, 1.0)[0], abs=1e-9
    )


def test_ensembles():
    mg, sg, ml, sl, diff = C.ensembles([1.0, 2.0, 3.0], [2.0, 3.0, 4.0])
    se = math.sqrt(1 / 3)
    assert (mg, ml) == (2.0, 3.0) and sg == pytest.approx(se) and sl == pytest.approx(se)
    assert diff == pytest.approx(1 / math.hypot(se, se))
    assert C.ensembles([1.0], [2.0, 3.0])[4] is None  # one value: its error cannot be stated
    assert C.ensembles([], [])[:4] == (None, None, None, None)
    assert C.ensembles([1.0, 1.0], [1.0, 1.0])[4] == 0.0
    assert C.ensembles([1.0, 1.0], [2.0, 2.0])[4] == math.inf
    with pytest.raises(ValueError):
        C.ensembles([1.0, math.nan], [1.0, 2.0])


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=2, max_size=10), st.randoms())
def test_ensembles_ignore_order(values, rnd):
    shuffled = list(values)
    rnd.shuffle(shuffled)
    a, b = C.ensembles(values, values[::-1]), C.ensembles(shuffled, values)
    assert a[0] == pytest.approx(b[0], abs=1e-9) and a[4] == pytest.approx(b[4], abs=1e-9)


def test_within():
    assert C.within("w", "q", 1.0, 2.0) == ("w", "q", 1.0, 2.0, True)
    assert C.within("w", "q", 3.0, 2.0)[4] is False
    w = C.within("w", "q", None, 2.0)
    assert w[2:4] == (None, None) and "not stated" in w[1]


def test_max_distance_and_positions():
    ours = {1: (0.1, 5.0), 2: (9.9, 0.05)}
    theirs = {1: (9.95, 5.0), 2: (0.05, 9.95)}
    assert C.max_distance(ours, theirs, 10.0, 10.0) == pytest.approx(0.15)
    assert C.max_distance(ours, theirs, 10.0) == pytest.approx(9.9)  # y open
    frame = {3: [2, 1.5, -2.5, 0.0]}
    assert C.positions(frame, ["type", "x", "y", "z"]) == {3: (1.5, -2.5)}


def test_growth_fits():
    t = np.arange(1.0, 30.0)
    (r2_exp, lam), (r2_pow, _) = C.growth_fits(t, 1e-12 * np.exp(0.7 * t))
    assert r2_exp == pytest.approx(1.0) and lam == pytest.approx(0.7) and r2_pow < r2_exp
    (r2_exp, _), (r2_pow, p) = C.growth_fits(t, 1e-10 * t**3)
    assert r2_pow == pytest.approx(1.0) and p == pytest.approx(3.0) and r2_exp < r2_pow
    assert C.growth_fits(t, np.full(len(t), 1e-9))[0][0] == 1.0  # a constant fits both


def test_ulps_and_printed():
    assert C.ulps(1.0, 1.0) == 0
    assert C.ulps(np.nextafter(1.0, 2.0), 1.0) == 1
    assert C.ulps(1.0, np.nextafter(np.nextafter(1.0, 2.0), 2.0)) == -2
    assert C.printed("x\nENERGY 1.5e-3\nENERGYX 2\n", "ENERGY") == 1.5e-3
    with pytest.raises(LammpsError, match="no FMAX2 line"):
        C.printed("LAMMPS\n", "FMAX2")


def test_compare_state(lmp, program, tmp_path):
    """The golden states' forces and stresses from LAMMPS and both engines agree (case 1)."""
    for name in ("walled.data", "quenched_085.data"):
        data = str(tmp_path / name)
        shutil.copy(os.path.join(GOLDEN, name), data)
        lam = C.lammps_state(lmp, data, 0.0375, 1.0)
        assert len(lam["forces"]) == len(C.read_dump(data + ".forces", ["fx", "fy"])[0])
        assert (lam["walls"] is not None) == (name == "walled.data")
        rows = C.compare_state(program, lmp, data)
        assert len(rows) == 6 and all(diff <= tol for _, _, diff, tol in rows)
    # The scene's interaction reaches both codes: another damping, still agreeing.
    rows = C.compare_state(program, lmp, data, {"interaction": {"damping": 0.1}})
    assert all(diff <= tol for _, _, diff, tol in rows)


def test_lammps_state_with_garbage(tmp_path):
    data = str(tmp_path / "walled.data")
    shutil.copy(os.path.join(GOLDEN, "walled.data"), data)
    fake = os.path.join(GOLDEN, "..", "fake_lmp", "garbage.sh")
    with pytest.raises(LammpsError, match="banner"):
        C.lammps_state(fake, data, 0.0375, 1.0)


def test_lammps_read(lmp, tmp_path):
    data = str(tmp_path / "walled.data")
    shutil.copy(os.path.join(GOLDEN, "walled.data"), data)
    disks = C.lammps_read(lmp, data, str(tmp_path))
    assert len(disks) == 92
    assert all(abs(C.ulps(m, 1.0)) <= 2 for _, m in disks.values())
