"""Error against CPU time of the paper's measurements (issue 14): for Σ_yv, Σ_yf and Δ, each
protocol knob's settings as (CPU seconds, statistical error, systematic shift against the knob's
reference setting), so a user can pick the cheapest protocol for a target error.

Made from the records of studies that differ in one knob each (studies/protocol256*.toml):
  window        Σ_yv over the first 20, 50, 100 strains of one set of runs (the blocks of
                granshear.paper.records), CPU in proportion to the strain run; reference: the
                longest.
  t_max         Σ_yf as it would be with a run stopped at t_max (a verdict reached later is
                undecided), CPU in proportion; reference: the largest t_max run.
  dt            the same realizations (one packing each) at each time step; reference: the
                smallest dt.
  realizations  the first n realizations; reference: all of them.
Σ_yf is the half-flowing stress (the estimator of the larger sizes); Δ is the bias-corrected
overshoot (estimators.overshoot less its noise). A shift's error is the bootstrap's of the
difference, realizations resampled jointly (the settings share them), so a shift well inside
its error says the knob's setting is not biased at this precision. Stresses in ε/σ², CPU in
seconds (the run loops' and packings' of the runs an estimate uses)."""

import math
import os

import numpy as np

from . import estimators as E
from .records import GRID_POINTS, WINDOW_BLOCKS, read_records
from .tasks import transient_of

WINDOWS = (20.0, 50.0, 100.0)
T_MAX = (1e4, 2e4, 5e4, 1e5)
DRAWS = 300
SEED = 2024  # the bootstrap seed: the same records give the same table
# The error a user would aim at, to size the recommended protocol's realizations: about 4% of
# the yield stresses at N0 256, and the 0.03 for Δ.
TARGET = {"sigma_yv": 1e-5, "sigma_yf": 2e-5, "delta": 0.03}
MIN_REALIZATIONS = 4  # fewer cannot state their own error


def load(paths, n0):
    """[(study, its records of size n0)] of the records files; RecordError naming a bad one."""
    out = []
    for p in paths:
        header, recs = read_records(p)
        out.append((header["study"], [x for x in recs.values() if x["N0"] == n0]))
    return out


def packing_cost(runs):
    return sum({x["packing_key"]: x.get("packing_seconds") or 0.0 for x in runs}.values())


# ---- the three quantities as functions of {realization: its runs' data} ----
def sigma_yv(groups):
    """groups {r: [(rate, Σ, steady)]} -> (Σ_yv,) or None."""
    g, _ = E.steady_groups([(r, q, v, ok) for r, pts in groups.items() for q, v, ok in pts])
    f = E.fit_flow(g)
    return None if f is None else (f[0],)


def verdict_groups(groups):
    return {r: {q: v for q, v, _ in pts} for r, pts in groups.items()}


def sigma_yf(groups):
    """groups {r: [(stress, verdict, γ)]} -> (Σ_yf half flowing,) or None."""
    h = E.half_flowing(verdict_groups(groups))
    return None if h is None else (h[0],)


def delta(groups, grid, strain):
    cs = np.array([groups[r] for r in sorted(groups)])
    return (E.overshoot_corrected(cs, grid, strain),)


def shift(f, a, b, rng):
    """(f(a) − f(b), its bootstrap error) over the realizations a and b share."""
    keys = sorted(set(a) & set(b))
    fa, fb = f({k: a[k] for k in keys}), f({k: b[k] for k in keys})
    if fa is None or fb is None:
        return math.nan, math.nan
    d = []
    for _ in range(DRAWS):
        pick = [keys[i] for i in rng.integers(0, len(keys), len(keys))]
        x = f({j: a[k] for j, k in enumerate(pick)})
        y = f({j: b[k] for j, k in enumerate(pick)})
        if x is not None and y is not None:
            d.append(x[0] - y[0])
    return fa[0] - fb[0], float(np.std(d, ddof=1)) if len(d) > 10 else math.nan


def stat(f, groups, rng, extra=0.0):
    est, se = E.bootstrap(f, groups, rng, DRAWS)
    if est is None:
        return math.nan, math.nan
    return float(est[0]), math.hypot(float(se[0]), extra)


