"""granshear.lammps.speed: the benchmark's pure parts (argument parsers, row selection, scenes,
cache keys, table formatting on synthetic rows) and, with granshear and LAMMPS, its smallest
slice measured end to end (16 disks), cached, and not measured again."""

import argparse
import json
import os
import subprocess
import sys

import pytest

from granshear.lammps import speed as S
from granshear.lammps.data import read_data
from granshear.lammps.runner import BAD_ARGUMENTS, BadArguments, LammpsError
from granshear.scenes import plan, scene_text

HERE = os.path.dirname(os.path.abspath(__file__))
FAKE = os.path.join(HERE, "..", "fake_lmp")
GOLDEN = os.path.join(HERE, "..", "golden")


def args(*extra):
    return S.parse("doc", ["gs", "lmp", "w", *extra])


def test_argument_parsers():
    assert S.sizes_arg("16, 1024,") == [16, 1024]
    assert S.sizes_arg("65536") == [65536]
    for bad in ("8", "20000", "a,b"):
        with pytest.raises(argparse.ArgumentTypeError):
            S.sizes_arg(bad)
    assert S.choices_arg(["a", "b"])("b, a") == ["b", "a"]
    for bad in ("c", ",", ""):
        with pytest.raises(argparse.ArgumentTypeError):
            S.choices_arg(["a", "b"])(bad)
    assert S.threads_arg("1,2") == [1, 2]
    for bad in ("0", "x", ""):
        with pytest.raises(argparse.ArgumentTypeError):
            S.threads_arg(bad)


def test_parse(capsys):
    a = args()
    assert (a.sizes, a.cases, a.orders, a.temps) == (S.SIZES, S.CASES, S.ORDERS, list(S.TEMPS))
    assert (a.threads, a.repeats, a.only, a.list, a.fresh) == ([1, 2], 3, [], False, False)
    for bad in (["--repeats", "0"], ["--sizes", "8"], ["--cases", "periodic,nonsense"]):
        with pytest.raises(SystemExit) as e:
            args(*bad)
        assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        S.parse("the benchmark", ["--help"])
    assert e.value.code == 0 and "exit status:" in capsys.readouterr().out


def test_selected_rows():
    a = args("--sizes", "1024", "--cases", "periodic", "--only", "*/hot/granshear2t")
    assert [r[0] for r in S.selected_rows(a)] == [
        "periodic/1024/spatial/hot/granshear2t",
        "periodic/1024/shuffled/hot/granshear2t",
    ]
    a = args("--sizes", "16", "--cases", "periodic,shear", "--orders", "spatial", "--temps", "cold")
    rows = S.selected_rows(a)
    assert [r[0] for r in rows] == [
        "periodic/16/spatial/cold/lammps",
        "periodic/16/spatial/cold/granshear1t",
        "periodic/16/spatial/cold/granshear2t",
        "shear/1024/spatial/-/lammps",
        "shear/1024/spatial/-/granshear1t",
        "shear/1024/spatial/-/granshear2t",
    ]
    assert rows[3][1] == dict(case="shear", n=1024, temp="-", order="spatial")
    every = S.selected_rows(a, everything=True)
    assert len(every) == (len(S.SIZES) + 1) * 4 * 3 + 2 * 3  # the asked 16 joins the sizes
    assert S.name_of(rows[0][1]) == "periodic16_cold_spatial" and S.name_of(rows[3][1]) == "shear"


def test_scenes_are_granshears():
    """Every scene the benchmark writes passes granshear's parser; the step counts are its
    own."""
    assert (S.steps_of(1024), S.steps_of(65536)) == (2000, 200)
    for d in (
        dict(case="periodic", n=1024, temp="hot", order="spatial"),
        dict(case="shear", n=1024, temp="-", order="spatial"),
        dict(case="shear65536", n=65536, temp="-", order="spatial"),
    ):
        scene = S.scene_of(d, 2)
        scene_text(scene)
        assert scene["run"]["threads"] == 2 and scene["run"]["progress"] is False
    periodic = os.path.join(GOLDEN, "quenched_085.data")
    assert plan(S.periodic_scene(64, 2000, 1), periodic)["steps"] == 2000
    assert plan(S.shear_scene("shear65536", 1), os.path.join(GOLDEN, "walled.data"))["steps"] == 200


