"""An articulated chain: an SE(3) base link and ``n_j`` revolute joints (Eq. 1).

``x = [px, py, pz, qx, qy, qz, qw, a_1, ..., a_nj]``. Link 0 (the base) is centred at the
base pose and spans ``[-l_0/2, l_0/2]`` along its local x axis; joint ``j`` sits at the
distal end of link ``j-1`` and turns link ``j`` about ``joint_axis`` (local frame); link
``j`` spans ``[0, l_j]`` along its own x axis. Each link is a capsule of ``radius`` about
that axis, its centre of mass its midpoint. E = sum m_i g z_i + sum 1/2 k_j a_j^2 (J).

Kinematics are compiled (:func:`sfx.objects.kernels.chain_kinematics`; numpy's take 1-3
ms a state); :meth:`Chain.link_frames_numpy` is their numpy twin.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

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
from sfx.objects.quaternion import (
    axis_angle_quat,
    quat_angle,
    quat_mul,
    quat_rotate,
    random_quaternions,
    slerp,
)

if TYPE_CHECKING:
    from sfx.geometry import Capsule, Shape
    from sfx.objects.rigid import RigidBody

__all__ = ["Chain"]

Z_TO_X = (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5))
"""Quaternion turning a capsule's axis (local z) onto the link's x axis."""


@dataclass(frozen=True)
class Chain:
    """An articulated chain (module docstring): lengths and radius in m, masses in kg,
    torsion stiffness in N m/rad, symmetric joint limits +-``limits`` in rad, g in m/s^2."""

    lengths: tuple[float, ...]
    radius: float
    masses: tuple[float, ...]
    stiffness: tuple[float, ...]
    limits: tuple[float, ...]
    joint_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    g: float = 9.81

    edge_max_at_endpoints = False  # link heights vary non-convexly with orientation
    deformable = True
    energy_terms = (True, True)
    linear_energy = None

    def __post_init__(self) -> None:
        n = len(self.lengths)
        if n < 1:
            raise ValueError("Chain.lengths = (): must hold at least one link length")
        for name, val, want in (
            ("masses", self.masses, n),
            ("stiffness", self.stiffness, n - 1),
            ("limits", self.limits, n - 1),
        ):
            if len(val) != want:
                raise ValueError(f"Chain.{name} has {len(val)} entries: expected {want}")
        names = POSE_NAMES + tuple(f"a{j + 1}" for j in range(n - 1))
        lengths = np.asarray(self.lengths, float)
        # distance from joint j to the chain's far end, for j = 1..n_j (m: the lever arm)
        beyond = np.cumsum(lengths[::-1])[::-1][1:] + self.radius
        reach = 0.5 * self.lengths[0] + sum(self.lengths[1:]) + self.radius
        cache = {
            "_beyond": beyond,
            "_metric": DisplacementMetric(1, 3, rotation_reach=float(reach),
                                          weights=(0.0,) * 7 + tuple(map(float, beyond))),
            "_space": CSpace((n - 1,) if n > 1 else (), True, 2, names),
            "_lengths": np.asarray(self.lengths, float),
            "_axis": np.asarray(self.joint_axis, float),
            "_masses": np.asarray(self.masses, float),
            "_k": np.asarray(self.stiffness, float),
        }
        for k, v in cache.items():
            object.__setattr__(self, k, v)

    # ------------------------------------------------------------------ layout
    @property
    def space(self) -> CSpace:
        return self._space  # type: ignore[attr-defined, no-any-return]

    @property
    def n_links(self) -> int:
        return len(self.lengths)

    @property
    def n_joints(self) -> int:
        return len(self.lengths) - 1

    @property
    def dim(self) -> int:
        return 7 + self.n_joints

    @property
    def n_dof(self) -> int:
        return 6 + self.n_joints

    @property
    def coordinate_names(self) -> list[str]:
        return list(self.space.names)

    @property
    def bounded_indices(self) -> NDArray[np.intp]:
        return self.space.bounded_indices

    @property
    def reach(self) -> float:
        """Radius of a sphere about the base centre that contains the whole chain (m)."""
        return 0.5 * self.lengths[0] + sum(self.lengths[1:]) + self.radius

    # ------------------------------------------------------------------ kinematics
    def kinematics(self, x: Array) -> tuple[Array, Array, Array]:
        """Compiled forward kinematics of ``x`` (..., dim): link origins (N, n, 3),
        orientations (N, n, 4) and the axis polyline's vertices (N, n + 1, 3)."""
        from sfx.objects.kernels import chain_kinematics

        flat = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1, self.dim))
        out: tuple[Array, Array, Array] = chain_kinematics(
            flat, self._lengths, self._axis)  # type: ignore[attr-defined]
        return out

    def link_frames(self, x: Array) -> tuple[Array, Array]:
        """Link origins (N, n_links, 3) and orientations (N, n_links, 4); the origin of link
        0 is its centre, of link j > 0 its proximal joint."""
        pos, quat, _ = self.kinematics(x)
        return pos, quat

    def link_frames_numpy(self, x: Array) -> tuple[Array, Array]:
        """:meth:`link_frames` in numpy (the reference of the compiled kernel)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        n = x.shape[0]
        pos = np.empty((n, self.n_links, 3))
        quat = np.empty((n, self.n_links, 4))
        pos[:, 0] = x[:, :3]
        quat[:, 0] = x[:, 3:7]
        ex = np.array([1.0, 0.0, 0.0])
        tip = pos[:, 0] + quat_rotate(quat[:, 0], ex * 0.5 * self.lengths[0])
        axis = np.asarray(self.joint_axis, dtype=float)
        for j in range(1, self.n_links):
            quat[:, j] = quat_mul(quat[:, j - 1], axis_angle_quat(axis, x[:, 6 + j]))
            pos[:, j] = tip
            tip = tip + quat_rotate(quat[:, j], ex * self.lengths[j])
        return pos, quat

    def link_centres(self, x: Array) -> Array:
        verts = self.kinematics(x)[2]
        out: Array = 0.5 * (verts[:, 1:] + verts[:, :-1])
        return out

    def link_shapes(self) -> list[list[Capsule]]:
        """One capsule per link along its x axis (link 0 centred, link j from its joint)."""
        from sfx.geometry import Capsule, Pose

        shapes = []
        for j, length in enumerate(self.lengths):
            centre = (0.0 if j == 0 else 0.5 * length, 0.0, 0.0)
            shapes.append([Capsule(self.radius, length, pose=Pose(centre, Z_TO_X))])
        return shapes

    # ------------------------------------------------------------------ energy, motion
    def energy(self, x: Array) -> Array:
        x = np.asarray(x, dtype=float)
        verts = self.kinematics(x)[2]
        z = 0.5 * (verts[:, 1:, 2] + verts[:, :-1, 2])  # link centres are midpoints
        a = x.reshape(-1, self.dim)[:, 7:]
        e = self.g * z @ np.asarray(self.masses) + 0.5 * (a * a) @ np.asarray(self.stiffness)
        out: Array = e.reshape(x.shape[:-1])
        return out

    def interpolate(self, a: Array, b: Array, t: Array) -> Array:
        tt = np.asarray(t, dtype=float)
        return np.concatenate([a[:3] + tt[:, None] * (b[:3] - a[:3]), slerp(a[3:7], b[3:7], tt),
                               a[7:] + tt[:, None] * (b[7:] - a[7:])], axis=1)

    def displacement(self, a: Array, b: Array) -> float:
        """Bound on how far any point of the chain moves along the edge a-b (m)."""
        beyond: Array = self._beyond  # type: ignore[attr-defined]
        d = np.linalg.norm(b[:3] - a[:3]) + self.reach * quat_angle(a[3:7], b[3:7])
        return float(d + np.sum(np.abs(b[7:] - a[7:]) * beyond))

    @property
    def metric(self) -> DisplacementMetric:
        """|dp| + reach * angle + sum_j (lever arm of joint j) |da_j|."""
        return self._metric  # type: ignore[attr-defined, no-any-return]

    # ------------------------------------------------------------------ goal
    def anchors(self, x: Array) -> Array:
        return np.asarray(x)[..., None, :3]

    def anchor_box(self, low: Array, high: Array) -> tuple[Array, Array]:
        return low[:3], high[:3]

    def goal_residual(self, x: Array) -> Array:
        """Joints at rest: the goal asks for all joint angles at zero."""
        out: Array = np.linalg.norm(np.asarray(x)[..., 7:], axis=-1)
        return out

    def sample_goal(self, rng: np.random.Generator, low: Array, high: Array) -> Array:
        return np.concatenate(
            [rng.uniform(low, high), random_quaternions(rng, 1)[0], np.zeros(self.n_joints)]
        )

    def goal_energy_sup(self, low: Array, high: Array) -> float:
        return float(sum(self.masses) * self.g * (high[2] + self.reach))

    # ------------------------------------------------------------------ search helpers
    def perturb(self, x: Array, sigma: float, rng: np.random.Generator) -> Array:
        reach = max(self.reach, 1e-3)
        y = se3_perturb(x, sigma, rng, reach)
        lim = np.asarray(self.limits, float)
        y[7:] = np.clip(y[7:] + rng.normal(size=len(y) - 7) * sigma / reach, -lim, lim)
        return y

    def seed_paths(self, x0: Array, goal: Array, low: Array, high: Array) -> Iterator[Array]:
        yield from lift_paths(x0, goal, 2, float(high[2]))

    def frozen(self, x: Array) -> tuple[RigidBody, Array]:
        """The chain's shape at ``x`` frozen into a rigid body, and the base in its frame.

        The body (:class:`~sfx.objects.rigid.RigidBody`) is made of the links' capsules in
        a frame at the chain's centre of mass, oriented as the base link; its mass is the
        chain's. Returns it with the base's position in that frame (m). A rigid motion of
        the body is a motion of the chain with its joints held (:meth:`unfreeze`), and
        the two energies differ by the constant elastic energy of ``x``'s joints.
        """
        from sfx.geometry import Pose
        from sfx.objects.rigid import RigidBody

        x = np.asarray(x, dtype=float)
        verts = self.kinematics(x)[2][0]
        masses = np.asarray(self.masses, dtype=float)
        com = masses @ (0.5 * (verts[1:] + verts[:-1])) / masses.sum()
        q_inv = x[3:7] * np.array([-1.0, -1.0, -1.0, 1.0])
        to_body = Pose(tuple(-quat_rotate(q_inv, com)), tuple(q_inv))
        shapes = [replace(s, pose=to_body.compose(s.pose)) for link in self.shapes_at(x)
                  for s in link]
        body = RigidBody(tuple(shapes), mass=float(masses.sum()), g=self.g)
        return body, quat_rotate(q_inv, x[:3] - com)

    def unfreeze(self, x: Array, offset: Array, poses: Array) -> Array:
        """Chain states (n, dim) of the frozen body's poses (n, 7) (:meth:`frozen` of
        ``x``, base ``offset`` in the body frame): ``x``'s joints, the base at
        ``p + R(q) offset`` with the body's orientation q."""
        poses = np.atleast_2d(np.asarray(poses, dtype=float))
        base = poses[:, :3] + quat_rotate(poses[:, 3:7], np.asarray(offset, dtype=float))
        joints = np.broadcast_to(np.asarray(x, dtype=float)[7:], (len(poses), self.n_joints))
        return np.concatenate([base, poses[:, 3:7], joints], axis=1)

    def part_poses(self, x: Array) -> Array:
        pos, quat = self.link_frames(x)
        return np.concatenate([pos, quat], axis=-1)

    def axis_vertices(self, x: Array) -> Array:
        return self.kinematics(x)[2]

    def geometry(self) -> RigidParts:
        return RigidParts(tuple(tuple(s) for s in self.link_shapes()), self.part_poses,
                          axes=self.axis_vertices, radius=float(self.radius),
                          kinematics=(self._lengths, self._axis))  # type: ignore[attr-defined]

    def shapes_at(self, x: Array) -> list[list[Shape]]:
        from sfx.geometry import Pose

        pos, quat = self.link_frames(x)
        out: list[list[Shape]] = []
        for j, shapes in enumerate(self.link_shapes()):
            pose = Pose(tuple(pos[0, j]), tuple(quat[0, j]))
            out.append([replace(s, pose=pose.compose(s.pose)) for s in shapes])
        return out

    def reference_point(self, x: Array) -> Array:
        return np.atleast_2d(np.asarray(x, dtype=float))[:, :3]

    def compiled_energy(self) -> CompiledEnergy:
        from sfx.objects.kernels import chain_energy_one

        arrays: tuple[Any, ...] = (self._lengths, self._axis, self._masses,  # type: ignore[attr-defined]
                                   self._k, np.array([float(self.g)]))  # type: ignore[attr-defined]
        return CompiledEnergy(chain_energy_one, arrays)
