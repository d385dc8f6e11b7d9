"""A rigid body in the plane with elastic arms on revolute joints (Eq. 1 in a 2D workspace).

``x = [px, py, theta, a_1, ..., a_n]``: the base's origin (m) and heading (rad) in the
workspace plane, then one joint angle per arm (rad). Arm ``j`` is a rigid part hinged to
the base at ``pivot`` (base frame, m); at ``a_j = 0`` its frame is the base's frame moved
to the pivot, and ``a_j`` turns it about the plane's normal. A torsion spring of stiffness
``k_j`` (N m/rad) sits at each joint, so

    E(x) = m g py + sum_j 1/2 k_j a_j^2                                   (J, Eq. 1)

with the base's mass ``m`` (kg, at its origin) and gravity ``g`` (m/s^2) along ``-y``
(``g = 0``: elastic energy only, as the paper's snap lock). Joint ``j`` lives in its
limits ``[lo_j, hi_j]``, which are also the C-space bounds of ``a_j``.

Every part is a union of convex polygons (vertices counter-clockwise, m). The collision
backends see them as prisms of ``depth`` m about the plane z = 0
(:meth:`PlanarBody.geometry`, :class:`~sfx.objects.base.RigidParts`: one part per
polygon, posed by a rotation about z with the base or its arm);
:mod:`sfx.collision.planar` tests the polygons exactly in the plane, pybullet tests the
prisms against extruded obstacles. One prism per pybullet body: pybullet 3.2.7 applies a
mesh's collision margin (``changeDynamics``) to a body's base only, and a mesh in a fixed
link keeps Bullet's default of 1 mm (measured).

Nothing here knows about a particular mechanism: the C-space (one real block, bounded),
the goal (anchor ``(px, py)`` in a box, any heading, joints at rest), the seed motions
(deflect the joints towards their limits, translate along the axes, then turn into the
goal) and the refinement moves all follow from the polygons, pivots, stiffnesses and
limits.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from sfx.objects.base import Array, CompiledEnergy, CSpace, DisplacementMetric, RigidParts

if TYPE_CHECKING:
    from sfx.geometry import Mesh, Shape

__all__ = ["SEED_FRACTIONS", "PlanarArm", "PlanarBody", "polygon_width", "prism"]

SEED_FRACTIONS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
"""Seed motions hold the joints at these fractions of the way to a joint limit."""


def _polygons(value: Sequence[object], who: str) -> tuple[Array, ...]:
    """Validate convex counter-clockwise polygons (k >= 3 vertices each, m)."""
    out = []
    for i, p in enumerate(value):
        a = np.array(p, dtype=float)
        if a.ndim != 2 or a.shape[1] != 2 or len(a) < 3 or not np.all(np.isfinite(a)):
            raise ValueError(f"{who}[{i}] with shape {a.shape}: a finite (k, 2) array, k >= 3")
        d = np.roll(a, -1, axis=0) - a
        cross = d[:, 0] * np.roll(d, -1, axis=0)[:, 1] - d[:, 1] * np.roll(d, -1, axis=0)[:, 0]
        if not np.all(cross > 0):
            raise ValueError(f"{who}[{i}] = {a.tolist()}: a convex polygon, vertices "
                             "counter-clockwise, no three in a line")
        a.setflags(write=False)
        out.append(a)
    if not out:
        raise ValueError(f"{who} is empty: at least one polygon")
    return tuple(out)


def polygon_width(poly: Array) -> float:
    """Minimal width (m) of a convex polygon: its least extent across an edge normal."""
    p = np.asarray(poly, float)
    d = np.roll(p, -1, axis=0) - p
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.linalg.norm(d, axis=1)[:, None]
    proj = p @ n.T
    return float((proj.max(0) - proj.min(0)).min())


def prism(poly: Array, depth: float, pose: object | None = None) -> Mesh:
    """The convex polygon ``poly`` (k, 2) extruded to a prism z in [-depth/2, depth/2]
    (m), triangulated with outward faces (pictures) at ``pose`` (a :class:`Pose`)."""
    from sfx.geometry import Mesh, Pose

    p = np.asarray(poly, float)
    k = len(p)
    h = 0.5 * depth
    verts = np.vstack([np.c_[p, np.full(k, -h)], np.c_[p, np.full(k, h)]])
    faces = [[0, j + 1, j] for j in range(1, k - 1)]  # bottom, seen from below
    faces += [[k, k + j, k + j + 1] for j in range(1, k - 1)]  # top
    for j in range(k):
        i1 = (j + 1) % k
        faces += [[j, i1, k + i1], [j, k + i1, k + j]]
    return Mesh(verts, np.asarray(faces, dtype=np.int64),
                pose=pose if isinstance(pose, Pose) else Pose())


@dataclass(frozen=True, eq=False)
class PlanarArm:
    """An arm hinged to the base: ``polygons`` in its own frame (origin at the pivot, m),
    ``pivot`` in the base frame (m), torsion ``stiffness`` (N m/rad), joint ``limits``
    ``(lo, hi)`` (rad, lo < 0 < hi: the rest angle 0 lies inside)."""

    polygons: tuple[Array, ...]
    pivot: tuple[float, float]
    stiffness: float
    limits: tuple[float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "polygons", _polygons(self.polygons, "PlanarArm.polygons"))
        piv = tuple(float(v) for v in self.pivot)
        if len(piv) != 2 or not all(math.isfinite(v) for v in piv):
            raise ValueError(f"PlanarArm.pivot = {self.pivot!r}: two finite numbers (m)")
        object.__setattr__(self, "pivot", piv)
        if not (math.isfinite(self.stiffness) and self.stiffness >= 0):
            raise ValueError(f"PlanarArm.stiffness = {self.stiffness!r}: a number >= 0 (N m/rad)")
        lo, hi = (float(v) for v in self.limits)
        if not (-math.pi <= lo < 0.0 < hi <= math.pi):
            raise ValueError(f"PlanarArm.limits = {self.limits!r}: (lo, hi) with "
                             "-pi <= lo < 0 < hi <= pi (rad)")
        object.__setattr__(self, "limits", (lo, hi))

    @property
    def radius(self) -> float:
        """Largest distance of the arm's vertices from its pivot (m)."""
        return float(max(np.linalg.norm(p, axis=1).max() for p in self.polygons))


