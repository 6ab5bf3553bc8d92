"""The loops of compiled.py, compiled by numba on first use (and cached next to this file).

Each is the numpy form it names, step for step, one problem (a cell, a direction) at a time.
Imported only where numba is installed (compiled._kernels).
"""

from __future__ import annotations

import numba
import numpy as np

INF = float("inf")
jit = numba.njit(cache=True, nogil=True)


BLOCK = 8  # directions of one pattern that share each load of a facet in ``limited``


@jit
def limited(points, patterns, columns, offsets, inverse, radius, first, plain, tol, atol, rtol):
    """The loop of ``limited``: the pairs grouped by pattern, each facet read once for a block of
    directions."""
    n = len(points)
    z = np.empty(n)
    facet = np.empty(n, dtype=np.int32)
    order = np.argsort(patterns, kind="mergesort")
    at = 0
    while at < n:
        p = patterns[order[at]]
        end = at
        while end < n and patterns[order[end]] == p:
            end += 1
        for block in range(at, end, BLOCK):
            block_values(points, order[block:min(block + BLOCK, end)], columns, offsets, inverse, radius, first[p],
                         first[p + 1], plain[p], tol, atol, rtol, z, facet)
        at = end
    return z, facet


@jit
def most(points, columns, offsets, inverse, radius, first, plain, cap, tol, atol, rtol):
    """The loop of ``most``: the patterns in turn, until one reaches ``cap``."""
    n = len(points)
    out = np.empty(n)
    z = np.empty(n)
    facet = np.empty(n, dtype=np.int32)
    for t in range(n):
        which = np.arange(t, t + 1)
        best = -INF
        for p in range(len(first) - 1):
            if first[p + 1] > first[p]:
                block_values(points, which, columns, offsets, inverse, radius, first[p], first[p + 1], plain[p],
                             tol, atol, rtol, z, facet)
                value = z[t]
            else:
                value = INF  # a pattern with no facet resists every disturbance
            best = max(best, value)
            if best >= cap:
                break
        out[t] = best
    return out


@jit
def block_values(points, which, columns, offsets, inverse, radius, start, stop, plain, tol, atol, rtol, z, facet):
    """z_j and the limiting facet (as resisted.values and FacetPool.limited) of one pattern
    (facets start..stop, ascending in b_f / |u_f|) at the directions points[which], written to
    z[which] and facet[which]. ``plain``: every facet
    has b_f > 0. Once b_f / |u_f| exceeds z_j at every direction of the block, no later facet can
    lower z_j (u_f . l <= |u_f|): they are not read. (Where z_j < 0 the facet given may then
    differ from FacetPool.limited's; it is used only where z_j > 0.)"""
    m = len(which)
    pts = np.empty((m, 6))
    for q in range(m):
        for d in range(6):
            pts[q, d] = points[which[q], d]
    top = np.full(m, -INF)  # the largest gauge
    best = np.zeros(m)  # and of the facets with b_f > 0, with its row
    row = np.full(m, -1)
    hi_neg = np.full(m, INF)
    lo_neg = np.full(m, -INF)
    has_neg = False
    for f in range(start, stop):
        if (f - start) % BLOCK == 0 and radius[f] > 0:  # (every facet with b_f <= 0 is read)
            reach = -INF  # the largest z_j of the block so far (z_j only falls from here)
            for q in range(m):
                h = min(1.0 / top[q] if top[q] > 0 else INF, hi_neg[q])
                if has_neg and not lo_neg[q] <= h + atol + rtol * (abs(h) if h != INF else 0.0):
                    continue  # the ray misses D_j: z_j = -inf whatever follows
                reach = max(reach, h)
            if radius[f] > reach:
                break
        c0, c1, c2 = columns[0, f], columns[1, f], columns[2, f]
        c3, c4, c5 = columns[3, f], columns[4, f], columns[5, f]
        b, inv = offsets[f], inverse[f]
        if b < 0:
            has_neg = True
        for q in range(m):
            v = ((((pts[q, 0] * c0 + pts[q, 1] * c1) + pts[q, 2] * c2) + pts[q, 3] * c3) + pts[q, 4] * c4) \
                + pts[q, 5] * c5
            if plain or b > 0:
                g = v * inv if v > tol else 0.0
                if g > top[q]:
                    top[q] = g
                if g > best[q]:
                    best[q], row[q] = g, f
            elif b == 0:
                if v > tol:  # beyond a facet through the zero disturbance: z_j = 0
                    top[q] = INF
            elif v > tol:
                hi_neg[q] = min(hi_neg[q], b / v)
            elif v < -tol:
                lo_neg[q] = max(lo_neg[q], b / v)
            else:
                lo_neg[q] = INF  # p_f = 0 with b_f < 0: no zeta at all
    for q in range(m):
        h = 1.0 / top[q] if top[q] > 0 else INF
        if has_neg:
            h = min(h, hi_neg[q])
            slack = atol + rtol * (abs(h) if h != INF and h != -INF else 0.0)
            if not lo_neg[q] <= h + slack:
                h = -INF
        z[which[q]] = h
        facet[which[q]] = row[q]


