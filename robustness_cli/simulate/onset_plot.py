"""``simulate -o onset.png``: the object's displacement and rotation against time at 0.95 and
1.05 of the onset along the first critical direction (matplotlib, the extra ``plot``)."""

from __future__ import annotations

from ..errors import InputError
from ..plotting import save_figure
from . import constants

INSTALL_HINT = "simulate -o needs matplotlib: pip install 'robustness-cli[plot]'"


def pyplot():
    try:
        import matplotlib
    except ImportError:
        raise InputError(INSTALL_HINT) from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def render(report, out_path, dpi: int = 150) -> None:
    """Two panels: the largest displacement of a point of the object (in units of its size), which
    the onset is judged by, and its rotation (degrees) against time, one line per factor of the onset."""
    plt = pyplot()
    first = next((d for d in report.directions if d.label == "critical"), None)
    if not report.traces or first is None:
        raise InputError("-o: nothing to draw: no critical direction with a positive onset")
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    styles = {0.95: ("tab:blue", "-"), 1.05: ("tab:red", "--")}
    for factor, trace in sorted(report.traces.items()):
        colour, line = styles.get(factor, ("k", ":"))
        label = f"{factor:g} x onset ({factor * first.onset.value:.4g})"
        ax1.plot(trace["time"], [x / report.size for x in trace["displacement"]], color=colour, ls=line, label=label)
        ax2.plot(trace["time"], trace["rotation_deg"], color=colour, ls=line, label=label)
    p = report.protocol
    for ax in (ax1, ax2):
        ax.axvline(p.ramp, color="0.6", lw=0.8)
        ax.set_xlabel("time since the disturbance began [s]")
        ax.grid(alpha=0.3)
    ax1.axhline(constants.MOTION_TOL, color="0.3", lw=0.8, ls=":", label="motion tolerance")
    ax1.set_ylabel("largest point displacement / object size")
    ax2.set_ylabel("rotation [deg]")
    ax1.legend(fontsize=8)
    fig.suptitle(f"{report.scenario.name}: just below and above the simulated onset along {first.id} (critical, "
                 f"found by {', '.join(first.found_by)})", fontsize=10)
    try:
        save_figure(fig, out_path, dpi)
    finally:
        plt.close(fig)
