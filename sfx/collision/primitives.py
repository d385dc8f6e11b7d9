"""Exact compiled collision tests of rigid capsule objects against primitive obstacles.

A rigid object made of capsules and spheres (a sphere is a capsule of zero length) is
tested against obstacles made of capsules, spheres and boxes, in one compiled call per
batch of poses, without pybullet:

* capsule–capsule: the squared distance between the two axes (Ericson, *Real-Time
  Collision Detection*, 5.1.9) against the squared sum of the radii;
* capsule–box: in the box's frame the squared distance between the capsule's axis and
  the box, ``sum_k max(|a_k + t d_k| - h_k, 0)^2``, is convex in t and a quadratic
  between the parameters where the axis crosses a face plane; each piece is minimised in
  closed form, so the distance is exact.

Every pair is screened by bounding spheres first. Contact (distance equal to the sum of
radii) counts as free, as in :class:`sfx.collision.capsules.CapsuleWorld`. The tests cross-check
these answers against pybullet and against numpy distances.

Measured on the hook (24 ring capsules against 18 wire capsules and a plate): see
``reports/bench``; the pybullet path resets the body and calls ``getClosestPoints`` per
obstacle body.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from sfx.collision.base import CollisionBase, CompiledKernel, UnsupportedBackend
from sfx.collision.kernels import seg_seg_dist2
from sfx.collision.world import CollisionWorld
from sfx.geometry import Box, Capsule, Pose, Sphere, min_feature_size
from sfx.objects.base import ObjectModel, RigidParts
from sfx.objects.kernels import chain_one
from sfx.objects.quaternion import quat_multiply, quat_rotate, rotation_matrix

__all__ = ["KernelCollision", "PrimitiveChainCollision", "PrimitiveRigidCollision",
           "chain_hits_one", "obstacle_rows", "obstacles_supported", "polyline_hits",
           "primitive_shapes_supported", "rigid_hits", "rigid_hits_one", "segment_box_d2"]

_CAPS = 8   # p0 (3), p1 (3), radius, bounding radius (about the mid point)
_BOXES = 17  # centre (3), rotation (9, row major, box axes as columns), half extents (3),
#              bounding radius, unused


def _compose(outer: Pose, inner: Pose) -> tuple[np.ndarray, np.ndarray]:
    """Position and xyzw quaternion of ``inner`` expressed through ``outer``."""
    pos = np.asarray(outer.pos) + quat_rotate(outer.quat, np.asarray(inner.pos, float))
    return pos, np.asarray(quat_multiply(outer.quat, inner.quat), float)


def _capsule_row(s: Capsule | Sphere, outer: Pose) -> np.ndarray:
    pos, quat = _compose(outer, s.pose)
    half = 0.5 * s.length if isinstance(s, Capsule) else 0.0
    axis = rotation_matrix(quat)[:, 2]
    row = np.empty(_CAPS)
    row[0:3], row[3:6] = pos - half * axis, pos + half * axis
    row[6], row[7] = s.radius, half + s.radius
    return row


def _box_row(s: Box, outer: Pose) -> np.ndarray:
    pos, quat = _compose(outer, s.pose)
    row = np.zeros(_BOXES)
    row[0:3], row[3:12], row[12:15] = pos, rotation_matrix(quat).ravel(), s.half_extents
    row[15] = float(np.linalg.norm(s.half_extents))
    return row


def obstacles_supported(world: CollisionWorld) -> bool:
    """Whether every obstacle of ``world`` is made of capsules, spheres and boxes."""
    return all(isinstance(s, Capsule | Sphere | Box)
               for o in world.obstacles.values() for s in o.shapes)


def primitive_shapes_supported(model: ObjectModel, world: CollisionWorld) -> bool:
    """Whether the object is one rigid part of capsules/spheres, or a chain of capsules
    along a polyline, and every obstacle is capsules/spheres/boxes."""
    geo = model.geometry()
    if not isinstance(geo, RigidParts):
        return False
    rigid = geo.pose_is_x and all(isinstance(s, Capsule | Sphere) for s in geo.shapes[0])
    chain = geo.kinematics is not None and geo.radius > 0
    return (rigid or chain) and obstacles_supported(world)


# ----------------------------------------------------------------------------- kernels


@njit(cache=True)
def segment_box_d2(a: Any, b: Any, he: Any) -> float:
    """Squared distance between segment a-b and the box |x_k| <= he_k (box frame).

    Exact: d^2(t) = sum_k max(|a_k + t d_k| - he_k, 0)^2 is convex, and a quadratic of t
    between the (at most six) parameters where the segment crosses a face plane; each
    piece is minimised in closed form.
    """
    ts = np.empty(8)
    n = 0
    ts[n] = 0.0
    n += 1
    for k in range(3):
        d = b[k] - a[k]
        if d != 0.0:
            for h in (-he[k], he[k]):
                t = (h - a[k]) / d
                if 0.0 < t < 1.0:
                    ts[n] = t
                    n += 1
    ts[n] = 1.0
    n += 1
    for i in range(1, n):  # insertion sort of <= 8 values
        v = ts[i]
        j = i - 1
        while j >= 0 and ts[j] > v:
            ts[j + 1] = ts[j]
            j -= 1
        ts[j + 1] = v
    best = np.inf
    for i in range(n - 1):
        t0, t1 = ts[i], ts[i + 1]
        tm = 0.5 * (t0 + t1)
        num = den = 0.0
        for k in range(3):  # the faces this piece lies outside of
            d = b[k] - a[k]
            p = a[k] + tm * d
            if p > he[k]:
                off = a[k] - he[k]
            elif p < -he[k]:
                off = a[k] + he[k]
            else:
                continue
            num += off * d
            den += d * d
        t = min(max(-num / den, t0), t1) if den > 0.0 else t0
        d2 = 0.0
        for k in range(3):
            v = abs(a[k] + t * (b[k] - a[k])) - he[k]
            if v > 0.0:
                d2 += v * v
        if d2 < best:
            best = d2
    return best


@njit(cache=True)
def _near(
    cx: Any,
    cy: Any,
    cz: Any,
    bound: Any,
    caps: Any,
    boxes: Any,
    near_c: Any,
    near_b: Any,
) -> None:
    """Obstacles whose bounding spheres meet the sphere (c, bound)."""
    for j in range(caps.shape[0]):
        mx = 0.5 * (caps[j, 0] + caps[j, 3]) - cx
        my = 0.5 * (caps[j, 1] + caps[j, 4]) - cy
        mz = 0.5 * (caps[j, 2] + caps[j, 5]) - cz
        rr = bound + caps[j, 7]
        near_c[j] = mx * mx + my * my + mz * mz <= rr * rr
    for j in range(boxes.shape[0]):
        mx, my, mz = boxes[j, 0] - cx, boxes[j, 1] - cy, boxes[j, 2] - cz
        rr = bound + boxes[j, 15]
        near_b[j] = mx * mx + my * my + mz * mz <= rr * rr


@njit(cache=True)
def _segments_hit(
    P: Any,
    Q: Any,
    rad: Any,
    caps: Any,
    boxes: Any,
    near_c: Any,
    near_b: Any,
) -> bool:
    """Does a capsule ``P[i]-Q[i]`` of radius ``rad[i]`` come closer than contact to a near
    obstacle? (One call per configuration: the loops stay in one compiled function.)"""
    la, lb = np.empty(3), np.empty(3)
    for i in range(P.shape[0]):
        a, b, ri = P[i], Q[i], rad[i]
        cx, cy, cz = 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])
        hx, hy, hz = b[0] - cx, b[1] - cy, b[2] - cz
        bi = np.sqrt(hx * hx + hy * hy + hz * hz) + ri
        for j in range(caps.shape[0]):
            if not near_c[j]:
                continue
            mx = 0.5 * (caps[j, 0] + caps[j, 3]) - cx
            my = 0.5 * (caps[j, 1] + caps[j, 4]) - cy
            mz = 0.5 * (caps[j, 2] + caps[j, 5]) - cz
            rr = bi + caps[j, 7]
            if mx * mx + my * my + mz * mz > rr * rr:
                continue
            r = ri + caps[j, 6]
            if seg_seg_dist2(a, b, caps[j, 0:3], caps[j, 3:6]) < r * r:
                return True
        for j in range(boxes.shape[0]):
            if not near_b[j]:
                continue
            mx, my, mz = boxes[j, 0] - cx, boxes[j, 1] - cy, boxes[j, 2] - cz
            rr = bi + boxes[j, 15]
            if mx * mx + my * my + mz * mz > rr * rr:
                continue
            for k in range(3):  # into the box frame: R^T (p - c)
                la[k] = (boxes[j, 3 + k] * (a[0] - boxes[j, 0])
                         + boxes[j, 6 + k] * (a[1] - boxes[j, 1])
                         + boxes[j, 9 + k] * (a[2] - boxes[j, 2]))
                lb[k] = (boxes[j, 3 + k] * (b[0] - boxes[j, 0])
                         + boxes[j, 6 + k] * (b[1] - boxes[j, 1])
                         + boxes[j, 9 + k] * (b[2] - boxes[j, 2]))
            far = False
            for k in range(3):  # the segment's box, grown by ri, misses the box
                h = boxes[j, 12 + k] + ri
                if min(la[k], lb[k]) >= h or max(la[k], lb[k]) <= -h:
                    far = True
                    break
            if not far and segment_box_d2(la, lb, boxes[j, 12:15]) < ri * ri:
                return True
    return False


@njit(cache=True)
def _pose_hits(pose: Any, obj: Any, caps: Any, boxes: Any, bound: Any, P: Any, Q: Any) -> bool:
    qx, qy, qz, qw = pose[3], pose[4], pose[5], pose[6]
    n = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx, qy, qz, qw = qx / n, qy / n, qz / n, qw / n
    r00, r01, r02 = 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)
    r10, r11, r12 = 2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)
    r20, r21, r22 = 2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)
    px, py, pz = pose[0], pose[1], pose[2]
    for i in range(obj.shape[0]):
        for e, out in ((0, P), (3, Q)):
            x, y, z = obj[i, e], obj[i, e + 1], obj[i, e + 2]
            out[i, 0] = r00 * x + r01 * y + r02 * z + px
            out[i, 1] = r10 * x + r11 * y + r12 * z + py
            out[i, 2] = r20 * x + r21 * y + r22 * z + pz
    near_c = np.empty(caps.shape[0], dtype=np.bool_)
    near_b = np.empty(boxes.shape[0], dtype=np.bool_)
    _near(px, py, pz, bound, caps, boxes, near_c, near_b)
    return _segments_hit(P, Q, obj[:, 6], caps, boxes, near_c, near_b)


@njit(cache=True)
def rigid_hits(poses: Any, obj: Any, caps: Any, boxes: Any, bound: Any) -> np.ndarray:
    """Collision flags of poses (N, 7) ``[x, y, z, qx, qy, qz, qw]``.

    ``obj``: the object's capsules in its body frame (rows ``p0, p1, r, half length + r``),
    ``caps``/``boxes``: the obstacles' rows (see the module), ``bound``: the object's
    bounding radius about its reference point.
    """
    out = np.zeros(poses.shape[0], dtype=np.bool_)
    P, Q = np.empty((obj.shape[0], 3)), np.empty((obj.shape[0], 3))
    for n in range(poses.shape[0]):
        out[n] = _pose_hits(poses[n], obj, caps, boxes, bound, P, Q)
    return out


@njit(cache=True)
def rigid_hits_one(x: Any, obj: Any, caps: Any, boxes: Any, bound: Any) -> bool:
    """:func:`rigid_hits` of one flat pose ``x`` (7,) (the :class:`CompiledKernel`)."""
    P, Q = np.empty((obj.shape[0], 3)), np.empty((obj.shape[0], 3))
    return _pose_hits(x, obj, caps, boxes, bound, P, Q)


@njit(cache=True)
def _polyline_one(v: Any, r: Any, caps: Any, boxes: Any, near_c: Any, near_b: Any) -> bool:
    m = v.shape[0]
    cx, cy, cz = v[:, 0].mean(), v[:, 1].mean(), v[:, 2].mean()
    bound = 0.0
    for k in range(m):
        dx, dy, dz = v[k, 0] - cx, v[k, 1] - cy, v[k, 2] - cz
        bound = max(bound, np.sqrt(dx * dx + dy * dy + dz * dz))
    _near(cx, cy, cz, bound + r.max(), caps, boxes, near_c, near_b)
    return _segments_hit(v[:-1], v[1:], r, caps, boxes, near_c, near_b)


@njit(cache=True)
def chain_hits_one(x: Any, lengths: Any, axis: Any, r: Any, caps: Any, boxes: Any) -> bool:
    """Collision flag of one flat chain configuration ``x``: its links' capsule axes
    from :func:`sfx.objects.kernels.chain_one`, radius ``r`` (m,) each."""
    verts = np.empty((lengths.shape[0] + 1, 3))
    chain_one(x, lengths, axis, verts, verts, verts, False)
    near_c = np.empty(caps.shape[0], dtype=np.bool_)
    near_b = np.empty(boxes.shape[0], dtype=np.bool_)
    return _polyline_one(verts, r, caps, boxes, near_c, near_b)


@njit(cache=True)
def polyline_hits(verts: Any, r: Any, caps: Any, boxes: Any) -> np.ndarray:
    """Collision flags of capsule chains: ``verts`` (N, m + 1, 3) are the axes' vertices
    (link j from vertex j to j + 1), ``r`` the links' radius (m,)."""
    out = np.zeros(verts.shape[0], dtype=np.bool_)
    near_c = np.empty(caps.shape[0], dtype=np.bool_)
    near_b = np.empty(boxes.shape[0], dtype=np.bool_)
    for n in range(verts.shape[0]):
        out[n] = _polyline_one(verts[n], r, caps, boxes, near_c, near_b)
    return out


