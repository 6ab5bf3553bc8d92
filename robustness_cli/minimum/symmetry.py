"""The scene's sign-change symmetries (mirrors, half-turns), and the part of the sphere a bracket must tile.

A sign change S = diag(s), s in {-1, 1}^3, of the object frame through the centre of mass (a
mirror, a half-turn about an axis, or the point reflection) is a symmetry of a contact model when
it maps every contact onto a contact of the same kind: lever arm, normal, cone edges, sign lines
(each onto a line of the image, up to its sign), joint directions, friction, mode and commanded
force; and when it fixes the known wrench and commutes with the scaling factor U of eq. (23).

Twists (v, w) map to (S v, det(S) S w) and wrenches (f, m) to (S f, det(S) S m), so every
pattern of eq. (28) maps onto a pattern (contact velocities map by S) and LP (34) of a pattern
along d onto that of its image along T d, T = diag(S, det(S) S). On the sphere of eq. (35)
z(T l) = z(l), T being diagonal in l as in d (T commutes with U). The symmetries form a group
of sign vectors in l; for pivot coordinates K of its generators (over GF(2)) every orbit meets
{l : l_k >= 0 for k in K}, so the minimum over that part of the sphere is the minimum over all
of it. The first tiling's cells lie in orthants, so that part is a union of them.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .. import tolerances
from ..contact_model import ContactModel
from ..patterns import FREE
from ..tolerances import values_equal

AXES = "xyz"


@dataclass(frozen=True, eq=False)
class Symmetry:
    """A sign change of the object frame that maps the scene onto itself: contact i onto
    ``contacts[i]``, pattern code c there onto ``codes[i, c + 1]`` (FREE onto FREE)."""

    signs: np.ndarray  # s (3,)
    contacts: np.ndarray  # (M,)
    codes: np.ndarray  # (M, 2 + 2p)

    def image(self, pattern) -> tuple:
        """The pattern the symmetry maps ``pattern`` (codes per contact) onto."""
        return tuple(int(c) for c in self.images(np.asarray(pattern, dtype=np.int64)[None])[0])

    def images(self, codes) -> np.ndarray:
        """The images of the patterns that are the rows of ``codes`` (P, M)."""
        codes = np.asarray(codes, dtype=np.int64)
        out = np.empty_like(codes)
        out[:, self.contacts] = self.codes[np.arange(codes.shape[1])[None, :], codes + 1]
        return out


def symmetries(model: ContactModel) -> list[Symmetry]:
    """The sign changes other than the identity that are symmetries of the model: mirrors first,
    then half-turns, then the point reflection."""
    if not model.size:
        return []
    signs = sorted((s for s in itertools.product((1, -1), repeat=3) if s != (1, 1, 1)),
                   key=lambda s: (s.count(-1), [k for k in range(3) if s[k] < 0]))
    found = (_maps_onto_itself(model, np.array(s, dtype=float)) for s in signs)
    return [f for f in found if f is not None]


def confirmed(found, result, patterns=None) -> list[Symmetry]:
    """The symmetries of ``found`` that the result and its patterns agree with: the list of
    ``patterns`` (the maximal ones, when given) maps onto itself, and wherever a direction of the
    result's set and its image are both exact their values are equal (checks of the scene's data
    against what was computed from it; a symmetry that fails them is not used)."""
    dirs = np.asarray(result.model.directions, dtype=float)
    values, exact = np.asarray(result.direction_values, dtype=float), np.asarray(result.direction_exact, dtype=bool)
    unit = result.value_unit
    codes = None if patterns is None else np.array(patterns, dtype=np.int64).reshape(len(patterns), result.model.size)
    listed = None if codes is None else set(_rows(codes))
    kept = []
    for s in found:
        if listed is not None and not listed.issuperset(_rows(s.images(codes))):
            continue  # (the images are as many as the patterns: a symmetry is one to one)
        image = dirs * in_l(s)[None, :]
        match = np.abs(image[:, None, :] - dirs[None, :, :]).max(axis=2) <= tolerances.SYMMETRY
        if all(values_equal(float(values[i]), float(values[k]), unit)
               for i, k in zip(*np.nonzero(match), strict=True) if exact[i] and exact[k]):
            kept.append(s)
    # a group: each symmetry in turn, with its products with those taken, where all of them were kept
    signs = {tuple(s.signs) for s in kept} | {(1.0, 1.0, 1.0)}
    group = {(1.0, 1.0, 1.0)}
    for s in kept:
        grown = _with_products(group, s.signs)
        if grown <= signs:
            group = grown
    return [s for s in kept if tuple(s.signs) in group]


def _with_products(group: set, signs) -> set:
    """A set of sign vectors (tuples) with their products with ``signs`` added."""
    return group | {tuple(np.asarray(signs) * np.array(g)) for g in group}


def _rows(codes) -> list:
    """The rows of a (P, M) array of pattern codes as bytes, to compare as sets."""
    small = np.ascontiguousarray(codes, dtype=np.int8)
    return small.view(np.dtype((np.void, small.shape[1]))).ravel().tolist() if small.shape[1] else [b""] * len(small)


def pattern_images(found, patterns):
    """key -> [(the key of each image, the symmetry's signs in l)] for keys indexing ``patterns``
    (a list of maximal patterns closed under ``found``, or None: the relaxed pattern alone, which
    every symmetry maps onto itself)."""
    if not found or patterns is None:
        return lambda key: ()
    index = {p: k for k, p in enumerate(patterns)}

    def images(key):
        if key == "relaxed":
            return ()
        return [(index[s.image(patterns[key])], in_l(s)) for s in found]
    return images


def in_l(s) -> np.ndarray:
    """The sign vector (6,) of a symmetry (or of its s) on the sphere of eq. (35): (s, det(s) s)."""
    s = np.asarray(getattr(s, "signs", s), dtype=float)
    return np.concatenate([s, np.prod(s) * s])


def name(s) -> str:
    """'mirror x' (the plane x = 0), 'half-turn about z' or 'point reflection'."""
    s = getattr(s, "signs", s)
    flipped = [AXES[k] for k in range(3) if s[k] < 0]
    if len(flipped) == 1:
        return f"mirror {flipped[0]}"
    if len(flipped) == 2:
        return f"half-turn about {AXES[[k for k in range(3) if s[k] > 0][0]]}"
    return "point reflection"


def half_spaces(signs) -> tuple[int, ...]:
    """Coordinates K of l such that each orbit of the group of sign vectors ``signs`` (6,) meets
    {l_k >= 0, k in K}: the pivots of the group's -1 patterns, row-reduced over GF(2)."""
    rows = [int(sum(1 << k for k in range(6) if t[k] < 0)) for t in signs]
    pivots = []
    basis = []  # (pivot, row) pairs, each row without the earlier pivots
    for r in rows:
        for p, b in basis:
            if r >> p & 1:
                r ^= b
        if r:
            p = (r & -r).bit_length() - 1  # the lowest set coordinate
            basis = [(q, b ^ r if b >> p & 1 else b) for q, b in basis]
            basis.append((p, r))
            pivots.append(p)
    return tuple(sorted(pivots))


def distinct_images(directions, found, coordinates) -> np.ndarray:
    """The images of ``directions`` (rows) in {l_k >= 0, k in coordinates} under the group of
    ``found`` (those ``half_spaces`` gave the coordinates of), each once, in order of first
    appearance: one direction per orbit."""
    if not coordinates:
        return directions
    group = {(1.0,) * 6}
    for s in found:
        group = _with_products(group, in_l(s))
    by_part = {tuple(np.array(g)[list(coordinates)] > 0): np.array(g) for g in group}  # one per sign pattern on K
    signs = np.array([by_part[tuple(row)] for row in (directions[:, list(coordinates)] >= 0)])
    images = directions * signs
    _, first = np.unique(images, axis=0, return_index=True)
    return images[np.sort(first)]


def cells_in(dirs, cells, coordinates) -> np.ndarray:
    """The cells whose every vertex has l_k >= 0 at the given coordinates."""
    if not coordinates:
        return cells
    keep = np.all(dirs[cells][:, :, list(coordinates)] >= -tolerances.SYMMETRY, axis=(1, 2))
    return cells[keep]


def _maps_onto_itself(model: ContactModel, s: np.ndarray) -> Symmetry | None:
    tol = tolerances.SYMMETRY
    t = np.diag(in_l(s))
    u = model.scaling_factor
    if np.max(np.abs(u @ t - t @ u)) > tol * max(1.0, float(np.max(np.abs(u)))):
        return None
    q = model.q_known
    if np.max(np.abs(t @ q - q), initial=0.0) > tol * max(1.0, float(np.max(np.abs(q), initial=0.0))):
        return None
    candidates = _candidates(model, s)  # (M, M): j may be the image of i
    taken = np.zeros(model.size, dtype=bool)
    contacts = np.zeros(model.size, dtype=np.int64)
    codes = np.zeros((model.size, 2 + len(model.sectors)), dtype=np.int64)
    for i in range(model.size):
        for j in np.flatnonzero(candidates[i] & ~taken):
            mapped = _same_contact(model, i, int(j), s)
            if mapped is not None:
                taken[j], contacts[i], codes[i] = True, j, mapped
                break
        else:
            return None
    return Symmetry(s, contacts, codes)


def _candidates(model: ContactModel, s) -> np.ndarray:
    """(M, M): contact j has the kind, friction, commanded force, normal and lever arm of the
    image of contact i."""
    tol = tolerances.SYMMETRY
    length = max(1.0, float(np.max(np.abs(model.lever), initial=0.0)))

    def near(a, b, scale=1.0):
        return np.max(np.abs(a[:, None] - b[None, :]).reshape(len(a), len(b), -1), axis=2) <= tol * scale

    kind = (model.sliding[:, None] == model.sliding[None, :]) & (model.force_mode[:, None] == model.force_mode[None, :])
    force = max(1.0, float(np.max(np.abs(model.commanded_force), initial=0.0)))
    ok = kind & near(model.commanded_force, model.commanded_force, force)
    if model.friction is not None:
        ok &= near(model.friction, model.friction, max(1.0, float(np.max(model.friction, initial=0.0))))
    return ok & near(s * model.normal, model.normal) & near(s * model.lever, model.lever, length)


def _same_contact(model: ContactModel, i: int, j: int, s):
    """The image at contact j of each pattern code at contact i (FREE, 0, the sectors) when the
    cone edges, sign lines, sectors and joint directions of j are those of the image of i under
    S = diag(s) (a candidate of _candidates); else None."""
    if not _same_rows(s * model.edges[i], model.edges[j], signed=False):
        return None
    if not _same_rows(s * model.lines[i], model.lines[j], signed=True):
        return None
    if not _same_span(s[:, None] * model.jacobian[i], model.jacobian[j]):
        return None
    return _sectors_map(model, i, j, s)


def _same_rows(a, b, signed: bool) -> bool:
    """Is every row of a a row of b (up to its sign when ``signed``), one for one? (The rows of
    each are distinct: cone edges, sign lines.)"""
    if a.shape != b.shape:
        return False
    gap = np.abs(a[:, None, :] - b[None, :, :]).max(axis=2)
    if signed:
        gap = np.minimum(gap, np.abs(a[:, None, :] + b[None, :, :]).max(axis=2))
    match = gap <= tolerances.SYMMETRY
    return bool(np.all(match.sum(axis=1) == 1) and np.all(match.sum(axis=0) == 1))


def _sectors_map(model: ContactModel, i: int, j: int, s):
    """The codes of contact j that the codes FREE, 0, 1 .. 2p of contact i map onto (a sector's
    sign vector against j's lines), or None where a sector maps onto none."""
    along = (s * model.lines[i]) @ model.lines[j].T  # +-1 where line k of i maps onto line m of j
    sectors = {tuple(int(x) for x in v): c for c, v in enumerate(model.sectors, start=1)}
    out = [FREE, 0]
    for signs in model.sectors:
        image = [0] * len(signs)
        for k, sign in enumerate(signs):
            m = int(np.argmax(np.abs(along[k])))
            image[m] = int(sign * np.sign(along[k, m]))
        if tuple(image) not in sectors:
            return None
        out.append(sectors[tuple(image)])
    return np.array(out, dtype=np.int64)


def _same_span(a, b) -> bool:
    """Do the columns of a and b span the same subspace (both none included)?"""
    if a.shape[1] == 0 or b.shape[1] == 0:
        return a.shape[1] == b.shape[1] or (not np.any(a) and not np.any(b))
    rank = np.linalg.matrix_rank
    ra, rb = rank(a, tol=tolerances.SYMMETRY), rank(b, tol=tolerances.SYMMETRY)
    return ra == rb == rank(np.hstack([a, b]), tol=tolerances.SYMMETRY)
