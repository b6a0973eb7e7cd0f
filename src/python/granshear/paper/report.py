"""A study's report from its per-run records: the tables (flow curve, constant force, size,
overshoot, every fit's parameters), report.md with the table against the paper, and the
row-by-row comparison of two reports within their combined errors.

build() makes every number from the records (fits with bootstrap errors over realizations,
granshear.paper.estimators), write_tables() the CSVs, markdown() report.md's text;
granshear.paper.figures draws the figures. Units: stresses Σ in ε/σ², rates u/L_y in 1/τ,
strains in L_y, times in τ, CPU in seconds. A mean of no runs is absent (None: "—" in report.md,
an empty CSV cell); a mean of one run has no error."""

import csv
import io
import math
import os
from dataclasses import dataclass, field

import numpy as np

from granshear.files import atomic_write, mean_se

from . import estimators as E
from .records import GRID_POINTS
from .tasks import tasks

SEED = 12345  # the report's bootstrap seed: the same records give the same report
PARTS = ("flow_curve", "constant_force", "overshoot")
# The paper's values (Xu & O'Hern), for the table against it.
PAPER = {
    "sigma_yv": 2.1e-4,
    "alpha": 0.63,
    "sigma_yf": 4.4e-4,
    "beta": 0.20,
    "sigma_yinf": 1.7e-4,
    "eta_f": 0.75,
    "eta_v": 1.1,
    "uc_slope": -1.2,
    "delta_085": 0.09,
    "delta_110": 0.15,
}


@dataclass
class Report:
    """Every number of a study's report (build())."""

    study: dict
    runs: dict  # part -> its recorded runs
    expected: dict  # part -> the number of its tasks
    flow_rows: list = field(default_factory=list)
    flow_fits: dict = field(default_factory=dict)  # N0 -> Σ_yv, A_v, α with errors, excluded
    force_rows: list = field(default_factory=list)
    force_fits: dict = field(default_factory=dict)  # N0 -> estimators.force_yield's dict
    brackets: dict = field(default_factory=dict)  # N0 -> (all stopped ≤, all flowing ≥)
    size_rows: list = field(default_factory=list)
    size_fits: dict = field(default_factory=dict)  # "sigma_yv"/"sigma_yf" -> fit_size's
    asymptotes: dict = None  # estimators.compare_asymptotes', or None
    ucs: list = field(default_factory=list)  # [(N0, u_c, its error)] where u_c > 0
    uc_slope: tuple = None  # estimators.uc_slope's (slope, error), or None
    over_rows: list = field(default_factory=list)
    curves: dict = field(default_factory=dict)  # (N0, φ, tag) -> (mean curve, its SE or None)
    grid: np.ndarray = None  # the overshoot curves' strains

    def cpu(self, part):
        return sum(x["cpu_seconds"] for x in self.runs[part])

    def realizations(self, part, n0):
        return len({x["r"] for x in self.runs[part] if x["N0"] == n0})


def by_part(study, recorded):
    """(part -> its recorded runs in task order, part -> its number of tasks)."""
    runs, expected = {k: [] for k in PARTS}, {k: 0 for k in PARTS}
    for t in tasks(study):
        expected[t.kind] += 1
        if t.name in recorded:
            runs[t.kind].append(recorded[t.name])
    return runs, expected


def build(study, recorded, rng=None, draws=E.BOOT):
    """The Report of a study (the records' header study) from its records {task: record};
    rng: the bootstrap's generator (numpy's default_rng(SEED) when None), `draws` resamplings per
    error. The fits draw from it in a fixed order: flow curves, constant force, u_c, overshoots."""
    rng = np.random.default_rng(SEED) if rng is None else rng
    runs, expected = by_part(study, recorded)
    rep = Report(study=study, runs=runs, expected=expected)
    flow_groups = _flow(rep, rng, draws)
    joint, ceilings = _force(rep, rng, draws)
    _sizes(rep, flow_groups, joint, ceilings, rng, draws)
    _overshoot(rep, rng, draws)
    return rep


