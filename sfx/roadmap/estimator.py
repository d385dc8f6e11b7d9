"""The roadmap estimator's run (:mod:`sfx.estimators.roadmap` registers it).

For the energy cost of Eq. 4 (gamma = 0) the best escape path through a roadmap is its
bottleneck path, found by a lazy Kruskal pass (:mod:`sfx.roadmap.core`) instead of a
cost-to-come search. The roadmap grows by batches, as BIT* does:

1. draw ``samples_per_batch`` samples in the sublevel set ``E < E(x_init) + c`` of the
   best certified cost c so far (Eq. 3; uniform in the bounds, the height directly where
   the energy is linear in it, and a fraction ``local_fraction`` about the current best
   path, half of those about its bottleneck edge, or about the roadmap's nodes while
   there is no path);
2. keep the collision-free ones as nodes, each with candidate edges to its
   k = k_factor e (1 + 1/d) log n nearest nodes in the displacement metric (PRM*'s rule;
   with ``neighbour_slack`` 1 exactly the k nearest, so that the uniform share of the
   samples makes the roadmap asymptotically optimal as PRM* is; the default 2 takes
   approximate neighbours, each within twice the k-th nearest distance);
3. run a lazy Kruskal pass: edges are checked (at the motion-checking resolution, and
   with ``dense_edges`` at the certificate's too) only when they would join two
   components;
4. certify a path that lowers the bottleneck (:meth:`EscapeProblem.certify`, Eq. 4,
   dense) before it counts; a path that fails loses the failing edge and the pass runs
   again. Successive paths share most edges: the certificates share one cache of dense
   edge checks, so each distinct edge is re-checked once.

Every step runs in compiled code with the problem's kernels (:mod:`sfx.roadmap.kernels`);
a collision test without a compiled kernel (or a model without a compiled energy) is
called once per batch with all the batch's states, and the result says so
(``notes["fallback"]``). Compilation (or loading numba's cached code) happens before
the clock starts: ``notes["compile_s"]``. A fixed seed and a sample budget
(``budget.iterations``: samples drawn) give bit-identical results; ``budget.time_s`` is a
safety net. Seed paths (:mod:`sfx.seeds`) enter the roadmap as nodes and edges, and
bottleneck refinement (:mod:`sfx.refine`) can spend a fraction of the budget on the
final path, as for the optimal estimator.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from sfx.estimators.base import Budget, certified_result
from sfx.planning import Counters
from sfx.problem import EscapeProblem
from sfx.result import EscapeResult
from sfx.roadmap import core
from sfx.roadmap.cspace import CompiledSpace, compiled_space
from sfx.roadmap.graph import Roadmap
from sfx.roadmap.kernels import ProblemKernels, kernels_of
from sfx.seeds import ZERO_J

if TYPE_CHECKING:
    from sfx.estimators.roadmap import RoadmapEstimator

log = logging.getLogger(__name__)


@dataclass
class RoadmapStats:
    """What one run did (counts, and its seconds on a shared machine).

    ``collision``: the collision test's class; ``compiled``: no batched Python calls;
    ``fallback``: what ran batched and why (empty if nothing); ``compile_s``: seconds
    compiling or loading the compiled code before the run (not charged to its budget);
    ``seed_s``, ``roadmap_s``, ``certify_s`` (within ``roadmap_s``), ``refine_s``: the
    run's phases (s); ``cpu_s``, ``certify_cpu_s``: the process's CPU seconds over the
    seed search and the roadmap, and over its certificates (a shared machine's wall
    seconds include other work).
    """

    collision: str
    compiled: bool
    fallback: str
    compile_s: float
    seed_s: float = 0.0
    samples: int = 0
    batches: int = 0
    nodes: int = 0
    states_checked: int = 0
    edges_checked: int = 0
    edges_valid: int = 0
    certificates: int = 0
    certificate_failures: int = 0
    certify_s: float = 0.0
    certify_cpu_s: float = 0.0
    roadmap_s: float = 0.0
    cpu_s: float = 0.0
    refine_s: float = 0.0
    rejected: dict = field(default_factory=dict)


@dataclass
class RoadmapRun:
    """A run's result, its statistics and its final roadmap (measurements)."""

    result: EscapeResult
    stats: RoadmapStats
    roadmap: Roadmap


def warm_up(problem: EscapeProblem, kernels: ProblemKernels, cs: CompiledSpace) -> float:
    """Compile (or load from numba's cache) every compiled function a run of ``problem``
    calls, on a throwaway roadmap; returns the seconds it took (about 0 once done in
    this process for kernels of the same argument types)."""
    t0 = time.perf_counter()
    rm = Roadmap(problem, kernels, cs, seed=12345, record=1)
    for _ in range(2):
        X, E, m = rm.draw(8, None, None, 0.5, problem.resolution, 10 * problem.resolution)
        rm.add(X, E, ~rm.collide(X, m), m)
        rm.solve()
        rm.path()
    x = problem.start[None]
    rm.draw(2, x.repeat(2, 0), np.zeros(1), 1.0, problem.resolution, 2 * problem.resolution)
    return time.perf_counter() - t0


