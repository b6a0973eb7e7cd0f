"""Running LAMMPS (`lmp`) and granshear from the comparisons and the benchmark, and telling their
failures apart: a program that cannot start, exits non-zero, prints an ERROR line, prints no
LAMMPS banner (not LAMMPS, or its screen output off) or runs past a timeout is a LammpsError
(or subprocess's own error for granshear) carrying the last lines of what it printed.

The exit statuses of every comparison command are stated here once: 0 every comparison passed,
1 one ran and disagreed, 2 bad arguments or input (argparse's own; no granshear program; a scene
the arguments give that granshear refuses, its one line printed), 3 crashed (LAMMPS, granshear or
the script failed, or nothing was compared).
"""

import os
import shlex
import shutil
import signal
import subprocess

from ..files import atomic_write
from ..scenes import write_scene
from .data import thermo_of

PASSED, DISAGREED, BAD_ARGUMENTS, CRASHED = 0, 1, 2, 3
TAIL = 20  # lines of a failed program's output shown
EXIT_STATUSES = """exit status:
  0  every comparison passed
  1  a comparison ran and disagreed (its rows say which)
  2  bad arguments or input: one line says which (no granshear program, or granshear refused
     a scene the arguments give, such as too small an N0)
  3  crashed: LAMMPS or granshear failed or timed out, or nothing was compared (the failed
     program's last lines of output are printed)"""
LMP_HELP = (
    "LAMMPS command, split as a shell would: a path, or a launcher such as "
    "'mpirun -np 2 lmp_mpi'; '-' takes $LMP (default: lmp on PATH)"
)


class BadArguments(ValueError):
    """The command's arguments or input cannot be used (its message is the one line to print)."""


# granshear's subcommands that read a scene: their exit 2 is a refusal of it (std::invalid_argument,
# "bad input"), not a crash.
SCENE_COMMANDS = ("scene", "prepare", "run", "test-state")


def program_path(program, what="GRANSHEAR"):
    """The absolute path of the executable `program` (a path, or a name on PATH); BadArguments
    naming `what` if there is none."""
    found = os.path.abspath(program) if os.sep in program else shutil.which(program)
    if not found or not os.path.isfile(found) or not os.access(found, os.X_OK):
        raise BadArguments(f"{what} {program!r} is not an executable program")
    return found


def refused_scene(e):
    """Whether the CalledProcessError `e` is granshear refusing a scene (exit 2 of a subcommand
    that reads one): bad input, not a crash."""
    cmd = list(map(str, e.cmd)) if isinstance(e.cmd, (list, tuple)) else []
    return e.returncode == BAD_ARGUMENTS and len(cmd) > 1 and cmd[1] in SCENE_COMMANDS


class LammpsError(RuntimeError):
    """lmp failed (non-zero exit, an ERROR line, or none of the output asked for); `tail` is the
    last lines of what it printed."""

    def __init__(self, message, tail=""):
        super().__init__(message)
        self.tail = tail


def tail_of(text, n=TAIL):
    """The last `n` lines of `text` (None counts as empty)."""
    lines = (text or "").rstrip("\n").split("\n")
    return "\n".join(lines[-n:])


def lmp_command(lmp=None):
    """The argument list of the LAMMPS command `lmp`: a list as it is; a string naming an existing
    file as one word; else split with shlex (a launcher and its arguments). None, '' or '-' take
    $LMP, default lmp. A relative program path is made absolute (lmp runs in other directories)."""
    if isinstance(lmp, (list, tuple)):
        words = list(lmp)
    else:
        if lmp in (None, "", "-"):
            lmp = os.environ.get("LMP") or "lmp"
        words = [lmp] if os.path.isfile(lmp) else shlex.split(lmp)
    if not words:
        raise LammpsError("empty LAMMPS command")
    if os.sep in words[0] and os.path.exists(words[0]):
        words[0] = os.path.abspath(words[0])
    return words


def lmp_program(lmp=None):
    """The path of the program the LAMMPS command `lmp` starts (the launcher's, for mpirun ...),
    or None when there is none."""
    w = lmp_command(lmp)[0]
    if os.sep in w:
        return w if os.access(w, os.X_OK) and os.path.isfile(w) else None
    return shutil.which(w)


def lmp_found(lmp=None):
    """Whether the program of the LAMMPS command `lmp` exists."""
    return lmp_program(lmp) is not None


def run_group(cmd, cwd=None, timeout=None, env=None):
    """subprocess.run(cmd, capture_output=True, text=True) in a process group of its own, all of
    which (an MPI launcher's ranks too) is killed if `timeout` (s) runs out; the
    TimeoutExpired is raised after the kill."""
    p = subprocess.Popen(
        cmd,
        cwd=cwd,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=timeout is not None,
    )
    try:
        out, err = p.communicate(timeout=timeout)
    except BaseException:
        if timeout is not None:
            os.killpg(p.pid, signal.SIGKILL)
        p.kill()
        p.communicate()
        raise
    return subprocess.CompletedProcess(cmd, p.returncode, out, err)


