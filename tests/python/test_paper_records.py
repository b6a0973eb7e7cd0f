"""Per-run records (granshear.paper.records): made from a study's finished runs with the
granshear binary (GRANSHEAR, a one-size study of seconds), merged across slices (kept, added,
dropped), read back and refused when malformed; a flow-curve run's window blocks, a
constant-force run's verdict, second-half rate and log-spaced curve, an overshoot's curve on the
grid; only the columns granshear states it writes are read."""

import json
import os

import numpy as np
import pytest
from paper_helpers import GRANSHEAR, planned, run_study

from granshear.paper import records, tasks
from granshear.paper.estimators import second_half_rate

STUDY = b"""[study]
seed = 10
realizations = 2
N0 = [32]
[flow_curve]
rates = [1e-2]
transient = 0.5
window = 1.0
sample_every = 10
[constant_force]
t_max = 300
stop_window = 100
flow_strain = 0.5
stresses = [2e-4, 5e-3]
sample_every = 20
[overshoot]
phi = [0.85]
rate = 1e-2
strain = 0.3
constraint = [true]
"""


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    """A study run to its end: (OUT, study record)."""
    d = tmp_path_factory.mktemp("study")
    assert run_study(planned(STUDY, tmp_path_factory.mktemp("plan")), d) == 0
    return d, json.loads((d / "study.json").read_text())


def test_records_of_every_finished_run(out, tmp_path):
    d, study = out
    path = str(tmp_path / "records.jsonl")
    assert records.collect(str(d), path) == (0, 8, 0)
    header, recs = records.read_records(path)
    assert header["record"] == records.HEADER and "farm" not in header["study"]
    assert header["study"]["cache"] == study["cache"]
    assert len(header["study_sha256"]) == 64 and len(recs) == 8
    lines = open(path).read().splitlines()
    assert [json.loads(x)["task"] for x in lines[1:]] == sorted(recs)  # sorted by task
    fc = recs["flow_curve/N32/rate0.01/r0"]
    assert fc["results_version"] == tasks.results_version(GRANSHEAR)
    assert fc["packing_seconds"] > 0 and fc["cpu_seconds"] > 0
    assert len(fc["curve"]["strain"]) == records.WINDOW_BLOCKS
    assert fc["curve"]["strain"][-1] == pytest.approx(1.5)
    assert set(fc["numbers"]) == {"sigma", "top_wall", "bottom_wall", "steady"}
    kinds = {x["kind"] for x in recs.values()}
    assert kinds == {"flow_curve", "constant_force", "overshoot"}
    for x in recs.values():
        if x["kind"] == "constant_force":
            assert x["numbers"]["verdict"] in ("stopped", "flowing", "undecided")
            assert len(x["curve"]["time"]) <= records.CURVE_TIMES
            if x["numbers"]["verdict"] == "flowing":
                rate = x["numbers"]["flowing_rate"]
                assert rate is None or rate > 0
        if x["kind"] == "overshoot":
            assert len(x["curve"]["sigma"]) == records.GRID_POINTS
            assert x["param"] == "constrained"


def test_the_same_numbers_from_a_rerun_of_measured(out, tmp_path):
    d, study = out
    path = str(tmp_path / "r.jsonl")
    records.collect(str(d), path)
    _, recs = records.read_records(path)
    for x in recs.values():
        run = os.path.join(d, "runs", x["run_key"])
        with open(os.path.join(run, "summary.json")) as f:
            j = json.load(f)
        got = records.measured(study, x["kind"], j, run)
        assert json.loads(json.dumps(got)) == {"numbers": x["numbers"], "curve": x["curve"]}