def first(groups, n):
    return {r: groups[r] for r in sorted(groups)[:n]}


# ---- the settings of each knob ----
def flow_settings(studies):
    """({(knob, label): (groups, cpu)}, the key of all the first study's runs) of Σ_yv: the
    window knob from the first study (the reference), dt from every study at its shortest
    window."""
    out, reference = {}, None
    for study, recs in studies:
        fc, dt = study["flow_curve"], study["study"]["dt"]
        runs = [x for x in recs if x["kind"] == "flow_curve"]
        if not runs:
            continue
        per = {}
        for w in WINDOWS:
            if w > fc["window"] + 1e-9:
                continue
            blocks = int(round(WINDOW_BLOCKS * w / fc["window"]))

            def share(x):  # the part of run x's strain a window w needs
                t = transient_of(fc, x["param"])
                return (t + w) / (t + fc["window"])

            g = {}
            for x in runs:
                b = [v for v in x["curve"]["sigma"][:blocks] if v is not None]
                g.setdefault(x["r"], []).append(
                    (x["param"], float(np.mean(b)), x["numbers"]["steady"])
                )
            per[w] = (g, sum(share(x) * x["cpu_seconds"] for x in runs) + packing_cost(runs))
        if study is studies[0][0]:
            for w, v in per.items():
                out[("window", f"window {w:g}")] = v
            reference = ("window", f"window {max(per):g}")
        out[("dt", f"dt {dt:g}")] = per[min(per)]
    return out, reference


def force_settings(studies):
    """As flow_settings for Σ_yf: t_max from the first study, dt from every study at its t_max."""
    out, reference = {}, None
    for study, recs in studies:
        dt = study["study"]["dt"]
        runs = [x for x in recs if x["kind"] == "constant_force"]
        if not runs:
            continue
        t_max = study["constant_force"]["t_max"]
        for t in T_MAX:
            if t > t_max * (1 + 1e-9):
                continue
            g, cpu = {}, packing_cost(runs)
            for x in runs:
                end = x["curve"]["time"][-1] if x["curve"]["time"] else 0.0
                v = x["numbers"]["verdict"] if end <= t * (1 + 1e-9) else "undecided"
                g.setdefault(x["r"], []).append((x["param"], v, x["numbers"]["strain"]))
                cpu += x["cpu_seconds"] * min(1.0, t / end) if end > 0 else x["cpu_seconds"]
            if t == t_max:
                out[("dt", f"dt {dt:g}")] = (g, cpu)
            if study is studies[0][0]:
                out[("t_max", f"t_max {t:g}")] = (g, cpu)
                reference = ("t_max", f"t_max {t:g}")
    return out, reference


def overshoot_settings(studies, combo):
    """({("dt", label): (groups, cpu)}, the first study's key) of Δ in one (φ, constraint)."""
    out, reference = {}, None
    for study, recs in studies:
        dt = study["study"]["dt"]
        runs = [
            x
            for x in recs
            if x["kind"] == "overshoot"
            and abs(x["phi"] - combo[0]) < 1e-9
            and x["param"] == combo[1]
        ]
        if runs:
            g = {x["r"]: np.array(x["curve"]["sigma"]) for x in runs}
            out[("dt", f"dt {dt:g}")] = (
                g,
                sum(x["cpu_seconds"] for x in runs) + packing_cost(runs),
            )
            reference = reference or ("dt", f"dt {dt:g}")
    return out, reference


def with_realizations(settings, reference, counts):
    """Adds the realizations knob: the first n realizations of the reference setting (n ≥ 4:
    a bootstrap over fewer says little about its own error)."""
    g, cpu = settings[reference]
    total = len(g)
    for n in sorted({total, *(n for n in counts if n < total)}):
        settings[("realizations", f"{n} realizations")] = (first(g, n), cpu * n / total)
    return settings


