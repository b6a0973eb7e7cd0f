"""The Python package against the command (issue 23 §1): granshear.forces on arrays gives what
`granshear forces` gives for the same state; granshear.check on files gives the verdict
`granshear check` gives, JSON and exit code identical; check on arrays judges as the command
does (its own forces agree on a moving state, zero forces at a quenched packing are not judged);
bad arrays are refused naming the array; assert_agrees fails carrying the table.

Run by ctest (`python_package`) with PYTHONPATH=build/python and GRANSHEAR=build/granshear."""

import inspect
import json
import os
import subprocess

import numpy as np
import pytest

import granshear
from granshear import facts, scenes
from granshear.testing import assert_agrees

GRANSHEAR = os.environ.get("GRANSHEAR", "granshear")


def run(*args, **kw):
    return subprocess.run([GRANSHEAR, *args], capture_output=True, text=True, **kw)


def python_m(*args):
    """python3 -m granshear ARGS."""
    return subprocess.run(
        ["/usr/bin/python3", "-m", "granshear", *args], capture_output=True, text=True
    )


@pytest.fixture(scope="module")
def packing(tmp_path_factory):
    """A prepared (quenched, walled) packing of N0 256 and granshear's own forces for it."""
    d = tmp_path_factory.mktemp("packing")
    (d / "scene.toml").write_text("[packing]\nN0 = 256\n")
    assert run("prepare", str(d / "scene.toml"), "-o", str(d / "p.data")).returncode == 0
    assert (
        run("forces", str(d / "p.data"), str(d / "scene.toml"), "-o", str(d / "f.json")).returncode
        == 0
    )
    return d, json.loads((d / "f.json").read_text())


def packing_arrays(path):
    """A granshear data file's state as check's frame arrays (roles from the types granshear
    writes, MODEL.md §2b)."""
    with open(path) as f:
        lines = f.read().splitlines()
    k = lines.index("Atoms # sphere") + 2
    atoms = []
    while k < len(lines) and lines[k].strip():
        atoms.append(lines[k].split())
        k += 1
    box = [ln.split() for ln in lines if ln.endswith("xlo xhi") or ln.endswith("ylo yhi")]
    xlo, h = float(box[0][0]), -float(box[1][0])
    types = np.array([int(a[1]) for a in atoms])
    return dict(
        positions=np.array([[float(a[4]) - xlo, float(a[5])] for a in atoms]),
        diameters=np.array([float(a[2]) for a in atoms]),
        box=(float(box[0][1]) - xlo, float(box[1][1]) - h),
        walled=True,
        roles=np.array([granshear.ROLES[facts.role_of_type(t)] for t in types]),
        ids=np.array([int(a[0]) for a in atoms]),
    )


def moving_state(seed=3, n=60):
    """A periodic, overlapping, moving state of small and large disks."""
    rng = np.random.default_rng(seed)
    L = 7.0
    return dict(
        positions=rng.uniform(0, L, (n, 2)),
        diameters=np.where(np.arange(n) % 2 == 0, 1.0, 1.4),
        velocities=rng.normal(0, 0.05, (n, 2)),
        box=(L, L),
    )


def test_forces_are_the_commands_for_the_same_state(packing, tmp_path):
    d, want = packing
    s = moving_state()
    got = granshear.forces(s["positions"], s["diameters"], box=s["box"], velocities=s["velocities"])
    ref = granshear.forces(
        s["positions"], s["diameters"], box=s["box"], velocities=s["velocities"], engine="reference"
    )
    assert np.max(np.abs(got["fx"] - ref["fx"])) < 1e-14
    assert got["contact_pairs"] == ref["contact_pairs"] > 0
    # The command's answer for its packing, from the data file's arrays.
    a = packing_arrays(d / "p.data")
    ids = a["ids"]
    f = granshear.forces(
        a["positions"], a["diameters"], box=a["box"], walled=True, roles=a["roles"], ids=ids
    )
    order = np.argsort(ids)
    assert want["id"] == sorted(ids.tolist())
    assert np.max(np.abs(f["fx"][order] - np.array(want["fx"]))) < 1e-15
    assert f["energy"] == pytest.approx(want["potential_energy"], rel=1e-12)
    assert f["virial_bulk"]["xy"] == pytest.approx(want["virial_bulk"]["xy"], rel=1e-12)
    assert f["top_force_x"] == pytest.approx(want["top_force_x"], rel=1e-12, abs=1e-300)