def test_cache(tmp_path):
    w = str(tmp_path)
    assert S.load_cache(w) == {"version": S.CACHE_VERSION, "rows": {}}
    cache = {"version": S.CACHE_VERSION, "rows": {"r": {"runs": [1]}}}
    S.save_cache(w, cache)
    assert S.load_cache(w) == cache
    assert S.load_cache(w, fresh=True)["rows"] == {}
    (tmp_path / "speed-cache.json").write_text(json.dumps({"version": -1, "rows": {"r": 1}}))
    assert S.load_cache(w)["rows"] == {}


def test_fingerprint():
    s = S.Settings(args=args(), work="w", granshear_sha="abc", lmp_id={"command": ["lmp"]})
    assert S.fingerprint(s, "lammps", 1) == dict(lmp={"command": ["lmp"]}, rss=False)
    s.gnu_time = "/usr/bin/time"
    assert S.fingerprint(s, "granshear2t", 2) == dict(granshear="abc", threads=2, rss=True)
    assert S.fingerprint(s, "granshear2t", 2) != S.fingerprint(s, "granshear1t", 1)


def test_fmt():
    assert S.fmt(None) == "—"
    assert S.fmt(1.234e7) == "1.23e7" and S.fmt(1.5e12) == "1.50e12"
    assert S.fmt(0.977, "ratio") == "0.98" and S.fmt(1048576, "int") == "1,048,576"
    assert S.fmt(12.345, "ns") == "12.3"


def run(rate, natoms=100, steps=2000, rss=1024, builds=7):
    return dict(rate=rate, seconds=1.0, steps=steps, natoms=natoms, rss_kB=rss, list_builds=builds)


def synthetic_cache():
    rows = {
        "periodic/16/spatial/cold/lammps": [run(1e6), run(2e6), run(3e6)],
        "periodic/16/shuffled/cold/lammps": [run(1.5e6)],
        "periodic/16/spatial/cold/granshear1t": [run(4e6, rss=None, builds=None)],
        "periodic/16/spatial/cold/granshear2t": [run(8e6)],
        "shear/1024/spatial/-/granshear1t": [run(5e6, natoms=1100, steps=20000)],
    }
    return {"version": 1, "rows": {k: {"runs": v} for k, v in rows.items()}}


def test_row_stats_and_baseline():
    cache = synthetic_cache()
    st = S.row_stats(cache, "periodic/16/spatial/cold/lammps")
    assert st["rate"] == 2e6 and st["ns"] == 500.0 and st["runs"] == 3
    assert st["spread"] == pytest.approx(2.0) and st["rss_per_disk"] == 1024 * 1024 / 100
    assert st["builds"] == 7
    g = S.row_stats(cache, "periodic/16/spatial/cold/granshear1t")
    assert g["rss_per_disk"] is None and g["builds"] is None
    assert S.row_stats(cache, "absent") is None
    base, text = S.baseline(cache, dict(case="periodic", n=16, temp="cold", order="shuffled"))
    assert base == 2e6 and text == "2.00e6 (spatial)"
    base, text = S.baseline(cache, dict(case="periodic", n=16, temp="hot", order="spatial"))
    assert (base, text) == (None, "—")
    cache["rows"].pop("periodic/16/shuffled/cold/lammps")
    _, text = S.baseline(cache, dict(case="periodic", n=16, temp="cold", order="spatial"))
    assert text == "2.00e6 (spatial, the only order measured)"


