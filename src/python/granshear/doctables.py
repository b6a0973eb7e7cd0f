"""The documentation's tables made from granshear's own schemas, so the docs cannot drift from
the code: "Scene keys" from the scene schema (`granshear scene --schema`: key, unit, default,
allowed, meaning, whether it changes a run's numbers) and one "Output columns" table per run file
from the output schema (`granshear outputs`: column or key, unit, meaning). Used by
validation/schema/readme_tables.py (ctest `readme_tables` checks src/scene/README.md)."""

SCENE_HEADER = "## Scene keys"
OUTPUT_HEADER = "### Output columns: "
INT64_MAX = 2**63 - 1


class TableError(ValueError):
    """A document without a table the schemas call for; the message names the file and header."""


def cell(text):
    """Text safe inside a markdown table cell."""
    return str(text).replace("|", "\\|")


def default_text(row):
    """A schema row's default as a scene file would write it."""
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
    """A schema row's allowed values, short."""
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


def scene_keys_table(schema):
    """The "Scene keys" table: one row per key, in the schema's order."""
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
    """(first, end) line indices of the table under `header` in `lines` (of the file `path`);
    TableError when there is no such header or no table under it."""
    try:
        h = lines.index(header)
    except ValueError:
        raise TableError(f"{path}: no '{header}' header") from None
    first = h + 1
    while first < len(lines) and not lines[first].startswith("|"):
        if lines[first].startswith("#"):
            raise TableError(f"{path}: no table under '{header}'")
        first += 1
    end = first
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return first, end


def tables(schema, outputs):
    """{header: table lines}: the scene keys, then every output file's columns."""
    return {SCENE_HEADER: scene_keys_table(schema), **output_tables(outputs)}


def first_difference(lines, path, want):
    """(line number, header, have, want) of the first table row of the document `lines` that
    differs from the tables `want`, or None when they all match."""
    for header, rows in want.items():
        first, end = find_table(lines, path, header)
        have = lines[first:end]
        for k in range(max(len(rows), len(have))):
            w = rows[k] if k < len(rows) else "(no row)"
            h = have[k] if k < len(have) else "(no row)"
            if w != h:
                return first + k + 1, header, h, w
    return None


def replaced(lines, path, want):
    """The document `lines` with each table replaced by `want`'s (only the table lines: from the
    first `|` line after its header to the next line that is not part of it)."""
    for header, rows in want.items():
        first, end = find_table(lines, path, header)
        lines = lines[:first] + rows + lines[end:]
    return lines
