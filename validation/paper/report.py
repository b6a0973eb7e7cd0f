#!/usr/bin/python3
"""Reports a study (study.py) from its per-run records (records.py): tables (CSV), fits with
uncertainties (bootstrap over realizations: realization r is one packing shared by every rate
and stress, so resampling realizations keeps their correlation), plots in the style of the
paper's Figs. 1-6 (PNG) and report.md with the table against the paper, the commits the runs
were made with and the study file's SHA-256.

SOURCE is a study's output directory (its finished runs are first merged into
REPORT_DIR/records.jsonl, which keeps the runs of earlier slices) or a records file (the report
is then made from the records alone, REPORT_DIR defaulting to the file's directory).
usage: report.py SOURCE [REPORT_DIR (STUDY_OUT/report)]"""
import argparse
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import records  # noqa: E402
from figures import RATE, STRESS, empty, log_axes, plt, resolved  # noqa: E402
from figures import save as save_in  # noqa: E402
from analysis import (  # noqa: E402
    bootstrap,
    compare_asymptotes,
    fit_flow,
    fit_size,
    flow_model,
    force_yield,
    late_rate,
    rate_jump,
    mean_se,
    overshoot,
    overshoot_noise,
    overshoot_se,
    size_model,
    steady_groups,
)
from study import tasks  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
ap.add_argument(
    "source",
    metavar="SOURCE",
    help="a study's output directory (study.py -o) or its records file (records.jsonl)",
)
ap.add_argument(
    "rep",
    metavar="REPORT_DIR",
    nargs="?",
    help="where to write the report (default: STUDY_OUT/report, or the records' directory)",
)
args = ap.parse_args()
from_runs = os.path.isdir(args.source)
if from_runs and not os.path.isfile(os.path.join(args.source, "study.json")):
    sys.exit(f"report.py: {args.source}: no study.json (not a study.py output directory)")
if not from_runs and not os.path.isfile(args.source):
    sys.exit(f"report.py: {args.source}: no such directory or records file")
rep = args.rep or (
    os.path.join(args.source, "report")
    if from_runs
    else os.path.dirname(os.path.abspath(args.source))
)
os.makedirs(rep, exist_ok=True)
records_path = os.path.join(rep, "records.jsonl") if from_runs else args.source
try:
    if from_runs:
        kept, added, dropped = records.collect(args.source, records_path)
        print(
            f"report.py: {records_path}: {added} runs from {args.source}, {kept} kept from "
            f"earlier slices, {dropped} dropped",
            file=sys.stderr,
        )
    header, recorded = records.read_records(records_path)
except records.RecordError as e:
    sys.exit(f"report.py: {e}")
study = header["study"]
out = os.path.dirname(os.path.abspath(records_path))
rng = np.random.default_rng(12345)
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


# ---- every recorded run, by part ----
runs = {"flow_curve": [], "constant_force": [], "overshoot": []}
expected = {k: 0 for k in runs}
for kind, n0, phi, r, param, rel, _ in tasks(study):
    expected[kind] += 1
    if rel in recorded:  # the record itself: N0, phi, r, param, numbers, curve, cpu_seconds
        runs[kind].append(recorded[rel])
prep = {x["packing_key"]: x.get("packing_seconds") or 0.0 for x in recorded.values()}
prep_seconds = sum(prep.values())
commits = sorted({x["commit"] for x in recorded.values()})
versions = sorted({x["results_version"] for x in recorded.values()})


def fmt(x, e=None, digits=2):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "—"
    s = f"{x:.{digits}e}" if abs(x) < 1e-2 or abs(x) >= 1e3 else f"{x:.{digits + 1}g}"
    if e is not None and not math.isnan(e):
        s += f" ± {e:.1e}" if abs(e) < 1e-2 else f" ± {e:.2g}"
    return s