def checked_lmp(cmd, cwd, returncode, stdout, stderr=""):
    """The screen output `stdout` of the finished LAMMPS command `cmd` (run in `cwd`); raises
    LammpsError, with the output's last lines, if it exited non-zero, printed an ERROR line or
    printed no 'LAMMPS (version)' banner."""
    out = "\n".join(x.rstrip("\n") for x in (stdout, stderr) if x.strip())
    what = f"{shlex.join(cmd)} (in {cwd})"
    if returncode != 0:
        raise LammpsError(f"{what} exited {returncode}", tail_of(out))
    errors = [ln for ln in out.splitlines() if ln.startswith("ERROR")]
    if errors:
        raise LammpsError(f"{what} exited 0 but printed {errors[0]}", tail_of(out))
    if not any(ln.startswith("LAMMPS (") for ln in stdout.splitlines()):
        raise LammpsError(
            f"{what} exited 0 without LAMMPS's banner 'LAMMPS (version)': "
            "not LAMMPS, or its screen output is off",
            tail_of(out),
        )
    return stdout


def run_lmp(lmp, args, cwd, timeout=None):
    """Runs the LAMMPS command `lmp` with `args` in `cwd`; returns its screen output. Raises
    LammpsError, with the output's last lines, if it cannot start, exits non-zero, prints an
    ERROR line or prints no 'LAMMPS (version)' banner (keep the screen on: no -screen none)."""
    cmd = lmp_command(lmp) + list(args)
    try:
        r = run_group(cmd, cwd, timeout)
    except OSError as e:
        raise LammpsError(f"cannot run {shlex.join(cmd)}: {e}") from e
    return checked_lmp(cmd, cwd, r.returncode, r.stdout, r.stderr)


def run_input(lmp, script, cwd, name="in.lammps", timeout=None):
    """Writes the input `script` to `cwd`/`name` and runs it there (log off, screen on); returns
    LAMMPS's screen output. LammpsError as run_lmp."""
    path = os.path.join(cwd, name)
    atomic_write(path, script)
    return run_lmp(lmp, ["-in", path, "-log", "none"], cwd, timeout)


def thermo(text, what="lmp printed no thermo rows"):
    """Thermo rows {step: [values after step]} and the "Loop time" (s) of LAMMPS's screen output
    `text`; LammpsError(`what`), with the output's last lines, if it has no thermo rows."""
    rows, seconds = thermo_of(text)
    if not rows:
        raise LammpsError(what, tail_of(text))
    return rows, seconds


def run_thermo(lmp, script, cwd, name="in.lammps", timeout=None):
    """Runs `script` in `cwd` (run_input); returns its thermo rows and run-loop time (thermo).
    LammpsError if lmp fails or prints no thermo rows."""
    text = run_input(lmp, script, cwd, name, timeout)
    return thermo(text, f"{shlex.join(lmp_command(lmp))} printed no thermo rows for {name}")


def lmp_version(lmp=None, timeout=60, cwd=None):
    """(version line, installed packages) of the LAMMPS command `lmp`, from `lmp -h`; on failure
    the reason as version and None as packages."""
    try:
        r = run_group(lmp_command(lmp) + ["-h"], cwd, timeout)
    except (OSError, subprocess.TimeoutExpired, LammpsError) as e:
        return f"lmp -h failed: {e}", None
    lines = r.stdout.splitlines()
    version = next((ln.strip() for ln in lines if ln.strip()), "")
    if r.returncode != 0:
        version = f"lmp -h exited {r.returncode}: {version or tail_of(r.stderr, 1)}"
    packages, on = [], False
    for ln in lines:
        if ln.startswith("Installed packages:"):
            on = True
        elif on and ln.strip():
            packages += ln.split()
        elif on and packages:
            break
    return version, (packages if on else None)


def lmp_release(lmp=None, timeout=60):
    """LAMMPS's release as its banner names it, 'LAMMPS (29 Sep 2021 - Update 2)', from the
    version line of `lmp -h`; LammpsError if that line is not there."""
    version, _ = lmp_version(lmp, timeout)
    head = "Large-scale Atomic/Molecular Massively Parallel Simulator - "
    if not version.startswith(head):
        raise LammpsError(f"{shlex.join(lmp_command(lmp))} -h: no version line ({version!r})")
    return f"LAMMPS ({version[len(head):].strip()})"


def capture(cmd, env=None):
    """The standard output of `cmd`; subprocess.CalledProcessError (with both outputs) if it
    exits non-zero."""
    r = subprocess.run(cmd, capture_output=True, text=True, stdin=subprocess.DEVNULL, env=env)
    if r.returncode != 0:
        raise subprocess.CalledProcessError(r.returncode, cmd, r.stdout, r.stderr)
    return r.stdout


def granshear(program, *args):
    """Runs `program` (granshear) with `args` and returns its standard output (both outputs
    captured, not printed); subprocess.CalledProcessError, carrying them, if it exits
    non-zero."""
    return capture([program, *map(str, args)])


def prepare(program, scene, toml, out, command="prepare"):
    """The scene `scene` (a dict, granshear.scenes) written to `toml` and prepared by granshear
    `program` into the data file `out` (`command` test-state: a discriminating state)."""
    write_scene(toml, scene)
    granshear(program, command, toml, "-o", out)
    return out


def run_scene(program, scene, toml, start, out):
    """The scene `scene` written to `toml` and run by granshear `program` from the data file
    `start` into the run directory `out` (overwritten)."""
    write_scene(toml, scene)
    granshear(program, "run", toml, "--overwrite", "--from", start, "-o", out)
    return out
