"""``estimator=roadmap``: a compiled, anytime, asymptotically optimal bottleneck roadmap.

For the energy cost of Eq. 4 (gamma = 0) the best escape path through a roadmap is its
bottleneck (minimax) path, found by a lazy Kruskal pass instead of a cost-to-come
search; the roadmap grows in batches of samples drawn in the sublevel set of the best
certified cost so far (Eq. 3), every step compiled with the problem's own kernels
(``collision.compiled()``, ``model.compiled_energy()``). The machinery is
:mod:`sfx.roadmap`; this module declares its configuration (the schema of
``conf/estimator/roadmap.yaml``) and registers it. Importing it imports no numba.

Budgets: ``budget.iterations`` is the number of samples drawn (with a fixed seed the run
is bit-identical), ``budget.time_s`` a safety net. The compilation (or the load of
numba's cached code) happens before the clock starts and is reported, not charged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from sfx.errors import InvalidConfig
from sfx.estimators.base import Budget, configured, register
from sfx.problem import EscapeProblem
from sfx.result import EscapeResult
from sfx.validate import ranged

__all__ = ["RoadmapEstimator", "roadmap"]


@dataclass
class RoadmapEstimator:
    """Settings of the roadmap estimator (units in brackets).

    Attributes
    ----------
    samples_per_batch : samples drawn per batch (each batch ends with a Kruskal pass,
        whose cost grows with the roadmap: a batch draws at least a quarter as many
        samples as the roadmap has nodes); 1..1e6 (a batch's arrays hold ~8 (k_max + d)
        bytes per sample: 1e8 samples asked for 26 GiB).
    k_factor : neighbours per node in units of PRM*'s k = e (1 + 1/d) log n.
    k_max : at most this many neighbours per node (1..4096).
    neighbour_slack : approximation factor of the k-nearest search (1: exact; s > 1:
        every neighbour found is at most s times as far as the true k-th nearest).
    local_fraction : fraction of the samples drawn about the current best path (before
        there is one: about the roadmap's nodes; 0: uniform only, plain informed PRM*).
    block_fraction : fraction of the local samples that move only a block of 1 to n / 2
        consecutive point groups of a model of n groups (band and mask points; cyclically),
        the others held: in 3 n_b dimensions a move of every point at once raises the
        springs' energy, a block move can lower a bottleneck (0: every group moves; models
        of one group ignore it).
    sigma_min, sigma_max : range of the local samples' step (m, largest point move);
        null: the motion-checking resolution and a quarter of the bounds' position
        extent.
    goal_samples : goal states drawn (the model's goal sampler) before the first batch;
        one more per batch up to four times as many (0..1e6).
    dense_edges : check accepted edges at the certificate's resolution too (every
        forest edge then passes the certificate, at 8 times the checks; off: a path that
        fails the certificate loses its failing edge and the pass runs again).
    seed_path : start from the best certified lift / stretch-and-lift seed path of
        :func:`sfx.seeds.best_seed` (its waypoints become nodes, its edges candidates);
        its search is not charged to ``budget.time_s`` but counted in the result's
        ``wall_time_s`` and trace times, as for the optimal estimator.
    refine : fraction of the budget (0..1; samples with ``budget.iterations``) spent
        lowering the final path's bottleneck (:func:`sfx.refine.refine_bottleneck`).
    gamma : must be 0: the bottleneck path minimises the energy cost only (1/m; use
        ``estimator=optimal`` for the hybrid cost).
    """

    name: str = "roadmap"
    samples_per_batch: int = ranged(100, low=1, high=1_000_000)
    k_factor: float = 1.0
    k_max: int = ranged(64, low=1, high=4096)
    neighbour_slack: float = 2.0
    local_fraction: float = 0.5
    block_fraction: float = 0.0
    sigma_min: float | None = None
    """Smallest local step (m); null: the motion-checking resolution."""
    sigma_max: float | None = None
    """Largest local step (m); null: a quarter of the mean position extent."""
    goal_samples: int = ranged(16, low=0, high=1_000_000)
    dense_edges: bool = False
    seed_path: bool = False
    refine: float = 0.0
    gamma: float = 0.0

    def validate(self) -> None:
        """Refuse bad values, naming the field (:class:`~sfx.errors.InvalidConfig`)."""
        def whole(v: Any) -> bool:
            return isinstance(v, int) and not isinstance(v, bool) and v >= 1

        def positive(v: Any) -> bool:
            return isinstance(v, int | float) and v > 0 and math.isfinite(v)

        checks = {
            "samples_per_batch": (whole(self.samples_per_batch), "an integer >= 1"),
            "k_factor": (positive(self.k_factor), "a positive number"),
            "k_max": (whole(self.k_max), "an integer >= 1"),
            "neighbour_slack": (positive(self.neighbour_slack) and self.neighbour_slack >= 1,
                                "a number >= 1"),
            "local_fraction": (isinstance(self.local_fraction, int | float)
                               and 0.0 <= self.local_fraction <= 1.0, "a fraction in [0, 1]"),
            "block_fraction": (isinstance(self.block_fraction, int | float)
                               and 0.0 <= self.block_fraction <= 1.0, "a fraction in [0, 1]"),
            "goal_samples": (whole(self.goal_samples), "an integer >= 1"),
            "sigma_min": (self.sigma_min is None or positive(self.sigma_min),
                          "null or a positive step in metres"),
            "sigma_max": (self.sigma_max is None or positive(self.sigma_max),
                          "null or a positive step in metres"),
            "refine": (isinstance(self.refine, int | float) and 0.0 <= self.refine < 1.0,
                       "a fraction of the budget in [0, 1)"),
            "gamma": (self.gamma == 0, "0: the roadmap's bottleneck path minimises the "
                      "energy cost only (use estimator=optimal for the hybrid cost)"),
        }
        for name, (ok, valid) in checks.items():
            if not ok:
                raise InvalidConfig(f"estimator.{name}", getattr(self, name), valid)
        if (self.sigma_min is not None and self.sigma_max is not None
                and self.sigma_max < self.sigma_min):
            raise InvalidConfig("estimator.sigma_max", self.sigma_max,
                                f"a step >= sigma_min = {self.sigma_min} m")


@register("roadmap", RoadmapEstimator)
def roadmap(problem: EscapeProblem, config: RoadmapEstimator | None = None, *,
            budget: Budget | None = None, seed: int = 0, frame: int = 0,
            **overrides: Any) -> EscapeResult:
    """The bottleneck-roadmap estimate of the escape energy (module docstring);
    ``overrides`` set fields of the :class:`RoadmapEstimator` config by name."""
    cfg = configured(RoadmapEstimator, config, overrides)
    cfg.validate()
    from sfx.roadmap.estimator import run_roadmap

    return run_roadmap(problem, cfg, budget=budget, seed=seed, frame=frame).result