# ----------------------------------------------------------------------------- adapters


def obstacle_rows(world: CollisionWorld) -> tuple[np.ndarray, np.ndarray]:
    """The kernels' capsule and box rows of every obstacle of ``world`` (its poses now)."""
    caps, boxes = [], []
    for o in world.obstacles.values():
        for s in o.shapes:
            if isinstance(s, Box):
                boxes.append(_box_row(s, o.pose))
            elif isinstance(s, Capsule | Sphere):
                caps.append(_capsule_row(s, o.pose))
            else:
                raise TypeError(f"obstacle {o.name!r}: no kernel for {type(s).__name__} "
                                "(capsules/spheres/boxes only)")
    return np.array(caps).reshape(-1, _CAPS), np.array(boxes).reshape(-1, _BOXES)


class KernelCollision(CollisionBase):
    """Base of the compiled backends on a world's obstacle rows (their poses at
    construction: a later :meth:`CollisionWorld.set_obstacle_pose` is not seen), counting
    their own queries; edges are sampled (``motion_free`` is ``None``)."""

    def __init__(self, world: CollisionWorld, object_feature: float) -> None:
        self.world = world
        self._min_feature = min(world.min_feature_size(), object_feature)
        self.n_queries = 0
        self.caps, self.boxes = obstacle_rows(world)


