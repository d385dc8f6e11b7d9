"""Collision tests of each object model against a :class:`sfx.world.CollisionWorld`.

Adapters from flat configurations (:mod:`sfx.models`) to the world's query objects; each
satisfies the :class:`sfx.problem.Collision` protocol. Edges are checked by sampling at
the problem's resolution (``motion_free`` returns ``None``: no exact continuous test).
"""

from __future__ import annotations

import math

import numpy as np

from sfx.geometry import Capsule, Pose, min_feature_size
from sfx.models import Band, Chain, ObjectModel, RigidBody
from sfx.world import CollisionWorld

_Z_TO_X = (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5))
"""Quaternion turning a capsule's axis (local z) onto the link's x axis."""


def chain_link_shapes(chain: Chain) -> list[list[Capsule]]:
    """One capsule per link along its x axis (link 0 centred, link j from its joint)."""
    shapes = []
    for j, length in enumerate(chain.lengths):
        centre = (0.0 if j == 0 else 0.5 * length, 0.0, 0.0)
        shapes.append([Capsule(chain.radius, length, pose=Pose(centre, _Z_TO_X))])
    return shapes


class _Base:
    def __init__(self, world: CollisionWorld, object_feature: float) -> None:
        self.world = world
        obstacles = world.min_feature_size()
        self._min_feature = min(obstacles, object_feature)

    @property
    def n_queries(self) -> int:
        return self._checker.n_queries

    @property
    def min_feature(self) -> float:
        return self._min_feature

    def motion_free(self, a: np.ndarray, b: np.ndarray) -> None:
        return None


class RigidCollision(_Base):
    def __init__(self, world: CollisionWorld, model: RigidBody) -> None:
        super().__init__(world, min_feature_size(list(model.shapes)))
        self._checker = world.rigid_checker(list(model.shapes))

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        if len(x) == 1:
            return np.array([self._checker.in_collision_one(x[0, :7])])
        return self._checker.in_collision(x[:, :7])


class ChainCollision(_Base):
    def __init__(self, world: CollisionWorld, model: Chain) -> None:
        super().__init__(world, 2.0 * model.radius)
        self.model = model
        self._checker = world.chain_checker(chain_link_shapes(model))

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        pos, quat = self.model.link_frames(np.atleast_2d(x))
        return self._checker.in_collision(np.concatenate([pos, quat], axis=-1))


class BandCollision(_Base):
    def __init__(self, world: CollisionWorld, model: Band, radius: float = 0.0) -> None:
        super().__init__(world, math.inf)
        self.model = model
        self._checker = world.band_checker(radius)

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        return self._checker.in_collision(self.model.points(np.atleast_2d(x)), self.model.closed)


BACKENDS = ("auto", "pybullet", "primitives")


def collision_for(model: ObjectModel, world: CollisionWorld, backend: str = "auto"):
    """The collision test of ``model`` in ``world``.

    ``backend``: ``"auto"`` takes the exact compiled primitive kernels
    (:mod:`sfx.primitives`) where the shapes allow them (a rigid object of capsules and
    spheres among capsule, sphere and box obstacles; 4-8x faster per query than pybullet
    on the hook) and pybullet otherwise; ``"pybullet"`` forces pybullet (the benchmarks'
    baseline); ``"primitives"`` requires the kernels.
    """
    if backend not in BACKENDS:
        raise ValueError(f"collision backend {backend!r}: valid are {', '.join(BACKENDS)}")
    if isinstance(model, RigidBody):
        from sfx.primitives import PrimitiveRigidCollision, primitive_shapes_supported

        if backend == "primitives" or (
                backend == "auto" and primitive_shapes_supported(model, world)):
            return PrimitiveRigidCollision(world, model)
        return RigidCollision(world, model)
    if isinstance(model, Chain):
        return ChainCollision(world, model)
    if isinstance(model, Band):
        return BandCollision(world, model)
    raise TypeError(f"no pybullet collision test for model kind {model.kind!r}")
