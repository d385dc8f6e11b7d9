"""The roadmap's state between compiled calls: nodes, candidate edges, spanning forest.

:class:`Roadmap` owns the arrays the compiled functions of :mod:`sfx.roadmap.core` work
on and grows them between batches; one batch is ``draw`` (samples in the sublevel set),
``collide`` (the compiled kernel, or batched ``in_collision`` calls), ``add`` (nodes and
their k-nearest candidate edges) and ``solve`` (a lazy Kruskal pass). Every compiled
function that calls a kernel goes through :func:`sfx.roadmap.kernels.call`.
"""

from __future__ import annotations

import math

import numpy as np

from sfx.roadmap import core, neighbours
from sfx.roadmap.cspace import CompiledSpace, rng_state
from sfx.roadmap.kernels import ProblemKernels, call


class Roadmap:
    """A bottleneck roadmap of one problem.

    Parameters
    ----------
    problem : the escape problem (its start is node 0).
    kernels : its kernels (:func:`sfx.roadmap.kernels.kernels_of`).
    cspace : its C-space description (:func:`sfx.roadmap.cspace.compiled_space`).
    seed : seed of the roadmap's random numbers.
    k_factor : neighbours per node in units of PRM*'s k = e (1 + 1/d) log n.
    k_max : at most this many neighbours per node.
    slack : approximation factor of the neighbour search (1: exact k-nearest).
    dense : check accepted edges at the certificate's resolution too, so every forest
        edge passes :meth:`EscapeProblem.certify` (and a chain's edge maximum is the
        certificate's).
    record : keep up to this many collision-checked states (measurements).
    """

    def __init__(self, problem, kernels: ProblemKernels, cspace: CompiledSpace, *, seed: int = 0,
                 k_factor: float = 1.0, k_max: int = 64, slack: float = 1.0,
                 dense: bool = True, record: int = 0) -> None:
        self.problem, self.kernels, self.cs = problem, kernels, cspace
        self.dim = cspace.dim
        self.k_factor, self.k_max, self.dense = float(k_factor), int(k_max), bool(dense)
        self.slack = float(slack)
        self.res = float(problem.resolution)
        self.res_dense = float(problem.resolution / problem.certify_factor)
        self.st = rng_state(seed)
        self.cnt = np.zeros(len(core.COUNTERS), np.int64)
        self.rec = np.empty((int(record), self.dim))
        self._x = np.empty(self.dim)
        self._qlo, self._qhi = core.bisection_scratch(256)
        self.limit = math.inf
        """Energy bound (J, absolute): new nodes and edges must stay below it."""
        self.cap = 0
        self.X = np.empty((0, self.dim))
        self.E = np.empty(0)
        self.goal = np.empty(0, np.uint8)
        self.nn = neighbours.new_state(0)
        self.dist = np.empty(0)
        self.fa = np.empty(0, np.int64)
        self.fb = np.empty(0, np.int64)
        self.fw = np.empty(0)
        self.f_count = 0
        self._cand(0)
        self.compiled = kernels.compiled_hits
        self.lazy = kernels.compiled_hits and (kernels.compiled_energy or kernels.endpoint_exact)
        """Edges checked lazily in the compiled Kruskal pass (else all before it, batched)."""
        e0 = float(self.energies(problem.start[None])[0])
        self.add(problem.start[None], np.array([e0]), np.ones(1, bool), 1, goal=False)

    # ------------------------------------------------------------------ storage
    @property
    def n(self) -> int:
        return int(self.cnt[core.N_NODES])

    def _reserve(self, extra: int) -> None:
        need = self.n + extra
        if need <= self.cap:
            return
        cap = max(1024, 2 * self.cap, need)
        n = self.n
        X = np.empty((cap, self.dim))
        X[:n] = self.X[:n]
        E = np.empty(cap)
        E[:n] = self.E[:n]
        goal = np.zeros(cap, np.uint8)
        goal[:n] = self.goal[:n]
        fa, fb, fw = np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty(cap)
        m = self.f_count
        fa[:m], fb[:m], fw[:m] = self.fa[:m], self.fb[:m], self.fw[:m]
        self.X, self.E, self.goal = X, E, goal
        self.nn = neighbours.grow_state(self.nn, cap)
        self.dist = np.empty(cap)
        self.fa, self.fb, self.fw = fa, fb, fw
        self.parent = np.empty(cap + 1, np.int64)
        self.size = np.empty(cap + 1, np.int64)
        self.cap = cap

    def _cand(self, m: int) -> None:
        """Room for ``m`` candidate edges (the current ones are dropped)."""
        m = max(m, 16)
        if getattr(self, "ca", None) is None or self.ca.shape[0] < m:
            self.ca, self.cb = np.empty(m, np.int64), np.empty(m, np.int64)
            self.ck, self.cw = np.empty(m), np.empty(m)
            self.cstat = np.zeros(m, np.int8)
        self.cnt[core.N_CAND] = 0

    # ------------------------------------------------------------------ one batch
    def draw(self, n: int, path: np.ndarray | None, path_w: np.ndarray | None,
             local_frac: float, sig_lo: float, sig_hi: float,
             block_frac: float = 0.0) -> tuple[np.ndarray, np.ndarray, int]:
        """``n`` samples, those in the sublevel set kept: (states, energies, count)."""
        cs, k = self.cs, self.kernels
        out, eout = np.empty((n, self.dim)), np.empty(n)
        with_energy = k.compiled_energy
        up_hi = math.inf
        if cs.lin > 0 and cs.up >= 0 and math.isfinite(self.limit):
            up_hi = max(cs.lo[cs.up], min(cs.hi[cs.up], self.limit / cs.lin))
        if path is None:
            path, path_w = np.empty((1, self.dim)), np.zeros(0)
        m = call(core.draw, out, eout, n, k.energy, with_energy, self.limit, up_hi,
                 np.ascontiguousarray(path), np.ascontiguousarray(path_w, dtype=float),
                 len(path), float(local_frac), float(sig_lo), float(sig_hi), self.st,
                 cs.ci, cs.cf, cs.lo, cs.hi, cs.bounded, cs.jw, self.cnt, self._x,
                 self.X, self.n, float(block_frac))
        if not with_energy and m:  # batched model.energy, then the sublevel set
            e = self.energies(out[:m])
            keep = np.flatnonzero(e < self.limit)
            self.cnt[core.N_REJ_E] += m - len(keep)
            m = len(keep)
            out[:m], eout[:m] = out[keep], e[keep]
        return out, eout, m

    def energies(self, X: np.ndarray) -> np.ndarray:
        """Energies (J) of the states ``X`` (N, dim): the compiled energy, or one
        ``model.energy`` call."""
        X = np.array(X, dtype=float, order="C")  # a writable copy: the kernels' type
        if not self.kernels.compiled_energy:
            return np.asarray(self.problem.model.energy(X), float).reshape(len(X))
        out = np.empty(len(X))
        call(core.batch_energy, self.kernels.energy, X, len(X), out)
        return out

    def collide(self, X: np.ndarray, m: int) -> np.ndarray:
        """Collision flags of ``X[:m]``: the compiled kernel, or one ``in_collision`` call."""
        if m == 0:
            return np.zeros(0, bool)
        if self.compiled:
            if not (X.flags.writeable and X.flags.c_contiguous and X.dtype == np.float64):
                X = np.array(X, dtype=float, order="C")  # the kernels' argument type
            out = np.empty(m, np.bool_)
            call(core.batch_hits, self.kernels.hits, X, m, out, self.cnt, self.rec)
            return out
        self.cnt[core.N_STATES] += m
        return np.asarray(self.problem.collision.in_collision(X[:m]), bool)

    def add(self, X: np.ndarray, E: np.ndarray, ok: np.ndarray, m: int, goal: bool = False) -> int:
        """Insert ``X[:m]`` where ``ok``; each gets candidate edges to its nearest nodes.
        Returns the index of the first new node."""
        first = self.n
        n_ok = int(np.count_nonzero(ok[:m]))
        self._reserve(n_ok)
        need = int(self.cnt[core.N_CAND]) + n_ok * self.k_max
        if need > self.ca.shape[0]:
            self._grow_cand(need)
        cs = self.cs
        core.add_nodes(X, E, np.ascontiguousarray(ok, dtype=np.bool_), m, np.uint8(goal),
                       self.X, self.E, self.goal, self.cnt, *self.nn, self.dist, self.ca,
                       self.cb, self.ck, self.k_factor, self.k_max, self.slack, cs.n_dof,
                       self.limit,
                       cs.ci, cs.cf, cs.jw)
        return first

    def _grow_cand(self, m: int) -> None:
        c = int(self.cnt[core.N_CAND])
        m = max(m, 2 * self.ca.shape[0])
        ca, cb, ck = np.empty(m, np.int64), np.empty(m, np.int64), np.empty(m)
        ca[:c], cb[:c], ck[:c] = self.ca[:c], self.cb[:c], self.ck[:c]
        self.ca, self.cb, self.ck = ca, cb, ck
        self.cw, self.cstat = np.empty(m), np.zeros(m, np.int8)

    def add_edge(self, a: int, b: int) -> None:
        """A candidate edge between nodes a and b (a seed path's consecutive waypoints)."""
        c = int(self.cnt[core.N_CAND])
        if c >= self.ca.shape[0]:
            self._grow_cand(c + 1)
        self.ca[c], self.cb[c] = a, b
        self.ck[c] = max(self.E[a], self.E[b])
        self.cnt[core.N_CAND] = c + 1

    def _precheck(self, c: int) -> None:
        """Batched fallback: every candidate edge checked before the pass (one
        ``in_collision`` call for the coarse states, one for the dense ones)."""
        k = self.kernels
        self.cstat[:c] = core.UNKNOWN
        self.cw[:c] = np.maximum(self.E[self.ca[:c]], self.E[self.cb[:c]])
        todo = np.flatnonzero(self.ck[:c] < self.limit)
        self.cstat[:c][self.ck[:c] >= self.limit] = core.INVALID
        resolutions = [self.res] + ([self.res_dense] if self.dense else [])
        for res in resolutions:
            if len(todo) == 0:
                break
            states, offsets = self._edge_states(todo, res)
            self.cnt[core.N_EDGES] += len(todo) if res == self.res else 0
            self.cnt[core.N_STATES] += len(states)
            bad = np.asarray(self.problem.collision.in_collision(states), bool) if len(
                states) else np.zeros(0, bool)
            hit = np.add.reduceat(bad.astype(np.int64), offsets[:-1]) if len(states) else \
                np.zeros(len(todo), np.int64)
            empty = offsets[:-1] == offsets[1:]
            hit[empty] = 0
            if not k.endpoint_exact and len(states):
                e = self.energies(states)
                emax = np.maximum.reduceat(e, offsets[:-1])
                emax[empty] = -np.inf
                self.cw[todo] = np.maximum(self.cw[todo], emax)
            over = self.cw[todo] >= self.limit
            fail = (hit > 0) | over
            self.cstat[todo[fail]] = core.INVALID
            todo = todo[~fail]
        self.cstat[todo] = core.VALID
        self.cnt[core.N_VALID] += len(todo)

    def _edge_states(self, idx: np.ndarray, res: float) -> tuple[np.ndarray, np.ndarray]:
        cs = self.cs
        size = 1024
        while True:
            out = np.empty((size, self.dim))
            offsets = np.empty(len(idx) + 1, np.int64)
            t = core.edge_states(self.X, self.ca, self.cb, np.ascontiguousarray(idx), len(idx),
                                 res, cs.ci, cs.cf, cs.jw, out, offsets)
            if t >= 0:
                return out[:t], offsets
            size *= 4

    def solve(self) -> tuple[bool, float]:
        """A lazy Kruskal pass over the forest and the new candidates; returns (start
        joined to a goal, bottleneck energy J absolute). The candidates are consumed."""
        k, cs = self.kernels, self.cs
        c = int(self.cnt[core.N_CAND])
        if self.lazy:
            self.cstat[:c] = core.UNKNOWN
        else:
            self._precheck(c)
        n = self.n
        h = self.f_count + 2 * c
        hk, hi = np.empty(max(h, 1)), np.empty(max(h, 1), np.int64)
        out_a, out_b, out_w = np.empty(n, np.int64), np.empty(n, np.int64), np.empty(n)
        joined, bott, m = call(
            core.kruskal, self.X, self.E, self.goal, self.fa, self.fb, self.fw, self.f_count,
            self.ca, self.cb, self.ck, self.cstat, self.cw, c, self.limit, out_a, out_b, out_w,
            self.parent, self.size, hk, hi, k.hits, k.energy, k.segment, k.exact,
            k.endpoint_exact, self.res, self.res_dense, self.dense, cs.ci, cs.cf, cs.jw,
            self.cnt, self.rec, self._x, self._qlo, self._qhi)
        self.fa[:m], self.fb[:m], self.fw[:m] = out_a[:m], out_b[:m], out_w[:m]
        self.f_count = int(m)
        self.cnt[core.N_CAND] = 0
        return bool(joined), float(bott)

    def path(self) -> tuple[np.ndarray, np.ndarray]:
        """The forest's path from the start to a goal node: node indices and the
        maximum energies of its edges (J, absolute); empty if there is none."""
        return core.forest_path(self.fa, self.fb, self.fw, self.f_count, self.n, self.goal)

    def drop_edge(self, a: int, b: int) -> bool:
        """Remove the forest edge a-b (it failed the certificate); True if it was there."""
        m = self.f_count
        hit = np.flatnonzero(((self.fa[:m] == a) & (self.fb[:m] == b))
                             | ((self.fa[:m] == b) & (self.fb[:m] == a)))
        if len(hit) == 0:
            return False
        keep = np.ones(m, bool)
        keep[hit] = False
        r = int(keep.sum())
        self.fa[:r], self.fb[:r], self.fw[:r] = self.fa[:m][keep], self.fb[:m][keep], \
            self.fw[:m][keep]
        self.f_count = r
        return True

