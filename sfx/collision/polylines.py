"""Exact compiled tests of objects made of capsule polylines (a star of arms, a tree of
links) among capsule, sphere and box obstacles.

A model with the :class:`CapsulePolylines` capability gives, for configurations x, its
polylines ``polylines(x)`` (N, k, m + 1, 3) (every polyline of m segments) and the radius
of each segment ``polyline_radii`` (m,): the object is the union of the capsules along
them. Each polyline is tested by :func:`sfx.collision.primitives.polyline_hits` (the
capsule-capsule and exact capsule-box distances of the primitive kernels, screened by
bounding spheres); contact counts as free, as in every exact backend. The numpy oracle
in the tests is an independent segment-distance computation, and the pybullet backend
(the model's :class:`~sfx.objects.RigidParts`) is cross-checked against it.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from sfx.collision.base import UnsupportedBackend
from sfx.collision.primitives import KernelCollision, obstacles_supported, polyline_hits
from sfx.collision.world import CollisionWorld
from sfx.objects.base import ObjectModel

__all__ = ["CapsulePolylines", "PolylineCollision", "polylines_collision"]

Array = NDArray[np.float64]


@runtime_checkable
class CapsulePolylines(Protocol):
    """The optional model capability this backend needs."""

    def polylines(self, x: Array) -> Array:
        """Polylines (N, k, m + 1, 3) of configurations (N, dim), m."""
        ...

    @property
    def polyline_radii(self) -> Array:
        """Radius (m) of each of a polyline's m segments."""
        ...


class PolylineCollision(KernelCollision):
    """:class:`sfx.collision.Collision` of a capsule-polyline object among the primitive
    obstacles of a :class:`CollisionWorld` (their poses at construction)."""

    def __init__(self, world: CollisionWorld, model: ObjectModel) -> None:
        if not isinstance(model, CapsulePolylines):
            raise UnsupportedBackend("polylines: the object must give polylines(x) and "
                                     "polyline_radii (capsule polylines)")
        if not obstacles_supported(world):
            raise UnsupportedBackend("polylines: obstacles must be capsules, spheres, boxes")
        self.radii = np.ascontiguousarray(model.polyline_radii, dtype=float)
        super().__init__(world, float(2.0 * self.radii.min()))
        self.model = model

    def in_collision(self, x: Array) -> NDArray[np.bool_]:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        self.n_queries += x.shape[0]
        v = self.model.polylines(x)
        n, k = v.shape[0], v.shape[1]
        flat = np.ascontiguousarray(v.reshape(n * k, v.shape[2], 3))
        hits = np.asarray(polyline_hits(flat, self.radii, self.caps, self.boxes), dtype=bool)
        out: NDArray[np.bool_] = np.any(hits.reshape(n, k), axis=1)
        return out


def polylines_collision(model: ObjectModel, world: object) -> PolylineCollision:
    """The ``polylines`` backend's factory (:mod:`sfx.collision.registry`)."""
    if not isinstance(world, CollisionWorld):
        raise UnsupportedBackend(f"polylines: needs a CollisionWorld, not {type(world).__name__}")
    return PolylineCollision(world, model)