def test_the_forces_defaults_are_the_default_scenes():
    """granshear.forces' keyword defaults are a public signature, so they are literals: they
    must stay the default scene's, as the C++ states it."""
    given = {k: p.default for k, p in inspect.signature(granshear.forces).parameters.items()}
    full = scenes.full_scene({})
    assert (given["epsilon"], given["damping"]) == (
        full["interaction"]["epsilon"],
        full["interaction"]["damping"],
    )
    assert (given["engine"], given["skin"]) == (full["run"]["engine"], full["run"]["skin"])


def test_check_on_files_is_the_command(packing, tmp_path):
    d, want = packing
    rows = zip(want["id"], want["fx"], want["fy"])
    (tmp_path / "own.csv").write_text(
        "id,fx,fy\n" + "".join(f"{i},{x!r},{y!r}\n" for i, x, y in rows)
    )
    v = want["virial_all"]
    (tmp_path / "w.csv").write_text(f"virial_xx,virial_xy\n{v['xx']:.17g},{v['xy']:.17g}\n")
    for values in ([], ["--values", str(tmp_path / "w.csv")]):
        args = [
            str(d / "p.data"),
            str(d / "scene.toml"),
            "--forces",
            str(tmp_path / "own.csv"),
            *values,
        ]
        cmd = run("check", *args, "--json", str(tmp_path / "v.json"))
        py = granshear.check(
            d / "p.data",
            d / "scene.toml",
            forces=tmp_path / "own.csv",
            values=str(tmp_path / "w.csv") if values else None,
        )
        assert py.exit_code == cmd.returncode
        assert py.json == json.loads((tmp_path / "v.json").read_text())
        assert py.table == cmd.stdout
    assert py.verdict == "agree"  # with the virial
    bad = granshear.check(tmp_path / "missing.dump")
    assert (bad.verdict, bad.exit_code) == ("bad_input", 2) and "missing.dump" in bad.error


def test_check_on_arrays(packing):
    s = moving_state()
    f = granshear.forces(s["positions"], s["diameters"], box=s["box"], velocities=s["velocities"])
    v = granshear.check(frames=[dict(s, fx=f["fx"], fy=f["fy"])])
    assert v.verdict == "agree", v.table
    powers = {p["model"]: p["caught"] for p in v.json["power"]}
    assert powers["zero"] and powers["k_small_large"] and powers["no_damping"]
    wrong = dict(s, fx=f["fx"] * 1.001, fy=f["fy"] * 1.001)
    assert granshear.check(frames=[wrong]).verdict == "disagree"
    # At a force-balanced packing zero forces, and the right ones, are not judged, never agreed.
    d, _ = packing
    a = packing_arrays(d / "p.data")
    own = granshear.forces(
        a["positions"], a["diameters"], box=a["box"], walled=True, roles=a["roles"]
    )
    n = len(a["ids"])
    for fx, fy in ((np.zeros(n), np.zeros(n)), (own["fx"], own["fy"])):
        v = granshear.check(frames=[dict(a, fx=fx, fy=fy)])
        assert (v.verdict, v.exit_code) == ("not_judged", 2), v.table
        assert "force-balanced" in v.json["not_judged_because"]


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(positions=np.zeros((60, 3))), "positions: expected shape (N, 2)"),
        (dict(diameters=np.ones(59)), "diameters: expected shape (60,), got (59,)"),
        (dict(velocities=np.full((60, 2), np.nan)), "velocities[0] = nan is not finite"),
        (dict(ids=np.r_[np.arange(1, 60), 1]), "ids[59]: atom id 1 appears twice"),
        (dict(roles=["bulk"] * 59 + ["top"]), "is a boundary disk but the box is periodic"),
        (dict(roles=["bulk"] * 59 + ["wall"]), "'wall' is not a role"),
        (dict(box=(7.0, -1.0)), "box Ly = -1.000000: allowed a finite length > 0"),
    ],
)
def test_bad_arrays_are_refused_naming_the_array(change, message):
    s = dict(moving_state(), **change)
    with pytest.raises(ValueError) as e:
        granshear.forces(
            s["positions"],
            s["diameters"],
            box=s["box"],
            velocities=s["velocities"],
            ids=s.get("ids"),
            roles=s.get("roles"),
        )
    assert message in str(e.value)


