"""The study spec (granshear.paper.spec), its tasks and cache keys (granshear.paper.tasks) and
the study's output directory (granshear.paper.cache): good input with its defaults, bad input
refused in one line naming the key, the value and the allowed range (taken from granshear's own
scene schema); cache keys stable, moved by a result-changing key and by the results version,
not by one that changes nothing; the record kept when another study takes the directory; runs
and packings made, done before and failing."""

import json
import os
import stat

import pytest
from hypothesis import given, settings, strategies as st

import granshear
from granshear.paper import cache, spec, tasks
from granshear.paper.spec import BadInput

GRANSHEAR = os.environ.get("GRANSHEAR", "")
HERE = os.path.dirname(os.path.abspath(__file__))
TINY = os.path.join(HERE, "..", "studies", "tiny.toml")


@pytest.fixture(scope="module")
def schema():
    return spec.load_schema()


def study_of(text, schema):
    import tomllib

    return spec.validate(tomllib.loads(text), schema)


# ---- the spec ----
def test_an_empty_study_is_all_defaults(schema):
    s = spec.validate({}, schema)
    assert s["study"] == spec.DEFAULTS["study"]
    assert s["flow_curve"]["N0"] == [256] and s["overshoot"]["realizations"] == 4
    assert s["constant_force"]["stresses"] == {"256": []}
    assert tasks.tasks(s) == []


def test_the_tiny_study(schema):
    source, raw = spec.read_study(TINY)
    s = spec.validate(raw, schema)
    assert s["constant_force"]["stresses"] == {"32": [2e-4, 5e-3], "48": [2e-4, 5e-3]}
    assert isinstance(s["constant_force"]["t_max"], float)  # reals normalized to floats
    every = tasks.tasks(s)
    assert len(every) == 28
    kinds = [t.kind for t in every]
    assert kinds.count("flow_curve") == 16 and kinds.count("overshoot") == 4
    t = every[0]
    assert t.name == "flow_curve/N32/rate0.01/r0" and t.param == 0.01 and t.phi == 0.85
    assert t.scene["run"]["strain"] == 3.0 and t.scene["run"]["average_from"] == 1.0
    assert t.scene["packing"]["seed"] == 10 and every[1].scene["packing"]["seed"] == 11
    o = [t for t in every if t.kind == "overshoot"]
    assert [t.param for t in o] == ["free", "free", "constrained", "constrained"]
    assert o[2].scene["shear"]["linear_profile"] is True


def test_per_size_stresses_and_a_longer_transient_for_one_rate(schema):
    s = study_of(
        '[study]\nN0 = [32, 64]\n[flow_curve]\nrates = [1e-2, 3e-3]\ntransient_at = { "3e-3" = 40 }\n'
        '[constant_force]\nstresses = { "32" = [1e-3], "64" = [5e-4, 6e-4] }\n',
        schema,
    )
    assert s["flow_curve"]["transient_at"] == {"0.003": 40.0}
    assert tasks.transient_of(s["flow_curve"], 3e-3) == 40.0
    assert tasks.transient_of(s["flow_curve"], 1e-2) == 10.0
    assert [t.param for t in tasks.tasks(s) if t.kind == "constant_force" and t.N0 == 64] == [
        5e-4
    ] * 4 + [6e-4] * 4


