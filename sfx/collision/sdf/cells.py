"""The object's cells and the two searches over them, compiled (numba).

Each piece row (:func:`~sfx.collision.sdf.shapes.piece_rows`) is parametrised (segment
and arc parameter; polar cylinder and torus coordinates for the solid zones; arclength
along a profile and azimuth for their boundary surfaces) and its cells are bounded by
balls: a cell with centre ``c`` carries an inner radius ``r_in`` (the ball
``B(c, r_in)`` lies in the piece; 0 for solid and surface cells, whose centre lies in the
piece) and an outer radius ``r_out`` (``B(c, r_out)`` contains the cell) (:func:`_cell`).

* :func:`hits_one`, the collision test, depth first: ``sd(c) <= r_in``: collision (a
  point of the piece has ``sd <= 0``; contact counts); ``sd(c) > r_out`` (or a projected
  bound > 0, :mod:`sfx.collision.sdf.bounds`): the cell is free; otherwise split it,
  down to ``r_out - r_in < tolerance``: such an undecided cell is called a collision (the
  object is then within ``tolerance`` of an obstacle), as is a query that needs more than
  ``max_cells`` cells. Only boundaries are refined (swept balls whole, the solid zones'
  boundary surfaces); an object inside an obstacle is caught by its first cell's centre,
  an obstacle inside the object by the obstacle's reference point.
* :func:`clearance_one`, certified bounds of ``min over the object of sd``, best first.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from sfx.collision.sdf.bounds import surface_bound, surface_split, swept_bound
from sfx.collision.sdf.distance import BIG, obstacle_sd, sd_gradient
from sfx.collision.sdf.shapes import ARC, CYL, REV, ROW, SEG, TOR

__all__ = ["HEAP", "MAX_STACK", "clearance_batch", "clearance_one", "contains_points",
           "hits_batch", "hits_one"]

MAX_STACK = 256
"""Depth-first stack of cells per query (binary splits: far more than needed)."""
HEAP = 1 << 19
"""Open cells of the best-first clearance search."""


@njit(cache=True)
def _pose_matrix(x7: Any, m: Any) -> Any:
    """Rotation of pose ``x7`` into ``m`` (3, 3)."""
    qx, qy, qz, qw = x7[3], x7[4], x7[5], x7[6]
    n = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx, qy, qz, qw = qx / n, qy / n, qz / n, qw / n
    m[0, 0], m[0, 1], m[0, 2] = 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), \
        2 * (qx * qz + qy * qw)
    m[1, 0], m[1, 1], m[1, 2] = 2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), \
        2 * (qy * qz - qx * qw)
    m[2, 0], m[2, 1], m[2, 2] = 2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), \
        1 - 2 * (qx * qx + qy * qy)


@njit(cache=True)
def _world_row(row: Any, m: Any, x7: Any, w: Any) -> Any:
    """``row`` (body frame) moved to the pose (rotation ``m``, position ``x7[:3]``)."""
    w[:] = row
    for i in range(3):
        w[1 + i] = m[i, 0] * row[1] + m[i, 1] * row[2] + m[i, 2] * row[3] + x7[i]
        w[17 + i] = m[i, 0] * row[17] + m[i, 1] * row[18] + m[i, 2] * row[19] + x7[i]
    if int(row[0]) == SEG:
        for i in range(3):
            w[4 + i] = m[i, 0] * row[4] + m[i, 1] * row[5] + m[i, 2] * row[6] + x7[i]
    else:
        for i in range(3):
            for j in range(3):
                w[4 + 3 * i + j] = (m[i, 0] * row[4 + j] + m[i, 1] * row[7 + j]
                                    + m[i, 2] * row[10 + j])


@njit(cache=True)
def _cell(w: Any, c: Any, out: Any) -> Any:
    """Centre (world), inner and outer radius of cell ``c`` of world row ``w`` into
    ``out[0:5]``; ``out[5]`` the first column of the range to split (1, 3 or 5)."""
    typ = int(w[0])
    if typ == SEG:
        tm, h = 0.5 * (c[1] + c[2]), 0.5 * (c[2] - c[1])
        for i in range(3):
            out[i] = w[1 + i] + tm * (w[4 + i] - w[1 + i])
        out[3] = w[7] + tm * (w[8] - w[7])
        out[4] = out[3] + h * (w[9] + w[10])
        out[5] = 1
        return
    um, hu = 0.5 * (c[1] + c[2]), 0.5 * (c[2] - c[1])
    vm, hv = 0.5 * (c[3] + c[4]), 0.5 * (c[4] - c[3])
    out[3] = 0.0
    if typ == ARC:
        lx, ly, lz = w[13] * np.cos(um), w[13] * np.sin(um), 0.0
        out[3] = w[14]
        out[4] = w[14] + 2.0 * w[13] * np.sin(0.5 * hu)
        out[5] = 1
    elif typ == CYL:  # (s, psi, t)
        tm, ht = 0.5 * (c[5] + c[6]), 0.5 * (c[6] - c[5])
        lx, ly, lz = um * np.cos(vm), um * np.sin(vm), tm
        ang = 2.0 * c[2] * np.sin(0.5 * hv)
        plane = hu + ang
        out[4] = np.sqrt(plane * plane + ht * ht)
        out[5] = 1 if hu >= ang and hu >= ht else (3 if ang >= ht else 5)
    elif typ == TOR:  # (phi, s, psi)
        pm, hp = 0.5 * (c[5] + c[6]), 0.5 * (c[6] - c[5])
        rho = w[13] + vm * np.cos(pm)
        lx, ly, lz = rho * np.cos(um), rho * np.sin(um), vm * np.sin(pm)
        af = 2.0 * (w[13] + c[4]) * np.sin(0.5 * hu)
        ap = 2.0 * c[4] * np.sin(0.5 * hp)
        out[4] = af + hv + ap
        out[5] = 1 if af >= hv and af >= ap else (3 if hv >= ap else 5)
    elif typ == REV:  # (w, psi): w arclength along the profile
        n = int(w[30])
        lx, ly, lz, sm = 0.0, 0.0, 0.0, 0.0
        acc = 0.0
        for j in range(n - 1):
            s0, t0, s1, t1 = w[22 + 2 * j], w[23 + 2 * j], w[24 + 2 * j], w[25 + 2 * j]
            seg = np.sqrt((s1 - s0) ** 2 + (t1 - t0) ** 2)
            if um <= acc + seg or j == n - 2:
                f = min(max((um - acc) / seg, 0.0), 1.0)
                sm, lz = s0 + f * (s1 - s0), t0 + f * (t1 - t0)
                break
            acc += seg
        lx, ly = sm * np.cos(vm), sm * np.sin(vm)
        # a move along the profile (<= hu, in the meridian plane at psi) plus the chord at
        # radius sm, whose part in that plane is radial, 2 sm sin^2(hv / 2)
        sv = np.sin(0.5 * hv)
        ang = 2.0 * sm * sv
        out[4] = np.sqrt(hu * hu + ang * ang + 2.0 * hu * ang * sv)
        out[5] = 1 if hu >= ang else 3
    else:  # TEND: (w, psi): the cut disc for w <= a, then the tube, w scaled by R + a
        big, a = w[13], w[14]
        if um <= a:
            sm, phi = um, w[15]
        else:
            sm, phi = a, w[15] + w[16] * (um - a) / (big + a)
        rho = big + sm * np.cos(vm)
        lx, ly, lz = rho * np.cos(phi), rho * np.sin(phi), sm * np.sin(vm)
        ang = 2.0 * sm * np.sin(0.5 * hv)
        out[4] = hu + ang
        out[5] = 1 if hu >= ang else 3
    for i in range(3):
        out[i] = w[1 + i] + w[4 + 3 * i] * lx + w[5 + 3 * i] * ly + w[6 + 3 * i] * lz


@njit(cache=True)
def _push_root(w: Any, stack: Any, n: Any) -> Any:
    typ = int(w[0])
    stack[n, :] = 0.0
    if typ == SEG:
        stack[n, 1], stack[n, 2] = 0.0, 1.0
    elif typ == ARC:
        stack[n, 1], stack[n, 2] = w[15], w[16]
    elif typ == CYL:
        stack[n, 1], stack[n, 2] = w[13], w[14]
        stack[n, 3], stack[n, 4] = 0.0, 2.0 * np.pi
        stack[n, 5], stack[n, 6] = w[15], w[16]
    elif typ == TOR:
        stack[n, 1], stack[n, 2] = w[15], w[16]
        stack[n, 3], stack[n, 4] = 0.0, w[14]
        stack[n, 5], stack[n, 6] = 0.0, 2.0 * np.pi
    elif typ == REV:
        stack[n, 1], stack[n, 2] = 0.0, w[31]
        stack[n, 3], stack[n, 4] = 0.0, 2.0 * np.pi
    else:  # TEND
        stack[n, 1], stack[n, 2] = 0.0, w[14] + (w[13] + w[14]) * w[21]
        stack[n, 3], stack[n, 4] = 0.0, 2.0 * np.pi
    return n + 1


@njit(cache=True)
def _split(stack: Any, n: Any, c: Any, dim: Any) -> Any:
    mid = 0.5 * (c[dim] + c[dim + 1])
    stack[n, :] = c
    stack[n, dim + 1] = mid
    stack[n + 1, :] = c
    stack[n + 1, dim] = mid
    return n + 2



@njit(cache=True)
def _contains(px: Any, py: Any, pz: Any, rows: Any) -> Any:
    """Whether the body-frame point lies in the union of solid ``rows`` (closed sets)."""
    for i in range(rows.shape[0]):
        r = rows[i]
        dx, dy, dz = px - r[17], py - r[18], pz - r[19]
        if dx * dx + dy * dy + dz * dz > r[20] * r[20]:
            continue
        typ = int(r[0])
        if typ == SEG:
            length = r[9]
            ax, ay, az = px - r[1], py - r[2], pz - r[3]
            if length == 0.0:
                if ax * ax + ay * ay + az * az <= r[7] * r[7]:
                    return True
                continue
            ex, ey, ez = (r[4] - r[1]) / length, (r[5] - r[2]) / length, (r[6] - r[3]) / length
            along = ax * ex + ay * ey + az * ez
            perp = np.sqrt(max(ax * ax + ay * ay + az * az - along * along, 0.0))
            kk = (r[8] - r[7]) / length  # d r / d s
            if abs(kk) < 1.0:  # minimiser of |p - c(s)| - r(s), convex in s
                s = along + kk * perp / np.sqrt(1.0 - kk * kk)
            else:
                s = length if kk > 0 else 0.0  # one end ball contains the rest
            s = min(max(s, 0.0), length)
            rad = r[7] + kk * s
            if (along - s) ** 2 + perp * perp <= rad * rad:
                return True
            continue
        ox, oy, oz = px - r[1], py - r[2], pz - r[3]
        lx = r[4] * ox + r[7] * oy + r[10] * oz
        ly = r[5] * ox + r[8] * oy + r[11] * oz
        lz = r[6] * ox + r[9] * oy + r[12] * oz
        rho = np.sqrt(lx * lx + ly * ly)
        if typ == CYL:
            if r[13] <= rho <= r[14] and r[15] <= lz <= r[16]:
                return True
            continue
        phi = np.arctan2(ly, lx)
        phi = r[15] + (phi - r[15]) % (2.0 * np.pi)  # into [phi0, phi0 + 2 pi)
        if typ == TOR:
            if phi <= r[16] and (rho - r[13]) ** 2 + lz * lz <= r[14] * r[14]:
                return True
            continue
        if phi > r[16]:  # ARC beyond its range: the nearer end
            phi = r[16] if phi - r[16] <= 2.0 * np.pi - (phi - r[15]) else r[15]
        cx, cy = r[13] * np.cos(phi), r[13] * np.sin(phi)
        if (lx - cx) ** 2 + (ly - cy) ** 2 + lz * lz <= r[14] * r[14]:
            return True
    return False


@njit(cache=True)
def contains_points(points: Any, rows: Any) -> Any:
    """Whether each body-frame point (N, 3) lies in the union of solid ``rows``."""
    out = np.zeros(points.shape[0], dtype=np.bool_)
    for k in range(points.shape[0]):
        out[k] = _contains(points[k, 0], points[k, 1], points[k, 2], rows)
    return out


@njit(cache=True)
def hits_one(x7: Any, rows: Any, solid: Any, params: Any, sh: Any, ed: Any, ch: Any, gp: Any,
        gi: Any, bx: Any, refs: Any, stats: Any, work: Any) -> Any:
    """Whether the object at pose ``x7`` ``[x, y, z, qx, qy, qz, qw]`` (its body origin)
    touches or penetrates the obstacles grown by ``params[2]`` (m).

    ``rows``, ``solid``: the surface and solid rows of :func:`piece_rows`; ``params``: tolerance
    (m), max cells per query, margin (m), the object's bounding radius about its origin
    (m); ``sh .. refs``: :func:`obstacle_rows`; ``stats`` (int64): queries, cells, capped
    queries; ``work``: scratch (>= :data:`MAX_STACK` + 2, 7).

    The object collides iff a boundary surface of one of its pieces meets the obstacles
    (cells of the surface rows; balls are tested whole), or it lies inside an obstacle
    (its first tested cell's centre is then inside), or an obstacle lies inside it (the
    obstacle's reference point, tested when its bounding ball fits in the object's).
    """
    tol, max_cells, margin, bound = params[0], params[1], params[2], params[3]
    stats[0] += 1
    d0 = obstacle_sd(x7[0], x7[1], x7[2], bound + margin + 1e-12, sh, ed, ch, gp, gi, bx) - margin
    if d0 > bound:
        return False
    m = np.empty((3, 3))
    _pose_matrix(x7, m)
    for k in range(refs.shape[0]):
        dx, dy, dz = refs[k, 3] - x7[0], refs[k, 4] - x7[1], refs[k, 5] - x7[2]
        if np.sqrt(dx * dx + dy * dy + dz * dz) + refs[k, 6] > bound + margin:
            continue
        ox, oy, oz = refs[k, 0] - x7[0], refs[k, 1] - x7[1], refs[k, 2] - x7[2]
        if _contains(m[0, 0] * ox + m[1, 0] * oy + m[2, 0] * oz,
                     m[0, 1] * ox + m[1, 1] * oy + m[2, 1] * oz,
                     m[0, 2] * ox + m[1, 2] * oy + m[2, 2] * oz, solid):
            return True
    w = np.empty(ROW)
    out = np.empty(6)
    c = np.empty(7)
    cells = 0
    for i in range(rows.shape[0]):
        _world_row(rows[i], m, x7, w)
        ux, uy, uz, br = w[17] - x7[0], w[18] - x7[1], w[19] - x7[2], w[20]
        if np.sqrt(ux * ux + uy * uy + uz * uz) + br < d0:
            continue
        if obstacle_sd(w[17], w[18], w[19], br + margin + 1e-12, sh, ed, ch, gp, gi, bx) - margin > br:
            continue
        n = _push_root(w, work, 0)
        while n > 0:
            n -= 1
            c[:] = work[n]
            _cell(w, c, out)
            cells += 1
            d = obstacle_sd(out[0], out[1], out[2], out[4] + margin + 1e-12, sh, ed, ch, gp, gi,
                    bx) - margin
            if d <= out[3]:
                stats[1] += cells
                return True
            if d > out[4]:
                continue
            dim = int(out[5])
            if w[0] <= ARC:
                if swept_bound(w, c, out, sh, ed, ch, gp, gi, bx) > margin:
                    continue
            elif w[0] >= REV:
                sb = surface_bound(w, c[1], c[2], c[3], c[4], out[0], out[1], out[2], out[4],
                                    sh, ed, ch, gp, gi, bx) - margin
                if sb > 0.0:
                    continue
                if sb > d - out[4]:  # the projected bound is the better: split for it
                    dim = surface_split(w, c, out, d + margin, sh, ed, ch, gp, gi, bx)
            if out[4] - out[3] < tol or cells > max_cells or n + 2 > work.shape[0]:
                stats[1] += cells
                if out[4] - out[3] >= tol:
                    stats[2] += 1
                return True
            n = _split(work, n, c, dim)
    stats[1] += cells
    return False


@njit(cache=True)
def hits_batch(poses: Any, rows: Any, solid: Any, params: Any, sh: Any, ed: Any, ch: Any,
        gp: Any, gi: Any, bx: Any, refs: Any, stats: Any, work: Any) -> Any:
    """:func:`hits_one` of every row of ``poses`` (N, 7)."""
    flags = np.zeros(poses.shape[0], dtype=np.bool_)
    for k in range(poses.shape[0]):
        flags[k] = hits_one(poses[k], rows, solid, params, sh, ed, ch, gp, gi, bx, refs, stats,
                            work)
    return flags



@njit(cache=True)
def _heap_push(keys: Any, cells: Any, n: Any, key: Any, c: Any) -> Any:
    """Push ``(key, c)`` onto the min-heap of ``n`` entries; returns the new size."""
    i = n
    while i > 0:
        parent = (i - 1) // 2
        if keys[parent] <= key:
            break
        keys[i] = keys[parent]
        cells[i, :] = cells[parent]
        i = parent
    keys[i] = key
    cells[i, :] = c
    return n + 1


@njit(cache=True)
def _heap_pop(keys: Any, cells: Any, n: Any, c: Any) -> Any:
    """Pop the smallest entry into ``c`` (returns its key); the heap then has n - 1."""
    top = keys[0]
    c[:] = cells[0]
    n -= 1
    key, i = keys[n], 0
    while True:
        j = 2 * i + 1
        if j >= n:
            break
        if j + 1 < n and keys[j + 1] < keys[j]:
            j += 1
        if keys[j] >= key:
            break
        keys[i] = keys[j]
        cells[i, :] = cells[j]
        i = j
    keys[i] = key
    cells[i, :] = cells[n]
    return top


@njit(cache=True)
def _best_first(x7: Any, rows: Any, sh: Any, ed: Any, ch: Any, gp: Any, gi: Any, bx: Any,
        keys: Any, cells: Any, tol: Any, max_cells: Any) -> Any:
    """Best-first bounds ``(lower, upper)`` of the minimum of ``sd`` over the union of
    ``rows`` at pose ``x7``: pop the cell of least lower bound ``sd(c) - r_out``; stop
    when it is within ``tol`` of the best point value, or when ``max_cells`` cells or the
    heap are spent (then the least lower bound left is returned). ``cells`` rows are
    ``(row index, ranges)``. Balls (SEG, ARC rows) are not split inside: where one dips
    into an obstacle, the upper bound is the value at the point ``r`` deep along
    ``-grad sd`` (exact at a flat face), the lower bound ``sd(c) - r``."""
    m = np.empty((3, 3))
    _pose_matrix(x7, m)
    world = np.empty((rows.shape[0], ROW))
    out = np.empty(6)
    c = np.zeros(8)
    upper = BIG
    n = 0
    cap = keys.shape[0] - 2
    for i in range(rows.shape[0]):
        _world_row(rows[i], m, x7, world[i])
        _push_root(world[i], cells[n:n + 1, 1:], 0)
        cells[n, 0] = i
        db = obstacle_sd(world[i, 17], world[i, 18], world[i, 19], BIG, sh, ed, ch, gp, gi, bx)
        n = _heap_push(keys, cells, n, db - world[i, 20], cells[n].copy())
    spent = 0
    final = BIG  # least lower bound of the cells refined to tol
    while n > 0:
        if keys[0] >= upper - tol or spent >= max_cells or n >= cap:
            return min(final, keys[0], upper), upper, spent
        _heap_pop(keys, cells, n, c)
        n -= 1
        w = world[int(c[0])]
        _cell(w, c[1:], out)
        spent += 1
        d = obstacle_sd(out[0], out[1], out[2], BIG, sh, ed, ch, gp, gi, bx)
        if d >= out[3]:
            up = d - out[3]
        else:  # a ball that dips in: a point deeper in it, along -grad sd
            gx, gy, gz = sd_gradient(out[0], out[1], out[2], sh, ed, ch, gp, gi, bx)
            r = out[3]
            up = min(d, obstacle_sd(out[0] - r * gx, out[1] - r * gy, out[2] - r * gz, BIG, sh, ed, ch,
                            gp, gi, bx))
        upper = min(upper, up)
        lo = d - out[4]
        projected = False
        if w[0] <= ARC:
            lo = max(lo, swept_bound(w, c[1:], out, sh, ed, ch, gp, gi, bx))
        elif w[0] >= REV:
            sb = surface_bound(w, c[2], c[3], c[4], c[5], out[0], out[1], out[2], out[4],
                                sh, ed, ch, gp, gi, bx)
            projected = sb > lo
            lo = max(lo, sb)
        if lo >= upper - tol:
            final = min(final, lo)
            continue
        if out[4] - out[3] <= tol:
            final = min(final, lo)
            continue
        dim = int(out[5]) + 1
        if projected:
            dim = surface_split(w, c[1:], out, d, sh, ed, ch, gp, gi, bx) + 1
        mid = 0.5 * (c[dim] + c[dim + 1])
        for half in range(2):
            child = c.copy()
            if half == 0:
                child[dim + 1] = mid
            else:
                child[dim] = mid
            _cell(w, child[1:], out)
            dc = obstacle_sd(out[0], out[1], out[2], BIG, sh, ed, ch, gp, gi, bx)
            spent += 1
            if dc >= out[3]:
                upper = min(upper, dc - out[3])
            key = dc - out[4]
            if w[0] <= ARC:
                key = max(key, swept_bound(w, child[1:], out, sh, ed, ch, gp, gi, bx))
            elif w[0] >= REV:
                key = max(key, surface_bound(w, child[2], child[3], child[4], child[5],
                                              out[0], out[1], out[2], out[4], sh, ed, ch,
                                              gp, gi, bx))
            n = _heap_push(keys, cells, n, key, child)
    return min(final, upper), upper, spent


@njit(cache=True)
def clearance_one(x7: Any, rows: Any, solid: Any, sh: Any, ed: Any, ch: Any, gp: Any, gi: Any,
        bx: Any, refs: Any, keys: Any, cells: Any, tol: Any, max_cells: Any) -> Any:
    """Certified bounds ``(lower, upper)`` of ``min over the object of sd`` at ``x7``
    (m; negative: the depth of the deepest object point in an obstacle), and the cells
    spent. The object's boundary decides where it is free (outside the obstacles the
    distance has no minimum inside the object), its solid rows where it is not."""
    lo, up, spent = _best_first(x7, rows, sh, ed, ch, gp, gi, bx, keys, cells, tol, max_cells)
    if lo > 0.0:
        m = np.empty((3, 3))
        _pose_matrix(x7, m)
        inside = False
        for k in range(refs.shape[0]):
            ox, oy, oz = refs[k, 0] - x7[0], refs[k, 1] - x7[1], refs[k, 2] - x7[2]
            if _contains(m[0, 0] * ox + m[1, 0] * oy + m[2, 0] * oz,
                         m[0, 1] * ox + m[1, 1] * oy + m[2, 1] * oz,
                         m[0, 2] * ox + m[1, 2] * oy + m[2, 2] * oz, solid):
                inside = True
        if not inside:
            return lo, up, spent
    lo2, up2, spent2 = _best_first(x7, solid, sh, ed, ch, gp, gi, bx, keys, cells, tol, max_cells)
    return lo2, min(up, up2), spent + spent2


@njit(cache=True)
def clearance_batch(poses: Any, rows: Any, solid: Any, sh: Any, ed: Any, ch: Any, gp: Any,
        gi: Any, bx: Any, refs: Any, keys: Any, cells: Any, tol: Any, max_cells: Any) -> Any:
    out = np.empty((poses.shape[0], 3))
    for k in range(poses.shape[0]):
        out[k, 0], out[k, 1], out[k, 2] = clearance_one(
            poses[k], rows, solid, sh, ed, ch, gp, gi, bx, refs, keys, cells, tol, max_cells)
    return out

