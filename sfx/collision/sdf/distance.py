"""Signed distance of the exact backend's obstacles, compiled (numba).

* A solid of revolution (:class:`~sfx.collision.sdf.shapes.Revolution`): for a point p,
  ``sd(p)`` is the signed 2D distance of ``(sqrt(px^2 + py^2), pz)`` to the polygon, the
  closing edge on the axis excluded from the boundary: the nearest point of a surface of
  revolution lies in p's own meridian half-plane, so this is the exact 3D distance. The
  sign comes from the nearest feature (edge side or vertex pseudo-normal; far points: a
  crossing count). A grid over the (r, z) plane lists the edges that can be nearest in
  each cell (:func:`edge_grid`); chunks of edges with bounding rectangles serve points
  off the grid.
* A box: the usual exact box distance in its frame.

The obstacles' ``sd`` (:func:`obstacle_sd`) is the minimum over them: 1-Lipschitz and
exact outside. Obstacle arrays everywhere: ``sh, ed, ch, gp, gi, bx`` = the shells,
edges, chunks, grid_ptr, grid_idx and boxes of
:func:`~sfx.collision.sdf.shapes.obstacle_rows` (passed one by one: numba increfs every
array taken out of a tuple, which doubled the cost of a distance in a loop).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

__all__ = ["BIG", "box_sd", "edge_grid", "obstacle_sd", "sd_gradient", "sd_points", "shell_sd"]

BIG = 1e9
"""A distance larger than any in a scene (m): "no cap"."""


@njit(cache=True, inline="always")
def _edge_d2(ed: Any, e: Any, qr: Any, qz: Any) -> Any:
    ax, az, dx, dz = ed[e, 0], ed[e, 1], ed[e, 2], ed[e, 3]
    t = min(max(((qr - ax) * dx + (qz - az) * dz) * ed[e, 4], 0.0), 1.0)
    ex, ez = ax + t * dx - qr, az + t * dz - qz
    return ex * ex + ez * ez, t


@njit(cache=True)
def _rect_edge_d(ed: Any, e: Any, r0: Any, r1: Any, z0: Any, z1: Any) -> Any:
    """Distance between edge ``e`` and the rectangle ``[r0, r1] x [z0, z1]``."""
    ax, az, dx, dz = ed[e, 0], ed[e, 1], ed[e, 2], ed[e, 3]
    lo, hi = 0.0, 1.0  # Liang-Barsky: does the segment meet the rectangle?
    meets = True
    for p, q in ((-dx, ax - r0), (dx, r1 - ax), (-dz, az - z0), (dz, z1 - az)):
        if p == 0.0:
            if q < 0.0:
                meets = False
        else:
            t = q / p
            if p < 0.0:
                lo = max(lo, t)
            else:
                hi = min(hi, t)
    if meets and lo <= hi:
        return 0.0
    best = np.inf
    for qr, qz in ((r0, z0), (r1, z0), (r0, z1), (r1, z1)):
        best = min(best, _edge_d2(ed, e, qr, qz)[0])
    for px, pz in ((ax, az), (ax + dx, az + dz)):
        ddr = max(r0 - px, 0.0, px - r1)
        ddz = max(z0 - pz, 0.0, pz - z1)
        best = min(best, ddr * ddr + ddz * ddz)
    return np.sqrt(best)


@njit(cache=True)
def edge_grid(ed: Any, r0: Any, z0: Any, cell: Any, nr: Any, nz: Any) -> Any:
    """Candidate nearest ed of every grid cell (see :func:`obstacle_rows`)."""
    ne = ed.shape[0]
    counts = np.zeros(nr * nz, dtype=np.int64)
    keep = np.zeros((nr * nz, ne), dtype=np.bool_)
    for iz in range(nz):
        for ir in range(nr):
            ra, za = r0 + ir * cell, z0 + iz * cell
            rb, zb = ra + cell, za + cell
            ub = np.inf
            for e in range(ne):
                far = 0.0
                for qr, qz in ((ra, za), (rb, za), (ra, zb), (rb, zb)):
                    far = max(far, _edge_d2(ed, e, qr, qz)[0])
                ub = min(ub, np.sqrt(far))
            k = iz * nr + ir
            for e in range(ne):
                if _rect_edge_d(ed, e, ra, rb, za, zb) <= ub * (1 + 1e-12) + 1e-15:
                    keep[k, e] = True
                    counts[k] += 1
    idx = np.empty(counts.sum(), dtype=np.int64)
    n = 0
    for k in range(nr * nz):
        for e in range(ne):
            if keep[k, e]:
                idx[n] = e
                n += 1
    return counts, idx


@njit(cache=True)
def _shell_far(qr: Any, qz: Any, k: Any, sh: Any, ed: Any, ch: Any, cap: Any) -> Any:
    """:func:`shell_sd` off the grid: the nearest edge within ``cap`` through the chunks'
    rectangles, ``(edge, t, d^2)``; edge -1 and ``(-1 inside / +1 outside)`` in ``t`` by a
    crossing count (a ray toward +r) when no edge is that close."""
    best2, bi, bt = cap * cap, -1, 0.0
    c0, c1 = int(sh[k, 12]), int(sh[k, 13])
    first, first_lb = -1, np.inf
    for c in range(c0, c1):
        dr = max(ch[c, 0] - qr, 0.0, qr - ch[c, 1])
        dz = max(ch[c, 2] - qz, 0.0, qz - ch[c, 3])
        if dr * dr + dz * dz < first_lb:
            first, first_lb = c, dr * dr + dz * dz
    for pas in range(2):
        for c in range(c0, c1):
            if (pas == 0) != (c == first):
                continue
            dr = max(ch[c, 0] - qr, 0.0, qr - ch[c, 1])
            dz = max(ch[c, 2] - qz, 0.0, qz - ch[c, 3])
            if dr * dr + dz * dz >= best2:
                continue
            for e in range(int(ch[c, 4]), int(ch[c, 5])):
                d2, t = _edge_d2(ed, e, qr, qz)
                if d2 < best2:
                    best2, bi, bt = d2, e, t
    if bi >= 0:
        return bi, bt, best2
    inside = False
    for c in range(c0, c1):
        if ch[c, 2] > qz or ch[c, 3] < qz or ch[c, 1] <= qr:
            continue
        for e in range(int(ch[c, 4]), int(ch[c, 5])):
            az, bz = ed[e, 1], ed[e, 1] + ed[e, 3]
            if (az <= qz < bz) or (bz <= qz < az):
                if ed[e, 0] + (qz - az) / ed[e, 3] * ed[e, 2] > qr:
                    inside = not inside
    return -1, -1.0 if inside else 1.0, best2


@njit(cache=True, inline="always")
def shell_sd(qr: Any, qz: Any, k: Any, sh: Any, ed: Any, ch: Any, gp: Any, gi: Any, cap: Any) -> Any:
    """Signed distance of ``(qr, qz)`` to shell ``k``'s polygon: exact on its grid or if
    below ``cap`` in magnitude; otherwise ``cap`` (outside) or ``-cap`` (inside)."""
    gr = (qr - sh[k, 17]) * sh[k, 19]
    gz = (qz - sh[k, 18]) * sh[k, 19]
    ir, iz, nr = int(gr), int(gz), int(sh[k, 20])
    if gr >= 0.0 and gz >= 0.0 and ir < nr and iz < int(sh[k, 21]):
        cell = int(sh[k, 22]) + iz * nr + ir
        best2, bi, bt = np.inf, -1, 0.0
        for j in range(gp[cell], gp[cell + 1]):
            d2, t = _edge_d2(ed, gi[j], qr, qz)
            if d2 < best2:
                best2, bi, bt = d2, gi[j], t
    else:
        bi, bt, best2 = _shell_far(qr, qz, k, sh, ed, ch, cap)
        if bi < 0:
            return bt * cap
    d = np.sqrt(best2)
    ax, az, dx, dz = ed[bi, 0], ed[bi, 1], ed[bi, 2], ed[bi, 3]
    if 0.0 < bt < 1.0:
        s = dx * (qz - az) - dz * (qr - ax)  # > 0: left of the edge, inside (CCW)
    elif bt <= 0.0:
        s = -((qr - ax) * ed[bi, 7] + (qz - az) * ed[bi, 8])
    else:
        s = -((qr - ax - dx) * ed[bi, 9] + (qz - az - dz) * ed[bi, 10])
    return -d if s > 0.0 else d


@njit(cache=True, inline="always")
def box_sd(x: Any, y: Any, z: Any, j: Any, bx: Any) -> Any:
    px, py, pz = x - bx[j, 0], y - bx[j, 1], z - bx[j, 2]
    out2, inside = 0.0, -np.inf
    for k in range(3):
        lk = bx[j, 3 + k] * px + bx[j, 6 + k] * py + bx[j, 9 + k] * pz
        q = abs(lk) - bx[j, 12 + k]
        if q > 0.0:
            out2 += q * q
        if q > inside:
            inside = q
    if out2 > 0.0:
        return np.sqrt(out2)
    return inside


@njit(cache=True, inline="always")
def obstacle_sd(x: Any, y: Any, z: Any, cap: Any, sh: Any, ed: Any, ch: Any, gp: Any, gi: Any,
        bx: Any) -> Any:
    """Obstacles' signed distance at ``(x, y, z)``, exact below ``cap``; ``>= cap`` means
    at least ``cap``. With ``cap < BIG`` a value ``<= 0`` is returned as soon as one
    obstacle contains the point (its magnitude is then exact only below ``cap``)."""
    best = cap
    for k in range(sh.shape[0]):
        px, py, pz = x - sh[k, 0], y - sh[k, 1], z - sh[k, 2]
        lx = sh[k, 3] * px + sh[k, 6] * py + sh[k, 9] * pz
        ly = sh[k, 4] * px + sh[k, 7] * py + sh[k, 10] * pz
        lz = sh[k, 5] * px + sh[k, 8] * py + sh[k, 11] * pz
        qr = np.sqrt(lx * lx + ly * ly)
        dr = max(qr - sh[k, 14], 0.0)
        dz = max(sh[k, 15] - lz, 0.0, lz - sh[k, 16])
        if best > 0.0 and dr * dr + dz * dz >= best * best:
            continue
        v = shell_sd(qr, lz, k, sh, ed, ch, gp, gi, best if best > 0.0 else BIG)
        if v < best:
            best = v
            if best <= 0.0 and cap < BIG:
                return best
    for j in range(bx.shape[0]):
        if best > 0.0:  # the box lies in its bounding ball: sd >= |p - c| - radius
            dx, dy, dz = x - bx[j, 0], y - bx[j, 1], z - bx[j, 2]
            reach = best + bx[j, 15]
            if dx * dx + dy * dy + dz * dz >= reach * reach:
                continue
        v = box_sd(x, y, z, j, bx)
        if v < best:
            best = v
            if best <= 0.0 and cap < BIG:
                return best
    return best



@njit(cache=True)
def sd_gradient(x: Any, y: Any, z: Any, sh: Any, ed: Any, ch: Any, gp: Any, gi: Any, bx: Any) -> Any:
    e = 1e-7
    gx = (obstacle_sd(x + e, y, z, BIG, sh, ed, ch, gp, gi, bx)
          - obstacle_sd(x - e, y, z, BIG, sh, ed, ch, gp, gi, bx))
    gy = (obstacle_sd(x, y + e, z, BIG, sh, ed, ch, gp, gi, bx)
          - obstacle_sd(x, y - e, z, BIG, sh, ed, ch, gp, gi, bx))
    gz = (obstacle_sd(x, y, z + e, BIG, sh, ed, ch, gp, gi, bx)
          - obstacle_sd(x, y, z - e, BIG, sh, ed, ch, gp, gi, bx))
    n = np.sqrt(gx * gx + gy * gy + gz * gz)
    if n == 0.0:
        return 0.0, 0.0, 1.0
    return gx / n, gy / n, gz / n


@njit(cache=True)
def sd_points(points: Any, sh: Any, ed: Any, ch: Any, gp: Any, gi: Any, bx: Any) -> Any:
    """The obstacles' exact signed distance at ``points`` (N, 3) (m)."""
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        out[k] = obstacle_sd(points[k, 0], points[k, 1], points[k, 2], BIG, sh, ed, ch, gp, gi, bx)
    return out

