"""``robustness plot HISTORY.csv``: how an optimization went, from its history (history.py).

Left, the convergence: the objective of every evaluation and the best so far, against the
evaluations. Right, for one or two varied paths, the sampled landscape: the objective against the
varied value (one path), or the points sampled in the plane of the two paths coloured by their
objective (two paths). Points without an equilibrium or refused by the scenario are crosses at the
bottom (one path) or grey crosses (two); evaluations that stopped early below the best (their
objective is only an upper bound) are hollow. The best point is a star. Needs matplotlib (the
plot extra), imported only when a figure is drawn.
"""

from __future__ import annotations

import math

from .. import plotting
from ..errors import InputError
from . import history as history_mod
from .objective import ABOUT


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise plotting.MissingMatplotlib() from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_history(path, out_path, x=None, title=None, dpi=150) -> dict:
    """Draw the history CSV at ``path`` into ``out_path``; ``x``: the varied path on the horizontal
    axis of the landscape (default the first). Returns counts for a message."""
    paths, rows = history_mod.read(path)
    if not rows:
        raise InputError("the history has no rows", str(path))
    if x is not None and x not in paths:
        raise InputError(f"--x: no varied path {x!r} in the history (it has {', '.join(paths)})", str(path))
    name = rows[0]["objective_name"]
    plt = _pyplot()
    landscape = len(paths) in (1, 2)
    fig, axes = plt.subplots(1, 2 if landscape else 1, figsize=(11 if landscape else 6.4, 4.4),
                             layout="constrained", squeeze=False)
    best_row = _convergence(axes[0][0], rows, name)
    if landscape:
        xp = x or paths[0]
        others = [p for p in paths if p != xp]
        if others:
            _plane(fig, axes[0][1], rows, xp, others[0], best_row)
        else:
            _line(axes[0][1], rows, xp, best_row, name)
    if title:
        fig.suptitle(title)
    plotting.save_figure(fig, out_path, dpi)
    plt.close(fig)
    return {"evaluations": len(rows), "paths": paths, "landscape": landscape,
            "best": None if best_row is None else best_row["objective"]}


def _valued(rows):
    return [r for r in rows if r["objective"] is not None and math.isfinite(r["objective"])]


def _best(rows):
    best = None
    for r in rows:
        if r["objective"] is not None and r["exact"] == "yes" and (best is None or r["objective"] > best["objective"]):
            best = r
    return best


def _convergence(ax, rows, name):
    ev = [r["evaluation"] for r in rows]
    running, best = [], None
    for r in rows:
        if r["objective"] is not None and r["exact"] == "yes" and (best is None or r["objective"] > best):
            best = r["objective"]
        running.append(math.nan if best is None or not math.isfinite(best) else best)
    vals = _valued(rows)
    exact = [r for r in vals if r["exact"] == "yes"]
    early = [r for r in vals if r["exact"] != "yes"]
    ax.plot([r["evaluation"] for r in exact], [r["objective"] for r in exact], "o", color="tab:blue",
            markersize=3, alpha=0.5, label="evaluation")
    if early:
        ax.plot([r["evaluation"] for r in early], [r["objective"] for r in early], "o", markerfacecolor="none",
                color="tab:blue", markersize=3, alpha=0.4, label="stopped early below the best (at most)")
    ax.step(ev, running, where="post", color="tab:red", linewidth=1.6, label="best so far")
    none = [r for r in rows if r["objective"] is None]
    low = min([0.0] + [r["objective"] for r in vals])
    if none:
        ax.plot([r["evaluation"] for r in none], [low] * len(none), "x", color="0.5", markersize=4,
                clip_on=False, label="no equilibrium / refused")
    out = _best(rows)
    ax.set_xlabel("evaluation")
    ax.set_ylabel(f"objective ({name})")
    ax.set_title(f"convergence: {ABOUT.get(name, name)}", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return out


def _line(ax, rows, xp, best, name):
    vals = sorted(_valued(rows), key=lambda r: r[xp])
    exact = [r for r in vals if r["exact"] == "yes"]
    early = [r for r in vals if r["exact"] != "yes"]
    ax.plot([r[xp] for r in exact], [r["objective"] for r in exact], "o", color="tab:blue", markersize=4,
            label="evaluation")
    if early:
        ax.plot([r[xp] for r in early], [r["objective"] for r in early], "o", markerfacecolor="none",
                color="tab:blue", markersize=4, label="stopped early (at most)")
    none = [r for r in rows if r["objective"] is None]
    low = min([0.0] + [r["objective"] for r in vals])
    if none:
        ax.plot([r[xp] for r in none], [low] * len(none), "x", color="0.5", markersize=5, clip_on=False,
                label="no equilibrium / refused")
    if best is not None:
        ax.plot([best[xp]], [best["objective"]], "*", color="tab:red", markersize=14, label="best")
    ax.set_xlabel(plotting.axis_label(xp))
    ax.set_ylabel(f"objective ({name})")
    ax.set_title("sampled landscape", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")


def _plane(fig, ax, rows, xp, yp, best):
    vals = _valued(rows)
    exact = [r for r in vals if r["exact"] == "yes"]
    early = [r for r in vals if r["exact"] != "yes"]
    none = [r for r in rows if r["objective"] is None]
    if none:
        ax.plot([r[xp] for r in none], [r[yp] for r in none], "x", color="0.6", markersize=4,
                label="no equilibrium / refused")
    span = [r["objective"] for r in vals] or [0.0, 1.0]
    lo, hi = min(span), max(span)
    if early:
        ax.scatter([r[xp] for r in early], [r[yp] for r in early], s=14, facecolors="none",
                   edgecolors=[_color(v, lo, hi) for v in (r["objective"] for r in early)],
                   linewidths=0.8, label="stopped early (at most)")
    sc = ax.scatter([r[xp] for r in exact], [r[yp] for r in exact], c=[r["objective"] for r in exact],
                    cmap="viridis", vmin=lo, vmax=hi, s=16, label="evaluation")
    fig.colorbar(sc, ax=ax, label="objective")
    if best is not None:
        ax.plot([best[xp]], [best[yp]], "*", color="tab:red", markeredgecolor="k", markersize=15, label="best")
    ax.set_xlabel(plotting.axis_label(xp))
    ax.set_ylabel(plotting.axis_label(yp))
    ax.set_title("sampled landscape", fontsize=10)
    ax.legend(fontsize=8, loc="lower left")


def _color(v, lo, hi):
    import matplotlib

    return matplotlib.colormaps["viridis"]((v - lo) / (hi - lo) if hi > lo else 0.5)
