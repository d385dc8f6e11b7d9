"""Exact compiled collision tests of rigid capsule objects against primitive obstacles.

A rigid object made of capsules and spheres (a sphere is a capsule of zero length) is
tested against obstacles made of capsules, spheres and boxes, in one compiled call per
batch of poses, without pybullet:

* capsule–capsule: the squared distance between the two axes (Ericson, *Real-Time
  Collision Detection*, 5.1.9) against the squared sum of the radii;
* capsule–box: in the box's frame the distance between the capsule's axis and the box is
  zero if the segment crosses the box (slab clipping), and otherwise the least of the end
  points' distances to the box and the axis' distances to the box's 12 edges. That is
  exact: at a closest pair off the box, the box point lies on a face, an edge or a
  corner; on a face interior the distance to the face's plane is monotone along a segment
  that does not cross it, so an end point attains it, or the segment is parallel to the
  face and reaches an edge at the same distance.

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

from sfx.geometry import Box, Capsule, Pose, Shape, Sphere, min_feature_size, quat_rotate
from sfx.kernels import _seg_seg_dist2
from sfx.models import RigidBody
from sfx.world import CollisionWorld

__all__ = ["PrimitiveRigidCollision", "primitive_shapes_supported", "rigid_hits"]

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
def _point_box_d2(p, he) -> float:
    d2 = 0.0
    for k in range(3):
        v = abs(p[k]) - he[k]
        if v > 0.0:
            d2 += v * v
    return d2


@njit(cache=True)
def _segment_crosses_box(a, b, he) -> bool:
    """Slab clipping of segment a-b against the box |x_k| <= he_k."""
    t0, t1 = 0.0, 1.0
    for k in range(3):
        d = b[k] - a[k]
        if abs(d) < 1e-300:
            if a[k] < -he[k] or a[k] > he[k]:
                return False
        else:
            u = (-he[k] - a[k]) / d
            v = (he[k] - a[k]) / d
            if u > v:
                u, v = v, u
            t0 = max(t0, u)
            t1 = min(t1, v)
            if t0 > t1:
                return False
    return True


@njit(cache=True)
def _segment_box_d2(a, b, he) -> float:
    """Squared distance between segment a-b and the box |x_k| <= he_k (box frame)."""
    if _segment_crosses_box(a, b, he):
        return 0.0
    best = min(_point_box_d2(a, he), _point_box_d2(b, he))
    p = np.empty(3)
    q = np.empty(3)
    for k in range(3):  # the 4 edges along axis k
        i, j = (k + 1) % 3, (k + 2) % 3
        for si in (-1.0, 1.0):
            for sj in (-1.0, 1.0):
                p[k], q[k] = -he[k], he[k]
                p[i] = q[i] = si * he[i]
                p[j] = q[j] = sj * he[j]
                d2 = _seg_seg_dist2(a, b, p, q)
                if d2 < best:
                    best = d2
    return best


@njit(cache=True)
def _pose_hits(pose, obj, caps, boxes, bound) -> bool:
    qx, qy, qz, qw = pose[3], pose[4], pose[5], pose[6]
    n = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx, qy, qz, qw = qx / n, qy / n, qz / n, qw / n
    r00, r01, r02 = 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)
    r10, r11, r12 = 2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)
    r20, r21, r22 = 2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)
    a = np.empty(3)
    b = np.empty(3)
    la = np.empty(3)
    lb = np.empty(3)
    # obstacles near the object's bounding sphere (centre = its reference point)
    px, py, pz = pose[0], pose[1], pose[2]
    near_c = np.empty(caps.shape[0], dtype=np.bool_)
    for j in range(caps.shape[0]):
        mx = 0.5 * (caps[j, 0] + caps[j, 3]) - px
        my = 0.5 * (caps[j, 1] + caps[j, 4]) - py
        mz = 0.5 * (caps[j, 2] + caps[j, 5]) - pz
        rr = bound + caps[j, 7]
        near_c[j] = mx * mx + my * my + mz * mz <= rr * rr
    near_b = np.empty(boxes.shape[0], dtype=np.bool_)
    for j in range(boxes.shape[0]):
        mx, my, mz = boxes[j, 0] - px, boxes[j, 1] - py, boxes[j, 2] - pz
        rr = bound + boxes[j, 15]
        near_b[j] = mx * mx + my * my + mz * mz <= rr * rr
    for i in range(obj.shape[0]):
        x, y, z = obj[i, 0], obj[i, 1], obj[i, 2]
        a[0] = r00 * x + r01 * y + r02 * z + px
        a[1] = r10 * x + r11 * y + r12 * z + py
        a[2] = r20 * x + r21 * y + r22 * z + pz
        x, y, z = obj[i, 3], obj[i, 4], obj[i, 5]
        b[0] = r00 * x + r01 * y + r02 * z + px
        b[1] = r10 * x + r11 * y + r12 * z + py
        b[2] = r20 * x + r21 * y + r22 * z + pz
        ri, bi = obj[i, 6], obj[i, 7]
        cx, cy, cz = 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])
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
                la[k] = (boxes[j, 3 + k] * (a[0] - boxes[j, 0]) + boxes[j, 6 + k] * (a[1] - boxes[j, 1])
                         + boxes[j, 9 + k] * (a[2] - boxes[j, 2]))
                lb[k] = (boxes[j, 3 + k] * (b[0] - boxes[j, 0]) + boxes[j, 6 + k] * (b[1] - boxes[j, 1])
                         + boxes[j, 9 + k] * (b[2] - boxes[j, 2]))
            if _segment_box_d2(la, lb, boxes[j, 12:15]) < ri * ri:
                return True
    return False


@njit(cache=True)
def rigid_hits(poses, obj, caps, boxes, bound) -> np.ndarray:
    """Collision flags of poses (N, 7) ``[x, y, z, qx, qy, qz, qw]``.

    ``obj``: the object's capsules in its body frame (rows ``p0, p1, r, half length + r``),
    ``caps``/``boxes``: the obstacles' rows (see the module), ``bound``: the object's
    bounding radius about its reference point.
    """
    out = np.zeros(poses.shape[0], dtype=np.bool_)
    for n in range(poses.shape[0]):
        out[n] = _pose_hits(poses[n], obj, caps, boxes, bound)
    return out


# ----------------------------------------------------------------------------- adapter


class PrimitiveRigidCollision:
    """:class:`sfx.problem.Collision` of a rigid capsule object among primitive obstacles.

    Built from the obstacles of a :class:`CollisionWorld` (their shapes and poses at
    construction: a later :meth:`CollisionWorld.set_obstacle_pose` is not seen).
    """

    def __init__(self, world: CollisionWorld, model: RigidBody) -> None:
        if not primitive_shapes_supported(model, world):
            raise TypeError("PrimitiveRigidCollision: the object must be capsules/spheres and "
                            "the obstacles capsules/spheres/boxes")
        self.world = world
        ident = Pose()
        self.obj = np.array([_capsule_row(s, ident) for s in model.shapes])
        caps, boxes = [], []
        for o in world.obstacles.values():
            for s in o.shapes:
                (boxes if isinstance(s, Box) else caps).append(
                    _box_row(s, o.pose) if isinstance(s, Box) else _capsule_row(s, o.pose))
        self.caps = np.array(caps).reshape(-1, _CAPS)
        self.boxes = np.array(boxes).reshape(-1, _BOXES)
        ends = np.concatenate([self.obj[:, 0:3], self.obj[:, 3:6]])
        self.bound = float(np.max(np.linalg.norm(ends, axis=1) + np.tile(self.obj[:, 6], 2)))
        self._min_feature = min(world.min_feature_size(), min_feature_size(list(model.shapes)))
        self.n_queries = 0

    @property
    def min_feature(self) -> float:
        return self._min_feature

    def motion_free(self, a: np.ndarray, b: np.ndarray) -> None:
        return None

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        if x.ndim == 1:
            x = x.reshape(1, -1)
        if x.dtype != np.float64 or not x.flags.c_contiguous:
            x = np.ascontiguousarray(x, dtype=np.float64)
        self.n_queries += x.shape[0]
        return rigid_hits(x, self.obj, self.caps, self.boxes, self.bound)


def shapes_of(world: CollisionWorld) -> list[Shape]:
    """Every obstacle shape of ``world`` (for tests and pictures)."""
    return [s for o in world.obstacles.values() for s in o.shapes]
