"""The escape problem of one frame (Sec. III-IV).

An :class:`EscapeProblem` bundles an object model, a collision test, C-space bounds, the
start configuration ``x_init``, a goal region far below the fixture and the motion-checking
resolution. It answers the questions every estimator asks: is a state valid (in bounds,
collision-free and, for sublevel-set search, inside ``X_e(x_init)`` of Eq. 3), what is the
maximum energy along an edge, and what does a path certify (Eq. 4).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from sfx.collision.base import Collision
from sfx.errors import InvalidConfig, InvalidGoalRegion, StartInCollision, StartOutOfBounds
from sfx.objects.base import ObjectModel

__all__ = ["Certificate", "Collision", "EscapeProblem", "GoalRegion", "SeedMotion",
           "default_resolution"]


@dataclass(frozen=True)
class GoalRegion:
    """Box ``H`` that the object's anchor points must reach (Sec. IV).

    For a point or rigid body the anchor is the centre of mass, for a chain the base, for
    a band every key point; orientation is free, joints must be at rest and a band
    relaxed (``model.goal_residual == 0``).
    """

    low: tuple[float, ...]
    high: tuple[float, ...]

    def __post_init__(self) -> None:
        lo, hi = np.asarray(self.low, float), np.asarray(self.high, float)
        if lo.shape != hi.shape or lo.ndim != 1:
            raise InvalidGoalRegion("low/high", (self.low, self.high), "two vectors of one size")
        if np.any(hi < lo) or not np.all(np.isfinite(lo)) or not np.all(np.isfinite(hi)):
            raise InvalidGoalRegion("high", self.high, f"finite and >= low = {self.low}")

    def distance(self, model: ObjectModel, x: np.ndarray) -> float:
        """0 inside the goal; otherwise how far the anchors are from H plus the residual."""
        pts = model.anchors(np.asarray(x))
        lo, hi = np.asarray(self.low), np.asarray(self.high)
        d = np.maximum(np.maximum(lo - pts, pts - hi), 0.0)
        return float(np.max(np.linalg.norm(d, axis=-1)) + model.goal_residual(x))


@dataclass(frozen=True)
class Certificate:
    """The dense re-check of a path (Eq. 4): valid or not, and C(sigma)."""

    valid: bool
    cost: float
    max_energy: float
    n_checks: int
    failure: str = ""


SeedMotion = Callable[["EscapeProblem"], Iterable[tuple[str, np.ndarray]]]
"""A scenario's scripted escape motion: named candidate paths from the problem's start."""


@dataclass
class EscapeProblem:
    """One frame's escape problem.

    Parameters
    ----------
    model : the fixtured object model.
    collision : collision test of that model against the frame's obstacles.
    low, high : C-space bounds of the model's bounded coordinates
        (``model.bounded_indices``), in their units (m, rad).
    start : x_init, flat configuration.
    goal : goal region H.
    resolution : largest distance any point of the object may move between two checked
        states of an edge (m). Chosen from the smallest obstacle feature: see
        :func:`default_resolution`.
    certify_factor : the certificate checks paths this many times more densely.
    name : scenario and frame, for messages.
    require_goal_below : the goal box (and the object above it) must lie below this
        height (m), the obstacles' lowest point (Sec. IV), or None.
    seed_motions : the scenario's scripted escape motions: callables
        ``motion(problem) -> iterable of (name, path)`` (the fish lifted and slid off
        the shovel, the strap pulled off the ear, the band rolled over the rim).
        :mod:`sfx.seeds` certifies them like every seed (Eq. 4, dense) and gives the best
        to the estimators as their starting bound; none of them is trusted unchecked.
    seed_paths : scripted escapes the scenario knows (waypoints from x_init into the
        goal, unchecked): offered to the estimators as seeds (:mod:`sfx.seeds`) beside
        the model's own motions, and certified like any path.
    """

    model: ObjectModel
    collision: Collision
    low: np.ndarray
    high: np.ndarray
    start: np.ndarray
    goal: GoalRegion
    resolution: float
    certify_factor: int = 8
    name: str = ""
    require_goal_below: float | None = None
    seed_motions: tuple[SeedMotion, ...] = ()
    seed_paths: tuple[np.ndarray, ...] = ()
    e_start: float = field(init=False)

    def __post_init__(self) -> None:
        self.low = np.asarray(self.low, dtype=float)
        self.high = np.asarray(self.high, dtype=float)
        self.start = np.asarray(self.start, dtype=float)
        if not (self.resolution > 0 and math.isfinite(self.resolution)):
            raise InvalidConfig("resolution", self.resolution, "a positive number of metres")
        self.validate()
        self.e_start = float(self.model.energy(self.start))
        idx = self.model.bounded_indices
        self._box_list = (list(zip(idx.tolist(), self.low.tolist(), self.high.tolist(),
                                   strict=True)) if len(idx) <= 8 else [])
        """(index, low, high) of each bounded coordinate, for :meth:`in_bounds_one`."""

    # ------------------------------------------------------------------ checks of the input
    def validate(self) -> None:
        """Refuse a start out of bounds or in collision and a goal above the start."""
        m = self.model
        if self.start.shape != (m.dim,):
            raise InvalidConfig("start", self.start.tolist(), f"a vector of {m.dim} numbers")
        if not np.all(np.isfinite(self.start)):
            raise InvalidConfig("start", self.start.tolist(), "finite numbers")
        for name, box in (("low", self.low), ("high", self.high)):
            if not np.all(np.isfinite(box)):
                raise InvalidConfig(f"bounds {name}", box.tolist(), "finite numbers (m)")
        # overflow: the energy must stay finite over the bounds (E = m g z with m = 1e308
        # is inf at the start; a huge stiffness overflows away from it)
        probe = np.repeat(self.start[None], 3, 0)
        probe[1, m.bounded_indices] = self.low
        probe[2, m.bounded_indices] = self.high
        with np.errstate(over="ignore", invalid="ignore"):
            energies = np.asarray(m.energy(probe), dtype=float)
        if not np.all(np.isfinite(energies)):
            raise InvalidConfig(
                "energy", energies.tolist(),
                "finite energies (J) at the start and the corners of the bounds: the model's "
                "masses, g or stiffnesses overflow float64; lower them")
        idx = m.bounded_indices
        names = m.coordinate_names
        for i, lo, hi in zip(idx, self.low, self.high, strict=True):
            v = self.start[i]
            if not lo <= v <= hi:
                raise StartOutOfBounds(int(i), names[i], float(v), float(lo), float(hi))
        q = m.space.quaternion
        if q is not None:
            n = np.linalg.norm(self.start[q])
            if abs(n - 1.0) > 1e-6:
                raise InvalidConfig("start quaternion", self.start[q].tolist(), "unit norm")
        if self.collision.in_collision(self.start[None])[0]:
            raise StartInCollision(self.start.tolist(), self.name)
        glo, ghi = np.asarray(self.goal.low), np.asarray(self.goal.high)
        anchor_dim = m.anchors(self.start).shape[-1]
        if glo.shape != (anchor_dim,):
            raise InvalidGoalRegion("low", self.goal.low, f"a vector of {anchor_dim} numbers")
        pos_lo, pos_hi = m.anchor_box(self.low, self.high)
        if np.any(glo < pos_lo - 1e-12) or np.any(ghi > pos_hi + 1e-12):
            raise InvalidGoalRegion(
                "box", (self.goal.low, self.goal.high),
                f"inside the C-space bounds {pos_lo.tolist()}..{pos_hi.tolist()}",
            )
        e0 = float(m.energy(self.start))
        sup = m.goal_energy_sup(glo, ghi)
        if sup > e0 + 1e-12:
            raise InvalidGoalRegion(
                "high", self.goal.high,
                f"every goal state must have energy <= E(x_init) = {e0:.6g} J; the goal box "
                f"reaches {sup:.6g} J (lower it)",
            )
        if self.require_goal_below is not None:
            up = anchor_dim - 1
            top = ghi[up] + m.reach
            if top >= self.require_goal_below:
                raise InvalidGoalRegion(
                    "high", self.goal.high,
                    f"the goal must lie below every obstacle: object top {top:.4g} m must be "
                    f"< obstacles' lowest point {self.require_goal_below:.4g} m",
                )

    # ------------------------------------------------------------------ queries
    def energy(self, x: np.ndarray) -> np.ndarray:
        return self.model.energy(x)

    def in_bounds(self, x: np.ndarray) -> np.ndarray:
        v = np.asarray(x)[..., self.model.bounded_indices]
        return np.all((v >= self.low) & (v <= self.high), axis=-1)

    def in_bounds_one(self, x: np.ndarray) -> bool:
        """:meth:`in_bounds` of one configuration (a Python loop beats numpy's overheads
        for a few bounded coordinates)."""
        if self._box_list:
            xs = x.tolist()
            for i, lo, hi in self._box_list:
                if not lo <= xs[i] <= hi:
                    return False
            return True
        v = x[self.model.bounded_indices]
        return bool((v >= self.low).all() and (v <= self.high).all())

    def valid_one(self, x: np.ndarray, energy_limit: float = math.inf) -> bool:
        """:meth:`valid` for one configuration (the validity checker's hot path)."""
        if not self.in_bounds_one(x):
            return False
        if energy_limit != math.inf and self.model.energy(x) > self.e_start + energy_limit:
            return False
        return not self.collision.in_collision(x[None])[0]

    def valid(self, x: np.ndarray, energy_limit: float = math.inf) -> np.ndarray:
        """Valid states: in bounds, collision-free, and E <= E(x_init) + energy_limit."""
        x = np.atleast_2d(x)
        ok = self.in_bounds(x)
        if math.isfinite(energy_limit):
            ok &= self.model.energy(x) <= self.e_start + energy_limit
        if np.any(ok):
            idx = np.flatnonzero(ok)
            ok[idx] = ~self.collision.in_collision(x[idx])
        return ok

    def n_steps(self, a: np.ndarray, b: np.ndarray, resolution: float) -> int:
        return max(1, math.ceil(self.model.displacement(a, b) / resolution))

    def edge_states(self, a: np.ndarray, b: np.ndarray, resolution: float) -> np.ndarray:
        n = self.n_steps(a, b, resolution)
        return self.model.interpolate(a, b, np.linspace(0.0, 1.0, n + 1))

    def edge(
        self, a: np.ndarray, b: np.ndarray, energy_limit: float = math.inf, dense: bool = False
    ) -> tuple[bool, float]:
        """Check the straight edge a-b; return (valid, maximum energy along it).

        The maximum is over the states at the checking resolution, or exact from the end
        points where the model's energy is convex/linear along edges. An invalid edge has
        maximum energy ``inf``.
        """
        res = self.resolution / (self.certify_factor if dense else 1)
        # bounded coordinates (positions, joint angles, band points) interpolate linearly
        # and the bounds are a box: the end points decide
        if not (self.in_bounds_one(a) and self.in_bounds_one(b)):
            return False, math.inf
        exact = self.collision.motion_free(a, b)
        if exact is False:
            return False, math.inf
        limit = self.e_start + energy_limit
        states = None
        if self.model.edge_max_at_endpoints:
            emax = float(max(self.model.energy(a), self.model.energy(b)))
        else:
            states = self.edge_states(a, b, res)
            emax = float(np.max(self.model.energy(states)))
        if emax > limit:
            return False, emax
        if exact is None:
            if states is None:
                states = self.edge_states(a, b, res)
            # the end state too: planners (RRT, RRT*) validate new states through this check
            if np.any(self.collision.in_collision(states[1:])):
                return False, math.inf
        return True, emax

    def certify(self, path: np.ndarray,
                edge_cache: dict[tuple[bytes, bytes], tuple[bool, float]] | None = None
                ) -> Certificate:
        """Re-check a path densely and recompute C(sigma) = max E - E(x_init) (Eq. 4).

        ``edge_cache``: dense edge checks of earlier certificates, keyed by the edge's end
        points (bytes), filled here; a caller that certifies many paths sharing edges (the
        roadmap's successive best paths) checks each distinct edge once. The answer is the
        same: an edge's check depends on its end points only.

        Without an ``edge_cache`` the last few certificates are remembered (keyed by the
        path, the collision test, the resolution and the factor): a seed path is certified
        by the seed search, the planner, the refinement and the result, and near contact
        every dense check costs (a repeat reports the checks of the first time)."""
        path = np.asarray(path, dtype=float)
        key = (np.ascontiguousarray(path).tobytes(), path.shape, id(self.collision),
               self.resolution, self.certify_factor, self.start.tobytes(),
               self.low.tobytes(), self.high.tobytes(), self.goal)
        if edge_cache is not None:
            return self._certify(path, edge_cache)
        memo = self.__dict__.setdefault("_certificates", {})
        if key not in memo:
            if len(memo) >= 8:
                memo.pop(next(iter(memo)))
            memo[key] = self._certify(path, None)
        return memo[key]

    def _certify(self, path: np.ndarray,
                 edge_cache: dict[tuple[bytes, bytes], tuple[bool, float]] | None
                 ) -> Certificate:
        n0 = self.collision.n_queries
        if path.ndim != 2 or len(path) < 1 or not np.allclose(path[0], self.start):
            return Certificate(False, math.inf, math.inf, 0, "path does not begin at x_init")
        if self.goal.distance(self.model, path[-1]) > 1e-6:
            return Certificate(False, math.inf, math.inf, 0, "path does not end in the goal")
        if not self.valid(path).all():
            bad = int(np.flatnonzero(~self.valid(path))[0])
            return Certificate(False, math.inf, math.inf, 0, f"waypoint {bad} is invalid")
        emax = float(np.max(self.model.energy(path)))
        for i in range(len(path) - 1):
            key = (path[i].tobytes(), path[i + 1].tobytes())
            hit = None if edge_cache is None else edge_cache.get(key)
            if hit is None:
                hit = self.edge(path[i], path[i + 1], dense=True)
                if edge_cache is not None:
                    edge_cache[key] = hit
            ok, e = hit
            if not ok:
                return Certificate(
                    False, math.inf, math.inf, self.collision.n_queries - n0,
                    f"edge {i}->{i + 1} is in collision at the certification resolution",
                )
            emax = max(emax, e)
        return Certificate(True, emax - self.e_start, emax, self.collision.n_queries - n0)


def default_resolution(min_feature: float, fraction: float = 0.25) -> float:
    """Motion-checking step from the smallest obstacle feature (m).

    A step of ``fraction`` times the thinnest obstacle feature means no edge can jump
    across an obstacle by more than that fraction of its thickness; OMPL's default (1 % of
    the space extent) ignores the features and tunnels through thin ones.
    """
    if not (min_feature > 0 and math.isfinite(min_feature)):
        raise InvalidConfig("min_feature", min_feature, "a positive thickness in metres")
    return fraction * min_feature
