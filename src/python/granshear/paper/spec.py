"""The study file (TOML) of the paper's measurements: its tables and keys, their defaults, and
the one validation every command runs before it writes or runs anything.

A study has four tables: [study] (seed, realizations, N0, phi, dt), [flow_curve] (shear at
constant velocity, MODEL.md §3: rates u/L_y in 1/τ, transient and window strains in L_y),
[constant_force] (shear at constant stress, MODEL.md §5's stop criterion: stresses in ε/σ²,
times in τ) and [overshoot] (the stress overshoot at a fixed rate, with and without the linear
profile). A value that becomes a scene key is checked against that key's range as granshear's
own schema states it (granshear.scenes.schema(): the same table the C++ parser checks); the
rest have their own ranges here. A refusal is a BadInput whose one-line message names the key,
the value given and what is allowed."""

import copy
import json
import math
import re
import tomllib

from granshear import scenes

# The study's own defaults (the paper's protocol), written into every scene it makes: those equal
# to a scene key's default (phi, dt, stop_window, ...) are not read from granshear's, so a study
# file names the same runs whatever granshear's defaults become.
DEFAULTS = {
    "study": {"seed": 1000, "realizations": 4, "N0": [256], "phi": 0.85, "dt": 0.05},
    "flow_curve": {
        "rates": [],
        "transient": 10.0,
        "transient_at": {},
        "window": 100.0,
        "sample_every": 20,
    },
    "constant_force": {
        "stresses": [],
        "flow_strain": 10.0,
        "t_max": 1e5,
        "stop_window": 1000.0,
        "stop_strain": 1e-4,
        "sample_every": 100,
    },
    "overshoot": {
        "phi": [],
        "rate": 1e-3,
        "strain": 1.0,
        "constraint": [False, True],
        "sample_every": 10,
    },
}


class BadInput(ValueError):
    """Input refused; the message is one line (the commands exit with status 2)."""


# ---- what each key of a study file may hold ----
def scene(table, key, within=None):
    """The range of the scene key [table] key (from the schema), optionally narrowed to the
    open interval `within`."""
    return {"scene": (table, key), "within": within}


def list_of(rule, nonempty=False):
    """A list of distinct values, each allowed by rule."""
    return {"list": rule, "nonempty": nonempty}


REALIZATIONS = {"type": "integer", "min": 1, "max": 100000}
N0_LIST = list_of(scene("packing", "N0"), nonempty=True)
PART = {"N0": N0_LIST, "realizations": REALIZATIONS}  # a part may override the study's
KEYS = {
    "study": {
        "seed": scene("packing", "seed"),
        "realizations": REALIZATIONS,
        "N0": N0_LIST,
        "phi": scene("packing", "phi"),
        "dt": scene("run", "dt"),
    },
    "flow_curve": {
        "rates": list_of(scene("shear", "rate")),
        "transient": scene("run", "average_from"),
        # A longer transient for some rates, a table rate -> strain ("0.003" = 40.0): where a
        # rate fails the momentum balance, lengthen its transient rather than drop it.
        "transient_at": {"rate_table": scene("run", "average_from")},
        "window": scene("run", "strain"),
        "sample_every": scene("run", "sample_every"),
        **PART,
    },
    "constant_force": {
        # A list for every N0, or a table N0 -> list (the yield stress falls with N0); the
        # report's analysis takes 0 < stress < 1.
        "stresses": {"list_or_table": list_of(scene("shear", "stress", within=(0, 1)))},
        "flow_strain": scene("shear", "flow_strain"),
        "t_max": scene("run", "time"),
        "stop_window": scene("shear", "stop_window"),
        "stop_strain": scene("shear", "stop_strain"),
        "sample_every": scene("run", "sample_every"),
        **PART,
    },
    "overshoot": {
        "phi": list_of(scene("packing", "phi")),
        "rate": scene("shear", "rate"),
        "strain": scene("run", "strain"),
        "constraint": list_of(scene("shear", "linear_profile")),
        "sample_every": scene("run", "sample_every"),
        **PART,
    },
}


def load_schema(rows=None):
    """The scene schema keyed by (table, key), from granshear.scenes.schema() unless `rows` (its
    list) is given; BadInput when a row lacks changes_results (the cache is keyed by it)."""
    rows = scenes.schema() if rows is None else rows
    schema = {(row["table"], row["key"]): row for row in rows}
    lacking = [f"[{t}] {k}" for (t, k), row in schema.items() if "changes_results" not in row]
    if lacking:
        raise BadInput(
            f"granshear's scene schema gives no changes_results for {lacking[0]}: the cache "
            f"cannot be keyed"
        )
    return schema


