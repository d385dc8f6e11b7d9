"""The thin layer between a problem and the compiled roadmap: its kernels and their arrays.

:func:`compile_problem` turns an :class:`~sfx.problem.EscapeProblem` into compiled
functions of one flat configuration and their arrays:

* ``hits(x, *hargs) -> bool``: is the state in collision (the world's exact test);
* ``energy(x, *eargs) -> float``: the model's energy (J; Eq. 1, 2, m g z);
* ``seg(a, b, *sargs) -> bool``: an exact segment test where the world has one (the
  ellipses), replacing sampled edge states.

They wrap the kernels the collision tests already run (:mod:`sfx.kernels`,
:mod:`sfx.primitives`, the scenarios' own), state by state, with the same arithmetic:
the tests compare every adapter with its collision test's ``in_collision`` on random
states. This is the only module that knows which kernel belongs to which collision test;
it will be replaced by the collision tests' and models' own ``compiled()`` hooks. A
collision test it does not know has no compiled kernel: ``hits`` is ``None`` and the
roadmap falls back to batched ``in_collision`` calls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from sfx.kernels import (
    closest_on_segments,
    segment_box_disjoint,
    segment_hits_frustum,
    segments_hit_capsules,
)
from sfx.models import Band, Chain, PointMass, RigidBody
from sfx.primitives import _near, _pose_hits, _segments_hit
from sfx.scenarios.ellipses import _point_hits, _segment_hits

# ----------------------------------------------------------------------------- energies


@njit(cache=True)
def energy_linear(x, up, coef) -> float:
    """E = coef * x[up]: m g times the height (point masses, rigid bodies), J."""
    return coef * x[up]


@njit(cache=True)
def energy_band(x, closed, ends, k, rest) -> float:
    """Eq. 2 for one band from its flat free points (``ends``: the open band's fixed
    end points, joined to the first and last free points)."""
    n = x.shape[0] // 3
    e = 0.0
    if closed:
        for i in range(n):
            j = (i + 1) % n
            dx, dy, dz = x[3 * j] - x[3 * i], x[3 * j + 1] - x[3 * i + 1], x[3 * j + 2] - x[3 * i + 2]
            s = math.sqrt(dx * dx + dy * dy + dz * dz) - rest[j]
            if s > 0.0:
                e += 0.5 * k[j] * s * s
        return e
    for i in range(n + 1):
        if i == 0:
            ax, ay, az = ends[0, 0], ends[0, 1], ends[0, 2]
        else:
            ax, ay, az = x[3 * i - 3], x[3 * i - 2], x[3 * i - 1]
        if i == n:
            bx, by, bz = ends[1, 0], ends[1, 1], ends[1, 2]
        else:
            bx, by, bz = x[3 * i], x[3 * i + 1], x[3 * i + 2]
        dx, dy, dz = bx - ax, by - ay, bz - az
        s = math.sqrt(dx * dx + dy * dy + dz * dz) - rest[i]
        if s > 0.0:
            e += 0.5 * k[i] * s * s
    return e


@njit(cache=True)
def chain_vertices(x, lengths, axis, verts) -> None:
    """The links' axis vertices of one chain state into ``verts`` (n + 1, 3): the
    kinematics of :meth:`sfx.models.Chain.link_frames` (and the fish's ``_fk``)."""
    m = lengths.shape[0]
    qx, qy, qz, qw = x[3], x[4], x[5], x[6]
    px, py, pz = x[0], x[1], x[2]
    for j in range(m):
        if j > 0:
            h = 0.5 * x[6 + j]
            s, c = math.sin(h), math.cos(h)
            bx, by, bz, bw = s * axis[0], s * axis[1], s * axis[2], c
            qx, qy, qz, qw = (qw * bx + qx * bw + qy * bz - qz * by,
                              qw * by - qx * bz + qy * bw + qz * bx,
                              qw * bz + qx * by - qy * bx + qz * bw,
                              qw * bw - qx * bx - qy * by - qz * bz)
        ex = 1.0 - 2.0 * (qy * qy + qz * qz)
        ey = 2.0 * (qx * qy + qz * qw)
        ez = 2.0 * (qx * qz - qy * qw)
        step = 0.5 * lengths[0] if j == 0 else lengths[j]
        if j == 0:
            verts[0, 0], verts[0, 1], verts[0, 2] = px - step * ex, py - step * ey, pz - step * ez
        px, py, pz = px + step * ex, py + step * ey, pz + step * ez
        verts[j + 1, 0], verts[j + 1, 1], verts[j + 1, 2] = px, py, pz


@njit(cache=True)
def energy_chain(x, lengths, axis, masses, stiffness, g, verts) -> float:
    """Eq. 1: sum m_i g z_i (link centres: the axes' midpoints) + sum 1/2 k_j a_j^2."""
    chain_vertices(x, lengths, axis, verts)
    e = 0.0
    for j in range(lengths.shape[0]):
        e += g * masses[j] * 0.5 * (verts[j, 2] + verts[j + 1, 2])
    for j in range(stiffness.shape[0]):
        a = x[7 + j]
        e += 0.5 * stiffness[j] * a * a
    return e


# ----------------------------------------------------------------------------- collisions


@njit(cache=True)
def no_segment(a, b) -> bool:
    """Placeholder of the exact segment test where a world has none (never called)."""
    return False


@njit(cache=True)
def no_hits(x) -> bool:
    """Placeholder where the collision test has no compiled kernel (never called)."""
    return True


@njit(cache=True)
def hits_ellipses(x, c, inv_r) -> bool:
    return _point_hits(x[0], x[1], c, inv_r)


@njit(cache=True)
def segment_ellipses(a, b, c, inv_r) -> bool:
    return _segment_hits(a[0], a[1], b[0], b[1], c, inv_r)


@njit(cache=True)
def hits_rigid(x, obj, caps, boxes, bound, P, Q) -> bool:
    """A rigid capsule object among capsules, spheres and boxes (:mod:`sfx.primitives`)."""
    return _pose_hits(x, obj, caps, boxes, bound, P, Q)


@njit(cache=True)
def hits_chain(x, lengths, axis, r, caps, boxes, verts, near_c, near_b) -> bool:
    """A capsule chain among primitives: :func:`sfx.primitives.polyline_hits` of one
    state, its vertices from :func:`chain_vertices`."""
    chain_vertices(x, lengths, axis, verts)
    m = verts.shape[0]
    cx = cy = cz = 0.0
    for k in range(m):
        cx += verts[k, 0]
        cy += verts[k, 1]
        cz += verts[k, 2]
    cx, cy, cz = cx / m, cy / m, cz / m
    bound = 0.0
    for k in range(m):
        dx, dy, dz = verts[k, 0] - cx, verts[k, 1] - cy, verts[k, 2] - cz
        bound = max(bound, math.sqrt(dx * dx + dy * dy + dz * dz))
    _near(cx, cy, cz, bound + r.max(), caps, boxes, near_c, near_b)
    return _segments_hit(verts[:-1], verts[1:], r, caps, boxes, near_c, near_b)


@njit(cache=True)
def _band_points(x, closed, ends, pts) -> int:
    n = x.shape[0] // 3
    off = 0 if closed else 1
    if not closed:
        pts[0] = ends[0]
        pts[n + 1] = ends[1]
    for i in range(n):
        for k in range(3):
            pts[off + i, k] = x[3 * i + k]
    return n if closed else n + 2


@njit(cache=True)
def hits_frustum(x, closed, ends, r0, slope, h, pts) -> bool:
    """A band's segments against the solid frustum (:func:`sfx.kernels.segment_hits_frustum`)."""
    m = _band_points(x, closed, ends, pts)
    k = m if closed else m - 1
    for i in range(k):
        if segment_hits_frustum(pts[i], pts[(i + 1) % m], r0, slope, h):
            return True
    return False


@njit(cache=True)
def hits_strap(x, ends, p0, p1, r, lo, hi, pts) -> bool:
    """The mask strap's seven segments against capsules: the arithmetic of
    :func:`sfx.scenarios.mask._straps_hit` for one state."""
    n_pts = x.shape[0] // 3
    pts[0] = ends[0]
    pts[n_pts + 1] = ends[1]
    for i in range(3 * n_pts):
        pts[1 + i // 3, i % 3] = x[i]
    for i in range(n_pts + 1):
        a, b = pts[i], pts[i + 1]
        for j in range(p0.shape[0]):
            if segment_box_disjoint(a, b, lo[j], hi[j]):
                continue
            _, _, ex, ey, ez = closest_on_segments(a, b, p0[j], p1[j])
            if ex * ex + ey * ey + ez * ez < r[j] * r[j]:
                return True
    return False


@njit(cache=True)
def hits_capsules(x, point, closed, ends, p0, p1, r, pts) -> bool:
    """A 3D point or a band against capsules (:class:`sfx.analytic.CapsuleWorld`)."""
    if point:
        for k in range(3):
            pts[0, k] = x[k]
        return segments_hit_capsules(pts[:1], False, p0, p1, r)
    m = _band_points(x, closed, ends, pts)
    return segments_hit_capsules(pts[:m], closed, p0, p1, r)


# ----------------------------------------------------------------------------- the problem


@dataclass(frozen=True)
class CompiledProblem:
    """A problem's compiled kernels and their arrays (module docstring).

    ``hits`` is ``None`` where the collision test has no compiled kernel (``backend``
    then names the collision test's class); ``endpoint_exact`` is the model's
    ``edge_max_at_endpoints``.
    """

    hits: object | None
    hargs: tuple
    energy: object
    eargs: tuple
    seg: object
    sargs: tuple
    exact: bool
    endpoint_exact: bool
    backend: str


def energy_of(model) -> tuple[object, tuple]:
    """The compiled energy of ``model`` and its arrays."""
    if isinstance(model, PointMass):
        return energy_linear, (np.int64(model.dim - 1), float(model.mass * model.g))
    if isinstance(model, RigidBody):
        return energy_linear, (np.int64(2), float(model.mass * model.g))
    if isinstance(model, Chain):
        return energy_chain, (np.asarray(model.lengths, float),
                              np.asarray(model.joint_axis, float),
                              np.asarray(model.masses, float), np.asarray(model.stiffness, float),
                              float(model.g), np.empty((model.n_links + 1, 3)))
    if isinstance(model, Band):
        return energy_band, (bool(model.closed), _ends(model), np.asarray(model.k, float),
                             np.asarray(model.rest, float))
    raise TypeError(f"no compiled energy for model kind {model.kind!r}")


def _ends(model: Band) -> np.ndarray:
    if model.closed:
        return np.zeros((2, 3))
    return np.array([model.fixed_start, model.fixed_end], float)


def _scratch_points(model: Band) -> np.ndarray:
    return np.empty((model.n_points + 2, 3))


def hits_of(problem) -> tuple[object | None, tuple, object, tuple, bool, str]:
    """(hits, hargs, seg, sargs, exact, backend) of the problem's collision test."""
    from sfx.analytic import CapsuleWorld
    from sfx.primitives import PrimitiveChainCollision, PrimitiveRigidCollision
    from sfx.scenarios.band import FrustumWorld
    from sfx.scenarios.ellipses import EllipseWorld
    from sfx.scenarios.mask import StrapWorld

    col, model = problem.collision, problem.model
    name = type(col).__name__
    if isinstance(col, EllipseWorld):
        args = (np.ascontiguousarray(col._c), np.ascontiguousarray(col._inv_r))
        return hits_ellipses, args, segment_ellipses, args, True, name
    if isinstance(col, PrimitiveRigidCollision):
        k = col.obj.shape[0]
        return (hits_rigid, (col.obj, col.caps, col.boxes, float(col.bound), np.empty((k, 3)),
                             np.empty((k, 3))), no_segment, (), False, name)
    if isinstance(col, PrimitiveChainCollision) and isinstance(model, Chain):
        return (hits_chain, (np.asarray(model.lengths, float),
                             np.asarray(model.joint_axis, float), col.radius, col.caps,
                             col.boxes, np.empty((model.n_links + 1, 3)),
                             np.empty(col.caps.shape[0], np.bool_),
                             np.empty(col.boxes.shape[0], np.bool_)),
                no_segment, (), False, name)
    if isinstance(col, FrustumWorld) and isinstance(model, Band):
        return (hits_frustum, (bool(model.closed), _ends(model), col.r0, col.slope, col.h,
                               _scratch_points(model)), no_segment, (), False, name)
    if isinstance(col, StrapWorld) and isinstance(model, Band):
        return (hits_strap, (col._ends, col.p0, col.p1, col.r, col._lo, col._hi,
                             _scratch_points(model)), no_segment, (), False, name)
    if isinstance(col, CapsuleWorld) and isinstance(model, Band | PointMass):
        point = isinstance(model, PointMass)
        pts = np.empty((1, 3)) if point else _scratch_points(model)
        return (hits_capsules, (point, False if point else bool(model.closed),
                                np.zeros((2, 3)) if point else _ends(model), col.p0, col.p1,
                                col.r, pts), no_segment, (), False, name)
    return None, (), no_segment, (), False, name


def compile_problem(problem) -> CompiledProblem:
    """The compiled kernels of ``problem`` (module docstring)."""
    energy, eargs = energy_of(problem.model)
    hits, hargs, seg, sargs, exact, backend = hits_of(problem)
    return CompiledProblem(hits, hargs, energy, eargs, seg, sargs, exact,
                           bool(problem.model.edge_max_at_endpoints), backend)
