"""Energy-biased optimal search (Sec. IV, Eq. 6; appendix Algo. 3) on OMPL planners."""

from __future__ import annotations

import math

from sfx.errors import InvalidConfig
from sfx.estimators.base import Budget, certified_result, register
from sfx.planning import PlannerSettings, plan, planner_spec
from sfx.problem import EscapeProblem
from sfx.result import EscapeResult


@register("optimal")
def optimal(
    problem: EscapeProblem,
    *,
    planner: str = "bitstar",
    settings: PlannerSettings | None = None,
    budget: Budget | None = None,
    seed: int = 0,
    gamma: float = 0.0,
    prune_sublevel: bool = True,
    frame: int = 0,
) -> EscapeResult:
    """Minimise the max-energy cost (hybrid with path length when ``gamma > 0``).

    Parameters
    ----------
    planner : any asymptotically optimal planner of :data:`sfx.planning.PLANNERS`.
    gamma : mixture parameter of the hybrid cost c_e + gamma c_l (0: energy only).
    prune_sublevel : restrict sampling to the sublevel set of the best path so far
        (:func:`sfx.planning.plan`); False runs the plain planner.
    """
    planner_spec(planner, optimizing=True)
    if not (gamma >= 0 and math.isfinite(gamma)):
        raise InvalidConfig("estimator.gamma", gamma, "a finite number >= 0")
    budget = budget or Budget()
    out = plan(
        problem,
        planner,
        settings or PlannerSettings(),
        budget.time_s,
        iterations=budget.iterations,
        objective="energy",
        gamma=gamma,
        seed=seed,
        trace_interval_s=budget.trace_interval_s,
        prune_sublevel=prune_sublevel,
    )
    result = certified_result(
        problem,
        out.path,
        estimator="optimal",
        planner=planner,
        seed=seed,
        counters=out.counters,
        wall_time_s=out.wall_time_s,
        trace=out.trace,
        iterations=out.iterations,
        planner_cost=out.planner_cost,
        gamma=gamma,
        frame=frame,
    )
    result.planner_overrun = out.overrun
    return result
