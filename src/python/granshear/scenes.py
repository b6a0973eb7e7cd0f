"""Scene files written from dicts and checked by granshear's own parser (through the bindings),
so no script writes TOML by hand or keeps a second copy of the schema's rules.

A scene is {table: {key: value}}, as in a scene file (`granshear scene --schema` lists every key
with its unit and allowed range; MODEL.md and src/scene/README.md describe them). Keys left out
take granshear's defaults.
"""

import json
import tomllib

import tomli_w

from . import _core
from .files import atomic_write


def _text(scene):
    if isinstance(scene, str):
        return scene
    if not isinstance(scene, dict) or not all(isinstance(v, dict) for v in scene.values()):
        raise TypeError(f"a scene is {{table: {{key: value}}}}, got {scene!r}")
    return tomli_w.dumps({table: keys for table, keys in scene.items() if keys})


def scene_text(scene, where="scene"):
    """The scene as TOML (only the keys given), after granshear's parser accepted it: an unknown
    table or key, a wrong type or a value out of range raises granshear.BadInput naming `where`,
    the table, the key and the allowed range."""
    text = _text(scene)
    _core.full_scene(text, where)
    return text


def write_scene(path, scene, where=None):
    """scene_text written to `path` (atomic_write); returns the text."""
    text = scene_text(scene, where or path)
    atomic_write(path, text)
    return text


def full_scene(scene, where="scene"):
    """The scene (a dict or TOML text) with every default filled in, as `granshear scene FILE`
    prints it, as a dict."""
    return tomllib.loads(_core.full_scene(_text(scene), where))


def schema():
    """Every scene key as `granshear scene --schema` states it: [{"table", "key", "type",
    "unit", "default", "allowed", "meaning", ...}] in the schema's order."""
    return json.loads(_core.scene_schema())


def plan(scene, packing=None, where="scene"):
    """granshear's plan of a run of `scene` (a dict or TOML text), from the data file `packing`
    when given, else from the packing the scene prepares: {"disks", "Lx", "Ly" (σ), "dt_bound"
    (τ), "unstable_dt", "steps", "memory" (bytes), "quench_seconds", "stepping_seconds"}. The
    step count is the run's own; BadInput when `granshear run` would refuse the scene."""
    return dict(_core.plan(_text(scene), where, packing))
