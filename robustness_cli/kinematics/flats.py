"""Maximal virtual-sliding patterns by linear algebra alone (kinematics.maximal_by_flats).

The velocity forms are given per contact: its normal velocity n_i . u_i and its p line velocities
e_ik . u_i, each linear in the virtual motion x = (V, theta_dot). A pattern (B, S) is realised at
x when n_i . u_i = 0 and e_ik . u_i has sign s_ik for i in B (eq. 28); the maximal patterns are
the maximal ones among those realised anywhere (the paper's model) or anywhere in the cone C+ of
motions with n_j . u_j >= 0 at every contact not in virtual sliding (non-penetration).

Both enumerations run on arrays: the flats (or faces) of one dimension together, the cells of
the arrangements of one size and rank together (arrangements.essential_cells).
"""

from __future__ import annotations

import numpy as np

from .. import limits, tolerances
from ..errors import ScenarioTooLarge
from ..tolerances import RANK_TOL
from . import arrangements


def free_normals(forms, theta_cols, rows_per_contact: int):
    """Forms without the joint columns that only move a finger along its normal (a finger in
    force mode): its normal velocity is then free, so its normal form is set to zero.

    Returns the reduced forms and a bool per contact: was its normal freed this way."""
    forms = np.array(forms, dtype=float)
    keep = np.ones(forms.shape[1], dtype=bool)
    freed = np.zeros(len(theta_cols), dtype=bool)
    for i, cols in enumerate(theta_cols):
        if not len(cols):
            continue
        block = forms[rows_per_contact * i: rows_per_contact * (i + 1)][:, cols]
        along_normal = np.abs(block[0]).max()
        if along_normal > tolerances.ZERO_LENGTH and np.abs(block[1:]).max(initial=0.0) <= RANK_TOL * along_normal:
            forms[rows_per_contact * i] = 0.0
            keep[cols] = False
            freed[i] = True
    return forms[:, keep], freed


class SectorCodes:
    """Pattern codes 1..2p of the strict sign vectors against p lines (``sectors``, code c is
    ``sectors[c - 1]``), looked up by number: bit k set where s_k = +1."""

    def __init__(self, sectors):
        keys = np.array([sum(1 << k for k, sk in enumerate(sg) if sk > 0) for sg in sectors], dtype=np.int64)
        order = np.argsort(keys)
        self.keys, self.codes = keys[order], (order + 1).astype(np.int16)

    def __getitem__(self, bits):
        return self.codes[np.searchsorted(self.keys, bits)]


def too_large(count: int, what: str, hint: str):
    """Raise errors.ScenarioTooLarge: ``count`` of ``what`` passed limits.MAX_PATTERNS."""
    raise ScenarioTooLarge(f"scenario too large for the limit: more than {limits.MAX_PATTERNS:,} {what} "
                           f"(limits.MAX_PATTERNS; {count:,} reached); {hint}")


def _too_large(count: int, hint: str):
    too_large(count, "maximal virtual-sliding patterns", hint)


class EnumerationBudget(ScenarioTooLarge):
    """An enumeration given a budget of cells (limits.ENUMERATION_CELLS) spent it: the scene has
    too many patterns to list them all (the fast search then searches without listing them)."""


def _packed(mask) -> np.ndarray:
    """Boolean rows (n, m) as one void key per row."""
    b = np.packbits(mask, axis=1)
    b = np.concatenate([b, np.zeros((len(b), 1), dtype=np.uint8)], axis=1)  # (a key for no columns too)
    return np.ascontiguousarray(b).view(np.dtype((np.void, b.shape[1]))).reshape(-1)


