"""The paper study's figures: Figs. 1-6 of one study's report in the style of the paper, the
headline Fig. 4 over every size of several studies, the error-against-CPU-time panels and one
run directory drawn; and the helpers they share (log axes labelled at decades or at given
ticks, a message instead of an empty panel, which fits are worth drawing, saving). Axis labels
carry their units: stresses in ε/σ², rates u/L_y in 1/τ, time in τ, strain in L_y.

matplotlib is imported when a figure is first drawn (never at import), with the Agg backend."""

import csv
import json
import math
import os

import numpy as np

RATE, STRESS = "u / L_y (1/τ)", "Σ (ε/σ²)"
PAPER_SIGMA_YINF = 1.7e-4  # Xu & O'Hern's shared asymptote (ε/σ²)


def pyplot():
    """matplotlib.pyplot on the Agg backend (files only, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def log_axes(ax, xlabel, ylabel, title, legend=8, ylog=True, xticks=None):
    """Log axes; x labelled at the decades, or at `xticks` (the sizes N0) when given; y as
    matplotlib labels a log axis (minor ticks too when it spans less than a decade)."""
    from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullFormatter

    ax.set_xscale("log")
    if ylog:
        ax.set_yscale("log")
    if xticks is not None:
        ax.set_xticks(list(xticks), [f"{t:g}" for t in xticks])
    else:
        ax.xaxis.set_major_locator(LogLocator(base=10))
        ax.xaxis.set_major_formatter(LogFormatterSciNotation())
    ax.xaxis.set_minor_formatter(NullFormatter())
    if ylog:  # a few minor ticks labelled too when y spans less than two decades
        ax.yaxis.set_minor_formatter(LogFormatterSciNotation(minor_thresholds=(2, 0.4)))
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=legend)


def empty(ax, what):
    """A panel with nothing to draw says so instead of showing empty axes."""
    ax.text(0.5, 0.5, what, ha="center", va="center", transform=ax.transAxes, fontsize=9, wrap=True)
    ax.set_xticks([])
    ax.set_yticks([])


def resolved(value, se):
    """A fitted value worth drawing: finite, with an error below half of it."""
    return (
        value is not None
        and se is not None
        and math.isfinite(value)
        and math.isfinite(se)
        and se < 0.5 * abs(value)
    )


def bar(e):
    """An error bar's length: an absent or non-finite error draws none (0)."""
    return e if e is not None and math.isfinite(e) else 0.0


def nan(e):
    """An error as matplotlib skips it: None as nan (no bar drawn at all)."""
    return math.nan if e is None else e


def save(fig, directory, name, dpi=120):
    """The figure as directory/name (PNG), laid out tight, then closed."""
    fig.tight_layout()
    fig.savefig(os.path.join(directory, name), dpi=dpi)
    pyplot().close(fig)


# ---- one study's report: Figs. 1-6 ----
def _flow_points(rep, ax, n0, color, label):
    """The flow curve of one size: ensemble Σ ± SE against u/L_y; rates left out of the fit
    (not steady) as open markers."""
    left_out = rep.flow_fits[n0]["excluded"] if n0 in rep.flow_fits else []
    for kept in (True, False):
        rows = [
            r
            for r in rep.flow_rows
            if r["N0"] == n0 and r["realizations"] and (r["rate"] not in left_out) == kept
        ]
        if rows:
            ax.errorbar(
                [r["rate"] for r in rows],
                [r["sigma"] for r in rows],
                [nan(r["sigma_se"]) for r in rows],
                fmt="o",
                color=color,
                mfc=None if kept else "none",
                label=label if kept else f"{label}, left out of the fit",
            )


