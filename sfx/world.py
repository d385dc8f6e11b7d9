"""Compatibility module: the pybullet world lives in :mod:`sfx.collision.world` (and its
body builder in :mod:`sfx.collision.bodies`)."""

from __future__ import annotations

from sfx.collision.bodies import MAX_COMPOUND, BulletClient, pb, quiet_fds
from sfx.collision.checkers import MAX_RAYS, OBJECT_GROUP, RAY_GROUP, SWEEP_GROUP
from sfx.collision.world import MARGIN, CollisionWorld, Obstacle

__all__ = ["MARGIN", "MAX_COMPOUND", "MAX_RAYS", "OBJECT_GROUP", "RAY_GROUP", "SWEEP_GROUP",
           "BulletClient", "CollisionWorld", "Obstacle", "pb", "quiet_fds"]