def test_tables():
    cache = synthetic_cache()
    a = args("--sizes", "16", "--orders", "spatial", "--temps", "cold", "--cases", "periodic,shear")
    rows = S.selected_rows(a)
    lines = S.tables(cache, rows, [1, 2], {1: (0.12, "x"), 2: (None, "not measured")})
    assert lines[0].startswith("| case | N | order | temp | steps | LAMMPS atom-steps/s (baseline)")
    # 120 B at 0.12 GB/s take 1000 ns: a 250 ns step would be 4 times faster than memory allows.
    assert lines[2] == (
        "| periodic | 100 | spatial | cold | 2,000 | 2.00e6 (spatial) | 2.00e6 | 4.00e6 | 2.00 "
        "| 8.00e6 | 2.00 | 4.00 | 10,486 | — | 250.0 | 125.0 | 4.00 | — | — | 500.0 | 7 / — "
        "| 3, 200% / 1, 0% / 1, 0% |"
    )
    assert "bandwidth use 1t | bandwidth use 2t" in lines[0]
    assert lines[3].startswith("| shear | 1,100 | spatial | - | 20,000 | — | — | 5.00e6 | — |")
    assert "Cost per atom-step against N (ns; granshear 1t · 2t · LAMMPS):" in lines
    assert lines[-1] == "| 16 | 250.0 · 125.0 · 500.0 |"  # no profile: no profile table
    one = S.tables(cache, rows, [1])
    assert "granshear 2t" not in one[0] and one[-1] == "| 16 | 250.0 · 500.0 |"
    assert S.tables({"rows": {}}, [], [1]) == S.tables({"rows": {}}, [], [1])[:2]
    assert S.bandwidth_use(20.0, 30.0) == pytest.approx(0.2)
    assert S.bandwidth_use(None, 30.0) is None and S.bandwidth_use(20.0, None) is None


def synthetic_profile(natoms=100, pairs=250.0):
    """A profile as S.profile returns it: 11 evaluations of a pair loop over 250 pairs at 80
    instructions each (`pairs` the listed pairs the summary reports), 10 steps of 300
    instructions per disk, 2 builds of 1,500 per disk."""
    return dict(
        fingerprint=dict(granshear="sha", valgrind="valgrind-3"),
        steps=10,
        natoms=natoms,
        listed_pairs=pairs,
        instructions="avx2",
        pair_loop=dict(count=11, cost=dict(Ir=11 * 250 * 80, Bc=0, Bcm=11 * 250 * 0.25)),
        step=dict(count=10, cost=dict(Ir=10 * natoms * 300, Bc=0, Bcm=0)),
        build=dict(count=2, cost=dict(Ir=2 * natoms * 1500, Bc=0, Bcm=0)),
    )


def test_profile_stats_and_table():
    st = S.profile_stats(synthetic_profile())
    assert st["pairs_per_disk"] == 2.5 and st["ir_per_pair"] == 80 and st["misses_per_pair"] == 0.25
    assert st["ir_per_atom_step"] == 300 and st["build_ir_per_disk"] == 1500
    assert (st["evaluations"], st["builds"], st["steps"]) == (11, 2, 10)
    assert S.profile_stats(None) is None
    none = S.profile_stats(synthetic_profile(pairs=None))  # the reference engine keeps no list
    assert none["pairs_per_disk"] is None and none["ir_per_pair"] is None
    a = args("--sizes", "16", "--orders", "spatial", "--temps", "cold", "--cases", "periodic")
    rows = S.selected_rows(a)
    profiles = {"periodic/16/spatial/cold": synthetic_profile()}
    lines = S.tables(synthetic_cache(), rows, [1, 2], profiles=profiles)
    assert "| — | — | 80.0 | 500.0 |" in lines[2]  # the main table's instructions per pair
    at = next(
        k for k, ln in enumerate(lines) if ln.startswith("| case | N | order | temp | steps pro")
    )
    assert lines[at].endswith("| list build: instructions per disk | evaluations / list builds |")
    assert lines[at + 2] == (
        "| periodic | 100 | spatial | cold | 10 | avx2 | 2.50 | 80.0 | 0.25 | 300.0 | 1,500 "
        "| 11 / 2 |"
    )
    assert S.profile_table({}, rows) == []


