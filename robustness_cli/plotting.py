"""Plots of sweep CSVs: robustness against the swept parameter, one line per method; with the
lower and upper columns of ``sweep --certify``, the bracket of the minimum over every direction
as a band beside the line.

Several CSVs (for example the paper's model and a refined one) can share one figure: one line
per file and method, each labelled by its file's label.

matplotlib is an optional extra, imported only when a plot is drawn.
"""

from __future__ import annotations

import io
import math
import os
from pathlib import Path

from . import files, tolerances
from .batch import table
from .errors import InputError

INSTALL_HINT = "plotting needs matplotlib: pip install 'robustness-cli[plot]'"

LABELS = {
    "friction": "friction coefficient [-]",
    "object.pose.angle_deg": "tilt angle [deg]",
    "object.mass": "object mass [kg]",
}
Y_LABEL = "robustness [N, R-norm]"
#: the series of sweep --model-check's columns: the paper's model with settings.non_penetration: true
NON_PENETRATION = "non-penetration"
METHOD_NAMES = {"paper": "paper (with static-friction constraints)",
                "no-static-friction": "no static friction (reference [10])",
                NON_PENETRATION: "paper with non-penetration"}
STYLES = {"paper": ("tab:blue", "o", "-"), "no-static-friction": ("tab:orange", "s", "--"),
          NON_PENETRATION: ("tab:green", "v", "-.")}
#: a point of the non-penetration series where it agrees with the paper's: not drawn (a gap)
SAME = "same"
FILE_MARKERS = ("o", "D", "s", "v", "P", "X")


class MissingMatplotlib(InputError):
    """matplotlib is not installed."""

    def __init__(self):
        super().__init__(INSTALL_HINT)

    def __str__(self):
        return INSTALL_HINT


def axis_label(path: str) -> str:
    if path in LABELS:
        return LABELS[path]
    leaf = path.rsplit(".", 1)[-1]
    if leaf.endswith("_deg"):
        return f"{path} [deg]"
    if leaf == "friction":
        return f"{path} (friction coefficient) [-]"
    if leaf == "normal_force":
        return f"{path} (commanded normal force) [N]"
    return path


def _import_pyplot():
    try:
        import matplotlib
    except ImportError:
        raise MissingMatplotlib() from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _number(text):
    """A CSV cell as a number ("inf" included), or None when empty or absent."""
    return float(text) if text else None


def series(path, x=None):
    """Read a sweep CSV into (x column, {label: [(x, value, status, method, (lower, upper)), ...]}),
    in x order; lower and upper are the --certify bracket (None without it).

    One series per method and per combination of the other varying parameters.
    """
    header, rows = table.read_table(path)
    params = table.parameter_columns(header)
    if not params:
        raise InputError("the sweep has no parameter columns", str(path))
    varying = [p for p in params if len({r[p] for r in rows}) > 1]
    if x is None:
        x = (varying or params)[0]
    elif x not in params:
        raise InputError(f"--x: no parameter {x!r} in the sweep (it has {', '.join(params)})", str(path))
    others = [p for p in varying if p != x]
    out = {}
    for r in rows:
        try:
            xv = float(r[x])
        except ValueError:
            raise InputError(f"column {x!r} holds {r[x]!r}, not a number", str(path), None, r["row"] + 2) from None
        rest = "".join(f", {p}={r[p]}" for p in others)
        value = _number(r["robustness"])
        bracket = (_number(r.get("lower")), _number(r.get("upper")))  # with --certify; None without
        out.setdefault(r["method"] + rest, []).append((xv, value, r["status"], r["method"], bracket))
        if r.get("non_penetration_status"):  # sweep --model-check
            other = (xv, _number(r["non_penetration"]), r["non_penetration_status"], NON_PENETRATION,
                     (_number(r.get("non_penetration_lower")), _number(r.get("non_penetration_upper"))),
                     _differs(r))
            out.setdefault(NON_PENETRATION + rest, []).append(other)
    for pts in out.values():
        pts.sort(key=lambda p: p[0])
    for label, pts in out.items():
        if label.startswith(NON_PENETRATION):
            out[label] = _where_it_differs(pts)
    if not rows:
        raise InputError("the sweep has no rows", str(path))
    return x, {k: v for k, v in out.items() if any(p[2] != SAME for p in v)}


