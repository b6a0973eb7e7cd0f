"""validation/benchmark/memory.py's refusals: bad arguments are one line and exit 2, before any
run or directory (a missing granshear program was a FileNotFoundError traceback)."""

import os
import subprocess
import sys

import pytest

MEMORY = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation", "benchmark", "memory.py"
)


@pytest.mark.parametrize(
    "how, want",
    [
        ("no program", "GRANSHEAR"),
        ("--strains x", "--strains 'x': expected comma-separated positive numbers"),
        ("--strains 1,-2", "--strains '1,-2'"),
    ],
)
def test_bad_arguments_are_one_line_and_exit_2(program, tmp_path, how, want):
    keep = tmp_path / "keep"
    gs = str(tmp_path / "none") if how == "no program" else program
    extra = how.split() if how.startswith("--") else []
    r = subprocess.run(
        [sys.executable, MEMORY, gs, "--keep", str(keep), *extra], capture_output=True, text=True
    )
    assert r.returncode == 2 and len(r.stderr.splitlines()) == 1, r.stderr
    assert r.stderr.startswith(f"memory.py: {want}") and "Traceback" not in r.stderr
    assert not keep.exists()
