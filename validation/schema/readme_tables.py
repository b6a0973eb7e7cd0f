#!/usr/bin/python3
"""The documentation's tables generated from granshear's schemas (granshear.doctables): "Scene
keys" from `granshear scene --schema` and one "Output columns" table per run file from
`granshear outputs`. Prints the tables; --check FILE.md exits 1 naming the first row that
differs from FILE.md's; --write FILE.md replaces them in place."""
import argparse
import json
import subprocess
import sys

from granshear import doctables
from granshear.files import atomic_write


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "granshear", metavar="GRANSHEAR", help="the granshear binary (its `scene --schema`)"
    )
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument(
        "--check", metavar="FILE.md", help="exit 1 naming the first row where FILE.md differs"
    )
    mode.add_argument("--write", metavar="FILE.md", help="replace FILE.md's tables")
    a = ap.parse_args()

    def run(*args):
        return json.loads(
            subprocess.run([a.granshear, *args], check=True, capture_output=True, text=True).stdout
        )

    want = doctables.tables(run("scene", "--schema"), run("outputs"))
    path = a.check or a.write
    if not path:
        for header, rows in want.items():
            print(header + "\n\n" + "\n".join(rows) + "\n")
        return
    lines = open(path, encoding="utf-8").read().split("\n")
    try:
        if a.write:
            atomic_write(path, "\n".join(doctables.replaced(lines, path, want)))
            return
        diff = doctables.first_difference(lines, path, want)
    except doctables.TableError as e:
        sys.exit(f"readme_tables.py: {e}")
    if diff:
        line, header, have, should = diff
        sys.exit(
            f"readme_tables.py: {path}:{line}: the table under '{header}' differs from the "
            f"schema:\n  {path}: {have}\n  schema: {should}\nregenerate: /usr/bin/python3 "
            f"validation/schema/readme_tables.py GRANSHEAR --write {path}"
        )
    print(
        f"{path}: {len(want)} tables match the schemas ({sum(len(t) - 2 for t in want.values())} rows)"
    )


if __name__ == "__main__":
    main()
