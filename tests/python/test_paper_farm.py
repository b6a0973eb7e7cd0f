"""Running a study's tasks (granshear.paper.farm, granshear.paper.cache) with the granshear
binary (GRANSHEAR) on a one-size study of seconds: the local pool runs every task once, a rerun
does nothing, an interrupted run is resumed and a failing packing fails its runs; the MPI task
farm's coordinator and workers (over an in-process stand-in for mpi4py's communicator) hand out
every task once with the same results; slices, progress lines and the farm's efficiency."""

import json
import os
import sys
import threading
import time
import types

import paper_helpers
import pytest
from paper_helpers import GRANSHEAR, planned as plan_of, run_study, stand_in

from granshear.paper import cache, farm
from granshear.paper.spec import BadInput

STUDY = b"""[study]
seed = 10
realizations = 2
N0 = [32]
[flow_curve]
rates = [1e-2, 5e-3]
transient = 0.5
window = 1.0
[constant_force]
t_max = 300
stop_window = 100
flow_strain = 0.5
stresses = [5e-3]
"""


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """(source, study, version, every task, entries, record text) of STUDY."""
    return plan_of(STUDY, tmp_path_factory.mktemp("plan"))


def refusing_seed_11(tmp_path):
    """A granshear that refuses to prepare realization 1's packing (seed 11)."""
    return stand_in(
        tmp_path / "granshear_bad",
        'if [ "$1" = prepare ] && grep -q "^seed = 11" "$2"; then '
        'echo "refused by the test" >&2; exit 3; fi',
    )


def test_the_local_pool_runs_every_task_once_and_a_rerun_nothing(planned, tmp_path, capsys):
    every = planned[3]
    assert run_study(planned, tmp_path) == 0
    got = capsys.readouterr()
    ran = [x for x in got.out.splitlines() if x.endswith(": ran")]
    assert len(ran) == len(every) == 6
    assert got.err.count("tasks done") == 6 and "6/6 tasks done" in got.err
    assert "farm efficiency" in got.out
    j = json.loads((tmp_path / "study.json").read_text())
    assert j["farm"]["mode"] == "local" and j["farm"]["tasks"] == 6
    assert len(os.listdir(tmp_path / "packings")) == 2 * 3  # .data, .toml, .time.json each
    assert run_study(planned, tmp_path, jobs=1) == 0
    assert capsys.readouterr().out.count(": done before") == 6


def test_an_interrupted_run_is_resumed_and_a_broken_one_rerun(planned, tmp_path, capsys):
    entries = planned[4]
    t = planned[3][0]
    assert run_study(planned, tmp_path, mine=[t]) == 0
    d = tmp_path / "runs" / entries[t.name]["run"]
    summary = json.loads((d / "summary.json").read_text())
    # A run left "interrupted" with its checkpoint is resumed; without one it is run anew.
    (d / "summary.json").write_text(json.dumps({**summary, "status": "broken"}))
    capsys.readouterr()
    assert run_study(planned, tmp_path, mine=[t]) == 0
    assert ": ran" in capsys.readouterr().out
    assert cache.status(str(d)) == "complete"


def test_a_failing_packing_fails_its_runs(planned, tmp_path, capsys):
    bad = refusing_seed_11(tmp_path)
    assert run_study(planned, tmp_path / "out", binary=bad) == 1
    out = capsys.readouterr().out
    failed = [x for x in out.splitlines() if "FAILED (packing" in x]
    assert len(failed) == 3 and all("/r1:" in x and "refused by the test" in x for x in failed)
    assert out.count(": ran") == 3
    assert not [f for f in os.listdir(tmp_path / "out" / "packings") if f.startswith(".")]


def test_a_failing_run_says_its_last_line(planned, tmp_path):
    bad = stand_in(
        tmp_path / "granshear_run_fails",
        'if [ "$1" = run ]; then echo "first"; echo "died here" >&2; exit 4; fi',
    )
    entries, t = planned[4], planned[3][0]
    for d in ("packings", "runs"):
        (tmp_path / d).mkdir()
    usage = cache.Usage()
    with pytest.raises(cache.TaskError, match="exit 4: died here"):
        cache.execute(bad, str(tmp_path), t.name, entries[t.name], {}, usage)
    assert usage.seconds > 0  # the packing's preparation, from os.wait4
    failing = {entries[t.name]["packing"]: cache.TaskError("packing p: no")}
    with pytest.raises(cache.TaskError, match="packing p: no"):
        cache.execute(GRANSHEAR, str(tmp_path / "x"), t.name, entries[t.name], failing, usage)