def _flow(rep, rng, draws):
    """The flow curve's rows and fits; {N0: {realization: {rate: Σ}}} of the steady rates."""
    fc, groups_of = rep.study["flow_curve"], {}
    for n0 in fc["N0"]:
        mine = [x for x in rep.runs["flow_curve"] if x["N0"] == n0]
        groups, unsteady = E.steady_groups(
            [(x["r"], x["param"], x["numbers"]["sigma"], x["numbers"]["steady"]) for x in mine]
        )
        for rate in fc["rates"]:
            at = [x for x in mine if x["param"] == rate]
            m, e = mean_se([x["numbers"]["sigma"] for x in at])
            rep.flow_rows.append(
                dict(
                    N0=n0,
                    rate=rate,
                    realizations=len(at),
                    sigma=m,
                    sigma_se=e,
                    top_wall=mean_se([x["numbers"]["top_wall"] for x in at])[0],
                    bottom_wall=mean_se([x["numbers"]["bottom_wall"] for x in at])[0],
                    steady=sum(x["numbers"]["steady"] for x in at),
                    cpu_seconds=sum(x["cpu_seconds"] for x in at),
                )
            )
        groups_of[n0] = groups
        est, err = E.bootstrap(E.fit_flow, groups, rng, draws)
        if est is not None:
            rep.flow_fits[n0] = dict(
                sigma_yv=est[0],
                sigma_yv_se=err[0],
                A_v=est[1],
                A_v_se=err[1],
                alpha=est[2],
                alpha_se=err[2],
                excluded=unsteady,
            )
    return groups_of


def _present(values):
    """The values that exist (a flowing run's rate may be None: too few samples)."""
    return [v for v in values if v is not None]


def force_row(n0, stress, at):
    """The constant-force table's row of the runs `at` at one N0 and stress."""
    verdict = [x["numbers"]["verdict"] for x in at]
    stopped = [x for x in at if x["numbers"]["verdict"] == "stopped"]
    flowing = [x for x in at if x["numbers"]["verdict"] == "flowing"]
    g, ge = mean_se([x["numbers"]["strain"] for x in stopped])
    rate, rate_se = mean_se(_present(x["numbers"].get("flowing_rate") for x in flowing))
    # When the stopped runs came to rest, and how fast the undecided ones still moved.
    t_stop, t_stop_se = mean_se([x["curve"]["time"][-1] for x in stopped])
    late, late_se = mean_se(
        _present(
            E.second_half_rate(x["curve"]["time"], x["curve"]["strain"])
            for x in at
            if x["numbers"]["verdict"] == "undecided"
        )
    )
    return dict(
        N0=n0,
        stress=stress,
        realizations=len(at),
        stopped=len(stopped),
        flowing=len(flowing),
        undecided=verdict.count("undecided"),
        gamma_s=g,
        gamma_s_se=ge,
        flow_rate=rate,
        flow_rate_se=rate_se,
        stop_time=t_stop,
        stop_time_se=t_stop_se,
        undecided_rate=late,
        undecided_rate_se=late_se,
        cpu_seconds=sum(x["cpu_seconds"] for x in at),
    )


def _force(rep, rng, draws):
    """The constant-force rows and Σ_yf; ({N0: (stopped groups, verdict groups)}, ceilings)."""
    cf, joint, ceilings = rep.study["constant_force"], {}, {}
    for n0 in cf["N0"]:
        mine = [x for x in rep.runs["constant_force"] if x["N0"] == n0]
        groups, stopped_all, flowing_all = {}, [], []
        for stress in cf["stresses"].get(str(n0), []):
            at = [x for x in mine if x["param"] == stress]
            for x in at:
                if x["numbers"]["verdict"] == "stopped":
                    groups.setdefault(x["r"], {})[stress] = x["numbers"]["strain"]
            row = force_row(n0, stress, at)
            rep.force_rows.append(row)
            if at and row["stopped"] == len(at):
                stopped_all.append(stress)
            if at and row["flowing"] == len(at):
                flowing_all.append(stress)
        rep.brackets[n0] = (
            max(stopped_all) if stopped_all else math.nan,
            min(flowing_all) if flowing_all else math.nan,
        )
        verdicts = {}
        for x in mine:
            verdicts.setdefault(x["r"], {})[x["param"]] = x["numbers"]["verdict"]
        joint[n0] = (groups, verdicts)
        ceilings[n0] = min(flowing_all) if flowing_all else 1.0
        f = E.force_yield(groups, verdicts, ceilings[n0], rng, draws)
        if f is not None:
            rep.force_fits[n0] = f
    return joint, ceilings


