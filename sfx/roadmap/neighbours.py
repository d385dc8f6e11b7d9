"""Exact k-nearest neighbours in the roadmap's metric: vantage-point trees, kept dynamic
by the logarithmic method.

The metric (:func:`sfx.roadmap.cspace.distance`, the displacement bound in metres) is a
true metric for every model (sums and maxima of Euclidean norms and of the SO(3) angle),
so a vantage-point tree (Yianilos 1993) prunes with the triangle inequality alone, with
no embedding: a subtree whose points lie at distance <= mu (inside) or >= mu (outside)
from its vantage point v cannot hold a point nearer to the query q than
``|d(q, v) - mu|``. Rotations weigh as much as positions here (R times the angle), which
defeats grids over the positions.

Dynamic (Bentley and Saxe 1980): level l holds either nothing or a tree of at most
``B 2^l`` nodes, and new nodes wait in a buffer of ``B``; a full buffer and the levels
below the first empty one are merged into it (a binary counter), so each node is
rebuilt O(log n) times. A query searches the buffer and every level. A merge drops the
nodes above the roadmap's energy limit (they can no longer be an edge's end).

State, all arrays: ``ids``/``mu`` (the levels' node ids and split radii, level l at offset
``B (2^l - 1)``), ``sizes`` (nodes in each level), ``buf`` (the buffer's node ids) and
``vs = [buffer count, B]``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sfx.roadmap.cspace import metric_distance, metric_of

LEAF = 2
"""Ranges of at most this many nodes are scanned, not split (measured on the hook's
roadmap: 2 takes 30 us a query, 8 takes 49 us, 32 takes 79 us: a vantage point's distance
stops early at its bound, a scanned node's only at the k-th distance)."""
LEVELS = 40


def new_state(capacity: int, bucket: int = 64) -> tuple[np.ndarray, ...]:
    """Empty neighbour structure for up to ``capacity`` nodes: (ids, mu, sizes, buf, vs)."""
    size = 2 * capacity + bucket
    return (np.empty(size, np.int64), np.empty(size), np.zeros(LEVELS, np.int64),
            np.empty(bucket, np.int64), np.array([0, bucket], np.int64))


def grow_state(state: tuple[np.ndarray, ...], capacity: int) -> tuple[np.ndarray, ...]:
    """The structure with room for ``capacity`` nodes (the levels keep their offsets)."""
    ids, mu, sizes, buf, vs = state
    size = 2 * capacity + int(vs[1])
    if size <= len(ids):
        return state
    ids2, mu2 = np.empty(size, np.int64), np.empty(size)
    ids2[:len(ids)], mu2[:len(mu)] = ids, mu
    return ids2, mu2, sizes, buf, vs


@njit(cache=True)
def _pick_vantage(X, ids, a, b, ci, cf, jw) -> None:
    """Move to ``a`` the candidate (of 4, at fixed strides) whose distances to 16 others
    spread most: vantage points far out in the set split it better (Yianilos 1993)."""
    n = b - a
    if n < 64:
        return
    ng, gs, qi, R, wlo, whi = metric_of(ci, cf)
    best, best_var = a, -1.0
    for c in range(4):
        i = a + (c * n) // 4
        m1 = m2 = 0.0
        for r in range(16):
            j = a + (r * n + n // 32 + 1) // 16
            d = metric_distance(X[ids[i]], X[ids[j]], math.inf, ng, gs, qi, R, wlo, whi, jw,
                                True)
            m1 += d
            m2 += d * d
        var = m2 / 16.0 - (m1 / 16.0) ** 2
        if var > best_var:
            best, best_var = i, var
    ids[a], ids[best] = ids[best], ids[a]


@njit(cache=True)
def _build(X, ids, mu, lo, hi, ci, cf, jw, dist) -> None:
    """Make ``ids[lo:hi]`` a vantage-point tree (implicit: range [a, b) has its vantage
    point at a, the inside at [a + 1, m) and the outside at [m, b),
    m = a + 1 + (b - a - 1) // 2, and ``mu[a]`` the split radius; -1 marks a leaf)."""
    ng, gs, qi, R, wlo, whi = metric_of(ci, cf)
    stack = np.empty((2 * 64, 2), np.int64)
    top = 0
    stack[0, 0], stack[0, 1] = lo, hi
    top = 1
    while top > 0:
        top -= 1
        a, b = stack[top, 0], stack[top, 1]
        if b - a <= LEAF:
            mu[a] = -1.0
            continue
        _pick_vantage(X, ids, a, b, ci, cf, jw)
        v = X[ids[a]]
        for r in range(a + 1, b):
            dist[r - a - 1] = metric_distance(v, X[ids[r]], math.inf, ng, gs, qi, R, wlo, whi,
                                              jw, True)
        order = np.argsort(dist[:b - a - 1], kind="mergesort")
        tmp = ids[a + 1:b].copy()
        for r in range(b - a - 1):
            ids[a + 1 + r] = tmp[order[r]]
        m = a + 1 + (b - a - 1) // 2
        mu[a] = dist[order[m - a - 1]]
        stack[top, 0], stack[top, 1] = a + 1, m
        stack[top + 1, 0], stack[top + 1, 1] = m, b
        top += 2


@njit(cache=True)
def insert(X, i, ids, mu, sizes, buf, vs, ci, cf, jw, dist, E, limit) -> None:
    """Add node ``i``; ``dist``: scratch of at least as many floats as nodes. Nodes whose
    energy ``E`` is not below ``limit`` (J) are dropped when their level is rebuilt: no
    edge to them can lie below the limit, which only falls."""
    bucket = vs[1]
    buf[vs[0]] = i
    vs[0] += 1
    if vs[0] < bucket:
        return
    j = 0
    while sizes[j] > 0:
        j += 1
    off = bucket * ((1 << j) - 1)
    t = off
    for r in range(bucket):
        if E[buf[r]] < limit:
            ids[t] = buf[r]
            t += 1
    for lvl in range(j):
        o = bucket * ((1 << lvl) - 1)
        for r in range(sizes[lvl]):
            if E[ids[o + r]] < limit:
                ids[t] = ids[o + r]
                t += 1
        sizes[lvl] = 0
    sizes[j] = t - off
    vs[0] = 0
    if t > off:
        _build(X, ids, mu, off, t, ci, cf, jw, dist)


@njit(cache=True, inline="always")
def _consider(x, j, X, ng, gs, qi, R, wlo, whi, jw, k, kd, ki, found) -> int:
    if found < k:
        d = metric_distance(x, X[j], math.inf, ng, gs, qi, R, wlo, whi, jw, True)
    else:
        d = metric_distance(x, X[j], kd[k - 1], ng, gs, qi, R, wlo, whi, jw, True)
        if d >= kd[k - 1]:
            return found
    pos = found if found < k else k - 1
    while pos > 0 and kd[pos - 1] > d:
        kd[pos] = kd[pos - 1]
        ki[pos] = ki[pos - 1]
        pos -= 1
    kd[pos] = d
    ki[pos] = j
    return found + 1 if found < k else found


@njit(cache=True)
def knn(x, X, ids, mu, sizes, buf, vs, ci, cf, jw, k, kd, ki, slack) -> int:
    """The (up to) ``k`` nodes nearest to ``x`` into ``ki`` (distances ``kd``, ascending);
    returns how many. ``slack`` >= 1 prunes subtrees that cannot hold a node nearer
    than ``kd[k - 1] / slack``: 1 is exact; above it the result is a (slack)-approximate
    k-nearest set (each returned distance at most slack times the true one)."""
    ng, gs, qi, R, wlo, whi = metric_of(ci, cf)
    found = 0
    for r in range(vs[0]):
        found = _consider(x, buf[r], X, ng, gs, qi, R, wlo, whi, jw, k, kd, ki, found)
    bucket = vs[1]
    stack = np.empty((256, 2), np.int64)
    slb = np.empty(256)
    for lvl in range(LEVELS - 1, -1, -1):  # the largest level first: a tight bound early
        if sizes[lvl] == 0:
            continue
        off = bucket * ((1 << lvl) - 1)
        stack[0, 0], stack[0, 1], slb[0] = off, off + sizes[lvl], 0.0
        top = 1
        while top > 0:
            top -= 1
            a, b, lb = stack[top, 0], stack[top, 1], slb[top]
            if found == k and lb * slack >= kd[k - 1]:
                continue
            if mu[a] < 0.0:
                for r in range(a, b):
                    found = _consider(x, ids[r], X, ng, gs, qi, R, wlo, whi, jw, k, kd, ki,
                                      found)
                continue
            m = a + 1 + (b - a - 1) // 2
            bnd = math.inf
            if found == k:  # beyond it, the vantage point and its inside are of no use
                bnd = max(mu[a] + kd[k - 1] / slack, kd[k - 1])
            d = metric_distance(x, X[ids[a]], bnd, ng, gs, qi, R, wlo, whi, jw, True)
            if d >= bnd:  # only the outside can hold a neighbour (no nearer than lb)
                stack[top, 0], stack[top, 1], slb[top] = m, b, lb
                top += 1
                continue
            if found < k or d < kd[k - 1]:
                pos = found if found < k else k - 1
                while pos > 0 and kd[pos - 1] > d:
                    kd[pos] = kd[pos - 1]
                    ki[pos] = ki[pos - 1]
                    pos -= 1
                kd[pos] = d
                ki[pos] = ids[a]
                if found < k:
                    found += 1
            if d < mu[a]:  # inside first; the outside is at least mu - d away
                stack[top, 0], stack[top, 1], slb[top] = m, b, max(lb, mu[a] - d)
                stack[top + 1, 0], stack[top + 1, 1], slb[top + 1] = a + 1, m, lb
            else:
                stack[top, 0], stack[top, 1], slb[top] = a + 1, m, max(lb, d - mu[a])
                stack[top + 1, 0], stack[top + 1, 1], slb[top + 1] = m, b, lb
            top += 2
    return found
