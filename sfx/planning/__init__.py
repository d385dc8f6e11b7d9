"""OMPL glue: planners by name (``registry.py``, no OMPL), the OMPL objects of one run
(``ompl_setup.py``: spaces from the model's C-space, validity, motion validator, energy
objectives, goal region) and the anytime run of the energy-biased search (``anytime.py``:
:func:`plan`, Eq. 6).

Importing this package does not import OMPL; :func:`plan` and the OMPL classes load it
on first use.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from sfx.planning.registry import (
    FEASIBLE_PLANNERS,
    OPTIMAL_PLANNERS,
    PLANNERS,
    Counters,
    PlannerSettings,
    PlannerSpec,
    PlanOutcome,
    path_cost,
    path_length,
    planner_spec,
)

if TYPE_CHECKING:
    from sfx.planning.anytime import AnytimeRun, plan
    from sfx.planning.ompl_setup import (
        EnergyObjective,
        FullPythonObjective,
        Goal,
        HybridObjective,
        MotionValidator,
        OmplSetup,
        PlanImpl,
        PlannerOverrun,
        StateIO,
        ValidityChecker,
        make_space,
    )

__all__ = [
    "FEASIBLE_PLANNERS",
    "OPTIMAL_PLANNERS",
    "PLANNERS",
    "AnytimeRun",
    "Counters",
    "EnergyObjective",
    "FullPythonObjective",
    "Goal",
    "HybridObjective",
    "MotionValidator",
    "OmplSetup",
    "PlanImpl",
    "PlanOutcome",
    "PlannerOverrun",
    "PlannerSettings",
    "PlannerSpec",
    "StateIO",
    "ValidityChecker",
    "make_space",
    "path_cost",
    "path_length",
    "plan",
    "planner_spec",
]

_LAZY = {
    "AnytimeRun": "anytime", "plan": "anytime",
    **dict.fromkeys(("EnergyObjective", "FullPythonObjective", "Goal", "HybridObjective",
                     "MotionValidator", "OmplSetup", "PlanImpl", "PlannerOverrun", "StateIO",
                     "ValidityChecker", "make_space"), "ompl_setup"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f"sfx.planning.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'sfx.planning' has no attribute {name!r}")