def knob_rows(quantity, case, f, settings, rng, home_dt, grid_error=None):
    """Rows: each setting's estimate, statistical error, CPU and shift against its knob's
    reference (the longest window, the largest t_max, the smallest dt, all realizations).
    `home` marks the setting of the first study's runs (its dt, home_dt; on the other knobs the
    reference), which the realizations knob varies."""
    rows = []
    for knob in ("realizations", "window", "t_max", "dt"):
        mine = {label: v for (k, label), v in settings.items() if k == knob}
        if len(mine) < (1 if knob == "realizations" else 2):  # the reference's error alone
            continue

        ref = (min if knob == "dt" else max)(mine, key=lambda label: value(knob, label))
        ref_stat = stat(f, mine[ref][0], rng, grid_error(mine[ref][0]) if grid_error else 0.0)
        for label in sorted(mine, key=lambda label: value(knob, label)):
            g, cpu = mine[label]
            extra = grid_error(g) if grid_error else 0.0
            est, se = ref_stat if label == ref else stat(f, g, rng, extra)
            if knob == "realizations":
                # Nested subsets: the difference's variance is the subset's less the whole's.
                d, de = est - ref_stat[0], math.sqrt(max(se**2 - ref_stat[1] ** 2, 0.0))
            else:
                d, de = shift(f, g, mine[ref][0], rng)
            rows.append(
                dict(
                    quantity=quantity,
                    case=case,
                    knob=knob,
                    setting=label,
                    reference=label == ref,
                    home=label == (f"dt {home_dt:g}" if knob == "dt" else ref),
                    realizations=len(g),
                    cpu_seconds=cpu,
                    estimate=est,
                    stat_error=se,
                    shift=0.0 if label == ref else d,
                    shift_error=0.0 if label == ref else de,
                )
            )
    return rows


def grid_error_of(groups):
    h = E.half_flowing(verdict_groups(groups))
    return h[1] / math.sqrt(12) if h is not None else 0.0


def value(knob, setting):
    """The number a setting's label names: '4 realizations' -> 4, 'window 20' -> 20."""
    words = setting.split()
    return float(words[0] if knob == "realizations" else words[-1])


def unbiased(r):
    return math.isfinite(r["shift_error"]) and abs(r["shift"]) <= 2 * r["shift_error"]


def recommend(rows, quantity, case):
    """The protocol that reaches TARGET for the least CPU, as this data predicts it: on each knob
    the trusted setting (the reference, and outwards from it the settings whose shift is within
    2 of its errors, up to the first that is not) of least CPU × error²
    (the CPU to reach a given error scales so with the realizations), and the realizations
    count that brings the error to TARGET (at least MIN_REALIZATIONS). Returns None without
    the reference's error."""
    mine = [
        r
        for r in rows
        if r["quantity"] == quantity and r["case"] == case and math.isfinite(r["stat_error"])
    ]
    base = [r for r in mine if r["knob"] == "realizations" and r["reference"]]
    if not base:
        return None
    b = base[0]
    per = b["cpu_seconds"] / b["realizations"]  # one realization's CPU ...
    var = b["stat_error"] ** 2 * b["realizations"]  # ... and variance
    choice = {}
    for knob in ("window", "t_max", "dt"):
        k = [r for r in mine if r["knob"] == knob]
        if not k:
            continue
        ref = next(r for r in k if r["reference"])
        # Trusted: the settings from the reference outwards up to the first biased one (a
        # setting beyond a biased one is not trusted even when its own shift happens small).
        order = sorted(
            k, key=lambda r: abs(math.log(value(knob, r["setting"]) / value(knob, ref["setting"])))
        )
        ok = []
        for r in order:
            if not (r["reference"] or unbiased(r)):
                break
            ok.append(r)
        best = min(ok, key=lambda r: r["cpu_seconds"] * r["stat_error"] ** 2)
        choice[knob] = best["setting"]
        home = next(r for r in k if r["home"])  # where the realizations knob sits
        per *= best["cpu_seconds"] / home["cpu_seconds"]
        var *= (best["stat_error"] / home["stat_error"]) ** 2
    target = TARGET[quantity]
    n = max(MIN_REALIZATIONS, math.ceil(var / target**2))
    return dict(choice=choice, realizations=n, cpu_seconds=n * per, target=target)


NAMES = {"sigma_yv": "Σ_yv", "sigma_yf": "Σ_yf (half flowing)", "delta": "Δ − noise"}


