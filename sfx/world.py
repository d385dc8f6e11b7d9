"""Collision world on pybullet for escape-energy planning.

A :class:`CollisionWorld` owns one pybullet client (``DIRECT``), a set of static
obstacles and the query objects built on them:

* :class:`RigidChecker` -- one rigid object, a 7-vector pose per configuration;
* :class:`ChainChecker` -- several rigid links (fish, chains), one pose per link, links do
  not collide with each other;
* :class:`BandChecker` -- a polyline or closed band of points (elastic bands, straps).

A collision is penetration or contact at distance <= 0 (``getClosestPoints(..., 0)``).
Conventions are those of :mod:`sfx.geometry`: metres, xyzw quaternions, 7-vector poses
``[x, y, z, qx, qy, qz, qw]``.

Exactness measures taken here (see ``docs/pitfalls.md``):

* pybullet keeps only the first 16 children of ``createCollisionShapeArray``: bodies are
  built from chunks of at most 16 primitives, a base plus fixed links, one pybullet body
  per obstacle or object, so that every shape counts;
* Bullet rounds boxes, cylinders and convex hulls by a collision margin (1 mm by
  default, so box corners were 0.6 mm and cylinder rims 0.4 mm off): margins are set to
  :data:`MARGIN` = 1e-9 m. Not 0: with a zero margin Bullet's ray casts miss boxes and
  hulls almost always;
* a ray that starts inside an obstacle does not report it: a band is in collision when its
  first point touches an obstacle or a segment touches one (see
  :meth:`BandChecker.in_collision` for why rays suffice);
* rays are not exact either: Bullet's convex cast stops within ~1 mm, so rays graze
  spheres and capsules they miss (false hits, about 1 in 3 of segments passing within
  1 mm). Every ray hit is confirmed with closest points of a thin capsule along the
  segment;
* ray casts against cylinders miss real hits at small margins (about 1 % of random
  segments), so obstacles containing a cylinder are checked against band segments with
  thin capsules only.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib
import logging
import os
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np

from sfx.geometry import (
    Box,
    Capsule,
    Cylinder,
    Mesh,
    Pose,
    Shape,
    Sphere,
    aabb,
    min_feature_size,
)

if TYPE_CHECKING:
    from sfx.checkers import BandChecker, ChainChecker, RigidChecker, _Checker

__all__ = ["CollisionWorld", "Obstacle"]

log = logging.getLogger(__name__)

MAX_COMPOUND = 16
"""pybullet's ``MAX_COMPOUND_COLLISION_SHAPES``: children kept per compound shape."""
MARGIN = 1e-9
"""Collision margin (m) of every shape: near-exact, but large enough for ray casts."""
RAY_GROUP = 1
"""Collision filter group of obstacles that rays test exactly."""
SWEEP_GROUP = 4
"""Group of obstacles that contain a cylinder (band segments use closest points)."""
OBJECT_GROUP = 2
"""Group of the bodies of query objects (rays never hit them)."""
MAX_RAYS = 16384
"""pybullet's ``MAX_RAY_INTERSECTION_BATCH_SIZE``."""


@contextlib.contextmanager
def quiet_fds() -> Iterator[None]:
    """Silence C-level stdout and stderr (pybullet's banner, ``argv[0]=``, URDF chatter).

    Redirects file descriptors 1 and 2 to ``/dev/null`` and flushes C stdio before
    restoring them, so buffered C output does not leak out afterwards.
    """
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # no real descriptors (embedded interpreters): nothing to silence
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        with contextlib.suppress(Exception):
            ctypes.CDLL(None).fflush(None)
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def _import_pybullet() -> tuple[ModuleType, Any]:
    with quiet_fds():
        pb = importlib.import_module("pybullet")
        bc = importlib.import_module("pybullet_utils.bullet_client")
    return pb, bc.BulletClient


pb, BulletClient = _import_pybullet()


@dataclass(frozen=True)
class Obstacle:
    """A static obstacle: its pybullet ``body_id`` (also its id in the world)."""

    body_id: int
    name: str
    shapes: tuple[Shape, ...]
    pose: Pose


def _as_pose7(pose: Pose | Sequence[float] | np.ndarray) -> list[float]:
    if isinstance(pose, Pose):
        return list(pose.pos + pose.quat)
    a = np.array(pose, dtype=float).reshape(-1)  # a copy: never normalise the caller's array
    if a.size != 7 or not np.all(np.isfinite(a)):
        raise ValueError(f"pose = {pose!r}: must be 7 finite numbers [x, y, z, qx, qy, qz, qw]")
    n = float(np.linalg.norm(a[3:]))
    if n < 1e-9:
        raise ValueError(f"pose = {pose!r}: quaternion (entries 3..6) must be non-zero")
    a[3:] /= n
    return a.tolist()


