"""The one result type every estimator returns."""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np


@dataclass
class EscapeResult:
    """Outcome of one estimator run on one frame.

    Attributes
    ----------
    escape_energy : certified upper bound of the escape energy (J): C(sigma) of Eq. 4
        recomputed on the returned path re-checked at ``certify_factor`` times the
        motion-checking resolution (exactly, where the collision test is analytic);
        ``inf`` when no certified path was found (caged, or the budget was too small).
    certified : the returned path passed the dense re-check.
    lower_bound : a lower bound where the method has one, with ``lower_bound_kind``
        ``"certified"`` (grid) or ``"probabilistic"`` (binary search's e-: a failed RRT
        search within a finite budget only makes it likely).
    planner_cost : the planner's own best cost (motion-checking resolution, uncertified).
    trace : anytime trace, rows ``(time_s, iterations, best planner cost)``.
    bound_trace : anytime certified bound, rows ``(time_s, C(sigma))``: when a path that
        passed the dense certificate first lowered the bound (the hybrid cost for gamma > 0).
    path : the certified escape path, shape (n, dim), or ``None``.
    planner_overrun : the planner ignored its termination condition and was stopped at
        a hard deadline (see :class:`sfx.planning.PlannerOverrun`); the result stands.
    seed_path : the certified seed path the run started from, by name and C(sigma)
        (:func:`sfx.seeds.evaluate`; "" without one).
    budget_time_s : the run's wall-time budget (s; ``budget.time_s``), which covers the
        whole run: seed search, planning, refinement and the final certificate.
    budget_overrun_s : how far ``wall_time_s`` went past ``budget_time_s`` (s; 0 within).
    over_budget : the overrun is more than the tolerance, 5 % of the budget or 0.5 s
        whichever is larger (:func:`sfx.estimators.base.budget_overrun`): the run did not
        keep to its budget, and the reports count it.
    frame_label : the frame's label in its scenario ("" if none).
    reference : the scenario's reference escape energy of this frame (J), if it has one.
    energy_scale, unit : the scenario's reporting unit: energy / energy_scale in ``unit``
        (the bowl study: e / (m g) in dm).
    notes : what the estimator reports about how it ran, beside the estimate (the
        roadmap: ``fallback``, what ran in batched Python calls and why, empty if
        nothing; ``compile_s``, seconds compiling before the clock started; counts).
        Not part of the store's key.
    """

    scenario: str
    frame: int
    estimator: str
    planner: str | None
    seed: int
    escape_energy: float
    certified: bool
    e_start: float
    lower_bound: float | None = None
    lower_bound_kind: str | None = None
    planner_cost: float = math.inf
    gamma: float = 0.0
    path_length: float | None = None
    hybrid_cost: float | None = None
    wall_time_s: float = 0.0
    iterations: int = 0
    n_validity_checks: int = 0
    n_motion_checks: int = 0
    n_edges: int = 0
    trace: list[tuple[float, int, float]] = field(default_factory=list)
    bound_trace: list[tuple[float, float]] = field(default_factory=list)
    path: np.ndarray | None = None
    certificate_note: str = ""
    planner_overrun: bool = False
    seed_path: str = ""
    budget_time_s: float | None = None
    budget_overrun_s: float = 0.0
    over_budget: bool = False
    config: dict[str, Any] = field(default_factory=dict)
    config_hash: str = ""
    frame_label: str = ""
    reference: float | None = None
    energy_scale: float = 1.0
    unit: str = "J"
    notes: dict[str, Any] = field(default_factory=dict)

    @property
    def found(self) -> bool:
        return math.isfinite(self.escape_energy)

    def summary(self) -> str:
        lb = ""
        if self.lower_bound is not None:
            lb = f" lower={self.lower_bound:.6g} ({self.lower_bound_kind})"
        if self.reference is not None and math.isfinite(self.escape_energy) and self.reference > 0:
            lb += f" reference={self.reference:.6g} J (x{self.escape_energy / self.reference:.4f})"
        label = f" {self.frame_label}" if self.frame_label else ""
        return (
            f"{self.scenario}[{self.frame}{label}] {self.estimator}"
            f"{'/' + self.planner if self.planner else ''} seed={self.seed}: "
            f"escape_energy={self.escape_energy:.6g} J "
            f"({'certified' if self.certified else 'no certified path'}){lb} "
            f"in {self.wall_time_s:.2f} s, {self.n_validity_checks} validity checks"
            + (f" (over its {self.budget_time_s:g} s budget by {self.budget_overrun_s:.2f} s)"
               if self.over_budget else "")
        )

    def to_dict(self, with_path: bool = False) -> dict[str, Any]:
        d = asdict(self)
        d["path"] = None if self.path is None or not with_path else np.asarray(self.path).tolist()
        d["trace"] = [list(map(float, row)) for row in self.trace]
        d["bound_trace"] = [list(map(float, row)) for row in self.bound_trace]
        return d

    def to_json(self, with_path: bool = False) -> str:
        return json.dumps(_finite(self.to_dict(with_path)), indent=1, sort_keys=True)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> EscapeResult:
        d = {k: _unfinite(v) for k, v in d.items()}
        d["trace"] = [tuple(_unfinite(x) for x in r) for r in d.get("trace", [])]
        d["bound_trace"] = [tuple(_unfinite(x) for x in r) for r in d.get("bound_trace", [])]
        if d.get("path") is not None:
            d["path"] = np.asarray(d["path"], dtype=float)
        known = set(cls.__dataclass_fields__)
        return cls(**{k: v for k, v in d.items() if k in known})


def _finite(obj: Any) -> Any:
    """JSON has no infinity: store it as the string "inf" (read back by float())."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    if isinstance(obj, np.generic):
        return _finite(obj.item())
    return obj


def _unfinite(v: Any) -> Any:
    if isinstance(v, str) and v in ("inf", "-inf", "nan"):
        return float(v)
    return v
