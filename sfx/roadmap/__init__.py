"""A compiled, anytime, asymptotically optimal bottleneck roadmap (``estimator=roadmap``).

For the energy cost of Eq. 4 (gamma = 0) the optimal escape path through a roadmap is a
bottleneck (minimax) path, found by a lazy Kruskal pass over its edges instead of a
cost-to-come search. Modules:

* :mod:`~sfx.roadmap.cspace`: the compiled C-space layer (bounds, the displacement
  metric, slerp, uniform SO(3) samples, a seeded generator);
* :mod:`~sfx.roadmap.adapters`: the problem's compiled collision and energy kernels
  (the only module that knows which kernel belongs to which collision test);
* :mod:`~sfx.roadmap.neighbours`: exact or approximate k-nearest neighbours;
* :mod:`~sfx.roadmap.core`: sampling, edge checks, lazy Kruskal, the forest's path;
* :mod:`~sfx.roadmap.graph`: the roadmap's arrays between compiled calls;
* :mod:`~sfx.roadmap.estimator`: the estimator (batches, budget, certificates, seeds,
  refinement) returning an :class:`~sfx.result.EscapeResult`;
* :mod:`~sfx.roadmap.measure`: measurements against the bare kernels and the default.

Importing the package registers ``roadmap`` with :func:`sfx.estimators.estimate`.
"""

from sfx.roadmap.estimator import RoadmapSettings, RoadmapStats, roadmap, run_roadmap

__all__ = ["RoadmapSettings", "RoadmapStats", "roadmap", "run_roadmap"]
