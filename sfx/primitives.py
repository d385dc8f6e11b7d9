"""Compatibility module: the compiled primitive kernels live in
:mod:`sfx.collision.primitives`."""

from __future__ import annotations

from sfx.collision.primitives import (
    PrimitiveChainCollision,
    PrimitiveRigidCollision,
    obstacle_rows,
    polyline_hits,
    primitive_shapes_supported,
    rigid_hits,
    segment_box_d2,
)

__all__ = ["PrimitiveChainCollision", "PrimitiveRigidCollision", "obstacle_rows",
           "polyline_hits", "primitive_shapes_supported", "rigid_hits", "segment_box_d2"]
