#!/usr/bin/python3
"""The README's tables generated from granshear's schemas: "Scene keys" from
`granshear scene --schema` (one row per key in the schema's order: key, unit, default, allowed,
meaning, whether it changes the numbers a run produces) and one "Output columns" table per run
file from `granshear outputs` (column or key, unit, meaning). Prints the tables; --check
README.md exits 1 naming the first row that differs from the README's; --write README.md
replaces them in place (only the tables: the lines from the first `|` line after each header
to the next line that is not part of the table)."""
import argparse
import json
import subprocess
import sys

from granshear.files import atomic_write

HEADER = "## Scene keys"
OUTPUT_HEADER = "### Output columns: "
INT64_MAX = 2**63 - 1


def cell(text):
    return str(text).replace("|", "\\|")


def default_text(row):
    d = row["default"]
    if d is None:
        return "none"
    if isinstance(d, bool):
        return "true" if d else "false"
    if isinstance(d, str):
        return f'"{d}"'
    return repr(float(d)) if row["type"] == "real" else str(d)


def integer(n):
    """1e8 rather than 100000000 for a power of ten."""
    text = str(n)
    return f"1e{len(text) - 1}" if n >= 10**4 and text == "1" + "0" * (len(text) - 1) else text


def allowed_text(row):
    t, a = row["type"], row["allowed"]
    if t == "boolean":
        return "bool"
    if t == "string":
        return ", ".join(f'"{c}"' for c in a["one_of"]) if "one_of" in a else a["text"]
    lo, hi = a["min"], a["max"]
    if t == "integer":
        return f"integer ≥ {lo}" if hi == INT64_MAX else f"integer {integer(lo)} … {integer(hi)}"
    if lo is None and hi is None:
        return "finite"
    if hi is None:
        return f"{'>' if a['min_open'] else '≥'} {lo}"
    return a["text"]


def table(schema):
    lines = [
        "| key | unit | default | allowed | meaning | changes results |",
        "|---|---|---|---|---|---|",
    ]
    for row in schema:
        lines.append(
            "| "
            + " | ".join(
                [
                    f"`[{row['table']}] {row['key']}`",
                    row["unit"] or "—",
                    cell(default_text(row)),
                    cell(allowed_text(row)),
                    cell(row["meaning"]),
                    "yes" if row["changes_results"] else "no",
                ]
            )
            + " |"
        )
    return lines


def output_tables(outputs):
    """{header: table lines} for every file of the output schema, in its order."""
    tables = {}
    for row in outputs:
        header = OUTPUT_HEADER + f"`{row['file']}`"
        t = tables.setdefault(header, ["| column | unit | meaning |", "|---|---|---|"])
        t.append(f"| `{cell(row['name'])}` | {cell(row['unit'])} | {cell(row['meaning'])} |")
    return tables


def find_table(lines, path, header):
    """(first, end) line indices of the table under `header`."""
    try:
        h = lines.index(header)
    except ValueError:
        sys.exit(f"readme_tables.py: {path}: no '{header}' header")
    first = h + 1
    while first < len(lines) and not lines[first].startswith("|"):
        if lines[first].startswith("#"):
            sys.exit(f"readme_tables.py: {path}: no table under '{header}'")
        first += 1
    end = first
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return first, end


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "granshear", metavar="GRANSHEAR", help="the granshear binary (its `scene --schema`)"
    )
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument(
        "--check",
        metavar="README.md",
        help="exit 1 naming the first row where README.md's table differs",
    )
    mode.add_argument("--write", metavar="README.md", help="replace README.md's table")
    a = ap.parse_args()

    def run(*args):
        return json.loads(
            subprocess.run([a.granshear, *args], check=True, capture_output=True, text=True).stdout
        )

    tables = {HEADER: table(run("scene", "--schema")), **output_tables(run("outputs"))}
    path = a.check or a.write
    if not path:
        for header, want in tables.items():
            print(header + "\n\n" + "\n".join(want) + "\n")
        return
    lines = open(path, encoding="utf-8").read().split("\n")
    for header, want in tables.items():
        first, end = find_table(lines, path, header)
        have = lines[first:end]
        if a.write:
            lines = lines[:first] + want + lines[end:]
            continue
        for k in range(max(len(want), len(have))):
            w = want[k] if k < len(want) else "(no row)"
            h = have[k] if k < len(have) else "(no row)"
            if w != h:
                print(
                    f"readme_tables.py: {path}:{first + k + 1}: the table under '{header}' "
                    f"differs from the schema:\n  README: {h}\n  schema: {w}\n"
                    f"regenerate: /usr/bin/python3 validation/schema/readme_tables.py GRANSHEAR "
                    f"--write {path}",
                    file=sys.stderr,
                )
                sys.exit(1)
    if a.write:
        atomic_write(path, "\n".join(lines))
        return
    print(
        f"{path}: {len(tables)} tables match the schemas "
        f"({sum(len(t) - 2 for t in tables.values())} rows)"
    )


if __name__ == "__main__":
    main()