def uc_error(v, f, flow_groups, force_groups, verdict_groups, ceiling, rng, draws=E.BOOT):
    """The bootstrap error of u_c at one size (v, f: its flow and force fits): both protocols'
    realizations resampled together (one packing each); where Σ_yf is the half-flowing stress
    its grid error (which the bootstrap keeps fixed) enters through du_c/dΣ_yf."""
    uc = E.jump_rate(f["sigma_yf"], (v["sigma_yv"], v["A_v"], v["alpha"]))
    keys = set(flow_groups) | set(verdict_groups)
    joint = {
        r: (flow_groups.get(r, {}), force_groups.get(r, {}), verdict_groups.get(r, {}))
        for r in keys
    }
    how = "fit" if f["sigma_yf_from"] == "fit" else "half"
    _, e = E.bootstrap(lambda j: E.rate_jump(j, how, ceiling), joint, rng, draws)
    se = float(e[0]) if e is not None else math.nan
    if how == "half":
        grid = math.sqrt(max(f["sigma_half_se"] ** 2 - f["sigma_half_boot_se"] ** 2, 0.0))
        se = math.hypot(se, uc / (v["alpha"] * (f["sigma_yf"] - v["sigma_yv"])) * grid)
    return se


def size_data(rows, key):
    """(N0s, values, errors) of the sizes where `key` was measured, errors at least 1e-9."""
    rows = [r for r in rows if not math.isnan(r[key])]
    return (
        tuple(
            np.array(v) for v in zip(*[(r["N0"], r[key], max(r[key + "_se"], 1e-9)) for r in rows])
        )
        or (np.array([]),) * 3
    )


def _sizes(rep, flow_groups, joint, ceilings, rng, draws):
    """The size table (Σ_yv, Σ_yf, u_c per N0), the size fits and u_c's slope."""
    for n0 in sorted(set(rep.flow_fits) | set(rep.force_fits)):
        v, f = rep.flow_fits.get(n0), rep.force_fits.get(n0)
        uc = uc_se = math.nan
        if v and f and f["sigma_yf"] > v["sigma_yv"]:
            uc = E.jump_rate(f["sigma_yf"], (v["sigma_yv"], v["A_v"], v["alpha"]))
            uc_se = uc_error(v, f, flow_groups[n0], *joint[n0], ceilings[n0], rng, draws)
        rep.size_rows.append(
            dict(
                N0=n0,
                sigma_yv=v["sigma_yv"] if v else math.nan,
                sigma_yv_se=v["sigma_yv_se"] if v else math.nan,
                sigma_yf=f["sigma_yf"] if f else math.nan,
                sigma_yf_se=f["sigma_yf_se"] if f else math.nan,
                u_c=uc,
                u_c_se=uc_se,
                # The half-flowing stress alone: one estimator at every size, for size fits that
                # do not mix it with the γ_s fit (granshear.paper.sizes fits both).
                sigma_half=f["sigma_half"] if f else math.nan,
                sigma_half_se=f["sigma_half_se"] if f else math.nan,
            )
        )
    for key in ("sigma_yv", "sigma_yf"):
        rep.size_fits[key] = E.fit_size(*size_data(rep.size_rows, key))
    if rep.size_rows:
        f, v = size_data(rep.size_rows, "sigma_yf"), size_data(rep.size_rows, "sigma_yv")
        rep.asymptotes = E.compare_asymptotes(f, v)
    rep.ucs = [(r["N0"], r["u_c"], r["u_c_se"]) for r in rep.size_rows if r["u_c"] > 0]
    rep.uc_slope = E.uc_slope(*zip(*rep.ucs)) if rep.ucs else None


