"""A compiled, anytime, asymptotically optimal bottleneck roadmap (``estimator=roadmap``).

For the energy cost of Eq. 4 (gamma = 0) the optimal escape path through a roadmap is a
bottleneck (minimax) path, found by a lazy Kruskal pass over its edges instead of a
cost-to-come search. Modules:

* :mod:`~sfx.roadmap.cspace`: the compiled C-space layer (bounds, the displacement
  metric, slerp, uniform SO(3) samples, a seeded generator), built from the model's
  ``space`` and ``metric``;
* :mod:`~sfx.roadmap.kernels`: the problem's kernels (``collision.compiled()``,
  ``model.compiled_energy()``) as first-class functions, so that the compiled code that
  calls them is cached on disk;
* :mod:`~sfx.roadmap.neighbours`: exact or approximate k-nearest neighbours;
* :mod:`~sfx.roadmap.core`: sampling, edge checks, lazy Kruskal, the forest's path;
* :mod:`~sfx.roadmap.graph`: the roadmap's arrays between compiled calls;
* :mod:`~sfx.roadmap.estimator`: the run (batches, budget, certificates, seeds,
  refinement) returning an :class:`~sfx.result.EscapeResult`.

The estimator's configuration and registration are :mod:`sfx.estimators.roadmap`; its
measurements are a section of the benchmark suite (:mod:`sfx.bench.roadmap`).
"""

from sfx.roadmap.estimator import RoadmapRun, RoadmapStats, run_roadmap

__all__ = ["RoadmapRun", "RoadmapStats", "run_roadmap"]
