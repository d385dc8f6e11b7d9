"""Quasi-static flow of a polyline of points among capsule obstacles, compiled: the radish
band (:mod:`sfx.scenarios.radish`, Eq. 2) and the rope loop (:mod:`sfx.scenarios.rope`,
gravity plus a stiff penalty on stretched segments). Imported when frames and scripted
escapes are made, never at configuration time.

The flow minimises F = sum 1/2 k max(|r_i - r_{i-1}| - L, 0)^2 + sum m_i g z_i
+ sum 1/2 k_c max(r_j + skin - d_ij, 0)^2 (d_ij: distance of segment i to capsule axis j)
by steps x <- x - a grad F with the largest point move capped; points listed in ``held``
do not move and a plane constraint can keep every point at one height.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sfx.collision.kernels import closest_on_segments, segment_box_disjoint

__all__ = ["LoopFlow", "loop_gradient"]


@njit(cache=True)
def loop_gradient(q, closed, k, rest, mg, p0, p1, r, lo, hi, skin, kc, targets, kt):
    """grad F at every point of the polyline q (m, 3) (closed: last to first too), and the
    deepest skin penetration (m, 0 when no segment is inside a skin).

    ``k`` (N/m) and ``rest`` (m) per segment, ``mg`` (N) per point (weights along -z),
    capsules ``p0``-``p1`` of radius ``r`` with skin bounding boxes ``lo``/``hi``, skin
    thickness ``skin`` (m) and penalty stiffness ``kc`` (N/m); springs of ``kt`` (N/m)
    pull the points towards ``targets`` (m, 3).
    """
    m = q.shape[0]
    grad = np.zeros_like(q)
    for i in range(m):
        grad[i, 2] += mg[i]
        for c in range(3):
            grad[i, c] += kt * (q[i, c] - targets[i, c])
    deepest = 0.0
    n = m if closed else m - 1
    for i in range(n):
        j1 = (i + 1) % m
        a, b = q[i], q[j1]
        dx, dy, dz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
        length = np.sqrt(dx * dx + dy * dy + dz * dz)
        if length > rest[i]:
            w = k[i] * (length - rest[i]) / length
            grad[j1, 0] += w * dx
            grad[j1, 1] += w * dy
            grad[j1, 2] += w * dz
            grad[i, 0] -= w * dx
            grad[i, 1] -= w * dy
            grad[i, 2] -= w * dz
        for j in range(p0.shape[0]):
            if segment_box_disjoint(a, b, lo[j], hi[j]):
                continue
            s, _, ex, ey, ez = closest_on_segments(a, b, p0[j], p1[j])
            dist = np.sqrt(ex * ex + ey * ey + ez * ez)
            pen = r[j] + skin - dist
            if pen > 0.0:
                deepest = max(deepest, pen)
                w = -kc * pen / max(dist, 1e-12)
                grad[i, 0] += (1.0 - s) * w * ex
                grad[i, 1] += (1.0 - s) * w * ey
                grad[i, 2] += (1.0 - s) * w * ez
                grad[j1, 0] += s * w * ex
                grad[j1, 1] += s * w * ey
                grad[j1, 2] += s * w * ez
    return grad, deepest


@njit(cache=True)
def _run(q, free, planar, n_steps, tol, step, max_move, closed, k, rest, mg, p0, p1, r, lo,
         hi, skin, kc, targets, kt):
    """Flow steps until the largest move falls below ``tol`` (m) or ``n_steps`` ran."""
    z = q[:, 2].copy()
    steps = 0
    for _ in range(n_steps):
        grad, _ = loop_gradient(q, closed, k, rest, mg, p0, p1, r, lo, hi, skin, kc, targets,
                                kt)
        top = 0.0
        for i in range(q.shape[0]):
            if not free[i]:
                grad[i, :] = 0.0
            if planar:
                grad[i, 2] = 0.0
            g2 = grad[i, 0] ** 2 + grad[i, 1] ** 2 + grad[i, 2] ** 2
            top = max(top, np.sqrt(g2) * step)
        scale = 1.0 if top <= max_move else max_move / top
        for i in range(q.shape[0]):
            for c in range(3):
                q[i, c] -= scale * step * grad[i, c]
            if planar:
                q[i, 2] = z[i]
        steps += 1
        if top * scale < tol:
            break
    return steps


class LoopFlow:
    """The overdamped flow of one polyline (closed or open) among capsules.

    Parameters
    ----------
    capsules : obstacle rows ``(p0, p1, radius)`` (m).
    stiffness, rest : per segment (N/m, m); one value broadcasts.
    weights : m_i g per point (N), gravity along -z; 0 for a massless band.
    skin : contact skin (m) kept between the polyline and every capsule.
    contact_stiffness : penalty stiffness k_c (N/m).
    closed : the last point joins the first.
    """

    def __init__(self, capsules, n_points: int, stiffness, rest, weights=0.0,
                 skin: float = 0.0015, contact_stiffness: float = 2000.0,
                 closed: bool = True) -> None:
        n_seg = n_points if closed else n_points - 1
        self.p0 = np.array([c[0] for c in capsules], float).reshape(-1, 3)
        self.p1 = np.array([c[1] for c in capsules], float).reshape(-1, 3)
        self.r = np.array([c[2] for c in capsules], float)
        reach = (self.r + skin)[:, None]
        self.lo = np.minimum(self.p0, self.p1) - reach
        self.hi = np.maximum(self.p0, self.p1) + reach
        self.k = np.broadcast_to(np.asarray(stiffness, float), (n_seg,)).copy()
        self.rest = np.broadcast_to(np.asarray(rest, float), (n_seg,)).copy()
        self.mg = np.broadcast_to(np.asarray(weights, float), (n_points,)).copy()
        self.skin, self.kc, self.closed = float(skin), float(contact_stiffness), bool(closed)
        # a stable explicit step for the stiffest term
        self.step = 0.4 / max(float(self.k.max()), self.kc)

    def gradient(self, q: np.ndarray) -> tuple[np.ndarray, float]:
        """grad F (m, 3) and the deepest skin penetration (m) at ``q``."""
        q = np.ascontiguousarray(q, float)
        return loop_gradient(q, self.closed, self.k, self.rest, self.mg, self.p0, self.p1,
                             self.r, self.lo, self.hi, self.skin, self.kc, q, 0.0)

    def run(self, q: np.ndarray, n_steps: int = 20000, tol: float = 1e-7,
            max_move: float = 5e-4, held: tuple[int, ...] = (), planar: bool = False,
            targets: np.ndarray | None = None, target_stiffness: float = 0.0,
            ) -> tuple[np.ndarray, int]:
        """Flow from ``q`` (m, 3) until points move less than ``tol`` (m) a step (or
        ``n_steps`` ran); ``held`` points stay put, ``planar`` keeps every height, springs
        of ``target_stiffness`` (N/m) pull the points towards ``targets`` (m, 3).
        Returns the new points and the steps taken."""
        out = np.array(q, dtype=float, copy=True)
        free = np.ones(len(out), dtype=np.bool_)
        free[list(held)] = False
        tg = out.copy() if targets is None else np.ascontiguousarray(targets, float)
        steps = _run(out, free, planar, int(n_steps), float(tol), self.step, float(max_move),
                     self.closed, self.k, self.rest, self.mg, self.p0, self.p1, self.r,
                     self.lo, self.hi, self.skin, self.kc, tg, float(target_stiffness))
        return out, int(steps)
