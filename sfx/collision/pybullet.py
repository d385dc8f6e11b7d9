"""The pybullet backend: collision tests of any model through a
:class:`~sfx.collision.world.CollisionWorld`'s query objects.

The model's geometry (:meth:`sfx.objects.ObjectModel.geometry`) says what to build: one
rigid part posed by ``x`` (a :class:`~sfx.collision.checkers.RigidChecker`), several parts
(a :class:`~sfx.collision.checkers.ChainChecker`, links never collide with each other) or
a polyline (a :class:`~sfx.collision.checkers.BandChecker`). Contact is a collision
(``getClosestPoints(..., 0)``); edges are sampled at the problem's resolution.
"""

from __future__ import annotations

import math

import numpy as np

from sfx.collision.base import CollisionBase, UnsupportedBackend
from sfx.collision.bodies import pb
from sfx.collision.world import CollisionWorld
from sfx.geometry import aabb, min_feature_size
from sfx.objects.base import ObjectModel, PointChain, RigidParts

__all__ = ["BandCollision", "BroadphaseChainCollision", "ChainCollision", "RigidCollision",
           "pybullet_collision"]


class _WorldCollision(CollisionBase):
    def __init__(self, world: CollisionWorld, object_feature: float) -> None:
        self.world = world
        self._min_feature = min(world.min_feature_size(), object_feature)

    @property
    def n_queries(self) -> int:  # type: ignore[override]
        return int(self._checker.n_queries)  # type: ignore[attr-defined]


class RigidCollision(_WorldCollision):
    """One rigid part posed by ``x[:7]``."""

    def __init__(self, world: CollisionWorld, model: ObjectModel) -> None:
        geo = model.geometry()
        if not (isinstance(geo, RigidParts) and geo.pose_is_x):
            raise UnsupportedBackend("RigidCollision: one rigid part posed by x[:7] only")
        shapes = list(geo.shapes[0])
        super().__init__(world, min_feature_size(shapes))
        self._checker = world.rigid_checker(shapes)

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        if len(x) == 1:
            return np.array([self._checker.in_collision_one(x[0, :7])])
        out: np.ndarray = self._checker.in_collision(x[:, :7])
        return out


class ChainCollision(_WorldCollision):
    """Rigid parts posed by the model's kinematics, one pybullet body per part."""

    def __init__(self, world: CollisionWorld, model: ObjectModel) -> None:
        geo = model.geometry()
        if not isinstance(geo, RigidParts):
            raise UnsupportedBackend("ChainCollision: rigid parts only")
        feature = 2.0 * geo.radius if geo.radius > 0 else min(
            min_feature_size(list(p)) for p in geo.shapes)
        super().__init__(world, feature)
        self.model = model
        self._poses = geo.poses
        self._checker = world.chain_checker([list(p) for p in geo.shapes])

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        out: np.ndarray = self._checker.in_collision(self._poses(np.atleast_2d(x)))
        return out


class BroadphaseChainCollision(ChainCollision):
    """:class:`ChainCollision` of a capsule chain (pybullet closest points, contact is a
    collision) behind a numpy broad phase: only (link, obstacle) pairs whose bounding
    boxes overlap are queried."""

    def __init__(self, world: CollisionWorld, model: ObjectModel) -> None:
        super().__init__(world, model)
        geo = model.geometry()
        if not (isinstance(geo, RigidParts) and geo.axes is not None and geo.radius > 0):
            raise UnsupportedBackend("BroadphaseChainCollision: a chain of capsules only")
        self._axes, self._r = geo.axes, geo.radius
        self._ids = list(world.obstacles)
        boxes = [aabb(ob.shapes, ob.pose) for ob in world.obstacles.values()]
        self._lo, self._hi = np.array([b[0] for b in boxes]), np.array([b[1] for b in boxes])

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        self._checker.n_queries += len(x)
        poses = self._poses(x)
        v = self._axes(x)
        r = self._r
        lo, hi = np.minimum(v[:, :-1], v[:, 1:]) - r, np.maximum(v[:, :-1], v[:, 1:]) + r
        near = np.all((lo[:, :, None] <= self._hi) & (hi[:, :, None] >= self._lo), axis=-1)
        out = np.zeros(len(x), dtype=bool)
        bodies, ids, cid = self._checker.bodies, self._ids, self.world.client_id
        for n in np.flatnonzero(near.any(axis=(1, 2))):
            links, obs = np.nonzero(near[n])
            placed = -1
            for link, o in zip(links.tolist(), obs.tolist(), strict=True):
                if link != placed:
                    pb.resetBasePositionAndOrientation(bodies[link], poses[n, link, :3].tolist(),
                                                       poses[n, link, 3:].tolist(),
                                                       physicsClientId=cid)
                    placed = link
                if pb.getClosestPoints(bodies[link], ids[o], 0.0, physicsClientId=cid):
                    out[n] = True
                    break
        return out


class BandCollision(_WorldCollision):
    """A polyline of points (segments as rays confirmed by thin capsules, or swept balls
    of ``radius`` m)."""

    def __init__(self, world: CollisionWorld, model: ObjectModel, radius: float = 0.0) -> None:
        try:
            geo = model.geometry()
        except TypeError as err:
            raise UnsupportedBackend(f"BandCollision: {err}") from None
        if not isinstance(geo, PointChain):
            raise UnsupportedBackend("BandCollision: polyline objects only")
        super().__init__(world, math.inf)
        self.model = model
        self._geo = geo
        self._checker = world.band_checker(radius)

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        out: np.ndarray = self._checker.in_collision(self._geo.points(np.atleast_2d(x)),
                                                     self._geo.closed)
        return out


def pybullet_collision(model: ObjectModel, world: object) -> CollisionBase:
    """The pybullet test of ``model`` in ``world`` (a :class:`CollisionWorld`)."""
    if not isinstance(world, CollisionWorld):
        raise UnsupportedBackend(f"pybullet: needs a CollisionWorld, not {type(world).__name__}")
    try:
        geo = model.geometry()
    except TypeError as err:
        raise UnsupportedBackend(f"pybullet: {err}") from None
    if isinstance(geo, PointChain):
        return BandCollision(world, model)
    if geo.pose_is_x:
        return RigidCollision(world, model)
    return ChainCollision(world, model)
