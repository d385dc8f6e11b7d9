"""Binary search (Algo. 2): bisection on the sublevel threshold e between e- and e+.

A search in X_e(x_init) (Eq. 3) that finds a path lowers e+ to its certified cost; one
that fails raises e- to e (the reset rule drops e- when a path below it appears). The
final e- is a *probabilistic* lower bound: a failed search within a finite budget does
not prove that no path exists.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from sfx.errors import InvalidConfig
from sfx.estimators.base import Budget, certified_result, configured, register
from sfx.estimators.sublevel import SublevelSearch
from sfx.planning import PlannerSettings
from sfx.problem import EscapeProblem
from sfx.result import EscapeResult

__all__ = ["BinaryEstimator", "binary"]


@dataclass
class BinaryEstimator:
    """Algo. 2 settings: ``planner``, ``iteration_time_s`` (s) and
    ``iterations_per_search`` as in :class:`~sfx.estimators.conservative.ConservativeEstimator`;
    ``e_eps`` (stop when e+ - e- < e_eps) and ``e_max`` (the first e+) in J, null:
    automatic (1e-3 of the first e+; the cost of a first unconstrained path)."""

    name: str = "binary"
    planner: str = "rrt"
    iteration_time_s: float = 1.0
    iterations_per_search: int | None = None
    e_eps: float | None = None
    e_max: float | None = None


@register("binary", BinaryEstimator)
def binary(
    problem: EscapeProblem,
    config: BinaryEstimator | None = None,
    *,
    settings: PlannerSettings | None = None,
    budget: Budget | None = None,
    seed: int = 0,
    frame: int = 0,
    **overrides: Any,
) -> EscapeResult:
    """Algo. 2: bisection on e between e- and e+, with the e- reset rule.

    ``e+`` starts at ``e_max`` or, if not given, at the cost of a first unconstrained
    RRT path. The search stops at the budget, at e+ ~ 0, or when e+ - e- < ``e_eps``
    (default: 1e-3 of the first e+). The final ``e-`` is returned as a *probabilistic*
    lower bound: a failed search within a finite budget does not prove that no path exists.
    Each search is bounded as in :func:`sfx.estimators.conservative.conservative`;
    ``overrides`` set fields of the :class:`BinaryEstimator` config by name.
    """
    cfg = configured(BinaryEstimator, config, overrides)
    planner, e_eps, e_max = cfg.planner, cfg.e_eps, cfg.e_max
    s = SublevelSearch(problem, planner, settings, budget, seed, cfg.iteration_time_s,
                       cfg.iterations_per_search)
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
        budget=s.budget, t_start=s.t0, certificate=s.certificate(best),
    )