def _normalised(poses: np.ndarray, shape: tuple[int, ...], what: str) -> np.ndarray:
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


class CollisionWorld:
    """Static obstacles plus collision query objects on one private pybullet client.

    Use as a context manager or call :meth:`close`. Worlds are independent of each
    other (one client each), so several can live in one process.

    Examples
    --------
    >>> with CollisionWorld() as world:
    ...     world.add_obstacle([Box((0.1, 0.1, 0.1))], name="cube")
    ...     ring = world.rigid_checker(torus_capsules(0.1, 0.01, 24))
    ...     ring.in_collision_one([0, 0, 0.3, 0, 0, 0, 1])
    """

    def __init__(self) -> None:
        self._closed = True
        with quiet_fds():
            self._client = BulletClient(connection_mode=pb.DIRECT)
        self._cid: int = self._client._client
        self._closed = False
        self.obstacles: dict[int, Obstacle] = {}
        self._names: dict[str, int] = {}
        # shared (mutated in place) with every checker: obstacles added later count too
        self._obstacle_bodies: list[int] = []
        self._sweep_bodies: list[int] = []  # obstacles with a cylinder (subset of the above)
        self._ray_bodies: list[int] = []  # the others
        self._checkers: list[_Checker] = []
        log.debug("opened pybullet client %d", self._cid)

    # ------------------------------------------------------------------ lifetime

    @property
    def client(self) -> Any:
        """The :class:`pybullet_utils.bullet_client.BulletClient` of this world."""
        return self._client

    @property
    def client_id(self) -> int:
        """pybullet ``physicsClientId`` of this world (-1 once closed)."""
        return -1 if self._closed else self._cid

    @property
    def is_connected(self) -> bool:
        """Whether the world's pybullet client is still open."""
        return not self._closed and bool(pb.isConnected(physicsClientId=self._cid))

    def close(self) -> None:
        """Disconnect the client; later queries raise ``pybullet.error``. Idempotent."""
        if self._closed:
            return
        self._closed = True
        for checker in self._checkers:
            checker._cid = -1  # pybullet ids are reused: never query someone else's world
        with contextlib.suppress(Exception):
            self._client.disconnect()  # also sets the BulletClient's id to -1
        log.debug("closed pybullet client %d", self._cid)

    def __enter__(self) -> CollisionWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.close()

    # ------------------------------------------------------------------ bodies

    def _kw(self) -> dict[str, int]:
        if self._closed:
            raise RuntimeError("CollisionWorld is closed")
        return {"physicsClientId": self._cid}

    def _collision_shape(self, chunk: list[Shape]) -> int:
        kw = self._kw()
        if isinstance(chunk[0], Mesh):
            m = chunk[0]
            args: dict[str, Any] = {
                "vertices": m.vertices.tolist(),
                "collisionFramePosition": m.pose.pos,
                "collisionFrameOrientation": m.pose.quat,
            }
            if m.concave:
                args["indices"] = m.faces.reshape(-1).tolist()
                args["flags"] = pb.GEOM_FORCE_CONCAVE_TRIMESH
            return pb.createCollisionShape(pb.GEOM_MESH, **args, **kw)
        types, radii, halves, lengths = [], [], [], []
        for s in chunk:
            t, r, h, length = _primitive_args(s)
            types.append(t)
            radii.append(r)
            halves.append(h)
            lengths.append(length)
        return pb.createCollisionShapeArray(
            shapeTypes=types,
            radii=radii,
            halfExtents=halves,
            lengths=lengths,
            collisionFramePositions=[s.pose.pos for s in chunk],
            collisionFrameOrientations=[s.pose.quat for s in chunk],
            **kw,
        )

    def _visual_shape(self, chunk: list[Shape], color: Sequence[float]) -> int:
        kw = self._kw()
        if isinstance(chunk[0], Mesh):
            m = chunk[0]
            return pb.createVisualShape(
                pb.GEOM_MESH,
                vertices=m.vertices.tolist(),
                indices=m.faces.reshape(-1).tolist(),
                rgbaColor=list(color),
                visualFramePosition=m.pose.pos,
                visualFrameOrientation=m.pose.quat,
                **kw,
            )
        types, radii, halves, lengths = zip(*(_primitive_args(s) for s in chunk), strict=True)
        return pb.createVisualShapeArray(
            shapeTypes=list(types),
            radii=list(radii),
            halfExtents=list(halves),
            lengths=list(lengths),
            visualFramePositions=[s.pose.pos for s in chunk],
            visualFrameOrientations=[s.pose.quat for s in chunk],
            **kw,
        )

    def _make_body(
        self,
        shapes: Sequence[Shape],
        pose: Pose,
        group: int,
        color: Sequence[float] | None,
    ) -> int:
        """One pybullet body for ``shapes``: a base plus fixed links of <= 16 shapes each."""
        kw = self._kw()
        chunks = _chunks(shapes)
        cols = [self._collision_shape(c) for c in chunks]
        if min(cols) < 0:
            raise RuntimeError(f"pybullet could not create collision shapes for {chunks}")
        vis = [self._visual_shape(c, color) if color is not None else -1 for c in chunks]
        n = len(chunks) - 1
        body = pb.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=cols[0],
            baseVisualShapeIndex=vis[0],
            basePosition=pose.pos,
            baseOrientation=pose.quat,
            linkMasses=[0.0] * n,
            linkCollisionShapeIndices=cols[1:],
            linkVisualShapeIndices=vis[1:],
            linkPositions=[(0.0, 0.0, 0.0)] * n,
            linkOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
            linkInertialFramePositions=[(0.0, 0.0, 0.0)] * n,
            linkInertialFrameOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
            linkParentIndices=[0] * n,
            linkJointTypes=[pb.JOINT_FIXED] * n,
            linkJointAxis=[(0.0, 0.0, 1.0)] * n,
            **kw,
        )
        mask = RAY_GROUP | SWEEP_GROUP if group == OBJECT_GROUP else -1
        for link in range(-1, n):
            # exact box corners, cylinder rims and hulls (capsules and spheres ignore margins)
            pb.changeDynamics(body, link, collisionMargin=MARGIN, **kw)
            pb.setCollisionFilterGroupMask(body, link, group, mask, **kw)
            if color is not None:
                pb.changeVisualShape(body, link, rgbaColor=list(color), **kw)
        return body

    # ------------------------------------------------------------------ obstacles

    def add_obstacle(
        self,
        shapes: Sequence[Shape],
        pose: Pose | None = None,
        name: str = "",
        color: Sequence[float] = (0.6, 0.6, 0.65, 1.0),
    ) -> int:
        """Add a static obstacle made of ``shapes`` (in its body frame) at ``pose``.

        Any number of shapes is kept (chunks of 16 become fixed links). Concave meshes
        use ``GEOM_FORCE_CONCAVE_TRIMESH``. ``color`` is the RGBA of its visual shapes.

        Returns
        -------
        int
            The obstacle id (its pybullet body id).
        """
        shapes = list(shapes)
        if not shapes:
            raise ValueError("add_obstacle: shapes is empty: need at least one shape")
        if name and name in self._names:
            raise ValueError(f"add_obstacle: name = {name!r} already used: names must be unique")
        if len(tuple(color)) != 4:
            raise ValueError(f"add_obstacle: color = {color!r}: must be RGBA, 4 numbers in [0, 1]")
        pose = pose if pose is not None else Pose()
        sweep = any(isinstance(s, Cylinder) for s in shapes)
        body = self._make_body(shapes, pose, SWEEP_GROUP if sweep else RAY_GROUP, color)
        self.obstacles[body] = Obstacle(body, name, tuple(shapes), pose)
        self._obstacle_bodies.append(body)
        (self._sweep_bodies if sweep else self._ray_bodies).append(body)
        if name:
            self._names[name] = body
        log.debug("obstacle %r: body %d, %d shapes", name, body, len(shapes))
        return body

    def _obstacle_id(self, name_or_id: str | int) -> int:
        if isinstance(name_or_id, str):
            if name_or_id not in self._names:
                raise KeyError(f"no obstacle named {name_or_id!r}: valid are {sorted(self._names)}")
            return self._names[name_or_id]
        if name_or_id not in self.obstacles:
            raise KeyError(f"no obstacle with id {name_or_id}: valid are {sorted(self.obstacles)}")
        return int(name_or_id)

    def set_obstacle_pose(self, name_or_id: str | int, pose: Pose) -> None:
        """Move an obstacle (e.g. between frames of a scenario)."""
        body = self._obstacle_id(name_or_id)
        pb.resetBasePositionAndOrientation(body, pose.pos, pose.quat, **self._kw())
        ob = self.obstacles[body]
        self.obstacles[body] = Obstacle(body, ob.name, ob.shapes, pose)

    def obstacle_aabb(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact axis-aligned box ``(low, high)`` (m) around all obstacles."""
        if not self.obstacles:
            raise ValueError("obstacle_aabb: the world has no obstacles")
        boxes = [aabb(ob.shapes, ob.pose) for ob in self.obstacles.values()]
        return np.min([b[0] for b in boxes], 0), np.max([b[1] for b in boxes], 0)

    def min_feature_size(self) -> float:
        """Smallest thickness (m) of any obstacle shape (:func:`sfx.geometry.min_feature_size`)."""
        if not self.obstacles:
            raise ValueError("min_feature_size: the world has no obstacles")
        return min(min_feature_size(ob.shapes) for ob in self.obstacles.values())

    # ------------------------------------------------------------------ queries

    @property
    def n_queries(self) -> int:
        """Configurations checked by all query objects of this world."""
        return sum(c.n_queries for c in self._checkers)

    def rigid_checker(
        self, shapes: Sequence[Shape], color: Sequence[float] | None = None
    ) -> RigidChecker:
        """Query object for a rigid body made of ``shapes`` (convex shapes only).

        ``color`` (RGBA) gives the object visual shapes, so that :meth:`render` shows it
        at its last queried or :meth:`RigidChecker.set_pose` pose.
        """
        from sfx.checkers import RigidChecker

        checker = RigidChecker(self, shapes, color)
        self._checkers.append(checker)
        return checker

    def chain_checker(
        self, link_shapes: Sequence[Sequence[Shape]], color: Sequence[float] | None = None
    ) -> ChainChecker:
        """Query object for ``len(link_shapes)`` rigid links, each posed independently."""
        from sfx.checkers import ChainChecker

        checker = ChainChecker(self, link_shapes, color)
        self._checkers.append(checker)
        return checker

    def band_checker(self, radius: float = 0.0) -> BandChecker:
        """Query object for polylines of points; ``radius`` > 0 sweeps a ball (m)."""
        from sfx.checkers import BandChecker

        checker = BandChecker(self, radius)
        self._checkers.append(checker)
        return checker

    # ------------------------------------------------------------------ pictures

    def render(
        self,
        camera_target: Sequence[float],
        distance: float,
        yaw: float,
        pitch: float,
        width: int = 640,
        height: int = 480,
        fov: float = 60.0,
    ) -> np.ndarray:
        """Offscreen RGB picture (H, W, 3) uint8 with pybullet's tiny renderer.

        ``yaw`` and ``pitch`` are in degrees (pybullet's camera convention), ``distance``
        in m, ``fov`` the vertical field of view in degrees.
        """
        kw = self._kw()
        view = pb.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=list(camera_target),
            distance=float(distance),
            yaw=float(yaw),
            pitch=float(pitch),
            roll=0.0,
            upAxisIndex=2,
            **kw,
        )
        proj = pb.computeProjectionMatrixFOV(
            fov=fov,
            aspect=width / height,
            nearVal=0.01 * distance,
            farVal=100.0 * distance,
            **kw,
        )
        _, _, rgba, _, _ = pb.getCameraImage(
            width,
            height,
            viewMatrix=view,
            projectionMatrix=proj,
            renderer=pb.ER_TINY_RENDERER,
            **kw,
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3].copy()


# ---------------------------------------------------------------------- helpers


def _primitive_args(s: Shape) -> tuple[int, float, tuple[float, ...], float]:
    if isinstance(s, Sphere):
        return pb.GEOM_SPHERE, s.radius, (0.0, 0.0, 0.0), 0.0
    if isinstance(s, Capsule):
        return pb.GEOM_CAPSULE, s.radius, (0.0, 0.0, 0.0), s.length
    if isinstance(s, Cylinder):
        return pb.GEOM_CYLINDER, s.radius, (0.0, 0.0, 0.0), s.length
    if isinstance(s, Box):
        return pb.GEOM_BOX, 0.0, s.half_extents, 0.0
    raise ValueError(f"{s!r}: not a primitive shape (Sphere, Capsule, Cylinder, Box)")


def _chunks(shapes: Sequence[Shape]) -> list[list[Shape]]:
    """Primitives in groups of <= 16 (one compound each), every mesh on its own."""
    prims = [s for s in shapes if not isinstance(s, Mesh)]
    meshes: list[list[Shape]] = [[s] for s in shapes if isinstance(s, Mesh)]
    groups = [prims[i : i + MAX_COMPOUND] for i in range(0, len(prims), MAX_COMPOUND)]
    return groups + meshes