def _differs(r) -> bool:
    """Does a row's non-penetration value (or bracket) differ from the paper's (model_check.py)?"""
    if r["non_penetration_status"] != r["status"]:
        return True
    a, b = _number(r["robustness"]), _number(r["non_penetration"])
    if a is not None and b is not None and a != b and abs(a - b) > tolerances.MODEL_DIFFERENCE * max(abs(a), abs(b)):
        return True
    lower, upper = _number(r.get("lower")), _number(r.get("non_penetration_upper"))
    return lower is not None and upper is not None and upper < lower  # the brackets are disjoint


def _where_it_differs(pts) -> list:
    """The non-penetration points where they differ from the paper's and their neighbours (where the
    curve leaves the paper's); the others marked SAME, so that they are not drawn."""
    flags = [p[5] for p in pts]
    keep = [f or (i > 0 and flags[i - 1]) or (i + 1 < len(flags) and flags[i + 1]) for i, f in enumerate(flags)]
    return [p[:5] if k else (p[0], None, SAME, p[3], (None, None)) for p, k in zip(pts, keep, strict=True)]


def combined(csv_paths, x=None, labels=None):
    """Several sweep CSVs as one (x column, {label: points}); each file's lines are prefixed by
    its label ("LABEL: method ..."), by default the file's name when there is more than one."""
    paths = [csv_paths] if isinstance(csv_paths, (str, os.PathLike)) else list(csv_paths)
    if not paths:
        raise InputError("no sweep CSV to plot")
    labels = list(labels or ())
    if labels and len(labels) != len(paths):
        raise InputError(f"--label: {len(labels)} label{'s' if len(labels) != 1 else ''} for "
                         f"{len(paths)} file{'s' if len(paths) != 1 else ''}; give one per file or none")
    if not labels:
        labels = [None] if len(paths) == 1 else [Path(p).stem for p in paths]
    if len(set(labels)) != len(labels):
        raise InputError(f"--label: every file needs its own label, got {', '.join(map(str, labels))}")
    xcol, out = None, {}
    for path, label in zip(paths, labels, strict=True):
        try:
            xcol_here, data = series(path, x if x is not None else xcol)
        except InputError as exc:
            if xcol is not None and x is None and "no parameter" in exc.message:
                raise InputError(f"has no parameter {xcol!r}, the horizontal axis of {paths[0]}", str(path)) from None
            raise
        xcol = xcol or xcol_here
        for name, pts in data.items():
            key = name if label is None else f"{label}: {name}"
            out[key] = [(xv, v, st, m, label, b) for xv, v, st, m, b in pts]
    return xcol, out


