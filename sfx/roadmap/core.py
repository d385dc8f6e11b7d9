"""The compiled bottleneck roadmap: sampling, neighbours, edge checks, lazy Kruskal.

For the paper's objective with gamma = 0 (Eq. 4, 6) the best escape path through a graph
is a bottleneck (minimax) path: the one whose highest edge is lowest. It needs no
cost-to-come search: add the edges in increasing order of their maximum energy and join
their ends with a union-find until the start's component holds a goal node; the edge that
joins them is the bottleneck, and every path in the spanning forest built so far is a
bottleneck path (Kruskal's forest is a minimum spanning forest, and minimum spanning
trees are minimax).

Lazy: an edge's maximum energy is at least ``max(E(a), E(b))`` (its lower bound, exact
where the model's energy is convex or linear along edges). Edges are queued by that
bound and checked only when popped with their ends in different components; an edge
whose checked maximum is higher than its key goes back into the queue with its true
maximum. An edge skipped because its ends were already joined is never needed again:
adding nodes and edges only joins components earlier. So each batch re-runs Kruskal over
the previous spanning forest plus the new candidate edges, and stops at the first join
of start and goal: the later edges (keys at or above the bottleneck) cannot give a
lower one and are dropped.

Every function with a ``hits``, ``energy`` or ``seg`` argument takes a compiled (numba)
function ``hits(x, *hargs) -> bool`` / ``energy(x, *eargs) -> float`` for one flat
configuration and its arrays, as a first-class function (:mod:`sfx.roadmap.kernels`:
called through :func:`sfx.roadmap.kernels.call`, cached like the others).

Counters ``cnt`` (int64): see :data:`COUNTERS`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sfx.roadmap.cspace import distance, interpolate, perturb, rng_uniform, sample_uniform
from sfx.roadmap.neighbours import insert, knn

COUNTERS = ("nodes", "candidates", "drawn", "rejected_energy", "rejected_collision",
            "states_checked", "edges_checked", "edges_valid", "recorded", "energy_evals")
"""Slots of the counter array: nodes in the roadmap, candidate edges of the current batch,
samples drawn, samples above the energy limit, samples in collision or out of bounds,
collision-checked states, checked edges, valid edges, states recorded (measurements),
energy evaluations along edges."""
N_NODES, N_CAND, N_DRAWN, N_REJ_E, N_REJ_C, N_STATES, N_EDGES, N_VALID, N_REC, N_EEVAL = range(10)

VALID, INVALID, UNKNOWN = 1, 2, 0
"""Edge status: valid (its maximum energy known), invalid (collision, or its maximum
above the energy limit), unknown (not checked)."""


# ----------------------------------------------------------------------------- union-find


@njit(cache=True)
def uf_find(parent, i) -> int:
    while parent[i] != i:
        parent[i] = parent[parent[i]]  # path halving
        i = parent[i]
    return i


@njit(cache=True)
def uf_union(parent, size, a, b) -> bool:
    ra, rb = uf_find(parent, a), uf_find(parent, b)
    if ra == rb:
        return False
    if size[ra] < size[rb]:
        ra, rb = rb, ra
    parent[rb] = ra
    size[ra] += size[rb]
    return True


# ----------------------------------------------------------------------------- binary heap


@njit(cache=True)
def _sift_down(keys, ids, i, n) -> None:
    while True:
        c = 2 * i + 1
        if c >= n:
            return
        if c + 1 < n and (keys[c + 1] < keys[c] or (keys[c + 1] == keys[c] and ids[c + 1] < ids[c])):
            c += 1
        if keys[c] < keys[i] or (keys[c] == keys[i] and ids[c] < ids[i]):
            keys[c], keys[i] = keys[i], keys[c]
            ids[c], ids[i] = ids[i], ids[c]
            i = c
        else:
            return


@njit(cache=True)
def _sift_up(keys, ids, i) -> None:
    while i > 0:
        p = (i - 1) // 2
        if keys[i] < keys[p] or (keys[i] == keys[p] and ids[i] < ids[p]):
            keys[p], keys[i] = keys[i], keys[p]
            ids[p], ids[i] = ids[i], ids[p]
            i = p
        else:
            return


@njit(cache=True)
def heapify(keys, ids, n) -> None:
    for i in range(n // 2 - 1, -1, -1):
        _sift_down(keys, ids, i, n)


@njit(cache=True)
def heap_pop(keys, ids, n):
    """Pop the smallest (key, id) of a heap of ``n`` items (ties broken by id)."""
    k, i = keys[0], ids[0]
    n -= 1
    keys[0], ids[0] = keys[n], ids[n]
    _sift_down(keys, ids, 0, n)
    return k, i, n


@njit(cache=True)
def heap_push(keys, ids, n, k, i) -> int:
    keys[n], ids[n] = k, i
    _sift_up(keys, ids, n)
    return n + 1


# ----------------------------------------------------------------------------- nodes


@njit(cache=True)  # kernels as first-class functions: sfx.roadmap.kernels
def draw(out, eout, n_draw, energy, eargs, with_energy, limit, up_hi, path, path_w, n_path,
         local_frac, sig_lo, sig_hi, st, ci, cf, lo, hi, bounded, jw, cnt, base, X,
         n_nodes, block_frac=0.0) -> int:
    """Draw ``n_draw`` samples; keep those in bounds with E < ``limit`` (J, absolute) in
    ``out``/``eout``; return how many (without ``with_energy``: every sample in bounds,
    its energy left to the caller).

    A fraction ``local_frac`` is drawn near the current best path (``path[:n_path]``, its
    edges' maximum energies ``path_w``): half of them about its bottleneck edge, half
    about a uniformly chosen edge, moved by a log-uniform step in [sig_lo, sig_hi] (m)
    (before there is a path, about a uniformly chosen node of ``X[:n_nodes]``, which
    grows the roadmap into narrow passages as expansive-space planners do);
    the rest uniformly in the bounds (the coordinate the energy is linear in below
    ``up_hi``: direct sampling of the sublevel set where the energy allows it).
    A fraction ``block_frac`` of the local samples (models of several point groups
    only) moves a block of 1 to groups / 2 consecutive groups (cyclically), the rest held.
    ``base``: scratch of one state.
    """
    kept = 0
    ib = 0
    for e in range(n_path - 1):
        if path_w[e] > path_w[ib]:
            ib = e
    for _ in range(n_draw):
        cnt[N_DRAWN] += 1
        x = out[kept]
        if n_nodes > 0 and rng_uniform(st) < local_frac:
            if n_path > 1:
                e = ib if rng_uniform(st) < 0.5 else int(rng_uniform(st) * (n_path - 1))
                interpolate(path[e], path[e + 1], rng_uniform(st), ci, base)
            else:  # no path yet: expand the roadmap about a random node
                base[:] = X[int(rng_uniform(st) * n_nodes)]
            sigma = sig_lo * math.exp(rng_uniform(st) * math.log(sig_hi / sig_lo))
            g0, gn = 0, -1
            if block_frac > 0.0 and ci[2] > 1 and rng_uniform(st) < block_frac:
                gn = 1 + int(rng_uniform(st) * max(ci[2] // 2, 1))
                g0 = int(rng_uniform(st) * ci[2])
            if not perturb(x, base, sigma, rng_uniform(st), st, ci, cf, jw, lo, hi, bounded,
                           g0, gn):
                cnt[N_REJ_C] += 1
                continue
        else:
            sample_uniform(x, st, ci, lo, hi, bounded, up_hi)
        if not with_energy:
            kept += 1
            continue
        ex = energy(x, *eargs)
        if not ex < limit:
            cnt[N_REJ_E] += 1
            continue
        eout[kept] = ex
        kept += 1
    return kept


@njit(cache=True)  # kernels as first-class functions: sfx.roadmap.kernels
def batch_hits(hits, hargs, X, n, out, cnt, rec) -> None:
    """Collision flags of ``X[:n]`` into ``out`` (compiled kernel); states recorded into
    ``rec`` while it has room (measurements)."""
    for i in range(n):
        if cnt[N_REC] < rec.shape[0]:
            rec[cnt[N_REC]] = X[i]
            cnt[N_REC] += 1
        out[i] = hits(X[i], *hargs)
    cnt[N_STATES] += n


@njit(cache=True)
def add_nodes(Xn, En, ok, m, goal_flag, X, E, goal, cnt, ids, mu, sizes, buf, vs, dist, ca, cb,
              ck, kf, kmax, slack, n_dof, limit, ci, cf, jw) -> None:
    """Insert the states ``Xn[:m]`` with ``ok`` into the roadmap; each new node gets
    candidate edges to its k nearest nodes, k = kf e (1 + 1/d) log n (PRM*), keyed by
    their lower bound max(E(a), E(b)) (kept only below ``limit``). ``ids`` .. ``vs``:
    the neighbour structure (:mod:`sfx.roadmap.neighbours`), ``dist`` its scratch,
    ``slack`` its approximation factor (1: exact)."""
    kd = np.empty(kmax)
    ki = np.empty(kmax, dtype=np.int64)
    for s in range(m):
        if not ok[s]:
            cnt[N_REJ_C] += 1
            continue
        i = cnt[N_NODES]
        X[i] = Xn[s]
        E[i] = En[s]
        goal[i] = goal_flag
        if i > 0:
            k = int(math.ceil(kf * math.e * (1.0 + 1.0 / n_dof) * math.log(i + 1.0)))
            k = max(1, min(k, kmax, i))
            found = knn(X[i], X, ids, mu, sizes, buf, vs, ci, cf, jw, k, kd, ki, slack)
            for r in range(found):
                j = ki[r]
                lb = max(E[i], E[j])
                if lb < limit and cnt[N_CAND] < ca.shape[0]:
                    c = cnt[N_CAND]
                    ca[c], cb[c], ck[c] = i, j, lb
                    cnt[N_CAND] += 1
        cnt[N_NODES] = i + 1
        insert(X, i, ids, mu, sizes, buf, vs, ci, cf, jw, dist, E, limit)


# ----------------------------------------------------------------------------- edges


@njit(cache=True)
def bisection_scratch(n):
    """Index queues for the bisection order of n steps."""
    return np.empty(2 * n + 2, dtype=np.int64), np.empty(2 * n + 2, dtype=np.int64)


@njit(cache=True)  # kernels as first-class functions: sfx.roadmap.kernels
def check_edge(a, b, ea, eb, hits, hargs, energy, eargs, seg, sargs, exact, endpoint_exact,
               res, res_dense, dense, limit, ci, cf, jw, cnt, rec, x, qlo, qhi):
    """Check the straight edge a-b: (status, maximum energy along it, J).

    Coarse states at the motion-checking resolution ``res`` (m, in the metric) first, in
    bisection order (a collision is found early); then, if ``dense``, the states at the
    certificate's resolution ``res_dense``, which :meth:`EscapeProblem.certify` checks,
    so an accepted edge passes the certificate. ``exact``: the world's exact segment test
    ``seg`` replaces the sampled states. Where the energy is not convex along edges
    (``endpoint_exact`` False, chains) its maximum is taken over the checked states
    (the dense ones too); an edge above ``limit`` (J, absolute) is of no use: INVALID.
    ``x``: scratch of one state; ``qlo``, ``qhi``: of 2 n + 2 indices for n coarse steps
    (:func:`bisection_scratch`).
    """
    cnt[N_EDGES] += 1
    w = max(ea, eb)
    d = distance(a, b, ci, cf, jw)
    if exact:
        if seg(a, b, *sargs):
            return INVALID, math.inf
        if not endpoint_exact:
            nd = max(1, int(math.ceil(d / res_dense)))
            for i in range(1, nd):
                interpolate(a, b, i * (1.0 / nd), ci, x)
                w = max(w, energy(x, *eargs))
                cnt[N_EEVAL] += 1
        if not w < limit:
            return INVALID, w
        cnt[N_VALID] += 1
        return VALID, w
    n = max(1, int(math.ceil(d / res)))
    if n > 1:
        if qlo.shape[0] < 2 * n + 2:
            qlo, qhi = bisection_scratch(n)
        qlo[0], qhi[0] = 0, n
        head, tail = 0, 1
        while head < tail:
            lo_, hi_ = qlo[head], qhi[head]
            head += 1
            mid = (lo_ + hi_) // 2
            if mid <= lo_ or mid >= hi_:
                continue
            interpolate(a, b, mid * (1.0 / n), ci, x)
            if not endpoint_exact:
                w = max(w, energy(x, *eargs))
                cnt[N_EEVAL] += 1
                if not w < limit:
                    return INVALID, w
            cnt[N_STATES] += 1
            if cnt[N_REC] < rec.shape[0]:
                rec[cnt[N_REC]] = x
                cnt[N_REC] += 1
            if hits(x, *hargs):
                return INVALID, math.inf
            qlo[tail], qhi[tail] = lo_, mid
            qlo[tail + 1], qhi[tail + 1] = mid, hi_
            tail += 2
    if dense:
        nd = max(1, int(math.ceil(d / res_dense)))
        for i in range(1, nd):
            interpolate(a, b, i * (1.0 / nd), ci, x)
            if not endpoint_exact:
                w = max(w, energy(x, *eargs))
                cnt[N_EEVAL] += 1
                if not w < limit:
                    return INVALID, w
            cnt[N_STATES] += 1
            if cnt[N_REC] < rec.shape[0]:
                rec[cnt[N_REC]] = x
                cnt[N_REC] += 1
            if hits(x, *hargs):
                return INVALID, math.inf
    if not w < limit:
        return INVALID, w
    cnt[N_VALID] += 1
    return VALID, w


@njit(cache=True)  # kernels as first-class functions: sfx.roadmap.kernels
def kruskal(X, E, goal, ma, mb, mw, m_count, ca, cb, ck, cstat, cw, c_count, limit,
            out_a, out_b, out_w, parent, size, hk, hi_, hits, hargs, energy, eargs, seg, sargs,
            exact, endpoint_exact, res, res_dense, dense, ci, cf, jw, cnt, rec, x, qlo, qhi):
    """One lazy Kruskal pass (module docstring) over the spanning forest ``m*`` (valid,
    maximum energies known) and the candidate edges ``c*`` (status ``cstat``, checked
    here when needed; new candidates only count below ``limit``, J absolute).

    The new forest goes to ``out_*``. Returns (joined, bottleneck energy J absolute,
    number of forest edges). Node 0 is the start; the goal nodes (``goal``) share one
    virtual node. ``x``, ``qlo``, ``qhi``: scratch of :func:`check_edge`.
    """
    n = cnt[N_NODES]
    g = n  # the virtual goal node
    for i in range(n + 1):
        parent[i] = i
        size[i] = 1
    for i in range(n):
        if goal[i]:
            uf_union(parent, size, i, g)
    h = 0
    for e in range(m_count):
        hk[h], hi_[h] = mw[e], e
        h += 1
    for e in range(c_count):
        if cstat[e] == INVALID:
            continue
        hk[h] = cw[e] if cstat[e] == VALID else ck[e]
        hi_[h] = m_count + e
        h += 1
    heapify(hk, hi_, h)
    out = 0
    joined = uf_find(parent, 0) == uf_find(parent, g)
    bottleneck = E[0] if joined else math.inf
    while h > 0 and not joined:
        key, e, h = heap_pop(hk, hi_, h)
        if e < m_count:
            a, b, w = ma[e], mb[e], mw[e]
        else:
            c = e - m_count
            a, b = ca[c], cb[c]
            if uf_find(parent, a) == uf_find(parent, b):
                continue
            if cstat[c] == UNKNOWN:
                s, wc = check_edge(X[a], X[b], E[a], E[b], hits, hargs, energy, eargs, seg,
                                   sargs, exact, endpoint_exact, res, res_dense, dense, limit,
                                   ci, cf, jw, cnt, rec, x, qlo, qhi)
                cstat[c], cw[c] = s, wc
                if s != VALID:
                    continue
                if wc > key:  # its maximum is above its lower bound: back in the queue
                    h = heap_push(hk, hi_, h, wc, e)
                    continue
            w = cw[c]
        if not uf_union(parent, size, a, b):
            continue
        out_a[out], out_b[out], out_w[out] = a, b, w
        out += 1
        if uf_find(parent, 0) == uf_find(parent, g):
            joined = True
            bottleneck = max(key, E[0])
    return joined, bottleneck, out


@njit(cache=True)
def forest_path(ma, mb, mw, m_count, n, goal):
    """Node indices of the path from node 0 to the nearest goal node (in edges) through
    the forest, and the maximum energies of its edges (empty if none)."""
    deg = np.zeros(n + 1, dtype=np.int64)
    for e in range(m_count):
        deg[ma[e] + 1] += 1
        deg[mb[e] + 1] += 1
    for i in range(n):
        deg[i + 1] += deg[i]
    adj = np.empty(2 * m_count, dtype=np.int64)
    adw = np.empty(2 * m_count)
    fill = deg[:n].copy()
    for e in range(m_count):
        a, b = ma[e], mb[e]
        adj[fill[a]], adw[fill[a]] = b, mw[e]
        fill[a] += 1
        adj[fill[b]], adw[fill[b]] = a, mw[e]
        fill[b] += 1
    prev = np.full(n, -1, dtype=np.int64)
    pw = np.zeros(n)
    queue = np.empty(n, dtype=np.int64)
    queue[0] = 0
    prev[0] = 0
    head, tail = 0, 1
    found = -1
    while head < tail:
        v = queue[head]
        head += 1
        if goal[v]:
            found = v
            break
        for r in range(deg[v], deg[v + 1]):
            u = adj[r]
            if prev[u] < 0:
                prev[u] = v
                pw[u] = adw[r]
                queue[tail] = u
                tail += 1
    if found < 0:
        return np.empty(0, dtype=np.int64), np.empty(0)
    length = 1
    v = found
    while v != 0:
        v = prev[v]
        length += 1
    idx = np.empty(length, dtype=np.int64)
    w = np.empty(length - 1)
    v = found
    for r in range(length - 1, -1, -1):
        idx[r] = v
        if r > 0:
            w[r - 1] = pw[v]
        v = prev[v]
    return idx, w


@njit(cache=True)
def edge_states(X, ca, cb, idx, m, res, ci, cf, jw, out, offsets) -> int:
    """The interior states at resolution ``res`` of the edges ``idx[:m]`` into ``out``
    (edge r's states: ``out[offsets[r]:offsets[r + 1]]``); returns their number, or -1
    if ``out`` is too small (the batched fallback for collision tests without a compiled
    kernel)."""
    t = 0
    for r in range(m):
        e = idx[r]
        a, b = X[ca[e]], X[cb[e]]
        n = max(1, int(math.ceil(distance(a, b, ci, cf, jw) / res)))
        offsets[r] = t
        if t + n - 1 > out.shape[0]:
            return -1
        for i in range(1, n):
            interpolate(a, b, i * (1.0 / n), ci, out[t])
            t += 1
    offsets[m] = t
    return t


@njit(cache=True)  # kernels as first-class functions: sfx.roadmap.kernels
def batch_energy(energy, eargs, X, n, out) -> None:
    """Energies (J) of ``X[:n]`` into ``out`` by a compiled energy."""
    for i in range(n):
        out[i] = energy(X[i], *eargs)