@jit
def lawson_hanson(e, t, start, iterations, ridge, tolerance):
    """The steps of nnls.batched for each problem in turn."""
    n, nrow, m = e.shape
    out = np.zeros((n, m))
    gram = np.empty((m, m))  # of problem s
    c = np.empty(m)
    a = np.empty((m, m))
    b = np.empty(m)
    z = np.empty(m)
    cols = np.empty(m, dtype=np.int64)
    for s in range(n):
        diag, norm = 0.0, 0.0
        for k in range(m):
            for q in range(k, m):
                v = 0.0
                for row in range(nrow):
                    v += e[s, row, k] * e[s, row, q]
                gram[k, q] = v
                gram[q, k] = v
            diag = max(diag, gram[k, k])
            v = 0.0
            for row in range(nrow):
                v += e[s, row, k] * t[s, row]
            c[k] = v
        for row in range(nrow):
            norm += t[s, row] ** 2
        tol = tolerance * np.sqrt(diag) * np.sqrt(norm)
        u = out[s]
        passive = start[s].copy()
        steps = -1 if passive.any() else 0  # a guess is settled first, outside the count
        while steps < iterations:
            if steps >= 0:  # the column of largest gradient enters, while it would lower the residual
                best, j = -INF, -1
                for k in range(m):
                    if not passive[k]:
                        w = c[k]
                        for q in range(m):
                            w -= gram[k, q] * u[q]
                        if w > best:
                            best, j = w, k
                if j < 0 or not best > tol:
                    break
                passive[j] = True
            steps += 1
            for _ in range(m):
                # the least squares solution z on the passive columns, the others held at 0
                p = 0
                top = 0.0 if passive.all() else 1.0  # the diagonal of batched's masked matrix
                for k in range(m):
                    if passive[k]:
                        cols[p] = k
                        p += 1
                        top = max(top, gram[k, k])
                for x in range(p):
                    for y in range(p):
                        a[x, y] = gram[cols[x], cols[y]]
                    a[x, x] += ridge * top
                    b[x] = c[cols[x]]
                for col in range(p):  # Gaussian elimination with partial pivoting
                    piv = col
                    for r in range(col + 1, p):
                        if abs(a[r, col]) > abs(a[piv, col]):
                            piv = r
                    if piv != col:
                        for q in range(p):
                            a[col, q], a[piv, q] = a[piv, q], a[col, q]
                        b[col], b[piv] = b[piv], b[col]
                    for r in range(col + 1, p):
                        f = a[r, col] / a[col, col]
                        for q in range(col, p):
                            a[r, q] -= f * a[col, q]
                        b[r] -= f * b[col]
                for col in range(p - 1, -1, -1):
                    v = b[col]
                    for q in range(col + 1, p):
                        v -= a[col, q] * z[q]
                    z[col] = v / a[col, col]
                blocked = False
                for x in range(p):
                    if not z[x] > 0:
                        blocked = True
                if not blocked:
                    for k in range(m):
                        u[k] = 0.0
                    for x in range(p):
                        u[cols[x]] = z[x]
                    break
                # step back towards u until the first component reaches 0, and drop that column
                alpha, drop, undefined = INF, -1, False
                for x in range(p):
                    if not z[x] > 0:
                        k = cols[x]
                        den = u[k] - z[x]
                        if den == 0.0 and u[k] == 0.0:  # 0 / 0, as numpy's NaN: no step at all
                            if not undefined:
                                undefined, drop = True, k
                            continue
                        ratio = u[k] / den if den != 0.0 else INF
                        if not undefined and (drop < 0 or ratio < alpha):
                            alpha, drop = ratio, k
                if undefined:
                    alpha = 0.0
                elif alpha == INF:
                    alpha = 1.0
                alpha = min(max(alpha, 0.0), 1.0)
                for x in range(p):
                    k = cols[x]
                    v = u[k] + alpha * (z[x] - u[k])
                    if v > 0 and k != drop:
                        u[k] = v
                    else:
                        u[k] = 0.0
                        passive[k] = False
        for k in range(m):
            u[k] = max(u[k], 0.0)
    return out


