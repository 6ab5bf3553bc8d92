"""Scenarios of growing size for the scaling table: boxes on a floor against walls, with denser
face contacts, and fingers."""

from __future__ import annotations


def _grid(axis, side, k):
    """k x k points on the face x_axis = side * 1 of the cube [-1, 1]^3 (vertices when k = 2)."""
    vals = [-1 + 2 * i / (k - 1) for i in range(k)]
    pts = []
    for a in vals:
        for b in vals:
            p = [a, b]
            p.insert(axis, side)
            pts.append(p)
    return pts


def _face(name, axis, side, k, centroid=True):
    normal = [0, 0, 0]
    normal[axis] = -side
    pts = _grid(axis, side, k)
    if centroid and k == 2:
        c = [0.0, 0.0]
        c.insert(axis, side)
        pts.append(c)
    return [{"name": f"{name}{i + 1}", "position": p, "world_normal": normal} for i, p in enumerate(pts)]


#: contacts -> (faces as (name, axis, side, grid), in words)
LAYOUTS = {
    5: ([("floor", 2, -1, 2)], "floor 2 x 2 + centroid"),
    10: ([("floor", 2, -1, 2), ("wall", 0, 1, 2)], "floor, wall 2 x 2 + centroid"),
    15: ([("floor", 2, -1, 2), ("wall", 0, 1, 2), ("side", 1, 1, 2)], "floor, two walls 2 x 2 + centroid"),
    20: ([("floor", 2, -1, 3), ("wall", 0, 1, 2), ("side", 1, 1, 2)],
         "floor 3 x 3, two walls 2 x 2 + centroid, 1 finger"),
    30: ([("floor", 2, -1, 3), ("wall", 0, 1, 3), ("side", 1, 1, 3)], "floor, two walls 3 x 3, 3 fingers"),
    40: ([("floor", 2, -1, 4), ("wall", 0, 1, 4), ("side", 1, 1, 2)],
         "floor, wall 4 x 4, wall 2 x 2 + centroid, 3 fingers"),
    50: ([("floor", 2, -1, 4), ("wall", 0, 1, 4), ("side", 1, 1, 4)], "floor, two walls 4 x 4, 2 fingers"),
    69: ([("floor", 2, -1, 5), ("wall", 0, 1, 5), ("side", 1, 1, 4)], "floor, wall 5 x 5, wall 4 x 4, 3 fingers"),
    100: ([("floor", 2, -1, 6), ("wall", 0, 1, 6), ("side", 1, 1, 5)], "floor, wall 6 x 6, wall 5 x 5, 3 fingers"),
}


FINGERS = [([-1, 0.2, 0.5], [1, 0, 0]), ([-1, -0.4, 0.3], [1, 0, 0]), ([0.3, -1, 0.6], [0, 1, 0])]


def _fingers(count: int) -> list:
    """Force fingers (5 N) on the faces x = -1 and y = -1, opposite the walls."""
    return [{"name": f"finger{i + 1}", "position": p, "normal": n, "touches": "finger", "mode": "force",
             "normal_force": 5.0} for i, (p, n) in enumerate(FINGERS[:count])]


def box_scenario(contacts: int, friction: float = 0.8) -> dict:
    """A 2 x 2 x 2 cube of mass 1 with ``contacts`` point contacts (one of LAYOUTS)."""
    cs = []
    for name, axis, side, k in LAYOUTS[contacts][0]:
        cs += _face(name, axis, side, k)
    cs += _fingers(max(0, contacts - len(cs)))
    return {"name": f"box-{contacts}", "object": {"box": [2, 2, 2], "mass": 1},
            "friction": friction, "contacts": cs[:contacts]}


def corner_box(grids, centroids: bool = False, fingers: int = 3, friction: float = 0.8) -> dict:
    """The same cube against the floor and the two walls with grids (floor, wall, side) of k x k
    contacts (and the centroid of a 2 x 2 face, with ``centroids``), and ``fingers`` fingers."""
    cs = []
    for (name, axis, side), k in zip([("floor", 2, -1), ("wall", 0, 1), ("side", 1, 1)], grids, strict=True):
        cs += _face(name, axis, side, k, centroid=centroids)
    cs += _fingers(fingers)
    return {"name": f"corner-box-{len(cs)}", "object": {"box": [2, 2, 2], "mass": 1}, "friction": friction,
            "contacts": cs}
