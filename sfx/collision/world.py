"""Collision world on pybullet for escape-energy planning.

A :class:`CollisionWorld` owns one pybullet client (``DIRECT``), a set of static
obstacles and the query objects built on them:

* :class:`~sfx.collision.checkers.RigidChecker` -- one rigid object, a 7-vector pose per
  configuration;
* :class:`~sfx.collision.checkers.ChainChecker` -- several rigid links (fish, chains), one
  pose per link, links do not collide with each other;
* :class:`~sfx.collision.checkers.BandChecker` -- a polyline or closed band of points
  (elastic bands, straps).

Bodies come from :func:`sfx.collision.bodies.make_body`; the checkers reach the world
through its public members (no import of this module: no cycle). A
:class:`~sfx.geometry.Frustum` is its circumscribing hull to pybullet (ray-cast like any
hull); :meth:`CollisionWorld.add_visual` adds bodies that are drawn only.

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
  :meth:`~sfx.collision.checkers.BandChecker.in_collision` for why rays suffice);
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
import logging
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sfx.collision.bodies import BulletClient, client_id, make_body, pb, quiet_fds
from sfx.collision.checkers import (
    OBJECT_GROUP,
    RAY_GROUP,
    SWEEP_GROUP,
    BandChecker,
    ChainChecker,
    Checker,
    RigidChecker,
)
from sfx.geometry import Cylinder, Pose, Shape, aabb, min_feature_size

__all__ = ["MARGIN", "CollisionWorld", "Obstacle"]

log = logging.getLogger(__name__)

MARGIN = 1e-9
"""Collision margin (m) of every shape: near-exact, but large enough for ray casts."""


@dataclass(frozen=True)
class Obstacle:
    """A static obstacle: its pybullet ``body_id`` (also its id in the world)."""

    body_id: int
    name: str
    shapes: tuple[Shape, ...]
    pose: Pose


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
        self._cid: int = client_id(self._client)
        self._closed = False
        self.obstacles: dict[int, Obstacle] = {}
        self._names: dict[str, int] = {}
        # shared (mutated in place) with every checker: obstacles added later count too
        self._obstacle_bodies: list[int] = []
        self._sweep_bodies: list[int] = []  # obstacles with a cylinder (subset of the above)
        self._ray_bodies: list[int] = []  # the others
        self._checkers: list[Checker] = []
        self.visuals: list[int] = []
        """Visual-only bodies (:meth:`add_visual`)."""
        self.exact: Any = None
        """An exact description of the same obstacles for analytic backends, or None
        (e.g. a :class:`sfx.collision.sdf.SdfWorld` when the bodies approximate solids of
        revolution: the ``sdf`` backend reads it, pybullet the bodies)."""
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
    def obstacle_bodies(self) -> list[int]:
        """Body ids of the obstacles (the world's list, updated in place)."""
        return self._obstacle_bodies

    @property
    def sweep_bodies(self) -> list[int]:
        """Obstacles containing a cylinder (band segments use closest points)."""
        return self._sweep_bodies

    @property
    def ray_bodies(self) -> list[int]:
        """The other obstacles (band segments are screened with rays)."""
        return self._ray_bodies

    @property
    def n_checkers(self) -> int:
        return len(self._checkers)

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
            checker.invalidate()  # pybullet ids are reused: never query someone else's world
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

    def make_body(
        self,
        shapes: Sequence[Shape],
        pose: Pose,
        group: int,
        color: Sequence[float] | None,
    ) -> int:
        """One pybullet body for ``shapes`` (:func:`sfx.collision.bodies.make_body`) in
        collision group ``group``, margins :data:`MARGIN` (exact box corners, cylinder rims
        and hulls; capsules and spheres ignore margins)."""
        kw = self._kw()
        body = make_body(self._cid, shapes, pose, color=color, margin=MARGIN)
        mask = RAY_GROUP | SWEEP_GROUP if group == OBJECT_GROUP else -1
        for link in range(-1, pb.getNumJoints(body, **kw)):
            pb.setCollisionFilterGroupMask(body, link, group, mask, **kw)
        return body

    def add_visual(self, shapes: Sequence[Shape], pose: Pose | None = None,
                   color: Sequence[float] = (0.6, 0.6, 0.6, 1.0)) -> int:
        """A visual-only body (pictures; never in collision queries). Returns its id."""
        body = make_body(self._cid, shapes, pose or Pose(), collide=False, color=color)
        self.visuals.append(body)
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
        sweep = any(isinstance(s, Cylinder) for s in shapes)  # a Frustum is a hull: rays
        body = self.make_body(shapes, pose, SWEEP_GROUP if sweep else RAY_GROUP, color)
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
        checker = RigidChecker(self, shapes, color)
        self._checkers.append(checker)
        return checker

    def chain_checker(
        self, link_shapes: Sequence[Sequence[Shape]], color: Sequence[float] | None = None
    ) -> ChainChecker:
        """Query object for ``len(link_shapes)`` rigid links, each posed independently."""
        checker = ChainChecker(self, link_shapes, color)
        self._checkers.append(checker)
        return checker

    def band_checker(self, radius: float = 0.0) -> BandChecker:
        """Query object for polylines of points; ``radius`` > 0 sweeps a ball (m)."""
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
