"""Compatibility module: the exact backend lives in :mod:`sfx.collision.sdf`.

``from sfx.sdf import SdfCollision, Revolution, least_lift, ...`` keeps working; new code
imports from :mod:`sfx.collision.sdf`.
"""

from __future__ import annotations

from sfx.collision.sdf import (
    Ball,
    Piece,
    Revolution,
    SdfCollision,
    SolidCylinder,
    TaperedSegment,
    TorusSector,
    contains_points,
    kernel,
    least_lift,
    least_shift,
    least_translation,
    piece_feature,
    piece_rows,
    transformed,
)

__all__ = ["Ball", "Piece", "Revolution", "SdfCollision", "SolidCylinder", "TaperedSegment",
           "TorusSector", "contains_points", "kernel", "least_lift", "least_shift",
           "least_translation", "piece_feature", "piece_rows", "transformed"]
