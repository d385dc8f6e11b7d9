"""The exact backend's collision test: :class:`SdfCollision`, its world and its factory.

:class:`SdfCollision` tests one rigid object (a union of pieces,
:mod:`sfx.collision.sdf.shapes`) among solids of revolution and boxes (an
:class:`SdfWorld`), exact to a tolerance: "free" is always certified, "collision" is
certified up to ``tolerance`` (default 1e-6 m). Everything per configuration runs in one
compiled call (:func:`sfx.collision.sdf.cells.hits_one`, no Python per piece), which
:meth:`SdfCollision.compiled` hands to compiled callers.

The registry's factory :func:`sdf_collision` takes any rigid model whose geometry is one
part posed by ``x[:7]``: its exact pieces where the model gives them
(``RigidParts.exact``), else its spheres, capsules and cylinders as pieces; and the
obstacles of an :class:`SdfWorld`, of a :class:`~sfx.collision.world.CollisionWorld`'s
``exact`` description, or of a world of boxes.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from sfx.collision.base import CollisionBase, CompiledKernel, UnsupportedBackend
from sfx.collision.sdf.cells import HEAP, MAX_STACK, clearance_batch, hits_batch, hits_one
from sfx.collision.sdf.distance import sd_points
from sfx.collision.sdf.shapes import (
    Ball,
    Piece,
    Revolution,
    SolidCylinder,
    TaperedSegment,
    obstacle_rows,
    piece_feature,
    piece_rows,
)
from sfx.errors import InvalidConfig
from sfx.geometry import Box

if TYPE_CHECKING:
    from sfx.objects.base import ObjectModel

__all__ = ["SdfCollision", "SdfWorld", "exact_world", "kernel", "pieces_of_shapes",
           "sdf_collision"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class SdfWorld:
    """Exact obstacles (world frame): solids of revolution and boxes.

    A :class:`~sfx.collision.world.CollisionWorld` carries one as its ``exact``
    attribute when its pybullet bodies approximate exact solids (a bowl's shell as a
    revolved triangle mesh): the ``sdf`` backend reads this, pybullet its bodies.
    """

    solids: tuple[Revolution, ...] = ()
    boxes: tuple[Box, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "solids", tuple(self.solids))
        object.__setattr__(self, "boxes", tuple(self.boxes))

    def close(self) -> None:
        """Nothing to release (no simulator behind it)."""


class SdfCollision(CollisionBase):
    """:class:`sfx.collision.Collision` of a rigid object (``pieces``, body frame, origin
    at the centre of mass) among solids of revolution and boxes, exact to ``tolerance``.

    Parameters
    ----------
    pieces : the object's pieces (:data:`~sfx.collision.sdf.shapes.Piece`), body frame, m.
    solids : :class:`~sfx.collision.sdf.shapes.Revolution` obstacles.
    boxes : :class:`sfx.geometry.Box` obstacles (their poses in the world frame).
    tolerance : undecided cells with ``r_out - r_in`` below it count as collisions (m).
    max_cells : cells per query beyond which a query counts as a collision.
    margin : the obstacles are grown by this much (m; 0: the exact test).

    Configurations are ``x = [px, py, pz, qx, qy, qz, qw]`` of the body origin in the
    obstacles' frame. Edges are checked by sampling: :meth:`motion_free` returns None.
    """

    def __init__(self, pieces: Sequence[Piece], solids: Sequence[Revolution] = (),
                 boxes: Sequence[Box] = (), *, tolerance: float = 1e-6,
                 max_cells: int = 200_000, margin: float = 0.0) -> None:
        self.pieces = tuple(pieces)
        if not self.pieces:
            raise InvalidConfig("pieces", [], "at least one piece")
        self.solids, self.boxes = tuple(solids), tuple(boxes)
        if not self.solids and not self.boxes:
            raise InvalidConfig("solids/boxes", (), "at least one obstacle")
        if not (isinstance(tolerance, float | int) and math.isfinite(tolerance)
                and tolerance > 0):
            raise InvalidConfig("tolerance", tolerance, "a positive length (m)")
        if not (isinstance(max_cells, int) and max_cells > 0):
            raise InvalidConfig("max_cells", max_cells, "a positive integer")
        if not (isinstance(margin, float | int) and math.isfinite(margin) and margin >= 0):
            raise InvalidConfig("margin", margin, "a length >= 0 (m)")
        self.rows = piece_rows(self.pieces, surfaces=True)
        self.solid_rows = piece_rows(self.pieces)
        self.obstacles = _obstacles(self.solids, self.boxes)
        self.bound = float(np.max(np.linalg.norm(self.rows[:, 17:20], axis=1)
                                  + self.rows[:, 20]))
        self.tolerance, self.max_cells, self.margin = float(tolerance), max_cells, float(margin)
        self.params = np.array([tolerance, float(max_cells), margin, self.bound])
        self.stats = np.zeros(4, dtype=np.int64)
        """queries, cells evaluated, queries cut by ``max_cells`` (counted as collisions)."""
        self.work = np.zeros((MAX_STACK + 2, 7))
        self._heap: tuple[Array, Array] | None = None
        self.clearance_cells = np.zeros(0, dtype=np.int64)
        features = [piece_feature(p) for p in self.pieces]
        features += [s.thickness() for s in self.solids]
        features += [2.0 * min(b.half_extents) for b in self.boxes]
        self._min_feature = float(min(features))

    # the protocol of sfx.collision.Collision
    @property
    def n_queries(self) -> int:  # type: ignore[override]
        return int(self.stats[0])

    @property
    def min_feature(self) -> float:
        """Smallest feature of obstacles and object (m): sets the checking resolution."""
        return self._min_feature

    def in_collision(self, x: Array) -> NDArray[np.bool_]:
        """Collision flags (N,) of poses ``x`` (N, 7) (or one pose (7,))."""
        x = np.asarray(x, dtype=np.float64)
        if x.ndim == 1:
            x = x.reshape(1, -1)
        if x.ndim != 2 or x.shape[1] < 7:
            raise InvalidConfig("x", f"shape {x.shape}", "(N, 7) poses [x, y, z, qx, qy, qz, qw]")
        if x.shape[1] != 7 or not x.flags.c_contiguous:
            x = np.ascontiguousarray(x[:, :7])
        flags: NDArray[np.bool_] = hits_batch(x, *self.arrays())
        return flags

    def compiled(self) -> CompiledKernel:
        """``hits_one(x7, *arrays) -> bool`` and its arrays (they include this test's
        statistics and scratch space: one caller at a time)."""
        return CompiledKernel(hits_one, self.arrays())

    # beyond the protocol
    def arrays(self) -> tuple[Any, ...]:
        """The arguments that follow ``x7`` in :func:`~sfx.collision.sdf.cells.hits_one`."""
        return (self.rows, self.solid_rows, self.params, *self.obstacles, self.stats,
                self.work)

    def clearance(self, x: Array, tol: float = 1e-6, max_cells: int = 1_000_000) -> Array:
        """Certified ``[lower, upper]`` (N, 2) of the object's signed distance to the
        obstacles at poses ``x`` (N, 7) (m; negative: depth of the deepest object point
        inside an obstacle), refined best-first to ``tol`` (m) or until ``max_cells``
        cells per pose (or :data:`~sfx.collision.sdf.cells.HEAP` open cells) are spent.
        The margin is not applied; :attr:`clearance_cells` holds the cells spent per
        pose."""
        x = np.ascontiguousarray(np.atleast_2d(np.asarray(x, dtype=np.float64))[:, :7])
        if self._heap is None:
            self._heap = (np.empty(HEAP), np.empty((HEAP, 8)))
        batch: Any = clearance_batch
        out: Array = batch(x, self.rows, self.solid_rows, *self.obstacles,
                                     *self._heap, float(tol), float(max_cells))
        self.clearance_cells = out[:, 2].astype(np.int64)
        return out[:, :2]

    def sd(self, points: Array) -> Array:
        """The obstacles' signed distance at world points (N, 3) (m)."""
        p = np.ascontiguousarray(np.atleast_2d(np.asarray(points, dtype=np.float64)))
        out: Array = sd_points(p, *self.obstacles[:6])
        return out

    def with_margin(self, margin: float) -> SdfCollision:
        """The same test with the obstacles grown by ``margin`` (m)."""
        other = copy.copy(self)
        other.margin = float(margin)
        other.params = self.params.copy()
        other.params[2] = margin
        other.stats = np.zeros(4, dtype=np.int64)
        other.work = np.zeros_like(self.work)
        other._heap = None
        return other

    def kernel(self) -> tuple[Any, tuple[Any, ...]]:
        """``(hits_one, arrays)`` (see :func:`kernel`)."""
        return kernel(self)