def _overshoot(rep, rng, draws):
    """The overshoot rows (Δ, its error and noise per N0, φ and constraint) and mean curves."""
    ov = rep.study["overshoot"]
    rep.grid = np.linspace(0.0, ov["strain"], GRID_POINTS)
    for n0 in ov["N0"]:
        for phi in ov["phi"]:
            for tag in ("free", "constrained"):
                at = [
                    x
                    for x in rep.runs["overshoot"]
                    if x["N0"] == n0 and x["phi"] == phi and x["param"] == tag
                ]
                if not at:
                    continue
                cs = np.array([x["curve"]["sigma"] for x in at])  # on the grid (records)
                sm, sp, d = E.overshoot(cs, rep.grid, ov["strain"])
                e = E.overshoot_se(cs, rep.grid, ov["strain"], rng, draws)
                noise = E.overshoot_noise(cs, rep.grid, ov["strain"])
                stats = [mean_se(col) for col in cs.T]
                rep.curves[(n0, phi, tag)] = (
                    np.array([m for m, _ in stats]),
                    np.array([s for _, s in stats]) if len(cs) > 1 else None,
                )
                rep.over_rows.append(
                    dict(
                        N0=n0,
                        phi=phi,
                        constraint=tag,
                        realizations=len(at),
                        sigma_m=sm,
                        sigma_m_se=e[0],
                        sigma_p=sp,
                        sigma_p_se=e[1],
                        delta=d,
                        delta_se=e[2],
                        delta_noise=noise,
                        delta_corrected=d - noise,
                        cpu_seconds=sum(x["cpu_seconds"] for x in at),
                    )
                )


# ---- the tables ----
def csv_text(rows, columns=None):
    """Rows (dicts) as CSV text, columns those of the first row unless given; None as an empty
    cell."""
    s = io.StringIO()
    w = csv.DictWriter(s, fieldnames=columns or list(rows[0]), lineterminator="\r\n")
    w.writeheader()
    w.writerows(rows)
    return s.getvalue()


def fit_rows(rep):
    """One row per fit (flow curve and constant force per N0, the two size fits), each with
    its own parameters."""
    rows = [
        dict(
            fit="flow_curve",
            N0=n0,
            **{k: v for k, v in f.items() if k != "excluded"},
            excluded=" ".join(f"{q:g}" for q in f["excluded"]),
        )
        for n0, f in rep.flow_fits.items()
    ]
    rows += [dict(fit="constant_force", N0=n0, **f) for n0, f in rep.force_fits.items()]
    for name, key in (("size_sigma_yf", "sigma_yf"), ("size_sigma_yv", "sigma_yv")):
        p, se = rep.size_fits.get(key, (None, None))
        if p is not None:
            rows.append(
                dict(
                    fit=name,
                    sigma_yinf=p[0],
                    sigma_yinf_se=se[0],
                    B=p[1],
                    B_se=se[1],
                    eta=p[2],
                    eta_se=se[2],
                )
            )
    return rows


def write_tables(rep, directory):
    """flow_curve.csv, constant_force.csv, size.csv, overshoot.csv (each when it has rows) and
    fits.csv (one table of every fit, columns the union of theirs) into directory."""
    for name, rows in (
        ("flow_curve.csv", rep.flow_rows),
        ("constant_force.csv", rep.force_rows),
        ("size.csv", rep.size_rows),
        ("overshoot.csv", rep.over_rows),
    ):
        if rows:
            atomic_write(os.path.join(directory, name), csv_text(rows))
    rows = fit_rows(rep)
    if rows:
        cols = list(dict.fromkeys(k for r in rows for k in r))
        atomic_write(os.path.join(directory, "fits.csv"), csv_text(rows, cols))


