"""Fixtured object models and their potential energies (Sec. III, Eq. 1 and 2).

Conventions, in one place:

- SI units: metres, kilograms, joules, seconds; stiffness in N/m (springs) or N·m/rad
  (torsion springs).
- Gravity acts along ``-up`` where ``up`` is the last position axis: ``y`` in 2D, ``z`` in
  3D.
- Quaternions are stored ``[qx, qy, qz, qw]`` (pybullet's order), unit norm.
- A configuration is a flat float vector; every energy takes an array of shape
  ``(..., dim)`` and returns shape ``(...)``.

Each model also says how the energy behaves along a straight edge in its C-space
(``edge_max_at_endpoints``): when the energy along the interpolation is convex or linear
its maximum is attained at an end point, so an edge's maximum energy is exact from its two
end points; otherwise it is taken over the states at the motion-checking resolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sfx.geometry import Shape, bounding_radius
from sfx.kernels import band_energy

G = 9.81
"""Standard gravity used by the 3D scenarios, m/s^2."""


# ----------------------------------------------------------------------------- quaternions


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions ``[x, y, z, w]`` (broadcasting)."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v`` (..., 3) by unit quaternions ``q`` (..., 4)."""
    u = q[..., :3]
    w = q[..., 3:4]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def quat_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation angle (rad) between unit quaternions ``a`` and ``b``."""
    d = np.abs(np.sum(a * b, axis=-1))
    return 2.0 * np.arccos(np.clip(d, 0.0, 1.0))


def slerp(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Spherical linear interpolation on the shorter arc, as OMPL's SO(3) space does.

    Parameters
    ----------
    a, b : unit quaternions, shape (4,).
    t : interpolation parameters in [0, 1], shape (n,).

    Returns
    -------
    np.ndarray, shape (n, 4)
    """
    t = np.asarray(t, dtype=float)[:, None]
    d = float(np.dot(a, b))
    if d < 0.0:
        b, d = -b, -d
    if d > 1.0 - 1e-12:
        q = (1.0 - t) * a + t * b
        return q / np.linalg.norm(q, axis=1, keepdims=True)
    theta = math.acos(d)
    s = math.sin(theta)
    return (np.sin((1.0 - t) * theta) * a + np.sin(t * theta) * b) / s


