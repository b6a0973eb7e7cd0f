"""The paper study's estimators (MODEL.md §5), pure functions of the measured numbers: no files,
no plots, no global state (granshear.paper.report draws and writes; tests/python/
test_paper_estimators.py checks these on synthetic data of known parameters).

Data come per realization: realization r is one packing shared by every rate, stress and run
made from it, so its points are correlated. A fit takes `groups`, {realization: {parameter:
value}}, and the bootstrap resamples whole realizations, keeping that correlation.
Units: stresses Σ in ε/σ², rates u/L_y in 1/τ, strains in L_y, times in τ. Σ is the shear stress
the drive works against (positive for the drive's sense of shear, MODEL.md §4).

One estimator per quantity: the mean and its error is granshear.files.mean_se (no values: None,
one value: no error); the rate over a run's second half is second_half_rate; the slope of u_c
against N0 is uc_slope.
"""

import math

import numpy as np
from scipy.optimize import curve_fit

from granshear.files import mean_se

BOOT = 300  # bootstrap draws of the report


def second_half_rate(time, strain):
    """The mean strain rate (strain per τ) over the second half of a run: the least-squares
    slope of strain against time over the samples at t ≥ t_end/2; None with fewer than 3 such
    samples (or none at all).

    The one second-half rate, for a flowing run's time series (granshear.paper.records stores it
    as flowing_rate) and for an undecided run's recorded curve alike. A least-squares slope
    rather than the endpoints' difference: it uses every sample of the half, so the
    fluctuation of a single sample at either end moves it far less, and it is what the
    records store (reproduced bit for bit), so no second definition is needed for them."""
    t, g = np.asarray(time, float), np.asarray(strain, float)
    if len(t) == 0:
        return None
    half = t >= 0.5 * t[-1]
    if half.sum() <= 2:
        return None
    return float(np.polyfit(t[half], g[half], 1)[0])


def bootstrap(fitter, groups, rng, draws=BOOT):
    """(estimate, standard errors) of fitter(groups) -> tuple, errors from refitting `draws`
    resamplings of the realizations with replacement; (None, None) when the fit fails, errors
    nan when 10 or fewer resamplings fit."""
    est = fitter(groups)
    if est is None:
        return None, None
    keys = sorted(groups)
    got = []
    for _ in range(draws):
        pick = [keys[i] for i in rng.integers(0, len(keys), len(keys))]
        p = fitter({k2: groups[k] for k2, k in enumerate(pick)})
        if p is not None:
            got.append(p)
    err = np.std(np.array(got), axis=0, ddof=1) if len(got) > 10 else np.full(len(est), np.nan)
    return np.array(est), err


# ---- flow curve: Σ(u) = Σ_yv + A_v (u/L_y)^α ----
def flow_model(x, sy, a, alpha):
    """Σ at rate x = u/L_y (1/τ) on the flow curve Σ_yv + A_v x^α."""
    return sy + a * x**alpha


def steady_groups(points):
    """({realization: {rate: Σ}}, rates left out) from (realization, rate, Σ, steady) points:
    a rate where most runs fail the momentum balance (not steady) stays out of the fit (the
    rates left out are listed fastest first)."""
    count, good = {}, {}
    for _, q, _, ok in points:
        count[q] = count.get(q, 0) + 1
        good[q] = good.get(q, 0) + bool(ok)
    left_out = sorted((q for q in count if 2 * good[q] < count[q]), reverse=True)
    groups = {}
    for r, q, v, _ in points:
        if q not in left_out:
            groups.setdefault(r, {})[q] = v
    return groups, left_out


def fit_flow(groups):
    """(Σ_yv, A_v, α) from {realization: {rate: Σ}}: weighted least squares on the ensemble
    mean per rate (weights from its standard error; 5% of the mean where a rate has one run or
    no spread); None with fewer than 4 rates or when the fit fails."""
    rates = sorted({q for g in groups.values() for q in g})
    if len(rates) < 4:
        return None
    means, ses = [], []
    for q in rates:
        m, e = mean_se([g[q] for g in groups.values() if q in g])
        means.append(m)
        ses.append(e if e is not None and e > 0 else abs(m) * 0.05)
    x, y, s = np.array(rates), np.array(means), np.array(ses)
    p0 = (0.8 * y.min(), (y.max() - y.min()) / x.max() ** 0.6, 0.6)
    try:
        p, _ = curve_fit(
            flow_model,
            x,
            y,
            p0=p0,
            sigma=s,
            absolute_sigma=True,
            bounds=([-1, 0, 0.05], [1, 10, 2]),
            maxfev=20000,
        )
    except (RuntimeError, ValueError):
        return None
    return tuple(p)