# ---- flow curve ----
fc = study["flow_curve"]
flow_groups, force_groups, verdict_groups, ceilings = {}, {}, {}, {}  # per N0, for u_c
flow_rows, flow_fits = [], {}
for n0 in fc["N0"]:
    mine = [x for x in runs["flow_curve"] if x["N0"] == n0]
    groups, unsteady = steady_groups(
        [(x["r"], x["param"], x["numbers"]["sigma"], x["numbers"]["steady"]) for x in mine]
    )
    for rate in fc["rates"]:
        at = [x for x in mine if x["param"] == rate]
        m, e = mean_se([x["numbers"]["sigma"] for x in at])
        steady = sum(x["numbers"]["steady"] for x in at)
        top = mean_se([x["numbers"]["top_wall"] for x in at])[0]
        bot = mean_se([x["numbers"]["bottom_wall"] for x in at])[0]
        flow_rows.append(
            dict(
                N0=n0,
                rate=rate,
                realizations=len(at),
                sigma=m,
                sigma_se=e,
                top_wall=top,
                bottom_wall=bot,
                steady=steady,
                cpu_seconds=sum(x["cpu_seconds"] for x in at),
            )
        )
    flow_groups[n0] = groups
    est, err = bootstrap(fit_flow, groups, rng)
    if est is not None:
        flow_fits[n0] = dict(
            sigma_yv=est[0],
            sigma_yv_se=err[0],
            A_v=est[1],
            A_v_se=err[1],
            alpha=est[2],
            alpha_se=err[2],
            excluded=unsteady,
        )

# ---- constant force ----
cf = study["constant_force"]
force_rows, force_fits, brackets = [], {}, {}


def flowing_rate(x):
    """Mean shear rate of a flowing run over its second half (strain per tau; records.py)."""
    v = x["numbers"].get("flowing_rate")
    return math.nan if v is None else v


