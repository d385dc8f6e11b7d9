"""Energy-biased optimal search (Sec. IV, Eq. 6; appendix Algo. 3) on OMPL planners."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from sfx.errors import InvalidConfig
from sfx.estimators.base import Budget, certified_result, configured, register
from sfx.planning import Counters, PlannerSettings, planner_spec
from sfx.problem import EscapeProblem
from sfx.result import EscapeResult
from sfx.seeds import ZERO_J, evaluate

__all__ = ["OptimalEstimator", "optimal"]


@dataclass
class OptimalEstimator:
    """Energy-biased optimal search (Eq. 6); ``gamma`` > 0 gives the hybrid cost.

    Attributes
    ----------
    gamma : mixture parameter of the hybrid cost c_e + gamma c_l (1/m; 0: energy only).
    refine : fraction of the budget (0..1) spent lowering the found path's bottleneck by
        local moves (:func:`sfx.refine.refine_bottleneck`) once the planner has a path;
        0 runs the planner alone (the paper's method). With an iteration budget, this
        fraction of ``budget.iterations`` are refinement proposals.
    seed_path : start the planner from the best certified seed path of
        :func:`sfx.seeds.evaluate` (lift / stretch-and-lift motions and the scenario's
        scripted escapes), if one is valid. Its search is part of ``budget.time_s``
        (which covers the whole run); a seed of cost 0 (up to rounding, ``ZERO_J``) ends the run.
    """

    name: str = "optimal"
    gamma: float = 0.0
    refine: float = 0.0
    """Fraction of the budget spent lowering the found path's bottleneck (0: off)."""
    seed_path: bool = False
    """Start from the best certified seed path (sfx.seeds), scripted escapes included."""


CERTIFICATE_RESERVE = 0.02
"""Fraction of the budget (at most 1 s) kept for the final certificate of a path that the
run has not certified yet."""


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

    ``budget.time_s`` covers the whole run: the seed search, the planner (the remaining
    time times ``1 - refine``), the refinement (the rest, less what the final
    certificate is expected to take) and the certificate. With ``budget.iterations`` the
    run is bounded by iterations and every phase may use the time left as a safety net.

    Parameters
    ----------
    config : the :class:`OptimalEstimator` settings (``overrides`` by field name).
    planner : any asymptotically optimal planner of :data:`sfx.planning.PLANNERS`.
    prune_sublevel : restrict sampling to the sublevel set of the best path so far
        (:func:`sfx.planning.plan`); False runs the plain planner.
    """
    from sfx.planning import plan

    t_start = time.perf_counter()
    cfg = configured(OptimalEstimator, config, overrides)
    gamma, refine, seed_path = cfg.gamma, cfg.refine, cfg.seed_path
    planner_spec(planner, optimizing=True)
    if not (gamma >= 0 and math.isfinite(gamma)):
        raise InvalidConfig("estimator.gamma", gamma, "a finite number >= 0")
    if not (0.0 <= refine < 1.0):
        raise InvalidConfig("estimator.refine", refine, "a fraction of the budget in [0, 1)")
    budget = budget or Budget()
    deadline = t_start + budget.time_s
    iterations = budget.iterations
    refine_its = None
    if iterations is not None and refine > 0:  # deterministic split of an iteration budget
        refine_its = int(round(refine * iterations))
        iterations = max(1, iterations - refine_its)
    found = None
    if seed_path:
        found = evaluate(problem, seed=seed)
    initial = None if found is None else found.path
    note = "" if found is None else found.note
    t_seed = time.perf_counter() - t_start
    if found is not None and found.path is not None and found.cost <= ZERO_J and gamma == 0.0:
        trace = [(t_seed, 0, 0.0)]
        result = certified_result(
            problem, found.path, estimator="optimal", planner=planner, seed=seed,
            counters=Counters(), wall_time_s=t_seed, trace=trace, frame=frame,
            planner_cost=0.0, bound_trace=[(t_seed, 0.0)], budget=budget, t_start=t_start,
            certificate=found.certificate)
        result.seed_path = note
        return result
    remaining = max(deadline - time.perf_counter(), 0.0)
    reserve = 0.0 if refine > 0 else min(CERTIFICATE_RESERVE * budget.time_s, 1.0)
    # an iteration budget bounds the run; its time is then a safety net for every phase
    plan_time = remaining if iterations is not None else remaining * (1.0 - refine) - reserve
    out = plan(
        problem,
        planner,
        settings or PlannerSettings(),
        max(plan_time, 1e-3),
        iterations=iterations,
        objective="energy",
        gamma=gamma,
        seed=seed,
        trace_interval_s=budget.trace_interval_s,
        prune_sublevel=prune_sublevel,
        initial_path=initial,
    )
    path, wall = out.path, time.perf_counter() - t_start
    trace = [(t + t_seed, it, c) for t, it, c in out.trace]
    bounds = [(t + t_seed, c) for t, c in out.bound_trace]
    certificate = None
    if refine > 0 and path is not None:
        path, wall, certificate = _refined(problem, path, deadline, refine_its, seed, trace,
                                           wall, bounds, t_start)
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
        budget=budget,
        t_start=t_start,
        certificate=certificate,
    )
    result.planner_overrun = out.overrun
    result.seed_path = note
    return result


def _refined(problem: EscapeProblem, path, deadline: float, iterations: int | None, seed: int,
             trace: list, wall: float, bounds: list, t_start: float):
    """The better certified path of ``path`` and its refinement (until ``deadline``, less
    what a certificate takes, or ``iterations`` proposals), the run's wall time so far (s)
    and that path's certificate; the trace gets a row and ``bounds`` the refinement's
    improvements below the planner's certified bound."""
    from sfx.refine import refine_bottleneck

    t0 = time.perf_counter()
    cert = problem.certify(path)
    reserve = 1.5 * (time.perf_counter() - t0)  # the refined path's certificate, about
    time_s = deadline - time.perf_counter() - reserve
    if iterations is None and time_s <= 0.0:
        return path, time.perf_counter() - t_start, cert
    ref = refine_bottleneck(problem, path, max(time_s, 0.0), seed=seed, iterations=iterations)
    new = problem.certify(ref.path)
    t_ref = time.perf_counter() - t_start - ref.wall_time_s
    wall = time.perf_counter() - t_start
    if new.valid and (not cert.valid or new.cost < cert.cost):
        # the refinement's proposals count as iterations: the trace's iteration column
        # then covers the whole run (convergence plots on an iteration axis)
        its = (trace[-1][1] if trace else 0) + ref.proposals
        trace.append((wall, its, new.cost))
        best = bounds[-1][1] if bounds else math.inf
        bounds.extend((t_ref + t, c) for t, c in ref.trace if c < best and c >= new.cost)
        if not bounds or bounds[-1][1] > new.cost:
            bounds.append((wall, new.cost))
        return ref.path, wall, new
    return path, wall, cert
