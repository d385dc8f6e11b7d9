"""The mask strap's quasi-static flow (:mod:`sfx.scenarios.mask`): springs (Eq. 2) plus a
contact penalty, compiled. Imported when frames are made, never at configuration time."""

from __future__ import annotations

import numpy as np
from numba import njit

from sfx.collision.kernels import closest_on_segments, segment_box_disjoint

__all__ = ["flow_gradient"]


@njit(cache=True)
def flow_gradient(q, k, rest, p0, p1, r, lo, hi, skin, kc):
    """grad F (Eq. 2 plus the contact penalty) at every point of the strap q (m, 3), and
    whether any segment is inside a contact skin (lo, hi: the skins' bounding boxes)."""
    grad = np.zeros_like(q)
    touching = False
    for i in range(q.shape[0] - 1):
        a, b = q[i], q[i + 1]
        d = b - a
        length = np.sqrt(d @ d)
        if length > rest[i]:
            g = k * (length - rest[i]) / length * d
            grad[i + 1] += g
            grad[i] -= g
        for j in range(p0.shape[0]):
            if segment_box_disjoint(a, b, lo[j], hi[j]):
                continue
            s, _, ex, ey, ez = closest_on_segments(a, b, p0[j], p1[j])
            dist = np.sqrt(ex * ex + ey * ey + ez * ez)
            pen = r[j] + skin - dist
            if pen > 0.0:
                touching = True
                w = -kc * pen / max(dist, 1e-12)
                grad[i, 0] += (1.0 - s) * w * ex
                grad[i, 1] += (1.0 - s) * w * ey
                grad[i, 2] += (1.0 - s) * w * ez
                grad[i + 1, 0] += s * w * ex
                grad[i + 1, 1] += s * w * ey
                grad[i + 1, 2] += s * w * ez
    return grad, touching