class _Patterns:
    """Maximal patterns collected flat by flat, each flat with its sort key."""

    def __init__(self, eligible_count: int, hint: str):
        self.codes, self.flat_of, self.keys = [], [], []
        self.count = 0
        self.flats = 0
        self.hint = hint
        self.eligible_count = eligible_count

    def add(self, codes, flat_local, keys) -> None:
        """``codes`` (c, E) of cells in order, ``flat_local`` (c,) their flat in ``keys`` (f, E)."""
        self.count += len(codes)
        if self.count > limits.MAX_PATTERNS:
            _too_large(self.count, self.hint)
        if len(codes):
            self.codes.append(codes)
            self.flat_of.append(flat_local + self.flats)
        self.keys.append(keys)
        self.flats += len(keys)

    def ordered(self) -> np.ndarray:
        """Flats by (how many contacts' normals vanish, which: the lowest first), cells in order."""
        if not self.codes:
            return np.zeros((0, self.eligible_count), dtype=np.int16)
        keys = np.concatenate(self.keys)
        flat_order = np.lexsort([~keys[:, j] for j in range(keys.shape[1] - 1, -1, -1)] + [keys.sum(axis=1)])
        rank = np.empty(len(keys), dtype=np.intp)
        rank[flat_order] = np.arange(len(keys))
        codes = np.concatenate(self.codes)
        return codes[np.argsort(rank[np.concatenate(self.flat_of)], kind="stable")]


def paper_maximal(normals, lines, freed, code_of, hint: str, budget: int | None = None):
    """Maximal patterns of the paper's model; ``normals`` (E, D) and ``lines`` (p, E, D) are the
    forms of the contacts not in actual sliding. Returns (codes (P, E), cells examined); past
    ``budget`` cells examined, EnumerationBudget.

    P is maximal exactly when (i) B is every contact whose normal velocity vanishes on L_B (the
    motions with zero normal velocity on B) and whose line velocities do not, (ii) S is the sign
    vector of an open cell of B's line velocities on L_B, and (iii) no other contact k whose line
    velocities do not vanish on L_B and ker n_k has a normal velocity taking both signs on that
    cell. The flats L_B are visited from R^D down, one normal hyperplane at a time; every such
    flat has a parent of one dimension more that is itself some L_B' (drop one contact of a basis
    of B's normals), so only those are kept.
    """
    e, dim = normals.shape
    n_scale = np.maximum(np.linalg.norm(normals, axis=1), tolerances.ZERO_LENGTH)
    line_scale = np.maximum(np.linalg.norm(lines, axis=2), tolerances.ZERO_LENGTH)  # (p, E)
    found = _Patterns(e, hint)
    visited = 0
    bases = np.eye(dim)[None]
    vanish = (np.einsum("ed,ed->e", normals, normals) <= (RANK_TOL * n_scale) ** 2)[None]
    while len(bases):
        children = []
        for start in range(0, len(bases), limits.BLOCK_FLATS):
            q, z = bases[start: start + limits.BLOCK_FLATS], vanish[start: start + limits.BLOCK_FLATS]
            g = np.einsum("ed,fdk->fek", normals, q)
            on = np.einsum("ped,fdk->fpek", lines, q)
            slide = z & (np.einsum("fpek,fpek->fpe", on, on) > (RANK_TOL * line_scale) ** 2).all(axis=1)
            if q.shape[2] > 1:
                cut, kids = _children(g, on, z, slide, normals, line_scale)
                children.append((kids[0], kids[1] + start, kids[2]))
            else:  # a line: no flat below it has a sliding contact, and no normal splits its half-lines
                cut = np.zeros(z.shape, dtype=bool)
                children.append((np.zeros((0, e), dtype=bool), np.zeros(0, dtype=np.intp), np.zeros((0, 1))))
            codes, flat_of, seen = _flat_cells(g, on, slide, cut, code_of)
            visited += seen
            if budget is not None and visited > budget:
                raise EnumerationBudget(f"more than {budget:,} cells of the velocity arrangement "
                                        "(limits.ENUMERATION_CELLS)")
            # flats are ordered as in the unreduced forms: a freed normal counts as vanishing
            # where its contact slides
            found.add(codes, flat_of, (z & ~freed) | (slide & freed))
        zc = np.concatenate([c[0] for c in children])
        parent = np.concatenate([c[1] for c in children])
        uh = np.concatenate([c[2] for c in children])
        _, first = np.unique(_packed(zc), return_index=True)
        first = np.sort(first)
        if len(first):
            bases = np.einsum("fdk,fkj->fdj", bases[parent[first]], arrangements.complements(uh[first]))
        else:
            bases = np.zeros((0, dim, max(bases.shape[2] - 1, 0)))
        vanish = zc[first]
    return found.ordered(), visited


