"""The contract of a collision test, and the compiled hook estimators may use.

A :class:`Collision` answers, for one object model among one frame's obstacles: which
configurations are in collision (contact and penetration; for bands a segment touching
or wholly inside an obstacle), how many it was asked (``n_queries``), the thinnest
feature that bounds a safe checking step (``min_feature``, m), whether a straight edge is
free where it can say so exactly (``motion_free``: ``True``/``False``, or ``None`` to let
the problem sample the edge), and a compiled kernel of its test for estimators that run
in numba (``compiled``, or ``None``). ``close`` releases what the test owns.

Optional capability, checked with ``isinstance``: :class:`ExactGrid` (exact segment and
box tests, used by the grid estimator).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

__all__ = ["Collision", "CollisionBase", "CompiledKernel", "ExactGrid", "UnsupportedBackend"]

Array = NDArray[np.float64]
Flags = NDArray[np.bool_]


@dataclass(frozen=True)
class CompiledKernel:
    """A collision test of ONE flat configuration as a numba function.

    ``hits(x, *arrays) -> bool`` is an ``@njit`` function of ``x`` (float64[:], the
    model's flat configuration) and the arrays it needs, ``arrays``; other ``@njit``
    code calls it without a Python crossing (``kernel.hits(x, *kernel.arrays)``), and so
    can Python (:meth:`__call__`). It gives the same answer as ``in_collision``.

    ``segment(a, b, *arrays) -> bool``, where the backend has an exact edge test: an
    ``@njit`` function that is True when the straight edge a-b (the model's
    interpolation) touches an obstacle, the compiled ``not motion_free(a, b)``; ``None``
    where edges must be sampled. Both read the same ``arrays``.
    """

    hits: Any
    arrays: tuple[Any, ...]
    segment: Any = None

    def __call__(self, x: Array) -> bool:
        return bool(self.hits(np.ascontiguousarray(x, dtype=np.float64), *self.arrays))

    def segment_hits(self, a: Array, b: Array) -> bool:
        """:attr:`segment` from Python (a ValueError where there is none)."""
        if self.segment is None:
            raise ValueError("this compiled kernel has no exact segment test")
        return bool(self.segment(np.ascontiguousarray(a, dtype=np.float64),
                                 np.ascontiguousarray(b, dtype=np.float64), *self.arrays))


@runtime_checkable
class Collision(Protocol):
    """What an :class:`sfx.problem.EscapeProblem` needs from a collision test."""

    @property
    def n_queries(self) -> int:
        """Configurations checked so far."""
        ...

    @property
    def min_feature(self) -> float:
        """Smallest obstacle (or object) thickness, m: bounds the safe check step."""
        ...

    def in_collision(self, x: Array) -> Flags:
        """Collision flags (N,) of configurations ``x`` of shape (N, dim)."""
        ...

    def motion_free(self, a: Array, b: Array) -> bool | None:
        """Exact continuous test of the straight edge a-b, or ``None`` if not available."""
        ...

    def compiled(self) -> CompiledKernel | None:
        """The test as a :class:`CompiledKernel`, or ``None``."""
        ...

    def close(self) -> None:
        """Release what the test owns (idempotent)."""
        ...


@runtime_checkable
class ExactGrid(Protocol):
    """Exact segment and box tests of a point mass (the grid estimator's bracket)."""

    def segments_free(self, a: Array, b: Array) -> Flags:
        """Whether each segment a[i]-b[i] (N, d) avoids every obstacle interior."""
        ...

    def boxes_blocked(self, low: Array, high: Array) -> Flags:
        """Whether each axis-aligned box low[i]..high[i] lies wholly inside an obstacle."""
        ...


class UnsupportedBackend(TypeError):
    """A backend cannot test this model among these obstacles (the registry tries the
    next one for ``auto``, or reports the reason)."""


class CollisionBase:
    """Defaults for the optional members: no exact edge test, no compiled kernel, a plain
    query count; ``close`` releases what :meth:`own` handed over."""

    n_queries: int = 0
    _min_feature: float = math.inf

    @property
    def min_feature(self) -> float:
        return self._min_feature

    def motion_free(self, a: Array, b: Array) -> bool | None:
        return None

    def compiled(self) -> CompiledKernel | None:
        return None

    def own(self, resource: Any) -> CollisionBase:
        """Close ``resource`` (e.g. a world made for this test alone) with this test."""
        self._owned: list[Any] = [*getattr(self, "_owned", []), resource]
        return self

    def close(self) -> None:
        """Close what :meth:`own` handed over (nothing else to release)."""
        for resource in getattr(self, "_owned", []):
            resource.close()
        self._owned = []
