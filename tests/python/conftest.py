"""pytest settings of the package's suite: hypothesis examples drawn the same way on every run
(a CI gate must not pass or fail by luck), no example database written into the source tree, and
no per-example deadline (coverage slows a run, and the machine is shared); the granshear and
LAMMPS programs as fixtures."""

import os
import shutil

import pytest
from hypothesis import settings

settings.register_profile("granshear", derandomize=True, database=None, deadline=None)
settings.load_profile("granshear")


@pytest.fixture
def program():
    """The granshear command (GRANSHEAR, set by ctest). Missing is a failure, not a skip: a suite
    that could not run its checks must not pass."""
    found = os.environ.get("GRANSHEAR")
    if not found or not os.access(found, os.X_OK):
        pytest.fail(f"GRANSHEAR = {found!r} is not an executable granshear program")
    return found


@pytest.fixture
def lmp():
    """The LAMMPS command of the oracle's tests: LMP (ctest passes the lmp CMake found), else lmp
    on PATH; the tests using it are skipped, and say so, only when there is no LAMMPS at all."""
    found = os.environ.get("LMP") or shutil.which("lmp")
    if not found:
        pytest.skip("no LAMMPS (set LMP or put lmp on PATH)")
    if not os.access(found, os.X_OK) and not shutil.which(found):
        pytest.fail(f"LMP = {found!r} is not an executable program")
    return found