def draw_report(rep, directory):
    """The report's figures (granshear.paper.report.Report) into directory, each when it has
    something to draw: fig1_flow_curve, fig2_strain_under_force, fig3_stop_strain,
    fig4_size_dependence, fig5_protocols, fig6_overshoot (.png)."""
    plt = pyplot()
    fc = rep.study["flow_curve"]
    colors = plt.cm.viridis(np.linspace(0, 0.9, max(1, len(fc["N0"]))))
    if rep.flow_rows:
        _fig1(rep, directory, plt, colors)
    if rep.runs["constant_force"]:
        _fig2(rep, directory, plt)
        _fig3(rep, directory, plt, colors)
    if rep.size_rows:
        _fig4(rep, directory, plt)
    if rep.flow_rows and rep.force_rows:
        _fig5(rep, directory, plt, colors)
    if rep.curves:
        _fig6(rep, directory, plt)


def _fig1(rep, directory, plt, colors):
    from .estimators import flow_model

    fc = rep.study["flow_curve"]
    fig, ax = plt.subplots(figsize=(5, 4))
    for c, n0 in zip(colors, fc["N0"]):
        _flow_points(rep, ax, n0, c, f"N0 = {n0}")
        f = rep.flow_fits.get(n0)
        if f and resolved(f["sigma_yv"], f["sigma_yv_se"]):
            x = np.logspace(math.log10(min(fc["rates"])) - 0.5, math.log10(max(fc["rates"])), 50)
            ax.plot(x, flow_model(x, f["sigma_yv"], f["A_v"], f["alpha"]), "-", color=c)
    log_axes(ax, RATE, STRESS, "Fig. 1: flow curve at constant velocity", legend=7)
    save(fig, directory, "fig1_flow_curve.png")


def _fig2(rep, directory, plt):
    runs = rep.runs["constant_force"]
    n0 = max(x["N0"] for x in runs)
    fig, ax = plt.subplots(figsize=(5, 4))
    stresses = rep.study["constant_force"]["stresses"].get(str(n0), [])
    cmap = plt.cm.plasma(np.linspace(0, 0.9, max(1, len(stresses))))
    for c, stress in zip(cmap, stresses):
        for k, x in enumerate(x for x in runs if x["N0"] == n0 and x["param"] == stress):
            s = x["curve"]
            ax.plot(
                s["time"],
                np.maximum(s["strain"], 1e-6),
                color=c,
                lw=0.8,
                label=f"Σ = {stress:g}" if k == 0 else None,
            )
    log_axes(ax, "t (τ)", "γ (strain, L_y)", f"Fig. 2: strain under constant force, N0 = {n0}", 7)
    save(fig, directory, "fig2_strain_under_force.png")


