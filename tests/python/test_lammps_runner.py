"""granshear.lammps.runner: finding and running lmp and granshear, and every failure told apart,
with the fake lmp programs of tests/fake_lmp/ (crashing, garbage, no GRANULAR, hung) and, when
present, the real LAMMPS and granshear."""

import os
import shutil
import subprocess
import time

import pytest

from granshear.lammps import runner as R

HERE = os.path.dirname(os.path.abspath(__file__))
FAKE = os.path.join(HERE, "..", "fake_lmp")


def fake(name):
    return os.path.abspath(os.path.join(FAKE, name + ".sh"))


def test_lmp_command(monkeypatch, tmp_path):
    assert R.lmp_command(["mpirun", "-np", "2", "lmp"]) == ["mpirun", "-np", "2", "lmp"]
    assert R.lmp_command("mpirun -np 2 'lmp mpi'") == ["mpirun", "-np", "2", "lmp mpi"]
    spaced = tmp_path / "my lmp"
    spaced.write_text("#!/bin/sh\n")
    assert R.lmp_command(str(spaced)) == [str(spaced)]  # an existing file is one word
    monkeypatch.setenv("LMP", "lmp_serial -sf omp")
    assert R.lmp_command("-") == ["lmp_serial", "-sf", "omp"]
    assert R.lmp_command(None) == R.lmp_command("")
    monkeypatch.delenv("LMP")
    assert R.lmp_command() == ["lmp"]
    monkeypatch.chdir(FAKE)
    assert R.lmp_command("./garbage.sh") == [fake("garbage")]  # absolute: lmp runs elsewhere
    with pytest.raises(R.LammpsError, match="empty LAMMPS command"):
        R.lmp_command("   ")


def test_lmp_program(tmp_path):
    assert R.lmp_program(fake("garbage")) == fake("garbage")
    assert R.lmp_found(fake("garbage"))
    assert R.lmp_program("sh -c true") == shutil.which("sh")
    assert R.lmp_program(str(tmp_path / "absent")) is None
    assert not R.lmp_found("no-such-lammps-program-here")


def test_tail_of():
    text = "\n".join(str(i) for i in range(30)) + "\n"
    assert R.tail_of(text, 3) == "27\n28\n29"
    assert R.tail_of(None) == ""


def test_run_lmp_failures(tmp_path):
    with pytest.raises(R.LammpsError, match="exited 7") as e:
        R.run_lmp(fake("exit_nonzero"), ["-in", "x"], str(tmp_path))
    assert "fake lmp: cannot start" in e.value.tail
    with pytest.raises(R.LammpsError, match="without LAMMPS's banner") as e:
        R.run_lmp(fake("garbage"), [], str(tmp_path))
    assert "%%% 1 2 3 garbage" in e.value.tail
    with pytest.raises(R.LammpsError, match="exited 1") as e:
        R.run_lmp(fake("no_granular"), ["-in", "x"], str(tmp_path))
    assert "Unrecognized pair style 'granular'" in e.value.tail
    with pytest.raises(R.LammpsError, match="cannot run"):
        R.run_lmp(str(tmp_path / "absent"), [], str(tmp_path))


def test_checked_lmp():
    banner = "LAMMPS (29 Sep 2021)\n"
    assert R.checked_lmp(["lmp"], ".", 0, banner + "Step\n") == banner + "Step\n"
    with pytest.raises(R.LammpsError, match="exited 0 but printed ERROR: Lost atoms"):
        R.checked_lmp(["lmp"], ".", 0, banner, "ERROR: Lost atoms\n")
    with pytest.raises(R.LammpsError, match="exited 2"):
        R.checked_lmp(["lmp"], ".", 2, banner)


def test_a_hung_lmp_is_killed_at_its_timeout(tmp_path):
    t0 = time.time()
    with pytest.raises(subprocess.TimeoutExpired):
        R.run_lmp(fake("hang"), [], str(tmp_path), timeout=1)
    assert time.time() - t0 < 30
    pid = int((tmp_path / "hang.pid").read_text())
    for _ in range(50):  # the whole group was killed: the sleep it exec'd is gone
        try:
            with open(f"/proc/{pid}/stat") as f:
                if f.read().split()[2] == "Z":
                    break
        except FileNotFoundError:
            break
        time.sleep(0.1)
    else:
        pytest.fail(f"the hung lmp ({pid}) is still running")


