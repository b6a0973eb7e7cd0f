"""pytest helpers: gate a code on granshear inside a test.

    from granshear.testing import assert_agrees
    assert_agrees(frames=[dict(positions=p, diameters=d, box=(L, L), fx=fx, fy=fy)])
"""

import json

from . import _core, check

__all__ = ["assert_agrees", "state"]


def state(scene=None, *, jitter=0.05, speed=0.01, seed=1, near_contact=4):
    """A state that discriminates (`granshear test-state`): the scene's packing with positions
    jittered within `jitter` small diameters, bulk velocities of r.m.s. `speed`, `near_contact`
    touching pairs within 1e-12 of contact; refused (ValueError) unless its per-disk forces catch
    every force-law wrong model. A frame dict (positions, diameters, velocities, roles, ids, box,
    walled, step) for granshear.check(frames=[...]) once fx, fy are added, with `power`: the
    verdict of granshear's own forces on it (a dict)."""
    d = _core.test_state(
        str(scene or ""), float(jitter), float(speed), int(seed), int(near_contact)
    )
    d["power"] = json.loads(d["power"])
    return d


def assert_agrees(*args, **kwargs):
    """granshear.check(*args, **kwargs) must agree; otherwise AssertionError carrying the verdict's
    table (the disagreements, their diagnosis, or why it was not judged). Returns the Verdict."""
    v = check(*args, **kwargs)
    if not v.agree:
        why = f"\n{v.error}" if v.error else ""
        raise AssertionError(f"granshear check: {v.verdict} (exit {v.exit_code}){why}\n{v.table}")
    return v