# ---- constant force: Σ = Σ_yf − A_f γ_s^(−β), i.e. γ_s(Σ) = (A_f / (Σ_yf − Σ))^(1/β) ----
def force_model(gs, sy, a, beta):
    """Σ at stop strain gs on the model Σ_yf − A_f γ_s^(−β)."""
    return sy - a * gs ** (-beta)


def log_stop_strain(stress, sy, a, beta):
    """ln γ_s at applied stress Σ < Σ_yf (the model solved for γ_s)."""
    return (np.log(a) - np.log(sy - stress)) / beta


def fit_force(groups, ceiling):
    """(Σ_yf, A_f, β) from {realization: {stress: γ_s of a stopped run}}: ln γ_s, the measured
    quantity, fitted as a function of the controlled Σ, each stress weighted by the standard
    error of its mean ln γ_s (the median one where a stress has a single run or no spread).
    Σ_yf is bounded by what the runs show: above every stress where a run stopped, at most
    `ceiling` (the smallest stress where every run flowed; 1 if none). None with fewer than 3
    stresses or a failed fit."""
    stresses = sorted({q for g in groups.values() for q in g})
    if len(stresses) < 3:
        return None
    stats = [mean_se(np.log([g[q] for g in groups.values() if q in g])) for q in stresses]
    y = np.array([m for m, _ in stats])
    se = np.array([math.nan if e is None else e for _, e in stats])
    known = se[np.isfinite(se) & (se > 0)]
    fill = float(np.median(known)) if len(known) else 0.5
    se = np.where(np.isfinite(se) & (se > 0), se, fill)
    x = np.array(stresses)
    floor = x.max() * (1 + 1e-9)
    top = max(ceiling, floor * (1 + 1e-6))
    p0 = (0.5 * (floor + min(top, 2 * floor)), 0.5 * x.max(), 0.2)
    try:
        p, _ = curve_fit(
            log_stop_strain,
            x,
            y,
            p0=p0,
            sigma=se,
            absolute_sigma=True,
            bounds=([floor, 1e-12, 0.01], [top, 1, 5]),
            maxfev=20000,
        )
    except (RuntimeError, ValueError):
        return None
    return tuple(p)


def half_flowing(groups):
    """(Σ, grid spacing) where the flowing fraction of the decided runs first reaches 1/2,
    linear between stresses, from {realization: {stress: verdict}}; None if it never does or
    at the lowest stress. A stress where no run was decided is passed over (the interval then
    spans it)."""
    stresses, frac = [], []
    for q in sorted({q for g in groups.values() for q in g}):
        v = [g[q] for g in groups.values() if q in g and g[q] != "undecided"]
        if v:
            stresses.append(q)
            frac.append(sum(x == "flowing" for x in v) / len(v))
    for k in range(1, len(stresses)):
        a, b = frac[k - 1], frac[k]
        if a < 0.5 <= b:
            spacing = stresses[k] - stresses[k - 1]
            return (stresses[k - 1] + (0.5 - a) / (b - a) * spacing, spacing)
    return None


def force_yield(stopped, verdicts, ceiling, rng, draws=BOOT):
    """Σ_yf of a constant-force scan, a dict, or None when neither estimate exists. stopped:
    {realization: {stress: γ_s}}; verdicts: {realization: {stress: verdict}} (the stop
    criterion's "stopped", "flowing" or "undecided", MODEL.md §5); ceiling: the smallest stress
    where every run flowed (1 if none). Both estimates with bootstrap errors: the γ_s fit
    (fit_sigma_yf, A_f, beta) and the half-flowing stress (sigma_half, its error the
    bootstrap's and the grid's in quadrature: the transition lies anywhere in the bracketing
    interval, uniform, spacing/√12). sigma_yf is the fit when it determines Σ_yf to 30%, inside
    its bounds (not pinned to the largest stopped stress or to the ceiling) and with β off its
    bound, else the half-flowing stress (sigma_yf_from says which)."""
    est, err = bootstrap(lambda g: fit_force(g, ceiling), stopped, rng, draws)
    half, half_se = bootstrap(half_flowing, verdicts, rng, draws)
    if est is None and half is None:
        return None
    f = dict(
        sigma_half=half[0] if half is not None else math.nan,
        sigma_half_se=(
            math.hypot(half_se[0], half[1] / math.sqrt(12)) if half is not None else math.nan
        ),
        sigma_half_boot_se=half_se[0] if half is not None else math.nan,
        fit_sigma_yf=est[0] if est is not None else math.nan,
        fit_sigma_yf_se=err[0] if est is not None else math.nan,
        A_f=est[1] if est is not None else math.nan,
        beta=est[2] if est is not None else math.nan,
        beta_se=err[2] if est is not None else math.nan,
    )
    floor = max(q for g in stopped.values() for q in g) if stopped else 0.0
    good = (
        est is not None
        and f["fit_sigma_yf_se"] < 0.3 * f["fit_sigma_yf"]
        and f["beta"] > 0.02
        and 1.01 * floor < f["fit_sigma_yf"] < 0.99 * ceiling
    )
    f["sigma_yf"], f["sigma_yf_se"] = (
        (f["fit_sigma_yf"], f["fit_sigma_yf_se"]) if good else (f["sigma_half"], f["sigma_half_se"])
    )
    f["sigma_yf_from"] = "fit" if good else "half flowing"
    return f


