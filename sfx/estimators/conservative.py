"""Conservative search (Algo. 1): RRT within a shrinking sublevel set.

Each search looks for any path inside X_e(x_init) (Eq. 3) with e just below the best
bound so far; a path found lowers the bound to its certified cost C(sigma) (Eq. 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from sfx.estimators.base import Budget, certified_result, configured, register
from sfx.estimators.sublevel import SublevelSearch, below
from sfx.planning import PlannerSettings
from sfx.problem import EscapeProblem
from sfx.result import EscapeResult

__all__ = ["ConservativeEstimator", "conservative"]


@dataclass
class ConservativeEstimator:
    """Algo. 1 settings.

    Attributes
    ----------
    planner : the feasibility planner of each search (``rrt`` as in the paper, or
        ``rrtconnect``); the top-level ``planner`` group configures the optimal estimator.
    iteration_time_s : each RRT search's budget (s).
    iterations_per_search : (null: off) bounds each search by planner iterations instead
        of ``iteration_time_s``: with ``budget.iterations`` and a seed the run is
        deterministic.
    """

    name: str = "conservative"
    planner: str = "rrt"
    iteration_time_s: float = 1.0
    iterations_per_search: int | None = None


@register("conservative", ConservativeEstimator)
def conservative(
    problem: EscapeProblem,
    config: ConservativeEstimator | None = None,
    *,
    settings: PlannerSettings | None = None,
    budget: Budget | None = None,
    seed: int = 0,
    frame: int = 0,
    **overrides: Any,
) -> EscapeResult:
    """Algo. 1: shrink the upper bound e^ on each path found until the budget ends.

    Each RRT search gets ``iteration_time_s`` seconds or, if set, ``iterations_per_search``
    planner iterations (:mod:`sfx.estimators.sublevel`); ``overrides`` set fields of the
    :class:`ConservativeEstimator` config by name.
    """
    cfg = configured(ConservativeEstimator, config, overrides)
    planner = cfg.planner
    s = SublevelSearch(problem, planner, settings, budget, seed, cfg.iteration_time_s,
                       cfg.iterations_per_search)
    e_hat, best = math.inf, None
    while not s.exhausted() and not (e_hat <= 1e-12):  # Algo. 1, line 2
        path, c = s.search(below(e_hat))  # RRT in X_e with e just below e^ (line 3)
        if path is not None and c < e_hat:  # a path: its C(sigma) is the new e^ (lines 4-5)
            e_hat, best = c, path
        s.record(e_hat)
    return certified_result(
        problem, best, estimator="conservative", planner=planner, seed=seed,
        counters=s.counters, wall_time_s=s.elapsed(), trace=s.trace, iterations=s.iterations,
        planner_cost=e_hat, frame=frame, budget=s.budget, t_start=s.t0,
        certificate=s.certificate(best),
    )