def test_assert_agrees_fails_carrying_the_table():
    s = moving_state()
    f = granshear.forces(s["positions"], s["diameters"], box=s["box"], velocities=s["velocities"])
    assert assert_agrees(frames=[dict(s, fx=f["fx"], fy=f["fy"])]).agree
    with pytest.raises(AssertionError) as e:
        assert_agrees(frames=[dict(s, fx=-f["fx"], fy=-f["fy"])])
    assert "granshear check: disagree (exit 1)" in str(e.value)
    assert "disagreement: force (cells)" in str(e.value)


def test_python_m_granshear_check_is_the_command(packing, tmp_path):
    d, want = packing
    rows = zip(want["id"], want["fx"], want["fy"])
    (tmp_path / "own.csv").write_text(
        "id,fx,fy\n" + "".join(f"{i},{x!r},{y!r}\n" for i, x, y in rows)
    )
    args = [
        "check",
        str(d / "p.data"),
        "--forces",
        str(tmp_path / "own.csv"),
        "--tol",
        "force=1e-9",
    ]
    cmd = run(*args, "--json", str(tmp_path / "c.json"), "--junit", str(tmp_path / "c.xml"))
    py = python_m(*args, "--json", str(tmp_path / "p.json"), "--junit", str(tmp_path / "p.xml"))
    assert (py.returncode, py.stdout) == (cmd.returncode, cmd.stdout) == (2, cmd.stdout)
    assert (tmp_path / "p.json").read_text() == (tmp_path / "c.json").read_text()
    assert (tmp_path / "p.xml").read_text() == (tmp_path / "c.xml").read_text()
    # Bad input and a bad output: exit 2, as the command.
    bad = python_m("check", str(d / "p.data"), "--json", str(d / "p.data"))
    assert bad.returncode == 2 and "is the input file" in bad.stderr
    tol = python_m("check", str(d / "p.data"), "--tol", "force=2")
    assert tol.returncode == 2 and "FACTOR in (0, 1)" in tol.stderr


def gsd_file(path, s, fx, fy, step=0):
    """A GSD file written by gsd's own writer: positions float32 (as HOOMD stores them), the
    other code's forces logged as particles/net_force."""
    import gsd.hoomd

    frame = getattr(gsd.hoomd, "Frame", None) or gsd.hoomd.Snapshot
    f = frame()
    n = len(s["diameters"])
    f.configuration.step = step
    f.configuration.box = [s["box"][0], s["box"][1], 1.0, 0, 0, 0]
    f.configuration.dimensions = 2
    f.particles.N = n
    f.particles.types = ["bulk"]
    f.particles.typeid = np.zeros(n, dtype=np.uint32)
    f.particles.position = np.c_[s["positions"] - 0.5 * np.array(s["box"]), np.zeros(n)]
    f.particles.velocity = np.c_[s["velocities"], np.zeros(n)]
    f.particles.diameter = s["diameters"]
    f.log["particles/net_force"] = np.c_[fx, fy, np.zeros(n)]
    with gsd.hoomd.open(str(path), "wb") as t:
        t.append(f)


def test_a_gsd_file_written_by_gsd_is_checked(tmp_path):
    from granshear import formats

    s = moving_state()
    f = granshear.forces(s["positions"], s["diameters"], box=s["box"], velocities=s["velocities"])
    gsd_file(tmp_path / "t.gsd", s, f["fx"], f["fy"])
    frames = formats.read(tmp_path / "t.gsd")
    assert frames[0]["positions"].shape == (60, 2)
    # float32 positions move forces by ~1e-6: not judged at round-off, judged at 1e-4.
    assert granshear.check(frames=frames).verdict == "not_judged"
    v = granshear.check(frames=frames, tol={"force": 1e-4})
    assert v.verdict == "agree", v.table
    gsd_file(tmp_path / "bug.gsd", s, 1.01 * f["fx"], 1.01 * f["fy"])
    bad = granshear.check(frames=formats.read(tmp_path / "bug.gsd"), tol={"force": 1e-4})
    assert bad.verdict == "disagree"
    cmd = python_m("check", str(tmp_path / "bug.gsd"), "--tol", "force=1e-4")
    assert cmd.returncode == 1 and "disagreement: force" in cmd.stdout