def test_profile_steps_and_scene():
    assert S.profile_steps(16, 2000) == 2000  # never more than the row's own
    assert S.profile_steps(4096, 2000) == S.PROFILE_ATOM_STEPS // 4096
    assert S.profile_steps(1048576, 200) == S.PROFILE_MIN_STEPS
    d = dict(case="periodic", n=4096, temp="cold", order="spatial")
    sc = S.profile_scene(d, 30)
    assert sc["run"]["threads"] == 1 and sc["run"]["sample_every"] == 30
    assert plan(sc)["steps"] == 30
    shear = S.profile_scene(dict(case="shear", n=1024, temp="-", order="spatial"), 40)
    assert plan(shear)["steps"] == 40 and "sample_every" not in shear["run"]


def test_header():
    s = S.Settings(
        args=args("--repeats", "2"),
        work="w",
        granshear="/bin/gs",
        lmp="lmp",
        granshear_version="granshear 0.1.0",
        granshear_sha="0123456789abcdef",
        lmp_version="LAMMPS (x)",
    )
    bw = {1: (10.0, "10.0 GB/s"), 2: (15.0, "15.0 GB/s")}
    out = S.header(s, bw, "start", now="end", argv=["speed.py", "a b"])
    assert out[2].endswith("speed.py 'a b'`") and out[3] == "- date: start to end"
    assert "(sha256 0123456789ab)" in out[4]
    assert "- two-thread ceiling of a memory-bound code (triad 2 threads / 1 thread): 1.50" in out
    assert any("median of its runs (2 asked)" in ln for ln in out)
    assert any("as this script's child" in ln for ln in out)
    assert "machine: " in out[6]


def test_triad(tmp_path):
    assert S.triad(None, 1) == (None, "not measured (--triad none)")
    assert S.triad(str(tmp_path / "absent"), 1)[1].startswith("not measured: no triad program")
    good = tmp_path / "good"
    good.write_text('#!/bin/sh\necho "triad: $OMP_NUM_THREADS threads 12.5 GB/s"\n')
    good.chmod(0o755)
    assert S.triad(str(good), 2) == (12.5, "triad: 2 threads 12.5 GB/s")
    bad = tmp_path / "bad"
    bad.write_text("#!/bin/sh\necho nothing\n")
    bad.chmod(0o755)
    with pytest.raises(RuntimeError, match="no GB/s figure"):
        S.triad(str(bad), 1)
    bad.write_text("#!/bin/sh\nexit 3\n")
    with pytest.raises(subprocess.CalledProcessError):
        S.triad(str(bad), 1)


def test_measured(tmp_path):
    log = str(tmp_path / "x.log")
    rc, text, rss = S.measured(
        ["sh", "-c", "echo $OMP_NUM_THREADS; exit 3"], log, None, env_threads=4
    )
    assert (rc, text) == (3, "4\n") and rss > 0
    if os.access("/usr/bin/time", os.X_OK):
        rc, text, rss = S.measured(["sh", "-c", "exit 0"], log, "/usr/bin/time")
        assert rc == 0 and rss > 0
        rc, text, rss = S.measured(["sh", "-c", "exit 2"], log, "/usr/bin/time")
        assert rc == 2 and rss > 0  # GNU time's "exited with non-zero status" line comes first


def test_in_child(tmp_path):
    S.in_child(lambda path, text: open(path, "w").write(text), str(tmp_path / "c"), "done")
    assert (tmp_path / "c").read_text() == "done"

    def fails(*_):
        raise ValueError("no")

    with pytest.raises(RuntimeError, match="writing the data files"):
        S.in_child(fails, 1, 2, 3)


