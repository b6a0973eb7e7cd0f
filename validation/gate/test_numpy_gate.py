"""The README's pytest quick start, run by ctest (gate_numpy_pytest): a numpy force code
(numpy_forces.py) gated on granshear inside a test, on a state that discriminates. With
PLANT_BUG=1 the code has the geometric-mean small-large k and the test fails, its message
carrying check's table and diagnosis. Needs PYTHONPATH=build/python."""

import os

from granshear.testing import assert_agrees, state
from numpy_forces import forces


def test_numpy_forces_agree_with_granshear():
    s = state()  # the default scene's packing, jittered and moving
    bug = os.environ.get("PLANT_BUG") == "1"
    fx, fy = forces(
        s["positions"], s["diameters"], s["velocities"], s["box"], s["walled"], s["roles"], bug=bug
    )
    assert_agrees(frames=[dict(s, fx=fx, fy=fy)])