@jit
def least_distance(vertices, gauges, guess, started, decide, target, slack, rounding, safety, iterations, ridge,
                    tolerance):
    """The loop of ``least_distance``: per cell, A = [V^-T; G V^-T] with unit rows, the guess's
    bound and point (``decide``: whether they may settle the cell against ``target``), the NNLS of
    the dual started from the guess's columns (``started``) and the bound of its answer."""
    n, k = gauges.shape[0], gauges.shape[1]
    m = 6 + k
    lower = np.zeros(n)
    x = np.full((n, 6), np.nan)
    u = np.zeros((n, m))
    lu = np.empty((6, 6))
    dual = np.empty((6, 6))
    piv = np.empty(6, dtype=np.int64)
    a = np.empty((m, 6))
    b = np.empty(m)
    e = np.empty((1, 7, m))
    t = np.zeros((1, 7))
    t[0, 6] = 1.0
    start = np.empty((1, m), dtype=np.bool_)
    point = np.empty(6)
    for i in range(n):
        # LU of V^T with partial pivoting: its determinant, then its inverse (rows: the cone's facets)
        for r in range(6):
            piv[r] = r
            for c in range(6):
                lu[r, c] = vertices[i, c, r]
        det = 1.0
        for col in range(6):
            best = col
            for r in range(col + 1, 6):
                if abs(lu[r, col]) > abs(lu[best, col]):
                    best = r
            if best != col:
                for c in range(6):
                    lu[col, c], lu[best, c] = lu[best, c], lu[col, c]
                piv[col], piv[best] = piv[best], piv[col]
                det = -det
            det *= lu[col, col]
            if lu[col, col] == 0.0:
                break
            for r in range(col + 1, 6):
                lu[r, col] /= lu[col, col]
                for c in range(col + 1, 6):
                    lu[r, c] -= lu[r, col] * lu[col, c]
        if not abs(det) > 0:
            continue  # a degenerate cell: bounded by 0 (still valid)
        for c in range(6):  # column c of the inverse: L U y = P e_c
            for r in range(6):
                v = 1.0 if piv[r] == c else 0.0
                for q in range(r):
                    v -= lu[r, q] * dual[q, c]
                dual[r, c] = v
            for r in range(5, -1, -1):
                v = dual[r, c]
                for q in range(r + 1, 6):
                    v -= lu[r, q] * dual[q, c]
                dual[r, c] = v / lu[r, r]
        for r in range(6):
            for d in range(6):
                a[r, d] = dual[r, d]
            b[r] = 0.0
        for j in range(k):
            for d in range(6):
                v = 0.0
                for q in range(6):
                    v += gauges[i, j, q] * dual[q, d]
                a[6 + j, d] = v
            b[6 + j] = 1.0
        for r in range(m):
            norm = 0.0
            for d in range(6):
                norm += a[r, d] ** 2
            norm = np.sqrt(norm)
            if norm > 0:
                for d in range(6):
                    a[r, d] /= norm
                b[r] /= norm
        if decide:
            lo = dual_bound(a, b, guess[i], point, rounding, safety)
            finite, ok, size = True, True, 0.0
            for d in range(6):
                finite = finite and np.isfinite(point[d])
                size += point[d] ** 2
            if finite:
                for r in range(m):
                    v = 0.0
                    for d in range(6):
                        v += a[r, d] * point[d]
                    if not v >= b[r] - slack:
                        ok = False
            if (finite and ok and np.sqrt(size) < target) or lo >= target:
                lower[i] = lo
                for d in range(6):
                    x[i, d] = point[d]
                for r in range(m):
                    u[i, r] = guess[i, r]
                continue
        for r in range(m):
            for d in range(6):
                e[0, d, r] = a[r, d]
            e[0, 6, r] = b[r]
            start[0, r] = started and guess[i, r] > 0
        w = lawson_hanson(e, t, start, iterations, ridge, tolerance)
        for r in range(m):
            u[i, r] = w[0, r]
        lower[i] = dual_bound(a, b, u[i], point, rounding, safety)
        for d in range(6):
            x[i, d] = point[d]
    return lower, x, u


