"""``estimator=roadmap``: an anytime, asymptotically optimal bottleneck roadmap (gamma = 0).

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
   approximate neighbours, each within twice the k-th nearest distance, which costs
   a third of the exact search on the hook);
3. run a lazy Kruskal pass: edges are checked (at the motion-checking resolution, and
   with ``dense_edges`` at the certificate's too) only when they would join two
   components;
4. certify a path that lowers the bottleneck (:meth:`EscapeProblem.certify`, Eq. 4,
   dense) before it counts; a path that fails loses the failing edge and the pass runs
   again.

Every step runs in compiled code with the problem's compiled collision and energy
kernels (:mod:`sfx.roadmap.adapters`); a collision test without one is called once per
batch with all the batch's states (the result's ``planner`` says ``batched``). A fixed
seed and a sample budget (``budget.iterations``: samples drawn) give bit-identical
results; ``budget.time_s`` is a safety net. Seed paths (:mod:`sfx.seeds`) enter the
roadmap as nodes and edges, and bottleneck refinement (:mod:`sfx.refine`) can spend a
fraction of the budget on the final path, as for the optimal estimator.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field

import numpy as np

from sfx.errors import InvalidConfig
from sfx.estimators.base import Budget, certified_result, register
from sfx.planning import Counters
from sfx.problem import EscapeProblem
from sfx.result import EscapeResult
from sfx.roadmap import core
from sfx.roadmap.adapters import compile_problem
from sfx.roadmap.cspace import cspace_of
from sfx.roadmap.graph import Roadmap

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class RoadmapSettings:
    """Settings of the roadmap estimator (units in brackets).

    Attributes
    ----------
    samples_per_batch : samples drawn per batch (each batch ends with a Kruskal pass,
        whose cost grows with the roadmap: a batch draws at least a quarter as many
        samples as the roadmap has nodes).
    k_factor : neighbours per node in units of PRM*'s k = e (1 + 1/d) log n.
    k_max : at most this many neighbours per node.
    neighbour_slack : approximation factor of the k-nearest search (1: exact; s > 1:
        every neighbour found is at most s times as far as the true k-th nearest).
    local_fraction : fraction of the samples drawn about the current best path (before
        there is one: about the roadmap's nodes; 0: uniform only, plain informed PRM*).
    sigma_min, sigma_max : range of the local samples' step (m, largest point move);
        null: the motion-checking resolution and a quarter of the bounds' position
        extent.
    goal_samples : goal states drawn (the model's goal sampler) before the first batch;
        one more per batch up to four times as many.
    dense_edges : check accepted edges at the certificate's resolution too (every
        forest edge then passes the certificate, at 8 times the checks; off: a path that
        fails the certificate loses its failing edge and the pass runs again).
    """

    samples_per_batch: int = 100
    k_factor: float = 1.0
    k_max: int = 64
    neighbour_slack: float = 2.0
    local_fraction: float = 0.5
    sigma_min: float | None = None
    sigma_max: float | None = None
    goal_samples: int = 16
    dense_edges: bool = False

    def __post_init__(self) -> None:
        checks = {
            "samples_per_batch": (self.samples_per_batch, isinstance(self.samples_per_batch, int)
                                  and self.samples_per_batch >= 1, "an integer >= 1"),
            "k_factor": (self.k_factor, self.k_factor > 0 and math.isfinite(self.k_factor),
                         "a positive number"),
            "k_max": (self.k_max, isinstance(self.k_max, int) and self.k_max >= 1,
                      "an integer >= 1"),
            "neighbour_slack": (self.neighbour_slack, self.neighbour_slack >= 1.0
                                and math.isfinite(self.neighbour_slack), "a number >= 1"),
            "local_fraction": (self.local_fraction, 0.0 <= self.local_fraction <= 1.0,
                               "a fraction in [0, 1]"),
            "goal_samples": (self.goal_samples, isinstance(self.goal_samples, int)
                             and self.goal_samples >= 1, "an integer >= 1"),
        }
        for name in ("sigma_min", "sigma_max"):
            v = getattr(self, name)
            checks[name] = (v, v is None or (v > 0 and math.isfinite(v)),
                            "null or a positive step in metres")
        for name, (value, ok, valid) in checks.items():
            if not ok:
                raise InvalidConfig(f"estimator.{name}", value, valid)
        if (self.sigma_min is not None and self.sigma_max is not None
                and self.sigma_max < self.sigma_min):
            raise InvalidConfig("estimator.sigma_max", self.sigma_max,
                                f"a step >= sigma_min = {self.sigma_min} m")


@dataclass
class RoadmapStats:
    """What one run did (counts, and its seconds on a shared machine)."""

    backend: str
    compiled: bool
    compile_s: float
    samples: int = 0
    batches: int = 0
    nodes: int = 0
    states_checked: int = 0
    edges_checked: int = 0
    edges_valid: int = 0
    certificates: int = 0
    certificate_failures: int = 0
    certify_s: float = 0.0
    roadmap_s: float = 0.0
    refine_s: float = 0.0
    rejected: dict = field(default_factory=dict)


_WARM: dict[tuple, float] = {}
"""Seconds spent compiling, per kernel pair (compiled once per process)."""


def _warm_up(problem: EscapeProblem, kernels, cs) -> float:
    """Compile the roadmap's functions for these kernels (on a throwaway roadmap)."""
    key = (kernels.hits, kernels.energy, kernels.seg, kernels.backend)
    if key in _WARM:
        return 0.0
    t0 = time.perf_counter()
    rm = Roadmap(problem, kernels, cs, seed=12345, record=1)
    for _ in range(2):
        X, E, m = rm.draw(8, None, None, 0.5, problem.resolution, 10 * problem.resolution)
        rm.add(X, E, ~rm.collide(X, m), m)
        rm.solve()
        rm.path()
    x = problem.start[None]
    rm.draw(2, x.repeat(2, 0), np.zeros(1), 1.0, problem.resolution, 2 * problem.resolution)
    _WARM[key] = time.perf_counter() - t0
    return _WARM[key]


def _sigma_range(problem: EscapeProblem, cs, settings: RoadmapSettings) -> tuple[float, float]:
    lo_s = settings.sigma_min or problem.resolution
    groups, gs = int(cs.ci[2]), int(cs.ci[3])
    pos = np.arange(groups * gs)
    ext = cs.hi[pos] - cs.lo[pos]
    hi_s = settings.sigma_max or 0.25 * float(np.mean(ext[np.isfinite(ext)]))
    return float(lo_s), float(max(hi_s, lo_s))


def _goal_states(problem: EscapeProblem, rm: Roadmap, rng: np.random.Generator,
                 n: int) -> int:
    """Add up to ``n`` valid goal states (``50 n`` draws at most); returns how many."""
    m = problem.model
    lo, hi = np.asarray(problem.goal.low, float), np.asarray(problem.goal.high, float)
    added = 0
    for _ in range(50):
        X = np.array([m.sample_goal(rng, lo, hi) for _ in range(n - added)])
        E = np.array([float(rm.kernels.energy(x, *rm.kernels.eargs)) for x in X])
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
    E = np.array([float(rm.kernels.energy(x, *rm.kernels.eargs)) for x in pts])
    ok = np.ones(len(pts), bool)
    first = rm.add(pts[:-1], E[:-1], ok[:-1], len(pts) - 1)
    last = rm.add(pts[-1:], E[-1:], ok[-1:], 1, goal=True)
    idx = [0, *range(first, first + len(pts) - 1), last]
    for a, b in zip(idx[:-1], idx[1:], strict=True):
        rm.add_edge(a, b)


def _failing_edge(problem: EscapeProblem, path: np.ndarray) -> int:
    """Index of the first edge of ``path`` that fails the dense re-check (or whose end
    is invalid); -1 if none does."""
    ok = problem.valid(path)
    for i in range(len(path) - 1):
        if not (ok[i] and ok[i + 1]) or not problem.edge(path[i], path[i + 1], dense=True)[0]:
            return i
    return -1


def run_roadmap(problem: EscapeProblem, *, budget: Budget | None = None, seed: int = 0,
                settings: RoadmapSettings | None = None, seed_path: bool = False,
                refine: float = 0.0, frame: int = 0,
                record: int = 0) -> tuple[EscapeResult, RoadmapStats, Roadmap]:
    """The roadmap estimator with its run statistics and its final roadmap
    (``record``: keep that many collision-checked states, for measurements)."""
    settings = settings or RoadmapSettings()
    if not (0.0 <= refine < 1.0):
        raise InvalidConfig("estimator.refine", refine, "a fraction of the budget in [0, 1)")
    budget = budget or Budget()
    kernels = compile_problem(problem)
    cs = cspace_of(problem.model, problem.low, problem.high)
    compile_s = _warm_up(problem, kernels, cs)
    max_samples, refine_its = budget.iterations, None
    if max_samples is not None and refine > 0:  # a deterministic split of the budget
        refine_its = int(round(refine * max_samples))
        max_samples = max(1, max_samples - refine_its)
    stats = RoadmapStats(kernels.backend, kernels.hits is not None, compile_s)
    if kernels.hits is None:
        log.warning("%s: no compiled kernel for %s: batched in_collision calls", problem.name,
                    kernels.backend)
    t0 = time.perf_counter()
    deadline = t0 + budget.time_s * (1.0 - refine)
    rm = Roadmap(problem, kernels, cs, seed=seed, k_factor=settings.k_factor,
                 k_max=settings.k_max, slack=settings.neighbour_slack,
                 dense=settings.dense_edges, record=record)
    rng = np.random.default_rng(seed)
    if seed_path:
        from sfx.seeds import best_seed

        initial = best_seed(problem, seed=seed)
        if initial is not None:
            _add_seed(problem, rm, initial)
    goals = _goal_states(problem, rm, rng, settings.goal_samples)
    sig_lo, sig_hi = _sigma_range(problem, cs, settings)
    trace: list[tuple[float, int, float]] = []
    bounds: list[tuple[float, float]] = []
    best_path, best_cost, best_bott = None, math.inf, math.inf
    local_path, local_w = None, None
    first = True
    while True:
        drawn = int(rm.cnt[core.N_DRAWN])
        if not first:
            if max_samples is not None and drawn >= max_samples:
                break
            if time.perf_counter() >= deadline:
                break
            n = max(settings.samples_per_batch, rm.n // 4)
            if max_samples is not None:
                n = min(n, max_samples - drawn)
            X, E, m = rm.draw(n, local_path, local_w, settings.local_fraction, sig_lo, sig_hi)
            rm.add(X, E, ~rm.collide(X, m), m)
            if goals < 4 * settings.goal_samples:
                goals += _goal_states(problem, rm, rng, 1)
            stats.batches += 1
        first = False
        joined, bott = rm.solve()
        while joined and bott < best_bott:
            idx, w = rm.path()
            path = rm.X[idx]
            tc = time.perf_counter()
            cert = problem.certify(path)
            stats.certify_s += time.perf_counter() - tc
            stats.certificates += 1
            if cert.valid:
                best_path, best_bott = path.copy(), bott
                local_path, local_w = path.copy(), w.copy()
                rm.limit = bott
                now = time.perf_counter() - t0
                trace.append((now, int(rm.cnt[core.N_DRAWN]), bott - problem.e_start))
                if cert.cost < best_cost:
                    best_cost = cert.cost
                    bounds.append((now, cert.cost))
                break
            stats.certificate_failures += 1
            i = _failing_edge(problem, path)
            log.info("%s: roadmap path failed the certificate at edge %d (%s): dropped",
                     problem.name, i, cert.failure)
            if i < 0 or not rm.drop_edge(int(idx[i]), int(idx[i + 1])):
                break
            joined, bott = rm.solve()
    stats.roadmap_s = time.perf_counter() - t0
    trace.append((stats.roadmap_s, int(rm.cnt[core.N_DRAWN]),
                  best_bott - problem.e_start if best_path is not None else math.inf))
    wall = stats.roadmap_s
    path = best_path
    if refine > 0 and path is not None:
        path, wall = _refined(problem, path, budget.time_s - wall, refine_its, seed, trace,
                              wall, bounds, stats)
    c = rm.cnt
    stats.samples, stats.nodes = int(c[core.N_DRAWN]), rm.n
    stats.states_checked, stats.edges_checked = int(c[core.N_STATES]), int(c[core.N_EDGES])
    stats.edges_valid = int(c[core.N_VALID])
    stats.rejected = {"energy": int(c[core.N_REJ_E]), "collision": int(c[core.N_REJ_C])}
    counters = Counters(validity_checks=stats.states_checked, motion_checks=stats.edges_checked,
                        motion_costs=stats.edges_checked)
    result = certified_result(
        problem, path, estimator="roadmap", planner=None if stats.compiled else "batched",
        seed=seed, counters=counters, wall_time_s=wall, trace=trace, iterations=stats.samples,
        planner_cost=best_bott - problem.e_start if best_path is not None else math.inf,
        frame=frame, bound_trace=bounds)
    return result, stats, rm


def _refined(problem: EscapeProblem, path: np.ndarray, time_s: float, iterations: int | None,
             seed: int, trace: list, wall: float, bounds: list, stats: RoadmapStats):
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


@register("roadmap")
def roadmap(problem: EscapeProblem, *, budget: Budget | None = None, seed: int = 0,
            samples_per_batch: int = 100, k_factor: float = 1.0, k_max: int = 64,
            neighbour_slack: float = 2.0, local_fraction: float = 0.5,
            sigma_min: float | None = None, sigma_max: float | None = None,
            goal_samples: int = 16, dense_edges: bool = False,
            seed_path: bool = False, refine: float = 0.0, gamma: float = 0.0,
            frame: int = 0) -> EscapeResult:
    """The bottleneck-roadmap estimate of the escape energy (module docstring).

    Parameters are those of :class:`RoadmapSettings`, plus ``seed_path`` (start from the
    best certified seed path of :func:`sfx.seeds.best_seed`), ``refine`` (fraction of
    the budget spent lowering the final path's bottleneck, :mod:`sfx.refine`) and
    ``gamma``, which must be 0: the bottleneck path is optimal for the energy cost only.
    """
    if gamma != 0:
        raise InvalidConfig("estimator.gamma", gamma,
                            "0: the roadmap's bottleneck path minimises the energy cost only "
                            "(use estimator=optimal for the hybrid cost)")
    settings = RoadmapSettings(samples_per_batch=samples_per_batch, k_factor=k_factor,
                               k_max=k_max, neighbour_slack=neighbour_slack,
                               local_fraction=local_fraction, sigma_min=sigma_min,
                               sigma_max=sigma_max, goal_samples=goal_samples,
                               dense_edges=dense_edges)
    return run_roadmap(problem, budget=budget, seed=seed, settings=settings,
                       seed_path=seed_path, refine=refine, frame=frame)[0]