def plot(csv_path, out_path, x=None, title=None, dpi=150, labels=None) -> dict:
    """Draw one sweep CSV, or several (a list, one ``labels`` entry per file), into ``out_path``
    (format from its suffix). Returns counts for a message."""
    xcol, data = combined(csv_path, x, labels)
    plt = _import_pyplot()
    sources = list(dict.fromkeys(pts[0][4] for pts in data.values()))  # the files' labels
    fig, ax = plt.subplots(figsize=(6.4, 4.4), layout="constrained")
    finite = [v for pts in data.values() for _, v, s, _, _, _ in pts if s == "ok" and v is not None]
    top = max(finite) if finite else 1.0
    top = top * 1.18 if top > 0 else 1.0
    bottom = min(0.0, min(finite)) if finite else 0.0
    n_unbounded = n_other = n_bands = 0
    for i, (label, pts) in enumerate(data.items()):
        method, file_label = pts[0][3], pts[0][4]
        color, marker, ls = STYLES.get(method, (f"C{i + 2}", "o", "-"))
        if len(data) > len(STYLES) or len(sources) > 1:
            color = f"C{i}"
        if len(sources) > 1:  # one marker per file, so that two models of one method stay apart
            marker = FILE_MARKERS[sources.index(file_label) % len(FILE_MARKERS)]
        rest = label if file_label is None else label[len(file_label) + 2:]
        name = METHOD_NAMES.get(method, method) + rest[len(method):]
        if file_label is not None:
            name = f"{file_label}: {name}"
        xs = [p[0] for p in pts]
        ys = [p[1] if p[2] == "ok" else math.nan for p in pts]
        ax.plot(xs, ys, color=color, marker=marker, markersize=4, linestyle=ls, label=name)
        shown = [p[5][0] is not None and p[5][1] is not None and math.isfinite(p[5][1]) for p in pts]
        band = [(p[0], p[5][0], p[5][1]) for p, s in zip(pts, shown, strict=True) if s]
        if band and method == NON_PENETRATION:  # gaps where it agrees with the paper's
            band = [(p[0], *(p[5] if s else (math.nan, math.nan))) for p, s in zip(pts, shown, strict=True)]
        if band:  # the minimum over every direction lies in it (--certify)
            n_bands += 1
            bx, lo, hi = (list(v) for v in zip(*band, strict=True))
            ax.fill_between(bx, lo, hi, color=color, alpha=0.25, linewidth=0,
                            label=f"{name}: minimum over every direction (certified bracket)")
            ax.plot(bx, lo, color=color, linewidth=0.8, linestyle=":")
        ux = [p[0] for p in pts if p[2] == "unbounded"]
        if ux:
            n_unbounded += len(ux)
            ax.plot(ux, [top] * len(ux), color=color, marker="^", markersize=7, linestyle="none",
                    clip_on=False, label=f"{name}: unbounded (+inf)")
        ox = [p[0] for p in pts if p[2] not in ("ok", "unbounded", SAME)]
        if ox:
            n_other += len(ox)
            ax.plot(ox, [bottom] * len(ox), color=color, marker="x", markersize=7, linestyle="none",
                    clip_on=False, label=f"{name}: no equilibrium / error")
    ax.set_ylim(bottom, top)
    if n_unbounded:
        ax.axhline(top, color="0.6", linewidth=0.8, linestyle=":")
        ax.annotate("▲ unbounded: resists any disturbance (+inf)", xy=(0.01, 0.985), xycoords="axes fraction",
                    ha="left", va="top", fontsize=8, color="0.3")
    ax.set_xlabel(axis_label(xcol))
    ax.set_ylabel(Y_LABEL)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    handles, names = ax.get_legend_handles_labels()
    if len(handles) > 3:  # below the axes, where it hides neither curves nor bands
        fig.set_figheight(fig.get_figheight() + 0.17 * len(handles))
        fig.legend(handles, names, fontsize=8, loc="outside lower center", frameon=False)
    else:
        ax.legend(fontsize=8, loc="best")
    save_figure(fig, out_path, dpi)
    plt.close(fig)
    return {"x": xcol, "series": len(data), "unbounded": n_unbounded, "other": n_other, "bands": n_bands}


def save_figure(fig, out_path, dpi):
    """Render to memory, then write through files.py (a regular file atomically; missing folders
    are created)."""
    out = files.target(out_path, make_folders=True)  # refuse a bad path before rendering
    fmt = Path(out.given).suffix.lstrip(".").lower() or "png"
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format=fmt, dpi=dpi)
    except ValueError as exc:
        raise InputError(f"cannot write this format: {exc}", str(out_path)) from None
    files.write_bytes(out, buf.getvalue(), make_folders=True)