# ---- the MPI task farm over an in-process communicator ----
class FakeMPI:
    """The few parts of mpi4py.MPI the farm uses, for ranks that are threads of this process."""

    ANY_SOURCE = -1

    class Status:
        def __init__(self):
            self.source = None

        def Get_source(self):
            return self.source


class FakeComm:
    def __init__(self, rank, world):
        self.rank, self.world = rank, world

    def Get_rank(self):
        return self.rank

    def Get_size(self):
        return self.world["size"]

    def send(self, msg, dest, tag):
        with self.world["lock"]:
            self.world["boxes"][dest].append((self.rank, tag, msg))

    def _find(self, source, tag):
        for k, (src, t, _) in enumerate(self.world["boxes"][self.rank]):
            if t == tag and source in (FakeMPI.ANY_SOURCE, src):
                return k
        return None

    def iprobe(self, source, tag, status):
        with self.world["lock"]:
            k = self._find(source, tag)
            if k is not None:
                status.source = self.world["boxes"][self.rank][k][0]
            return k is not None

    def recv(self, source, tag):
        with self.world["lock"]:
            return self.world["boxes"][self.rank].pop(self._find(source, tag))[2]

    def bcast(self, obj, root):
        if self.rank == root:
            self.world["said"] = obj
            self.world["said_event"].set()
            return obj
        self.world["said_event"].wait(30)
        return self.world["said"]

    def Abort(self, code):
        self.world["aborted"] = code


def world(size):
    w = dict(size=size, lock=threading.Lock(), boxes={r: [] for r in range(size)},
             said_event=threading.Event())  # fmt: skip
    return [(FakeMPI, FakeComm(r, w)) for r in range(size)], w


def test_the_farm_hands_out_every_task_once_with_the_local_results(planned, tmp_path, capsys):
    every, entries = planned[3], planned[4]
    ranks, _ = world(3)
    out = str(tmp_path / "mpi")
    codes = {}
    workers = [
        threading.Thread(
            target=lambda r=r: codes.setdefault(r, farm.work(ranks[r], GRANSHEAR, out))
        )
        for r in (1, 2)
    ]
    for w in workers:
        w.start()
    ranks[0][1].bcast("go", root=0)
    code = run_study(planned, out, jobs=1, world=ranks[0])
    for w in workers:
        w.join(60)
    assert code == 0 and codes == {1: 0, 2: 0}
    got = capsys.readouterr().out
    assert got.startswith("farm: 6 of 6 tasks, 2 worker ranks")
    assert sorted(x.split("] ")[1] for x in got.splitlines() if x.endswith(": ran")) == sorted(
        f"{t.name}: ran" for t in every
    )
    j = json.loads(open(os.path.join(out, "study.json")).read())
    assert j["farm"]["mode"] == "mpi" and j["farm"]["ranks"] == 3
    # The same bits as the local pool's runs.
    local = tmp_path / "local"
    run_study(planned, local)
    for t in every:
        key = entries[t.name]["run"]
        a = (local / "runs" / key / "timeseries.csv").read_bytes()
        assert a == open(os.path.join(out, "runs", key, "timeseries.csv"), "rb").read()


def test_workers_stop_when_the_study_is_refused_or_listed():
    for said, code in (("refused", 2), ("listed", 0)):
        ranks, _ = world(2)
        ranks[0][1].bcast(said, root=0)
        assert farm.work(ranks[1], GRANSHEAR, "unused") == code


def test_a_failing_packing_in_the_farm(planned, tmp_path, capsys):
    bad = refusing_seed_11(tmp_path)
    ranks, _ = world(2)
    out = str(tmp_path / "out")
    worker = threading.Thread(target=farm.work, args=(ranks[1], bad, out))
    worker.start()
    ranks[0][1].bcast("go", root=0)
    code = run_study(planned, out, jobs=1, binary=bad, world=ranks[0])
    worker.join(60)
    assert code == 1
    assert capsys.readouterr().out.count("FAILED (packing") == 3


# ---- slices, mpi4py, progress, stop ----
def test_slices():
    assert farm.slice_of("1/3", {}) == (1, 3)
    assert farm.slice_of("", {}) == (0, 1)
    env = {"OMPI_COMM_WORLD_RANK": "2", "OMPI_COMM_WORLD_SIZE": "4"}
    assert farm.slice_of("", env) == (2, 4) and farm.slice_of("0/2", env) == (0, 2)
    for bad in ("3/3", "a/b", "1"):
        with pytest.raises(BadInput, match="expected i/n with 0 <= i < n"):
            farm.slice_of(bad, {})
    with pytest.raises(BadInput, match="not integers"):
        farm.slice_of("", {"OMPI_COMM_WORLD_RANK": "x", "OMPI_COMM_WORLD_SIZE": "2"})
    with pytest.raises(BadInput, match="expected 0 <= rank < size"):
        farm.slice_of("", {"OMPI_COMM_WORLD_RANK": "2", "OMPI_COMM_WORLD_SIZE": "2"})