def _fig3(rep, directory, plt, colors):
    fig, ax = plt.subplots(figsize=(5, 4))
    for c, n0 in zip(colors, rep.study["constant_force"]["N0"]):
        rows = [r for r in rep.force_rows if r["N0"] == n0 and r["stopped"]]
        f = rep.force_fits.get(n0)
        if f and rows and f["sigma_yf_from"] == "fit":
            ax.errorbar(
                [r["gamma_s"] for r in rows],
                [f["fit_sigma_yf"] - r["stress"] for r in rows],
                xerr=[nan(r["gamma_s_se"]) for r in rows],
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
    save(fig, directory, "fig3_stop_strain.png")


def _size_panel(ax, rows, fits):
    """Σ_yv and Σ_yf against N0 with their fitted Σ_y∞ + B N0^(−η) where resolved. rows: dicts
    with N0, sigma_yv(_se), sigma_yf(_se); fits: key -> fit_size's (p, se)."""
    from .estimators import size_model

    for key, label, m, c in (("sigma_yv", "Σ_yv", "o", "C0"), ("sigma_yf", "Σ_yf", "s", "C1")):
        mine = [r for r in rows if not math.isnan(r[key])]
        ax.errorbar(
            [r["N0"] for r in mine],
            [r[key] for r in mine],
            [r[key + "_se"] for r in mine],
            fmt=m,
            color=c,
            label=label,
        )
        p, se = fits[key]
        if p is not None and resolved(p[0], se[0]):
            n = np.logspace(
                math.log10(min(r["N0"] for r in mine)), math.log10(max(r["N0"] for r in mine)), 30
            )
            ax.plot(n, size_model(n, *p), "-", color=c, label=f"{label} fit")


def _fig4(rep, directory, plt):
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
    _size_panel(a1, rep.size_rows, rep.size_fits)
    ns = sorted(r["N0"] for r in rep.size_rows)
    log_axes(a1, "N0 (bulk disks)", "yield stress (ε/σ²)", "Fig. 4: size dependence", 8, False, ns)
    if rep.ucs:
        a2.errorbar(
            [a for a, _, _ in rep.ucs],
            [b for _, b, _ in rep.ucs],
            [bar(e) for _, _, e in rep.ucs],
            fmt="o-",
            label="Σ_yv(u_c) = Σ_yf (bootstrap error)",
        )
        log_axes(a2, "N0 (bulk disks)", "u_c / L_y (1/τ)", "rate jump", 7, True, ns)
    else:
        empty(a2, "rate jump: no size with Σ_yf > Σ_yv")
    save(fig, directory, "fig4_size_dependence.png")


def _fig5(rep, directory, plt, colors):
    fig, ax = plt.subplots(figsize=(5, 4))
    for c, n0 in zip(colors, rep.study["flow_curve"]["N0"]):
        _flow_points(rep, ax, n0, c, f"velocity, N0 = {n0}")
        rows = [
            r
            for r in rep.force_rows
            if r["N0"] == n0 and r["flowing"] and r["flow_rate"] is not None and r["flow_rate"] > 0
        ]
        if rows:
            ax.errorbar(
                [r["flow_rate"] for r in rows],
                [r["stress"] for r in rows],
                xerr=[bar(r["flow_rate_se"]) for r in rows],
                fmt="^",
                color=c,
                mfc="none",
                label=f"force (flowing), N0 = {n0}",
            )
    log_axes(ax, RATE, STRESS, "Fig. 5: both protocols on the flow curve", legend=6)
    save(fig, directory, "fig5_protocols.png")


def _fig6(rep, directory, plt):
    phis = rep.study["overshoot"]["phi"]
    fig, axes = plt.subplots(1, len(phis), figsize=(4.5 * len(phis), 4), squeeze=False)
    for ax, phi in zip(axes[0], phis):
        for (n0, p, tag), (m, e) in rep.curves.items():
            if p == phi:
                ax.plot(rep.grid, m, label=f"{tag}, N0 = {n0}")
                if e is not None:
                    ax.fill_between(rep.grid, m - e, m + e, alpha=0.3)
        ax.set(xlabel="γ (strain, L_y)", ylabel=STRESS, title=f"Fig. 6: overshoot, φ = {phi:g}")
        ax.legend(fontsize=8)
    save(fig, directory, "fig6_overshoot.png")


# ---- error against CPU time (granshear.paper.cost) ----
def draw_cost(rows, out):
    """error_vs_cpu.png: per quantity (granshear.paper.cost's rows), each knob's statistical
    error and |shift| from its reference against CPU time."""
    from .cost import panels, title

    plt = pyplot()
    ps = panels(rows)
    cols = min(3, len(ps))
    fig, axes = plt.subplots(
        math.ceil(len(ps) / cols), cols, figsize=(4.8 * cols, 4.2 * math.ceil(len(ps) / cols))
    )
    axes = np.atleast_1d(axes).ravel()
    colors = {"realizations": "C0", "window": "C1", "t_max": "C2", "dt": "C3"}
    for ax, (q, case) in zip(axes, ps):
        for knob, c in colors.items():
            k = [r for r in rows if (r["quantity"], r["case"], r["knob"]) == (q, case, knob)]
            if not k:
                continue
            x = [r["cpu_seconds"] for r in k]
            ax.plot(x, [r["stat_error"] for r in k], "o-", color=c, label=f"{knob}: statistical")
            ax.errorbar(
                x,
                [abs(r["shift"]) for r in k],
                [r["shift_error"] for r in k],
                fmt="s:",
                color=c,
                mfc="none",
                label=f"{knob}: |shift| from its reference",
            )
            for r in k:
                ax.annotate(r["setting"], (r["cpu_seconds"], r["stat_error"]), fontsize=6)
            if knob == "realizations":  # the error of n realizations, 1/√n from the reference
                ref = next(r for r in k if r["reference"])
                n = np.geomspace(1, 4 * ref["realizations"], 20)
                ax.plot(
                    ref["cpu_seconds"] * n / ref["realizations"],
                    ref["stat_error"] * np.sqrt(ref["realizations"] / n),
                    "-",
                    color=c,
                    lw=0.6,
                    alpha=0.6,
                    label="∝ 1/√realizations",
                )
        ax.set_xscale("log")
        unit = "" if q == "delta" else " (ε/σ²)"
        ax.set(xlabel="CPU time (s)", ylabel=f"error{unit}", title=f"{title(q, case)}, N0 256")
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=5)
    for ax in axes[len(ps) :]:
        ax.axis("off")
    save(fig, out, "error_vs_cpu.png", dpi=120)