class PrimitiveRigidCollision(KernelCollision):
    """:class:`sfx.collision.Collision` of a rigid capsule object among primitive obstacles.

    Built from the obstacles of a :class:`CollisionWorld` (their shapes and poses at
    construction: a later :meth:`CollisionWorld.set_obstacle_pose` is not seen).
    """

    def __init__(self, world: CollisionWorld, model: ObjectModel) -> None:
        geo = model.geometry()
        if not (isinstance(geo, RigidParts) and geo.pose_is_x
                and primitive_shapes_supported(model, world)):
            raise UnsupportedBackend(
                "primitives: the object must be one rigid part of capsules/spheres and the "
                "obstacles capsules/spheres/boxes")
        shapes = [s for s in geo.shapes[0] if isinstance(s, Capsule | Sphere)]
        super().__init__(world, min_feature_size(shapes))
        ident = Pose()
        self.obj = np.array([_capsule_row(s, ident) for s in shapes])
        ends = np.concatenate([self.obj[:, 0:3], self.obj[:, 3:6]])
        self.bound = float(np.max(np.linalg.norm(ends, axis=1) + np.tile(self.obj[:, 6], 2)))

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        if x.ndim == 1:
            x = x.reshape(1, -1)
        if x.dtype != np.float64 or not x.flags.c_contiguous:
            x = np.ascontiguousarray(x, dtype=np.float64)
        self.n_queries += x.shape[0]
        return rigid_hits(x, self.obj, self.caps, self.boxes, self.bound)

    def compiled(self) -> CompiledKernel:
        return CompiledKernel(rigid_hits_one, (self.obj, self.caps, self.boxes, self.bound))