def test_mpi_world_without_mpi4py_or_with_another_mpi(monkeypatch):
    monkeypatch.setitem(sys.modules, "mpi4py", None)
    with pytest.raises(BadInput, match="the task farm needs mpi4py, which cannot be imported"):
        farm.mpi_world(0, 3)
    fake = types.ModuleType("mpi4py")
    fake.MPI = types.SimpleNamespace(COMM_WORLD=FakeComm(0, dict(size=1)))
    monkeypatch.setitem(sys.modules, "mpi4py", fake)
    with pytest.raises(BadInput, match="mpi4py gives rank 0 of 1, Open MPI's environment 1 of 3"):
        farm.mpi_world(1, 3)
    assert farm.mpi_world(0, 1)[1] is fake.MPI.COMM_WORLD


def test_progress_estimates_the_time_left_from_the_runs_that_ran(capsys):
    p = farm.Progress(total=4, workers=2, cost=40.0, t0=100.0, clock_=lambda: 130.0)
    p.finished(10.0, None)  # done before: no rate yet
    assert "1/4 tasks done, 0:00:30 elapsed, time left unknown" in capsys.readouterr().err
    p.finished(10.0, 20.0)  # 2 s per unit of cost; 20 units left over 2 workers
    assert "2/4 tasks done, 0:00:30 elapsed, about 0:00:20 left" in capsys.readouterr().err
    assert farm.clock(3725.4) == "1:02:05" and farm.clock(-3) == "0:00:00"


def test_efficiency_is_cpu_over_workers_times_wall(tmp_path, capsys):
    text = json.dumps({"s": 1}) + "\n"
    cache.record(str(tmp_path), text, b"")
    farm.efficiency(str(tmp_path), text, None, 2, 3.0, 2.0, 5, "0/1")
    assert "farm efficiency 0.750: 3.00 s CPU time of the tasks / (2 workers x 2.00 s wall)" in (
        capsys.readouterr().out
    )
    f = json.loads((tmp_path / "study.json").read_text())["farm"]
    assert f == dict(mode="local", workers=2, slice="0/1", tasks=5, cpu_seconds=3.0,
                     wall_seconds=2.0, efficiency=0.75)  # fmt: skip
    farm.efficiency(str(tmp_path), text, None, 2, 3.0, 0.0, 5, "0/1")
    assert json.loads((tmp_path / "study.json").read_text())["farm"]["efficiency"] == 0.0


def test_stop_aborts_the_farm_after_saying_why(capsys, monkeypatch):
    ranks, w = world(2)
    with pytest.raises(SystemExit) as e:
        farm.stop(ranks[0], "interrupted", 130)
    assert e.value.code == 130 and w["aborted"] == 130
    assert capsys.readouterr().err == "study.py: interrupted\n"
    with pytest.raises(SystemExit):
        farm.stop(None, "out: full", 1)
    monkeypatch.setattr(sys, "excepthook", sys.excepthook)
    farm.abort_on_exception(ranks[0])
    try:
        raise RuntimeError("boom")
    except RuntimeError:
        sys.excepthook(*sys.exc_info())
    assert w["aborted"] == 1 and "boom" in capsys.readouterr().err


def test_receive_waits_for_a_message():
    ranks, _ = world(2)
    threading.Timer(0.05, lambda: ranks[1][1].send(("hello",), dest=0, tag=farm.TAG)).start()
    t0 = time.time()
    assert farm.receive(ranks[0], FakeMPI.ANY_SOURCE) == (1, ("hello",))
    assert time.time() - t0 >= 0.04


def test_a_missing_granshear_fails_the_paper_tests_never_skips(monkeypatch, tmp_path):
    """paper_helpers.needs_granshear, as conftest's `program` fixture: no executable GRANSHEAR
    is a failure (a suite that could not run its checks must not pass), not a skip."""
    for missing in ("", str(tmp_path / "none")):
        monkeypatch.setattr(paper_helpers, "GRANSHEAR", missing)
        with pytest.raises(pytest.fail.Exception, match="is not an executable granshear program"):
            paper_helpers.needs_granshear()
