#!/usr/bin/python3
"""Draws one run directory (granshear run -o DIR): the bulk stress Σ and the two wall stresses
against strain, the time-averaged velocity profile, the energies against time and the energy
budget of summary.json. Writes DIR/run.png (or -o FILE). Units: stresses ε/σ², strain L_y,
velocity σ/τ, y and lengths σ, energies ε.
usage: plot_run.py DIR [-o FILE]"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def columns(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in (rows[0] if rows else {})}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\nusage:")[0])
    ap.add_argument("dir", metavar="DIR", help="a run directory (granshear run -o DIR)")
    ap.add_argument("-o", "--output", metavar="FILE", help="the PNG to write (default DIR/run.png)")
    a = ap.parse_args()
    need = [os.path.join(a.dir, f) for f in ("summary.json", "timeseries.csv")]
    missing = [p for p in need if not os.path.isfile(p)]
    if missing:
        sys.exit(f"plot_run.py: {missing[0]}: no such file (not a run directory?)")
    with open(need[0]) as f:
        summary = json.load(f)
    ts = columns(need[1])
    fig, ax = plt.subplots(2, 2, figsize=(10, 7.5))
    title = f"{os.path.basename(os.path.abspath(a.dir))}: status {summary.get('status', '?')}"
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
    prof = os.path.join(a.dir, "profiles.csv")
    pr = columns(prof) if os.path.isfile(prof) else {}
    if pr:
        p.plot(pr["vx_mean"], pr["y_center"], "o-", ms=3)
        p.set(xlabel="⟨v_x⟩ (σ/τ)", ylabel="y (σ)", title="velocity profile (time average)")
    else:
        p.text(
            0.5, 0.5, "no profiles.csv in this run", ha="center", va="center", transform=p.transAxes
        )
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
        p.text(
            0.5,
            0.5,
            "no energy budget in summary.json",
            ha="center",
            va="center",
            transform=p.transAxes,
        )
    fig.tight_layout()
    out = a.output or os.path.join(a.dir, "run.png")
    fig.savefig(out, dpi=110)
    print(f"plot_run.py: wrote {out}")


if __name__ == "__main__":
    main()
