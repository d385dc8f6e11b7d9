"""Freeing a pose that touches or penetrates the obstacles by the least translation.

The exact test with the obstacles grown by the wanted clearance is scanned along a
direction in steps of :data:`SCAN_STEP` and bisected in the first free step
(:func:`least_shift`); :func:`least_lift` scans straight up, :func:`least_translation`
over directions of the upper half sphere.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sfx.collision.sdf.collision import SdfCollision
from sfx.errors import InvalidConfig

__all__ = ["SCAN_STEP", "least_lift", "least_shift", "least_translation"]

Array = NDArray[np.float64]

SCAN_STEP = 1e-4
"""Step (m) of the scan for the first freeing shift (:func:`least_shift`)."""


def least_lift(test: SdfCollision, x: Array, clearance: float = 1e-5,
               tol: float = 1e-7, max_lift: float = 1.0) -> float:
    """Smallest lift along +z (m, rounded up to ``tol``) at which the object at pose
    ``x`` clears the obstacles by ``clearance`` (m): the exact test with the obstacles
    grown by ``clearance``, scanned upward in steps of :data:`SCAN_STEP` and bisected in
    the first free step (a free window narrower than a step can be missed); 0 if ``x``
    already has that clearance, ``inf`` if no lift up to ``max_lift`` (m) frees it."""
    return least_shift(test, x, np.array([0.0, 0.0, 1.0]), clearance, tol, max_lift)


def least_shift(test: SdfCollision, x: Array, direction: Array,
                clearance: float = 1e-5, tol: float = 1e-7, max_shift: float = 1.0) -> float:
    """:func:`least_lift` along a unit ``direction`` (3,)."""
    x = np.asarray(x, dtype=float)[:7]
    u = np.asarray(direction, float) / np.linalg.norm(direction)
    grown = test.with_margin(test.margin + clearance)

    def hit(t: float) -> bool:
        y = x.copy()
        y[:3] += t * u
        return bool(grown.in_collision(y[None])[0])

    if not hit(0.0):
        return 0.0
    lo = 0.0
    while True:
        hi = min(lo + SCAN_STEP, max_shift)
        if not hit(hi):
            break
        if hi >= max_shift:
            return math.inf
        lo = hi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if hit(mid):
            lo = mid
        else:
            hi = mid
    return hi


def least_translation(test: SdfCollision, x: Array, clearance: float = 1e-5,
                      n_directions: int = 400, tol: float = 1e-7,
                      max_shift: float = 0.02) -> Array:
    """The shortest translation (3,) (m) among ``n_directions`` directions of the upper
    half sphere (a Fibonacci lattice, z >= 0, with +z and the four horizontal axes) at
    which the object at ``x`` clears the obstacles by ``clearance`` (m); zeros if it
    already does. Each direction that frees the object within the best length so far is
    scanned and bisected as in :func:`least_shift`."""
    k = np.arange(n_directions) + 0.5
    z = k / n_directions
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    r = np.sqrt(1.0 - z * z)
    dirs = np.vstack([[[0, 0, 1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]],
                      np.stack([r * np.cos(phi), r * np.sin(phi), z], 1)])
    x = np.asarray(x, dtype=float)[:7]
    grown = test.with_margin(test.margin + clearance)
    if not grown.in_collision(x[None])[0]:
        return np.zeros(3)
    best, best_dir = max_shift, None
    for u in dirs:
        y = x.copy()
        y[:3] += best * u
        if grown.in_collision(y[None])[0]:
            continue
        t = least_shift(test, x, u, clearance, tol, best)
        if t <= best:
            best, best_dir = t, u
    if best_dir is None:
        raise InvalidConfig("max_shift", max_shift,
                            f"a translation that frees the pose {x.tolist()}")
    shift: Array = best * best_dir
    return shift
