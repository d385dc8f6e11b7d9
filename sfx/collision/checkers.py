"""Query objects of a :class:`sfx.collision.world.CollisionWorld`: rigid bodies, chains,
bands.

Built by the world (``world.rigid_checker(...)`` etc.), they own their object bodies in
the world's pybullet client and answer collision queries for many configurations. They
reach the world through its public members only (:class:`BodyHost`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from sfx.collision.bodies import pb
from sfx.geometry import (
    Capsule,
    Mesh,
    Pose,
    Shape,
    Sphere,
    bounding_radius,
    min_feature_size,
    quat_from_z_to,
)

__all__ = ["OBJECT_GROUP", "RAY_GROUP", "SWEEP_GROUP", "BandChecker", "BodyHost",
           "ChainChecker", "Checker", "RigidChecker", "as_pose7", "normalised_poses"]

RAY_GROUP = 1
"""Collision filter group of obstacles that rays test exactly."""
SWEEP_GROUP = 4
"""Group of obstacles that contain a cylinder (band segments use closest points)."""
OBJECT_GROUP = 2
"""Group of the bodies of query objects (rays never hit them)."""
MAX_RAYS = 16384
"""pybullet's ``MAX_RAY_INTERSECTION_BATCH_SIZE``."""


class BodyHost(Protocol):
    """What a checker needs from its world."""

    @property
    def client_id(self) -> int: ...

    @property
    def obstacle_bodies(self) -> list[int]: ...

    @property
    def sweep_bodies(self) -> list[int]: ...

    @property
    def ray_bodies(self) -> list[int]: ...

    @property
    def n_checkers(self) -> int: ...

    def make_body(self, shapes: Sequence[Shape], pose: Pose, group: int,
                  color: Sequence[float] | None) -> int: ...


def as_pose7(pose: Pose | Sequence[float] | np.ndarray) -> list[float]:
    """A pose as the 7 floats ``[x, y, z, qx, qy, qz, qw]``, quaternion normalised."""
    if isinstance(pose, Pose):
        return list(pose.pos + pose.quat)
    a = np.array(pose, dtype=float).reshape(-1)  # a copy: never normalise the caller's array
    if a.size != 7 or not np.all(np.isfinite(a)):
        raise ValueError(f"pose = {pose!r}: must be 7 finite numbers [x, y, z, qx, qy, qz, qw]")
    n = float(np.linalg.norm(a[3:]))
    if n < 1e-9:
        raise ValueError(f"pose = {pose!r}: quaternion (entries 3..6) must be non-zero")
    a[3:] /= n
    return list(a.tolist())


def normalised_poses(poses: np.ndarray, shape: tuple[int, ...], what: str) -> np.ndarray:
    """``poses`` checked against ``shape`` (leading 0: any) with unit quaternions."""
    a = np.asarray(poses, dtype=float)
    if a.shape[1:] != shape[1:] or a.ndim != len(shape):
        raise ValueError(f"{what} with shape {a.shape}: must have shape {shape}")
    q = a[..., 3:]
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if not np.all(np.isfinite(a)) or np.any(n < 1e-9):
        raise ValueError(f"{what}: must be finite with non-zero quaternions (entries 3..6)")
    out = a.copy()
    out[..., 3:] = q / n
    return out


class Checker:
    """Base of the query objects: counts configurations in ``n_queries``."""

    def __init__(self, world: BodyHost) -> None:
        self._world = world
        self._cid = world.client_id
        self._obstacles = world.obstacle_bodies  # the world's list, updated in place
        self.n_queries = 0

    def invalidate(self) -> None:
        """Forget the client (the world closed it): later queries raise."""
        self._cid = -1

    def _object_body(self, shapes: Sequence[Shape], color: Sequence[float] | None) -> int:
        shapes = list(shapes)
        if not shapes:
            raise ValueError("checker: shapes is empty: need at least one shape")
        for s in shapes:
            if isinstance(s, Mesh) and s.concave:
                raise ValueError(
                    "checker: concave Mesh in a moving object: only obstacles may be concave;"
                    " use convex parts (concave=False) for objects"
                )
        # parked far away: a never-queried object does not sit in anyone's way
        far = Pose((1e6, 1e6, 1e6 + 10.0 * self._world.n_checkers))
        return self._world.make_body(shapes, far, OBJECT_GROUP, color)