BAD = [
    ('[study]\nseed = "10"\n', 'study.seed = "10": allowed an integer in [0, '),
    ('[overshoot]\nphi = [0.85]\nconstraint = "yes"\n',
     'overshoot.constraint = "yes": allowed a list of distinct booleans (true, false)'),
    ("[flow_curve]\nratez = [1e-2]\n", "flow_curve.ratez = [0.01]: unknown key; allowed keys of [flow_curve]: rates"),
    ("[flow]\nrates = [1e-2]\n", "[flow]: unknown table; allowed tables: study, flow_curve"),
    ("study = 3\n", "study = 3: allowed a table [study] of keys seed, realizations"),
    ("[study]\nN0 = 32\n", "study.N0 = 32: allowed a list (at least one) of distinct integers in [2, "),
    ("[study]\nN0 = []\n", "study.N0 = []: allowed a list (at least one)"),
    ("[study]\ndt = nan\n", "study.dt = nan: allowed a number in (0, 10]"),
    ("[study]\ndt = -inf\n", "study.dt = -inf: allowed a number in (0, 10]"),
    ("[study]\nrealizations = 0\n", "study.realizations = 0: allowed an integer in [1, 100000]"),
    ("[study]\nrealizations = 2.0\n", "study.realizations = 2.0: allowed an integer"),
    ("[flow_curve]\nrates = [1e-2, 20.0]\n",
     "flow_curve.rates = [0.01, 20.0]: allowed a list of distinct numbers in (0, 10]; 20.0 is not"),
    ("[flow_curve]\nrates = [1e-2, 0.01]\n", "0.01 is given twice"),
    ('[flow_curve]\nrates = [1e-2, 1e-3]\ntransient_at = { "0.002" = 40.0 }\n',
     'flow_curve.transient_at."0.002" = 40.0: not a rate of flow_curve.rates; allowed 0.01, 0.001'),
    ('[flow_curve]\ntransient_at = { "x" = 40.0 }\n', "allowed none (no rates)"),
    ('[flow_curve]\nrates = [1e-2, 1e-3]\ntransient_at = { "1e-3" = -1.0 }\n',
     "flow_curve.transient_at.1e-3 = -1.0: allowed a number >= 0"),
    ("[flow_curve]\ntransient_at = 3\n", "flow_curve.transient_at = 3: allowed a table rate ->"),
    ("[flow_curve]\nwindow = 1e308\ntransient = 1e308\n", "with transient + window finite"),
    ("[constant_force]\nstresses = [1.5]\n",
     "constant_force.stresses = [1.5]: allowed a list of distinct numbers in (0, 1); 1.5 is not"),
    ("[constant_force]\nstresses = 1e-3\n", "constant_force.stresses = 0.001: allowed a list"),
    ('[study]\nN0 = [32, 64]\n[constant_force]\nstresses = { "32" = [1e-3] }\n',
     '; N0 = 64 has none'),
    ('[constant_force]\nstresses = { "99" = [1e-3] }\n',
     'constant_force.stresses.99 = [0.001]: unknown N0; allowed the N0 of [constant_force]: 256'),
    ("[study]\nseed = 9223372036854775807\nrealizations = 2\n",
     "study.seed = 9223372036854775807: allowed an integer in [0, 9223372036854775806] (seed + r"),
    ('[overshoot]\nphi = ["a b"]\n', 'overshoot.phi = ["a b"]: allowed a list of distinct numbers'),
    ('[study]\n"a key" = { x = 1 }\n', 'study."a key" = {x = 1}: unknown key'),
]  # fmt: skip


@pytest.mark.parametrize("text,said", BAD)
def test_bad_input_is_refused_in_one_line_naming_the_key_and_the_range(schema, text, said):
    with pytest.raises(BadInput) as e:
        study_of(text, schema)
    msg = str(e.value)
    assert said in msg and "\n" not in msg


def test_read_study_refuses_by_name(tmp_path):
    with pytest.raises(BadInput, match="nothing.toml: cannot read"):
        spec.read_study(str(tmp_path / "nothing.toml"))
    (tmp_path / "bad.toml").write_text("[study\n")
    with pytest.raises(BadInput, match="bad.toml: invalid TOML"):
        spec.read_study(str(tmp_path / "bad.toml"))
    (tmp_path / "latin.toml").write_bytes(b"# \xe9\n")
    with pytest.raises(BadInput, match="latin.toml: not UTF-8 text"):
        spec.read_study(str(tmp_path / "latin.toml"))


def test_a_schema_without_changes_results_or_a_key_is_refused():
    rows = granshear.scenes.schema()
    with pytest.raises(BadInput, match="gives no changes_results for"):
        spec.load_schema([{k: v for k, v in r.items() if k != "changes_results"} for r in rows])
    partial = spec.load_schema([r for r in rows if r["key"] != "dt"])
    with pytest.raises(BadInput, match=r"schema has no \[run\] dt"):
        spec.validate({}, partial)


def test_values_are_shown_as_the_study_file_spells_them():
    assert spec.shown(True) == "true" and spec.shown(1e-3) == "0.001"
    assert spec.shown([1, "a"]) == '[1, "a"]' and spec.shown(float("inf")) == "inf"
    assert spec.shown({"a b": 1.0}) == '{"a b" = 1.0}'
    rule = {"min": None, "max": 1.0, "min_open": True, "max_open": True}
    assert spec.interval(rule) == "< 1"  # no bound is no bound, never "(-inf"
    assert spec.interval({**rule, "min": 0, "max": None, "min_open": False}) == ">= 0"
    assert spec.interval({**rule, "min": 0, "max_open": False}) == "in (0, 1]"
    assert spec.interval({**rule, "max": None}) == "of any finite value"


