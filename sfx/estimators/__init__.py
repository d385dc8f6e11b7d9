"""Escape-energy estimators; each returns an :class:`sfx.result.EscapeResult`.

One module per estimator, each with its config dataclass (the schema of
``conf/estimator/<name>.yaml``):

- ``conservative.py``: Algo. 1, RRT within a shrinking sublevel set;
- ``binary.py``: Algo. 2, bisection on the sublevel threshold;
- ``optimal.py``: energy-biased asymptotically optimal planning (Eq. 6, appendix Algo. 3);
- ``grid.py``: exact bottleneck search on a grid, a certified bracket for dim <= 3;
- ``roadmap.py``: a compiled bottleneck roadmap (gamma = 0; the machinery is
  :mod:`sfx.roadmap`);

``sublevel.py`` holds the search Algo. 1 and 2 share, ``base.py`` the budget, the
certified result and the registry (:func:`estimate`).
"""

from __future__ import annotations

from sfx.estimators.base import CONFIGS, ESTIMATORS, Budget, estimate, load_all

__all__ = ["CONFIGS", "ESTIMATORS", "Budget", "estimate", "load_all"]