def test_an_extended_xyz_file_written_by_ase_is_checked(tmp_path):
    import ase
    import ase.io
    from ase.calculators.singlepoint import SinglePointCalculator
    from granshear import formats

    s = moving_state()
    f = granshear.forces(s["positions"], s["diameters"], box=s["box"], velocities=s["velocities"])

    def write(path, fx, fy):
        n = len(s["diameters"])
        at = ase.Atoms(
            "X" * n,
            positions=np.c_[s["positions"], np.zeros(n)],
            cell=[s["box"][0], s["box"][1], 1.0],
            pbc=[True, True, False],
        )
        at.set_masses(np.ones(n))
        at.set_velocities(np.c_[s["velocities"], np.zeros(n)])
        at.arrays["diameter"] = np.asarray(s["diameters"], dtype=float)
        at.calc = SinglePointCalculator(at, forces=np.c_[fx, fy, np.zeros(n)])
        ase.io.write(str(path), at, format="extxyz")

    write(tmp_path / "t.xyz", f["fx"], f["fy"])
    frames = formats.read(tmp_path / "t.xyz")
    # ASE prints %16.8f: judged from a tolerance of 1e-5 of the force scale on.
    assert granshear.check(frames=frames).verdict == "not_judged"
    v = granshear.check(frames=frames, tol={"force": 1e-5})
    assert v.verdict == "agree", v.table
    write(tmp_path / "bug.xyz", -f["fx"], -f["fy"])
    assert (
        granshear.check(frames=formats.read(tmp_path / "bug.xyz"), tol={"force": 1e-5}).verdict
        == "disagree"
    )


def test_a_test_state_discriminates_where_a_packing_does_not(tmp_path):
    from granshear import formats
    from granshear.testing import state

    s = state()
    caught = {p["model"]: p["caught"] for p in s["power"]["power"]}
    for m in (
        "zero",
        "sign",
        "epsilon",
        "k_small_small",
        "k_small_large",
        "k_large_large",
        "k_bulk_boundary",
        "k_geometric",
        "sigma_geometric",
        "no_damping",
        "half_damping",
    ):
        assert caught[m], m
    frame = {
        k: s[k] for k in ("positions", "diameters", "velocities", "roles", "ids", "box", "walled")
    }
    f = granshear.forces(
        frame["positions"],
        frame["diameters"],
        box=frame["box"],
        walled=True,
        velocities=frame["velocities"],
        roles=frame["roles"],
        ids=frame["ids"],
    )
    good = granshear.check(frames=[dict(frame, fx=f["fx"], fy=f["fy"])])
    assert good.verdict == "agree", good.table
    zero = granshear.check(frames=[dict(frame, fx=0 * f["fx"], fy=0 * f["fy"])])
    assert zero.verdict == "disagree"
    # Written as GSD and extended XYZ by their own libraries, read back and judged. Pairs within
    # 1e-12 of contact may touch or not after 8 printed decimals (a dashpot's b|v_n| either way),
    # so such a state is not judged from extended XYZ; without them it agrees. GSD's float32
    # positions leave every pair within 4e-6 of contact in doubt in this 35-sigma box: not judged.
    loose = state(near_contact=0)
    frame0 = {k: loose[k] for k in frame}
    f0 = granshear.forces(
        frame0["positions"],
        frame0["diameters"],
        box=frame0["box"],
        walled=True,
        velocities=frame0["velocities"],
        roles=frame0["roles"],
    )
    formats.write(tmp_path / "s.xyz", dict(frame, fx=f["fx"], fy=f["fy"]))
    v = granshear.check(frames=formats.read(tmp_path / "s.xyz"), tol={"force": 1e-5})
    assert v.verdict == "not_judged", v.table
    formats.write(tmp_path / "s.xyz", dict(frame0, fx=f0["fx"], fy=f0["fy"]))
    v = granshear.check(frames=formats.read(tmp_path / "s.xyz"), tol={"force": 1e-5})
    assert v.verdict == "agree", v.table
    formats.write(tmp_path / "s.gsd", dict(frame0, fx=f0["fx"], fy=f0["fy"]))
    v = granshear.check(frames=formats.read(tmp_path / "s.gsd", walled=True), tol={"force": 1e-4})
    assert v.verdict == "not_judged" and "positions of frames" in v.json["not_judged_because"]
    with pytest.raises(ValueError, match="--jitter"):
        state(jitter=2.0)
