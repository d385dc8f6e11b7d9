"""Iterative sublevel-set search: conservative search (Algo. 1) and binary search (Algo. 2).

Both run RRT inside the sublevel set X_e(x_init) of Eq. 3 (validity: collision-free and
E <= E(x_init) + e, edges included) for ``iteration_time_s`` per search, or, when
``iterations_per_search`` is set, for that many planner iterations per search: then a run
with an iteration budget (``budget.iterations``) and a fixed seed is deterministic, whatever
the machine's speed (``budget.time_s`` stays a safety net and must not bind).
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np

from sfx.errors import InvalidConfig
from sfx.estimators.base import Budget, certified_result, register
from sfx.planning import Counters, PlannerSettings, plan, planner_spec
from sfx.problem import EscapeProblem
from sfx.result import EscapeResult

log = logging.getLogger(__name__)


class _Search:
    """One RRT search after another, sharing the run's budget, counters and trace."""

    def __init__(self, problem, planner, settings, budget, seed, iteration_time_s,
                 iterations_per_search=None):
        planner_spec(planner, optimizing=False)
        if not (iteration_time_s > 0 and math.isfinite(iteration_time_s)):
            raise InvalidConfig(
                "estimator.iteration_time_s", iteration_time_s, "a positive number of seconds"
            )
        if iterations_per_search is not None and not (
            isinstance(iterations_per_search, int) and iterations_per_search > 0
        ):
            raise InvalidConfig("estimator.iterations_per_search", iterations_per_search,
                                "a positive integer or null")
        self.per_search = iterations_per_search
        self.problem, self.planner = problem, planner
        self.settings = settings or PlannerSettings()
        self.budget = budget or Budget()
        self.seed, self.dt = seed, iteration_time_s
        self.counters = Counters()
        self.t0 = time.perf_counter()
        self.k = 0
        self.iterations = 0
        self.trace: list[tuple[float, int, float]] = []

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def exhausted(self) -> bool:
        it = self.budget.iterations
        return self.elapsed() >= self.budget.time_s or (it is not None and self.iterations >= it)

    def search(self, e: float) -> tuple[np.ndarray | None, float]:
        """RRT in X_e; returns a certified path and its C(sigma), or (None, inf)."""
        remaining = self.budget.time_s - self.elapsed()
        it = None if self.budget.iterations is None else self.budget.iterations - self.iterations
        dt = remaining
        if self.per_search is None:
            dt = min(self.dt, remaining)
        else:  # bounded by iterations only: deterministic for a fixed seed
            it = self.per_search if it is None else min(it, self.per_search)
        out = plan(
            self.problem, self.planner, self.settings, max(dt, 1e-3),
            iterations=it, objective="feasible", energy_limit=e,
            seed=self.seed * 1_000_003 + self.k, counters=self.counters,
            trace_interval_s=self.budget.trace_interval_s,
        )
        self.k += 1
        self.iterations += out.iterations
        if out.path is None:
            return None, math.inf
        cert = self.problem.certify(out.path)
        if not cert.valid:
            log.warning("RRT path failed certification (%s); ignored", cert.failure)
            return None, math.inf
        return out.path, cert.cost

    def record(self, best: float) -> None:
        self.trace.append((self.elapsed(), self.iterations, best))


def _below(e: float) -> float:
    """Threshold strictly below e, so the next path must improve on the last."""
    return e - max(1e-12, 1e-9 * abs(e)) if math.isfinite(e) else e


@register("conservative")
def conservative(
    problem: EscapeProblem,
    *,
    planner: str = "rrt",
    settings: PlannerSettings | None = None,
    budget: Budget | None = None,
    seed: int = 0,
    iteration_time_s: float = 1.0,
    iterations_per_search: int | None = None,
    frame: int = 0,
) -> EscapeResult:
    """Algo. 1: shrink the upper bound e^ on each path found until the budget ends.

    Each RRT search gets ``iteration_time_s`` seconds or, if set, ``iterations_per_search``
    planner iterations (see the module docstring).
    """
    s = _Search(problem, planner, settings, budget, seed, iteration_time_s,
                iterations_per_search)
    e_hat, best = math.inf, None
    while not s.exhausted() and not (e_hat <= 1e-12):
        path, c = s.search(_below(e_hat))
        if path is not None and c < e_hat:
            e_hat, best = c, path
        s.record(e_hat)
    return certified_result(
        problem, best, estimator="conservative", planner=planner, seed=seed,
        counters=s.counters, wall_time_s=s.elapsed(), trace=s.trace, iterations=s.iterations,
        planner_cost=e_hat, frame=frame,
    )


@register("binary")
def binary(
    problem: EscapeProblem,
    *,
    planner: str = "rrt",
    settings: PlannerSettings | None = None,
    budget: Budget | None = None,
    seed: int = 0,
    iteration_time_s: float = 1.0,
    e_eps: float | None = None,
    e_max: float | None = None,
    iterations_per_search: int | None = None,
    frame: int = 0,
) -> EscapeResult:
    """Algo. 2: bisection on e between e- and e+, with the e- reset rule.

    ``e+`` starts at ``e_max`` or, if not given, at the cost of a first unconstrained
    RRT path. The search stops at the budget, at e+ ~ 0, or when e+ - e- < ``e_eps``
    (default: 1e-3 of the first e+). The final ``e-`` is returned as a *probabilistic*
    lower bound: a failed search within a finite budget does not prove that no path exists.
    Each search is bounded as in :func:`conservative`.
    """
    s = _Search(problem, planner, settings, budget, seed, iteration_time_s,
                iterations_per_search)
    e_minus, e_plus, best = 0.0, math.inf, None
    if e_max is not None:
        if not (e_max > 0 and math.isfinite(e_max)):
            raise InvalidConfig("estimator.e_max", e_max, "a positive energy in J, or null")
        e_plus = float(e_max)
    if e_eps is not None and not (e_eps > 0 and math.isfinite(e_eps)):
        raise InvalidConfig("estimator.e_eps", e_eps, "a positive energy in J, or null")
    while best is None and not s.exhausted():
        path, c = s.search(e_plus)
        if path is not None:
            best, e_plus = path, c
        s.record(e_plus if best is not None else math.inf)
    eps = e_eps if e_eps is not None else 1e-3 * (e_plus if math.isfinite(e_plus) else 1.0)
    while (best is not None and not s.exhausted() and e_plus > 1e-12
           and e_plus - e_minus >= eps):
        e_hat = 0.5 * (e_plus + e_minus)
        path, c = s.search(e_hat)
        if path is not None:
            if c < e_plus:
                e_plus, best = c, path
            if c < e_minus:
                e_minus = 0.0
        else:
            e_minus = e_hat
        s.record(e_plus)
    return certified_result(
        problem, best, estimator="binary", planner=planner, seed=seed, counters=s.counters,
        wall_time_s=s.elapsed(), trace=s.trace, iterations=s.iterations, planner_cost=e_plus,
        lower_bound=e_minus if best is not None else None,
        lower_bound_kind="probabilistic" if best is not None else None, frame=frame,
    )
