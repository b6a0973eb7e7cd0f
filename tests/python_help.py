#!/usr/bin/python3
"""Every Python script under validation/ and tests/ answers --help: each is run with --help from
an empty directory and must exit 0, print a usage line (unless it is a module of helpers with no
command line) and write no file, neither there nor in the source tree. Pytest suites (test_*.py
without a __main__) are not scripts: pytest runs them, with the package on PYTHONPATH."""
import argparse
import os
import subprocess
import sys
import tempfile


def snapshot(root, dirs):
    """Every file under root/dirs with its size and modification time."""
    seen = {}
    for d in dirs:
        for base, _, files in os.walk(os.path.join(root, d)):
            for f in files:
                p = os.path.join(base, f)
                st = os.lstat(p)
                seen[p] = (st.st_size, st.st_mtime_ns)
    return seen


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("source", metavar="SOURCE_DIR", help="the granshear source tree")
    a = ap.parse_args()
    a.source = os.path.abspath(a.source)
    dirs = ["validation", "tests"]

    def pytest_suite(p):
        with open(p) as f:
            return os.path.basename(p).startswith("test_") and "__main__" not in f.read()

    scripts = sorted(
        p for p in snapshot(a.source, dirs) if p.endswith(".py") and not pytest_suite(p)
    )
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1", "MPLBACKEND": "Agg"}
    failures = []
    for script in scripts:
        with tempfile.TemporaryDirectory() as cwd:
            env["MPLCONFIGDIR"] = os.path.join(cwd, ".mpl")  # matplotlib's cache: not the tree's
            before = snapshot(a.source, dirs)
            try:
                r = subprocess.run(
                    [sys.executable, script, "--help"],
                    cwd=cwd,
                    env=env,
                    capture_output=True,
                    text=True,
                    timeout=60,
                )
            except subprocess.TimeoutExpired:
                failures.append(f"{script}: --help did not return within 60 s")
                continue
            written = [f for f in os.listdir(cwd) if f != ".mpl"]
            changed = [p for p, v in snapshot(a.source, dirs).items() if before.get(p) != v]
        text = open(script, encoding="utf-8").read()
        # A command line: a __main__ block, or top-level code reading the arguments (a module
        # of helpers, such as lammps_common.py, only has to run quietly).
        has_cli = "__main__" in text or any(
            not line[:1].isspace() and ("parse_args(" in line or "sys.argv" in line)
            for line in text.splitlines()
        )
        name = os.path.relpath(script, a.source)
        if r.returncode != 0:
            failures.append(f"{name}: --help exited {r.returncode}: {r.stderr.strip()[-300:]}")
        elif has_cli and "usage:" not in r.stdout:
            failures.append(f"{name}: --help printed no usage line")
        elif written or changed:
            failures.append(f"{name}: --help wrote {written + changed}")
    for f in failures:
        print(f"FAIL {f}", file=sys.stderr)
    print(f"{len(scripts) - len(failures)} of {len(scripts)} scripts answer --help")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
