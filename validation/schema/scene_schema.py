#!/usr/bin/python3
"""The scene schema as granshear states it (`granshear scene --schema`), for scripts that write
scene files: scene_text() checks a scene given as {table: {key: value}} against the schema
(an unknown table or key, a value of the wrong type, out of range or not among the choices is
refused by name) and writes it as TOML with tomli_w. As a command: check a scene given as JSON
and print it as TOML."""
import argparse
import json
import math
import subprocess
import sys

import tomli_w


class SchemaError(ValueError):
    """A scene that the schema refuses; the message names the table, the key and the value."""


def load_schema(granshear):
    """The schema rows of `granshear scene --schema`, keyed by (table, key)."""
    out = subprocess.run(
        [granshear, "scene", "--schema"], check=True, capture_output=True, text=True
    ).stdout
    return {(row["table"], row["key"]): row for row in json.loads(out)}


def check_value(row, value):
    """Why `value` is not allowed for the schema row, or None when it is."""
    t, allowed = row["type"], row["allowed"]
    if t == "boolean":
        return None if isinstance(value, bool) else "must be true or false"
    if t == "string":
        if not isinstance(value, str):
            return "must be a string"
        if "one_of" in allowed and value not in allowed["one_of"]:
            return f"= {value!r} is not allowed: {allowed['text']}"
        return None
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        or (t == "integer" and not isinstance(value, int))
    ):
        return f"must be {'an integer' if t == 'integer' else 'a number'}"
    lo, hi = allowed["min"], allowed["max"]
    below = lo is not None and (value <= lo if allowed["min_open"] else value < lo)
    above = hi is not None and (value >= hi if allowed["max_open"] else value > hi)
    if not math.isfinite(value) or below or above:
        return f"= {value!r} is out of range: allowed {allowed['text']}"
    return None


def check_scene(schema, scene, where="scene"):
    """Refuses (SchemaError) the first table, key or value of `scene` the schema does not allow."""
    tables = list(dict.fromkeys(table for table, _ in schema))
    for table, keys in scene.items():
        if table not in tables:
            raise SchemaError(f"{where}: [{table}] is not a known table: allowed {tables}")
        for key, value in keys.items():
            row = schema.get((table, key))
            if row is None:
                known = [k for t, k in schema if t == table]
                raise SchemaError(f"{where}: [{table}] {key} is not a known key: allowed {known}")
            why = check_value(row, value)
            if why:
                raise SchemaError(f"{where}: [{table}] {key} {why}")


def scene_text(schema, scene, where="scene"):
    """The scene {table: {key: value}} as TOML, after check_scene."""
    check_scene(schema, scene, where)
    return tomli_w.dumps({table: keys for table, keys in scene.items() if keys})


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("granshear", metavar="GRANSHEAR", help="the granshear binary")
    ap.add_argument("scene", metavar="SCENE.json", help="the scene as JSON {table: {key: value}}")
    a = ap.parse_args()
    try:
        sys.stdout.write(scene_text(load_schema(a.granshear), json.load(open(a.scene)), a.scene))
    except (OSError, ValueError) as e:
        sys.exit(f"scene_schema.py: {e}")


if __name__ == "__main__":
    main()
