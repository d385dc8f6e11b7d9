"""Shared pieces of the estimators: budgets, certification, the registry.

Each estimator module declares its configuration dataclass (the schema of
``conf/estimator/<name>.yaml``, fields with units) and registers its function with it:
``@register("name", Config)``. The function takes the problem, its config and the run's
budget, seed and frame; keyword arguments named like config fields override the config
(``estimate("optimal", problem, gamma=0.1)``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import Any, TypeVar

import numpy as np

from sfx.errors import InvalidBudget, UnknownName
from sfx.planning import Counters, path_length
from sfx.problem import Certificate, EscapeProblem
from sfx.result import EscapeResult


@dataclass(frozen=True)
class Budget:
    """Compute budget of one run.

    Attributes
    ----------
    time_s : wall-time budget, seconds (> 0). It covers the whole run: the seed search,
        planning, refinement and the final certificate; a run that goes past it by more
        than :data:`OVERRUN_FRACTION` of it or :data:`OVERRUN_MIN_S` says so in its
        result (``over_budget``).
    iterations : optional planner-iteration budget; with a fixed seed it makes a run
        deterministic whatever the machine's speed (``time_s`` is then a safety net).
    trace_interval_s : spacing of anytime-trace samples, seconds.
    """

    time_s: float = 10.0
    iterations: int | None = None
    trace_interval_s: float = 0.05

    def __post_init__(self) -> None:
        if not (isinstance(self.time_s, int | float) and self.time_s > 0
                and math.isfinite(self.time_s)):
            raise InvalidBudget("budget.time_s", self.time_s, "a positive number of seconds")
        if self.iterations is not None and not (
            isinstance(self.iterations, int) and self.iterations > 0
        ):
            raise InvalidBudget("budget.iterations", self.iterations, "a positive integer or null")
        if not self.trace_interval_s > 0:
            raise InvalidBudget(
                "budget.trace_interval_s", self.trace_interval_s, "a positive number of seconds"
            )


OVERRUN_FRACTION = 0.05
OVERRUN_MIN_S = 0.5
"""A run is over budget when its wall time exceeds ``budget.time_s`` by more than this
fraction of it or this many seconds, whichever is larger."""


def budget_overrun(time_s: float, wall_time_s: float) -> tuple[float, bool]:
    """How far (s) a run of ``wall_time_s`` went past its budget ``time_s``, and whether
    that is more than the tolerance (:data:`OVERRUN_FRACTION`, :data:`OVERRUN_MIN_S`)."""
    over = max(0.0, float(wall_time_s) - float(time_s))
    return over, over > max(OVERRUN_FRACTION * float(time_s), OVERRUN_MIN_S)


def certified_result(
    problem: EscapeProblem,
    path: np.ndarray | None,
    *,
    estimator: str,
    planner: str | None,
    seed: int,
    counters: Counters,
    wall_time_s: float,
    trace: list,
    iterations: int = 0,
    planner_cost: float = math.inf,
    gamma: float = 0.0,
    lower_bound: float | None = None,
    lower_bound_kind: str | None = None,
    scenario: str = "",
    frame: int = 0,
    bound_trace: list | None = None,
    budget: Budget | None = None,
    t_start: float | None = None,
    certificate: Certificate | None = None,
) -> EscapeResult:
    """Certify ``path`` (Eq. 4, dense re-check) and pack an :class:`EscapeResult`.

    ``bound_trace``: rows ``(time_s, certified bound)``; by default the trace's finite
    values (the sublevel searches trace the cost of certified paths only).
    ``certificate``: the path's certificate if the run has it already (it is not
    recomputed). ``t_start``: the run's start (``time.perf_counter()``); the wall time is
    then measured to the end of the certificate, and with ``budget`` the result says
    whether the run kept to it (:func:`budget_overrun`).
    """
    if bound_trace is None:
        bound_trace = [(float(t), float(c)) for t, _, c in trace if math.isfinite(c)]
    energy, certified, note, length, hybrid = math.inf, False, "no path found", None, None
    n_cert = 0
    if path is not None:
        cert = certificate if certificate is not None else problem.certify(path)
        n_cert = cert.n_checks
        certified, note = cert.valid, cert.failure
        if cert.valid:
            energy = cert.cost
            length = path_length(path)
            hybrid = energy + gamma * length
    if t_start is not None:
        wall_time_s = time.perf_counter() - t_start
    over, flagged = (0.0, False) if budget is None else budget_overrun(budget.time_s,
                                                                       wall_time_s)
    return EscapeResult(
        scenario=scenario or problem.name,
        frame=frame,
        estimator=estimator,
        planner=planner,
        seed=seed,
        escape_energy=energy,
        certified=certified,
        e_start=problem.e_start,
        lower_bound=lower_bound,
        lower_bound_kind=lower_bound_kind,
        planner_cost=planner_cost,
        gamma=gamma,
        path_length=length,
        hybrid_cost=hybrid,
        wall_time_s=wall_time_s,
        iterations=iterations,
        n_validity_checks=counters.validity_checks + n_cert,
        n_motion_checks=counters.motion_checks,
        n_edges=counters.motion_costs,
        trace=trace,
        bound_trace=[(float(t), float(c)) for t, c in bound_trace],
        path=path if certified else None,
        certificate_note=note,
        budget_time_s=None if budget is None else float(budget.time_s),
        budget_overrun_s=over,
        over_budget=flagged,
    )


EstimatorFn = Callable[..., EscapeResult]
ESTIMATORS: dict[str, EstimatorFn] = {}
"""Estimator functions by name (filled as their modules are imported)."""
CONFIGS: dict[str, type] = {}
"""Their configuration dataclasses by name."""
MODULES = ("optimal", "conservative", "binary", "grid", "roadmap")
"""The estimator modules of :mod:`sfx.estimators`."""

C = TypeVar("C")


def register(name: str, config: type | None = None) -> Callable[[EstimatorFn], EstimatorFn]:
    """Register an estimator function (and its config dataclass) under ``name``."""
    def deco(fn: EstimatorFn) -> EstimatorFn:
        ESTIMATORS[name] = fn
        if config is not None:
            CONFIGS[name] = config
        return fn

    return deco


def configured(cls: type[C], config: C | None, overrides: dict[str, Any]) -> C:
    """``config`` (default: ``cls()``) with ``overrides`` applied; an unknown key is a
    TypeError naming the valid ones; every numeric field is checked
    (:func:`sfx.validate.check_schema`)."""
    cfg = config if config is not None else cls()
    if overrides:
        valid = {f.name for f in fields(cls)} - {"name"}  # type: ignore[arg-type]
        bad = sorted(set(overrides) - valid)
        if bad:
            raise TypeError(f"{cls.__name__}: unknown setting(s) {bad}; valid are "
                            f"{sorted(valid)}")
        cfg = replace(cfg, **overrides)  # type: ignore[type-var]
    from sfx.validate import check_schema

    check_schema(cfg, "estimator")  # the schema-derived checks, for API callers too
    return cfg


def load_all() -> None:
    """Import every estimator module (registration)."""
    import importlib

    for m in MODULES:
        importlib.import_module(f"sfx.estimators.{m}")


def estimate(name: str, problem: EscapeProblem, **kwargs: Any) -> EscapeResult:
    """Run estimator ``name`` on ``problem``; unknown names list the valid ones."""
    load_all()
    if name not in ESTIMATORS:
        raise UnknownName("estimator", name, ESTIMATORS)
    return ESTIMATORS[name](problem, **kwargs)
