"""The size dependence across several reported studies (a report fits one study at a time):
each report's size.csv (a later directory wins a size both hold), Σ_y = Σ_y∞ + B N0^(−η)
fitted to Σ_yf (as reported, and as the half-flowing stress alone) and to Σ_yv apart and with
one shared Σ_y∞ (estimators.fit_size, compare_asymptotes: standard errors as weights,
parameter errors from the fit's covariance), compared by AIC, with the verdict on the paper's
"Σ_yf − Σ_yv → 0" (the difference of the separate asymptotes with its error, and which model
the AIC prefers); and u_c's slope against N0 (estimators.uc_slope). combined_sizes.md is
markdown() of it, its figure (the paper's Fig. 4 over every size) figures.draw_headline.
Stresses in ε/σ², rates in 1/τ."""

import csv
import math
import os
from dataclasses import dataclass, field

import numpy as np

from . import estimators as E

# The fits: the key in size.csv and its name in the text (Σ_y<name>).
NAMED = (("sigma_yf", "f"), ("sigma_half", "f,half"), ("sigma_yv", "v"))
LARGE = 300  # the paper fits η over N0 > 300


class SizesError(Exception):
    """Reports that cannot be combined; the message is one line."""


def read_sizes(dirs):
    """{N0: {column: float}} of the reports' size.csv files, a later directory winning a size;
    SizesError for a directory without one. An empty cell reads as nan."""
    rows = {}
    for d in dirs:
        path = os.path.join(d, "size.csv")
        if not os.path.exists(path):
            raise SizesError(f"{path} not found (run report.py on that study first)")
        with open(path) as f:
            for r in csv.DictReader(f):
                rows[int(r["N0"])] = {k: float(v) if v else math.nan for k, v in r.items()}
    return rows


@dataclass
class Combined:
    """The size fits over several reports (combine())."""

    rows: dict  # N0 -> its size.csv row
    data: dict = field(default_factory=dict)  # name -> (N0s, values, errors)
    fits: dict = field(default_factory=dict)  # name -> fit_size's (p, se), over every size
    large: dict = field(default_factory=dict)  # name -> (indices, (p, se)) over N0 > 300
    verdicts: list = field(default_factory=list)  # [(what, compare_asymptotes' or None)]
    uc: list = field(default_factory=list)  # [(N0, u_c, its error)] where u_c > 0
    uc_slope: tuple = None  # estimators.uc_slope's, or None

    @property
    def sizes(self):
        return sorted(self.rows)


def combine(rows):
    """The Combined fits of read_sizes()'s rows; SizesError with fewer than 4 sizes."""
    if len(rows) < 4:
        raise SizesError(f"{len(rows)} sizes; the fits need at least 4")
    c = Combined(rows=rows)
    sizes = c.sizes
    for key, name in NAMED:
        if not all(key in rows[n] for n in sizes):
            continue  # a size.csv written before the column existed
        use = [n for n in sizes if not math.isnan(rows[n][key])]
        c.data[name] = (
            np.array(use, float),
            np.array([rows[n][key] for n in use]),
            np.array([max(rows[n][key + "_se"], 1e-9) for n in use]),
        )
        c.fits[name] = E.fit_size(*c.data[name])
        if c.fits[name][0] is None:
            continue
        # The paper fits η over N0 > 300; with fewer than 4 such sizes, over the 4 largest.
        large = [k for k, n in enumerate(use) if n > LARGE]
        large = large if len(large) >= 4 else list(range(len(use)))[-4:]
        if len(large) < len(use):
            c.large[name] = (large, E.fit_size(*(v[large] for v in c.data[name])))
    for name, what in (("f", "Σ_yf as reported"), ("f,half", "Σ_yf as the half-flowing stress")):
        if name in c.data and "v" in c.data:
            c.verdicts.append((what, E.compare_asymptotes(c.data[name], c.data["v"])))
    # The same comparison over N0 > 300 alone (the paper's range for η), where both yield
    # stresses have at least 4 sizes.
    big = {k: tuple(v[d[0] > LARGE] for v in d) for k, d in c.data.items()}
    if "f" in big and "v" in big and min(len(big["f"][0]), len(big["v"][0])) >= 4:
        what = f"Σ_yf as reported, N0 > {LARGE},"
        c.verdicts.append((what, E.compare_asymptotes(big["f"], big["v"])))
    c.uc = [
        (n, rows[n]["u_c"], rows[n].get("u_c_se", math.nan)) for n in sizes if rows[n]["u_c"] > 0
    ]
    if c.uc:
        c.uc_slope = E.uc_slope(*zip(*c.uc))
    return c