def _sigma_range(problem: EscapeProblem, cs: CompiledSpace,
                 cfg: RoadmapEstimator) -> tuple[float, float]:
    lo_s = cfg.sigma_min or problem.resolution
    ext = cs.hi[cs.positions] - cs.lo[cs.positions]
    hi_s = cfg.sigma_max or 0.25 * float(np.mean(ext[np.isfinite(ext)]))
    return float(lo_s), float(max(hi_s, lo_s))


def _goal_states(problem: EscapeProblem, rm: Roadmap, rng: np.random.Generator,
                 n: int) -> int:
    """Add up to ``n`` valid goal states (``50 n`` draws at most); returns how many."""
    m = problem.model
    lo, hi = np.asarray(problem.goal.low, float), np.asarray(problem.goal.high, float)
    added = 0
    for _ in range(50):
        X = np.array([m.sample_goal(rng, lo, hi) for _ in range(n - added)])
        E = rm.energies(X)
        ok = problem.in_bounds(X) & (E < rm.limit)
        ok[ok] = ~rm.collide(np.ascontiguousarray(X[ok]), int(ok.sum()))
        rm.add(X, E, ok, len(X), goal=True)
        added += int(ok.sum())
        if added >= n:
            break
    return added


def _add_seed(problem: EscapeProblem, rm: Roadmap, path: np.ndarray) -> None:
    """A certified seed path's waypoints as nodes, its edges as candidates."""
    pts = np.ascontiguousarray(path[1:])
    E = rm.energies(pts)
    ok = np.ones(len(pts), bool)
    first = rm.add(pts[:-1], E[:-1], ok[:-1], len(pts) - 1)
    last = rm.add(pts[-1:], E[-1:], ok[-1:], 1, goal=True)
    idx = [0, *range(first, first + len(pts) - 1), last]
    for a, b in zip(idx[:-1], idx[1:], strict=True):
        rm.add_edge(a, b)


def _failing_edge(problem: EscapeProblem, path: np.ndarray,
                  edge_cache: dict[tuple[bytes, bytes], tuple[bool, float]]) -> int:
    """Index of the first edge of ``path`` that fails the dense re-check (or whose end
    is invalid); -1 if none does (``edge_cache``: :meth:`EscapeProblem.certify`'s)."""
    ok = problem.valid(path)
    for i in range(len(path) - 1):
        if not (ok[i] and ok[i + 1]):
            return i
        key = (path[i].tobytes(), path[i + 1].tobytes())
        hit = edge_cache.get(key)
        if hit is None:
            hit = edge_cache[key] = problem.edge(path[i], path[i + 1], dense=True)
        if not hit[0]:
            return i
    return -1