def fmt(x, e=None, digits=2):
    """A value (and its error) as the report prints it; "—" for an absent or nan value."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "—"
    s = f"{x:.{digits}e}" if abs(x) < 1e-2 or abs(x) >= 1e3 else f"{x:.{digits + 1}g}"
    if e is not None and not math.isnan(e):
        s += f" ± {e:.1e}" if abs(e) < 1e-2 else f" ± {e:.2g}"
    return s


# ---- report.md ----
def _windows(rep):
    """The "Windows:" paragraph: each part's protocol, for the parts the study has."""
    fc, cf, ov = (rep.study[p] for p in PARTS)
    parts = (
        (
            f"flow curve transient strain {fc['transient']:g}"
            + "".join(f" ({v:g} at u/L_y = {k})" for k, v in fc.get("transient_at", {}).items())
            + f", window strain {fc['window']:g}",
            rep.expected["flow_curve"],
        ),
        (
            f"constant force: stopped = strain advanced < {cf['stop_strain']:g} over "
            f"{cf['stop_window']:g} τ, flowing = strain {cf['flow_strain']:g}, undecided at "
            f"t_max = {cf['t_max']:g} τ",
            rep.expected["constant_force"],
        ),
        (
            f"overshoot: u/L_y = {ov['rate']:g} to strain {ov['strain']:g}, Σ_m = max of the "
            f"ensemble curve (running mean over strain {ov['strain'] / 20:g}) before strain "
            f"{ov['strain'] / 2:g}, Σ_p = its mean beyond",
            rep.expected["overshoot"],
        ),
    )
    return "Windows: " + "; ".join(p for p, there in parts if there) + "."


def _reference(fits):
    """The size the table against the paper reads: N0 1024 if fitted, else the largest."""
    return 1024 if 1024 in fits else (max(fits) if fits else None)


def _used(rep, part, rows, n, what):
    """The table against the paper's "used" cell of `part` at N0 n (its realizations, then
    `what`) and the CPU seconds of its `rows` at that N0."""
    used = f"N0 {n}, {rep.realizations(part, n)} real., {what}"
    return used, sum(r["cpu_seconds"] for r in rows if r["N0"] == n)


def _flow_lines(rep):
    n, fc = _reference(rep.flow_fits), rep.study["flow_curve"]
    if n is None:
        return []
    f = rep.flow_fits[n]
    used, t = _used(
        rep,
        "flow_curve",
        rep.flow_rows,
        n,
        f"rates {min(fc['rates']):g}–{max(fc['rates']):g}, γ {fc['transient']:g}+{fc['window']:g}",
    )
    return [
        f"| Σ_yv | {PAPER['sigma_yv']:g} (N0 1024) | {fmt(f['sigma_yv'], f['sigma_yv_se'])} | "
        f"{used} | {t:.0f} s |",
        f"| α | {PAPER['alpha']:g} | {fmt(f['alpha'], f['alpha_se'])} | same | same |",
    ]


def _force_lines(rep):
    n, cf = _reference(rep.force_fits), rep.study["constant_force"]
    if n is None:
        if not rep.force_rows:
            return []
        n0 = max(r["N0"] for r in rep.force_rows)
        lo, hi = rep.brackets.get(n0, (math.nan, math.nan))
        return [
            f"| Σ_yf | {PAPER['sigma_yf']:g} (N0 1024) | fit failed; all stopped ≤ {fmt(lo)}, "
            f"all flowing ≥ {fmt(hi)} | N0 {n0} | — |"
        ]
    f = rep.force_fits[n]
    lo, hi = rep.brackets.get(n, (math.nan, math.nan))
    stresses = len(cf["stresses"].get(str(n), []))
    used, t = _used(
        rep, "constant_force", rep.force_rows, n, f"{stresses} stresses, t_max {cf['t_max']:g}"
    )
    return [
        f"| Σ_yf | {PAPER['sigma_yf']:g} (N0 1024) | {fmt(f['sigma_yf'], f['sigma_yf_se'])} "
        f"({f['sigma_yf_from']}; fit {fmt(f['fit_sigma_yf'], f['fit_sigma_yf_se'])}, half "
        f"flowing {fmt(f['sigma_half'], f['sigma_half_se'])}; all stopped ≤ {fmt(lo)}, all "
        f"flowing ≥ {fmt(hi)}) | {used} | {t:.0f} s |",
        f"| β | {PAPER['beta']:g} | {fmt(f['beta'], f['beta_se'])} | same | same |",
    ]


