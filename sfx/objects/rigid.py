"""A rigid body in SE(3): ``x = [px, py, pz, qx, qy, qz, qw]``, E = m g z_com (Sec. III)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from sfx.objects.base import (
    POSE_NAMES,
    Array,
    CompiledEnergy,
    CSpace,
    DisplacementMetric,
    RigidParts,
    lift_paths,
    se3_perturb,
)
from sfx.objects.quaternion import quat_angle, random_quaternions, slerp

if TYPE_CHECKING:
    from sfx.geometry import Shape

__all__ = ["SE3_SPACE", "ExactBody", "RigidBody"]

SE3_SPACE = CSpace((), True, 2, POSE_NAMES)
"""The C-space of a rigid body."""


@dataclass(frozen=True)
class RigidBody:
    """A rigid body made of ``shapes`` (in its body frame, whose origin is the centre of
    mass); ``mass`` in kg, ``g`` in m/s^2: E = m g z (J)."""

    shapes: tuple[Shape, ...]
    mass: float = 1.0
    g: float = 9.81

    n_dof = 6
    coordinate_names = list(POSE_NAMES)
    bounded_indices = np.arange(3)
    edge_max_at_endpoints = True  # z_com is linear in t (positions interpolate linearly)
    deformable = False
    energy_terms = (True, False)
    space = SE3_SPACE

    def __post_init__(self) -> None:
        from sfx.geometry import bounding_radius

        # cached: displacement() needs it on every edge of the planners' hot path
        object.__setattr__(self, "_radius", bounding_radius(list(self.shapes)))

    @property
    def dim(self) -> int:
        return 7

    @property
    def radius(self) -> float:
        """Bounding radius of the shapes about the centre of mass (m)."""
        return self._radius  # type: ignore[attr-defined, no-any-return]

    @property
    def reach(self) -> float:
        return self.radius

    @property
    def linear_energy(self) -> tuple[int, float]:
        return 2, self.mass * self.g

    def energy(self, x: Array) -> Array:
        out: Array = self.mass * self.g * np.asarray(x)[..., 2]
        return out

    def interpolate(self, a: Array, b: Array, t: Array) -> Array:
        tt = np.asarray(t, dtype=float)
        pos = a[:3] + tt[:, None] * (b[:3] - a[:3])
        return np.concatenate([pos, slerp(a[3:7], b[3:7], tt)], axis=1)

    def displacement(self, a: Array, b: Array) -> float:
        """Bound on the distance any point of the body moves: |dp| + R * angle."""
        return float(np.linalg.norm(b[:3] - a[:3]) + self.radius * quat_angle(a[3:7], b[3:7]))

    @property
    def metric(self) -> DisplacementMetric:
        """|dp| + R * angle: the position as one point group, R the bounding radius."""
        return DisplacementMetric(1, 3, rotation_reach=self.radius)

    def anchors(self, x: Array) -> Array:
        return np.asarray(x)[..., None, :3]

    def anchor_box(self, low: Array, high: Array) -> tuple[Array, Array]:
        return low[:3], high[:3]

    def goal_residual(self, x: Array) -> Array:
        return np.zeros(np.shape(x)[:-1])

    def sample_goal(self, rng: np.random.Generator, low: Array, high: Array) -> Array:
        return np.concatenate([rng.uniform(low, high), random_quaternions(rng, 1)[0]])

    def goal_energy_sup(self, low: Array, high: Array) -> float:
        return float(self.mass * self.g * high[2])

    def perturb(self, x: Array, sigma: float, rng: np.random.Generator) -> Array:
        return se3_perturb(x, sigma, rng, max(self.reach, 1e-3))

    def seed_paths(self, x0: Array, goal: Array, low: Array, high: Array) -> Iterator[Array]:
        yield from lift_paths(x0, goal, 2, float(high[2]))

    def part_poses(self, x: Array) -> Array:
        return np.atleast_2d(np.asarray(x, dtype=float))[:, None, :7]

    def geometry(self) -> RigidParts:
        return RigidParts((tuple(self.shapes),), self.part_poses, pose_is_x=True)

    def shapes_at(self, x: Array) -> list[list[Shape]]:
        from sfx.geometry import Pose

        pose = Pose.from_array(np.asarray(x, dtype=float)[:7].tolist())
        return [[replace(s, pose=pose.compose(s.pose)) for s in self.shapes]]

    def reference_point(self, x: Array) -> Array:
        return np.atleast_2d(np.asarray(x, dtype=float))[:, :3]

    def compiled_energy(self) -> CompiledEnergy:
        from sfx.objects.kernels import linear_energy

        return CompiledEnergy(linear_energy, (np.array([2.0, self.mass * self.g]),))



@dataclass(frozen=True, eq=False)
class ExactBody(RigidBody):
    """A rigid body whose solid is also described exactly, with scripted escapes.

    Attributes (beyond :class:`RigidBody`'s)
    ----------
    pieces : the exact solid for the ``sdf`` backend (pieces of
        :mod:`sfx.collision.sdf.shapes`, body frame, m), where ``shapes`` (pybullet
        primitives) only approximate it; handed over as ``RigidParts.exact``.
    bound : bounding radius of the pieces about the centre of mass (m): the body's
        ``radius`` (and so :meth:`displacement`) covers both descriptions.
    escapes : scripted escape motions (waypoints (n, 7) from a start to the goal region,
        certified where they were made): :meth:`seed_paths` offers the ones that start at
        the given start before the lift motions.
    picture : shapes drawn for pictures (e.g. a mesh of the pieces; empty: ``shapes``).
    """

    pieces: tuple[Any, ...] = ()
    bound: float = 0.0
    escapes: tuple[Array, ...] = ()
    picture: tuple[Shape, ...] = ()

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "_radius", max(self.radius, float(self.bound)))

    def seed_paths(self, x0: Array, goal: Array, low: Array, high: Array) -> Iterator[Array]:
        for path in self.escapes:
            if np.allclose(path[0], x0):
                yield np.asarray(path, dtype=float)
        yield from super().seed_paths(x0, goal, low, high)

    def geometry(self) -> RigidParts:
        return RigidParts((tuple(self.shapes),), self.part_poses, pose_is_x=True,
                          exact=(tuple(self.pieces),) if self.pieces else None)

    def shapes_at(self, x: Array) -> list[list[Shape]]:
        from sfx.geometry import Pose

        pose = Pose.from_array(np.asarray(x, dtype=float)[:7].tolist())
        shapes = self.picture or self.shapes
        return [[replace(s, pose=pose.compose(s.pose)) for s in shapes]]
