"""A rope loop: points joined by inextensible segments, masses at the points (Eq. 1 with
k = 0).

``x = [x_0, y_0, z_0, ..., z_{n-1}]``: ``n_points`` points (m) in loop order, the last
joined to the first. Each segment is a rope piece that can fold but not stretch: a
configuration is valid only if |r_i - r_{i-1}| <= L for every segment (the
*inextensibility constraint*, :meth:`Rope.overstretched`; a scenario adds it to its
collision test with :func:`sfx.collision.constrained.with_constraint`). A mass m_i (kg)
sits at point i (the rope's own mass and the bags it carries): E = sum m_i g z_i (J), no
elastic term. The paper models the loop as links with k = 0 (Eq. 1); a loop of links is a
closed kinematic chain, awkward as an open chain in SE(3) x R^n, and a loop of points
with bounded segments has the same energy, the same freedom (links that fold and turn
freely) and a plain R^3n C-space.

Along a straight edge every segment vector is affine in t, its length convex: if both
end states satisfy the constraint, every state between does; E is linear along the
edge, so its maximum is at an end point.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from sfx.objects.base import Array, CompiledEnergy, CSpace, DisplacementMetric, PointChain

if TYPE_CHECKING:
    from sfx.geometry import Shape

__all__ = ["Rope"]

WATER = 1000.0
"""Density (kg/m^3) that sizes the spheres drawn at heavy points (pictures only)."""


@dataclass(frozen=True)
class Rope:
    """A closed rope loop (module docstring): ``n_points`` points, segment length at most
    ``segment_length`` (m), ``masses`` (kg, one value or one per point), g in m/s^2.

    ``escapes``: optional scenario-supplied scripted escapes, ``escapes(x0)`` a list of
    waypoint arrays from x0 into the goal region; :meth:`seed_paths` yields them first
    (each with the goal state appended), and :mod:`sfx.seeds` certifies them like every
    seed.
    """

    n_points: int
    masses: tuple[float, ...] | float
    segment_length: float
    g: float = 9.81
    escapes: Callable[[Array], Sequence[Array]] | None = field(default=None, compare=False,
                                                               repr=False)

    edge_max_at_endpoints = True
    reach = 0.0
    deformable = True
    energy_terms = (True, False)
    linear_energy = None

    def __post_init__(self) -> None:
        if not (isinstance(self.n_points, int) and self.n_points >= 3):
            raise ValueError(f"Rope.n_points = {self.n_points!r}: a loop needs >= 3 points")
        try:
            m = np.broadcast_to(np.asarray(self.masses, dtype=float), (self.n_points,)).copy()
        except ValueError:
            raise ValueError(f"Rope.masses = {self.masses!r}: one value or "
                             f"{self.n_points}") from None
        if np.any(m < 0) or not np.all(np.isfinite(m)) or not m.sum() > 0:
            raise ValueError(f"Rope.masses = {self.masses!r}: finite, >= 0, not all zero (kg)")
        if not (self.segment_length > 0 and math.isfinite(self.segment_length)):
            raise ValueError(f"Rope.segment_length = {self.segment_length!r}: a positive "
                             "length in m")
        object.__setattr__(self, "_m", m)
        names = tuple(f"{c}{i}" for i in range(self.n_points) for c in "xyz")
        object.__setattr__(self, "_space", CSpace((3 * self.n_points,), False, 2, names))

    # ------------------------------------------------------------------ layout
    @property
    def space(self) -> CSpace:
        return self._space  # type: ignore[attr-defined, no-any-return]

    @property
    def dim(self) -> int:
        return 3 * self.n_points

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
    def point_masses(self) -> Array:
        """Mass at each point (kg)."""
        return self._m  # type: ignore[attr-defined, no-any-return]

    @property
    def total_mass(self) -> float:
        return float(self.point_masses.sum())

    def points(self, x: Array) -> Array:
        """The loop's points (..., n, 3)."""
        x = np.asarray(x, dtype=float)
        out: Array = x.reshape(*x.shape[:-1], self.n_points, 3)
        return out

    def segment_lengths(self, x: Array) -> Array:
        """|r_i - r_{i-1}| of every segment (..., n), m."""
        p = self.points(x)
        d = np.roll(p, 1, axis=-2) - p
        out: Array = np.sqrt(np.einsum("...i,...i->...", d, d))
        return out

    def overstretched(self, x: Array) -> NDArray[np.bool_]:
        """Whether a configuration breaks the inextensibility constraint (..., ):
        a segment longer than ``segment_length`` (1e-9 relative slack)."""
        out: NDArray[np.bool_] = np.any(
            self.segment_lengths(x) > self.segment_length * (1.0 + 1e-9), axis=-1)
        return out

    # ------------------------------------------------------------------ energy, motion
    def energy(self, x: Array) -> Array:
        """E = sum m_i g z_i (J)."""
        z = self.points(x)[..., 2]
        out: Array = self.g * (z @ self.point_masses)
        return out

    def interpolate(self, a: Array, b: Array, t: Array) -> Array:
        tt = np.asarray(t, dtype=float)[:, None]
        out: Array = a + tt * (b - a)
        return out

    def displacement(self, a: Array, b: Array) -> float:
        return float(np.max(np.linalg.norm((b - a).reshape(-1, 3), axis=1)))

    @property
    def metric(self) -> DisplacementMetric:
        """The largest move of one point: ``n_points`` groups of 3 (m)."""
        return DisplacementMetric(self.n_points, 3)

    # ------------------------------------------------------------------ goal
    def anchors(self, x: Array) -> Array:
        """Every point must lie in the goal box."""
        return self.points(x)

    def anchor_box(self, low: Array, high: Array) -> tuple[Array, Array]:
        return low.reshape(-1, 3).min(0), high.reshape(-1, 3).max(0)

    def goal_residual(self, x: Array) -> Array:
        """No shape condition (any valid loop shape): zeros."""
        out: Array = np.zeros(np.shape(x)[:-1])
        return out

    def sample_goal(self, rng: np.random.Generator, low: Array, high: Array) -> Array:
        """A regular polygon of sides 0.9 L in a random plane, inside the box."""
        low, high = np.asarray(low, float), np.asarray(high, float)
        rho = 0.9 * self.segment_length / (2.0 * math.sin(math.pi / self.n_points))
        rho = min(rho, 0.45 * float(np.min(high - low)))
        centre = rng.uniform(low + rho, high - rho)
        u, v = np.linalg.qr(rng.normal(size=(3, 3)))[0][:, :2].T
        phi = 2 * np.pi * np.arange(self.n_points) / self.n_points + rng.uniform(0, 2 * np.pi)
        pts = centre + rho * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v)
        out: Array = pts.reshape(-1)
        return out

    def goal_energy_sup(self, low: Array, high: Array) -> float:
        return float(self.total_mass * self.g * float(np.asarray(high)[2]))

    # ------------------------------------------------------------------ search helpers
    def perturb(self, x: Array, sigma: float, rng: np.random.Generator) -> Array:
        out: Array = x + sigma * rng.normal(size=x.shape) / math.sqrt(3.0)
        return out

    def translated(self, x: Array, shift: Array) -> Array:
        """``x`` with every point moved by ``shift`` (3,) (m)."""
        out: Array = (self.points(x) + np.asarray(shift, float)).reshape(np.shape(x))
        return out

    def seed_paths(self, x0: Array, goal: Array, low: Array, high: Array) -> Iterator[Array]:
        """The scripted escapes, each then to the goal state, if given; otherwise the
        loop lifted whole to 50, 80 and 98 % of the way to the top of the bounds, carried
        across above the goal while taking its shape, and lowered into it."""
        scripted = list(self.escapes(x0)) if self.escapes is not None else []
        for path in scripted:
            yield np.vstack([path, goal[None]])
        if scripted:
            return
        top = float(np.asarray(high).reshape(-1, 3)[:, 2].min())
        z0 = float(self.points(x0)[:, 2].max())
        for frac in (0.5, 0.8, 0.98):
            lift = max(frac * (top - z0), 0.0)
            a = self.translated(x0, np.array([0.0, 0.0, lift]))
            zg = float(self.points(goal)[:, 2].max())
            b = self.translated(goal, np.array([0.0, 0.0, z0 + lift - zg]))
            yield np.stack([x0, a, b, goal])

    # ------------------------------------------------------------------ shapes
    def geometry(self) -> PointChain:
        return PointChain(self.points, True)

    def shapes_at(self, x: Array, radius: float = 0.004) -> list[list[Shape]]:
        """The rope as capsules of ``radius`` (m) and, at points heavier than 0.1 kg, a
        sphere of that mass of water (the bags; pictures only)."""
        from sfx.geometry import Pose, Sphere, capsule_chain

        pts = self.points(np.asarray(x, dtype=float))
        loop = np.concatenate([pts, pts[:1]])
        keep = np.concatenate([[True], np.linalg.norm(np.diff(loop, axis=0), axis=1) > 1e-9])
        loop = loop[keep]
        parts: list[list[Shape]] = []
        if len(loop) >= 2:
            parts.append(list(capsule_chain(loop, radius)))
        bags: list[Shape] = []
        for p, m in zip(pts, self.point_masses, strict=True):
            if m > 0.1:
                r = (3.0 * m / (4.0 * math.pi * WATER)) ** (1.0 / 3.0)
                bags.append(Sphere(r, pose=Pose((float(p[0]), float(p[1]), float(p[2]) - r))))
        if bags:
            parts.append(bags)
        return parts

    def reference_point(self, x: Array) -> Array:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        out: Array = self.points(x).mean(axis=1)
        return out

    def compiled_energy(self) -> CompiledEnergy | None:
        return None
