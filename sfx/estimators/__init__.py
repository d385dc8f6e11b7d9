"""Escape-energy estimators; each returns an :class:`sfx.result.EscapeResult`.

- ``conservative``: Algo. 1, RRT within a shrinking sublevel set;
- ``binary``: Algo. 2, bisection on the sublevel threshold;
- ``optimal``: energy-biased asymptotically optimal planning (Eq. 6, appendix Algo. 3);
- ``grid``: exact bottleneck search on a grid, a certified bracket for dim <= 3.
"""

from __future__ import annotations

from sfx.estimators.base import ESTIMATORS, Budget, estimate

__all__ = ["ESTIMATORS", "Budget", "estimate"]
