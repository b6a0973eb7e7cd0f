"""validation/gate/numpy_forces.py, the standalone user example (run without PYTHONPATH: it
imports no granshear): a STATE it cannot read or parse, or a FORCES it cannot write, is one line
naming the file and exit 2 (it was a FileNotFoundError/IndexError traceback)."""

import os
import subprocess
import sys

import pytest

NUMPY_FORCES = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation", "gate", "numpy_forces.py"
)
STATE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "golden", "walled.data")


def run(*args, cwd):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "COVERAGE_PROCESS_START")}
    return subprocess.run(
        [sys.executable, NUMPY_FORCES, *args], capture_output=True, text=True, cwd=cwd, env=env
    )


@pytest.mark.parametrize(
    "state, forces, want",
    [
        ("none.data", "f.csv", "none.data: cannot read: No such file or directory"),
        ("garbage.data", "f.csv", "garbage.data: not a granshear data file"),
        (STATE, "no/f.csv", "no/f.csv: cannot write: No such file or directory"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, state, forces, want):
    (tmp_path / "garbage.data").write_text("not\na data file\n")
    r = run(state, forces, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith(f"numpy_forces.py: {want}") and len(r.stderr.splitlines()) == 1
    assert not (tmp_path / "f.csv").exists()


def test_without_pythonpath_it_writes_the_forces(tmp_path):
    r = run(STATE, "f.csv", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    lines = (tmp_path / "f.csv").read_text().splitlines()
    assert lines[0] == "id,fx,fy" and len(lines) > 10