# ---- the rate jump: the rate u_c where the flow curve reaches Σ_yf ----
def jump_rate(sigma_yf, flow):
    """u_c = ((Σ_yf − Σ_yv)/A_v)^(1/α) on the flow curve flow = (Σ_yv, A_v, α); None unless
    Σ_yf > Σ_yv."""
    sy, a, alpha = flow
    if sigma_yf is None or not sigma_yf > sy:
        return None
    return ((sigma_yf - sy) / a) ** (1 / alpha)


def rate_jump(joint, how, ceiling):
    """(u_c,) from {realization: (flow {rate: Σ}, stopped {stress: γ_s}, {stress: verdict})}:
    Σ_yv(u_c) = Σ_yf on the fitted flow curve (jump_rate), with Σ_yf from the γ_s fit (how =
    "fit") or the half-flowing stress. One realization's runs of both protocols start from one
    packing, so resampling realizations (bootstrap) keeps them together. None when a fit fails
    or Σ_yf ≤ Σ_yv."""
    v = fit_flow({r: g[0] for r, g in joint.items() if g[0]})
    if v is None:
        return None
    if how == "fit":
        f = fit_force({r: g[1] for r, g in joint.items() if g[1]}, ceiling)
        sy = f[0] if f is not None else None
    else:
        h = half_flowing({r: g[2] for r, g in joint.items() if g[2]})
        sy = h[0] if h is not None else None
    u = jump_rate(sy, v)
    return None if u is None else (u,)


def uc_slope(ns, ucs, ses):
    """(slope, its standard error) of ln u_c against ln N0, or None with fewer than 2 sizes or
    a size whose u_c has no finite positive error.

    Weighted least squares, each size weighted by the inverse of the error of its ln u_c
    (se/u_c, se from the bootstrap that resamples both protocols' realizations together), the
    errors taken as absolute (unscaled covariance). Weighted, not plain, because u_c's
    relative errors differ several-fold between sizes (about 10% at N0 256, 50% at N0 4096,
    where Σ_yf is only bracketed): equal weights let the loosest size pull the slope as hard as
    the best measured, while inverse-variance weights give the maximum-likelihood line for
    independent Gaussian errors and a stated error of the slope."""
    if len(ns) < 2:
        return None
    rel = np.array([e / u if e is not None else math.nan for u, e in zip(ucs, ses)], float)
    if not np.all(np.isfinite(rel) & (rel > 0)):
        return None
    p, cov = np.polyfit(np.log(ns), np.log(ucs), 1, w=1 / rel, cov="unscaled")
    return float(p[0]), math.sqrt(cov[0][0])


# ---- size dependence: Σ_y(N0) = Σ_y∞ + B N0^(−η) ----
def size_model(n, sinf, b, eta):
    """Σ_y at N0 = n on Σ_y∞ + B n^(−η)."""
    return sinf + b * n ** (-eta)


def fit_size(ns, ys, es):
    """((Σ_y∞, B, η), standard errors) of a weighted fit (errors as absolute σ), or (None,
    None) with fewer than 4 sizes (three parameters need four to say anything) or a failed
    fit."""
    if len(ns) < 4:
        return None, None
    try:
        p, c = curve_fit(
            size_model,
            np.array(ns, float),
            np.array(ys),
            p0=(min(ys) * 0.8, 0.05, 0.8),
            sigma=np.array(es),
            absolute_sigma=True,
            bounds=([0, 0, 0.05], [1, 100, 5]),
            maxfev=20000,
        )
        return p, np.sqrt(np.diag(c))
    except (RuntimeError, ValueError):
        return None, None


def chi2(model, p, ns, ys, es):
    """Σ ((y − model(n, *p)) / e)² over the points."""
    return float(
        np.sum(((np.asarray(ys) - model(np.asarray(ns, float), *p)) / np.asarray(es)) ** 2)
    )