# ---- the headline: the paper's Fig. 4 over every size (granshear.paper.sizes) ----
def draw_headline(c, directory, name):
    """The paper's Fig. 4 over every size of the combined reports (sizes.Combined): left, Σ_yv
    and Σ_yf (as reported) against N0 with their errors, each fitted apart (dashed) and both
    with one shared Σ_y∞ (solid), the shared Σ_y∞ ± its error as a band; right, Σ_y − Σ_y∞
    (shared) on log axes, where each fit is the straight line B N0^(−η). Written as
    directory/name (PNG)."""
    from .estimators import size_model

    plt = pyplot()
    both = dict(c.verdicts).get("Σ_yf as reported")
    ns = np.array(c.sizes, float)
    n = np.geomspace(ns.min(), ns.max(), 60)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    if both is not None:
        sinf, sinf_se = both["shared"]["p"][0], both["shared"]["se"][0]
        a1.axhspan(sinf - sinf_se, sinf + sinf_se, color="0.85", lw=0)
        a1.axhline(
            sinf, color="0.4", lw=0.8, ls=":", label=f"shared Σ_y∞ = {sinf:.2e} ± {sinf_se:.1e}"
        )
    for key, label, marker, color, k in (("v", "Σ_yv", "o", "C0", 3), ("f", "Σ_yf", "s", "C1", 1)):
        if key not in c.data:
            continue
        x, y, e = c.data[key]
        a1.errorbar(x, y, e, fmt=marker, color=color, label=label, ms=5, capsize=2)
        p, se = c.fits[key]
        if p is not None:
            a1.plot(
                n,
                size_model(n, *p),
                "--",
                color=color,
                lw=1,
                label=f"{label} apart: Σ_y∞ {p[0]:.2e}, η {p[2]:.2f}",
            )
        if both is not None:
            sp = both["shared"]["p"]
            b, eta = sp[k], sp[k + 1]
            a1.plot(
                n, size_model(n, sp[0], b, eta), "-", color=color, lw=1.2, label=f"{label} shared"
            )
            a2.errorbar(x, y - sp[0], e, fmt=marker, color=color, label=label, ms=5, capsize=2)
            a2.plot(n, b * n ** (-eta), "-", color=color, lw=1.2, label=f"{label}: η {eta:.2f}")
    a1.axhline(PAPER_SIGMA_YINF, color="k", lw=0.8, ls="-.", label="the paper's Σ_y∞ (1.7e-4)")
    ticks = [int(v) for v in ns]
    title = f"Fig. 4: Σ_y against N0 ({ticks[0]}–{ticks[-1]})"
    log_axes(a1, "N0 (bulk disks)", "yield stress (ε/σ²)", title, 7, True, ticks)
    if both is not None:
        d, de = both["difference"]
        title = (
            f"Σ_y − shared Σ_y∞ (solid: shared fit)\napart the asymptotes differ by "
            f"{d:.1e} ± {de:.1e}; ΔAIC {both['apart']['aic'] - both['shared']['aic']:+.1f}"
        )
        log_axes(a2, "N0 (bulk disks)", "Σ_y − Σ_y∞ (ε/σ²)", title, 7, True, ticks)
        a2.title.set_fontsize(9)
    else:
        empty(a2, "no shared Σ_y∞: each yield stress needs a fit over at least 4 sizes")
    save(fig, directory, name)


