"""Exact tests of a point mass in the plane against axis-aligned ellipses (the appendix's
2D benchmark).

A point is in collision when it lies strictly inside an ellipse, and a straight edge when
it passes strictly inside one (the closure of the free space is free, Sec. III): the
point of the edge nearest the ellipse's centre in its normalised frame decides. Also the
exact segment and box tests of the grid estimator (:class:`sfx.collision.ExactGrid`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit

from sfx.collision.base import CollisionBase, CompiledKernel
from sfx.errors import InvalidConfig

__all__ = ["INSIDE", "EllipseWorld", "check_ellipses", "ellipse_hits_one",
           "ellipse_segment_hits"]

INSIDE = 1.0 - 1e-12
"""A point is inside an ellipse when its normalised radius^2 is below this: points within
1e-12 (relative) of the boundary are on it, so rounding cannot split a test."""


def check_ellipses(ellipses: object, field: str = "scenario.ellipses") -> np.ndarray:
    """Validate ``[[cx, cy, rx, ry], ...]`` and return it as an (n, 4) array."""
    try:
        arr = np.asarray(ellipses, dtype=float)
    except (TypeError, ValueError):
        raise InvalidConfig(field, ellipses,
                            "a list of [cx, cy, rx, ry] rows of numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 4 or len(arr) == 0:
        raise InvalidConfig(field, ellipses, "a non-empty list of [cx, cy, rx, ry] rows")
    if not np.all(np.isfinite(arr)):
        raise InvalidConfig(field, ellipses, "finite numbers only")
    bad = np.flatnonzero(np.any(arr[:, 2:] <= 0, axis=1))
    if len(bad):
        i = int(bad[0])
        raise InvalidConfig(
            f"{field}[{i}]", arr[i].tolist(), "semi-axes rx, ry (3rd and 4th numbers) must be > 0"
        )
    return arr



class EllipseWorld(CollisionBase):
    """Exact collision tests of a point against axis-aligned ellipses."""

    def __init__(self, ellipses: Sequence[Sequence[float]] | np.ndarray) -> None:
        e = check_ellipses(ellipses)
        self.ellipses = e
        self._c = np.ascontiguousarray(e[:, :2])
        self._inv_r = 1.0 / e[:, 2:]
        self.n_queries = 0

    @property
    def min_feature(self) -> float:
        return float(2.0 * self.ellipses[:, 2:].min())

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        self.n_queries += len(x)
        if len(x) == 1:  # the validity checker's hot path: compiled, same arithmetic
            return np.array([_point_hits(x[0, 0], x[0, 1], self._c, self._inv_r)])
        u = (x[:, None, :2] - self._c) * self._inv_r
        out: np.ndarray = np.any(np.einsum("nkd,nkd->nk", u, u) < INSIDE, axis=1)
        return out

    def motion_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Exact: does the segment a-b avoid every ellipse interior? (compiled; the same
        arithmetic as :meth:`segments_free`)"""
        self.n_queries += 1
        return not _segment_hits(float(a[0]), float(a[1]), float(b[0]), float(b[1]),
                                 self._c, self._inv_r)

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Vectorised exact segment test for segment arrays a, b of shape (N, 2).

        Only segments whose bounding box overlaps an ellipse's are tested against it.
        """
        a, b = np.asarray(a, float)[:, :2], np.asarray(b, float)[:, :2]
        # canonical direction: the answer for a segment must not depend on its orientation
        swap = (b[:, 0] < a[:, 0]) | ((b[:, 0] == a[:, 0]) & (b[:, 1] < a[:, 1]))
        a, b = np.where(swap[:, None], b, a), np.where(swap[:, None], a, b)
        free = np.ones(len(a), bool)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        for c, inv in zip(self._c, self._inv_r, strict=True):
            r = 1.0 / inv
            cand = np.flatnonzero(np.all((hi > c - r) & (lo < c + r), axis=1) & free)
            if len(cand) == 0:
                continue
            p = (a[cand] - c) * inv
            d = (b[cand] - a[cand]) * inv
            dd = np.einsum("nd,nd->n", d, d)
            safe = np.where(dd > 0, dd, 1.0)
            t = np.clip(np.where(dd > 0, -np.einsum("nd,nd->n", p, d) / safe, 0.0), 0.0, 1.0)
            m = p + t[:, None] * d
            free[cand[np.einsum("nd,nd->n", m, m) < INSIDE]] = False
        return free

    def boxes_blocked(self, low: np.ndarray, high: np.ndarray) -> np.ndarray:
        """True where an axis-aligned box lies wholly in an ellipse's interior.

        Ellipses are convex, so a box is inside iff its four corners are.
        """
        corners = [
            np.stack([low[:, 0], low[:, 1]], 1),
            np.stack([high[:, 0], low[:, 1]], 1),
            np.stack([low[:, 0], high[:, 1]], 1),
            np.stack([high[:, 0], high[:, 1]], 1),
        ]
        inside = None
        for c in corners:
            u = (c[:, None, :] - self._c) * self._inv_r
            ins = np.einsum("nkd,nkd->nk", u, u) < INSIDE
            inside = ins if inside is None else inside & ins
        out: np.ndarray = np.any(inside, axis=1)
        return out

    def compiled(self) -> CompiledKernel:
        return CompiledKernel(ellipse_hits_one, (self._c, self._inv_r), ellipse_segment_hits)


@njit(cache=True)
def _point_hits(x: Any, y: Any, c: Any, inv_r: Any) -> bool:
    for k in range(c.shape[0]):
        u = (x - c[k, 0]) * inv_r[k, 0]
        v = (y - c[k, 1]) * inv_r[k, 1]
        if u * u + v * v < INSIDE:
            return True
    return False


@njit(cache=True)
def _segment_hits(ax: Any, ay: Any, bx: Any, by: Any, c: Any, inv_r: Any) -> bool:
    """Scalar :meth:`EllipseWorld.segments_free` (negated) for one segment."""
    if bx < ax or (bx == ax and by < ay):  # canonical direction, as the vectorised test
        ax, ay, bx, by = bx, by, ax, ay
    lox, hix, loy, hiy = min(ax, bx), max(ax, bx), min(ay, by), max(ay, by)
    for k in range(c.shape[0]):
        rx, ry = 1.0 / inv_r[k, 0], 1.0 / inv_r[k, 1]
        if not (hix > c[k, 0] - rx and lox < c[k, 0] + rx
                and hiy > c[k, 1] - ry and loy < c[k, 1] + ry):
            continue
        px, py = (ax - c[k, 0]) * inv_r[k, 0], (ay - c[k, 1]) * inv_r[k, 1]
        dx, dy = (bx - ax) * inv_r[k, 0], (by - ay) * inv_r[k, 1]
        dd = dx * dx + dy * dy
        t = 0.0
        if dd > 0:
            t = min(max(-(px * dx + py * dy) / dd, 0.0), 1.0)
        mx, my = px + t * dx, py + t * dy
        if mx * mx + my * my < INSIDE:
            return True
    return False


@njit(cache=True)
def ellipse_hits_one(x: Any, c: Any, inv_r: Any) -> bool:
    """Collision flag of one planar point ``x`` (2,) (the :class:`CompiledKernel`)."""
    return _point_hits(x[0], x[1], c, inv_r)


@njit(cache=True)
def ellipse_segment_hits(a: Any, b: Any, c: Any, inv_r: Any) -> bool:
    """Whether the segment a-b (planar points (2,)) passes strictly inside an ellipse:
    :meth:`EllipseWorld.motion_free` negated (the :class:`CompiledKernel`'s segment)."""
    return _segment_hits(a[0], a[1], b[0], b[1], c, inv_r)
