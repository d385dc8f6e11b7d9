"""OMPL glue, part 2: the anytime run behind the energy-biased search (Eq. 6).

:func:`plan` builds the run's OMPL objects (:class:`~sfx.planning.ompl_setup.OmplSetup`)
and hands them to an :class:`AnytimeRun`, which reads against the paper as follows.
The planner minimises the max-energy cost c(sigma) = max over sigma of E - E(x_init)
(Eq. 6); OMPL calls the run's termination condition (:meth:`AnytimeRun.tick`) once per
iteration, and every ``trace_interval_s`` (or every 1/200 of an iteration budget) the
run records the planner's best cost (:meth:`AnytimeRun.record`). When it improved, the
planner is stopped for a moment, its path certified densely (Eq. 4,
:meth:`AnytimeRun.keep_certified`: only certified paths count), and with sublevel
pruning the validity set shrinks to the sublevel set X_c(x_init) of Eq. 3 below the new
bound. The run ends at the time or iteration budget, or when the early-stop predicate
says so.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable

import numpy as np

from sfx import progress
from sfx.errors import InvalidConfig
from sfx.planning.ompl_setup import OmplSetup, PlanImpl, PlannerOverrun
from sfx.planning.registry import (
    Counters,
    PlannerSettings,
    PlanOutcome,
    path_cost,
    path_length,
    planner_spec,
)
from sfx.problem import EscapeProblem

__all__ = ["AnytimeRun", "plan"]

log = logging.getLogger(__name__)

STALL_CALLS = 2_000_000
"""With an iteration budget: cost combinations between two of the planner's termination
checks after which it counts as stuck (:class:`~sfx.planning.ompl_setup.PlannerOverrun`;
BIT*'s rejection sampler with the hybrid cost, ~1-4 s of Python). Normal BIT* iterations
on the benchmarks stay far below it (measured: see ``tests/planning``)."""


class AnytimeRun:
    """One anytime planner run on an :class:`OmplSetup` (see the module docstring).

    Attributes
    ----------
    n : planner iterations so far (calls of the termination condition).
    best : the planner's best cost recorded so far.
    trace : rows ``(time_s, iterations, best cost)``.
    kept_path, kept_cost : the best certified path and its cost (C(sigma) + gamma c_l).
    bound_trace : rows ``(time_s, certified cost)`` each time a better path certified.
    """

    def __init__(self, setup: OmplSetup, *, time_s: float, iterations: int | None,
                 feasible: bool, gamma: float, energy_limit: float, prune_sublevel: bool,
                 trace_interval_s: float, stop: Callable[[float], bool] | None) -> None:
        self.setup, self.problem = setup, setup.problem
        self.time_s, self.iterations = time_s, iterations
        self.feasible, self.gamma = feasible, gamma
        self.energy_limit, self.prune = energy_limit, prune_sublevel
        self.trace_interval_s, self.stop = trace_interval_s, stop
        self.n, self.next_trace, self.best = 0, 0.0, math.inf
        self.done = False
        self.trace: list[tuple[float, int, float]] = []
        self.bound_trace: list[tuple[float, float]] = []
        self.kept_path: np.ndarray | None = None
        self.kept_cost = math.inf
        # with an iteration budget, sample the trace by iterations: runs are deterministic
        self.every = None if iterations is None else max(1, iterations // 200)
        self.t0 = self.deadline = 0.0

    # ------------------------------------------------------------------ the bound to beat
    def seed(self, path: np.ndarray) -> None:
        """A path known before planning (a seed): if it certifies it is the bound to beat,
        and with sublevel pruning the planner samples below it from the start."""
        cert = self.problem.certify(path)
        if cert.valid:
            c = cert.cost + self.gamma * path_length(path)
            self.kept_path, self.kept_cost = np.asarray(path), c
            self.best = c
            self.trace.append((0.0, 0, c))
            self.bound_trace.append((0.0, c))
            progress.report(c, 0)
            if self.prune:
                self.setup.set_energy_limit(min(self.energy_limit, c))

    # ------------------------------------------------------------------ callbacks
    def keep_certified(self) -> None:
        """Keep the best path that passes the dense certificate (Eq. 4): a later, better
        path that grazes an obstacle between checked states must not lose it."""
        path = self.setup.solution()
        cert = self.problem.certify(path)
        if cert.valid:
            cost = cert.cost + self.gamma * path_length(path)
            if cost < self.kept_cost:
                self.kept_path, self.kept_cost = path, cost
                self.bound_trace.append((time.perf_counter() - self.t0, cost))
                progress.report(cost, self.n)

    def record(self, now: float) -> bool:
        """Trace the planner's best cost; True when it improved (then, with pruning, the
        sublevel set X_c(x_init) of Eq. 3 shrinks to the new bound)."""
        b = self.setup.best_cost()
        if b < self.best or not self.trace:
            improved = b < self.best
            self.best = b
            self.trace.append((now - self.t0, self.n, b))
            if improved and self.prune:
                self.setup.set_energy_limit(min(self.energy_limit, b))
            return improved
        return False

    def tick(self) -> bool:
        """OMPL's termination condition, once per iteration: True stops the planner (the
        budget is spent, or a better path waits to be certified)."""
        self.n += 1
        if self.setup.objective is not None:
            self.setup.objective.calls_at_tick = self.setup.objective._calls
        now = time.perf_counter()
        if (self.iterations is not None and self.n >= self.iterations) or now >= self.deadline:
            self.done = True
            return True
        if self.feasible:
            return False
        due = now >= self.next_trace if self.every is None else self.n % self.every == 0
        if due:
            self.next_trace = now + self.trace_interval_s
            if self.record(now):
                # hand back to run(), which certifies the new path
                if self.stop is not None and self.stop(self.best):
                    self.done = True
                return True
        return False

    # ------------------------------------------------------------------ the loop
    def run(self) -> PlanOutcome:
        """Solve, certify, repeat until the budget ends; the outcome (uncertified cost)."""
        setup = self.setup
        self.t0 = time.perf_counter()
        self.deadline = self.t0 + self.time_s
        if setup.objective is not None:
            setup.objective.hard_deadline = self.deadline + max(1.0, 0.2 * self.time_s)
            if self.iterations is not None:  # stuck is a count then: deterministic
                setup.objective.stall_calls = STALL_CALLS
        overrun = False
        while not self.done:
            n_before = self.n
            try:
                setup.solve(self.tick)
            except PlannerOverrun as err:
                log.warning("%s stopped: %s; keeping the best certified path", setup.spec.cls,
                            err)
                overrun = True
                break
            if self.feasible:
                break
            if setup.pdef.hasExactSolution():
                self.keep_certified()
            # a planner may return without consulting the termination condition (nothing
            # left to do): the budget is enforced here too, and a call that did no work ends
            if self.n == n_before or time.perf_counter() >= self.deadline:
                break
        now = time.perf_counter()
        if not overrun:
            self.record(now)
            if not self.feasible and setup.pdef.hasExactSolution():
                self.keep_certified()
        path = self.kept_path
        if path is None and not overrun and setup.pdef.hasExactSolution():
            # feasible search, or nothing certified yet: hand the path over to be certified
            path = setup.solution()
        cost = self.best if path is not None else math.inf
        if path is not None and not math.isfinite(cost):
            cost = path_cost(self.problem, path, self.gamma)
        counters = setup.validity.counters
        out = PlanOutcome(path, cost, self.trace, self.n, now - self.t0, counters, overrun,
                          self.bound_trace)
        setup.release()
        return out


def plan(
    problem: EscapeProblem,
    planner: str,
    settings: PlannerSettings,
    time_s: float,
    *,
    iterations: int | None = None,
    objective: str = "energy",
    gamma: float = 0.0,
    energy_limit: float = math.inf,
    seed: int = 0,
    trace_interval_s: float = 0.05,
    counters: Counters | None = None,
    stop: Callable[[float], bool] | None = None,
    prune_sublevel: bool = False,
    initial_path: np.ndarray | None = None,
    impl: PlanImpl | None = None,
) -> PlanOutcome:
    """Run one OMPL planner on a problem.

    Parameters
    ----------
    objective : ``"energy"`` (Eq. 6 with gamma = 0, or the hybrid cost for gamma > 0)
        or ``"feasible"`` (no objective: any path, as RRT in Algo. 1 and 2).
    energy_limit : sublevel-set threshold e of Eq. 3 for validity (J; inf: none).
    iterations : stop after this many planner iterations (deterministic budget).
    stop : optional early-stop predicate on the best cost so far.
    prune_sublevel : once a path of cost c is known, treat states and edges above
        E(x_init) + c as invalid. No such state lies on a better path (every cost is at
        least the energy cost), so optimality is kept while samples concentrate in the
        sublevel set X_c(x_init) of Eq. 3 (an informed sampler for the max-energy cost).
    initial_path : a path known before planning (e.g. :func:`sfx.seeds.best_seed`); if it
        passes the certificate it is the bound to beat from the start.
    impl : how OMPL is driven (:class:`PlanImpl`; the benchmarks' baselines).

    The seed is set through ``ompl.util.RNG.setSeed`` before any OMPL sampler exists.
    """
    spec = planner_spec(planner)
    if not (time_s > 0 and math.isfinite(time_s)):
        raise InvalidConfig("budget.time_s", time_s, "a positive, finite number of seconds")
    setup = OmplSetup(problem, spec, settings, objective=objective, gamma=gamma,
                      energy_limit=energy_limit, seed=seed, counters=counters or Counters(),
                      impl=impl or PlanImpl())
    run = AnytimeRun(setup, time_s=time_s, iterations=iterations,
                     feasible=objective == "feasible", gamma=gamma, energy_limit=energy_limit,
                     prune_sublevel=prune_sublevel, trace_interval_s=trace_interval_s,
                     stop=stop)
    if initial_path is not None:
        run.seed(initial_path)
    return run.run()
