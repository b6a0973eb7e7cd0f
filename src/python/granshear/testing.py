"""pytest helpers: gate a code on granshear inside a test.

    from granshear.testing import assert_agrees
    assert_agrees(frames=[dict(positions=p, diameters=d, box=(L, L), fx=fx, fy=fy)])
"""

from . import check

__all__ = ["assert_agrees"]


def assert_agrees(*args, **kwargs):
    """granshear.check(*args, **kwargs) must agree; otherwise AssertionError carrying the verdict's
    table (the disagreements, their diagnosis, or why it was not judged). Returns the Verdict."""
    v = check(*args, **kwargs)
    if not v.agree:
        why = f"\n{v.error}" if v.error else ""
        raise AssertionError(f"granshear check: {v.verdict} (exit {v.exit_code}){why}\n{v.table}")
    return v
