"""A star of arms on a central body (a starfish): a branched chain of links (Eq. 1).

``x = [px, py, pz, qx, qy, qz, qw, a_11, ..., a_1m, a_21, ..., a_nm]``: the body's pose
(m, unit xyzw quaternion) and, per arm k (n arms), the angles of its m revolute joints
(rad). Arm k leaves the body's centre in the body's x-y plane at azimuth 2 pi k / n: a
fixed spoke of length ``spoke`` (part of the body) to its root, then links of
``lengths`` (m) turned about the arm's local y axis (bending out of the body's plane,
joint angles summed along the arm). Capsules of ``radii`` (spoke, then each link, m)
along the polylines make the shape; the centre of mass of the body is its centre, that of
a link its midpoint: E = g (m_body z_c + sum m_j z_j) + sum 1/2 k a^2 (J).

The paper models its starfish "by kinematic links" (16 DoF, gravity only): five arms of
two links on a body, 6 + 10 = 16 DoF. The serial :class:`sfx.objects.Chain` cannot hold
the branches, so this is a model of its own; its kinematics are compiled
(:mod:`sfx.objects.star_kernels`), :meth:`Star.polylines_numpy` is the numpy twin.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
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

__all__ = ["Star"]

Z_TO_X = (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5))
"""Quaternion turning a capsule's axis (local z) onto the local x axis."""


