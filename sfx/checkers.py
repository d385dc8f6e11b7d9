"""Compatibility module: the query objects live in :mod:`sfx.collision.checkers`."""

from __future__ import annotations

from sfx.collision.checkers import BandChecker, ChainChecker, RigidChecker

__all__ = ["BandChecker", "ChainChecker", "RigidChecker"]
