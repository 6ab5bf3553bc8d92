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
}


def box_scenario(contacts: int, friction: float = 0.8) -> dict:
    """A 2 x 2 x 2 cube of mass 1 with ``contacts`` point contacts (one of LAYOUTS)."""
    cs = []
    for name, axis, side, k in LAYOUTS[contacts][0]:
        cs += _face(name, axis, side, k)
    fingers = contacts - len(cs)
    finger_spots = [([-1, 0.2, 0.5], [1, 0, 0], "force"), ([-1, -0.4, 0.3], [1, 0, 0], "force"),
                    ([0.3, -1, 0.6], [0, 1, 0], "force")]
    for i in range(max(0, fingers)):
        p, n, mode = finger_spots[i]
        c = {"name": f"finger{i + 1}", "position": p, "normal": n, "touches": "finger", "mode": mode}
        if mode == "force":
            c["normal_force"] = 5.0
        cs.append(c)
    return {"name": f"box-{contacts}", "object": {"box": [2, 2, 2], "mass": 1},
            "friction": friction, "contacts": cs[:contacts]}