@dataclass(frozen=True)
class Star:
    """A star of ``n_arms`` arms (module docstring): lengths, radii in m, masses in kg,
    torsion stiffness in N m/rad (0: gravity only), symmetric joint limits +-``limits``
    in rad (one per link of an arm), g in m/s^2.

    ``escapes``: optional scenario-supplied scripted escapes ``escapes(x0)`` (waypoint
    arrays from x0 into the goal region), yielded first by :meth:`seed_paths` (each with
    the goal state appended); :mod:`sfx.seeds` certifies them like every seed.
    """

    n_arms: int
    spoke: float
    lengths: tuple[float, ...]
    radii: tuple[float, ...]
    body_mass: float
    link_masses: tuple[float, ...]
    limits: tuple[float, ...]
    stiffness: float = 0.0
    g: float = 9.81
    escapes: Callable[[Array], Sequence[Array]] | None = field(default=None, compare=False,
                                                               repr=False)

    edge_max_at_endpoints = False  # link heights vary non-convexly with orientation
    deformable = True
    linear_energy = None

    def __post_init__(self) -> None:
        m = len(self.lengths)
        if not (isinstance(self.n_arms, int) and self.n_arms >= 1 and m >= 1):
            raise ValueError(f"Star.n_arms = {self.n_arms!r}, lengths = {self.lengths!r}: "
                             "at least one arm of at least one link")
        for name, val, want in (("radii", self.radii, m + 1), ("link_masses",
                                 self.link_masses, m), ("limits", self.limits, m)):
            if len(val) != want:
                raise ValueError(f"Star.{name} has {len(val)} entries: expected {want}")
        if not (self.spoke > 0 and all(v > 0 for v in (*self.lengths, *self.radii))):
            raise ValueError("Star.spoke, lengths, radii: must be positive lengths in m")
        if self.body_mass < 0 or any(v < 0 for v in self.link_masses) or self.stiffness < 0:
            raise ValueError("Star masses and stiffness: must be >= 0")
        names = POSE_NAMES + tuple(f"a{k}_{j}" for k in range(self.n_arms) for j in range(m))
        cache = {
            "_space": CSpace((self.n_arms * m,), True, 2, names),
            "_phis": 2.0 * np.pi * np.arange(self.n_arms) / self.n_arms,
            "_lengths": np.asarray(self.lengths, float),
            "_mlinks": np.asarray(self.link_masses, float),
            "_lim": np.tile(np.asarray(self.limits, float), self.n_arms),
        }
        for k, v in cache.items():
            object.__setattr__(self, k, v)

    # ------------------------------------------------------------------ layout
    @property
    def space(self) -> CSpace:
        return self._space  # type: ignore[attr-defined, no-any-return]

    @property
    def n_links(self) -> int:
        """Links per arm."""
        return len(self.lengths)

    @property
    def n_joints(self) -> int:
        return self.n_arms * self.n_links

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
    def energy_terms(self) -> tuple[bool, bool]:
        return (True, self.stiffness > 0)

    @property
    def mass(self) -> float:
        return float(self.body_mass + self.n_arms * sum(self.link_masses))

    @property
    def reach(self) -> float:
        """Radius (m) of a sphere about the centre that holds the whole star."""
        return float(self.spoke + sum(self.lengths) + max(self.radii))

    @property
    def polyline_radii(self) -> Array:
        """Radius of each segment of an arm's polyline: spoke, then links (m)."""
        return np.asarray(self.radii, dtype=float)

    @property
    def joint_limits(self) -> Array:
        """+- limit of every joint, arm by arm (rad)."""
        return self._lim  # type: ignore[attr-defined, no-any-return]

    # ------------------------------------------------------------------ kinematics
    def polylines(self, x: Array) -> Array:
        """Arm polylines (N, n_arms, n_links + 2, 3): centre, root, joints, tip (m)."""
        from sfx.objects.star_kernels import star_polylines

        flat = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1, self.dim))
        out: Array = star_polylines(flat, self._phis, float(self.spoke),  # type: ignore[attr-defined]
                                    self._lengths)  # type: ignore[attr-defined]
        return out

    def polylines_numpy(self, x: Array) -> Array:
        """:meth:`polylines` in numpy (the reference of the compiled kernel)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        n, m = len(x), self.n_links
        out = np.empty((n, self.n_arms, m + 2, 3))
        for k, phi in enumerate(self._phis):  # type: ignore[attr-defined]
            qk = quat_mul(x[:, 3:7], axis_angle_quat(np.array([0.0, 0.0, 1.0]),
                                                      np.full(n, phi)))
            out[:, k, 0] = x[:, :3]
            p = x[:, :3] + quat_rotate(qk, np.array([self.spoke, 0.0, 0.0]))
            out[:, k, 1] = p
            beta = np.zeros(n)
            for j in range(m):
                beta = beta + x[:, 7 + k * m + j]
                qj = quat_mul(qk, axis_angle_quat(np.array([0.0, 1.0, 0.0]), beta))
                p = p + quat_rotate(qj, np.array([self.lengths[j], 0.0, 0.0]))
                out[:, k, j + 2] = p
        return out

    def link_frames(self, x: Array) -> tuple[Array, Array]:
        """Part poses: position (N, 1 + n_joints, 3) and xyzw quaternion (N, 1 + n_joints,
        4); part 0 is the body (its centre and orientation), part 1 + k m + j link j of
        arm k (its proximal joint and orientation)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        v = self.polylines(x)
        n, m = len(x), self.n_links
        pos = np.empty((n, 1 + self.n_joints, 3))
        quat = np.empty((n, 1 + self.n_joints, 4))
        pos[:, 0], quat[:, 0] = x[:, :3], x[:, 3:7] / np.linalg.norm(x[:, 3:7], axis=1,
                                                                      keepdims=True)
        for k, phi in enumerate(self._phis):  # type: ignore[attr-defined]
            qk = quat_mul(quat[:, 0], axis_angle_quat(np.array([0.0, 0.0, 1.0]),
                                                       np.full(n, phi)))
            beta = np.zeros(n)
            for j in range(m):
                beta = beta + x[:, 7 + k * m + j]
                i = 1 + k * m + j
                pos[:, i] = v[:, k, j + 1]
                quat[:, i] = quat_mul(qk, axis_angle_quat(np.array([0.0, 1.0, 0.0]), beta))
        return pos, quat

    def part_poses(self, x: Array) -> Array:
        pos, quat = self.link_frames(x)
        return np.concatenate([pos, quat], axis=-1)

    def part_shapes(self) -> list[list[Capsule]]:
        """The body (a spoke capsule per arm, in the body frame) and one capsule per link
        along its local x axis from its joint."""
        from sfx.geometry import Capsule, Pose

        body = []
        for phi in self._phis:  # type: ignore[attr-defined]
            c, s = math.cos(phi), math.sin(phi)
            yaw = (0.0, 0.0, math.sin(0.5 * phi), math.cos(0.5 * phi))
            q = tuple(float(v) for v in quat_mul(np.asarray(yaw), np.asarray(Z_TO_X)))
            body.append(Capsule(self.radii[0], self.spoke,
                                pose=Pose((0.5 * self.spoke * c, 0.5 * self.spoke * s, 0.0),
                                          q)))  # type: ignore[arg-type]
        out = [body]
        for _ in range(self.n_arms):
            for j, length in enumerate(self.lengths):
                out.append([Capsule(self.radii[j + 1], length,
                                    pose=Pose((0.5 * length, 0.0, 0.0), Z_TO_X))])
        return out

    # ------------------------------------------------------------------ energy, motion
    def energy(self, x: Array) -> Array:
        x = np.asarray(x, dtype=float)
        if x.ndim == 1 and self.stiffness == 0:  # the planners' hot path: compiled
            ce = self.__dict__.get("_ce") or self.compiled_energy()
            object.__setattr__(self, "_ce", ce)
            return np.float64(ce.energy(np.ascontiguousarray(x), *ce.arrays))  # type: ignore[return-value]
        v = self.polylines(x)
        mid = 0.5 * (v[:, :, 1:-1, 2] + v[:, :, 2:, 2])  # (N, arms, links)
        e = self.g * (self.body_mass * v[:, 0, 0, 2] + (mid @ self._mlinks).sum(axis=1))  # type: ignore[attr-defined]
        if self.stiffness > 0:
            a = x.reshape(-1, self.dim)[:, 7:]
            e = e + 0.5 * self.stiffness * np.sum(a * a, axis=1)
        out: Array = e.reshape(x.shape[:-1])
        return out

    def interpolate(self, a: Array, b: Array, t: Array) -> Array:
        tt = np.asarray(t, dtype=float)
        return np.concatenate([a[:3] + tt[:, None] * (b[:3] - a[:3]), slerp(a[3:7], b[3:7], tt),
                               a[7:] + tt[:, None] * (b[7:] - a[7:])], axis=1)

    def displacement(self, a: Array, b: Array) -> float:
        """Bound on how far any point of the star moves along the edge a-b (m)."""
        beyond = np.cumsum(np.asarray(self.lengths)[::-1])[::-1] + max(self.radii)
        d = np.linalg.norm(b[:3] - a[:3]) + self.reach * quat_angle(a[3:7], b[3:7])
        da = np.abs(b[7:] - a[7:]).reshape(self.n_arms, self.n_links)
        return float(d + np.max(da @ beyond))

    @property
    def metric(self) -> DisplacementMetric:
        """:meth:`displacement` as a :class:`DisplacementMetric`: |dp| + reach * angle +
        sum over every joint of (its lever arm, m/rad) |da|. The sum over the arms bounds
        :meth:`displacement`'s maximum over the arms from above (equal when one arm
        moves), so a step in it still moves no point further than the step."""
        beyond = np.cumsum(np.asarray(self.lengths)[::-1])[::-1] + max(self.radii)
        return DisplacementMetric(1, 3, rotation_reach=float(self.reach),
                                  weights=(0.0,) * 7 + tuple(float(w) for w in
                                                             np.tile(beyond, self.n_arms)))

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
            [rng.uniform(low, high), random_quaternions(rng, 1)[0], np.zeros(self.n_joints)])

    def goal_energy_sup(self, low: Array, high: Array) -> float:
        return float(self.mass * self.g * (high[2] + self.reach))

    # ------------------------------------------------------------------ search helpers
    def perturb(self, x: Array, sigma: float, rng: np.random.Generator) -> Array:
        y = se3_perturb(x, sigma, rng, self.reach)
        lim = self.joint_limits
        y[7:] = np.clip(y[7:] + rng.normal(size=len(y) - 7) * sigma / self.reach, -lim, lim)
        return y

    def translated(self, x: Array, shift: Array) -> Array:
        """``x`` moved by ``shift`` (3,) (m)."""
        y = np.array(x, dtype=float)
        y[..., :3] += np.asarray(shift, float)
        return y

    def seed_paths(self, x0: Array, goal: Array, low: Array, high: Array) -> Iterator[Array]:
        """The scripted escapes, each then to the goal state, if given; otherwise lift
        straight up, across above the goal and down into it (:func:`lift_paths`)."""
        scripted = list(self.escapes(x0)) if self.escapes is not None else []
        for path in scripted:
            yield np.vstack([path, goal[None]])
        if not scripted:
            yield from lift_paths(x0, goal, 2, float(high[2]))

    # ------------------------------------------------------------------ shapes
    def geometry(self) -> RigidParts:
        return RigidParts(tuple(tuple(s) for s in self.part_shapes()), self.part_poses)

    def shapes_at(self, x: Array) -> list[list[Shape]]:
        from sfx.geometry import Pose

        pos, quat = self.link_frames(x)
        out: list[list[Shape]] = []
        for j, shapes in enumerate(self.part_shapes()):
            pose = Pose(tuple(pos[0, j]), tuple(quat[0, j]))
            out.append([replace(s, pose=pose.compose(s.pose)) for s in shapes])
        return out

    def reference_point(self, x: Array) -> Array:
        return np.atleast_2d(np.asarray(x, dtype=float))[:, :3]

    def compiled_energy(self) -> CompiledEnergy:
        """The gravity term compiled (joints' springs, if any, added by :meth:`energy`)."""
        from sfx.objects.star_kernels import star_energy_one

        arrays: tuple[Any, ...] = (self._phis, float(self.spoke), self._lengths,  # type: ignore[attr-defined]
                                   float(self.body_mass), self._mlinks, float(self.g))  # type: ignore[attr-defined]
        if self.stiffness > 0:
            raise NotImplementedError("Star.compiled_energy: gravity only (stiffness = 0)")
        return CompiledEnergy(star_energy_one, arrays)