def shown(v):
    """A value as the study file would spell it, on one line."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return _json_string(v)
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if math.isnan(v) else ("-inf" if v < 0 else "inf")
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(shown(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{name(k)} = {shown(x)}" for k, x in v.items()) + "}"
    return str(v)


def _json_string(s):
    """s as a TOML basic string (JSON's escapes are TOML's)."""
    return json.dumps(s, ensure_ascii=False)


def name(key):
    """A key as TOML spells it: bare when it can be, else quoted."""
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else _json_string(key)


def number(x):
    """A bound in an interval: whole reals without a fraction (1e5 as 100000)."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x) if isinstance(x, float) else str(x)


def resolve(schema, rule):
    """rule with its range filled in from the scene schema."""
    if "list" in rule:
        return {**rule, "list": resolve(schema, rule["list"])}
    if "list_or_table" in rule:
        return {"list_or_table": resolve(schema, rule["list_or_table"])}
    if "rate_table" in rule:
        return {"rate_table": resolve(schema, rule["rate_table"])}
    if "scene" not in rule:
        return {"min_open": False, "max_open": False, **rule}
    table, key = rule["scene"]
    row = schema.get((table, key))
    if row is None:
        raise BadInput(f"granshear's scene schema has no [{table}] {key}, which the study needs")
    a = row["allowed"]
    r = {"type": row["type"], **{k: a.get(k) for k in ("min", "max", "min_open", "max_open")}}
    if rule["within"]:
        lo, hi = rule["within"]  # open bounds, intersected with the schema's
        if r["min"] is None or lo >= r["min"]:
            r["min"], r["min_open"] = lo, True
        if r["max"] is None or hi <= r["max"]:
            r["max"], r["max_open"] = hi, True
    return r


def interval(r):
    """The range of rule r as messages state it: "in [0, 10)"; an end without a bound is no
    bound at all, "> 0", "<= 1", "of any finite value" (never "inf"), as granshear's own."""
    lo, hi = r["min"], r["max"]
    if lo is None and hi is None:
        return "of any finite value"
    if hi is None:
        return (">" if r["min_open"] else ">=") + " " + number(lo)
    if lo is None:
        return ("<" if r["max_open"] else "<=") + " " + number(hi)
    return f"in {'(' if r['min_open'] else '['}{number(lo)}, {number(hi)}{')' if r['max_open'] else ']'}"


def describe(r, plural=False):
    """What rule r allows, in words."""
    if "list_or_table" in r:
        inner = describe(r["list_or_table"])
        return f"{inner}, or a table N0 -> such a list with one for every N0 of the part"
    if "rate_table" in r:
        return f"a table rate -> {describe(r['rate_table'])}, its rates among flow_curve.rates"
    if "list" in r:
        least = " (at least one)" if r["nonempty"] else ""
        return f"a list{least} of distinct {describe(r['list'], plural=True)}"
    if r["type"] == "boolean":
        return "booleans (true, false)" if plural else "true or false"
    what = ("integers" if plural else "an integer") if r["type"] == "integer" else None
    what = what or ("numbers" if plural else "a number")
    return f"{what} {interval(r)}"


def allowed(r, v):
    """Whether the single value v is allowed by rule r."""
    if r["type"] == "boolean":
        return isinstance(v, bool)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    if r["type"] == "integer" and not isinstance(v, int):
        return False
    if not math.isfinite(v):
        return False
    lo, hi = r["min"], r["max"]
    if lo is not None and (v <= lo if r["min_open"] else v < lo):
        return False
    if hi is not None and (v >= hi if r["max_open"] else v > hi):
        return False
    return True


def normal(r, v):
    """v as the study records it: reals as floats."""
    return float(v) if r["type"] == "real" else v


def check(where, v, r):
    """v, normalized (reals as floats), if rule r allows it; else BadInput naming where."""
    if "list" in r:
        if not isinstance(v, list):
            raise BadInput(f"{where} = {shown(v)}: allowed {describe(r)}")
        seen = set()
        for x in v:
            if not allowed(r["list"], x):
                raise BadInput(f"{where} = {shown(v)}: allowed {describe(r)}; {shown(x)} is not")
            # Distinct as run directories name them (reals to 6 significant digits).
            tag = f"{x:g}" if r["list"]["type"] == "real" else shown(x)
            if tag in seen:
                raise BadInput(f"{where} = {shown(v)}: allowed {describe(r)}; {tag} is given twice")
            seen.add(tag)
        if r["nonempty"] and not v:
            raise BadInput(f"{where} = []: allowed {describe(r)}")
        return [normal(r["list"], x) for x in v]
    if not allowed(r, v):
        raise BadInput(f"{where} = {shown(v)}: allowed {describe(r)}")
    return normal(r, v)


def _known_keys(raw):
    """BadInput for the first unknown table or key of the raw study."""
    for section, given in raw.items():
        if section not in KEYS:
            raise BadInput(f"[{name(section)}]: unknown table; allowed tables: {', '.join(KEYS)}")
        if not isinstance(given, dict):
            raise BadInput(
                f"{name(section)} = {shown(given)}: allowed a table [{section}] of keys "
                f"{', '.join(KEYS[section])}"
            )
        for key, v in given.items():
            if key not in KEYS[section]:
                raise BadInput(
                    f"{section}.{name(key)} = {shown(v)}: unknown key; allowed keys of "
                    f"[{section}]: {', '.join(KEYS[section])}"
                )