class PrimitiveChainCollision(KernelCollision):
    """:class:`sfx.collision.Collision` of a capsule chain among primitive obstacles.

    The model's geometry (:class:`sfx.objects.RigidParts`) gives the links' capsule axes
    (``axes``) and their radius; the obstacles' poses are read at construction.
    """

    def __init__(self, world: CollisionWorld, model: ObjectModel) -> None:
        geo = model.geometry()
        if not (isinstance(geo, RigidParts) and geo.axes is not None and geo.radius > 0
                and obstacles_supported(world)):
            raise UnsupportedBackend(
                "primitives: the object must be a chain of capsules and the obstacles "
                "capsules/spheres/boxes")
        super().__init__(world, 2.0 * geo.radius)
        self.model = model
        self._axes = geo.axes
        self._kinematics = geo.kinematics
        self.radius = np.full(len(geo.shapes), geo.radius)

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        verts = self._axes(np.atleast_2d(x))
        self.n_queries += verts.shape[0]
        return polyline_hits(verts, self.radius, self.caps, self.boxes)

    def compiled(self) -> CompiledKernel | None:
        if self._kinematics is None:
            return None
        lengths, axis = self._kinematics
        return CompiledKernel(chain_hits_one, (lengths, axis, self.radius, self.caps,
                                               self.boxes))
