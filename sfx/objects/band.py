"""An elastic band of key points in R^3 with tension-only springs (Eq. 2)."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from sfx.objects.base import Array, CompiledEnergy, CSpace, DisplacementMetric, PointChain

if TYPE_CHECKING:
    from sfx.geometry import Shape

__all__ = ["Band", "SCALES"]

SCALES = (1.25, 1.5, 2.0, 3.0)
"""Stretch factors of a closed band's seed motions (:meth:`Band.seed_paths`)."""


@dataclass(frozen=True)
class Band:
    """An elastic band of ``n_points`` free key points (m) with tension-only springs.

    Closed loop: springs join consecutive points and the last to the first (``n_points``
    springs). Open band: ``fixed_start`` and ``fixed_end`` are joined to the first and
    last free points (``n_points + 1`` springs), as the mask strap.
    E_b = sum 1/2 k_i max(|r_i - r_{i-1}| - L_i, 0)^2 (J; k in N/m, L in m). Mass is not
    modelled.

    Along a straight edge every spring vector is affine in t, its length convex, and so
    is max(len - L, 0)^2: the energy is convex along an edge and its maximum is at an
    end point.

    ``goal_energy``: goal states have E <= goal_energy (J; default 0: the band relaxed);
    an open band whose fixed ends are far apart can never relax and needs a positive value.
    """

    n_points: int
    stiffness: tuple[float, ...] | float
    rest_lengths: tuple[float, ...] | float
    closed: bool = True
    fixed_start: tuple[float, float, float] | None = None
    fixed_end: tuple[float, float, float] | None = None
    goal_energy: float = 0.0

    edge_max_at_endpoints = True
    reach = 0.0
    deformable = True
    energy_terms = (False, True)
    linear_energy = None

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
        ends = (np.zeros((2, 3)) if self.closed
                else np.array([self.fixed_start, self.fixed_end], float))
        object.__setattr__(self, "_ends", ends)
        names = tuple(f"{c}{i}" for i in range(self.n_points) for c in "xyz")
        object.__setattr__(self, "_space", CSpace((3 * self.n_points,), False, 2, names))
        from sfx.objects.kernels import band_energy

        object.__setattr__(self, "_energy_one", band_energy)

    @property
    def space(self) -> CSpace:
        return self._space  # type: ignore[attr-defined, no-any-return]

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
        return list(self.space.names)

    @property
    def bounded_indices(self) -> NDArray[np.intp]:
        return self.space.bounded_indices

    @property
    def k(self) -> Array:
        return self._k  # type: ignore[attr-defined, no-any-return]

    @property
    def rest(self) -> Array:
        return self._rest  # type: ignore[attr-defined, no-any-return]

    def points(self, x: Array) -> Array:
        """All key points in chain order, fixed end points included: (..., m, 3)."""
        x = np.asarray(x, dtype=float)
        p = x.reshape(*x.shape[:-1], self.n_points, 3)
        if self.closed:
            return p
        ends: Array = self._ends  # type: ignore[attr-defined]
        if p.ndim == 2:
            return np.concatenate([ends[:1], p, ends[1:]])
        out = np.empty((*p.shape[:-2], self.n_points + 2, 3))
        out[..., 0, :] = ends[0]
        out[..., 1:-1, :] = p
        out[..., -1, :] = ends[1]
        return out

    def spring_lengths(self, x: Array) -> Array:
        p = self.points(x)
        d = np.roll(p, 1, axis=-2) - p if self.closed else p[..., 1:, :] - p[..., :-1, :]
        out: Array = np.sqrt(np.einsum("...i,...i->...", d, d))
        return out

    def energy(self, x: Array) -> Array:
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:  # the planners' hot path: one configuration, compiled
            return self._energy_one(self.points(x), self.closed, self._k,  # type: ignore[attr-defined, no-any-return]
                                    self._rest)  # type: ignore[attr-defined]
        stretch = np.maximum(self.spring_lengths(x) - self.rest, 0.0)
        out: Array = 0.5 * (stretch * stretch) @ self.k
        return out

    def interpolate(self, a: Array, b: Array, t: Array) -> Array:
        tt = np.asarray(t, dtype=float)[:, None]
        out: Array = a + tt * (b - a)
        return out

    def displacement(self, a: Array, b: Array) -> float:
        return float(np.max(np.linalg.norm((b - a).reshape(-1, 3), axis=1)))

    @property
    def metric(self) -> DisplacementMetric:
        """The largest move of one free point: ``n_points`` groups of 3."""
        return DisplacementMetric(self.n_points, 3)

    def anchors(self, x: Array) -> Array:
        return np.asarray(x).reshape(*np.shape(x)[:-1], self.n_points, 3)

    def anchor_box(self, low: Array, high: Array) -> tuple[Array, Array]:
        return low.reshape(-1, 3).min(0), high.reshape(-1, 3).max(0)

    def goal_residual(self, x: Array) -> Array:
        """Band relaxed (E <= goal_energy; 0: every spring at most its rest length)."""
        out: Array = np.maximum(self.energy(x) - self.goal_energy, 0.0)
        return out

    def sample_goal(self, rng: np.random.Generator, low: Array, high: Array) -> Array:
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
        out: Array = pts.reshape(-1)
        return out

    def goal_energy_sup(self, low: Array, high: Array) -> float:
        return float(self.goal_energy)

    def perturb(self, x: Array, sigma: float, rng: np.random.Generator) -> Array:
        out: Array = x + sigma * rng.normal(size=x.shape) / math.sqrt(3.0)
        return out

    def seed_paths(self, x0: Array, goal: Array, low: Array, high: Array) -> Iterator[Array]:
        """Closed bands: scale the band about its centroid by 1.25-3x, carry it to the
        goal's height, and shrink it into the goal state (open bands: none)."""
        if not self.closed:
            return
        p0 = self.points(x0)
        c0 = p0.mean(axis=0)
        cg = self.points(goal).mean(axis=0)
        for s in SCALES:
            big = c0 + s * (p0 - c0)
            lifted = big + np.array([0.0, 0.0, cg[2] - c0[2]])
            yield np.stack([x0, big.reshape(-1), lifted.reshape(-1), goal])

    def geometry(self) -> PointChain:
        return PointChain(self.points, self.closed,
                          None if self.closed else self._ends)  # type: ignore[attr-defined]

    def shapes_at(self, x: Array, radius: float = 0.006) -> list[list[Shape]]:
        from sfx.geometry import Pose, Sphere, capsule_chain

        pts = self.points(np.asarray(x, dtype=float))
        if self.closed:
            pts = np.concatenate([pts, pts[:1]])
        keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9])
        pts = pts[keep]
        if len(pts) < 2:
            return [[Sphere(radius, pose=Pose(tuple(pts[0])))]]
        return [list(capsule_chain(pts, radius))]

    def reference_point(self, x: Array) -> Array:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        out: Array = self.points(x)[:, : self.n_points if self.closed else None].mean(axis=1)
        return out

    def compiled_energy(self) -> CompiledEnergy:
        from sfx.objects.kernels import band_energy_flat

        arrays: tuple[Any, ...] = (self.closed, self._ends, self.k, self.rest)  # type: ignore[attr-defined]
        return CompiledEnergy(band_energy_flat, arrays)
