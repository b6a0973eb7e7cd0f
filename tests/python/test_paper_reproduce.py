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

from granshear import scenes
from granshear.paper import reproduce as R
from granshear.paper.records import RecordError

GRANSHEAR = os.environ.get("GRANSHEAR", "")
HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "..", "..", "validation", "paper", "results")


def needs_granshear():
    if not (GRANSHEAR and os.access(GRANSHEAR, os.X_OK)):
        pytest.skip("no granshear binary (GRANSHEAR)")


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
    fake = tmp_path / "granshear_v99"
    fake.write_text(
        '#!/usr/bin/env bash\nif [ "$1" = --version ]; then echo "granshear (commit t, results '
        f'version 99)"; exit 0; fi\nexec "{GRANSHEAR}" "$@"\n'
    )
    fake.chmod(0o755)
    v = R.check(str(quick / "records.jsonl"), str(fake), per_kind=1)
    assert not v["passed"] and "renew the records" in v["reason"]


def test_bad_records_are_refused(tmp_path):
    needs_granshear()
    (tmp_path / "r.jsonl").write_text("")
    with pytest.raises(RecordError, match="line 1 is not a records header"):
        R.check(str(tmp_path / "r.jsonl"), GRANSHEAR)