def test_lmp_version():
    version, packages = R.lmp_version(fake("no_granular"))
    assert version.startswith("Large-scale Atomic/Molecular Massively Parallel Simulator")
    assert packages == ["KSPACE", "MANYBODY", "MOLECULE"]
    version, packages = R.lmp_version(fake("exit_nonzero"))
    assert version == "lmp -h exited 7: fake lmp: cannot start" and packages is None
    version, packages = R.lmp_version("no-such-lammps-program-here")
    assert version.startswith("lmp -h failed") and packages is None
    version, _ = R.lmp_version(fake("hang"), timeout=1, cwd=os.environ.get("TMPDIR", "/tmp"))
    assert version.startswith("lmp -h failed")
    assert R.lmp_release(fake("no_granular")) == "LAMMPS (29 Sep 2021 - fake, no GRANULAR)"
    with pytest.raises(R.LammpsError, match="no version line"):
        R.lmp_release(fake("garbage"))


def test_thermo():
    rows, seconds = R.thermo("Step a\n 0 1\nLoop time of 2.5 on 1 procs\n")
    assert rows == {0: [1.0]} and seconds == 2.5
    with pytest.raises(R.LammpsError, match="nothing") as e:
        R.thermo("LAMMPS (x)\nno table\n", "nothing")
    assert "no table" in e.value.tail


def test_run_thermo_with_garbage(tmp_path):
    with pytest.raises(R.LammpsError, match="banner"):
        R.run_thermo(fake("garbage"), "units lj\n", str(tmp_path), "in.x")
    assert (tmp_path / "in.x").read_text() == "units lj\n"


def test_capture_and_granshear(tmp_path):
    assert R.capture(["sh", "-c", "echo out"]) == "out\n"
    with pytest.raises(subprocess.CalledProcessError) as e:
        R.capture(["sh", "-c", "echo why >&2; exit 4"])
    assert e.value.returncode == 4 and e.value.stderr == "why\n"
    assert R.capture(["sh", "-c", "echo $X"], env={**os.environ, "X": "7"}) == "7\n"
    assert R.granshear("sh", "-c", "echo $0", 5) == "5\n"


def test_run_lammps(lmp, tmp_path):
    rows, seconds = R.run_thermo(
        lmp,
        "units lj\nregion b block 0 1 0 1 0 1\ncreate_box 1 b\nmass 1 1\nthermo 0\nrun 3\n",
        str(tmp_path),
    )
    assert sorted(rows) == [0, 3] and seconds >= 0


def test_prepare_and_run_scene(program, tmp_path):
    scene = {
        "packing": {"N0": 16, "walls": False},
        "shear": {"mode": "none"},
        "run": {"time": 0.5, "progress": False},
    }
    d = str(tmp_path)
    start = R.prepare(program, scene, d + "/s.toml", d + "/start.data")
    assert os.path.exists(start)
    out = R.run_scene(program, scene, d + "/s.toml", start, d + "/run")
    assert os.path.exists(os.path.join(out, "summary.json"))
    state = R.prepare(program, {"packing": {"N0": 16}}, d + "/t.toml", d + "/t.data", "test-state")
    assert os.path.getsize(state) > 0
    with pytest.raises(subprocess.CalledProcessError):
        R.granshear(program, "prepare", d + "/absent.toml")


def test_program_path(tmp_path, monkeypatch):
    exe = tmp_path / "gs"
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    assert R.program_path(str(exe)) == str(exe)
    monkeypatch.chdir(tmp_path)
    assert R.program_path(os.path.join(".", "gs")) == str(exe)  # made absolute
    monkeypatch.setenv("PATH", str(tmp_path))
    assert R.program_path("gs") == str(exe)
    (tmp_path / "plain").write_text("")
    for bad in ("missing", str(tmp_path / "missing"), str(tmp_path), str(tmp_path / "plain")):
        with pytest.raises(R.BadArguments, match="GRANSHEAR .* is not an executable program"):
            R.program_path(bad)
    with pytest.raises(R.BadArguments, match="^--triad 'x' is not"):
        R.program_path("x", "--triad")


def test_refused_scene():
    def err(code, cmd):
        return subprocess.CalledProcessError(code, cmd)

    assert R.refused_scene(err(2, ["gs", "prepare", "s.toml"]))
    assert R.refused_scene(err(2, ["gs", "run", "s.toml"]))
    assert not R.refused_scene(err(3, ["gs", "run", "s.toml"]))  # a run that failed: a crash
    assert not R.refused_scene(err(2, ["gs", "check", "x"]))  # check's 2: not judged
    assert not R.refused_scene(err(2, ["gs"]))
    assert not R.refused_scene(err(2, "gs prepare"))