@jit
def dual_bound(a, b, w, point, rounding, safety):
    """tiling._dual_bound for one cell: the bound of dual weights w, its primal point into ``point``."""
    num, total = 0.0, 0.0
    for r in range(len(b)):
        num += b[r] * w[r]
        total += w[r]
    den = 0.0
    for d in range(6):
        g = 0.0
        for r in range(len(b)):
            g += a[r, d] * w[r]
        point[d] = g / (1.0 - num) if 1.0 - num != 0.0 else (np.nan if g == 0.0 else np.copysign(INF, g))
        den += g * g
    den = np.sqrt(den) + rounding * total
    if den > 0:
        lower = num / den
    else:
        lower = INF if num > 0 else 0.0
    return max(lower * (1.0 - safety), 0.0)


@jit
def joint_rows(gauge, cells):
    """The loop of ``joint_rows``: per cell, the usable patterns' best at each vertex and best
    least value (the first of equals, as numpy's argmax), and their gauges."""
    n, patterns = len(cells), gauge.shape[1]
    g = np.zeros((n, 7, 6))
    some = np.zeros(n, dtype=np.bool_)
    unbounded = np.zeros(n, dtype=np.bool_)
    pick = np.zeros(7, dtype=np.int64)
    for i in range(n):
        top = np.full(7, -INF)
        for k in range(7):
            pick[k] = 0
        for p in range(patterns):
            least = INF
            for k in range(6):
                v = gauge[cells[i, k], p]
                if not v > 0.0:  # NaN included
                    least = -INF
                    break
                least = min(least, v)
            if least == -INF:
                continue
            some[i] = True
            for k in range(6):
                v = gauge[cells[i, k], p]
                if v > top[k]:
                    top[k], pick[k] = v, p
            if least > top[6]:
                top[6], pick[6] = least, p
        if not some[i]:
            continue
        for j in range(7):
            everywhere = True
            for k in range(6):
                v = gauge[cells[i, k], pick[j]]
                g[i, j, k] = 0.0 if v == INF else 1.0 / v
                everywhere = everywhere and v == INF
            if everywhere:
                unbounded[i] = True
    return g, some, unbounded


@jit
def cliff_cuts(points, gauge, cells, lower, length, cliffs, first, eps, edge_ratio,
                fraction):
    """The loop of ``cliff_cuts``: per cell, the promising pattern of greatest least positive
    value, and the crossing of one of its cliffs with the longest edge long enough, away from
    its ends (the first of equals, edges and cliffs in Bracket._cliffs's order)."""
    k, patterns = len(cells), gauge.shape[1]
    edge = np.full(k, -1)
    where = np.zeros(k)
    ia = np.empty(15, dtype=np.int64)
    ib = np.empty(15, dtype=np.int64)
    e = 0
    for a in range(6):
        for b in range(a + 1, 6):
            ia[e], ib[e] = a, b
            e += 1
    for i in range(k):
        best, score = -1, -INF
        for p in range(patterns):
            least, most, everywhere = INF, -INF, True
            for v in range(6):
                z = gauge[cells[i, v], p]
                if z > 0:
                    least = min(least, z)
                    most = max(most, z)
                else:  # NaN included
                    everywhere = False
            if not everywhere and most > lower[i] and least > score:
                best, score = p, least
        if best < 0 or first[best + 1] == first[best]:
            continue
        longest = 0.0
        for e in range(15):
            longest = max(longest, length[i, e])
        top = 0.0
        for e in range(15):
            if not length[i, e] >= edge_ratio * longest:
                continue
            for c in range(first[best], first[best + 1]):
                sa, sb = 0.0, 0.0
                for d in range(6):
                    sa += points[i, ia[e], d] * cliffs[c, d]
                    sb += points[i, ib[e], d] * cliffs[c, d]
                if not ((sa > eps and sb < -eps) or (sa < -eps and sb > eps)):
                    continue
                frac = sa / (sa - sb)
                if fraction < frac < 1.0 - fraction and length[i, e] > top:
                    top, edge[i], where[i] = length[i, e], e, frac
    return edge, where
