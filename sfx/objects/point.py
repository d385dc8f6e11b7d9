"""A point mass in the plane or in space: E = m g x_up (the appendix's 2D benchmark)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from sfx.objects.base import (
    Array,
    CompiledEnergy,
    CSpace,
    DisplacementMetric,
    PointChain,
    lift_paths,
)

if TYPE_CHECKING:
    from sfx.geometry import Shape

__all__ = ["PointMass"]


@dataclass(frozen=True)
class PointMass:
    """A point mass: ``x`` is its position (m), E = m g x[dim - 1] (J).

    The 2D benchmark of the appendix uses ``dim=2`` with ``m g = 1``.
    """

    dim: int = 2
    mass: float = 1.0
    g: float = 1.0

    edge_max_at_endpoints = True  # E is linear along a straight edge
    reach = 0.0
    deformable = False
    energy_terms = (True, False)

    def __post_init__(self) -> None:
        if self.dim not in (2, 3):
            raise ValueError(f"PointMass.dim = {self.dim}: 2 or 3")
        names = ("x", "y", "z")[: self.dim]
        object.__setattr__(self, "_space", CSpace((self.dim,), False, self.dim - 1, names,
                                                  workspace_dim=self.dim))

    @property
    def space(self) -> CSpace:
        return self._space  # type: ignore[attr-defined, no-any-return]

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
    def linear_energy(self) -> tuple[int, float]:
        return self.dim - 1, self.mass * self.g

    def energy(self, x: Array) -> Array:
        out: Array = self.mass * self.g * np.asarray(x)[..., self.dim - 1]
        return out

    def interpolate(self, a: Array, b: Array, t: Array) -> Array:
        tt = np.asarray(t, dtype=float)[:, None]
        out: Array = a + tt * (b - a)
        return out

    def displacement(self, a: Array, b: Array) -> float:
        """Distance the point moves along the edge a-b (m)."""
        return float(np.linalg.norm(b - a))

    @property
    def metric(self) -> DisplacementMetric:
        """|b - a|: one point group of ``dim`` coordinates."""
        return DisplacementMetric(1, self.dim)

    def anchors(self, x: Array) -> Array:
        return np.asarray(x)[..., None, :]

    def anchor_box(self, low: Array, high: Array) -> tuple[Array, Array]:
        return low[: self.dim], high[: self.dim]

    def goal_residual(self, x: Array) -> Array:
        return np.zeros(np.shape(x)[:-1])

    def sample_goal(self, rng: np.random.Generator, low: Array, high: Array) -> Array:
        return rng.uniform(low, high)

    def goal_energy_sup(self, low: Array, high: Array) -> float:
        return float(self.mass * self.g * high[self.dim - 1])

    def perturb(self, x: Array, sigma: float, rng: np.random.Generator) -> Array:
        out: Array = x + sigma * rng.normal(size=x.shape) / np.sqrt(3.0)
        return out

    def seed_paths(self, x0: Array, goal: Array, low: Array, high: Array) -> Iterator[Array]:
        up = self.dim - 1
        yield from lift_paths(x0, goal, up, float(high[list(self.space.bounded).index(up)]))

    def points(self, x: Array) -> Array:
        """The point as a one-point chain (..., 1, dim)."""
        return np.asarray(x, dtype=float)[..., None, :]

    def geometry(self) -> PointChain:
        if self.dim != 3:
            raise TypeError("a planar point mass has no 3D collision geometry")
        return PointChain(self.points, closed=False)

    def shapes_at(self, x: Array, radius: float = 0.012) -> list[list[Shape]]:
        from sfx.geometry import Pose, Sphere

        if self.dim != 3:
            raise TypeError("cannot draw a planar PointMass in 3D (use sfx.plots)")
        return [[Sphere(radius, pose=Pose(tuple(np.asarray(x, float))))]]

    def reference_point(self, x: Array) -> Array:
        return np.atleast_2d(np.asarray(x, dtype=float))[:, :3]

    def compiled_energy(self) -> CompiledEnergy:
        from sfx.objects.kernels import linear_energy

        i, c = self.linear_energy
        return CompiledEnergy(linear_energy, (np.array([float(i), c]),))