def test_settings(tmp_path, program):
    with pytest.raises(BadArguments, match="GRANSHEAR 'gs' is not an executable program"):
        S.settings(args())
    a = S.parse(
        "doc", [program, os.path.join(FAKE, "garbage.sh"), str(tmp_path), "--triad", "none"]
    )
    s = S.identify(S.settings(a))
    assert s.granshear == os.path.abspath(program) and s.triad is None
    assert s.granshear_sha and s.granshear_version.startswith("granshear")
    assert s.lmp_id["sha256"] and s.lmp_version == "fake lmp: all is well"
    a = S.parse("doc", [program, "no-such-lammps", str(tmp_path), "--gnu-time", "/absent"])
    s = S.settings(a)
    with pytest.raises(LammpsError, match="no LAMMPS program"):
        S.identify(s)
    assert s.gnu_time is None
    assert s.triad == os.path.join(os.path.dirname(s.granshear), "granshear_triad")


SPEED = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "validation", "lammps")


@pytest.mark.parametrize("how", ["no granshear", "no row"])
def test_bad_arguments_exit_2_in_one_line(tmp_path, program, how):
    """speed.py with no granshear program, or a selection of no rows, is bad arguments: exit 2,
    one line, no traceback and no WORKDIR (a missing granshear was a RuntimeError, exit 3)."""
    work = tmp_path / "w"
    gs, extra = (
        (str(tmp_path / "none"), []) if how == "no granshear" else (program, ["--only", "x"])
    )
    cmd = [sys.executable, os.path.join(SPEED, "speed.py"), gs, "lmp", str(work), *extra]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == BAD_ARGUMENTS, r.stderr
    assert len(r.stderr.splitlines()) == 1 and "Traceback" not in r.stderr
    want = "is not an executable program" if how == "no granshear" else "no row selected"
    assert r.stderr.startswith("speed: bad input: ") and want in r.stderr
    assert not work.exists()


def test_start_files(tmp_path):
    """Spatial and shuffled starts hold the same disks with the same velocities, renumbered."""
    w = str(tmp_path)
    S.write_starts(w, os.path.join(GOLDEN, "quenched_085.data"), 64, ["cold"], S.ORDERS, "p")
    a, b = (read_data(os.path.join(w, f"p_cold_{o}.data")) for o in S.ORDERS)

    def state(d):
        return sorted(tuple(w[1:6]) + tuple(d.velocities[i][1:3]) for i, w in d.atoms.items())

    assert state(a) == state(b) and list(a.atoms) == list(b.atoms) == list(range(1, 65))
    assert [w[4] for w in a.atoms.values()] != [w[4] for w in b.atoms.values()]
    text = open(os.path.join(w, "p_cold_spatial.in")).read()
    assert "run 2000" in text and "timestep 0.05" in text
    # Written once: an existing input is kept.
    os.remove(os.path.join(w, "p_cold_shuffled.data"))
    S.write_starts(w, os.path.join(GOLDEN, "quenched_085.data"), 64, ["cold"], S.ORDERS, "p")
    assert not os.path.exists(os.path.join(w, "p_cold_shuffled.data"))


def test_shear_input(tmp_path):
    w = str(tmp_path)
    S.write_shear_input(w, os.path.join(GOLDEN, "walled.data"), "shear65536")
    text = open(os.path.join(w, "shear65536.in")).read()
    assert "compute tp bulk temp/profile 1 0 0 y 7" in text and "run 200" in text
    assert "thermo 10" in text