def test_slices_accumulate_and_stale_records_are_dropped(out, tmp_path):
    d, study = out
    path = str(tmp_path / "records.jsonl")
    records.collect(str(d), path)
    # A slice holding none of the runs: every record kept.
    s = tmp_path / "slice"
    (s / "runs").mkdir(parents=True)
    (s / "study.json").write_text(json.dumps(study))
    assert records.collect(str(s), path) == (8, 0, 0)
    # Another study (one run key changed): its record is dropped, the rest kept.
    other = json.loads(json.dumps(study))
    name = "flow_curve/N32/rate0.01/r0"
    other["cache"]["runs"][name]["run"] = "0" * 16
    (s / "study.json").write_text(json.dumps(other))
    assert records.collect(str(s), path) == (7, 0, 1)
    assert name not in records.read_records(path)[1]


def test_a_study_record_without_keys_or_unreadable(tmp_path):
    (tmp_path / "study.json").write_text(json.dumps({"source": ""}))
    with pytest.raises(records.RecordError, match="has no cache keys: rerun study.py"):
        records.collect(str(tmp_path), str(tmp_path / "r.jsonl"))
    (tmp_path / "study.json").write_text("{")
    with pytest.raises(records.RecordError, match="study.json: cannot read"):
        records.collect(str(tmp_path), str(tmp_path / "r.jsonl"))


def test_malformed_records_are_refused_by_name(tmp_path):
    p = tmp_path / "r.jsonl"
    for text in ("", "[1]\n", '{"record": "other"}\n', "{\n"):
        p.write_text(text)
        with pytest.raises(records.RecordError, match="r.jsonl"):
            records.read_records(str(p))
    with pytest.raises(records.RecordError, match="cannot read the records"):
        records.read_records(str(tmp_path / "none.jsonl"))
    header = json.dumps({"record": records.HEADER, "study": {}})
    p.write_text(json.dumps({"record": records.HEADER}) + "\n")
    with pytest.raises(records.RecordError, match="r.jsonl: the records header has no study"):
        records.read_records(str(p))
    for line, lacking in (('{"task": "x"}', "kind"), ("[1]", "task")):
        p.write_text(f"{header}\n{line}\n")
        with pytest.raises(records.RecordError, match=f"r.jsonl: record 2 has no '{lacking}'"):
            records.read_records(str(p))


def test_an_unfinished_run_has_no_record(tmp_path):
    t = tasks.Task("flow_curve", 32, 0.85, 0, 0.01, "flow_curve/N32/rate0.01/r0", {})
    assert records.run_record({}, t, {"run": "k", "packing": "p"}, str(tmp_path)) is None
    (tmp_path / "summary.json").write_text('{"status": "interrupted"}')
    assert records.run_record({}, t, {"run": "k", "packing": "p"}, str(tmp_path)) is None
    assert records.packing_seconds(str(tmp_path / "runs" / "k"), "p") is None


def test_only_columns_granshear_writes_are_read(tmp_path):
    (tmp_path / "timeseries.csv").write_text("step,time,strain\n0,0.0,0.0\n1,1.0,0.5\n")
    s = records.series(str(tmp_path), ["time", "strain"])
    assert list(s["strain"]) == [0.0, 0.5]
    with pytest.raises(records.RecordError, match="timeseries.csv has no column 'strian'"):
        records.series(str(tmp_path), ["strian"])


def test_window_blocks():
    strain = np.linspace(1.0, 3.0, 41)  # samples every 0.05 from the transient's end 1.0
    sigma = np.arange(41.0)
    ends, blocks = records.window_blocks(strain, sigma, 1.0, 2.0)
    assert len(ends) == records.WINDOW_BLOCKS and ends[-1] == 3.0
    assert sum(len(b) for b in blocks) == 41  # the window's last sample in its last block
    assert list(blocks[0]) == [0.0, 1.0] and list(blocks[-1]) == [38.0, 39.0, 40.0]
    assert records.eight([1 / 3]) == [0.33333333]


def test_the_stored_flowing_rate_is_the_second_half_rate():
    t = np.linspace(0, 100, 11)
    assert second_half_rate(t, 2 * t) == pytest.approx(2.0)
