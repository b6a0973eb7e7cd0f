"""A study's output directory OUT: its record, its cache of runs and packings, and one task's
packing and run.

Layout: OUT/study.json is the record of the current study (its tables, its text and, per task,
the key of its run and packing; granshear.paper.records reads the runs through it), OUT/
study.toml its text, OUT/packings/KEY.data a prepared packing (KEY.toml its scene, KEY.time.json
the wall seconds it took), OUT/runs/KEY/ a run directory (KEY.toml its scene). A run is "done
before" only when its summary.json says "complete"; an interrupted one with a checkpoint is
resumed; anything else is rerun. A study run into an OUT that holds another one keeps the other
one's record under OUT/studies/ID/ (said on stderr). Every file written here goes through
granshear.files.atomic_write, so a killed study never leaves a half-written file under its
final name."""

import hashlib
import json
import os
import shutil
import subprocess
import sys
import threading
import time

from granshear.files import atomic_write

from .spec import BadInput

PROG = "study.py"  # the command whose messages these are


class TaskError(Exception):
    """A packing or run that could not be done; the message is one line."""


def say(msg):
    """One line on stderr, as the study command's."""
    print(f"{PROG}: {' '.join(str(msg).splitlines())}", file=sys.stderr, flush=True)


def check_out(out):
    """BadInput unless OUT is, or can be made, a writable directory (nothing is created)."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise BadInput(f"-o {out}: exists and is not a directory")
    probe = os.path.abspath(out)
    while not os.path.exists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe):
        raise BadInput(f"-o {out}: {probe} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise BadInput(f"-o {out}: {probe} is not writable")


def read_bytes(path):
    """The file's bytes, or None when there is none."""
    try:
        with open(path, "rb") as f:
            return f.read()
    except FileNotFoundError:
        return None


def record_text(study, source, version, every, entries):
    """OUT/study.json's text: the study, its source text and the cache keys of every task."""
    cache = {
        "results_version": version,
        "runs": {t.name: {k: entries[t.name][k] for k in ("run", "packing")} for t in every},
    }
    doc = {**study, "source": source.decode("utf-8"), "cache": cache}
    return json.dumps(doc, indent=1, ensure_ascii=False) + "\n"


def record(out, text, source):
    """OUT/study.json (text) and OUT/study.toml (the study's source bytes). A different study
    already recorded there is kept under OUT/studies/ID/ first, and said."""
    path = os.path.join(out, "study.json")
    old = read_bytes(path)
    if old is not None and not same_study(old, text):
        sid = hashlib.sha256(old).hexdigest()[:16]
        keep = os.path.join(out, "studies", sid)
        os.makedirs(keep, exist_ok=True)
        atomic_write(os.path.join(keep, "study.json"), old)
        old_toml = read_bytes(os.path.join(out, "study.toml"))
        if old_toml is not None:
            atomic_write(os.path.join(keep, "study.toml"), old_toml)
        say(
            f"{out} held another study: its record is kept in {keep}/ (its runs stay in "
            f"{out}/runs/, reused only by a run with the same key)"
        )
    atomic_write(path, text)
    atomic_write(os.path.join(out, "study.toml"), source)


def same_study(old, text):
    """Whether the record old (bytes) is text's study: the same record but for the farm
    figures a finished study run added to it."""
    if old == text.encode():
        return True
    try:
        j = json.loads(old)
    except ValueError:
        return False
    if not isinstance(j, dict) or "farm" not in j:
        return False
    j.pop("farm")
    return j == json.loads(text)


def record_farm(out, text, farm):
    """OUT/study.json with the farm figures of this study run added, unless OUT meanwhile holds
    another study's record."""
    path = os.path.join(out, "study.json")
    old = read_bytes(path)
    if old is None or not same_study(old, text):
        return
    j = json.loads(text)
    j["farm"] = farm
    atomic_write(path, json.dumps(j, indent=1, ensure_ascii=False) + "\n")


def status(d):
    """The status in run directory d's summary.json ("complete", "interrupted", ...), or None."""
    try:
        with open(os.path.join(d, "summary.json")) as f:
            return json.load(f)["status"]
    except (OSError, ValueError, KeyError, TypeError):
        return None


def last_line(text):
    lines = text.strip().splitlines()
    return lines[-1] if lines else "no message"


class Usage:
    """The CPU time (user + system seconds) of one task's granshear processes."""

    def __init__(self):
        self.seconds = 0.0


def child(cmd, usage, env=None):
    """cmd run to its end, stdout discarded, as subprocess.run would: (exit status, stderr
    text). Reaped with os.wait4, so that its CPU time is added to usage."""
    with subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env
    ) as p:
        try:
            err = p.stderr.read()
            _, st, ru = os.wait4(p.pid, 0)
        except BaseException as e:
            if isinstance(e, KeyboardInterrupt):  # as subprocess.run: a moment to stop itself
                try:
                    p.wait(timeout=0.25)
                except subprocess.TimeoutExpired:
                    pass
            p.kill()
            raise
        p.returncode = os.waitstatus_to_exitcode(st)
    usage.seconds += ru.ru_utime + ru.ru_stime
    return p.returncode, err


def _fsync_dir(d):
    """The directory's entries on disk (after a rename into it), where the system allows."""
    try:
        fd = os.open(d, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def prepare(granshear, out, pkey, text, usage, env=None):
    """The packing OUT/packings/KEY.data, prepared unless it exists; TaskError if it fails."""
    path = os.path.join(out, "packings", f"{pkey}.data")
    if os.path.exists(path):
        return path
    scene_path = path[:-5] + ".toml"
    atomic_write(scene_path, text)
    t0 = time.time()
    # Prepared under a name of this process's and thread's own, then renamed: two ranks
    # preparing the same packing at once write identical files, and no run sees half of one.
    mine = os.path.join(out, "packings", f".{pkey}.{os.getpid()}.{threading.get_ident()}.data")
    code, err = child([granshear, "prepare", scene_path, "-o", mine], usage, env)
    if code != 0:
        try:
            os.unlink(mine)
        except OSError:
            pass
        raise TaskError(f"packing {pkey}: prepare exit {code}: {last_line(err)}")
    with open(mine, "rb") as f:
        os.fsync(f.fileno())
    atomic_write(path[:-5] + ".time.json", json.dumps({"seconds": time.time() - t0}))
    os.replace(mine, path)
    _fsync_dir(os.path.dirname(path))
    return path


def execute(granshear, out, name, entry, packings, usage, env=None):
    """Task `name`'s run OUT/runs/KEY/ (entry: tasks.entries()'s): "done before" when complete,
    else resumed from its checkpoint or run anew from its packing (packings: key -> path or the
    TaskError preparing it gave; prepared here when absent) -> "ran"; TaskError if it fails."""
    d = os.path.join(out, "runs", entry["run"])
    st = status(d)
    if st == "complete":
        return "done before"
    packing = packings.get(entry["packing"])
    if isinstance(packing, TaskError):
        raise packing
    packing = packing or prepare(
        granshear, out, entry["packing"], entry["packing_text"], usage, env
    )
    if st == "interrupted" and os.path.exists(os.path.join(d, "checkpoint.txt")):
        cmd = [granshear, "run", "--resume", d]
    else:
        shutil.rmtree(d, ignore_errors=True)
        path = d + ".toml"
        atomic_write(path, entry["text"])
        cmd = [granshear, "run", path, "--from", packing, "-o", d]
    code, err = child(cmd, usage, env)
    if code != 0:
        raise TaskError(f"exit {code}: {last_line(err)}")
    return "ran"