def run_roadmap(problem: EscapeProblem, cfg: RoadmapEstimator, *,
                budget: Budget | None = None, seed: int = 0, frame: int = 0,
                record: int = 0) -> RoadmapRun:
    """The roadmap estimator (module docstring) with its settings ``cfg``
    (:class:`sfx.estimators.roadmap.RoadmapEstimator`), its run statistics and its final
    roadmap (``record``: keep that many collision-checked states, for measurements)."""
    cfg.validate()
    budget = budget or Budget()
    refine = float(cfg.refine)
    tc = time.perf_counter()
    kernels = kernels_of(problem)
    cs = compiled_space(problem.model, problem.low, problem.high)
    warm_up(problem, kernels, cs)
    compile_s = time.perf_counter() - tc
    max_samples, refine_its = budget.iterations, None
    if max_samples is not None and refine > 0:  # a deterministic split of the budget
        refine_its = int(round(refine * max_samples))
        max_samples = max(1, max_samples - refine_its)
    stats = RoadmapStats(kernels.collision, kernels.compiled, kernels.fallback, compile_s)
    if kernels.fallback:
        log.warning("%s: %s", problem.name, kernels.fallback)
    t_start = time.perf_counter()  # the clock: compilation is done, the seed search not
    c_start = time.process_time()
    rm = Roadmap(problem, kernels, cs, seed=seed, k_factor=cfg.k_factor, k_max=cfg.k_max,
                 slack=cfg.neighbour_slack, dense=cfg.dense_edges, record=record)
    rng = np.random.default_rng(seed)
    if cfg.seed_path:
        from sfx.seeds import best_seed

        initial = best_seed(problem, seed=seed)
        if initial is not None:
            _add_seed(problem, rm, initial)
    stats.seed_s = time.perf_counter() - t_start  # outside the budget, counted in the times
    deadline = time.perf_counter() + budget.time_s * (1.0 - refine)
    goals = _goal_states(problem, rm, rng, cfg.goal_samples)
    sig_lo, sig_hi = _sigma_range(problem, cs, cfg)
    trace: list[tuple[float, int, float]] = []
    bounds: list[tuple[float, float]] = []
    best: dict = {"path": None, "cost": math.inf, "bott": math.inf, "local": (None, None)}
    edge_cache: dict[tuple[bytes, bytes], tuple[bool, float]] = {}
    """Dense edge checks of the certificates so far: successive best paths share most
    edges (the forest changes near the improvement)."""

    def certify(joined: bool, bott: float) -> None:
        """Certify the forest's path while it lowers the best certified bottleneck; a path
        that fails loses its failing edge and the pass runs again."""
        while joined and bott < best["bott"]:
            idx, w = rm.path()
            path = rm.X[idx]
            tcert, ccert = time.perf_counter(), time.process_time()
            cert = problem.certify(path, edge_cache)
            stats.certify_s += time.perf_counter() - tcert
            stats.certify_cpu_s += time.process_time() - ccert
            stats.certificates += 1
            if cert.valid:
                best.update(path=path.copy(), bott=bott, local=(path.copy(), w.copy()))
                rm.limit = bott
                now = time.perf_counter() - t_start
                trace.append((now, int(rm.cnt[core.N_DRAWN]), bott - problem.e_start))
                if cert.cost < best["cost"]:
                    best["cost"] = cert.cost
                    bounds.append((now, cert.cost))
                return
            stats.certificate_failures += 1
            i = _failing_edge(problem, path, edge_cache)
            log.info("%s: roadmap path failed the certificate at edge %d (%s): dropped",
                     problem.name, i, cert.failure)
            if i < 0 or not rm.drop_edge(int(idx[i]), int(idx[i + 1])):
                return
            joined, bott = rm.solve()

    first = True
    while True:
        drawn = int(rm.cnt[core.N_DRAWN])
        if not first:
            if max_samples is not None and drawn >= max_samples:
                break
            if time.perf_counter() >= deadline:
                break
            n = max(cfg.samples_per_batch, rm.n // 4)
            if max_samples is not None:
                n = min(n, max_samples - drawn)
            local_path, local_w = best["local"]
            X, E, m = rm.draw(n, local_path, local_w, cfg.local_fraction, sig_lo, sig_hi,
                              cfg.block_fraction)
            rm.add(X, E, ~rm.collide(X, m), m)
            if goals < 4 * cfg.goal_samples:
                goals += _goal_states(problem, rm, rng, 1)
            stats.batches += 1
        first = False
        joined, bott = rm.solve()
        certify(joined, bott)
        if best["cost"] <= ZERO_J:  # C >= 0 for every escape path: nothing can be lower
            break
    best_path, best_bott = best["path"], best["bott"]
    wall = time.perf_counter() - t_start
    stats.cpu_s = time.process_time() - c_start
    stats.roadmap_s = wall - stats.seed_s
    trace.append((wall, int(rm.cnt[core.N_DRAWN]),
                  best_bott - problem.e_start if best_path is not None else math.inf))
    path = best_path
    if refine > 0 and path is not None and best["cost"] > ZERO_J:
        path, wall = _refined(problem, path, budget.time_s * refine, refine_its, seed, trace,
                              wall, bounds, stats)
    c = rm.cnt
    stats.samples, stats.nodes = int(c[core.N_DRAWN]), rm.n
    stats.states_checked, stats.edges_checked = int(c[core.N_STATES]), int(c[core.N_EDGES])
    stats.edges_valid = int(c[core.N_VALID])
    stats.rejected = {"energy": int(c[core.N_REJ_E]), "collision": int(c[core.N_REJ_C])}
    counters = Counters(validity_checks=stats.states_checked, motion_checks=stats.edges_checked,
                        motion_costs=stats.edges_checked)
    result = certified_result(
        problem, path, estimator="roadmap", planner=None, seed=seed, counters=counters,
        wall_time_s=wall, trace=trace, iterations=stats.samples,
        planner_cost=best_bott - problem.e_start if best_path is not None else math.inf,
        frame=frame, bound_trace=bounds)
    result.notes = {"compiled": stats.compiled, "fallback": stats.fallback,
                    "collision": stats.collision, "compile_s": round(compile_s, 4),
                    "seed_s": round(stats.seed_s, 4), "nodes": stats.nodes,
                    "states_checked": stats.states_checked}
    return RoadmapRun(result, stats, rm)


def _refined(problem: EscapeProblem, path: np.ndarray, time_s: float, iterations: int | None,
             seed: int, trace: list, wall: float, bounds: list,
             stats: RoadmapStats) -> tuple[np.ndarray, float]:
    """The better certified path of ``path`` and its bottleneck refinement
    (:func:`sfx.refine.refine_bottleneck`); the traces get its improvements."""
    from sfx.refine import refine_bottleneck

    cert = problem.certify(path)
    ref = refine_bottleneck(problem, path, max(time_s, 0.0), seed=seed, iterations=iterations)
    new = problem.certify(ref.path)
    stats.refine_s = ref.wall_time_s
    t_ref, wall = wall, wall + ref.wall_time_s
    if new.valid and (not cert.valid or new.cost < cert.cost):
        trace.append((wall, trace[-1][1] if trace else 0, new.cost))
        best = bounds[-1][1] if bounds else math.inf
        bounds.extend((t_ref + t, c) for t, c in ref.trace if new.cost <= c < best)
        if not bounds or bounds[-1][1] > new.cost:
            bounds.append((wall, new.cost))
        return ref.path, wall
    return path, wall
