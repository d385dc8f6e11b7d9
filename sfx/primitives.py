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
radii) counts as free, as in :class:`sfx.analytic.CapsuleWorld`. The tests cross-check
these answers against pybullet and against numpy distances.

Measured on the hook (24 ring capsules against 18 wire capsules and a plate): see
``reports/bench``; the pybullet path resets the body and calls ``getClosestPoints`` per
obstacle body.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sfx.collision import _Base
from sfx.geometry import Box, Capsule, Pose, Sphere, min_feature_size, quat_rotate
from sfx.kernels import _seg_seg_dist2
from sfx.models import RigidBody
from sfx.world import CollisionWorld

__all__ = ["PrimitiveRigidCollision", "obstacle_rows", "polyline_hits",
           "primitive_shapes_supported", "rigid_hits"]

_CAPS = 8   # p0 (3), p1 (3), radius, bounding radius (about the mid point)
_BOXES = 17  # centre (3), rotation (9, row major, box axes as columns), half extents (3),
#              bounding radius, unused


def _compose(outer: Pose, inner: Pose) -> tuple[np.ndarray, np.ndarray]:
    """Position and xyzw quaternion of ``inner`` expressed through ``outer``."""
    from sfx.geometry import quat_multiply

    pos = np.asarray(outer.pos) + quat_rotate(outer.quat, np.asarray(inner.pos, float))
    return pos, np.asarray(quat_multiply(outer.quat, inner.quat), float)


def _rotation(q: np.ndarray) -> np.ndarray:
    x, y, z, w = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def _capsule_row(s: Capsule | Sphere, outer: Pose) -> np.ndarray:
    pos, quat = _compose(outer, s.pose)
    half = 0.5 * s.length if isinstance(s, Capsule) else 0.0
    axis = _rotation(quat)[:, 2]
    row = np.empty(_CAPS)
    row[0:3], row[3:6] = pos - half * axis, pos + half * axis
    row[6], row[7] = s.radius, half + s.radius
    return row


def _box_row(s: Box, outer: Pose) -> np.ndarray:
    pos, quat = _compose(outer, s.pose)
    row = np.zeros(_BOXES)
    row[0:3], row[3:12], row[12:15] = pos, _rotation(quat).ravel(), s.half_extents
    row[15] = float(np.linalg.norm(s.half_extents))
    return row


def primitive_shapes_supported(model: RigidBody, world: CollisionWorld) -> bool:
    """Whether the object is all capsules/spheres and every obstacle capsules/spheres/boxes."""
    if not all(isinstance(s, Capsule | Sphere) for s in model.shapes):
        return False
    return all(isinstance(s, Capsule | Sphere | Box)
               for o in world.obstacles.values() for s in o.shapes)


# ----------------------------------------------------------------------------- kernels


@njit(cache=True)
def _segment_box_d2(a, b, he) -> float:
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
def _near(cx, cy, cz, bound, caps, boxes, near_c, near_b) -> None:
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
def _segments_hit(P, Q, rad, caps, boxes, near_c, near_b) -> bool:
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
            if _seg_seg_dist2(a, b, caps[j, 0:3], caps[j, 3:6]) < r * r:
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
            if not far and _segment_box_d2(la, lb, boxes[j, 12:15]) < ri * ri:
                return True
    return False


@njit(cache=True)
def _pose_hits(pose, obj, caps, boxes, bound, P, Q) -> bool:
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
def rigid_hits(poses, obj, caps, boxes, bound) -> np.ndarray:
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
def polyline_hits(verts, r, caps, boxes) -> np.ndarray:
    """Collision flags of capsule chains: ``verts`` (N, m + 1, 3) are the axes' vertices
    (link j from vertex j to j + 1), ``r`` the links' radius (m,)."""
    out = np.zeros(verts.shape[0], dtype=np.bool_)
    near_c = np.empty(caps.shape[0], dtype=np.bool_)
    near_b = np.empty(boxes.shape[0], dtype=np.bool_)
    m = verts.shape[1]
    for n in range(verts.shape[0]):
        cx, cy, cz = verts[n, :, 0].mean(), verts[n, :, 1].mean(), verts[n, :, 2].mean()
        bound = 0.0
        for k in range(m):
            dx, dy, dz = verts[n, k, 0] - cx, verts[n, k, 1] - cy, verts[n, k, 2] - cz
            bound = max(bound, np.sqrt(dx * dx + dy * dy + dz * dz))
        _near(cx, cy, cz, bound + r.max(), caps, boxes, near_c, near_b)
        out[n] = _segments_hit(verts[n, :-1], verts[n, 1:], r, caps, boxes, near_c, near_b)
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


class _KernelCollision(_Base):
    """:class:`sfx.collision`'s adapter base (world, min feature, sampled edges) on the
    obstacle rows of a world (its poses at construction: a later
    :meth:`CollisionWorld.set_obstacle_pose` is not seen), counting its own queries."""

    n_queries = 0  # a plain count here: no pybullet checker behind it

    def __init__(self, world: CollisionWorld, object_feature: float) -> None:
        super().__init__(world, object_feature)
        self.caps, self.boxes = obstacle_rows(world)


class PrimitiveRigidCollision(_KernelCollision):
    """:class:`sfx.problem.Collision` of a rigid capsule object among primitive obstacles.

    Built from the obstacles of a :class:`CollisionWorld` (their shapes and poses at
    construction: a later :meth:`CollisionWorld.set_obstacle_pose` is not seen).
    """

    def __init__(self, world: CollisionWorld, model: RigidBody) -> None:
        if not primitive_shapes_supported(model, world):
            raise TypeError("PrimitiveRigidCollision: the object must be capsules/spheres and "
                            "the obstacles capsules/spheres/boxes")
        super().__init__(world, min_feature_size(list(model.shapes)))
        ident = Pose()
        self.obj = np.array([_capsule_row(s, ident) for s in model.shapes])
        ends = np.concatenate([self.obj[:, 0:3], self.obj[:, 3:6]])
        self.bound = float(np.max(np.linalg.norm(ends, axis=1) + np.tile(self.obj[:, 6], 2)))

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        if x.ndim == 1:
            x = x.reshape(1, -1)
        if x.dtype != np.float64 or not x.flags.c_contiguous:
            x = np.ascontiguousarray(x, dtype=np.float64)
        self.n_queries += x.shape[0]
        return rigid_hits(x, self.obj, self.caps, self.boxes, self.bound)


class PrimitiveChainCollision(_KernelCollision):
    """:class:`sfx.problem.Collision` of a capsule chain among primitive obstacles.

    ``model.kinematics(x)`` must return ``(positions, quaternions, vertices)`` with the
    links' axes from vertex j to j + 1 (:class:`sfx.scenarios.fish.FishChain`); every
    link has ``model.radius``. The obstacles' poses are read at construction.
    """

    def __init__(self, world: CollisionWorld, model) -> None:
        super().__init__(world, 2.0 * float(model.radius))
        self.model = model
        self.radius = np.full(len(model.lengths), float(model.radius))

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        verts = self.model.kinematics(np.atleast_2d(x))[2]
        self.n_queries += verts.shape[0]
        return polyline_hits(verts, self.radius, self.caps, self.boxes)
