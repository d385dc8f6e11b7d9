"""Exact analytic tests of polylines (bands, straps, points in space) against capsule
obstacles (spheres are capsules of zero length).

A configuration collides when a segment between consecutive points (or, for one point,
the point) comes closer than a capsule's radius to its axis: the segment-segment
distance of Ericson, *Real-Time Collision Detection*, 5.1.9, screened by bounding boxes,
compiled (:func:`polyline_hits_capsules`). Contact (distance == radius) counts as free:
the closure of the free space is free. :meth:`CapsuleWorld.in_collision_numpy` is the
numpy twin the tests compare with; the tests also cross-check pybullet.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit

from sfx.collision.base import CollisionBase, CompiledKernel, UnsupportedBackend
from sfx.collision.kernels import closest_on_segments, flat_points, segment_box_disjoint
from sfx.geometry import Capsule, Pose, Sphere, segment_distance
from sfx.objects.base import ObjectModel, PointChain

__all__ = ["CapsuleWorld", "StrapWorld", "capsule_rows", "polyline_hits_capsules",
           "segment_distance"]

CapsuleRows = Sequence[tuple[Sequence[float], Sequence[float], float]]


@njit(cache=True)
def polyline_hits_capsules(
    x: Any,
    closed: Any,
    has_ends: Any,
    ends: Any,
    p0: Any,
    p1: Any,
    r: Any,
    lo: Any,
    hi: Any,
) -> bool:
    """Does the polyline of one flat configuration ``x`` (free points, between ``ends``
    when ``has_ends``; closed: last to first too) come closer than ``r[j]`` to capsule
    axis ``p0[j]-p1[j]``? Bounding boxes ``lo``/``hi`` screen the pairs; a single point is
    a segment of zero length. Contact is free."""
    pts = flat_points(x, has_ends, ends)
    m = pts.shape[0]
    n = m if closed and m > 2 else max(m - 1, 1)
    for i in range(n):
        a = pts[i]
        b = pts[(i + 1) % m] if m > 1 else pts[i]
        for j in range(p0.shape[0]):
            if segment_box_disjoint(a, b, lo[j], hi[j]):
                continue
            _, _, ex, ey, ez = closest_on_segments(a, b, p0[j], p1[j])
            if ex * ex + ey * ey + ez * ez < r[j] * r[j]:
                return True
    return False


@njit(cache=True)
def _batch(
    x: Any,
    closed: Any,
    has_ends: Any,
    ends: Any,
    p0: Any,
    p1: Any,
    r: Any,
    lo: Any,
    hi: Any,
) -> np.ndarray:
    out = np.zeros(x.shape[0], dtype=np.bool_)
    for n in range(x.shape[0]):
        out[n] = polyline_hits_capsules(x[n], closed, has_ends, ends, p0, p1, r, lo, hi)
    return out


def capsule_rows(shapes: Sequence[Any], pose: Pose | None = None
                 ) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """``(p0, p1, radius)`` of capsules and spheres placed at ``pose`` (m)."""
    base = pose or Pose()
    rows = []
    for s in shapes:
        if not isinstance(s, Capsule | Sphere):
            raise UnsupportedBackend(
                f"capsules: obstacle shape {type(s).__name__}: capsules and spheres only")
        p = base.compose(s.pose)
        half = 0.5 * s.length if isinstance(s, Capsule) else 0.0
        axis = p.apply(np.array([[0.0, 0.0, -half], [0.0, 0.0, half]]))
        rows.append((axis[0], axis[1], float(s.radius)))
    return rows


class CapsuleWorld(CollisionBase):
    """Obstacles made of capsules ``(p0, p1, radius)`` (m); exact tests of a polyline
    object (a band, a strap, a point in space: :class:`sfx.objects.PointChain`).

    Contact (distance == radius) counts as free: the closure of the free space is free.
    """

    def __init__(self, capsules: CapsuleRows, model: ObjectModel) -> None:
        if not capsules:
            raise ValueError("CapsuleWorld.capsules = []: give at least one capsule")
        self.p0 = np.array([c[0] for c in capsules], float)
        self.p1 = np.array([c[1] for c in capsules], float)
        self.r = np.array([c[2] for c in capsules], float)
        if np.any(self.r <= 0):
            raise ValueError(f"CapsuleWorld radius = {self.r.tolist()}: every radius must be > 0")
        try:
            geo = model.geometry()
        except TypeError:
            geo = None
        if not isinstance(geo, PointChain):
            raise UnsupportedBackend("CapsuleWorld tests 3D point masses and bands (polylines)")
        self.model = model
        self.geometry = geo
        self.n_queries = 0
        self._lo = np.minimum(self.p0, self.p1) - self.r[:, None]
        self._hi = np.maximum(self.p0, self.p1) + self.r[:, None]
        self._ends = np.zeros((2, 3)) if geo.ends is None else np.asarray(geo.ends, float)
        self._has_ends = geo.ends is not None
        self._min_feature = float(2.0 * self.r.min())

    def aabb(self) -> tuple[np.ndarray, np.ndarray]:
        return self._lo.min(0), self._hi.max(0)

    def _args(self) -> tuple[Any, ...]:
        return (bool(self.geometry.closed), self._has_ends, self._ends, self.p0, self.p1,
                self.r, self._lo, self._hi)

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        x = np.ascontiguousarray(x, dtype=float)
        if x.ndim == 1:
            x = x[None]
        self.n_queries += len(x)
        out: np.ndarray = _batch(x, *self._args())
        return out

    def in_collision_numpy(self, x: np.ndarray) -> np.ndarray:
        """The same test in plain numpy (reference for the compiled kernel)."""
        x = np.atleast_2d(np.asarray(x, float))
        pts = self.geometry.points(x)  # (N, m, 3)
        if pts.shape[1] == 1:
            a = b = pts
        elif self.geometry.closed:
            a, b = pts, np.roll(pts, -1, axis=1)
        else:
            a, b = pts[:, :-1], pts[:, 1:]
        d = segment_distance(a[:, :, None, :], b[:, :, None, :], self.p0, self.p1)
        out: np.ndarray = np.any(d < self.r, axis=(1, 2))
        return out

    def compiled(self) -> CompiledKernel:
        return CompiledKernel(polyline_hits_capsules, self._args())


class StrapWorld(CapsuleWorld):
    """:class:`CapsuleWorld` of an open strap (fixed end points); the same kernel."""

    def __init__(self, capsules: CapsuleRows, model: ObjectModel) -> None:
        super().__init__(capsules, model)
        if self.geometry.closed or not self._has_ends:
            raise UnsupportedBackend("StrapWorld tests open straps (fixed end points)")
