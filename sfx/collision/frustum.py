"""Exact tests of polylines (bands) against a solid conical frustum about the vertical axis.

On the part of a segment with 0 <= z <= h, f(t) = rho(t) - r(z(t)) is convex (a norm of
an affine map minus an affine map), so its minimum is at an end of that part or at a
root of f'(t) = 0, a quadratic in t (:func:`sfx.collision.kernels.segment_hits_frustum`).
Contact counts as free; the caps z = 0 and z = h are the solid's boundary.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from sfx.collision.base import CollisionBase, CompiledKernel, UnsupportedBackend
from sfx.collision.kernels import batch_band_hits_frustum, flat_points, polyline_hits_frustum
from sfx.geometry import Frustum
from sfx.objects.base import ObjectModel, PointChain

__all__ = ["FrustumCollision", "frustum_hits_one"]


@njit(cache=True)
def frustum_hits_one(
    x: Any,
    closed: Any,
    has_ends: Any,
    ends: Any,
    offset: Any,
    r0: Any,
    slope: Any,
    h: Any,
) -> bool:
    """Collision flag of one flat polyline configuration against the frustum of base
    radius ``r0`` at ``offset`` (3,), radius ``r0 + slope z``, height ``h``."""
    pts = flat_points(x, has_ends, ends) - offset
    return polyline_hits_frustum(pts, closed, r0, slope, h)


class FrustumCollision(CollisionBase):
    """:class:`sfx.collision.Collision` of a polyline object (band) against one
    :class:`sfx.geometry.Frustum` with a vertical axis (its pose a translation)."""

    def __init__(self, frustum: Frustum, model: ObjectModel) -> None:
        if not np.allclose(frustum.pose.quat, (0.0, 0.0, 0.0, 1.0)):
            raise UnsupportedBackend("frustum: the frustum's axis must be vertical "
                                     f"(pose.quat = {frustum.pose.quat})")
        try:
            geo = model.geometry()
        except TypeError:
            geo = None
        if not isinstance(geo, PointChain):
            raise UnsupportedBackend("frustum: tests polyline objects (bands) only")
        self.frustum, self.model, self.geometry = frustum, model, geo
        self.r0 = float(frustum.bottom)
        self.slope = float((frustum.top - frustum.bottom) / frustum.height)
        self.h = float(frustum.height)
        self.offset = np.asarray(frustum.pose.pos, float)
        self._ends = np.zeros((2, 3)) if geo.ends is None else np.asarray(geo.ends, float)
        self.n_queries = 0
        self._min_feature = float(min(frustum.bottom, frustum.height))

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, float))
        self.n_queries += len(x)
        pts = np.ascontiguousarray(self.geometry.points(x) - self.offset)
        out: np.ndarray = batch_band_hits_frustum(pts, self.geometry.closed, self.r0,
                                                  self.slope, self.h)
        return out

    def compiled(self) -> CompiledKernel:
        args: tuple[Any, ...] = (bool(self.geometry.closed), self.geometry.ends is not None,
                                 self._ends, self.offset, self.r0, self.slope, self.h)
        return CompiledKernel(frustum_hits_one, args)
