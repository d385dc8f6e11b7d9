"""Factories of the analytic and compiled backends (see :mod:`sfx.collision.registry`).

Each reads the obstacles from the world it is given and raises
:class:`~sfx.collision.base.UnsupportedBackend` when it cannot test them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sfx.collision.base import UnsupportedBackend

if TYPE_CHECKING:
    from sfx.collision.base import Collision
    from sfx.collision.world import CollisionWorld
    from sfx.objects.base import ObjectModel

__all__ = ["capsules", "ellipses", "frustum", "primitives", "primitives_rigid"]


def _world(world: object, backend: str) -> CollisionWorld:
    from sfx.collision.world import CollisionWorld

    if not isinstance(world, CollisionWorld):
        raise UnsupportedBackend(f"{backend}: needs a CollisionWorld, not {type(world).__name__}")
    return world


def primitives(model: ObjectModel, world: object) -> Collision:
    """Exact compiled tests of a rigid capsule object or a capsule chain among capsule,
    sphere and box obstacles."""
    from sfx.collision.primitives import PrimitiveChainCollision, PrimitiveRigidCollision
    from sfx.objects.base import RigidParts

    w = _world(world, "primitives")
    try:
        geo = model.geometry()
    except TypeError as err:
        raise UnsupportedBackend(f"primitives: {err}") from None
    if isinstance(geo, RigidParts) and geo.pose_is_x:
        return PrimitiveRigidCollision(w, model)
    return PrimitiveChainCollision(w, model)


def primitives_rigid(model: ObjectModel, world: object) -> Collision:
    """:func:`primitives` for one rigid part only (what ``auto`` tries first)."""
    from sfx.collision.primitives import PrimitiveRigidCollision

    return PrimitiveRigidCollision(_world(world, "primitives"), model)


def capsules(model: ObjectModel, world: object) -> Collision:
    """Exact tests of a polyline among capsule and sphere obstacles: from a
    :class:`CollisionWorld`'s shapes, or a list of ``(p0, p1, radius)`` rows."""
    from sfx.collision.capsules import CapsuleWorld, capsule_rows

    if isinstance(world, list | tuple):
        rows = list(world)
    else:
        w = _world(world, "capsules")
        rows = [r for o in w.obstacles.values() for r in capsule_rows(o.shapes, o.pose)]
    return CapsuleWorld(rows, model)


def frustum(model: ObjectModel, world: object) -> Collision:
    """Exact tests of a polyline against the world's one :class:`~sfx.geometry.Frustum`
    (obstacles drawn with :meth:`CollisionWorld.add_visual` are not obstacles)."""
    from dataclasses import replace

    from sfx.collision.frustum import FrustumCollision
    from sfx.geometry import Frustum

    w = _world(world, "frustum")
    solids = [(s, o.pose) for o in w.obstacles.values() for s in o.shapes]
    shape, pose = solids[0] if solids else (None, None)
    if len(solids) != 1 or not isinstance(shape, Frustum) or pose is None:
        kinds = sorted({type(s).__name__ for s, _ in solids})
        raise UnsupportedBackend(f"frustum: needs exactly one Frustum obstacle, got {kinds}")
    return FrustumCollision(replace(shape, pose=pose.compose(shape.pose)), model)


def ellipses(model: ObjectModel, world: object) -> Collision:
    """The planar ellipse world itself (it is its own collision test)."""
    from sfx.collision.ellipses import EllipseWorld

    if not isinstance(world, EllipseWorld):
        raise UnsupportedBackend(f"ellipses: needs an EllipseWorld, not {type(world).__name__}")
    if model.space.workspace_dim != 2 or model.space.se3:
        raise UnsupportedBackend("ellipses: tests planar point masses only")
    return world
