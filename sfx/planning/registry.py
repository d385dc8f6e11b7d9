"""Planners by name, their typed settings, run counters and path costs: no OMPL here, so
that configurations compose without importing it (:mod:`sfx.planning.ompl_setup` drives
OMPL)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from sfx.errors import InvalidConfig, UnknownName

if TYPE_CHECKING:
    from sfx.problem import EscapeProblem

__all__ = ["FEASIBLE_PLANNERS", "OPTIMAL_PLANNERS", "PLANNERS", "Counters", "PlanOutcome",
           "PlannerSettings", "PlannerSpec", "path_cost", "path_length", "planner_spec"]


@dataclass(frozen=True)
class PlannerSpec:
    """An OMPL planner the suite can drive."""

    cls: str
    optimizing: bool
    anytime: bool = True


PLANNERS: dict[str, PlannerSpec] = {
    "bitstar": PlannerSpec("BITstar", True),
    "rrtstar": PlannerSpec("RRTstar", True),
    "informed_rrtstar": PlannerSpec("InformedRRTstar", True),
    "sorrtstar": PlannerSpec("SORRTstar", True),
    "rrt": PlannerSpec("RRT", False),
    "rrtconnect": PlannerSpec("RRTConnect", False),
}
"""Planners by config name.

Left out, as measured with the ompl 2.0.1 wheel: AIT*, ABIT*, EIT* (in libompl, not in
its Python bindings); PRM* (grows its roadmap in a second thread that calls the Python
validity checker while the solving thread holds the GIL: it deadlocks); FMT* and BFMT*
(segfault when the planner is destroyed after solving with a Python objective); AORRTC
(optimises path length whatever objective it is given: it never calls motionCost)."""

OPTIMAL_PLANNERS = sorted(k for k, v in PLANNERS.items() if v.optimizing)
FEASIBLE_PLANNERS = sorted(k for k, v in PLANNERS.items() if not v.optimizing)


def planner_spec(name: str, optimizing: bool | None = None) -> PlannerSpec:
    """Look a planner up by name; an unknown name lists the valid ones."""
    valid = PLANNERS if optimizing is None else {
        k: v for k, v in PLANNERS.items() if v.optimizing == optimizing
    }
    if name not in valid:
        kind = "planner" if optimizing is None else (
            "optimizing planner" if optimizing else "feasibility planner"
        )
        raise UnknownName(kind, name, valid)
    return valid[name]


@dataclass
class PlannerSettings:
    """Typed planner settings; ``None`` keeps OMPL's default.

    Also the schema of ``conf/planner/*.yaml`` (:class:`sfx.config.PlannerConfig` adds
    the planner's name).

    Attributes
    ----------
    samples_per_batch : BIT* samples per batch.
    rewire_factor : BIT*/RRT* rewiring radius factor.
    range : maximum edge length of tree planners (C-space units).
    goal_bias : probability of sampling the goal (RRT, RRT*).
    num_samples : FMT*/BFMT* number of samples.
    use_k_nearest : BIT* k-nearest (True) or r-disc (False) neighbourhoods.
    goal_samples : goal states BIT* draws up front (keep small: 10-100).
    strict_queue_ordering : BIT* re-sorts its edge queue whenever a cost changes (OMPL's
        default True). With the energy objective's zero heuristics every re-sort calls
        ``combineCosts`` in Python hundreds of times per edge.
    delay_rewiring : BIT* delays rewiring until the first solution.
    pruning : BIT* prunes its graph by the informed set on new solutions.
    just_in_time_sampling : BIT* samples only as far as the current cost bound needs.
    """

    samples_per_batch: int | None = None
    rewire_factor: float | None = None
    range: float | None = None
    goal_bias: float | None = None
    num_samples: int | None = None
    use_k_nearest: bool | None = None
    goal_samples: int = 50
    strict_queue_ordering: bool | None = None
    delay_rewiring: bool | None = None
    pruning: bool | None = None
    just_in_time_sampling: bool | None = None

    def validate(self) -> None:
        """Refuse values OMPL would reject obscurely or run with uselessly."""
        checks = {
            "samples_per_batch": (lambda v: isinstance(v, int) and v > 0, "a positive integer"),
            "rewire_factor": (lambda v: v > 0 and math.isfinite(v), "a positive number"),
            "range": (lambda v: v > 0 and math.isfinite(v), "a positive length (C-space units)"),
            "goal_bias": (lambda v: 0.0 <= v <= 1.0, "a probability in [0, 1]"),
            "num_samples": (lambda v: isinstance(v, int) and v > 0, "a positive integer"),
            "goal_samples": (lambda v: isinstance(v, int) and 1 <= v <= 10_000,
                             "an integer in 1..10000 (BIT* draws them up front)"),
        }
        for key, (ok, valid) in checks.items():
            v = getattr(self, key)
            if v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, int | float) or not ok(v):
                raise InvalidConfig(f"planner.{key}", v, valid)

    def apply(self, planner: object, name: str) -> None:
        """Set every non-null setting on an OMPL planner (refusing ones it lacks)."""
        self.validate()
        for key, setter in SETTERS.items():
            value = getattr(self, key)
            if value is None:
                continue
            if not hasattr(planner, setter):
                raise InvalidConfig(
                    f"planner.{key}", value, f"not a setting of {name}; leave it null"
                )
            getattr(planner, setter)(value)


SETTERS = {
    "samples_per_batch": "setSamplesPerBatch",
    "rewire_factor": "setRewireFactor",
    "range": "setRange",
    "goal_bias": "setGoalBias",
    "num_samples": "setNumSamples",
    "use_k_nearest": "setUseKNearest",
    "strict_queue_ordering": "setStrictQueueOrdering",
    "delay_rewiring": "setDelayRewiringUntilInitialSolution",
    "pruning": "setPruning",
    "just_in_time_sampling": "setJustInTimeSampling",
}


@dataclass
class Counters:
    """Callback counts of one run: validity checks, motion checks, edge costs."""

    validity_checks: int = 0
    motion_checks: int = 0
    motion_costs: int = 0


@dataclass
class PlanOutcome:
    """What one planner run found (uncertified: the estimator certifies it)."""

    path: np.ndarray | None
    planner_cost: float
    trace: list[tuple[float, int, float]] = field(default_factory=list)
    iterations: int = 0
    wall_time_s: float = 0.0
    counters: Counters = field(default_factory=Counters)
    overrun: bool = False
    bound_trace: list[tuple[float, float]] = field(default_factory=list)
    """Rows ``(time_s, C(sigma))`` each time a better path passed the certificate."""


def path_length(path: np.ndarray) -> float:
    """C_l of the appendix: total variation of a piecewise-linear path."""
    if len(path) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))


def path_cost(problem: EscapeProblem, path: np.ndarray, gamma: float = 0.0) -> float:
    """Energy (+ gamma length) cost of a path from its waypoints and edges."""
    e = max(problem.edge(path[i], path[i + 1])[1] for i in range(len(path) - 1)) if len(
        path
    ) > 1 else float(problem.energy(path[0]))
    return e - problem.e_start + gamma * path_length(path)