def _children(g, on, z, slide, normals, line_scale):
    """The flats one dimension lower (one per hyperplane cut by the normals not vanishing here)
    that are L_B of their own sliding contacts, and the contacts that may join a cell here.

    Returns (cut (F, E), (vanishing masks, parent, unit normal in the flat's coordinates))."""
    f, e, d = g.shape
    outside = ~z
    norm = np.sqrt(np.einsum("fek,fek->fe", g, g))
    u = np.where(outside[..., None], g / np.where(outside, norm, 1.0)[..., None], 0.0)
    gram = u @ np.ascontiguousarray(u.transpose(0, 2, 1))
    np.abs(gram, out=gram)
    parallel = gram >= 1.0 - RANK_TOL  # |cos| of two unit forms: within RANK_TOL of 1
    parallel &= outside[:, None, :]
    first = np.argmax(parallel, axis=2)
    cf, cj = np.nonzero(outside & (first == np.arange(e)[None, :]))
    cut = np.zeros((f, e), dtype=bool)
    none = (np.zeros((0, e), dtype=bool), np.zeros(0, dtype=np.intp), np.zeros((0, d)))
    if not len(cf):
        return cut, none
    # one child H per hyperplane; its members are the contacts whose normals vanish on H
    child_of = np.full((f, e), -1, dtype=np.intp)
    child_of[cf, cj] = np.arange(len(cf))
    fo, me = np.nonzero(outside)
    mc = child_of[fo, first[fo, me]]
    uh = u[cf, cj]
    # a member whose lines survive on its hyperplane may join a cell here
    res = on - np.einsum("fpek,fek->fpe", on, u)[..., None] * u[:, None]
    own = (np.einsum("fpek,fpek->fpe", res, res) > (RANK_TOL * line_scale) ** 2).all(axis=1)  # (F, E)
    alive = own[fo, me]
    cut[fo[alive], me[alive]] = True
    gained = np.zeros((len(cf), e), dtype=bool)
    gained[mc[alive], me[alive]] = True
    members = np.zeros((len(cf), e), dtype=bool)
    members[mc, me] = True
    cand = np.flatnonzero(gained.any(axis=1))  # else H is not the flat of its sliding contacts
    if not len(cand):
        return cut, none
    zc = z[cf[cand]] | members[cand]
    _, once = np.unique(_packed(zc), return_index=True)
    once = np.sort(once)
    cand, zc = cand[once], zc[once]
    # the contacts sliding here whose lines die on H
    sc_, se = np.nonzero(slide[cf[cand]])
    kept = _alive_on(on[cf[cand][sc_], :, se, :], uh[cand][sc_], line_scale[:, se].T)
    sliding = gained[cand]
    sliding[sc_[kept], se[kept]] = True
    lost = np.zeros(len(cand), dtype=bool)
    lost[sc_[~kept]] = True
    ok = np.ones(len(cand), dtype=bool)
    if lost.any():
        # is H still the flat of the contacts sliding on it?
        at = np.flatnonzero(lost)
        sc = sliding[at]
        count = sc.sum(axis=1)
        pick = np.argsort(~sc, axis=1, kind="stable")[:, : int(count.max())]  # the sliding contacts first
        rows = normals[pick] * (np.arange(pick.shape[1])[None, :] < count[:, None])[..., None]
        s = np.linalg.svd(rows, compute_uv=False)
        rank = (s > s[:, :1] * np.maximum(count, normals.shape[1])[:, None] * np.finfo(float).eps).sum(axis=1)
        ok[at] = rank == normals.shape[1] - d + 1
    return cut, (zc[ok], cf[cand[ok]], uh[cand[ok]])