_OBSTACLE_CACHE: dict[Any, tuple[Any, ...]] = {}


def _obstacles(solids: tuple[Revolution, ...], boxes: tuple[Box, ...]) -> tuple[Any, ...]:
    """:func:`~sfx.collision.sdf.shapes.obstacle_rows`, cached per set of obstacles (the
    edge grids take ~0.1 s)."""
    key = (tuple((s.polygon.tobytes(), s.pose) for s in solids), boxes)
    if key not in _OBSTACLE_CACHE:
        if len(_OBSTACLE_CACHE) > 32:
            _OBSTACLE_CACHE.clear()
        _OBSTACLE_CACHE[key] = obstacle_rows(solids, boxes)
    return _OBSTACLE_CACHE[key]


def kernel(test: SdfCollision) -> tuple[Any, tuple[Any, ...]]:
    """The compiled per-configuration test and its arguments:
    ``fn(x7, *arrays) -> bool`` for compiled callers (numba functions take ``fn`` as a
    first-class function). The arguments include ``test``'s statistics and scratch space:
    one caller at a time. (:meth:`SdfCollision.compiled` is the same as a
    :class:`~sfx.collision.base.CompiledKernel`.)"""
    return hits_one, test.arrays()


# ----------------------------------------------------------------------------- factory