# ---- one run directory (plot_run.py) ----
def _table(path):
    """{column: [floats]} of a CSV file granshear wrote; an empty cell (a mean of no samples)
    is NaN."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) if r[k] else math.nan for r in rows] for k in (rows[0] if rows else {})}


def draw_run(run_dir, out):
    """One run directory drawn into the PNG `out`: the bulk stress Σ and the two wall stresses
    against strain, the time-averaged velocity profile, the energies against time and the
    energy budget of summary.json. Units: stresses ε/σ², strain L_y, velocity σ/τ, y σ,
    energies ε. FileNotFoundError naming a missing summary.json or timeseries.csv, ValueError
    naming a malformed one."""
    need = [os.path.join(run_dir, f) for f in ("summary.json", "timeseries.csv")]
    missing = [p for p in need if not os.path.isfile(p)]
    if missing:
        raise FileNotFoundError(f"{missing[0]}: no such file (not a run directory?)")
    try:
        with open(need[0]) as f:
            summary = json.load(f)
    except ValueError as e:
        raise ValueError(f"{need[0]}: not JSON: {e}")
    try:
        ts = _table(need[1])
    except ValueError as e:
        raise ValueError(f"{need[1]}: not a table of numbers: {e}")
    drawn = ("strain", "sigma", "top_wall_stress", "bottom_wall_stress", "time", "kinetic")
    lacking = [c for c in drawn + ("potential",) if ts and c not in ts]
    if not isinstance(summary, dict) or lacking:
        bad = f"no column {lacking[0]!r}" if lacking else "not a JSON object"
        raise ValueError(f"{need[1] if lacking else need[0]}: {bad} (not granshear's?)")
    plt = pyplot()
    fig, ax = plt.subplots(2, 2, figsize=(10, 7.5))
    title = f"{os.path.basename(os.path.abspath(run_dir))}: status {summary.get('status', '?')}"
    fig.suptitle(title, fontsize=10)

    p = ax[0][0]
    if ts:
        for key, label in (
            ("sigma", "Σ (bulk virial)"),
            ("top_wall_stress", "top wall"),
            ("bottom_wall_stress", "bottom wall"),
        ):
            p.plot(ts["strain"], ts[key], lw=0.8, label=label)
        p.legend(fontsize=8)
    p.set(xlabel="γ (strain, L_y)", ylabel="stress (ε/σ²)", title="stresses")

    p = ax[0][1]
    prof = os.path.join(run_dir, "profiles.csv")
    pr = _table(prof) if os.path.isfile(prof) else {}
    if pr and any(math.isfinite(v) for v in pr["vx_mean"]):
        p.plot(pr["vx_mean"], pr["y_center"], "o-", ms=3)
        p.set(xlabel="⟨v_x⟩ (σ/τ)", ylabel="y (σ)", title="velocity profile (time average)")
    else:
        empty(p, "no profiles.csv in this run" if not pr else "no sample in the averaging window")
        p.set(title="velocity profile")

    p = ax[1][0]
    if ts:
        p.plot(ts["time"], ts["kinetic"], lw=0.8, label="kinetic")
        p.plot(ts["time"], ts["potential"], lw=0.8, label="potential")
        p.legend(fontsize=8)
    p.set(xlabel="t (τ)", ylabel="energy (ε)", title="energies")

    p = ax[1][1]
    budget = summary.get("energy_budget") or {}
    if budget:
        names = list(budget)
        p.barh(names, [budget[k] for k in names])
        p.axvline(0, color="k", lw=0.5)
        p.set(xlabel="energy (ε)", title="energy budget (summary.json)")
    else:
        empty(p, "no energy budget in summary.json")
    save(fig, os.path.dirname(os.path.abspath(out)), os.path.basename(out), dpi=110)