def axis_angle_quat(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Quaternions of rotations by ``angle`` (...,) about a fixed unit ``axis`` (3,)."""
    half = 0.5 * np.asarray(angle, dtype=float)
    s = np.sin(half)[..., None]
    return np.concatenate([s * np.asarray(axis, dtype=float), np.cos(half)[..., None]], axis=-1)


def random_quaternions(rng: np.random.Generator, n: int) -> np.ndarray:
    """Uniformly distributed unit quaternions (Shoemake), shape (n, 4)."""
    u1, u2, u3 = rng.random((3, n))
    a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
    return np.stack(
        [
            a * np.sin(2 * np.pi * u2),
            a * np.cos(2 * np.pi * u2),
            b * np.sin(2 * np.pi * u3),
            b * np.cos(2 * np.pi * u3),
        ],
        axis=1,
    )


# ----------------------------------------------------------------------------- models


@dataclass(frozen=True)
class PointMass:
    """A point mass in the plane or in space: E = m g x_up.

    The 2D benchmark of the appendix uses ``dim=2`` with ``m g = 1``.
    """

    dim: int = 2
    mass: float = 1.0
    g: float = 1.0
    kind: str = field(default="point", init=False)

    @property
    def n_dof(self) -> int:
        return self.dim

    @property
    def coordinate_names(self) -> list[str]:
        return ["x", "y", "z"][: self.dim]

    @property
    def bounded_indices(self) -> np.ndarray:
        return np.arange(self.dim)

    edge_max_at_endpoints = True  # E is linear along a straight edge

    def energy(self, x: np.ndarray) -> np.ndarray:
        return self.mass * self.g * np.asarray(x)[..., self.dim - 1]

    def interpolate(self, a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)[:, None]
        return a + t * (b - a)

    def displacement(self, a: np.ndarray, b: np.ndarray) -> float:
        """Largest distance any point of the object moves along the edge a-b (m)."""
        return float(np.linalg.norm(b - a))

    def anchors(self, x: np.ndarray) -> np.ndarray:
        """Points that must lie in the goal box, shape (..., k, dim)."""
        return np.asarray(x)[..., None, :]

    def goal_residual(self, x: np.ndarray) -> np.ndarray:
        return np.zeros(np.shape(x)[:-1])

    def sample_goal(self, rng: np.random.Generator, low: np.ndarray, high: np.ndarray):
        return rng.uniform(low, high)

    def goal_energy_sup(self, low: np.ndarray, high: np.ndarray) -> float:
        return float(self.mass * self.g * high[self.dim - 1])


@dataclass(frozen=True)
class RigidBody:
    """A rigid body in SE(3): ``x = [px, py, pz, qx, qy, qz, qw]``; E = m g z_com.

    The reference point of the pose is the centre of mass; ``shapes`` are expressed in
    that frame.
    """

    shapes: tuple[Shape, ...]
    mass: float = 1.0
    g: float = G
    kind: str = field(default="rigid", init=False)

    n_dof = 6
    coordinate_names = ["x", "y", "z", "qx", "qy", "qz", "qw"]
    bounded_indices = np.arange(3)
    edge_max_at_endpoints = True  # z_com is linear in t (positions interpolate linearly)

    def __post_init__(self) -> None:
        # cached: displacement() needs it on every edge of the planners' hot path
        object.__setattr__(self, "_radius", bounding_radius(list(self.shapes)))

    @property
    def dim(self) -> int:
        return 7

    @property
    def radius(self) -> float:
        return self._radius

    def energy(self, x: np.ndarray) -> np.ndarray:
        return self.mass * self.g * np.asarray(x)[..., 2]

    def interpolate(self, a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        pos = a[:3] + t[:, None] * (b[:3] - a[:3])
        return np.concatenate([pos, slerp(a[3:], b[3:], t)], axis=1)

    def displacement(self, a: np.ndarray, b: np.ndarray) -> float:
        """Bound on the distance any point of the body moves: |dp| + R * angle."""
        return float(np.linalg.norm(b[:3] - a[:3]) + self.radius * quat_angle(a[3:], b[3:]))

    def anchors(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x)[..., None, :3]

    def goal_residual(self, x: np.ndarray) -> np.ndarray:
        return np.zeros(np.shape(x)[:-1])

    def sample_goal(self, rng: np.random.Generator, low: np.ndarray, high: np.ndarray):
        return np.concatenate([rng.uniform(low, high), random_quaternions(rng, 1)[0]])

    def goal_energy_sup(self, low: np.ndarray, high: np.ndarray) -> float:
        return float(self.mass * self.g * high[2])


@dataclass(frozen=True)
class Chain:
    """An articulated chain: SE(3) base link + ``n_j`` revolute joints (Eq. 1).

    ``x = [px, py, pz, qx, qy, qz, qw, a_1, ..., a_nj]``. Link 0 (the base) is centred at
    the base pose and spans ``[-l_0/2, l_0/2]`` along its local x axis; joint ``j`` sits at
    the distal end of link ``j-1`` and turns link ``j`` about ``joint_axis`` (local frame);
    link ``j`` spans ``[0, l_j]`` along its own x axis. Each link's centre of mass is its
    midpoint. E = sum m_i g z_i + sum 1/2 k_j a_j^2.
    """

    lengths: tuple[float, ...]
    radius: float
    masses: tuple[float, ...]
    stiffness: tuple[float, ...]
    limits: tuple[float, ...]
    joint_axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    g: float = G
    kind: str = field(default="chain", init=False)

    edge_max_at_endpoints = False  # link heights vary non-convexly with orientation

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
        return RigidBody.coordinate_names + [f"a{j + 1}" for j in range(self.n_joints)]

    @property
    def bounded_indices(self) -> np.ndarray:
        return np.r_[0:3, 7 : self.dim]

    @property
    def reach(self) -> float:
        """Radius of a sphere about the base centre that contains the whole chain."""
        return 0.5 * self.lengths[0] + sum(self.lengths[1:]) + self.radius

    def link_frames(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Forward kinematics: link origins (N, n_links, 3) and orientations (N, n_links, 4).

        The origin of link 0 is its centre; of link j > 0 its proximal joint.
        """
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

    def link_centres(self, x: np.ndarray) -> np.ndarray:
        pos, quat = self.link_frames(x)
        off = np.zeros((self.n_links, 3))
        off[1:, 0] = 0.5 * np.asarray(self.lengths[1:])
        return pos + quat_rotate(quat, np.broadcast_to(off, pos.shape))

    def energy(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        shape = x.shape[:-1]
        flat = x.reshape(-1, self.dim)
        z = self.link_centres(flat)[..., 2]
        e_g = self.g * z @ np.asarray(self.masses)
        a = flat[:, 7:]
        e_e = 0.5 * (a * a) @ np.asarray(self.stiffness)
        return (e_g + e_e).reshape(shape)

    def interpolate(self, a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        base = RigidBody.interpolate(self, a[:7], b[:7], t)  # type: ignore[arg-type]
        joints = a[7:] + t[:, None] * (b[7:] - a[7:])
        return np.concatenate([base, joints], axis=1)

    def displacement(self, a: np.ndarray, b: np.ndarray) -> float:
        """Bound on how far any point of the chain moves along the edge a-b."""
        lengths = np.asarray(self.lengths)
        # distance from joint j to the chain's far end, for j = 1..n_j
        beyond = np.cumsum(lengths[::-1])[::-1][1:] + self.radius
        d = np.linalg.norm(b[:3] - a[:3]) + self.reach * quat_angle(a[3:7], b[3:7])
        return float(d + np.sum(np.abs(b[7:] - a[7:]) * beyond))

    def anchors(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x)[..., None, :3]

    def goal_residual(self, x: np.ndarray) -> np.ndarray:
        """Joints at rest: the goal asks for all joint angles at zero."""
        return np.linalg.norm(np.asarray(x)[..., 7:], axis=-1)

    def sample_goal(self, rng: np.random.Generator, low: np.ndarray, high: np.ndarray):
        return np.concatenate(
            [rng.uniform(low, high), random_quaternions(rng, 1)[0], np.zeros(self.n_joints)]
        )

    def goal_energy_sup(self, low: np.ndarray, high: np.ndarray) -> float:
        return float(sum(self.masses) * self.g * (high[2] + self.reach))


@dataclass(frozen=True)
class Band:
    """An elastic band of ``n_points`` free key points in R^3 with tension-only springs (Eq. 2).

    Closed loop: springs join consecutive points and the last to the first (``n_points``
    springs). Open band: ``fixed_start`` and ``fixed_end`` are joined to the first and
    last free points (``n_points + 1`` springs), as the mask strap.
    E_b = sum 1/2 k_i max(|r_i - r_{i-1}| - L_i, 0)^2. Mass is not modelled.

    Along a straight edge every spring vector is affine in t, its length convex, and so
    is max(len - L, 0)^2: the energy is convex along an edge and its maximum is at an
    end point.

    ``goal_energy``: goal states have E <= goal_energy (default 0: the band relaxed); an
    open band whose fixed ends are far apart can never relax and needs a positive value.
    """

    n_points: int
    stiffness: tuple[float, ...] | float
    rest_lengths: tuple[float, ...] | float
    closed: bool = True
    fixed_start: tuple[float, float, float] | None = None
    fixed_end: tuple[float, float, float] | None = None
    goal_energy: float = 0.0
    kind: str = field(default="band", init=False)

    edge_max_at_endpoints = True

    def __post_init__(self) -> None:
        if self.n_points < (3 if self.closed else 1):
            raise ValueError(
                f"Band.n_points = {self.n_points}: a closed band needs >= 3, an open one >= 1"
            )
        if not self.closed and (self.fixed_start is None or self.fixed_end is None):
            raise ValueError("Band.fixed_start/fixed_end = None: an open band needs both")
        for name in ("stiffness", "rest_lengths"):
            try:
                v = np.broadcast_to(np.asarray(getattr(self, name), dtype=float),
                                    (self.n_springs,))
            except ValueError:
                raise ValueError(
                    f"Band.{name} = {getattr(self, name)!r}: one value or {self.n_springs}"
                ) from None
            if np.any(v < 0) or not np.all(np.isfinite(v)):
                raise ValueError(f"Band.{name} = {getattr(self, name)!r}: must be finite, >= 0")
            # cached arrays for the hot path (the dataclass is frozen)
            object.__setattr__(self, "_k" if name == "stiffness" else "_rest", v.copy())
        if not self.closed:
            object.__setattr__(self, "_ends", np.array([self.fixed_start, self.fixed_end], float))

    @property
    def n_springs(self) -> int:
        return self.n_points if self.closed else self.n_points + 1

    @property
    def dim(self) -> int:
        return 3 * self.n_points

    @property
    def n_dof(self) -> int:
        return self.dim

    @property
    def coordinate_names(self) -> list[str]:
        return [f"{c}{i}" for i in range(self.n_points) for c in "xyz"]

    @property
    def bounded_indices(self) -> np.ndarray:
        return np.arange(self.dim)

    @property
    def k(self) -> np.ndarray:
        return self._k

    @property
    def rest(self) -> np.ndarray:
        return self._rest

    def points(self, x: np.ndarray) -> np.ndarray:
        """All key points in chain order, fixed end points included: (..., m, 3)."""
        x = np.asarray(x, dtype=float)
        p = x.reshape(*x.shape[:-1], self.n_points, 3)
        if self.closed:
            return p
        if p.ndim == 2:
            return np.concatenate([self._ends[:1], p, self._ends[1:]])
        out = np.empty((*p.shape[:-2], self.n_points + 2, 3))
        out[..., 0, :] = self._ends[0]
        out[..., 1:-1, :] = p
        out[..., -1, :] = self._ends[1]
        return out

    def spring_lengths(self, x: np.ndarray) -> np.ndarray:
        p = self.points(x)
        d = np.roll(p, 1, axis=-2) - p if self.closed else p[..., 1:, :] - p[..., :-1, :]
        return np.sqrt(np.einsum("...i,...i->...", d, d))

    def energy(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:  # the planners' hot path: one configuration, compiled
            return band_energy(self.points(x), self.closed, self._k, self._rest)
        stretch = np.maximum(self.spring_lengths(x) - self._rest, 0.0)
        return 0.5 * (stretch * stretch) @ self._k

    def interpolate(self, a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)[:, None]
        return a + t * (b - a)

    def displacement(self, a: np.ndarray, b: np.ndarray) -> float:
        return float(np.max(np.linalg.norm((b - a).reshape(-1, 3), axis=1)))

    def anchors(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x).reshape(*np.shape(x)[:-1], self.n_points, 3)

    def goal_residual(self, x: np.ndarray) -> np.ndarray:
        """Band relaxed (E <= goal_energy; 0: every spring at most its rest length)."""
        return np.maximum(self.energy(x) - self.goal_energy, 0.0)

    def sample_goal(self, rng: np.random.Generator, low: np.ndarray, high: np.ndarray):
        """A relaxed band with every free point in the box.

        Closed band: a regular polygon with sides below the rest length in a random
        plane. Open band: points drawn uniformly in the box until the band is relaxed
        (the scenario's goal box must lie where that is possible).
        """
        low, high = np.asarray(low, float), np.asarray(high, float)
        if not self.closed:
            for _ in range(10_000):
                x = rng.uniform(low, high, size=(self.n_points, 3)).reshape(-1)
                if self.energy(x) <= self.goal_energy:
                    return x
            raise ValueError(
                f"goal box {low.tolist()}..{high.tolist()} holds no relaxed open band: "
                "move it within reach of the fixed end points"
            )
        side = 0.9 * float(np.min(self.rest))
        rho = side / (2.0 * math.sin(math.pi / self.n_points))
        rho = min(rho, 0.45 * float(np.min(high - low)))
        centre = rng.uniform(low + rho, high - rho)
        u, v = np.linalg.qr(rng.normal(size=(3, 3)))[0][:, :2].T
        phi = 2 * np.pi * np.arange(self.n_points) / self.n_points + rng.uniform(0, 2 * np.pi)
        pts = centre + rho * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v)
        return pts.reshape(-1)

    def goal_energy_sup(self, low: np.ndarray, high: np.ndarray) -> float:
        return float(self.goal_energy)


ObjectModel = PointMass | RigidBody | Chain | Band
