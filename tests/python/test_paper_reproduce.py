"""granshear.paper.reproduce: which recorded runs are rerun (each kind once, more within the
budget), how two records' numbers differ, the prefix scene cut to its first steps with
granshear's own step count, a pins file read and refused; and, with the granshear binary
(GRANSHEAR), a committed study's pinned prefixes checked, a changed pin caught and a stale
results version refused."""

import json
import math
import os
import shutil

import pytest

from paper_helpers import GRANSHEAR, needs_granshear, planned, run_study, stand_in

from granshear import scenes
from granshear.paper import records
from granshear.paper import reproduce as R
from granshear.paper.records import RecordError

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "..", "..", "validation", "paper", "results")


def test_each_kind_once_and_more_within_the_budget():
    rec = {
        f"{k}/{c}": dict(kind=k, cpu_seconds=c, task=f"{k}/{c}")
        for k, cs in (("flow_curve", (30, 5, 9)), ("constant_force", (60, 50)))
        for c in cs
    }
    tasks = [x["task"] for x in R.picked(rec, 2, [], budget=64)]
    assert tasks == ["flow_curve/5", "flow_curve/9", "constant_force/50"]
    assert len(R.picked(rec, 2, [])) == 4
    assert [x["task"] for x in R.picked(rec, 1, ["constant_force/60"])] == ["constant_force/60"]
    with pytest.raises(ValueError, match="--task nothing: not in the records"):
        R.picked(rec, 1, ["nothing"])


def test_differences_name_the_first_differing_entry():
    want = {"numbers": {"sigma": 1.0, "steady": True}, "curve": {"sigma": [1.0, 2.0, 3.0]}}
    assert R.differences(want, json.loads(json.dumps(want))) == []
    got = {"numbers": {"sigma": math.nextafter(1.0, 2.0), "steady": True},
           "curve": {"sigma": [1.0, 2.5, 3.5]}}  # fmt: skip
    d = R.differences(want, got)
    assert d[0] == "curve.sigma[1]: recorded 2.0, now 2.5"
    assert d[1].startswith("numbers.sigma: recorded 1.0, now 1.0000000000000002")
    assert R.differences({"a": [1]}, {"a": [1, 2]}) == ["a: recorded [1], now [1, 2]"]
    assert R.differences({"a": 1}, {}) == ["a: recorded 1, now None"]


SCENE = (
    "[packing]\nN0 = 32\nphi = 0.85\nseed = 10\n\n[shear]\nrate = 0.01\n\n"
    "[run]\ndt = 0.1\nprogress = false\nstrain = 3.0\naverage_from = 1.0\nsample_every = 20\n"
)


def test_the_prefix_scene_runs_exactly_the_steps_granshear_plans():
    text = R.prefix_text(SCENE, 1000)
    assert "strain" not in text.split("[run]")[1] and scenes.plan(text)["steps"] == 1000
    # 3 × 0.1 is 0.30000000000000004: granshear would run 4 steps; the next float below is 3.
    three = R.prefix_text(SCENE.replace("sample_every = 20", "sample_every = 1"), 3)
    assert scenes.plan(three)["steps"] == 3
    with pytest.raises(ValueError, match="allowed a multiple of every pinned run's sample_every"):
        R.prefix_text(SCENE, 1010)


def test_pins_files_are_read_or_refused_by_name(tmp_path):
    p = tmp_path / "pinned.json"
    p.write_text(json.dumps({"steps": 200, "runs": [
        {"task": "a", "kind": "flow_curve", "final_sha256": "f", "timeseries_sha256": "t"}]}))  # fmt: skip
    assert R.read_pinned(str(p)) == (200, [("a", "f", "t")])
    for bad in ({"steps": 0, "runs": [1]}, {"steps": 2, "runs": []}, {"runs": []}, []):
        p.write_text(json.dumps(bad))
        with pytest.raises(ValueError, match="--pinned .*pinned.json"):
            R.read_pinned(str(p))
    with pytest.raises(ValueError, match="--pinned .*missing.json"):
        R.read_pinned(str(tmp_path / "missing.json"))


def test_the_timeseries_rows_of_a_prefix(tmp_path):
    (tmp_path / "timeseries.csv").write_text("step,time\n0,0\n20,1\n40,2\n")
    assert R.timeseries_rows(str(tmp_path), 20) == ["step,time\n", "0,0\n", "20,1\n"]
    (tmp_path / "final.data").write_bytes(b"# version line\nstate\n")
    fp = R.fingerprint(str(tmp_path))
    assert set(fp) == {"final_sha256", "timeseries_sha256"}


# ---- with the granshear binary: a committed study's pins ----
@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    needs_granshear()
    d = tmp_path_factory.mktemp("quick")
    for f in ("records.jsonl", "pinned.json"):
        shutil.copy(os.path.join(RESULTS, "quick", f), d / f)
    return d


def test_a_committed_study_reproduces_over_its_pinned_prefixes(quick, capsys):
    v = R.check(str(quick / "records.jsonl"), GRANSHEAR, pinned=str(quick / "pinned.json"),
                work=str(quick / "work"))  # fmt: skip
    assert v["passed"] and len(v["runs"]) == 3
    assert "PASS: 3 of 3 recorded runs reproduced bit for bit over their pinned prefix" in (
        capsys.readouterr().out
    )


def test_a_changed_pin_is_caught(quick, capsys):
    pins = json.loads((quick / "pinned.json").read_text())
    pins["runs"] = pins["runs"][:1]
    pins["runs"][0]["final_sha256"] = "0" * 64
    (quick / "bad.json").write_text(json.dumps(pins))
    v = R.check(str(quick / "records.jsonl"), GRANSHEAR, pinned=str(quick / "bad.json"),
                work=str(quick / "work"))  # fmt: skip
    assert (
        not v["passed"]
        and "final_sha256: pinned 0000000000000000" in v["runs"][0]["differences"][0]
    )