def _alive_on(vec, u, scale) -> np.ndarray:
    """(n,) bool: do all line forms ``vec`` (n, p, d) survive on the hyperplane orthogonal to the
    unit ``u`` (n, d) (relative to ``scale`` (n, p))?"""
    res = vec - np.einsum("npk,nk->np", vec, u)[..., None] * u[:, None, :]
    return (np.einsum("npk,npk->np", res, res) > (RANK_TOL * scale) ** 2).all(axis=1)


def _flat_cells(g, on, slide, cut, code_of):
    """The maximal patterns of a block of flats: cells of the sliding contacts' line forms not
    split by a cut normal. Returns (codes (c, E), flat of each, cells examined)."""
    f, p, e, d = on.shape
    counts = slide.sum(axis=1)
    out_codes, out_flat = [], []
    visited = 0
    bit = (1 << np.arange(p)).astype(np.int64)
    for k in np.unique(counts):
        fl = np.flatnonzero(counts == k)
        if k == 0:  # R^D itself: one cell, split by any cut normal
            ok = fl[~cut[fl].any(axis=1)]
            visited += len(ok)
            out_codes.append(np.zeros((len(ok), e), dtype=np.int16))
            out_flat.append(ok)
            continue
        si = np.nonzero(slide[fl])[1].reshape(len(fl), k)
        tf = on[fl[:, None], :, si].reshape(len(fl), k * p, d)  # contact by contact, line by line
        if d == 1:  # a line: its two half-lines, which no cut normal splits (the first form's negative first)
            signs = np.sign(tf[:, :, 0]).astype(np.int8) * -np.sign(tf[:, :1, 0]).astype(np.int8)
            codes = code_of[((np.stack([signs, -signs], axis=1).reshape(2 * len(fl), k, p) > 0) * bit).sum(axis=2)]
            pats = np.zeros((2 * len(fl), e), dtype=np.int16)
            pats[np.arange(2 * len(fl))[:, None], np.repeat(si, 2, axis=0)] = codes
            out_codes.append(pats)
            out_flat.append(np.repeat(fl, 2))
            visited += 2 * len(fl)
            continue
        _, s, vt = np.linalg.svd(tf)
        rank = (s > RANK_TOL * np.maximum(1.0, s[:, :1])).sum(axis=1)
        basis = vt * (np.arange(d)[None, :] < rank[:, None])[..., None]  # rows beyond the rank zeroed
        cg, cm = _gather(g[fl], cut[fl])
        off = cg - np.einsum("fer,frd->fed", np.einsum("fed,frd->fer", cg, basis), basis)
        # a cut normal that varies along the lineality takes both signs on every cell
        skip = (np.einsum("fed,fed->fe", off, off) > RANK_TOL ** 2 * np.einsum("fed,fed->fe", cg, cg)).any(axis=1)
        live = np.flatnonzero(~skip)
        if not len(live):
            continue
        unit = tf[live] / np.linalg.norm(tf[live], axis=2)[..., None]
        first, head, sign_of = arrangements.parallel_classes(unit)
        position = np.take_along_axis(np.cumsum(head, axis=1) - 1, first, axis=1)  # its class, 0..h'-1
        distinct = head.sum(axis=1)
        for hh, r in sorted(set(zip(distinct.tolist(), rank[live].tolist(), strict=True))):
            group = np.flatnonzero((distinct == hh) & (rank[live] == r))
            for part in np.array_split(group, -(-len(group) // 256)):
                flats = live[part]
                reps = np.nonzero(head[part])[1].reshape(len(part), hh)
                br = vt[flats, :r, :]
                forms = np.einsum("mhd,mrd->mhr", np.take_along_axis(unit[part], reps[..., None], axis=1), br)
                cells = arrangements.essential_cells(forms)
                visited += len(cells)
                kept = np.flatnonzero(~_split(cells, cg[flats], br))
                pc = cells.problem[kept]
                full = sign_of[part][pc] * np.take_along_axis(cells.signs[kept], position[part][pc], axis=1)
                codes = code_of[((full.reshape(len(kept), k, p) > 0) * bit).sum(axis=2)]
                pats = np.zeros((len(kept), e), dtype=np.int16)
                pats[np.arange(len(kept))[:, None], si[flats][pc]] = codes
                out_codes.append(pats)
                out_flat.append(fl[flats][pc])
    if not out_codes:
        return np.zeros((0, e), dtype=np.int16), np.zeros(0, dtype=np.intp), visited
    codes, flat_of = np.concatenate(out_codes), np.concatenate(out_flat)
    order = np.argsort(flat_of, kind="stable")
    return codes[order], flat_of[order], visited


def _gather(forms, mask):
    """The rows of ``forms`` (m, E, d) that ``mask`` (m, E) selects, first, padded with zero rows
    to the widest selection: (m, c, d), and which are real (m, c)."""
    count = mask.sum(axis=1)
    pick = np.argsort(~mask, axis=1, kind="stable")[:, : int(count.max(initial=0))]
    valid = np.arange(pick.shape[1])[None, :] < count[:, None]
    return np.take_along_axis(forms, pick[..., None], axis=1) * valid[..., None], valid


def _split(cells, cut_forms, basis) -> np.ndarray:
    """(cells,) bool: does a cut normal take both signs on a cell (at two of its extreme rays)?
    ``cut_forms`` (m, c, d) are each flat's cut normals (zero rows pad), ``basis`` (m, r, d)
    each flat's essential coordinates."""
    if cut_forms.shape[1] == 0 or not len(cells):
        return np.zeros(len(cells), dtype=bool)
    forms = np.einsum("mcd,mrd->mcr", cut_forms, basis)
    tol = RANK_TOL * np.sqrt(np.einsum("mcr,mcr->mc", forms, forms))
    ray_problem = np.zeros(len(cells.rays), dtype=np.intp)
    ray_problem[cells.ray_of] = cells.problem[cells.cell_of]
    vals = np.einsum("xr,xcr->xc", cells.rays, forms[ray_problem])
    tol = tol[ray_problem]
    return arrangements.split_by_signs(vals > tol, vals < -tol, cells)


# -- non-penetration: faces of the cone C+ = {x : n_j . u_j >= 0 for every contact j} --------

def cone_rays(a):
    """Extreme rays (n, D), unit, and an orthonormal basis (D, l) of the lineality space of
    the cone {x : a x >= 0} (rows of ``a``), by double description: one inequality at a time,
    a new ray between every two adjacent rays it separates."""
    dim = a.shape[1]
    norms = np.linalg.norm(a, axis=1)
    rows = a[norms > tolerances.ZERO_LENGTH] / norms[norms > tolerances.ZERO_LENGTH][:, None]
    space, lineality = arrangements.orthonormal_rows(rows)
    w = space.shape[1]
    if w == 0:
        return np.zeros((0, dim)), lineality
    a_w = rows @ space  # the pointed part, in R^w
    picked = []
    for i in range(len(a_w)):  # w independent rows: a simplicial cone to start from
        if np.linalg.matrix_rank(a_w[picked + [i]], tol=RANK_TOL) == len(picked) + 1:
            picked.append(i)
        if len(picked) == w:
            break
    rays = np.linalg.inv(a_w[picked]).T
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    done = list(picked)
    for i in range(len(a_w)):
        if i in picked:
            continue
        v = rays @ a_w[i]
        pos, neg = v > RANK_TOL, v < -RANK_TOL
        if neg.any():
            new = []
            if pos.any():
                tight = np.abs(rays @ a_w[done].T) <= RANK_TOL  # (rays, rows so far)
                p_idx, n_idx = np.flatnonzero(pos), np.flatnonzero(neg)
                pi, ni = np.nonzero((tight[p_idx][:, None, :] & tight[n_idx][None, :, :]).sum(axis=2) >= w - 2)
                pi, ni = p_idx[pi], n_idx[ni]
                adjacent = np.zeros(len(pi), dtype=bool)
                for s in range(0, len(pi), 256):
                    common = tight[pi[s: s + 256]] & tight[ni[s: s + 256]]  # (pairs, rows)
                    # adjacent when no third ray is tight on every row both are tight on
                    holds = ~(common[:, None, :] & ~tight[None, :, :]).any(axis=2)
                    adjacent[s: s + 256] = holds.sum(axis=1) == 2
                pi, ni = pi[adjacent], ni[adjacent]
                new = v[pi, None] * rays[ni] - v[ni, None] * rays[pi]
                new /= np.linalg.norm(new, axis=1, keepdims=True)
            rays = np.concatenate([rays[~neg], np.reshape(new, (-1, w))])
        done.append(i)
    return rays @ space.T, lineality


def nonpenetrating_maximal(normals_all, eligible, lines, code_of, hint: str):
    """Maximal patterns with non-penetration; ``normals_all`` (M, D) are every contact's normal
    forms, ``lines`` (p, E, D) the line forms of the contacts not in actual sliding (indices
    ``eligible``). Returns (codes (P, E), cells examined).

    A pattern (B, S) is realised at x in C+ when B's normals vanish there and S is the sign of
    B's lines (eq. 28 with n_j . u_j >= 0 off B). The patterns realised on the relative interior
    of a face G of C+ with all its sliding contacts, slide(G), are the open cells of slide(G)'s
    lines in the span of G that meet that interior: the cells of those lines and G's facet
    normals with every facet normal positive. Each maximal pattern lives on the face
    C+ ∩ L_B, which is such a face with slide(G) = B; G is reached from a face of one dimension
    more (or more) of the same kind through one normal of B, so only those faces are visited. A
    cell's pattern is maximal when no other contact k can join it: k joins exactly when on the
    face F of the cell's closure where n_k = 0 no line of B and no line of k vanishes everywhere
    (the closure is in C+, so n_k >= 0 on it and F is a face), which its extreme rays decide.
    """
    m, dim = normals_all.shape
    p, e, _ = lines.shape
    rays, lineality = cone_rays(normals_all)
    n_scale = np.maximum(np.linalg.norm(normals_all, axis=1), tolerances.ZERO_LENGTH)
    line_scale = np.maximum(np.linalg.norm(lines, axis=2), tolerances.ZERO_LENGTH)  # (p, E)
    on_plane = np.abs(rays @ normals_all.T) <= RANK_TOL * n_scale[None, :]  # (rays, M)
    el_on = on_plane[:, eligible]
    line_on_rays = np.abs(np.einsum("ped,nd->pen", lines, rays)) > RANK_TOL * line_scale[..., None]
    line_on_lineality = np.linalg.norm(lines @ lineality, axis=2) > RANK_TOL * line_scale  # (p, E)
    joins_lineality = line_on_lineality.all(axis=0)  # contacts whose lines all vary along C+'s lineality

    def describe(faces):
        """(vanishing (F, M), sliding (F, E)) of faces given by their rays (F, n)."""
        off = faces.astype(float) @ (~on_plane).astype(float) > 0
        z = ~off
        alive = line_on_lineality[None] | (np.einsum("fn,pen->fpe", faces.astype(float),
                                                     line_on_rays.astype(float)) > 0)
        return z, z[:, eligible] & alive.all(axis=1)

    found_codes, visited, held = [], 0, 0
    level = np.ones((1, len(rays)), dtype=bool)  # C+ itself
    seen = {_packed(level)[0].tobytes()}
    while len(level):
        z, slide = describe(level)
        for start in range(0, len(level), limits.BLOCK_FLATS):
            block = range(start, min(start + limits.BLOCK_FLATS, len(level)))
            setups = [(f, _face_forms(level[f], z[f], slide[f], rays, lineality, normals_all, lines, on_plane,
                                      joins_lineality)) for f in block]
            setups = [(f, s) for f, s in setups if s is not None]
            for (f, setup), cells in zip(setups, arrangements.arrangements([s[2] for _, s in setups]), strict=True):
                codes, examined = _face_cells(z[f], setup, cells, normals_all, eligible, lines, code_of)
                visited += examined
                found_codes.append(codes)
                held += len(codes)
                if held > limits.MAX_PATTERNS:
                    _too_large(held, hint)
        # children: the face where one more normal of a contact not in actual sliding vanishes
        fi, bi = np.nonzero(~z[:, eligible])
        kids = level[fi] & el_on[:, bi].T
        if not len(kids):
            break
        kz, ks = describe(kids)
        ok = ks[np.arange(len(kids)), bi]  # the contact itself slides there
        # and the face is the one its sliding contacts' normals cut out
        cut_out = ~(ks.astype(float) @ (~el_on).T.astype(float) > 0)
        ok &= (cut_out == kids).all(axis=1)
        kids = kids[ok]
        keys = _packed(kids)
        _, first = np.unique(keys, return_index=True)
        first = np.sort([i for i in first if keys[i].tobytes() not in seen])
        seen.update(keys[i].tobytes() for i in first)
        level = kids[first] if len(first) else np.zeros((0, len(rays)), dtype=bool)
    codes = np.concatenate(found_codes) if found_codes else np.zeros((0, e), dtype=np.int16)
    # in the order of the depth-first search: contact by contact, codes 1, 2, ..., then 0
    rank = np.where(codes == 0, np.iinfo(np.int16).max, codes)
    return codes[np.lexsort([rank[:, j] for j in range(e - 1, -1, -1)])] if len(codes) else codes, visited


def _face_forms(face, z, slide, rays, lineality, normals_all, lines, on_plane, joins_lineality):
    """A face's span (D, d), its sliding contacts, and the forms whose cells it needs: their
    lines, then the normals of its facets (the largest faces G ∩ ker n_j, one contact j each).

    None when no cell can be maximal: when B's lines take on the lineality Λ of C+ every value
    they take on the face, every cell meets Λ, where every normal vanishes; a contact whose
    lines all vary along Λ then joins every cell there."""
    p = lines.shape[0]
    span = arrangements.orthonormal_rows(np.vstack([lineality.T, rays[face]]))[0]
    sl = np.flatnonzero(slide)
    slide_forms = (lines[:, sl] @ span).transpose(1, 0, 2).reshape(p * len(sl), span.shape[1])
    if (joins_lineality & ~slide).any():
        on_lineality = (lines[:, sl] @ lineality).transpose(1, 0, 2).reshape(p * len(sl), lineality.shape[1])
        if arrangements.row_space(on_lineality).shape[1] == arrangements.row_space(slide_forms).shape[1]:
            return None
    outside = np.flatnonzero(~z)
    sub = face[None, :] & on_plane[:, outside].T  # (outside, rays)
    _, first = np.unique(_packed(sub), return_index=True)
    first = np.sort(first)
    distinct = sub[first]
    inside = (distinct[:, None, :] & ~distinct[None, :, :]).any(axis=2)  # a has a ray b lacks
    facets = outside[first[~(~inside & inside.T).any(axis=1)]]  # not strictly inside another
    return span, sl, np.vstack([slide_forms, normals_all[facets] @ span])


def _face_cells(z, setup, cells, normals_all, eligible, lines, code_of):
    """The maximal patterns of one face (see nonpenetrating_maximal) from the cells of its forms:
    (codes (c, E), cells examined)."""
    p, e, dim = lines.shape
    span, sl, forms = setup
    h1 = p * len(sl)
    slide_forms = forms[:h1]
    candidate = np.flatnonzero((cells.signs[:, h1:] > 0).all(axis=1))
    if not len(candidate):
        return np.zeros((0, e), dtype=np.int16), 0
    # can another contact k (not in actual sliding, normal not vanishing on G) join a cell?
    joins = np.zeros(len(cells), dtype=bool)
    ks = np.flatnonzero(~z[eligible])
    inc = np.flatnonzero(np.isin(cells.cell_of, candidate))  # incidences come in order of cell
    if len(ks) and len(inc):  # (a cell without extreme rays is the whole span: G = the lineality, ks empty)
        cell_of, ray_of = cells.cell_of[inc], cells.ray_of[inc]
        starts = np.flatnonzero(np.r_[True, cell_of[1:] != cell_of[:-1]])
        rays = cells.rays
        nk = normals_all[eligible[ks]] @ span  # (k, d)
        at_zero = (np.abs(rays @ nk.T) <= RANK_TOL * np.linalg.norm(nk, axis=1)[None, :])[ray_of]  # (K, k)
        # per ray, as bits: which lines of B, and which lines of each k, do not vanish there
        slide_bits = _bits(np.abs(rays @ slide_forms.T) > RANK_TOL * np.linalg.norm(slide_forms, axis=1)[None, :])
        mk = np.einsum("pkd,dj->kpj", lines[:, ks], span)  # (k, p, d)
        mk_scale = np.maximum(np.linalg.norm(lines[:, ks], axis=2).T, tolerances.ZERO_LENGTH)  # (k, p)
        k_bits = _bits(np.abs(np.einsum("xd,kpd->xkp", rays, mk)) > RANK_TOL * mk_scale[None])  # (R, k)
        rs = cells.rowspace
        off = mk - np.einsum("kpr,dr->kpd", np.einsum("kpd,dr->kpr", mk, rs), rs)
        on_lin = _bits(np.linalg.norm(off, axis=2) > RANK_TOL * mk_scale)  # (k,): alive on the lineality
        # on the face where n_k = 0: the union over its rays of the lines that do not vanish
        a = np.bitwise_or.reduceat(np.where(at_zero[..., None], slide_bits[ray_of][:, None, :], np.uint64(0)),
                                   starts, axis=0)  # (cells, k, words)
        b = np.bitwise_or.reduceat(np.where(at_zero[..., None], k_bits[ray_of], np.uint64(0)), starts, axis=0)
        b |= on_lin[None]
        every_a = (a == _bits(np.ones(h1, dtype=bool))[None, None]).all(axis=2)
        every_b = (b == _bits(np.ones(p, dtype=bool))[None, None]).all(axis=2)
        joins[cell_of[starts]] = (every_a & every_b).any(axis=1)
    kept = candidate[~joins[candidate]]
    signs = cells.signs[kept, :h1].reshape(len(kept), len(sl), p)
    bit = (1 << np.arange(p)).astype(np.int64)
    out = np.zeros((len(kept), e), dtype=np.int16)
    out[:, sl] = code_of[((signs > 0) * bit).sum(axis=2)]
    return out, len(candidate)


def _bits(flags) -> np.ndarray:
    """Boolean flags (..., q) as 64-bit words (..., ceil(q / 64)), bit j of word w for flag 64 w + j
    (one zero word for q = 0)."""
    q = flags.shape[-1]
    words = max(1, -(-q // 64))
    padded = np.zeros(flags.shape[:-1] + (64 * words,), dtype=bool)
    padded[..., :q] = flags
    weights = np.left_shift(np.uint64(1), np.arange(64, dtype=np.uint64))
    chunks = padded.reshape(flags.shape[:-1] + (words, 64))
    return np.bitwise_or.reduce(np.where(chunks, weights, np.uint64(0)), axis=-1)