def _size_lines(rep):
    if not rep.size_rows:  # no size rows for a study without flow curve or constant force
        return []
    used = f"N0 {', '.join(str(r['N0']) for r in rep.size_rows)}"
    cpu = rep.cpu("flow_curve") + rep.cpu("constant_force")
    ff, fv = rep.size_fits["sigma_yf"], rep.size_fits["sigma_yv"]
    lines = []
    if ff[0] is not None:
        lines += [
            f"| Σ_y∞ (from Σ_yf) | {PAPER['sigma_yinf']:g} | {fmt(ff[0][0], ff[1][0])} | "
            f"{used} | {cpu:.0f} s |",
            f"| η_f | {PAPER['eta_f']:g} | {fmt(ff[0][2], ff[1][2])} | same | same |",
        ]
    else:
        lines.append(
            f"| Σ_y∞, η_f | {PAPER['sigma_yinf']:g}, {PAPER['eta_f']:g} | — (needs Σ_yf at ≥ 4 "
            f"sizes) | {used} | — |"
        )
    if fv[0] is not None:
        lines.append(
            f"| η_v | {PAPER['eta_v']:g} (N0 > 300) | {fmt(fv[0][2], fv[1][2])} "
            f"(Σ_y∞ {fmt(fv[0][0], fv[1][0])}) | {used} | {cpu:.0f} s |"
        )
    else:
        lines.append(
            f"| η_v | {PAPER['eta_v']:g} (N0 > 300) | — (needs Σ_yv at ≥ 4 sizes) | {used} | — |"
        )
    both = rep.asymptotes
    if both is not None:
        d, de = both["difference"]
        lines.append(
            f"| Σ_yf − Σ_yv → 0 | yes (one Σ_y∞) | separate asymptotes differ by {fmt(d, de)} "
            f"({d / de:.1f} SE); AIC prefers {both['prefers']} (shared Σ_y∞ "
            f"{fmt(both['shared']['p'][0], both['shared']['se'][0])}, ΔAIC "
            f"{both['apart']['aic'] - both['shared']['aic']:+.1f}) | {used} | {cpu:.0f} s |"
        )
    rates = rep.study["flow_curve"]["rates"]

    def below(u):  # u_c below the slowest rate run lies on the flow curve's extrapolation
        return " (extrapolated below the slowest rate)" if rates and u < min(rates) else ""

    slope = rep.uc_slope or (None, None)
    each = ", ".join(f"N0 {a}: {fmt(b, e)}" + below(b) for a, b, e in rep.ucs) or "—"
    lines.append(
        f"| u_c/L_y slope against N0 (weighted by the errors of ln u_c) | {PAPER['uc_slope']:g} "
        f"| {fmt(*slope)} | {each} | {cpu:.0f} s |"
    )
    return lines


def _overshoot_lines(rep):
    lines, ov = [], rep.study["overshoot"]
    for phi, key in ((0.85, "delta_085"), (1.10, "delta_110")):
        for r in rep.over_rows:
            if abs(r["phi"] - phi) < 1e-9:
                paper = (
                    f"{PAPER[key]:g}" if r["constraint"] == "constrained" else "none (no overshoot)"
                )
                lines.append(
                    f"| Δ, φ {phi:g}, {r['constraint']} | {paper} | "
                    f"{fmt(r['delta'], r['delta_se'])} (less its noise {fmt(r['delta_noise'])}: "
                    f"{fmt(r['delta_corrected'])}) | N0 {r['N0']}, {r['realizations']} real., "
                    f"γ ≤ {ov['strain']:g} | {r['cpu_seconds']:.0f} s |"
                )
    return lines


