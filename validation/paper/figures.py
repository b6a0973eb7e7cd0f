"""Plot helpers shared by the paper study's figures (report.py, protocol_cost.py, plot_run.py):
log axes labelled at decades or at given ticks, a message instead of an empty panel, which fits
are worth drawing, and saving. Axis labels carry their units: stresses in ε/σ², rates u/L_y in
1/τ, time in τ, strain in L_y."""
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullFormatter  # noqa: E402

RATE, STRESS = "u / L_y (1/τ)", "Σ (ε/σ²)"


def log_axes(ax, xlabel, ylabel, title, legend=8, ylog=True, xticks=None):
    """Log axes; x labelled at the decades, or at `xticks` (the sizes N0) when given; y as
    matplotlib labels a log axis (minor ticks too when it spans less than a decade)."""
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
        value is not None and math.isfinite(value) and math.isfinite(se) and se < 0.5 * abs(value)
    )


def save(fig, directory, name):
    fig.tight_layout()
    fig.savefig(os.path.join(directory, name), dpi=120)
    plt.close(fig)
