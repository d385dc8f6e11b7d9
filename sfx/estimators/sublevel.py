"""Iterative sublevel-set search, the machinery Algo. 1 (:mod:`sfx.estimators.conservative`)
and Algo. 2 (:mod:`sfx.estimators.binary`) share.

Both run RRT inside the sublevel set X_e(x_init) of Eq. 3 (validity: collision-free and
E <= E(x_init) + e, edges included) for ``iteration_time_s`` per search (at most the time
left of ``budget.time_s``, which covers the whole run, certificates included), or, when
``iterations_per_search`` is set, for that many planner iterations per search: then a run
with an iteration budget (``budget.iterations``) and a fixed seed is deterministic, whatever
the machine's speed (``budget.time_s`` stays a safety net and must not bind).
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np

from sfx import progress
from sfx.errors import InvalidConfig
from sfx.estimators.base import Budget
from sfx.planning import Counters, PlannerSettings, planner_spec
from sfx.problem import Certificate, EscapeProblem

__all__ = ["SublevelSearch", "below"]

log = logging.getLogger(__name__)


class SublevelSearch:
    """One RRT search after another, sharing the run's budget, counters and trace."""

    def __init__(self, problem: EscapeProblem, planner: str,
                 settings: PlannerSettings | None, budget: Budget | None, seed: int,
                 iteration_time_s: float, iterations_per_search: int | None = None) -> None:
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
        self.certificates: dict[int, Certificate] = {}
        """The certificate of each path :meth:`search` returned, by ``id(path)``."""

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
        from sfx.planning import plan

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
        self.certificates[id(out.path)] = cert
        return out.path, cert.cost

    def certificate(self, path: np.ndarray | None) -> Certificate | None:
        """The certificate :meth:`search` computed for ``path`` (None if it has none)."""
        return None if path is None else self.certificates.get(id(path))

    def record(self, best: float) -> None:
        self.trace.append((self.elapsed(), self.iterations, best))
        progress.report(best, self.iterations)  # (reporters show improvements only)


def below(e: float) -> float:
    """Threshold strictly below e, so the next path must improve on the last."""
    return e - max(1e-12, 1e-9 * abs(e)) if math.isfinite(e) else e

