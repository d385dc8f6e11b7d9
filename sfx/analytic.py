"""Compatibility module: the exact capsule tests live in :mod:`sfx.collision.capsules`."""

from __future__ import annotations

from sfx.collision.capsules import CapsuleWorld, segment_distance

__all__ = ["CapsuleWorld", "segment_distance"]