@dataclass(frozen=True, eq=False)
class PlanarBody:
    """A planar rigid base with elastic arms (module docstring): polygons in m, the base's
    ``mass`` in kg at its origin, ``g`` in m/s^2 along -y, ``depth`` the out-of-plane
    thickness of the prisms (m), headings sampled for the goal in ``[-pi, pi]`` rad."""

    base: tuple[Array, ...]
    arms: tuple[PlanarArm, ...] = ()
    mass: float = 0.0
    g: float = 0.0
    depth: float = 0.005
    names: tuple[str, ...] = field(default=())
    """Joint names (default ``a1, a2, ...``)."""

    edge_max_at_endpoints = True  # m g y is linear and 1/2 k a^2 convex along an edge

    def __post_init__(self) -> None:
        object.__setattr__(self, "base", _polygons(self.base, "PlanarBody.base"))
        object.__setattr__(self, "arms", tuple(self.arms))
        if not (math.isfinite(self.mass) and self.mass >= 0 and math.isfinite(self.g)
                and self.g >= 0):
            raise ValueError(f"PlanarBody.mass = {self.mass!r}, g = {self.g!r}: numbers >= 0")
        if not (math.isfinite(self.depth) and self.depth > 0):
            raise ValueError(f"PlanarBody.depth = {self.depth!r}: a positive thickness (m)")
        n = len(self.arms)
        joints = tuple(self.names) or tuple(f"a{j + 1}" for j in range(n))
        if len(joints) != n:
            raise ValueError(f"PlanarBody.names has {len(joints)} entries: expected {n}")
        r_base = max(float(np.linalg.norm(p, axis=1).max()) for p in self.base)
        r_arms = [float(np.hypot(*a.pivot)) + a.radius for a in self.arms]
        cache = {
            "_space": CSpace((3 + n,), False, 1, ("x", "y", "theta", *joints), workspace_dim=2),
            "_k": np.array([a.stiffness for a in self.arms], float),
            "_lo": np.array([a.limits[0] for a in self.arms], float),
            "_hi": np.array([a.limits[1] for a in self.arms], float),
            "_pivots": np.array([a.pivot for a in self.arms], float).reshape(n, 2),
            "_arm_radius": np.array([a.radius for a in self.arms], float),
            "_reach": max([r_base, *r_arms]),
            "_owner": np.array([0] * len(self.base)
                               + [j + 1 for j, a in enumerate(self.arms) for _ in a.polygons],
                               dtype=np.intp),
        }
        for key, v in cache.items():
            object.__setattr__(self, key, v)

    # ------------------------------------------------------------------ layout
    @property
    def space(self) -> CSpace:
        return self._space  # type: ignore[attr-defined, no-any-return]

    @property
    def dim(self) -> int:
        return 3 + len(self.arms)

    @property
    def n_dof(self) -> int:
        return self.dim

    @property
    def coordinate_names(self) -> list[str]:
        return list(self.space.names)

    @property
    def bounded_indices(self) -> NDArray[np.intp]:
        return self.space.bounded_indices

    @property
    def n_arms(self) -> int:
        return len(self.arms)

    @property
    def joint_limits(self) -> tuple[Array, Array]:
        """Lower and upper joint limits (rad), one entry per arm."""
        return self._lo, self._hi  # type: ignore[attr-defined]

    @property
    def reach(self) -> float:
        """Radius (m) about the base origin that holds the body at any joint angle."""
        return self._reach  # type: ignore[attr-defined, no-any-return]

    @property
    def linear_energy(self) -> tuple[int, float] | None:
        if self.n_arms and np.any(self._k > 0):  # type: ignore[attr-defined]
            return None
        return 1, self.mass * self.g

    @property
    def energy_terms(self) -> tuple[bool, bool]:
        return self.mass * self.g > 0, bool(np.any(self._k > 0))  # type: ignore[attr-defined]

    @property
    def deformable(self) -> bool:
        return self.n_arms > 0

    # ------------------------------------------------------------------ energy, motion
    def energy(self, x: Array) -> Array:
        """Eq. 1: m g y + sum 1/2 k_j a_j^2 (J) of configurations (..., dim)."""
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:  # one state: scalar arithmetic (the planners' hot path)
            e = self.mass * self.g * float(x[1])
            for j, arm in enumerate(self.arms):
                e += 0.5 * arm.stiffness * float(x[3 + j]) ** 2
            return np.float64(e)  # type: ignore[return-value]
        a = x[..., 3:]
        out: Array = self.mass * self.g * x[..., 1] + 0.5 * (a * a) @ self._k  # type: ignore[attr-defined]
        return out

    def interpolate(self, a: Array, b: Array, t: Array) -> Array:
        tt = np.asarray(t, dtype=float)[:, None]
        out: Array = a + tt * (b - a)
        return out

    def displacement(self, a: Array, b: Array) -> float:
        """Bound (m) on how far any point moves along the edge a-b: |dp| + reach |dtheta|
        + sum_j r_j |da_j| (r_j: the arm's radius about its pivot)."""
        d = np.abs(np.asarray(b, float) - np.asarray(a, float))
        return float(math.hypot(d[0], d[1]) + self.reach * d[2]
                     + d[3:] @ self._arm_radius)  # type: ignore[attr-defined]

    @property
    def metric(self) -> DisplacementMetric:
        """:meth:`displacement` as a :class:`DisplacementMetric` (the same value): the
        planar position (one group of 2), ``reach`` per rad of heading and each arm's
        radius per rad of its angle (m/rad)."""
        radii = self._arm_radius  # type: ignore[attr-defined]
        return DisplacementMetric(1, 2, weights=(0.0, 0.0, float(self.reach),
                                                 *(float(r) for r in radii)))

    # ------------------------------------------------------------------ goal
    def anchors(self, x: Array) -> Array:
        return np.asarray(x)[..., None, :2]

    def anchor_box(self, low: Array, high: Array) -> tuple[Array, Array]:
        return low[:2], high[:2]

    def goal_residual(self, x: Array) -> Array:
        """Joints at rest: every joint angle zero."""
        out: Array = np.linalg.norm(np.asarray(x)[..., 3:], axis=-1)
        return out

    def sample_goal(self, rng: np.random.Generator, low: Array, high: Array) -> Array:
        return np.concatenate([rng.uniform(low, high), [rng.uniform(-math.pi, math.pi)],
                               np.zeros(self.n_arms)])

    def goal_energy_sup(self, low: Array, high: Array) -> float:
        return float(self.mass * self.g * high[1])

    # ------------------------------------------------------------------ search helpers
    def perturb(self, x: Array, sigma: float, rng: np.random.Generator) -> Array:
        """Move points by about ``sigma`` m: the origin, the heading (sigma / reach rad),
        the joints (sigma / r_j rad, clipped to their limits), or all three, one of the
        four chosen at random (in a narrow passage a move of one block is more often
        free than a move of all)."""
        y = np.array(x, dtype=float)
        which = int(rng.integers(4)) if self.n_arms else int(rng.integers(3))
        if which in (0, 3):
            y[:2] += sigma * rng.normal(size=2) / math.sqrt(2.0)
        if which in (1, 3):
            y[2] += sigma * rng.normal() / max(self.reach, 1e-6)
        if self.n_arms and which in (2, 3):
            step = sigma * rng.normal(size=self.n_arms) / np.maximum(
                self._arm_radius, 1e-6)  # type: ignore[attr-defined]
            y[3:] = np.clip(y[3:] + step, self._lo, self._hi)  # type: ignore[attr-defined]
        return y

    def seed_paths(self, x0: Array, goal: Array, low: Array, high: Array) -> Iterator[Array]:
        """Translate along x then y (or y then x) to the goal's position and turn the
        heading into the goal state, with the joints either kept at x0's angles over the
        first leg or bent first (x0's angles, or :data:`SEED_FRACTIONS` of the way to each
        limit) and relaxed linearly to the goal's angles along it. Relaxing while moving
        leaves no long stretch of equal energy, so the refinement can lower the path
        waypoint by waypoint from its bottleneck (it cannot lower a plateau longer than
        its window)."""
        x0, goal = np.asarray(x0, float), np.asarray(goal, float)
        holds = [x0[3:]]
        for f in SEED_FRACTIONS:
            for lim in self.joint_limits:
                holds.append(x0[3:] + f * (lim - x0[3:]))
        for a in holds:
            bent = np.r_[x0[:3], a]
            for first in (0, 1):
                for relax in ((False, True) if a is holds[0] else (True,)):
                    mid = bent.copy()
                    mid[first] = goal[first]
                    if relax:
                        mid[3:] = goal[3:]
                    far = mid.copy()
                    far[1 - first] = goal[1 - first]
                    yield np.stack([x0, bent, mid, far, goal])

    def part_poses(self, x: Array) -> Array:
        """Poses (N, 1 + n_arms, 7) of the base and the arms: rotations about z."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        n = len(x)
        if n == 1:  # the validity checker's hot path: scalar arithmetic
            return self._one_pose(x[0])
        out = np.zeros((n, 1 + self.n_arms, 7))
        th = x[:, 2]
        c, s = np.cos(th), np.sin(th)
        out[:, 0, 0], out[:, 0, 1] = x[:, 0], x[:, 1]
        out[:, 0, 5], out[:, 0, 6] = np.sin(0.5 * th), np.cos(0.5 * th)
        piv = self._pivots  # type: ignore[attr-defined]
        for j in range(self.n_arms):
            out[:, j + 1, 0] = x[:, 0] + c * piv[j, 0] - s * piv[j, 1]
            out[:, j + 1, 1] = x[:, 1] + s * piv[j, 0] + c * piv[j, 1]
            h = 0.5 * (th + x[:, 3 + j])
            out[:, j + 1, 5], out[:, j + 1, 6] = np.sin(h), np.cos(h)
        return out

    def _one_pose(self, x: Array) -> Array:
        px, py, th = float(x[0]), float(x[1]), float(x[2])
        c, s = math.cos(th), math.sin(th)
        rows = [[px, py, 0.0, 0.0, 0.0, math.sin(0.5 * th), math.cos(0.5 * th)]]
        for j, arm in enumerate(self.arms):
            ax, ay = arm.pivot
            h = 0.5 * (th + float(x[3 + j]))
            rows.append([px + c * ax - s * ay, py + s * ax + c * ay, 0.0, 0.0, 0.0,
                         math.sin(h), math.cos(h)])
        return np.array([rows])

    def part_polygons(self) -> tuple[tuple[Array, ...], ...]:
        """The polygons of each part in its own frame: the base's, then each arm's."""
        return (self.base, *(a.polygons for a in self.arms))

    def polygon_poses(self, x: Array) -> Array:
        """Poses (N, n_polygons, 7): each polygon posed with its part."""
        out: Array = self.part_poses(x)[:, self._owner]  # type: ignore[attr-defined,index]
        return out

    def geometry(self) -> RigidParts:
        """One part per polygon (a prism), posed with its rigid part: pybullet then makes
        one body of one shape per polygon (it keeps a mesh's margin on a body's base
        only; see the module docstring)."""
        shapes = tuple((prism(p, self.depth),) for part in self.part_polygons() for p in part)
        return RigidParts(shapes, self.polygon_poses)

    def polygons_at(self, x: Array) -> list[Array]:
        """Every polygon (k, 2) of the body at configuration ``x``, in the world plane."""
        poses = self.part_poses(x)[0]
        out = []
        for part, pose in zip(self.part_polygons(), poses, strict=True):
            yaw = 2.0 * math.atan2(pose[5], pose[6])
            rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
            out += [p @ rot.T + pose[:2] for p in part]
        return out

    def shapes_at(self, x: Array) -> list[list[Shape]]:
        from sfx.geometry import Pose

        out: list[list[Shape]] = []
        for part, pose in zip(self.part_polygons(), self.part_poses(x)[0], strict=True):
            p = Pose((float(pose[0]), float(pose[1]), float(pose[2])),
                     (float(pose[3]), float(pose[4]), float(pose[5]), float(pose[6])))
            out.append([prism(poly, self.depth, p) for poly in part])
        return out

    def reference_point(self, x: Array) -> Array:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        out: Array = np.c_[x[:, :2], np.zeros(len(x))]
        return out

    def compiled_energy(self) -> CompiledEnergy | None:
        """None: E is a handful of numpy operations (no compiled twin)."""
        return None
