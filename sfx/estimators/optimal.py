"""Energy-biased optimal search (Sec. IV, Eq. 6; appendix Algo. 3) on OMPL planners."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from sfx.errors import InvalidConfig
from sfx.estimators.base import Budget, certified_result, configured, register
from sfx.planning import PlannerSettings, planner_spec
from sfx.problem import EscapeProblem
from sfx.result import EscapeResult

__all__ = ["OptimalEstimator", "optimal"]


@dataclass
class OptimalEstimator:
    """Energy-biased optimal search (Eq. 6); ``gamma`` > 0 gives the hybrid cost.

    Attributes
    ----------
    gamma : mixture parameter of the hybrid cost c_e + gamma c_l (1/m; 0: energy only).
    refine : fraction of the budget (0..1) spent lowering the found path's bottleneck by
        local moves (:func:`sfx.refine.refine_bottleneck`) once the planner has a path;
        0 runs the planner alone (the paper's method).
    seed_path : start the planner from the best certified seed path of
        :func:`sfx.seeds.best_seed` (lift / stretch-and-lift motions), if one is valid.
        Its search is not charged to ``budget.time_s`` but is counted in the result's
        ``wall_time_s`` and trace times (they run from the estimator's start).
    """

    name: str = "optimal"
    gamma: float = 0.0
    refine: float = 0.0
    """Fraction of the budget spent lowering the found path's bottleneck (0: off)."""
    seed_path: bool = False
    """Start from the best certified lift / stretch-and-lift seed path (sfx.seeds)."""


@register("optimal", OptimalEstimator)
def optimal(
    problem: EscapeProblem,
    config: OptimalEstimator | None = None,
    *,
    planner: str = "bitstar",
    settings: PlannerSettings | None = None,
    budget: Budget | None = None,
    seed: int = 0,
    prune_sublevel: bool = True,
    frame: int = 0,
    **overrides: Any,
) -> EscapeResult:
    """Minimise the max-energy cost (hybrid with path length when ``gamma > 0``).

    Parameters
    ----------
    config : the :class:`OptimalEstimator` settings (``overrides`` by field name).
    planner : any asymptotically optimal planner of :data:`sfx.planning.PLANNERS`.
    prune_sublevel : restrict sampling to the sublevel set of the best path so far
        (:func:`sfx.planning.plan`); False runs the plain planner.
    """
    from sfx.planning import plan

    cfg = configured(OptimalEstimator, config, overrides)
    gamma, refine, seed_path = cfg.gamma, cfg.refine, cfg.seed_path
    planner_spec(planner, optimizing=True)
    if not (gamma >= 0 and math.isfinite(gamma)):
        raise InvalidConfig("estimator.gamma", gamma, "a finite number >= 0")
    if not (0.0 <= refine < 1.0):
        raise InvalidConfig("estimator.refine", refine, "a fraction of the budget in [0, 1)")
    budget = budget or Budget()
    iterations = budget.iterations
    refine_its = None
    if iterations is not None and refine > 0:  # deterministic split of an iteration budget
        refine_its = int(round(refine * iterations))
        iterations = max(1, iterations - refine_its)
    t_start = time.perf_counter()
    initial = None
    if seed_path:
        from sfx.seeds import best_seed

        initial = best_seed(problem, seed=seed)
    t_seed = time.perf_counter() - t_start  # outside the budget, but counted in the times
    out = plan(
        problem,
        planner,
        settings or PlannerSettings(),
        budget.time_s * (1.0 - refine),
        iterations=iterations,
        objective="energy",
        gamma=gamma,
        seed=seed,
        trace_interval_s=budget.trace_interval_s,
        prune_sublevel=prune_sublevel,
        initial_path=initial,
    )
    path, wall = out.path, out.wall_time_s + t_seed
    trace = [(t + t_seed, it, c) for t, it, c in out.trace]
    bounds = [(t + t_seed, c) for t, c in out.bound_trace]
    if refine > 0 and path is not None:
        path, wall = _refined(problem, path, budget.time_s - wall, refine_its, seed, trace, wall,
                              bounds)
    result = certified_result(
        problem,
        path,
        estimator="optimal",
        planner=planner,
        seed=seed,
        counters=out.counters,
        wall_time_s=wall,
        trace=trace,
        iterations=out.iterations,
        planner_cost=out.planner_cost,
        gamma=gamma,
        frame=frame,
        bound_trace=bounds,
    )
    result.planner_overrun = out.overrun
    return result


def _refined(problem: EscapeProblem, path, time_s: float, iterations: int | None, seed: int,
             trace: list, wall: float, bounds: list):
    """The better certified path of ``path`` and its refinement; the trace gets a row and
    ``bounds`` the refinement's improvements below the planner's certified bound."""
    from sfx.refine import refine_bottleneck

    cert = problem.certify(path)
    ref = refine_bottleneck(problem, path, max(time_s, 0.0), seed=seed, iterations=iterations)
    new = problem.certify(ref.path)
    t_ref = wall
    wall += ref.wall_time_s
    if new.valid and (not cert.valid or new.cost < cert.cost):
        # the refinement's proposals count as iterations: the trace's iteration column
        # then covers the whole run (convergence plots on an iteration axis)
        its = (trace[-1][1] if trace else 0) + ref.proposals
        trace.append((wall, its, new.cost))
        best = bounds[-1][1] if bounds else math.inf
        bounds.extend((t_ref + t, c) for t, c in ref.trace if c < best and c >= new.cost)
        if not bounds or bounds[-1][1] > new.cost:
            bounds.append((wall, new.cost))
        return ref.path, wall
    return path, wall