def test_another_results_version_fails_at_once(quick, tmp_path):
    fake = stand_in(
        tmp_path / "granshear_v99",
        'if [ "$1" = --version ]; then echo "granshear (commit t, results version 99)"; exit 0; fi',
    )
    v = R.check(str(quick / "records.jsonl"), fake, per_kind=1, work=str(tmp_path))
    assert not v["passed"] and "renew the records" in v["reason"]


def test_bad_records_are_refused(tmp_path):
    needs_granshear()
    (tmp_path / "r.jsonl").write_text("")
    with pytest.raises(RecordError, match="line 1 is not a records header"):
        R.check(str(tmp_path / "r.jsonl"), GRANSHEAR)


# ---- with the granshear binary: a fresh study's records rerun whole and pinned ----
FRESH = b"""[study]
seed = 10
realizations = 1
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
stresses = [5e-3]
sample_every = 10
[overshoot]
phi = [0.85]
rate = 1e-2
strain = 0.3
constraint = [true]
"""


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """The records of a study run now: its records file."""
    d = tmp_path_factory.mktemp("fresh")
    run_study(planned(FRESH, tmp_path_factory.mktemp("plan")), d)
    path = d / "records.jsonl"
    records.collect(str(d), str(path))
    return path


def test_recorded_runs_rerun_whole_give_the_same_bits(fresh, tmp_path, capsys):
    v = R.check(str(fresh), GRANSHEAR, per_kind=1, work=str(tmp_path))
    assert v["passed"] and len(v["runs"]) == 3
    assert "PASS: 3 of 3 recorded runs reproduced bit for bit" in capsys.readouterr().out


def test_pinned_after_a_whole_rerun_then_checked(fresh, tmp_path, capsys):
    pins = tmp_path / "pinned.json"
    v = R.check(
        str(fresh), GRANSHEAR, per_kind=1, pin_steps=20, pinned=str(pins), work=str(tmp_path)
    )
    assert v["passed"] and len(v["pinned"]) == 3
    assert json.loads(pins.read_text())["steps"] == 20
    v = R.check(str(fresh), GRANSHEAR, pinned=str(pins), work=str(tmp_path))
    assert v["passed"] and "over their pinned prefix" in capsys.readouterr().out
    with pytest.raises(ValueError, match="allowed a multiple of every pinned run's sample_every"):
        R.check(str(fresh), GRANSHEAR, per_kind=1, pin_steps=15, pinned=str(tmp_path / "x.json"))


def test_a_changed_number_or_scene_is_caught(fresh, tmp_path):
    lines = [json.loads(x) for x in open(fresh)]
    rec = lines[1]
    k = next(k for k, v in rec["numbers"].items() if isinstance(v, float))
    rec["numbers"][k] = math.nextafter(rec["numbers"][k], math.inf)  # one ulp
    bad = tmp_path / "tampered.jsonl"
    bad.write_text("".join(json.dumps(x) + "\n" for x in lines))
    v = R.check(str(bad), GRANSHEAR, named=[rec["task"]], work=str(tmp_path))
    assert not v["passed"] and v["runs"][0]["differences"][0].startswith(f"numbers.{k}: recorded")
    # A pin of a run whose whole rerun differs is refused, and nothing is pinned.
    v = R.check(
        str(bad),
        GRANSHEAR,
        named=[rec["task"]],
        pin_steps=20,
        pinned=str(tmp_path / "p.json"),
        work=str(tmp_path),
    )
    assert not v["passed"] and "the full run DIFFERS" in v["reason"][0]
    assert not (tmp_path / "p.json").exists()
    lines[1]["scene_sha256"] = "00"
    lines[2]["run_key"] = "0" * 16
    bad.write_text("".join(json.dumps(x) + "\n" for x in lines))
    v = R.check(str(bad), GRANSHEAR, named=[lines[1]["task"], lines[2]["task"]], work=str(tmp_path))
    assert v["runs"][0]["differences"] == [
        "scene text: SHA-256 recorded 00, now " + v["runs"][0]["differences"][0][-16:]
    ]
    assert v["runs"][1]["differences"][0].startswith("run key: recorded 0000000000000000")


def test_a_failing_granshear_is_said(fresh, tmp_path):
    bad = tmp_path / "granshear_bad"
    stand_in(bad, 'if [ "$1" = run ]; then echo "no" >&2; exit 5; fi')
    v = R.check(str(fresh), str(bad), per_kind=1, work=str(tmp_path))
    assert not v["passed"] and v["runs"][0]["differences"] == ["`run` exit 5: no"]
    # A packing one byte longer than granshear prepared it.
    stand_in(bad, f'if [ "$1" = prepare ]; then "{GRANSHEAR}" "$@"; r=$?; echo >> "${{@: -1}}"; '
             "exit $r; fi")  # fmt: skip
    v = R.check(str(fresh), str(bad), per_kind=1, work=str(tmp_path))
    assert v["runs"][0]["differences"][0].startswith("packing: SHA-256 recorded")


def test_pins_of_runs_not_in_the_records_are_refused(fresh, tmp_path):
    p = tmp_path / "pinned.json"
    p.write_text(json.dumps({"steps": 20, "runs": [
        {"task": "nothing", "kind": "flow_curve", "final_sha256": "f", "timeseries_sha256": "t"}]}))  # fmt: skip
    with pytest.raises(ValueError, match="no recorded runs to rerun"):
        R.check(str(fresh), GRANSHEAR, pinned=str(p))