for n0 in cf["N0"]:
    mine = [x for x in runs["constant_force"] if x["N0"] == n0]
    groups = {}
    stopped_all, flowing_all = [], []
    for stress in cf["stresses"].get(str(n0), []):
        at = [x for x in mine if x["param"] == stress]
        verdict = [x["numbers"]["verdict"] for x in at]
        stopped = [x for x in at if x["numbers"]["verdict"] == "stopped"]
        flowing = [x for x in at if x["numbers"]["verdict"] == "flowing"]
        for x in stopped:
            groups.setdefault(x["r"], {})[stress] = x["numbers"]["strain"]
        g, ge = mean_se([x["numbers"]["strain"] for x in stopped])
        rate, rate_se = mean_se([flowing_rate(x) for x in flowing])
        # When the stopped runs came to rest, and how fast the undecided ones still moved.
        t_stop, t_stop_se = mean_se([x["curve"]["time"][-1] for x in stopped])
        late, late_se = mean_se(
            [
                late_rate(x["curve"]["time"], x["curve"]["strain"])
                for x in at
                if x["numbers"]["verdict"] == "undecided"
            ]
        )
        force_rows.append(
            dict(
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
        )
        if at and len(stopped) == len(at):
            stopped_all.append(stress)
        if at and len(flowing) == len(at):
            flowing_all.append(stress)
    brackets[n0] = (
        max(stopped_all) if stopped_all else math.nan,
        min(flowing_all) if flowing_all else math.nan,
    )
    verdicts = {}
    for x in mine:
        verdicts.setdefault(x["r"], {})[x["param"]] = x["numbers"]["verdict"]
    force_groups[n0], verdict_groups[n0] = groups, verdicts
    ceilings[n0] = min(flowing_all) if flowing_all else 1.0
    f = force_yield(groups, verdicts, ceilings[n0], rng)
    if f is not None:
        force_fits[n0] = f


# ---- size dependence and the rate jump ----
sizes = sorted(set(flow_fits) & set(force_fits))
size_rows = []
for n0 in sorted(set(flow_fits) | set(force_fits)):
    v, f = flow_fits.get(n0), force_fits.get(n0)
    uc = uc_se = math.nan
    if v and f and f["sigma_yf"] > v["sigma_yv"]:
        uc = ((f["sigma_yf"] - v["sigma_yv"]) / v["A_v"]) ** (1 / v["alpha"])
        # Its error: both protocols' realizations resampled together (one packing each).
        keys = set(flow_groups[n0]) | set(verdict_groups[n0])
        joint = {
            r: (
                flow_groups[n0].get(r, {}),
                force_groups[n0].get(r, {}),
                verdict_groups[n0].get(r, {}),
            )
            for r in keys
        }
        how = "fit" if f["sigma_yf_from"] == "fit" else "half"
        _, e = bootstrap(lambda j: rate_jump(j, how, ceilings[n0]), joint, rng)
        uc_se = float(e[0]) if e is not None else math.nan
        if how == "half":
            # The bootstrap keeps the stress grid: the half-flowing stress's grid error (in
            # sigma_half_se beside its bootstrap one) enters through du_c/dΣ_yf.
            grid = math.sqrt(max(f["sigma_half_se"] ** 2 - f["sigma_half_boot_se"] ** 2, 0.0))
            uc_se = math.hypot(uc_se, uc / (v["alpha"] * (f["sigma_yf"] - v["sigma_yv"])) * grid)
    size_rows.append(
        dict(
            N0=n0,
            sigma_yv=v["sigma_yv"] if v else math.nan,
            sigma_yv_se=v["sigma_yv_se"] if v else math.nan,
            sigma_yf=f["sigma_yf"] if f else math.nan,
            sigma_yf_se=f["sigma_yf_se"] if f else math.nan,
            u_c=uc,
            u_c_se=uc_se,
            # The half-flowing stress alone: one estimator at every size, for size fits that do
            # not mix it with the γ_s fit (combine_sizes.py fits both).
            sigma_half=f["sigma_half"] if f else math.nan,
            sigma_half_se=f["sigma_half_se"] if f else math.nan,
        )
    )


def size_data(key):
    """(N0s, values, errors) of the sizes where `key` was measured, errors at least 1e-9."""
    rows = [r for r in size_rows if not math.isnan(r[key])]
    return (
        tuple(
            np.array(v) for v in zip(*[(r["N0"], r[key], max(r[key + "_se"], 1e-9)) for r in rows])
        )
        or (np.array([]),) * 3
    )


fv = fit_size(*size_data("sigma_yv"))
ff = fit_size(*size_data("sigma_yf"))
ucs = [(r["N0"], r["u_c"]) for r in size_rows if r["u_c"] > 0]
uc_errors = {r["N0"]: r["u_c_se"] for r in size_rows if r["u_c"] > 0}
uc_slope = (
    float(np.polyfit(np.log([a for a, _ in ucs]), np.log([b for _, b in ucs]), 1)[0])
    if len(ucs) >= 2
    else math.nan
)

# ---- overshoot ----
ov = study["overshoot"]
grid = np.linspace(0.0, ov["strain"], records.GRID_POINTS)
over_rows, curves = [], {}
for n0 in ov["N0"]:
    for phi in ov["phi"]:
        for tag in ("free", "constrained"):
            at = [
                x
                for x in runs["overshoot"]
                if x["N0"] == n0 and x["phi"] == phi and x["param"] == tag
            ]
            if not at:
                continue
            cs = np.array([x["curve"]["sigma"] for x in at])  # on the grid (records.py)

            sm, sp, d = overshoot(cs, grid, ov["strain"])
            e = overshoot_se(cs, grid, ov["strain"], rng)
            noise = overshoot_noise(cs, grid, ov["strain"])
            curves[(n0, phi, tag)] = (
                cs.mean(axis=0),
                cs.std(axis=0, ddof=1) / math.sqrt(len(cs)) if len(cs) > 1 else None,
            )
            over_rows.append(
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


def write_csv(name, rows):
    if rows:
        with open(os.path.join(rep, name), "w") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


write_csv("flow_curve.csv", flow_rows)
write_csv("constant_force.csv", force_rows)
write_csv("size.csv", size_rows)
write_csv("overshoot.csv", over_rows)
fit_rows = [
    dict(
        fit="flow_curve",
        N0=n0,
        **{k: v for k, v in f.items() if k != "excluded"},
        excluded=" ".join(f"{q:g}" for q in f["excluded"]),
    )
    for n0, f in flow_fits.items()
]
fit_rows += [dict(fit="constant_force", N0=n0, **f) for n0, f in force_fits.items()]
for name, fit in (("size_sigma_yf", ff), ("size_sigma_yv", fv)):
    if fit[0] is not None:
        fit_rows.append(
            dict(
                fit=name,
                sigma_yinf=fit[0][0],
                sigma_yinf_se=fit[1][0],
                B=fit[0][1],
                B_se=fit[1][1],
                eta=fit[0][2],
                eta_se=fit[1][2],
            )
        )
if fit_rows:  # one table of every fit's parameters, columns the union of theirs
    cols = list(dict.fromkeys(k for r in fit_rows for k in r))
    with open(os.path.join(rep, "fits.csv"), "w") as fcsv:
        w = csv.DictWriter(fcsv, fieldnames=cols)
        w.writeheader()
        w.writerows(fit_rows)

# ---- plots in the style of the paper's figures ----
cpu = {k: sum(x["cpu_seconds"] for x in v) for k, v in runs.items()}
colors = plt.cm.viridis(np.linspace(0, 0.9, max(1, len(fc["N0"]))))


def save(fig, name):
    save_in(fig, rep, name)


def flow_points(ax, n0, color, label):
    """The flow curve of one size: ensemble Σ ± SE against u/L_y; rates left out of the fit
    (not steady) as open markers."""
    left_out = flow_fits[n0]["excluded"] if n0 in flow_fits else []
    for kept in (True, False):
        rows = [
            r
            for r in flow_rows
            if r["N0"] == n0 and r["realizations"] and (r["rate"] not in left_out) == kept
        ]
        if rows:
            ax.errorbar(
                [r["rate"] for r in rows],
                [r["sigma"] for r in rows],
                [r["sigma_se"] for r in rows],
                fmt="o",
                color=color,
                mfc=None if kept else "none",
                label=label if kept else f"{label}, left out of the fit",
            )


if flow_rows:
    fig, ax = plt.subplots(figsize=(5, 4))
    for c, n0 in zip(colors, fc["N0"]):
        flow_points(ax, n0, c, f"N0 = {n0}")
        if n0 in flow_fits and resolved(flow_fits[n0]["sigma_yv"], flow_fits[n0]["sigma_yv_se"]):
            f = flow_fits[n0]
            x = np.logspace(math.log10(min(fc["rates"])) - 0.5, math.log10(max(fc["rates"])), 50)
            ax.plot(x, flow_model(x, f["sigma_yv"], f["A_v"], f["alpha"]), "-", color=c)
    log_axes(ax, RATE, STRESS, "Fig. 1: flow curve at constant velocity", legend=7)
    save(fig, "fig1_flow_curve.png")
if runs["constant_force"]:
    n0 = max(x["N0"] for x in runs["constant_force"])
    fig, ax = plt.subplots(figsize=(5, 4))
    stresses = cf["stresses"].get(str(n0), [])
    cmap = plt.cm.plasma(np.linspace(0, 0.9, max(1, len(stresses))))
    for c, stress in zip(cmap, stresses):
        for k, x in enumerate(
            x for x in runs["constant_force"] if x["N0"] == n0 and x["param"] == stress
        ):
            s = x["curve"]
            ax.plot(
                s["time"],
                np.maximum(s["strain"], 1e-6),
                color=c,
                lw=0.8,
                label=f"Σ = {stress:g}" if k == 0 else None,
            )
    log_axes(ax, "t (τ)", "γ (strain, L_y)", f"Fig. 2: strain under constant force, N0 = {n0}", 7)
    save(fig, "fig2_strain_under_force.png")
    fig, ax = plt.subplots(figsize=(5, 4))
    for c, n0 in zip(colors, cf["N0"]):
        rows = [r for r in force_rows if r["N0"] == n0 and r["stopped"]]
        if n0 in force_fits and rows and force_fits[n0]["sigma_yf_from"] == "fit":
            f = force_fits[n0]
            ax.errorbar(
                [r["gamma_s"] for r in rows],
                [f["fit_sigma_yf"] - r["stress"] for r in rows],
                xerr=[r["gamma_s_se"] for r in rows],
                fmt="o",
                color=c,
                label=f"N0 = {n0}",
            )
            g = np.logspace(
                math.log10(min(r["gamma_s"] for r in rows)),
                math.log10(max(r["gamma_s"] for r in rows)),
                30,
            )
            ax.plot(g, f["A_f"] * g ** (-f["beta"]), "-", color=c)
    if ax.get_legend_handles_labels()[0]:
        log_axes(ax, "γ_s (strain, L_y)", "Σ_yf − Σ (ε/σ²)", "Fig. 3: stop strain", legend=8)
    else:
        empty(ax, "Fig. 3: no size has a resolved γ_s fit\n(Σ_yf from the half-flowing stress)")
    save(fig, "fig3_stop_strain.png")
if size_rows:
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
    for key, label, fit, m, c in (
        ("sigma_yv", "Σ_yv", fv, "o", "C0"),
        ("sigma_yf", "Σ_yf", ff, "s", "C1"),
    ):
        rows = [r for r in size_rows if not math.isnan(r[key])]
        a1.errorbar(
            [r["N0"] for r in rows],
            [r[key] for r in rows],
            [r[key + "_se"] for r in rows],
            fmt=m,
            color=c,
            label=label,
        )
        if fit[0] is not None and resolved(fit[0][0], fit[1][0]):
            n = np.logspace(
                math.log10(min(r["N0"] for r in rows)), math.log10(max(r["N0"] for r in rows)), 30
            )
            a1.plot(n, size_model(n, *fit[0]), "-", color=c, label=f"{label} fit")
    ns = sorted(r["N0"] for r in size_rows)
    log_axes(a1, "N0 (bulk disks)", "yield stress (ε/σ²)", "Fig. 4: size dependence", 8, False, ns)
    if ucs:
        a2.errorbar(
            [a for a, _ in ucs],
            [b for _, b in ucs],
            [uc_errors[a] if math.isfinite(uc_errors[a]) else 0 for a, _ in ucs],
            fmt="o-",
            label="Σ_yv(u_c) = Σ_yf (bootstrap error)",
        )
        log_axes(a2, "N0 (bulk disks)", "u_c / L_y (1/τ)", "rate jump", 7, True, ns)
    else:
        empty(a2, "rate jump: no size with Σ_yf > Σ_yv")
    save(fig, "fig4_size_dependence.png")
if flow_rows and force_rows:
    fig, ax = plt.subplots(figsize=(5, 4))
    for c, n0 in zip(colors, fc["N0"]):
        flow_points(ax, n0, c, f"velocity, N0 = {n0}")
        rows = [r for r in force_rows if r["N0"] == n0 and r["flowing"] and r["flow_rate"] > 0]
        if rows:
            ax.errorbar(
                [r["flow_rate"] for r in rows],
                [r["stress"] for r in rows],
                xerr=[r["flow_rate_se"] if math.isfinite(r["flow_rate_se"]) else 0 for r in rows],
                fmt="^",
                color=c,
                mfc="none",
                label=f"force (flowing), N0 = {n0}",
            )
    log_axes(ax, RATE, STRESS, "Fig. 5: both protocols on the flow curve", legend=6)
    save(fig, "fig5_protocols.png")
if curves:
    fig, axes = plt.subplots(1, len(ov["phi"]), figsize=(4.5 * len(ov["phi"]), 4), squeeze=False)
    for ax, phi in zip(axes[0], ov["phi"]):
        for (n0, p, tag), (m, e) in curves.items():
            if p == phi:
                ax.plot(grid, m, label=f"{tag}, N0 = {n0}")
                if e is not None:
                    ax.fill_between(grid, m - e, m + e, alpha=0.3)
        ax.set(xlabel="γ (strain, L_y)", ylabel=STRESS, title=f"Fig. 6: overshoot, φ = {phi:g}")
        ax.legend(fontsize=8)
    save(fig, "fig6_overshoot.png")

# ---- report.md ----
ref_n = 1024 if 1024 in flow_fits else (max(flow_fits) if flow_fits else None)
ref_f = 1024 if 1024 in force_fits else (max(force_fits) if force_fits else None)


def nreal(part, n0):
    return len({x["r"] for x in runs[part] if x["N0"] == n0})


def below(u):
    """u_c below the slowest rate run lies on the flow curve's extrapolation."""
    return " (extrapolated below the slowest rate)" if fc["rates"] and u < min(fc["rates"]) else ""


title = os.path.basename(os.path.abspath(args.source if from_runs else out))
lines = [
    f"# Study report: {title}",
    "",
    f"Study file SHA-256 {header['study_sha256']}; runs made by granshear commit"
    f"{'s' if len(commits) > 1 else ''} {', '.join(commits) or '—'} (results version"
    f"{'s' if len(versions) > 1 else ''} {', '.join(map(str, versions)) or '—'}); "
    f"records: {os.path.basename(records_path)}.",
    "",
    f"Runs finished: flow curve {len(runs['flow_curve'])}/{expected['flow_curve']}, constant force "
    f"{len(runs['constant_force'])}/{expected['constant_force']}, overshoot "
    f"{len(runs['overshoot'])}/{expected['overshoot']}. CPU time (run loops): flow curve "
    f"{cpu['flow_curve']:.0f} s, constant force {cpu['constant_force']:.0f} s, overshoot "
    f"{cpu['overshoot']:.0f} s; packings {prep_seconds:.0f} s.",
    "",
    "Windows: "
    + "; ".join(
        part
        for part, there in (
            (
                f"flow curve transient strain {fc['transient']:g}"
                + "".join(f" ({v:g} at u/L_y = {k})" for k, v in fc.get("transient_at", {}).items())
                + f", window strain {fc['window']:g}",
                expected["flow_curve"],
            ),
            (
                f"constant force: stopped = strain advanced < {cf['stop_strain']:g} over "
                f"{cf['stop_window']:g} τ, flowing = strain {cf['flow_strain']:g}, undecided at "
                f"t_max = {cf['t_max']:g} τ",
                expected["constant_force"],
            ),
            (
                f"overshoot: u/L_y = {ov['rate']:g} to strain {ov['strain']:g}, Σ_m = max of the "
                f"ensemble curve (running mean over strain {ov['strain'] / 20:g}) before strain "
                f"{ov['strain'] / 2:g}, Σ_p = its mean beyond",
                expected["overshoot"],
            ),
        )
        if there
    )
    + ".",
    "",
    "| quantity | paper | granshear (± error) | N0, realizations, strains used | CPU time |",
    "|---|---:|---:|---|---:|",
]
if ref_n is not None:
    f = flow_fits[ref_n]
    used = (
        f"N0 {ref_n}, {nreal('flow_curve', ref_n)} real., "
        f"rates {min(fc['rates']):g}–{max(fc['rates']):g}, γ {fc['transient']:g}+{fc['window']:g}"
    )
    t = sum(r["cpu_seconds"] for r in flow_rows if r["N0"] == ref_n)
    lines += [
        f"| Σ_yv | {PAPER['sigma_yv']:g} (N0 1024) | {fmt(f['sigma_yv'], f['sigma_yv_se'])} | {used} | {t:.0f} s |",
        f"| α | {PAPER['alpha']:g} | {fmt(f['alpha'], f['alpha_se'])} | same | same |",
    ]
if ref_f is not None:
    f = force_fits[ref_f]
    lo, hi = brackets.get(ref_f, (math.nan, math.nan))
    n_stresses = len(cf["stresses"].get(str(ref_f), []))
    used = (
        f"N0 {ref_f}, {nreal('constant_force', ref_f)} real., {n_stresses} stresses, "
        f"t_max {cf['t_max']:g}"
    )
    t = sum(r["cpu_seconds"] for r in force_rows if r["N0"] == ref_f)
    lines += [
        f"| Σ_yf | {PAPER['sigma_yf']:g} (N0 1024) | {fmt(f['sigma_yf'], f['sigma_yf_se'])} ({f['sigma_yf_from']}; fit "
        f"{fmt(f['fit_sigma_yf'], f['fit_sigma_yf_se'])}, half flowing {fmt(f['sigma_half'], f['sigma_half_se'])}; "
        f"all stopped ≤ {fmt(lo)}, all flowing ≥ {fmt(hi)}) | {used} | {t:.0f} s |",
        f"| β | {PAPER['beta']:g} | {fmt(f['beta'], f['beta_se'])} | same | same |",
    ]
elif force_rows:
    n0 = max(r["N0"] for r in force_rows)
    lo, hi = brackets.get(n0, (math.nan, math.nan))
    lines.append(
        f"| Σ_yf | {PAPER['sigma_yf']:g} (N0 1024) | fit failed; all stopped ≤ {fmt(lo)}, "
        f"all flowing ≥ {fmt(hi)} | N0 {n0} | — |"
    )
size_used = f"N0 {', '.join(str(r['N0']) for r in size_rows)}"
size_cpu = cpu["flow_curve"] + cpu["constant_force"]
if size_rows:  # no size rows for a study without flow curve or constant force
    if ff[0] is not None:
        lines += [
            f"| Σ_y∞ (from Σ_yf) | {PAPER['sigma_yinf']:g} | {fmt(ff[0][0], ff[1][0])} | "
            f"{size_used} | {size_cpu:.0f} s |",
            f"| η_f | {PAPER['eta_f']:g} | {fmt(ff[0][2], ff[1][2])} | same | same |",
        ]
    else:
        lines.append(
            f"| Σ_y∞, η_f | {PAPER['sigma_yinf']:g}, {PAPER['eta_f']:g} | — (needs Σ_yf at ≥ 4 "
            f"sizes) | {size_used} | — |"
        )
    if fv[0] is not None:
        lines.append(
            f"| η_v | {PAPER['eta_v']:g} (N0 > 300) | {fmt(fv[0][2], fv[1][2])} "
            f"(Σ_y∞ {fmt(fv[0][0], fv[1][0])}) | {size_used} | {size_cpu:.0f} s |"
        )
    else:
        lines.append(
            f"| η_v | {PAPER['eta_v']:g} (N0 > 300) | — (needs Σ_yv at ≥ 4 sizes) | {size_used} | — |"
        )

    both = compare_asymptotes(size_data("sigma_yf"), size_data("sigma_yv"))
    if both is not None:
        d, de = both["difference"]
        lines.append(
            f"| Σ_yf − Σ_yv → 0 | yes (one Σ_y∞) | separate asymptotes differ by {fmt(d, de)} "
            f"({d / de:.1f} SE); AIC prefers {both['prefers']} (shared Σ_y∞ "
            f"{fmt(both['shared']['p'][0], both['shared']['se'][0])}, ΔAIC "
            f"{both['apart']['aic'] - both['shared']['aic']:+.1f}) | {size_used} | {size_cpu:.0f} s |"
        )
    lines.append(
        f"| u_c/L_y slope against N0 | {PAPER['uc_slope']:g} | {fmt(uc_slope)} | "
        f"{', '.join(f'N0 {a}: {fmt(b, uc_errors[a])}' + below(b) for a, b in ucs) or '—'} | "
        f"{size_cpu:.0f} s |"
    )
for phi, key in ((0.85, "delta_085"), (1.10, "delta_110")):
    for r in over_rows:
        if abs(r["phi"] - phi) < 1e-9:
            paper = f"{PAPER[key]:g}" if r["constraint"] == "constrained" else "none (no overshoot)"
            lines.append(
                f"| Δ, φ {phi:g}, {r['constraint']} | {paper} | {fmt(r['delta'], r['delta_se'])} "
                f"(less its noise {fmt(r['delta_noise'])}: {fmt(r['delta_corrected'])}) | "
                f"N0 {r['N0']}, {r['realizations']} real., γ ≤ {ov['strain']:g} | {r['cpu_seconds']:.0f} s |"
            )
if flow_rows:
    lines += [
        "",
        "## Flow curve",
        "",
        "| N0 | u/L_y | realizations | Σ (± SE) | top wall | bottom wall | steady (momentum balance) | CPU s |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in flow_rows:
        lines.append(
            f"| {r['N0']} | {r['rate']:g} | {r['realizations']} | {fmt(r['sigma'], r['sigma_se'])} | "
            f"{fmt(r['top_wall'])} | {fmt(r['bottom_wall'])} | {r['steady']}/{r['realizations']} | "
            f"{r['cpu_seconds']:.0f} |"
        )
    for n0, f in flow_fits.items():
        lines.append(
            f"\nN0 {n0}: Σ_yv = {fmt(f['sigma_yv'], f['sigma_yv_se'])}, A_v = {fmt(f['A_v'], f['A_v_se'])}, "
            f"α = {fmt(f['alpha'], f['alpha_se'])}"
            + (
                f" (not steady, left out of the fit: u/L_y = {', '.join(f'{q:g}' for q in f['excluded'])})"
                if f["excluded"]
                else ""
            )
        )
if force_rows:
    lines += [
        "",
        "## Constant force",
        "",
        "Stopped at: the mean time of the stopped runs' verdict (their strain had advanced less "
        "than stop_strain over the last stop_window). Undecided rate: the mean strain rate of the "
        "undecided runs over the second half of their run (a run may flow at a steady rate for a "
        "long time and then stop).",
        "",
        "| N0 | Σ | runs | stopped | flowing | undecided | γ_s (± SE) | stopped at (τ, ± SE) | "
        "flowing rate (± SE) | undecided rate (± SE) | CPU s |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in force_rows:
        lines.append(
            f"| {r['N0']} | {r['stress']:g} | {r['realizations']} | {r['stopped']} | {r['flowing']} | "
            f"{r['undecided']} | {fmt(r['gamma_s'], r['gamma_s_se'])} | "
            f"{fmt(r['stop_time'], r['stop_time_se'])} | {fmt(r['flow_rate'], r['flow_rate_se'])} | "
            f"{fmt(r['undecided_rate'], r['undecided_rate_se'])} | {r['cpu_seconds']:.0f} |"
        )
    for n0, f in force_fits.items():
        lines.append(
            f"\nN0 {n0}: Σ_yf = {fmt(f['sigma_yf'], f['sigma_yf_se'])} ({f['sigma_yf_from']}); fit Σ_yf = "
            f"{fmt(f['fit_sigma_yf'], f['fit_sigma_yf_se'])}, β = {fmt(f['beta'], f['beta_se'])}; half flowing at "
            f"{fmt(f['sigma_half'], f['sigma_half_se'])}"
        )
if over_rows:
    lines += [
        "",
        "## Overshoot",
        "",
        "Δ's noise: the same smoothed maximum taken over the plateau, where there is no "
        "overshoot (analysis.overshoot_noise: it measures the estimator's upward bias from "
        "noise, checked on synthetic curves); Δ − noise is the bias-corrected overshoot.",
        "",
        "| N0 | φ | constraint | realizations | Σ_m | Σ_p | Δ | Δ's noise | Δ − noise | CPU s |",
        "|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in over_rows:
        lines.append(
            f"| {r['N0']} | {r['phi']:g} | {r['constraint']} | {r['realizations']} | "
            f"{fmt(r['sigma_m'], r['sigma_m_se'])} | {fmt(r['sigma_p'], r['sigma_p_se'])} | "
            f"{fmt(r['delta'], r['delta_se'])} | {fmt(r['delta_noise'])} | "
            f"{fmt(r['delta_corrected'], r['delta_se'])} | {r['cpu_seconds']:.0f} |"
        )
lines += ["", "Figures: " + ", ".join(sorted(f for f in os.listdir(rep) if f.endswith(".png")))]
open(os.path.join(rep, "report.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
