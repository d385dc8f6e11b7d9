"""Compiled kernels (numba) for the planners' hot path: band energy, exact segment-capsule
tests and bounds checks on one configuration or a batch.

Each kernel has a numpy twin elsewhere (``Band.energy``, ``analytic.segment_distance``)
and the tests compare them, so a speed-up cannot change an answer.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, fastmath=False)
def band_energy(pts: np.ndarray, closed: bool, k: np.ndarray, rest: np.ndarray) -> float:
    """Eq. 2 for one band: ``pts`` (m, 3) in chain order, fixed ends included."""
    m = pts.shape[0]
    n = m if closed else m - 1
    e = 0.0
    for i in range(n):
        j = (i + 1) % m
        dx = pts[j, 0] - pts[i, 0]
        dy = pts[j, 1] - pts[i, 1]
        dz = pts[j, 2] - pts[i, 2]
        s = np.sqrt(dx * dx + dy * dy + dz * dz) - rest[(i + 1) % n if closed else i]
        if s > 0.0:
            e += 0.5 * k[(i + 1) % n if closed else i] * s * s
    return e


@njit(cache=True)
def _seg_seg_dist2(p1, q1, p2, q2) -> float:
    eps = 1e-15
    d1 = q1 - p1
    d2 = q2 - p2
    r = p1 - p2
    a = d1 @ d1
    e = d2 @ d2
    f = d2 @ r
    if a <= eps and e <= eps:
        s = 0.0
        t = 0.0
    elif a <= eps:
        s = 0.0
        t = min(max(f / e, 0.0), 1.0)
    else:
        c = d1 @ r
        if e <= eps:
            t = 0.0
            s = min(max(-c / a, 0.0), 1.0)
        else:
            b = d1 @ d2
            denom = a * e - b * b
            s = min(max((b * f - c * e) / denom, 0.0), 1.0) if denom > eps * a * e else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = min(max(-c / a, 0.0), 1.0)
            elif t > 1.0:
                t = 1.0
                s = min(max((b - c) / a, 0.0), 1.0)
    diff = (p1 + s * d1) - (p2 + t * d2)
    return diff @ diff


@njit(cache=True)
def segments_hit_capsules(pts, closed, p0, p1, r) -> bool:
    """Does any segment of the polyline ``pts`` (closed: last to first too) come closer
    than ``r[j]`` to capsule axis ``p0[j]-p1[j]``? A single point is a zero segment."""
    m = pts.shape[0]
    n = m if closed and m > 2 else max(m - 1, 1)
    for i in range(n):
        a = pts[i]
        b = pts[(i + 1) % m] if m > 1 else pts[i]
        for j in range(p0.shape[0]):
            if _seg_seg_dist2(a, b, p0[j], p1[j]) < r[j] * r[j]:
                return True
    return False


@njit(cache=True)
def batch_segments_hit_capsules(states, closed, p0, p1, r) -> np.ndarray:
    """:func:`segments_hit_capsules` for a batch ``states`` (N, m, 3)."""
    out = np.zeros(states.shape[0], dtype=np.bool_)
    for n in range(states.shape[0]):
        out[n] = segments_hit_capsules(states[n], closed, p0, p1, r)
    return out
