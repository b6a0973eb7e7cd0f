"""granshear.doctables: the committed docs' tables are what the schemas give (through the
bindings, as `readme_tables` checks through the command), a changed row is named by its line, a
missing table is an error naming the file, and --write's replacement restores the document."""

import os

import pytest

from granshear import doctables, facts, scenes

DOC = os.path.join(os.path.dirname(__file__), "..", "..", "src", "scene", "README.md")


def want():
    return doctables.tables(scenes.schema(), facts.outputs())


def test_committed_doc_matches_the_schemas():
    lines = open(DOC, encoding="utf-8").read().split("\n")
    assert doctables.first_difference(lines, DOC, want()) is None


def test_a_changed_row_is_named_and_replaced_back():
    lines = open(DOC, encoding="utf-8").read().split("\n")
    first, _ = doctables.find_table(lines, DOC, doctables.SCENE_HEADER)
    edited = list(lines)
    edited[first + 3] = "| `[packing] N0` | — | 1 | anything | edited | no |"
    line, header, have, should = doctables.first_difference(edited, DOC, want())
    assert (line, header, have) == (first + 4, doctables.SCENE_HEADER, edited[first + 3])
    assert should == lines[first + 3]
    assert doctables.replaced(edited, DOC, want()) == lines
    shorter = edited[: first + 3] + edited[first + 4 :]  # a row missing: "(no row)" at the end
    assert doctables.first_difference(shorter, DOC, want())[0] == first + 4


def test_missing_header_or_table_is_an_error_naming_the_file():
    with pytest.raises(doctables.TableError, match="x.md: no '## Scene keys' header"):
        doctables.find_table(["# doc", "text"], "x.md", doctables.SCENE_HEADER)
    with pytest.raises(doctables.TableError, match="no table under"):
        doctables.find_table(["## Scene keys", "", "# next"], "x.md", doctables.SCENE_HEADER)


def test_cell_texts():
    assert doctables.cell("a|b") == "a\\|b"
    row = {"type": "real", "default": 1, "allowed": {}}
    assert doctables.default_text(row) == "1.0"
    assert doctables.default_text({"type": "string", "default": "cg"}) == '"cg"'
    assert doctables.default_text({"type": "boolean", "default": False}) == "false"
    assert doctables.default_text({"type": "real", "default": None}) == "none"
    assert doctables.integer(10**8) == "1e8" and doctables.integer(1234) == "1234"
    assert doctables.allowed_text({"type": "boolean", "allowed": {}}) == "bool"
    real = {"min": None, "max": None, "min_open": False, "max_open": False, "text": "t"}
    assert doctables.allowed_text({"type": "real", "allowed": real}) == "finite"
    above = dict(real, min=0, min_open=True)
    assert doctables.allowed_text({"type": "real", "allowed": above}) == "> 0"
    between = dict(real, min=0, max=1)
    assert doctables.allowed_text({"type": "real", "allowed": between}) == "t"
    ints = {"min": 1, "max": doctables.INT64_MAX}
    assert doctables.allowed_text({"type": "integer", "allowed": ints}) == "integer ≥ 1"
    strings = {"text": "any path"}
    assert doctables.allowed_text({"type": "string", "allowed": strings}) == "any path"
