#!/usr/bin/python3
"""Plots of the integrator study: error against run time (one panel per case, b = 0.0375 and
b = 1) from work_precision.csv. usage: plot.py OUTPUT_DIR"""
import argparse
import csv
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__.split(" usage:")[0])
ap.add_argument(
    "out",
    metavar="OUTPUT_DIR",
    nargs="?",
    default=".",
    help="the study's output directory, holding work_precision.csv (default: .)",
)
out = ap.parse_args().out
rows = list(csv.DictReader(open(f"{out}/work_precision.csv")))
cases = list(dict.fromkeys(r["case"] for r in rows))
dampings = list(dict.fromkeys(r["damping"] for r in rows))
fig, axes = plt.subplots(
    len(dampings), len(cases), figsize=(4 * len(cases), 3.6 * len(dampings)), squeeze=False
)
markers = {"velocity-verlet": "o", "rk4": "s", "gear5": "^"}
for j, case in enumerate(cases):
    for i, b in enumerate(dampings):
        ax = axes[i][j]
        series = defaultdict(list)
        cvode = None
        for r in rows:
            if r["case"] == case and r["damping"] == b:
                series[r["integrator"]].append(
                    (float(r["seconds"]), float(r["error"]), float(r["dt"]))
                )
                cvode = float(r["cvode_seconds"])
        for name, pts in series.items():
            pts.sort()
            ax.loglog(
                [p[0] for p in pts],
                [max(p[1], 1e-16) for p in pts],
                marker=markers.get(name, "x"),
                label=name,
            )
        if cvode:
            ax.axvline(cvode, color="grey", ls=":", label="CVODE reference time")
        ax.set_title(f"{case}, b = {b}", fontsize=9)
        ax.set_xlabel("run time per solve (s)")
        ax.set_ylabel("max position error at T")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(f"{out}/work_precision.png", dpi=110)
print(f"wrote {out}/work_precision.png")
