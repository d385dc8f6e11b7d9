"""Projected lower bounds of the obstacles' distance over a cell of the object (numba).

Swept balls and surfaces get a bound through each shell's (r, z) plane: the exact ranges
of r^2 and z over the cell (:func:`swept_bound`, :func:`surface_bound`). A torus or disc
turning about the bowl's own axis projects to its section there, so a contact all around
the rim of a coaxial tube or disc is decided in a few hundred cells (the 3D ball bound
alone needed tens of thousands at 10 um). Boxes get the 3D ball bound.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from sfx.collision.sdf.distance import BIG, box_sd, shell_sd
from sfx.collision.sdf.shapes import REV, SEG

__all__ = ["surface_bound", "surface_split", "swept_bound"]


@njit(cache=True, inline="always")
def _wave_cs(p0: Any, a: Any, b: Any, f0: Any, f1: Any, c0: Any, s0: Any, c1: Any, s1: Any) -> Any:
    """Range of ``p0 + a cos(f) + b sin(f)`` over ``[f0, f1]``, given the cosines and
    sines of the ends: the ends, and the extremes where the derivative
    ``b cos f - a sin f`` changes sign inside (by the signs at the ends when the range is
    shorter than pi, by the extremes' angles otherwise)."""
    v0, v1 = p0 + a * c0 + b * s0, p0 + a * c1 + b * s1
    lo, hi = min(v0, v1), max(v0, v1)
    amp = np.sqrt(a * a + b * b)
    if amp == 0.0:
        return lo, hi
    if f1 - f0 < np.pi:
        g0, g1 = b * c0 - a * s0, b * c1 - a * s1
        if g0 > 0.0 and g1 < 0.0:
            hi = p0 + amp
        elif g0 < 0.0 and g1 > 0.0:
            lo = p0 - amp
        return lo, hi
    top = np.arctan2(b, a)  # the maximum; the minimum half a turn on
    if top + 2.0 * np.pi * np.ceil((f0 - top) / (2.0 * np.pi)) <= f1:
        hi = p0 + amp
    bot = top + np.pi
    if bot + 2.0 * np.pi * np.ceil((f0 - bot) / (2.0 * np.pi)) <= f1:
        lo = p0 - amp
    return lo, hi


@njit(cache=True, inline="always")
def _wave_range(p0: Any, a: Any, b: Any, f0: Any, f1: Any) -> Any:
    """Range of ``p0 + a cos(f) + b sin(f)`` over ``[f0, f1]``."""
    return _wave_cs(p0, a, b, f0, f1, np.cos(f0), np.sin(f0), np.cos(f1), np.sin(f1))


@njit(cache=True)
def swept_bound(w: Any, c: Any, out: Any, sh: Any, ed: Any, ch: Any, gp: Any, gi: Any, bx: Any) -> Any:
    """A lower bound of sd over a swept-ball cell (SEG or ARC row ``w``, cell ``c``):
    for each shell, through the cell's axis projected into the shell's (r, z) plane
    (sd there is the 2D distance, 1-Lipschitz, and a ball of radius r stays within r of
    its centre's projection): the 2D distance at the centre of the projection's box
    (the exact ranges of r^2 and z along the axis: a convex quadratic along a segment,
    two harmonics along an arc) minus the box's half-diagonal and the largest ball
    radius. Where the axis runs around the shell's axis (a coaxial torus) the box is flat
    and the bound exact, where the 3D ball bound is first order in the cell's size.
    Boxes: the 3D ball bound."""
    typ = int(w[0])
    t0, t1 = c[1], c[2]
    rmax = max(w[7] + t0 * (w[8] - w[7]), w[7] + t1 * (w[8] - w[7])) if typ == SEG else w[14]
    best = np.inf
    for k in range(sh.shape[0]):
        # the axis in the shell's frame: P + t D (SEG), P + U cos f + V sin f (ARC)
        p0 = p1 = p2 = u0 = u1 = u2 = v0 = v1 = v2 = 0.0
        for j in range(3):
            dj = w[1 + j] - sh[k, j]
            p0 += sh[k, 3 + 3 * j] * dj
            p1 += sh[k, 4 + 3 * j] * dj
            p2 += sh[k, 5 + 3 * j] * dj
            if typ == SEG:
                ej = w[4 + j] - w[1 + j]
                u0 += sh[k, 3 + 3 * j] * ej
                u1 += sh[k, 4 + 3 * j] * ej
                u2 += sh[k, 5 + 3 * j] * ej
            else:
                uj, vj = w[13] * w[4 + 3 * j], w[13] * w[5 + 3 * j]
                u0 += sh[k, 3 + 3 * j] * uj
                u1 += sh[k, 4 + 3 * j] * uj
                u2 += sh[k, 5 + 3 * j] * uj
                v0 += sh[k, 3 + 3 * j] * vj
                v1 += sh[k, 4 + 3 * j] * vj
                v2 += sh[k, 5 + 3 * j] * vj
        p = (p0, p1, p2)
        u = (u0, u1, u2)
        v = (v0, v1, v2)
        if typ == SEG:
            z0, z1 = p[2] + t0 * u[2], p[2] + t1 * u[2]
            zlo, zhi = min(z0, z1), max(z0, z1)
            dd = u[0] * u[0] + u[1] * u[1]
            q0 = (p[0] + t0 * u[0]) ** 2 + (p[1] + t0 * u[1]) ** 2
            q1 = (p[0] + t1 * u[0]) ** 2 + (p[1] + t1 * u[1]) ** 2
            qhi = max(q0, q1)
            ts = min(max(-(p[0] * u[0] + p[1] * u[1]) / dd, t0), t1) if dd > 0 else t0
            qlo = (p[0] + ts * u[0]) ** 2 + (p[1] + ts * u[1]) ** 2
        else:
            zlo, zhi = _wave_range(p[2], u[2], v[2], t0, t1)
            pp = p[0] * p[0] + p[1] * p[1]
            uu, vv = u[0] * u[0] + u[1] * u[1], v[0] * v[0] + v[1] * v[1]
            l1, h1 = _wave_range(pp + 0.5 * (uu + vv), 2.0 * (p[0] * u[0] + p[1] * u[1]),
                                 2.0 * (p[0] * v[0] + p[1] * v[1]), t0, t1)
            l2, h2 = _wave_range(0.0, 0.5 * (uu - vv), u[0] * v[0] + u[1] * v[1],
                                 2.0 * t0, 2.0 * t1)
            qlo, qhi = l1 + l2, h1 + h2
        rlo, rhi = np.sqrt(max(qlo, 0.0)), np.sqrt(max(qhi, 0.0))
        half = 0.5 * np.sqrt((rhi - rlo) ** 2 + (zhi - zlo) ** 2)
        val = shell_sd(0.5 * (rlo + rhi), 0.5 * (zlo + zhi), k, sh, ed, ch, gp, gi, BIG)
        best = min(best, val - half - rmax)
    for j in range(bx.shape[0]):
        dx, dy, dz = out[0] - bx[j, 0], out[1] - bx[j, 1], out[2] - bx[j, 2]
        if np.sqrt(dx * dx + dy * dy + dz * dz) - bx[j, 15] - out[4] >= best:
            continue
        best = min(best, box_sd(out[0], out[1], out[2], j, bx) - out[4])
    return best


@njit(cache=True, inline="always")
def _imul(alo: Any, ahi: Any, blo: Any, bhi: Any) -> Any:
    p1, p2, p3, p4 = alo * blo, alo * bhi, ahi * blo, ahi * bhi
    return min(p1, p2, p3, p4), max(p1, p2, p3, p4)


@njit(cache=True, inline="always")
def _isq(lo: Any, hi: Any) -> Any:
    if lo >= 0.0:
        return lo * lo, hi * hi
    if hi <= 0.0:
        return hi * hi, lo * lo
    return 0.0, max(lo * lo, hi * hi)


@njit(cache=True)
def _proj_box(k: Any, sh: Any, w: Any, alo: Any, ahi: Any, blo: Any, bhi: Any, f0: Any, f1: Any) -> Any:
    """Box ``(r_lo, r_hi, z_lo, z_hi)`` in shell ``k``'s (r, z) plane around the points
    ``o + A (cos f u + sin f v) + B n`` for ``A in [alo, ahi]``, ``B in [blo, bhi]``,
    ``f in [f0, f1]`` (o, u, v, n: the world row's origin and local axes): interval
    arithmetic on z and on r^2 written in harmonics of f, so that a set turning about
    the shell's own axis gives a box as thin as its section."""
    o0 = o1 = o2 = u0 = u1 = u2 = v0 = v1 = v2 = n0 = n1 = n2 = 0.0
    for j in range(3):
        dj = w[1 + j] - sh[k, j]
        r0, r1, r2 = sh[k, 3 + 3 * j], sh[k, 4 + 3 * j], sh[k, 5 + 3 * j]
        o0 += r0 * dj
        o1 += r1 * dj
        o2 += r2 * dj
        u0 += r0 * w[4 + 3 * j]
        u1 += r1 * w[4 + 3 * j]
        u2 += r2 * w[4 + 3 * j]
        v0 += r0 * w[5 + 3 * j]
        v1 += r1 * w[5 + 3 * j]
        v2 += r2 * w[5 + 3 * j]
        n0 += r0 * w[6 + 3 * j]
        n1 += r1 * w[6 + 3 * j]
        n2 += r2 * w[6 + 3 * j]
    o, u, v, n = (o0, o1, o2), (u0, u1, u2), (v0, v1, v2), (n0, n1, n2)
    c0, s0, c1, s1 = np.cos(f0), np.sin(f0), np.cos(f1), np.sin(f1)
    d0, e0, d1, e1 = c0 * c0 - s0 * s0, 2.0 * s0 * c0, c1 * c1 - s1 * s1, 2.0 * s1 * c1
    glo, ghi = _wave_cs(0.0, u[2], v[2], f0, f1, c0, s0, c1, s1)
    z1lo, z1hi = _imul(alo, ahi, glo, ghi)
    z2lo, z2hi = _imul(blo, bhi, n[2], n[2])
    zlo, zhi = o[2] + z1lo + z2lo, o[2] + z1hi + z2hi
    uu, vv, uv = u[0] ** 2 + u[1] ** 2, v[0] ** 2 + v[1] ** 2, u[0] * v[0] + u[1] * v[1]
    elo, ehi = _wave_cs(0.5 * (uu + vv), 0.5 * (uu - vv), uv, 2.0 * f0, 2.0 * f1,
                        d0, e0, d1, e1)
    oelo, oehi = _wave_cs(0.0, o[0] * u[0] + o[1] * u[1], o[0] * v[0] + o[1] * v[1], f0, f1,
                          c0, s0, c1, s1)
    enlo, enhi = _wave_cs(0.0, u[0] * n[0] + u[1] * n[1], v[0] * n[0] + v[1] * n[1], f0, f1,
                          c0, s0, c1, s1)
    nn, on, oo = n[0] ** 2 + n[1] ** 2, o[0] * n[0] + o[1] * n[1], o[0] ** 2 + o[1] ** 2
    a2lo, a2hi = _isq(alo, ahi)
    b2lo, b2hi = _isq(blo, bhi)
    t1lo, t1hi = _imul(a2lo, a2hi, elo, ehi)
    t3lo, t3hi = _imul(alo, ahi, oelo, oehi)
    t4lo, t4hi = _imul(blo, bhi, on, on)
    ablo, abhi = _imul(alo, ahi, blo, bhi)
    t5lo, t5hi = _imul(ablo, abhi, enlo, enhi)
    qlo = oo + t1lo + b2lo * nn + 2.0 * (t3lo + t4lo + t5lo)
    qhi = oo + t1hi + b2hi * nn + 2.0 * (t3hi + t4hi + t5hi)
    return np.sqrt(max(qlo, 0.0)), np.sqrt(max(qhi, 0.0)), zlo, zhi


@njit(cache=True)
def surface_bound(w: Any, w0: Any, w1: Any, f0: Any, f1: Any, cx: Any, cy: Any, cz: Any,
        rout: Any, sh: Any, ed: Any, ch: Any, gp: Any, gi: Any, bx: Any) -> Any:
    """A lower bound of sd over a surface cell (REV or TEND row ``w``, profile range
    ``w0..w1``, azimuth ``f0..f1``; centre ``c`` and outer radius ``rout`` in 3D): for
    each shell the 2D distance at the centre of the cell's projected box
    (:func:`_proj_box`) minus the box's half-diagonal; boxes: the 3D ball bound."""
    typ = int(w[0])
    best = np.inf
    for k in range(sh.shape[0]):
        if typ == REV:  # s and t ranges of the profile over [w0, w1]
            slo = tlo = np.inf
            shi = thi = -np.inf
            acc = 0.0
            for j in range(int(w[30]) - 1):
                s0, t0, s1, t1 = w[22 + 2 * j], w[23 + 2 * j], w[24 + 2 * j], w[25 + 2 * j]
                seg = np.sqrt((s1 - s0) ** 2 + (t1 - t0) ** 2)
                a, b = max(w0, acc), min(w1, acc + seg)
                if a <= b:
                    for q in (a, b):
                        g = (q - acc) / seg
                        sq, tq = s0 + g * (s1 - s0), t0 + g * (t1 - t0)
                        slo, shi = min(slo, sq), max(shi, sq)
                        tlo, thi = min(tlo, tq), max(thi, tq)
                acc += seg
            rlo, rhi, zlo, zhi = _proj_box(k, sh, w, slo, shi, tlo, thi, f0, f1)
        else:  # TEND: the cut disc (w <= a) and the tube, A = R + s cos psi, B = s sin psi
            big, a = w[13], w[14]
            clo, chi = _wave_range(0.0, 1.0, 0.0, f0, f1)
            snlo, snhi = _wave_range(0.0, 0.0, 1.0, f0, f1)
            rlo = zlo = np.inf
            rhi = zhi = -np.inf
            for part in range(2):
                if part == 0:
                    if w0 > a:
                        continue
                    sl, su = w0, min(w1, a)
                    p0 = p1 = w[15]
                else:
                    if w1 < a:
                        continue
                    sl, su = a, a
                    g0 = w[15] + w[16] * (max(w0, a) - a) / (big + a)
                    g1 = w[15] + w[16] * (w1 - a) / (big + a)
                    p0, p1 = min(g0, g1), max(g0, g1)
                alo, ahi = _imul(sl, su, clo, chi)
                blo, bhi = _imul(sl, su, snlo, snhi)
                r0, r1, q0, q1 = _proj_box(k, sh, w, big + alo, big + ahi, blo, bhi, p0, p1)
                rlo, rhi = min(rlo, r0), max(rhi, r1)
                zlo, zhi = min(zlo, q0), max(zhi, q1)
        half = 0.5 * np.sqrt((rhi - rlo) ** 2 + (zhi - zlo) ** 2)
        val = shell_sd(0.5 * (rlo + rhi), 0.5 * (zlo + zhi), k, sh, ed, ch, gp, gi, BIG)
        best = min(best, val - half)
    for j in range(bx.shape[0]):
        dx, dy, dz = cx - bx[j, 0], cy - bx[j, 1], cz - bx[j, 2]
        if np.sqrt(dx * dx + dy * dy + dz * dz) - bx[j, 15] - rout >= best:
            continue
        best = min(best, box_sd(cx, cy, cz, j, bx) - rout)
    return best


@njit(cache=True)
def surface_split(w: Any, c: Any, out: Any, d: Any, sh: Any, ed: Any, ch: Any, gp: Any,
        gi: Any, bx: Any) -> Any:
    """The range of a surface cell to split (1: w, 3: psi): the one whose collapse to
    its midpoint raises the cell's lower bound more, the bound being the better of the
    3D ball bound ``d - r_out`` and :func:`surface_bound` (a coaxial surface's projected
    bound does not depend on its azimuth; near a box only the 3D bound counts)."""
    hu = 0.5 * (c[2] - c[1])
    ang = np.sqrt(max(out[4] * out[4] - hu * hu, 0.0)) if int(w[0]) == REV else out[4] - hu
    wm, fm = 0.5 * (c[1] + c[2]), 0.5 * (c[3] + c[4])
    by_w = max(d - ang, surface_bound(w, wm, wm, c[3], c[4], out[0], out[1], out[2], ang,
                                       sh, ed, ch, gp, gi, bx))
    by_f = max(d - hu, surface_bound(w, c[1], c[2], fm, fm, out[0], out[1], out[2], hu,
                                      sh, ed, ch, gp, gi, bx))
    if by_w == by_f:
        return int(out[5])
    return 1 if by_w > by_f else 3

