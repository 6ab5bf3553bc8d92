"""``robustness show``: a 3-D picture of a scenario, in the world frame.

It draws the object (its faces when it has a shape), the planes of the environment, every
contact with its inward normal and its friction cone (the pyramid of assumption 5, or the
kinetic edge of a contact in actual sliding), the fingers marked by control mode, and, from a
result JSON, the critical disturbance of eq. (33) at the centre of mass. matplotlib is the
optional extra ``plot`` and is imported only here.
"""

from __future__ import annotations

import json
import math

import numpy as np

from . import tolerances
from .errors import InputError
from .plotting import save_figure
from .shapes import geometry
from .shapes.environment import Pose

CONE_EDGES_DRAWN = 16
COLOURS = {"object": "#8fb3d9", "plane": "#9a9a9a", "normal": "#1f5fbf", "cone": "#2e8b57",
           "kinetic": "#c0392b", "position": "#d62728", "force": "#ff8c00", "environment": "#222222",
           "disturbance": "#7b2cbf"}


class MissingMatplotlib(RuntimeError):
    pass


def load_result(path) -> dict:
    """A result JSON written by ``robustness run --json``."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except FileNotFoundError:
        raise InputError("no such file", str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read: {exc}", str(path)) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"not JSON: {exc.msg}", str(path), None, exc.lineno) from None
    if not isinstance(doc, dict) or "status" not in doc:
        raise InputError("not a result of robustness run --json (no status)", str(path))
    crit = doc.get("critical")
    if crit is not None:
        dist = crit.get("disturbance") if isinstance(crit, dict) else None
        if not (isinstance(dist, list) and len(dist) == 6 and all(isinstance(x, (int, float)) for x in dist)):
            raise InputError("expected a list of 6 numbers", str(path), "critical.disturbance")
    return doc


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise MissingMatplotlib("robustness show needs matplotlib: pip install 'robustness-cli[plot]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    return plt, Poly3DCollection


def render(scenario, out, result: dict | None = None, elev: float = 22.0, azim: float = -58.0) -> list:
    """Draw ``scenario`` (and the critical disturbance of ``result``) to the image file ``out``.

    Returns notes for the user (for instance when the result is of another scenario).
    """
    plt, Poly3DCollection = _pyplot()
    obj = scenario.object
    translation = obj.translation if obj.translation is not None else np.zeros(3)
    pose = Pose(obj.rotation, translation)
    body = obj.body
    positions = np.array([c.position for c in scenario.contacts])
    pts = np.vstack([body.vertices, positions]) if body is not None else positions
    size = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))) or 1.0
    arrow = 0.22 * size
    com_w = pose.to_world(obj.center_of_mass)
    notes = []

    fig = plt.figure(figsize=(8.0, 7.0))
    ax = fig.add_subplot(projection="3d")
    world_pts = [pose.to_world(pts)]

    if body is not None:
        faces = [pose.to_world(body.face_vertices(f)) for f in range(len(body.faces))]
        ax.add_collection3d(Poly3DCollection(faces, facecolor=COLOURS["object"], edgecolor="#34495e",
                                             linewidths=1.0, alpha=0.28))
    ax.scatter(*com_w, color="black", marker="x", s=40, label="centre of mass")

    planes = [(np.asarray(q["point"], dtype=float), geometry.unit(q["normal"]), q.get("name", ""))
              for q in scenario.data.get("environment") or []]
    for k, (p0, n, name) in enumerate(planes):
        centre = com_w - ((com_w - p0) @ n) * n
        t1, t2 = geometry.tangent_basis(n)
        h = 0.8 * size
        quad = np.array([centre + h * (a * t1 + b * t2) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        for j, (q0, m, _) in enumerate(planes):  # only the part on the free side of the other planes
            if j != k:
                quad = _clip(quad, q0, m)
        if len(quad) < 3:
            continue
        ax.add_collection3d(Poly3DCollection([quad], facecolor=COLOURS["plane"], edgecolor="#7f7f7f",
                                             linewidths=0.6, alpha=0.15))
        ax.text(*quad[np.argmax(quad @ t1 - quad @ t2)], name, color="#555555", fontsize=8)
        world_pts.append(quad)

    seen = set()
    for c in scenario.contacts:
        p = pose.to_world(c.position)
        n = obj.rotation @ c.normal
        if c.touches == "finger":
            kind = c.mode
            marker = "s" if kind == "position" else "^"
            label = "finger, position mode" if kind == "position" else "finger, force mode"
            ax.scatter(*p, color=COLOURS[kind], marker=marker, s=70, depthshade=False,
                       label=None if kind in seen else label)
            seen.add(kind)
            tag = c.name + (f" ({c.normal_force:g} N)" if kind == "force" and c.normal_force is not None else "")
            ax.text(*(p - 0.6 * arrow * n), tag, color=COLOURS[kind], fontsize=8)
        else:
            ax.scatter(*p, color=COLOURS["environment"], s=14, depthshade=False,
                       label=None if "environment" in seen else "environment contact")
            seen.add("environment")
        ax.quiver(*p, *(arrow * n), color=COLOURS["normal"], linewidth=1.4, arrow_length_ratio=0.25)
        if c.sliding is not None:
            e = obj.rotation @ geometry.kinetic_edge(c.normal, c.sliding, c.friction)
            ax.plot(*np.column_stack([p, p + 0.8 * arrow * e]), color=COLOURS["kinetic"], linewidth=1.6)
            u = obj.rotation @ c.sliding
            ax.quiver(*p, *(0.5 * arrow * u), color=COLOURS["kinetic"], linewidth=1.0, arrow_length_ratio=0.3)
        else:
            t1, t2 = geometry.tangent_basis(c.normal, c.tangent)
            edges = geometry.cone_edges(c.normal, t1, t2, c.friction, CONE_EDGES_DRAWN) @ obj.rotation.T
            tips = p + 0.8 * arrow * edges
            for tip in tips[::2]:
                ax.plot(*np.column_stack([p, tip]), color=COLOURS["cone"], linewidth=0.5, alpha=0.7)
            ring = np.vstack([tips, tips[:1]])
            ax.plot(*ring.T, color=COLOURS["cone"], linewidth=0.7, alpha=0.8)
            world_pts.append(tips)

    title = scenario.name
    if result is not None:
        title += "  robustness " + _value(result)
        crit = result.get("critical")
        rname = (result.get("scenario") or {}).get("name")
        if rname is not None and rname != scenario.name:
            notes.append(f"the result is of scenario {rname!r}, the picture of {scenario.name!r}")
        if crit is not None:
            q = np.asarray(crit["disturbance"], dtype=float)
            f, m = obj.rotation @ q[:3], obj.rotation @ q[3:]
            big = max(np.linalg.norm(f), np.linalg.norm(m))
            if big > 0 and math.isfinite(big):
                scale = 0.5 * size / big
                ax.quiver(*com_w, *(scale * f), color=COLOURS["disturbance"], linewidth=2.6,
                          arrow_length_ratio=0.18, label=f"critical force |f| = {np.linalg.norm(f):.3g}")
                if np.linalg.norm(m) > tolerances.DRAWN_MOMENT * big:
                    ax.quiver(*com_w, *(scale * m), color=COLOURS["disturbance"], linewidth=1.4,
                              linestyle="--", arrow_length_ratio=0.18,
                              label=f"critical moment axis |m| = {np.linalg.norm(m):.3g}")
                world_pts.append(np.array([com_w + scale * f, com_w + scale * m]))
    ax.set_title(title, fontsize=11)

    allp = np.vstack(world_pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) * 1.05
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.view_init(elev=elev, azim=azim)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.8)
    fig.tight_layout()
    try:
        save_figure(fig, out, 110)
    finally:
        plt.close(fig)
    return notes


def _clip(poly, point, normal) -> np.ndarray:
    """The part of a convex polygon with (x - point) . normal >= 0 (Sutherland-Hodgman)."""
    out = []
    d = (poly - point) @ normal
    for i in range(len(poly)):
        j = (i + 1) % len(poly)
        if d[i] >= 0:
            out.append(poly[i])
        if (d[i] >= 0) != (d[j] >= 0):
            out.append(poly[i] + d[i] / (d[i] - d[j]) * (poly[j] - poly[i]))
    return np.array(out).reshape(-1, 3)


def _value(result) -> str:
    status = result.get("status")
    if status == "ok" and isinstance(result.get("robustness"), (int, float)):
        return f"{result['robustness']:.4g}"
    return str(status)