class RigidChecker(Checker):
    """Collision queries for one rigid object (see world.rigid_checker`).

    The pose of a configuration is the pose of the shapes' parent frame, whose origin is
    the object's reference point.
    """

    def __init__(
        self,
        world: BodyHost,
        shapes: Sequence[Shape],
        color: Sequence[float] | None = None,
    ) -> None:
        super().__init__(world)
        self.shapes = tuple(shapes)
        self.body = self._object_body(self.shapes, color)
        self.bounding_radius = bounding_radius(self.shapes)
        self.min_feature_size = min_feature_size(self.shapes)

    def in_collision_one(self, pose7: Sequence[float] | np.ndarray) -> bool:
        """Whether the object at ``pose7`` ``[x, y, z, qx, qy, qz, qw]`` touches an obstacle.

        The hot path: the quaternion must be unit length (not checked).
        """
        self.n_queries += 1
        q = pose7.tolist() if isinstance(pose7, np.ndarray) else pose7
        cid = self._cid
        body = self.body
        pb.resetBasePositionAndOrientation(body, q[:3], q[3:], physicsClientId=cid)
        closest = pb.getClosestPoints
        for ob in self._obstacles:
            if closest(body, ob, 0.0, physicsClientId=cid):
                return True
        return False

    def in_collision(self, poses: np.ndarray) -> np.ndarray:
        """Collision flags (N,) for poses (N, 7); quaternions are normalised here."""
        rows = normalised_poses(poses, (0, 7), "poses").tolist()
        one = self.in_collision_one
        return np.fromiter((one(r) for r in rows), dtype=bool, count=len(rows))

    def set_pose(self, pose7: Sequence[float] | np.ndarray | Pose) -> None:
        """Place the object (for world.render`); not counted as a query."""
        q = as_pose7(pose7)
        pb.resetBasePositionAndOrientation(self.body, q[:3], q[3:], physicsClientId=self._cid)


class ChainChecker(Checker):
    """Collision queries for a chain of rigid links, one body per link.

    Links never collide with each other, only with obstacles.
    """

    def __init__(
        self,
        world: BodyHost,
        link_shapes: Sequence[Sequence[Shape]],
        color: Sequence[float] | None = None,
    ) -> None:
        super().__init__(world)
        if len(link_shapes) == 0:
            raise ValueError("chain_checker: link_shapes is empty: need at least one link")
        self.link_shapes = tuple(tuple(s) for s in link_shapes)
        self.bodies = [self._object_body(s, color) for s in self.link_shapes]
        self.n_links = len(self.bodies)

    def in_collision_one(self, link_poses: np.ndarray | Sequence[Sequence[float]]) -> bool:
        """Whether any link at ``link_poses`` (n_links, 7), unit quaternions, touches."""
        self.n_queries += 1
        rows = link_poses.tolist() if isinstance(link_poses, np.ndarray) else link_poses
        cid = self._cid
        reset = pb.resetBasePositionAndOrientation
        closest = pb.getClosestPoints
        obstacles = self._obstacles
        for body, q in zip(self.bodies, rows, strict=True):
            reset(body, q[:3], q[3:], physicsClientId=cid)
            for ob in obstacles:
                if closest(body, ob, 0.0, physicsClientId=cid):
                    return True
        return False

    def in_collision(self, link_poses: np.ndarray) -> np.ndarray:
        """Collision flags (N,) for link poses (N, n_links, 7)."""
        rows = normalised_poses(link_poses, (0, self.n_links, 7), "link_poses").tolist()
        one = self.in_collision_one
        return np.fromiter((one(r) for r in rows), dtype=bool, count=len(rows))

    def set_poses(self, link_poses: np.ndarray) -> None:
        """Place the links (for world.render`); not counted as a query."""
        for body, q in zip(self.bodies, link_poses, strict=True):
            q7 = as_pose7(q)
            pb.resetBasePositionAndOrientation(body, q7[:3], q7[3:], physicsClientId=self._cid)