def pieces_of_shapes(shapes: Sequence[Any]) -> tuple[Piece, ...]:
    """Exact pieces of primitive shapes (body frame): a :class:`~sfx.geometry.Sphere` is a
    ball, a :class:`~sfx.geometry.Capsule` a tapered segment of equal radii, a
    :class:`~sfx.geometry.Cylinder` a solid cylinder; anything else raises
    :class:`~sfx.collision.base.UnsupportedBackend`."""
    from sfx.geometry import Capsule, Cylinder, Sphere

    out: list[Piece] = []
    for s in shapes:
        if isinstance(s, Sphere):
            out.append(Ball(s.pose.pos, s.radius))
        elif isinstance(s, Capsule):
            a, b = s.endpoints()
            out.append(TaperedSegment(tuple(a), tuple(b), s.radius, s.radius))
        elif isinstance(s, Cylinder):
            out.append(SolidCylinder(s.radius, s.length, pose=s.pose))
        else:
            raise UnsupportedBackend(f"sdf: no exact piece for a {type(s).__name__} "
                                     "(spheres, capsules, cylinders or the model's exact "
                                     "pieces)")
    return tuple(out)


def exact_world(world: object) -> SdfWorld:
    """The exact obstacles of ``world``: an :class:`SdfWorld` itself, a
    :class:`~sfx.collision.world.CollisionWorld`'s ``exact`` description, or the boxes
    of a world that holds boxes only; otherwise :class:`UnsupportedBackend`."""
    if isinstance(world, SdfWorld):
        return world
    from sfx.collision.world import CollisionWorld

    if not isinstance(world, CollisionWorld):
        raise UnsupportedBackend(f"sdf: needs an SdfWorld or a CollisionWorld, not "
                                 f"{type(world).__name__}")
    if isinstance(world.exact, SdfWorld):
        return world.exact
    boxes: list[Box] = []
    for o in world.obstacles.values():
        for s in o.shapes:
            if not isinstance(s, Box):
                raise UnsupportedBackend(f"sdf: the world's obstacle {o.name!r} has a "
                                         f"{type(s).__name__} and no exact description "
                                         "(CollisionWorld.exact)")
            boxes.append(Box(s.half_extents, pose=o.pose.compose(s.pose)))
    return SdfWorld((), tuple(boxes))


def sdf_collision(model: ObjectModel, world: object) -> SdfCollision:
    """The registry's ``sdf`` factory: the exact test of a rigid ``model`` (one part
    posed by ``x[:7]``) among the exact obstacles of ``world`` (:func:`exact_world`)."""
    from sfx.objects.base import RigidParts

    exact = exact_world(world)
    try:
        geo = model.geometry()
    except TypeError as err:
        raise UnsupportedBackend(f"sdf: {err}") from None
    if not isinstance(geo, RigidParts) or not geo.pose_is_x or len(geo.shapes) != 1:
        raise UnsupportedBackend("sdf: tests one rigid body posed by x[:7] (a RigidBody)")
    pieces = tuple(geo.exact[0]) if geo.exact is not None else pieces_of_shapes(geo.shapes[0])
    return SdfCollision(pieces, exact.solids, exact.boxes)