def test_smallest_slice_end_to_end(program, lmp, tmp_path, capsys):
    """16 disks, periodic, spatial, cold, one thread, one run; the rerun measures nothing; a
    tiled packing of 4096 k² is written (k = 1 from a quenched 4096-disk file is too slow here,
    so the tiling itself is tested in test_lammps_data)."""
    a = S.parse(
        "doc",
        [program, lmp, str(tmp_path), "--sizes", "16", "--cases", "periodic", "--orders",
         "spatial", "--temps", "cold", "--threads", "1", "--repeats", "1", "--triad", "none"],
    )  # fmt: skip
    s = S.identify(S.settings(a))
    rows = S.selected_rows(a)
    S.prepare(s, rows)
    cache = S.load_cache(s.work)
    S.measure_all(s, rows, cache)
    assert "speed: [1/1] periodic/16/spatial/cold/granshear1t" in capsys.readouterr().out
    text = S.report(s, cache, {1: S.triad(None, 1)}, "start")
    assert "| periodic | 16 | spatial | cold | 2,000 |" in text
    for f in ("speed.md", "speed.json", "speed-cache.json"):
        assert os.path.exists(os.path.join(s.work, f))
    S.prepare(s, rows)  # everything in place: nothing is redone
    cache = S.load_cache(s.work)
    S.measure_all(s, rows, cache)
    assert "speed: [" not in capsys.readouterr().out
    # Another binary's measurements are dropped and measured again.
    s.granshear_sha = "other"
    S.measure_all(s, rows, cache)
    assert "granshear1t" in capsys.readouterr().out


def test_a_profile_end_to_end(program, tmp_path, capsys):
    """The smallest slice's granshear row profiled under valgrind (skipped without valgrind), once:
    a second call finds it cached; the report shows it."""
    a = S.parse(
        "doc",
        [program, "lmp", str(tmp_path), "--sizes", "16", "--cases", "periodic", "--orders",
         "spatial", "--temps", "cold", "--threads", "1", "--triad", "none"],
    )  # fmt: skip
    s = S.settings(a)
    s.valgrind = S.callgrind.valgrind()
    if not s.valgrind:
        pytest.skip("no valgrind on PATH")
    s.valgrind_version, s.granshear_sha = "valgrind-x", "sha"
    rows = [r for r in S.selected_rows(a) if r[2] != "lammps"]
    S.prepare(s, rows)
    cache = S.load_cache(s.work)
    S.profile_all(s, rows, cache)
    assert "speed: profiling periodic/16/spatial/cold under callgrind" in capsys.readouterr().out
    st = S.profile_stats(cache["profiles"]["periodic/16/spatial/cold"])
    assert st["steps"] == 2000 and st["evaluations"] >= 2000 and st["builds"] >= 1
    assert st["instructions"] in ("avx2", "baseline") and st["pairs_per_disk"] > 1
    assert 10 < st["ir_per_pair"] < 1000 and 0 <= st["misses_per_pair"] < 10
    S.profile_all(s, rows, cache)
    assert "profiling" not in capsys.readouterr().out
    assert S.load_cache(s.work)["profiles"].keys() == {"periodic/16/spatial/cold"}
    s.args.profile_max = 8  # too small for any row: nothing profiled, nothing dropped
    S.profile_all(s, rows, S.load_cache(s.work, fresh=True))
    assert "profiling" not in capsys.readouterr().out


def test_a_lammps_run_with_a_dangerous_build_is_not_measured():
    ok = "Neighbor list builds = 19\nDangerous builds = 0\n"
    assert S.neighbour_builds(ok, "row") == 19
    with pytest.raises(LammpsError, match="row: 16 of LAMMPS's 19 list builds were dangerous"):
        S.neighbour_builds("Neighbor list builds = 19\nDangerous builds = 16\n", "row")
    for partial in ("Neighbor list builds = 19\n", "Dangerous builds = 0\n", ""):
        with pytest.raises(LammpsError, match="no count"):
            S.neighbour_builds(partial, "row")


def test_a_failed_lammps_run_is_a_lammps_error(program, tmp_path):
    a = S.parse(
        "doc", [program, os.path.join(FAKE, "exit_nonzero.sh"), str(tmp_path), "--sizes", "16"]
    )
    s = S.settings(a)
    s.gnu_time = None
    os.makedirs(s.work, exist_ok=True)
    open(os.path.join(s.work, "periodic16_cold_spatial.data"), "w").write("\n3 atoms\n")
    d = dict(case="periodic", n=16, temp="cold", order="spatial")
    with pytest.raises(LammpsError, match="exited 7"):
        S.measure(s, "periodic/16/spatial/cold/lammps", d, "lammps", 1)
