"""A collision test that also refuses the configurations a model's constraint rules out.

Some object models have a validity constraint besides collisions: a rope loop's segments
cannot stretch (:meth:`sfx.objects.rope.Rope.overstretched`). Such a configuration is
not in the free space ``X_free`` (Sec. III), so the escape problem must treat it as it
treats a collision; :func:`with_constraint` wraps any backend's test so that
``in_collision`` flags both. The constraint must be *convex along straight edges* (it
holds between two states that satisfy it), as the rope's is: then an edge is valid when
its end states satisfy the constraint and the wrapped test finds it free, and the exact
edge answer of the wrapped backend (``motion_free``) stays exact.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sfx.collision.base import Collision, CollisionBase, CompiledKernel

__all__ = ["ConstrainedCollision", "with_constraint"]

Array = NDArray[np.float64]
Flags = NDArray[np.bool_]


class ConstrainedCollision(CollisionBase):
    """``inner``'s collision test, with configurations where ``violated`` is True flagged
    too (a constraint convex along straight edges; see the module docstring)."""

    def __init__(self, inner: Collision, violated: Callable[[Array], Flags]) -> None:
        self.inner = inner
        self.violated = violated

    @property
    def n_queries(self) -> int:  # type: ignore[override]
        return int(self.inner.n_queries)

    @property
    def min_feature(self) -> float:
        return float(self.inner.min_feature)

    def in_collision(self, x: Array) -> Flags:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        bad = np.asarray(self.violated(x), dtype=bool).reshape(len(x))
        out: Flags = np.asarray(self.inner.in_collision(x), dtype=bool) | bad
        return out

    def motion_free(self, a: Array, b: Array) -> bool | None:
        if bool(np.any(self.violated(np.stack([a, b])))):
            return False
        return self.inner.motion_free(a, b)

    def compiled(self) -> CompiledKernel | None:
        return None

    def close(self) -> None:
        self.inner.close()
        super().close()

    def __getattr__(self, name: str) -> Any:
        # the wrapped backend's own members (its arrays, cross-check twins, ...)
        if name.startswith("_") or name in ("inner", "violated"):
            raise AttributeError(name)
        return getattr(self.inner, name)


def with_constraint(collision: Collision, violated: Callable[[Array], Flags],
                    ) -> ConstrainedCollision:
    """``collision`` that also flags configurations with ``violated(x)`` (N,) True."""
    return ConstrainedCollision(collision, violated)