class BandChecker(Checker):
    """Collision queries for polylines / closed bands of points.

    With ``radius == 0`` segments are rays (``rayTestBatch``) and the first point of each
    band is tested with a point-sized sphere; obstacles containing a cylinder are tested
    like ``radius > 0`` with a capsule of :attr:`POINT_RADIUS`. With ``radius > 0`` each
    segment is the capsule swept by a ball of ``radius``, covered exactly by two
    overlapping capsules of a pooled length ``l`` with ``l <= L < 2 l``.
    """

    POINT_RADIUS = 1e-9
    """Radius (m) of the spheres and capsules that stand for points and segments."""

    def __init__(self, world: BodyHost, radius: float = 0.0) -> None:
        super().__init__(world)
        radius = float(radius)
        if not (math.isfinite(radius) and radius >= 0.0):
            raise ValueError(f"band_checker.radius = {radius!r}: must be a finite number >= 0")
        self.radius = radius
        self._r = radius or self.POINT_RADIUS
        self._point = self._object_body([Sphere(self._r)], None)
        self._sweep = world.sweep_bodies  # the world's lists, updated in place
        self._rayed = world.ray_bodies
        self._pool: dict[int, list[int]] = {}

    def in_collision(self, points: np.ndarray, closed: bool) -> np.ndarray:
        """Collision flags (N,) for bands of points (N, n_points, 3).

        A band is in collision when a segment between consecutive points (and last to
        first if ``closed``) touches an obstacle, including a segment wholly inside one.

        For ``radius == 0``: the first point touches an obstacle (closest points of a tiny
        sphere), or a segment touches one. Segments are screened with rays: a ray that
        starts outside every obstacle reports the first surface it enters, so if the
        first point is outside and no ray hits, by induction along the band every point
        is outside and no segment touches. Ray hits are confirmed with a capsule of
        :attr:`POINT_RADIUS` (rays graze near misses). Rays never missed a real hit on
        spheres, capsules, boxes, hulls in tests; cylinders are always swept.
        """
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 3 or pts.shape[2] != 3 or pts.shape[1] < 1:
            raise ValueError(f"points with shape {pts.shape}: must have shape (N, n_points, 3)")
        if not np.isfinite(pts).all():
            raise ValueError("points: must be finite")
        n = len(pts)
        self.n_queries += n
        if n == 0 or not self._obstacles:
            return np.zeros(n, dtype=bool)
        hit = self._points_touch(pts[:, 0, :])
        frm = pts if closed else pts[:, :-1, :]
        to = np.concatenate((pts[:, 1:], pts[:, :1]), axis=1) if closed else pts[:, 1:, :]
        n_seg = frm.shape[1]
        if n_seg == 0:
            return hit
        if self.radius > 0.0:
            for i in np.flatnonzero(~hit):
                hit[i] = self._swept(frm[i], to[i], self._obstacles)
            return hit
        if self._rayed:
            todo = np.flatnonzero(~hit)
            rays = self._rays(frm[todo].reshape(-1, 3), to[todo].reshape(-1, 3))
            rays = rays.reshape(len(todo), n_seg)
            for i in todo[rays.any(1)]:
                row = rays[np.searchsorted(todo, i)]
                hit[i] = self._swept(frm[i][row], to[i][row], self._rayed)
        if self._sweep:
            for i in np.flatnonzero(~hit):
                hit[i] = self._swept(frm[i], to[i], self._sweep)
        return hit

    def in_collision_one(self, points: np.ndarray, closed: bool) -> bool:
        """Collision flag of one band of points (n_points, 3)."""
        return bool(self.in_collision(np.asarray(points, dtype=float)[None], closed)[0])

    def _points_touch(self, pts: np.ndarray) -> np.ndarray:
        cid = self._cid
        body = self._point
        reset = pb.resetBasePositionAndOrientation
        closest = pb.getClosestPoints
        obstacles = self._obstacles
        unit = (0.0, 0.0, 0.0, 1.0)
        out = np.zeros(len(pts), dtype=bool)
        for i, p in enumerate(pts.tolist()):
            reset(body, p, unit, physicsClientId=cid)
            for ob in obstacles:
                if closest(body, ob, 0.0, physicsClientId=cid):
                    out[i] = True
                    break
        return out

    def _rays(self, frm: np.ndarray, to: np.ndarray) -> np.ndarray:
        hits = np.zeros(len(frm), dtype=bool)
        for s in range(0, len(frm), MAX_RAYS):
            res = pb.rayTestBatch(
                frm[s : s + MAX_RAYS],
                to[s : s + MAX_RAYS],
                collisionFilterMask=RAY_GROUP,
                physicsClientId=self._cid,
            )
            hits[s : s + len(res)] = [r[0] >= 0 for r in res]
        return hits

    def _capsule(self, k: int, j: int) -> int:
        pool = self._pool.setdefault(k, [])
        while len(pool) <= j:
            pool.append(self._object_body([Capsule(self._r, self._r * 2.0**k)], None))
        return pool[j]

    def _swept(self, frm: np.ndarray, to: np.ndarray, obstacles: list[int]) -> bool:
        """Whether any capsule of radius ``_r`` around segments frm[i]-to[i] touches."""
        cid = self._cid
        reset = pb.resetBasePositionAndOrientation
        closest = pb.getClosestPoints
        used: dict[int, int] = {}
        for a, b in zip(frm, to, strict=True):
            # a segment of length L is covered exactly by two capsules of length l <= L < 2 l
            d = b - a
            length = float(np.linalg.norm(d))
            k = max(math.floor(math.log2(length / self._r)), -20) if length > 0 else -20
            l_k = self._r * 2.0**k
            u = d / length if length > 0 else np.array([0.0, 0.0, 1.0])
            quat = quat_from_z_to(u)
            if length >= l_k:
                centres = [(a + 0.5 * l_k * u).tolist(), (b - 0.5 * l_k * u).tolist()]
            else:  # very short: one capsule around the midpoint contains the segment
                centres = [(0.5 * (a + b)).tolist()]
            for c in centres:
                j = used.get(k, 0)
                used[k] = j + 1
                body = self._capsule(k, j)
                reset(body, c, quat, physicsClientId=cid)
                for ob in obstacles:
                    if closest(body, ob, 0.0, physicsClientId=cid):
                        return True
        return False