def _flow_section(rep):
    if not rep.flow_rows:
        return []
    lines = [
        "",
        "## Flow curve",
        "",
        "| N0 | u/L_y | realizations | Σ (± SE) | top wall | bottom wall | steady (momentum "
        "balance) | CPU s |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rep.flow_rows:
        lines.append(
            f"| {r['N0']} | {r['rate']:g} | {r['realizations']} | {fmt(r['sigma'], r['sigma_se'])}"
            f" | {fmt(r['top_wall'])} | {fmt(r['bottom_wall'])} | {r['steady']}/"
            f"{r['realizations']} | {r['cpu_seconds']:.0f} |"
        )
    for n0, f in rep.flow_fits.items():
        left_out = ", ".join(f"{q:g}" for q in f["excluded"])
        lines.append(
            f"\nN0 {n0}: Σ_yv = {fmt(f['sigma_yv'], f['sigma_yv_se'])}, A_v = "
            f"{fmt(f['A_v'], f['A_v_se'])}, α = {fmt(f['alpha'], f['alpha_se'])}"
            + (f" (not steady, left out of the fit: u/L_y = {left_out})" if f["excluded"] else "")
        )
    return lines


def _force_section(rep):
    if not rep.force_rows:
        return []
    lines = [
        "",
        "## Constant force",
        "",
        "Stopped at: the mean time of the stopped runs' verdict (their strain had advanced less "
        "than stop_strain over the last stop_window). Undecided rate: the mean strain rate of the "
        "undecided runs over the second half of their run (the least-squares slope of their "
        "recorded strain over it; a run may flow at a steady rate for a long time and then "
        "stop).",
        "",
        "| N0 | Σ | runs | stopped | flowing | undecided | γ_s (± SE) | stopped at (τ, ± SE) | "
        "flowing rate (± SE) | undecided rate (± SE) | CPU s |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rep.force_rows:
        lines.append(
            f"| {r['N0']} | {r['stress']:g} | {r['realizations']} | {r['stopped']} | "
            f"{r['flowing']} | {r['undecided']} | {fmt(r['gamma_s'], r['gamma_s_se'])} | "
            f"{fmt(r['stop_time'], r['stop_time_se'])} | {fmt(r['flow_rate'], r['flow_rate_se'])}"
            f" | {fmt(r['undecided_rate'], r['undecided_rate_se'])} | {r['cpu_seconds']:.0f} |"
        )
    for n0, f in rep.force_fits.items():
        lines.append(
            f"\nN0 {n0}: Σ_yf = {fmt(f['sigma_yf'], f['sigma_yf_se'])} ({f['sigma_yf_from']}); "
            f"fit Σ_yf = {fmt(f['fit_sigma_yf'], f['fit_sigma_yf_se'])}, β = "
            f"{fmt(f['beta'], f['beta_se'])}; half flowing at "
            f"{fmt(f['sigma_half'], f['sigma_half_se'])}"
        )
    return lines


def _overshoot_section(rep):
    if not rep.over_rows:
        return []
    lines = [
        "",
        "## Overshoot",
        "",
        "Δ's noise: the same smoothed maximum taken over the plateau, where there is no "
        "overshoot (estimators.overshoot_noise: it measures the estimator's upward bias from "
        "noise, checked on synthetic curves); Δ − noise is the bias-corrected overshoot.",
        "",
        "| N0 | φ | constraint | realizations | Σ_m | Σ_p | Δ | Δ's noise | Δ − noise | CPU s |",
        "|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rep.over_rows:
        lines.append(
            f"| {r['N0']} | {r['phi']:g} | {r['constraint']} | {r['realizations']} | "
            f"{fmt(r['sigma_m'], r['sigma_m_se'])} | {fmt(r['sigma_p'], r['sigma_p_se'])} | "
            f"{fmt(r['delta'], r['delta_se'])} | {fmt(r['delta_noise'])} | "
            f"{fmt(r['delta_corrected'], r['delta_se'])} | {r['cpu_seconds']:.0f} |"
        )
    return lines


def markdown(rep, header, title, records_name, figures):
    """report.md's text: provenance, the windows, the table against the paper, then each part's
    table and fits. header: the records' header; figures: the PNG names to list."""
    recorded = [x for part in PARTS for x in rep.runs[part]]
    commits = sorted({x["commit"] for x in recorded})
    versions = sorted({x["results_version"] for x in recorded})
    prep = sum({x["packing_key"]: x.get("packing_seconds") or 0.0 for x in recorded}.values())
    cpu = {k: rep.cpu(k) for k in PARTS}
    done = {k: f"{len(rep.runs[k])}/{rep.expected[k]}" for k in PARTS}
    lines = [
        f"# Study report: {title}",
        "",
        f"Study file SHA-256 {header['study_sha256']}; runs made by granshear commit"
        f"{'s' if len(commits) > 1 else ''} {', '.join(commits) or '—'} (results version"
        f"{'s' if len(versions) > 1 else ''} {', '.join(map(str, versions)) or '—'}); "
        f"records: {records_name}.",
        "",
        f"Runs finished: flow curve {done['flow_curve']}, constant force "
        f"{done['constant_force']}, overshoot {done['overshoot']}. CPU time (run loops): flow "
        f"curve {cpu['flow_curve']:.0f} s, constant force {cpu['constant_force']:.0f} s, "
        f"overshoot {cpu['overshoot']:.0f} s; packings {prep:.0f} s.",
        "",
        _windows(rep),
        "",
        "| quantity | paper | granshear (± error) | N0, realizations, strains used | CPU time |",
        "|---|---:|---:|---|---:|",
    ]
    lines += _flow_lines(rep) + _force_lines(rep) + _size_lines(rep) + _overshoot_lines(rep)
    lines += _flow_section(rep) + _force_section(rep) + _overshoot_section(rep)
    lines += ["", "Figures: " + ", ".join(sorted(figures))]
    return "\n".join(lines) + "\n"


# ---- two reports compared row by row (compare_tables.py) ----
COMPARED = (
    ("flow_curve.csv", ("N0", "rate"), (("sigma", "sigma_se"),)),
    ("constant_force.csv", ("N0", "stress"), (("gamma_s", "gamma_s_se"),)),
    ("size.csv", ("N0",), (("sigma_yv", "sigma_yv_se"), ("sigma_yf", "sigma_yf_se"))),
    ("overshoot.csv", ("N0", "phi", "constraint"), (("delta", "delta_se"),)),
)


def read_table(directory, name, key):
    """{key values: row} of a report's CSV table, or None when the report has none."""
    path = os.path.join(directory, name)
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        return {tuple(r[k] for k in key): r for r in csv.DictReader(f)}


def number(v):
    """A CSV cell as a float; nan for an empty or unreadable one."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def compare(a, b):
    """z = (b − a) / √(se_a² + se_b²) for every row and value both reports hold with finite
    errors: [(table, "N0 32, rate 0.01", value name, a, b, z)]."""
    out = []
    for name, key, values in COMPARED:
        ta, tb = read_table(a, name, key), read_table(b, name, key)
        if ta is None or tb is None:
            continue
        for k in sorted(set(ta) & set(tb)):
            for v, e in values:
                x, y = number(ta[k][v]), number(tb[k][v])
                se = math.hypot(number(ta[k][e]), number(tb[k][e]))
                if math.isfinite(x) and math.isfinite(y) and se > 0:
                    where = ", ".join(f"{n} {w}" for n, w in zip(key, k))
                    out.append((name, where, v, x, y, (y - x) / se))
    return out


def judged(zs):
    """(passed, the verdict line) of z-scores: FAIL when some |z| > 4 or fewer than half lie
    within |z| ≤ 1 (errors that do not cover the spread), else PASS."""
    one = sum(abs(z) <= 1 for z in zs) / len(zs)
    two = sum(abs(z) <= 2 for z in zs) / len(zs)
    worst = max(abs(z) for z in zs)
    ok = worst <= 4 and one >= 0.5
    return ok, (
        f"{'PASS' if ok else 'FAIL'}: {len(zs)} rows, {one:.0%} within 1 combined error (68% "
        f"expected), {two:.0%} within 2 (95%), largest |z| {worst:.1f}"
    )