@settings(max_examples=40, deadline=None, database=None)
@given(st.floats(allow_nan=True, allow_infinity=True))
def test_a_rate_is_accepted_exactly_when_it_is_in_the_schemas_range(schema, rate):
    ok = rate == rate and 0 < rate <= 10
    try:
        s = spec.validate({"flow_curve": {"rates": [rate]}}, schema)
    except BadInput as e:
        assert not ok and "allowed a list of distinct numbers in (0, 10]" in str(e)
    else:
        assert ok and s["flow_curve"]["rates"] == [rate]


# ---- cache keys ----
def keys(schema, text, version=5):
    s = study_of(text, schema)
    every = tasks.tasks(s)
    return tasks.entries(schema, version, s, every), every


ONE = "[study]\nseed = 10\nrealizations = 1\nN0 = [32]\n[flow_curve]\nrates = [1e-2]\ntransient = 1.0\nwindow = 2.0\n"
NAME = "flow_curve/N32/rate0.01/r0"


def test_cache_keys_are_stable_and_cover_the_packing(schema):
    a, _ = keys(schema, ONE)
    b, _ = keys(schema, ONE)
    assert a == b and len(a[NAME]["run"]) == 16 and a[NAME]["run"] != a[NAME]["packing"]
    assert granshear.scenes.full_scene(a[NAME]["text"])["shear"]["rate"] == 0.01
    assert "[packing]" in a[NAME]["packing_text"] and "[shear]" not in a[NAME]["packing_text"]


@pytest.mark.parametrize(
    "old,new,packing_moves",
    [
        ("seed = 10", "seed = 11", True),
        ("N0 = [32]", "N0 = [32]\ndt = 0.04", True),
        ("window = 2.0", "window = 3.0", False),
        ("transient = 1.0", "transient = 0.5", False),
    ],
)
def test_a_result_changing_key_moves_the_key(schema, old, new, packing_moves):
    a, _ = keys(schema, ONE)
    b, _ = keys(schema, ONE.replace(old, new))
    assert a[NAME]["run"] != b[NAME]["run"]
    assert (a[NAME]["packing"] != b[NAME]["packing"]) == packing_moves


def test_the_results_version_moves_every_key_and_progress_moves_none(schema):
    a, every = keys(schema, ONE)
    b, _ = keys(schema, ONE, version=6)
    assert a[NAME]["run"] != b[NAME]["run"] and a[NAME]["packing"] != b[NAME]["packing"]
    noisy = [
        t._replace(scene={**t.scene, "run": {**t.scene["run"], "progress": True}}) for t in every
    ]
    assert tasks.canonical(schema, noisy[0].scene) == tasks.canonical(schema, every[0].scene)


def test_a_scene_granshears_parser_refuses_and_twin_tasks_are_refused(schema):
    s = study_of(ONE, schema)
    (t,) = tasks.tasks(s)
    bad = t._replace(scene={**t.scene, "run": {**t.scene["run"], "sample_evry": 10}})
    with pytest.raises(
        BadInput, match=r"scene flow_curve/N32/rate0.01/r0: \[run\] sample_evry is not a known key"
    ):
        tasks.entries(schema, 5, s, [bad])
    with pytest.raises(BadInput, match="are the same run"):
        tasks.entries(schema, 5, s, [t, t._replace(name="other")])


def test_the_cost_orders_longest_first(schema):
    source, raw = spec.read_study(TINY)
    s = spec.validate(raw, schema)
    every = tasks.tasks(s)
    fc = next(t for t in every if t.kind == "flow_curve" and t.param == 1e-3 and t.N0 == 48)
    assert tasks.cost(s, fc) == pytest.approx(48 * 3.0 / 1e-3)
    cf = next(t for t in every if t.kind == "constant_force")
    assert tasks.cost(s, cf) == 32 * 600.0
    ov = next(t for t in every if t.kind == "overshoot")
    assert tasks.cost(s, ov) == pytest.approx(32 * 0.3 / 1e-2)


