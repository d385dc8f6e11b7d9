"""Exact analytic collision tests against capsule obstacles (spheres are capsules of zero
length), vectorised with numpy.

A capsule world answers a whole edge's states in one call: the segment–segment distance
of every band segment against every capsule axis (Ericson, *Real-Time Collision
Detection*, 5.1.9). Tests cross-check it against pybullet (:mod:`sfx.world`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sfx.kernels import batch_segments_hit_capsules
from sfx.models import Band, ObjectModel, PointMass

_EPS = 1e-15


def segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray):
    """Distance between segments p1-q1 and p2-q2 (broadcasting over leading axes)."""
    p1, q1, p2, q2 = np.broadcast_arrays(p1, q1, p2, q2)
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("...i,...i->...", d1, d1)
    e = np.einsum("...i,...i->...", d2, d2)
    f = np.einsum("...i,...i->...", d2, r)
    c = np.einsum("...i,...i->...", d1, r)
    b = np.einsum("...i,...i->...", d1, d2)
    pa, pe = a <= _EPS, e <= _EPS
    a_s, e_s = np.where(pa, 1.0, a), np.where(pe, 1.0, e)
    denom = a * e - b * b
    # general case (both proper segments)
    s = np.where(denom > _EPS * a * e, np.clip((b * f - c * e) / np.where(denom > 0, denom, 1.0),
                                              0.0, 1.0), 0.0)
    t = (b * s + f) / e_s
    s = np.where(t < 0.0, np.clip(-c / a_s, 0.0, 1.0), s)
    s = np.where(t > 1.0, np.clip((b - c) / a_s, 0.0, 1.0), s)
    t = np.clip(t, 0.0, 1.0)
    # segment 2 a point
    s = np.where(pe & ~pa, np.clip(-c / a_s, 0.0, 1.0), s)
    t = np.where(pe, 0.0, t)
    # segment 1 a point
    t = np.where(pa & ~pe, np.clip(f / e_s, 0.0, 1.0), t)
    s = np.where(pa, 0.0, s)
    diff = (p1 + s[..., None] * d1) - (p2 + t[..., None] * d2)
    return np.sqrt(np.einsum("...i,...i->...", diff, diff))


class CapsuleWorld:
    """Obstacles made of capsules ``(p0, p1, radius)``; exact tests for points and bands.

    Contact (distance == radius) counts as free: the closure of the free space is free.
    """

    def __init__(self, capsules: Sequence[tuple[Sequence[float], Sequence[float], float]],
                 model: ObjectModel) -> None:
        if not capsules:
            raise ValueError("CapsuleWorld.capsules = []: give at least one capsule")
        self.p0 = np.array([c[0] for c in capsules], float)
        self.p1 = np.array([c[1] for c in capsules], float)
        self.r = np.array([c[2] for c in capsules], float)
        if np.any(self.r <= 0):
            raise ValueError(f"CapsuleWorld radius = {self.r.tolist()}: every radius must be > 0")
        if not isinstance(model, Band | PointMass) or (
            isinstance(model, PointMass) and model.dim != 3
        ):
            raise TypeError("CapsuleWorld tests 3D point masses and bands")
        self.model = model
        self.n_queries = 0

    @property
    def min_feature(self) -> float:
        return float(2.0 * self.r.min())

    def motion_free(self, a: np.ndarray, b: np.ndarray) -> None:
        return None

    def aabb(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.minimum(self.p0, self.p1) - self.r[:, None]
        hi = np.maximum(self.p0, self.p1) + self.r[:, None]
        return lo.min(0), hi.max(0)

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, float))
        self.n_queries += len(x)
        if isinstance(self.model, PointMass):
            pts, closed = x[:, None, :], False
        else:
            pts, closed = self.model.points(x), self.model.closed
        return batch_segments_hit_capsules(np.ascontiguousarray(pts), closed, self.p0,
                                           self.p1, self.r)

    def in_collision_numpy(self, x: np.ndarray) -> np.ndarray:
        """The same test in plain numpy (reference for the compiled kernel)."""
        x = np.atleast_2d(np.asarray(x, float))
        if isinstance(self.model, PointMass):
            a = b = x[:, None, :]
        else:
            pts = self.model.points(x)  # (N, m, 3)
            if self.model.closed:
                a, b = pts, np.roll(pts, -1, axis=1)
            else:
                a, b = pts[:, :-1], pts[:, 1:]
        d = segment_distance(a[:, :, None, :], b[:, :, None, :], self.p0, self.p1)
        return np.any(d < self.r, axis=(1, 2))

    def close(self) -> None:
        """Nothing to release; present for the world protocol."""
