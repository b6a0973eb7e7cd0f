"""Helpers shared by the tests of granshear.paper that run the granshear binary (GRANSHEAR):
fail without it, a study's checked plan (granshear.paper.tasks.planned, as study.py makes it),
the study run by the local pool or a farm (granshear.paper.farm.run_study), and a stand-in
granshear that does something of its own before handing over to the real one."""

import os

from granshear.paper import cache, farm, tasks

import pytest

GRANSHEAR = os.environ.get("GRANSHEAR", "")


def needs_granshear():
    """Fails (as conftest's `program` fixture does) when GRANSHEAR is not an executable: a suite
    that could not run its checks must not pass, so this is never a skip."""
    if not (GRANSHEAR and os.access(GRANSHEAR, os.X_OK)):
        pytest.fail(f"GRANSHEAR = {GRANSHEAR!r} is not an executable granshear program")


def planned(source, work):
    """(source, study, version, every task, entries, record text) of the study file `source`
    (bytes), written into the directory `work` and planned as study.py plans it."""
    needs_granshear()
    path = os.path.join(work, "study.toml")
    with open(path, "wb") as f:
        f.write(source)
    source, study, version, every, entries = tasks.planned(path, GRANSHEAR)
    text = cache.record_text(study, source, version, every, entries)
    return source, study, version, every, entries, text


def run_study(plan, out, jobs=2, binary=None, mine=None, world=None):
    """Runs `mine` (default every task) of planned()'s `plan` into `out`, by `binary` (default
    GRANSHEAR), with `jobs` local workers or over `world`; the farm's exit status."""
    source, study, version, every, entries, text = plan
    return farm.run_study(binary or GRANSHEAR, str(out), study, text, source, every,
                          every if mine is None else mine, entries, (0, 1), jobs, world)  # fmt: skip


def stand_in(path, before):
    """An executable bash script at `path` that runs the lines `before` and then the real
    granshear with its arguments; its path as a string."""
    path.write_text(f'#!/usr/bin/env bash\n{before}\nexec "{GRANSHEAR}" "$@"\n')
    path.chmod(0o755)
    return str(path)
