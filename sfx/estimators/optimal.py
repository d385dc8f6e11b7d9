"""Energy-biased optimal search (Sec. IV, Eq. 6; appendix Algo. 3) on OMPL planners."""

from __future__ import annotations

import math
import time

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
    refine: float = 0.0,
    seed_path: bool = False,
    frame: int = 0,
) -> EscapeResult:
    """Minimise the max-energy cost (hybrid with path length when ``gamma > 0``).

    Parameters
    ----------
    planner : any asymptotically optimal planner of :data:`sfx.planning.PLANNERS`.
    gamma : mixture parameter of the hybrid cost c_e + gamma c_l (0: energy only).
    prune_sublevel : restrict sampling to the sublevel set of the best path so far
        (:func:`sfx.planning.plan`); False runs the plain planner.
    refine : fraction of the budget (0..1) spent lowering the found path's bottleneck by
        local moves (:func:`sfx.refine.refine_bottleneck`) once the planner has a path;
        0 runs the planner alone (the paper's method).
    seed_path : start the planner from the best certified seed path of
        :func:`sfx.seeds.best_seed` (lift / stretch-and-lift motions), if one is valid.
        Its search is not charged to ``budget.time_s`` but is counted in the result's
        ``wall_time_s`` and trace times (they run from the estimator's start).
    """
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
        its = trace[-1][1] if trace else 0
        trace.append((wall, its, new.cost))
        best = bounds[-1][1] if bounds else math.inf
        bounds.extend((t_ref + t, c) for t, c in ref.trace if c < best and c >= new.cost)
        if not bounds or bounds[-1][1] > new.cost:
            bounds.append((wall, new.cost))
        return ref.path, wall
    return path, wall