def compare_asymptotes(f, v):
    """Σ_yf and Σ_yv against N0, fitted apart (6 parameters) and with one shared Σ_y∞ (5),
    compared by AIC = χ² + 2k. f, v: (N0s, values, errors). Returns a dict with both fits'
    parameters (shared p: Σ_y∞, B_f, η_f, B_v, η_v), χ², AIC and which model the AIC prefers;
    None with fewer than 4 sizes each or a failed fit."""
    apart = [fit_size(*f), fit_size(*v)]
    if any(p is None for p, _ in apart):
        return None
    nf = len(f[0])

    def joint(n, sinf, bf, ef, bv, ev):
        return np.where(
            np.arange(len(n)) < nf, size_model(n, sinf, bf, ef), size_model(n, sinf, bv, ev)
        )

    ns = np.concatenate([f[0], v[0]]).astype(float)
    ys = np.concatenate([f[1], v[1]])
    es = np.concatenate([f[2], v[2]])
    p0 = (
        min(apart[0][0][0], apart[1][0][0]),
        apart[0][0][1],
        apart[0][0][2],
        apart[1][0][1],
        apart[1][0][2],
    )
    try:
        ps, cs = curve_fit(
            joint,
            ns,
            ys,
            p0=p0,
            sigma=es,
            absolute_sigma=True,
            bounds=([0, 0, 0.05, 0, 0.05], [1, 100, 5, 100, 5]),
            x_scale="jac",
            maxfev=40000,
        )
    except (RuntimeError, ValueError):
        return None
    c_apart = chi2(size_model, apart[0][0], *f) + chi2(size_model, apart[1][0], *v)
    c_shared = float(np.sum(((ys - joint(ns, *ps)) / es) ** 2))
    aic_apart, aic_shared = c_apart + 12, c_shared + 10
    return dict(
        apart=dict(f=apart[0], v=apart[1], chi2=c_apart, aic=aic_apart),
        shared=dict(p=ps, se=np.sqrt(np.diag(cs)), chi2=c_shared, aic=aic_shared),
        prefers="shared" if aic_shared <= aic_apart else "apart",
        difference=(apart[0][0][0] - apart[1][0][0], math.hypot(apart[0][1][0], apart[1][1][0])),
    )


# ---- stress overshoot: Δ = (Σ_m − Σ_p) / Σ_p of the ensemble curve ----
def _smoothed(curves, grid, strain):
    """(centres, smoothed ensemble mean, plateau) of realizations' curves: the mean over the
    realizations, a running mean over strain/20 of it (no edge padding), and its mean beyond
    strain/2."""
    k = max(1, len(grid) // 20)
    mean = np.asarray(curves).mean(axis=0)
    smooth = np.convolve(mean, np.ones(k) / k, mode="valid")
    return grid[k // 2 : k // 2 + len(smooth)], smooth, mean[grid >= 0.5 * strain].mean()


def overshoot(curves, grid, strain):
    """(Σ_m, Σ_p, Δ) of realizations' curves (rows, on `grid` of strain 0 ... `strain`): Σ_m
    the maximum before strain/2 of the ensemble mean smoothed by a running mean over strain/20
    (tempering the maximum's noise), Σ_p its mean beyond strain/2. The maximum of noise is
    biased upwards: overshoot_noise() measures by how much."""
    centre, smooth, plateau = _smoothed(curves, grid, strain)
    m = smooth[centre < 0.5 * strain].max()
    return m, plateau, (m - plateau) / plateau


def overshoot_noise(curves, grid, strain):
    """The overshoot noise alone makes, measured where there is none: the same smoothed
    maximum taken over the plateau (strain/2 ... strain), less the plateau, over the plateau.
    It estimates overshoot()'s upward bias (tested: within 30% on synthetic curves at two noise
    levels); Δ − this is the bias-corrected overshoot."""
    centre, smooth, plateau = _smoothed(curves, grid, strain)
    return (smooth[centre >= 0.5 * strain].max() - plateau) / plateau


def overshoot_corrected(curves, grid, strain):
    """Δ − overshoot_noise(), from one smoothing of the ensemble mean."""
    centre, smooth, plateau = _smoothed(curves, grid, strain)
    before = centre < 0.5 * strain
    return (smooth[before].max() - smooth[~before].max()) / plateau


def overshoot_se(curves, grid, strain, rng, draws=BOOT):
    """Bootstrap standard errors of overshoot() over the realizations; nan with fewer than 2."""
    cs = np.asarray(curves)
    if len(cs) < 2:
        return [math.nan] * 3
    boot = [overshoot(cs[rng.integers(0, len(cs), len(cs))], grid, strain) for _ in range(draws)]
    return np.std(np.array(boot), axis=0, ddof=1)
