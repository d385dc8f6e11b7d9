"""Compiled (numba) segment kernels shared by the exact collision backends: closest points
of segments (Ericson, *Real-Time Collision Detection*, 5.1.9), segment-capsule and
segment-frustum tests, one configuration or a batch.

Each kernel has a numpy twin (:func:`sfx.collision.capsules.segment_distance`, the
frustum's closed form) and the tests compare them, so a speed-up cannot change an answer.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

__all__ = ["batch_band_hits_frustum", "batch_segments_hit_capsules", "closest_on_segments",
           "flat_points", "polyline_hits_frustum", "seg_seg_dist2", "segment_box_disjoint",
           "segment_hits_frustum", "segments_hit_capsules"]


@njit(cache=True)
def closest_on_segments(a: Any, b: Any, c: Any, d: Any) -> Any:
    """Closest points of segments a-b and c-d (Ericson 5.1.9) in scalar arithmetic:
    their parameters s, t and the vector from the point on c-d to the point on a-b."""
    d1x, d1y, d1z = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    d2x, d2y, d2z = d[0] - c[0], d[1] - c[1], d[2] - c[2]
    rx, ry, rz = a[0] - c[0], a[1] - c[1], a[2] - c[2]
    aa = d1x * d1x + d1y * d1y + d1z * d1z
    ee = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    s = t = 0.0
    if aa <= 1e-15 and ee > 1e-15:
        t = min(max(f / ee, 0.0), 1.0)
    elif aa > 1e-15:
        cc = d1x * rx + d1y * ry + d1z * rz
        if ee <= 1e-15:
            s = min(max(-cc / aa, 0.0), 1.0)
        else:
            bb = d1x * d2x + d1y * d2y + d1z * d2z
            den = aa * ee - bb * bb
            s = min(max((bb * f - cc * ee) / den, 0.0), 1.0) if den > 1e-15 * aa * ee else 0.0
            t = (bb * s + f) / ee
            if t < 0.0:
                t = 0.0
                s = min(max(-cc / aa, 0.0), 1.0)
            elif t > 1.0:
                t = 1.0
                s = min(max((bb - cc) / aa, 0.0), 1.0)
    return s, t, rx + s * d1x - t * d2x, ry + s * d1y - t * d2y, rz + s * d1z - t * d2z


@njit(cache=True)
def segment_box_disjoint(a: Any, b: Any, lo: Any, hi: Any) -> bool:
    """Whether the bounding box of segment a-b misses the box lo..hi."""
    for k in range(3):
        if min(a[k], b[k]) > hi[k] or max(a[k], b[k]) < lo[k]:
            return True
    return False


@njit(cache=True)
def seg_seg_dist2(p1: Any, q1: Any, p2: Any, q2: Any) -> float:
    """Squared distance between segments p1-q1 and p2-q2."""
    _, _, ex, ey, ez = closest_on_segments(p1, q1, p2, q2)
    d2: float = ex * ex + ey * ey + ez * ez
    return d2


@njit(cache=True)
def segments_hit_capsules(pts: Any, closed: Any, p0: Any, p1: Any, r: Any) -> bool:
    """Does any segment of the polyline ``pts`` (closed: last to first too) come closer
    than ``r[j]`` to capsule axis ``p0[j]-p1[j]``? A single point is a zero segment."""
    m = pts.shape[0]
    n = m if closed and m > 2 else max(m - 1, 1)
    for i in range(n):
        a = pts[i]
        b = pts[(i + 1) % m] if m > 1 else pts[i]
        for j in range(p0.shape[0]):
            if seg_seg_dist2(a, b, p0[j], p1[j]) < r[j] * r[j]:
                return True
    return False


@njit(cache=True)
def batch_segments_hit_capsules(states: Any, closed: Any, p0: Any, p1: Any, r: Any) -> np.ndarray:
    """:func:`segments_hit_capsules` for a batch ``states`` (N, m, 3)."""
    out = np.zeros(states.shape[0], dtype=np.bool_)
    for n in range(states.shape[0]):
        out[n] = segments_hit_capsules(states[n], closed, p0, p1, r)
    return out


@njit(cache=True)
def frustum_gap(
    ax: Any,
    ay: Any,
    az: Any,
    bx: Any,
    by: Any,
    bz: Any,
    t: Any,
    r0: Any,
    slope: Any,
) -> float:
    """rho(t) - r(z(t)) at parameter t of segment a-b (frustum axis z, radius r0 + slope z)."""
    x = ax + t * (bx - ax)
    y = ay + t * (by - ay)
    z = az + t * (bz - az)
    gap: float = np.sqrt(x * x + y * y) - (r0 + slope * z)
    return gap


@njit(cache=True)
def segment_hits_frustum(a: Any, b: Any, r0: Any, slope: Any, h: Any) -> bool:
    """Does segment a-b touch the interior of the solid frustum 0 < z < h, rho < r0 + slope z?

    Exact: on the part of the segment with 0 <= z <= h, f(t) = rho(t) - r(z(t)) is convex
    (a norm of an affine map minus an affine map), so its minimum is at an end of that
    part or at a root of f'(t) = 0, which is a quadratic in t. Contact counts as free.
    """
    dz = b[2] - a[2]
    t0, t1 = 0.0, 1.0
    if dz == 0.0:
        if not (0.0 < a[2] < h):
            return False
    else:
        ta = (0.0 - a[2]) / dz
        tb = (h - a[2]) / dz
        lo = min(ta, tb)
        hi = max(ta, tb)
        t0 = max(t0, lo)
        t1 = min(t1, hi)
        if t0 > t1:
            return False
    ux, uy = a[0], a[1]
    vx, vy = b[0] - a[0], b[1] - a[1]
    c1 = slope * dz  # d r(z(t)) / dt
    w = vx * vx + vy * vy
    s = ux * vx + uy * vy
    q = ux * ux + uy * uy
    best = min(frustum_gap(a[0], a[1], a[2], b[0], b[1], b[2], t0, r0, slope),
               frustum_gap(a[0], a[1], a[2], b[0], b[1], b[2], t1, r0, slope))
    # stationary points: (s + t w)^2 = c1^2 (q + 2 s t + w t^2)
    qa = w * w - c1 * c1 * w
    qb = 2.0 * s * w - 2.0 * c1 * c1 * s
    qc = s * s - c1 * c1 * q
    roots = np.empty(2)
    nr = 0
    if abs(qa) > 1e-300:
        disc = qb * qb - 4.0 * qa * qc
        if disc >= 0.0:
            sq = np.sqrt(disc)
            roots[0] = (-qb - sq) / (2.0 * qa)
            roots[1] = (-qb + sq) / (2.0 * qa)
            nr = 2
    elif abs(qb) > 1e-300:
        roots[0] = -qc / qb
        nr = 1
    for i in range(nr):
        t = roots[i]
        if t0 < t < t1:
            best = min(best, frustum_gap(a[0], a[1], a[2], b[0], b[1], b[2], t, r0, slope))
    # the frustum's interior only: the flat caps at z = 0 and z = h are its boundary
    if best >= 0.0:
        return False
    if t0 == t1:
        zt = a[2] + t0 * dz
        inside: bool = 0.0 < zt < h
        return inside
    return True


@njit(cache=True)
def batch_band_hits_frustum(states: Any, closed: Any, r0: Any, slope: Any, h: Any) -> np.ndarray:
    """For bands ``states`` (N, m, 3): does any segment touch the frustum's interior?"""
    out = np.zeros(states.shape[0], dtype=np.bool_)
    for n in range(states.shape[0]):
        pts = states[n]
        m = pts.shape[0]
        k = m if closed else m - 1
        for i in range(k):
            if segment_hits_frustum(pts[i], pts[(i + 1) % m], r0, slope, h):
                out[n] = True
                break
    return out


@njit(cache=True)
def flat_points(x: Any, has_ends: Any, ends: Any) -> Any:
    """The points (m, 3) of a flat polyline configuration: ``x.reshape(-1, 3)``, between
    the fixed end points ``ends`` (2, 3) when ``has_ends``."""
    n = x.shape[0] // 3
    if not has_ends:
        return x.reshape(n, 3)
    pts = np.empty((n + 2, 3))
    pts[0] = ends[0]
    pts[n + 1] = ends[1]
    for i in range(3 * n):
        pts[1 + i // 3, i % 3] = x[i]
    return pts


@njit(cache=True)
def polyline_hits_frustum(pts: Any, closed: Any, r0: Any, slope: Any, h: Any) -> bool:
    """Does any segment of the polyline ``pts`` (m, 3) touch the frustum's interior?"""
    m = pts.shape[0]
    k = m if closed else m - 1
    for i in range(k):
        if segment_hits_frustum(pts[i], pts[(i + 1) % m], r0, slope, h):
            return True
    return False