def fake_granshear(tmp_path, version_line, name="granshear"):
    p = tmp_path / name
    p.write_text(f'#!/usr/bin/env bash\necho "{version_line}"\n')
    p.chmod(0o755)
    return str(p)


def test_the_results_version_is_the_binarys(tmp_path):
    assert tasks.results_version(fake_granshear(tmp_path, "granshear 1 (results version 7)")) == 7
    with pytest.raises(BadInput, match="no results version"):
        tasks.results_version(fake_granshear(tmp_path, "granshear 0.0.9", "old"))
    with pytest.raises(BadInput, match="`--version` failed"):
        tasks.results_version(str(tmp_path / "absent"))


# ---- the output directory ----
def test_out_must_be_a_writable_directory(tmp_path):
    cache.check_out(str(tmp_path / "new" / "deeper"))  # may be made: nothing created
    assert not (tmp_path / "new").exists()
    (tmp_path / "file").write_text("")
    with pytest.raises(BadInput, match="exists and is not a directory"):
        cache.check_out(str(tmp_path / "file"))
    with pytest.raises(BadInput, match="is not a directory"):
        cache.check_out(str(tmp_path / "file" / "under"))
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(stat.S_IRUSR | stat.S_IXUSR)
    if not os.access(ro, os.W_OK):  # root writes anyway
        with pytest.raises(BadInput, match="is not writable"):
            cache.check_out(str(ro / "out"))


def test_another_study_keeps_its_record(tmp_path, capsys):
    out = str(tmp_path)
    first = json.dumps({"study": 1}) + "\n"
    cache.record(out, first, b"seed = 1\n")
    cache.record_farm(out, first, {"mode": "local"})
    assert json.loads((tmp_path / "study.json").read_text())["farm"] == {"mode": "local"}
    cache.record(out, first, b"seed = 1\n")  # the same study, farm figures and all
    assert "held another study" not in capsys.readouterr().err
    second = json.dumps({"study": 2}) + "\n"
    cache.record(out, second, b"seed = 2\n")
    assert "held another study: its record is kept in" in capsys.readouterr().err
    (kept,) = (tmp_path / "studies").iterdir()
    assert (kept / "study.toml").read_bytes() == b"seed = 1\n"
    assert json.loads((kept / "study.json").read_text())["study"] == 1
    assert (tmp_path / "study.toml").read_bytes() == b"seed = 2\n"
    cache.record_farm(out, first, {"mode": "mpi"})  # another study's record: left alone
    assert "farm" not in json.loads((tmp_path / "study.json").read_text())
    assert not cache.same_study(b"not json", second)
    assert not cache.same_study(b"[1]", second)


def test_a_record_killed_before_its_rename_leaves_the_old_file(tmp_path, monkeypatch):
    out = str(tmp_path)
    cache.record(out, "old\n", b"a")

    def killed(src, dst):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        cache.record(out, json.dumps({"new": 1}) + "\n", b"b")
    monkeypatch.undo()
    assert (tmp_path / "study.json").read_text() == "old\n"
    left = [f for _, _, names in os.walk(out) for f in names if f.endswith(".tmp")]
    assert left == []  # no temporary left


def test_status_and_last_line(tmp_path):
    assert cache.status(str(tmp_path)) is None
    (tmp_path / "summary.json").write_text('{"status": "complete"}')
    assert cache.status(str(tmp_path)) == "complete"
    assert cache.last_line("a\nb\n") == "b" and cache.last_line("") == "no message"
    assert cache.read_bytes(str(tmp_path / "none")) is None


def test_planned_checks_everything_before_anything_is_written(tmp_path):
    if not (GRANSHEAR and os.access(GRANSHEAR, os.X_OK)):
        pytest.skip("no granshear binary (GRANSHEAR)")
    source, study, version, every, entries = tasks.planned(TINY, GRANSHEAR)
    assert source.startswith(b"# The tiny study") and len(every) == len(entries) == 28
    with pytest.raises(BadInput, match="--granshear .*: not an executable"):
        tasks.planned(TINY, str(tmp_path / "none"))
    bad = tmp_path / "bad.toml"
    bad.write_text("[study]\nrealizations = 0\n")
    with pytest.raises(BadInput, match=r"bad.toml: study.realizations = 0: allowed an integer"):
        tasks.planned(str(bad), GRANSHEAR)
    assert sorted(os.listdir(tmp_path)) == ["bad.toml"]