def panels(rows):
    return list(dict.fromkeys((r["quantity"], r["case"]) for r in rows))


def title(q, case):
    return f"{NAMES[q]}{', ' + case if case else ''}"


def fmt(x, digits=2):
    return "—" if x is None or not math.isfinite(x) else f"{x:.{digits}e}"


def markdown(rows, studies, paths, out):
    """error_vs_cpu.md's text: each panel's knob table and its recommended protocol (paths: the
    records files, named relative to out)."""
    lines = [
        "# Error against CPU time of Σ_yv, Σ_yf and Δ at N0 256",
        "",
        "Made by protocol_cost.py from the records "
        + ", ".join(os.path.relpath(p, out) for p in paths)
        + f" (granshear commit{'s' if len(commits(studies)) > 1 else ''} "
        f"{', '.join(commits(studies))}). CPU time: the run loops and packings of the runs an "
        "estimate uses (a shorter window or t_max: in proportion to the strain or time run).",
        "",
        "Each knob is varied alone from its reference (the longest window, the largest t_max, "
        "the smallest dt, all realizations); the statistical error is the bootstrap's over "
        "realizations, the shift the estimate's change from the reference with the bootstrap "
        "error of that difference (realizations resampled jointly).",
        "",
    ]
    for q, case in panels(rows):
        lines += [
            f"## {title(q, case)}",
            "",
            "| knob | setting | realizations | CPU s | estimate | statistical error | shift from reference |",
            "|---|---|---:|---:|---:|---:|---:|",
        ]
        for r in rows:
            if (r["quantity"], r["case"]) == (q, case):
                sh = (
                    "reference"
                    if r["reference"]
                    else f"{fmt(r['shift'])} ± {fmt(r['shift_error'], 1)}"
                )
                lines.append(
                    f"| {r['knob']} | {r['setting']} | {r['realizations']} | {r['cpu_seconds']:.0f} | "
                    f"{fmt(r['estimate'], 3)} | {fmt(r['stat_error'])} | {sh} |"
                )
        rec = recommend(rows, q, case)
        if rec:
            lines += [
                "",
                f"Recommended for an error of {rec['target']:g}: "
                + "".join(f"{c}, " for c in rec["choice"].values())
                + f"{rec['realizations']} realizations: about {rec['cpu_seconds']:.0f} CPU s at N0 256 "
                "(on each knob the trusted setting of least CPU × error²; trusted: the reference "
                "and, outwards from it, settings whose shift is within 2 of its errors, up to the "
                "first that is not).",
            ]
        lines.append("")
    lines.append(
        "Figure: error_vs_cpu.png (filled: statistical error; open: |shift| from the knob's reference)."
    )
    return "\n".join(lines) + "\n"


def commits(studies):
    return sorted({x["commit"] for _, recs in studies for x in recs})


def compute(studies, rng=None):
    """The rows of every quantity's knobs (knob_rows) from load()'s studies, the first study
    the home of the realizations knob; rng numpy's default_rng(SEED) when None."""
    rng = np.random.default_rng(SEED) if rng is None else rng
    home_dt = studies[0][0]["study"]["dt"]
    rows = []
    fs, ref = flow_settings(studies)
    if fs:
        fs = with_realizations(fs, ref, (4, 8))
        rows += knob_rows("sigma_yv", "", sigma_yv, fs, rng, home_dt)
    ks, ref = force_settings(studies)
    if ks:
        ks = with_realizations(ks, ref, (4, 8))
        rows += knob_rows("sigma_yf", "", sigma_yf, ks, rng, home_dt, grid_error_of)
    ov = studies[0][0]["overshoot"]
    grid = np.linspace(0.0, ov["strain"], GRID_POINTS)
    combos = sorted(
        {(x["phi"], x["param"]) for _, recs in studies for x in recs if x["kind"] == "overshoot"}
    )
    for phi, tag in combos:
        os_ = with_realizations(*overshoot_settings(studies, (phi, tag)), (8, 16, 32, 64))
        rows += knob_rows(
            "delta", f"φ {phi:g} {tag}", lambda g: delta(g, grid, ov["strain"]), os_, rng, home_dt
        )
    return rows