def _fit_lines(c, name):
    """The lines of one yield stress's fits over every size and over the largest."""
    ns = c.data[name][0].astype(int)
    p, s = c.fits[name]
    if not len(ns):
        return [f"\nΣ_y{name}: measured at no size"]
    if p is None:
        return [f"\nΣ_y{name}: the fit failed (N0 {ns[0]}–{ns[-1]})"]
    lines = [
        f"\nΣ_y{name}: Σ_y∞ = {p[0]:.3e} ± {s[0]:.1e}, B_{name} = {p[1]:.3g} ± {s[1]:.2g}, "
        f"η_{name} = {p[2]:.3g} ± {s[2]:.2g} (N0 {ns[0]}–{ns[-1]}, "
        f"χ² = {E.chi2(E.size_model, p, *c.data[name]):.1f} over {len(ns)} sizes)"
    ]
    if name in c.large:
        large, (q, e) = c.large[name]
        if q is not None:
            sub = tuple(v[large] for v in c.data[name])
            lines.append(
                f"\nΣ_y{name} over the largest sizes (N0 {ns[large[0]]}–{ns[-1]}): Σ_y∞ = "
                f"{q[0]:.3e} ± {e[0]:.1e}, η_{name} = {q[2]:.3g} ± {e[2]:.2g} "
                f"(χ² = {E.chi2(E.size_model, q, *sub):.1f} over {len(large)} sizes)"
            )
    return lines


def verdict_lines(what, v):
    """The shared-asymptote comparison of Σ_yf (as `what`) with Σ_yv, in words."""
    lines = [f"\n### {what} against Σ_yv"]
    if v is None:
        return lines + [
            "\nShared Σ_y∞: not fitted (each yield stress needs a fit over at least 4 sizes)"
        ]
    sh, ap_ = v["shared"], v["apart"]
    d, de = v["difference"]
    one = v["prefers"] == "shared"
    return lines + [
        f"\nShared Σ_y∞ = {sh['p'][0]:.3e} ± {sh['se'][0]:.1e} (η_f {sh['p'][2]:.3g}, "
        f"η_v {sh['p'][4]:.3g}): χ² {sh['chi2']:.1f}, AIC {sh['aic']:.1f}; apart: χ² "
        f"{ap_['chi2']:.1f}, AIC {ap_['aic']:.1f}.\n\nVerdict on Σ_yf − Σ_yv → 0: the "
        f"separate asymptotes differ by {d:.2e} ± {de:.1e} ({d / de:.1f} standard errors); "
        f"the AIC prefers {'one shared' if one else 'two separate'} "
        f"asymptote{'' if one else 's'} (ΔAIC = {ap_['aic'] - sh['aic']:+.1f}, positive "
        f"favouring the shared one)."
    ]


def markdown(c, figure=None):
    """combined_sizes.md's text: the table per size, every fit, the verdicts, u_c's slope and
    (when given) the figure's file name."""
    lines = [
        "| N0 | Σ_yv | Σ_yf (as reported) | Σ_yf (half flowing) | u_c/L_y |",
        "|---:|---:|---:|---:|---:|",
    ]
    for n in c.sizes:
        r = c.rows[n]
        half = r.get("sigma_half", math.nan), r.get("sigma_half_se", math.nan)
        lines.append(
            f"| {n} | {r['sigma_yv']:.3e} ± {r['sigma_yv_se']:.1e} | {r['sigma_yf']:.3e} ± "
            f"{r['sigma_yf_se']:.1e} | {half[0]:.3e} ± {half[1]:.1e} | {r['u_c']:.2e} |"
        )
    for _, name in NAMED:
        if name in c.data:
            lines += _fit_lines(c, name)
    for what, v in c.verdicts:
        lines += verdict_lines(what, v)
    if c.uc_slope is not None:
        slope, se = c.uc_slope
        lines.append(
            f"\nu_c/L_y ~ N0^({slope:.3g} ± {se:.2g}) (N0 {c.uc[0][0]}–{c.uc[-1][0]}, weighted by "
            f"the errors of ln u_c)"
        )
    elif c.uc:
        lines.append("\nu_c/L_y against N0: no slope (it needs 2 sizes with finite u_c errors)")
    if figure:
        ns = c.sizes
        lines.append(
            f"\n![Fig. 4 over N0 {ns[0]}–{ns[-1]}: Σ_yv and Σ_yf against N0, each fitted apart "
            f"and both with one shared Σ_y∞]({figure})"
        )
    return "\n".join(lines) + "\n"