def _stresses(cf, rule):
    """constant_force.stresses as a table N0 (text) -> checked list, for every N0 of the part."""
    r, where = rule["list_or_table"], "constant_force.stresses"
    if isinstance(cf["stresses"], list):
        return {str(n0): check(where, cf["stresses"], r) for n0 in cf["N0"]}
    if not isinstance(cf["stresses"], dict):
        raise BadInput(f"{where} = {shown(cf['stresses'])}: allowed {describe(rule)}")
    table, n0s = cf["stresses"], [str(n) for n in cf["N0"]]
    for k, v in table.items():
        if k not in n0s:
            raise BadInput(
                f"{where}.{name(k)} = {shown(v)}: unknown N0; allowed the N0 of "
                f"[constant_force]: {', '.join(n0s)}"
            )
    out = {k: check(f"{where}.{k}", v, r) for k, v in table.items()}
    missing = [k for k in n0s if k not in table]
    if any(out.values()) and missing:
        raise BadInput(
            f"{where} = {shown(table)}: allowed {describe(rule)}; N0 = {missing[0]} has none"
        )
    return out


def _transients(fc, rules):
    """flow_curve.transient_at as a table rate ("%g") -> checked strain, its rates the part's."""
    where, r = "flow_curve.transient_at", rules["transient_at"]
    if not isinstance(fc["transient_at"], dict):
        raise BadInput(f"{where} = {shown(fc['transient_at'])}: allowed {describe(r)}")
    rates = {f"{q:g}": q for q in fc["rates"]}
    for k, v in fc["transient_at"].items():
        try:
            known = f"{float(k):g}" in rates
        except ValueError:
            known = False
        if not known:
            raise BadInput(
                f"{where}.{name(k)} = {shown(v)}: not a rate of flow_curve.rates; allowed "
                f"{', '.join(rates) or 'none (no rates)'}"
            )
    out = {
        f"{float(k):g}": check(f"{where}.{name(k)}", v, r["rate_table"])
        for k, v in fc["transient_at"].items()
    }
    if not math.isfinite(max([fc["transient"], *out.values()]) + fc["window"]):
        raise BadInput(
            f"flow_curve.window = {shown(fc['window'])}: allowed "
            f"{describe(rules['window'])} with transient + window finite"
        )
    return out


def validate(raw, schema=None):
    """The study (a dict of the four tables) with defaults filled in and every value checked
    against `schema` (load_schema()'s; granshear's own when None); BadInput names the first
    refusal."""
    schema = load_schema() if schema is None else schema
    rules = {s: {k: resolve(schema, r) for k, r in keys.items()} for s, keys in KEYS.items()}
    _known_keys(raw)
    study = {}
    for section, defaults in DEFAULTS.items():
        given = raw.get(section, {})
        values = {}
        for key, r in rules[section].items():
            if key in given:
                if "list_or_table" in r or "rate_table" in r:
                    values[key] = given[key]  # below, once the part's N0 or rates are known
                else:
                    values[key] = check(f"{section}.{key}", given[key], r)
            elif key in defaults:
                values[key] = copy.deepcopy(defaults[key])
        study[section] = values
    s = study["study"]
    for section in ("flow_curve", "constant_force", "overshoot"):
        study[section].setdefault("N0", list(s["N0"]))
        study[section].setdefault("realizations", s["realizations"])
    cf = study["constant_force"]
    cf["stresses"] = _stresses(cf, rules["constant_force"]["stresses"])
    fc = study["flow_curve"]
    fc["transient_at"] = _transients(fc, rules["flow_curve"])
    # Realization r is prepared with packing seed = seed + r: all of them in the seed's range.
    most = max(study[p]["realizations"] for p in study)
    seed = rules["study"]["seed"]
    top = seed["max"] - (most - 1) if seed["max"] is not None else None
    if top is not None and s["seed"] > top:
        narrowed = {**seed, "max": top, "max_open": False}
        raise BadInput(
            f"study.seed = {shown(s['seed'])}: allowed {describe(narrowed)} (seed + r for "
            f"{most} realizations must stay {interval(seed)})"
        )
    return study


def read_study(path):
    """The study file's bytes and its TOML; BadInput naming the file otherwise."""
    try:
        with open(path, "rb") as f:
            source = f.read()
    except OSError as e:
        raise BadInput(f"{path}: cannot read: {e.strerror or e}")
    try:
        return source, tomllib.loads(source.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise BadInput(f"{path}: not UTF-8 text: {e}")
    except tomllib.TOMLDecodeError as e:
        raise BadInput(f"{path}: invalid TOML: {e}")
