"""The 2D benchmark of the appendix: a point mass among axis-aligned ellipses.

Unit box ``[0, 1]^2``, gravity along ``-y``, ``m g = 1`` (so E = y), start (0, 0), goal at
(1, 0). Collision tests are exact and analytic: a point is in collision when it lies
strictly inside an ellipse, and a straight edge when it passes strictly inside one (the
closure of the free space is free, as in Sec. III).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.models import PointMass
from sfx.problem import EscapeProblem, GoalRegion
from sfx.scenarios.base import ScenarioSpec, Scene

FIXED_INSTANCE: tuple[tuple[float, float, float, float], ...] = (
    (0.2, 0.0, 0.05, 0.6),
    (0.5, 0.6, 0.05, 0.3),
    (0.85, 0.25, 0.05, 0.6),
)
"""The fixed instance of figure ``app-varying-gammas``: rows ``(cx, cy, rx, ry)``."""

FIXED_INSTANCE_ESCAPE_ENERGY = 0.85
"""Its exact escape energy: the top of the third ellipse (y = 0.25 + 0.6), J."""

START = (0.0, 0.0)
GOAL = (1.0, 0.0)
INSIDE = 1.0 - 1e-12
"""A point is inside an ellipse when its normalised radius^2 is below this: points within
1e-12 (relative) of the boundary are on it, so rounding cannot split a test."""
GOAL_SIZE = 0.02
"""Width of the goal segment ``[1 - GOAL_SIZE, 1] x {0}`` on the floor at (1, 0), m."""


def check_ellipses(ellipses: object, field: str = "scenario.ellipses") -> np.ndarray:
    """Validate ``[[cx, cy, rx, ry], ...]`` and return it as an (n, 4) array."""
    try:
        arr = np.asarray(ellipses, dtype=float)
    except (TypeError, ValueError):
        raise InvalidConfig(field, ellipses, "a list of [cx, cy, rx, ry] rows of numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 4 or len(arr) == 0:
        raise InvalidConfig(field, ellipses, "a non-empty list of [cx, cy, rx, ry] rows")
    if not np.all(np.isfinite(arr)):
        raise InvalidConfig(field, ellipses, "finite numbers only")
    bad = np.flatnonzero(np.any(arr[:, 2:] <= 0, axis=1))
    if len(bad):
        i = int(bad[0])
        raise InvalidConfig(
            f"{field}[{i}]", arr[i].tolist(), "semi-axes rx, ry (3rd and 4th numbers) must be > 0"
        )
    return arr


def check_goal_clear(world: EllipseWorld, field: str = "scenario.ellipses") -> None:
    """Refuse an ellipse overlapping the goal segment ``[1 - GOAL_SIZE, 1] x {0}``."""
    a, b = np.array([[GOAL[0] - GOAL_SIZE, GOAL[1]]]), np.array([GOAL])
    for i, row in enumerate(world.ellipses):
        if not EllipseWorld(row[None]).segments_free(a, b)[0]:
            raise InvalidConfig(
                f"{field}[{i}]", row.tolist(),
                f"an ellipse clear of the goal segment [{GOAL[0] - GOAL_SIZE:g}, {GOAL[0]:g}] x "
                f"{{{GOAL[1]:g}}} (the goal must not overlap an obstacle)")


class EllipseWorld:
    """Exact collision tests of a point against axis-aligned ellipses."""

    def __init__(self, ellipses: Sequence[Sequence[float]] | np.ndarray) -> None:
        e = check_ellipses(ellipses)
        self.ellipses = e
        self._c = e[:, :2]
        self._inv_r = 1.0 / e[:, 2:]
        self.n_queries = 0

    @property
    def min_feature(self) -> float:
        return float(2.0 * self.ellipses[:, 2:].min())

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        self.n_queries += len(x)
        if len(x) == 1:  # the validity checker's hot path: compiled, same arithmetic
            return np.array([_point_hits(x[0, 0], x[0, 1], self._c, self._inv_r)])
        u = (x[:, None, :2] - self._c) * self._inv_r
        return np.any(np.einsum("nkd,nkd->nk", u, u) < INSIDE, axis=1)

    def motion_free(self, a: np.ndarray, b: np.ndarray) -> bool:
        """Exact: does the segment a-b avoid every ellipse interior? (compiled; the same
        arithmetic as :meth:`segments_free`)"""
        self.n_queries += 1
        return not _segment_hits(float(a[0]), float(a[1]), float(b[0]), float(b[1]),
                                 self._c, self._inv_r)

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Vectorised exact segment test for segment arrays a, b of shape (N, 2).

        Only segments whose bounding box overlaps an ellipse's are tested against it.
        """
        a, b = np.asarray(a, float)[:, :2], np.asarray(b, float)[:, :2]
        # canonical direction: the answer for a segment must not depend on its orientation
        swap = (b[:, 0] < a[:, 0]) | ((b[:, 0] == a[:, 0]) & (b[:, 1] < a[:, 1]))
        a, b = np.where(swap[:, None], b, a), np.where(swap[:, None], a, b)
        free = np.ones(len(a), bool)
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        for c, inv in zip(self._c, self._inv_r, strict=True):
            r = 1.0 / inv
            cand = np.flatnonzero(np.all((hi > c - r) & (lo < c + r), axis=1) & free)
            if len(cand) == 0:
                continue
            p = (a[cand] - c) * inv
            d = (b[cand] - a[cand]) * inv
            dd = np.einsum("nd,nd->n", d, d)
            safe = np.where(dd > 0, dd, 1.0)
            t = np.clip(np.where(dd > 0, -np.einsum("nd,nd->n", p, d) / safe, 0.0), 0.0, 1.0)
            m = p + t[:, None] * d
            free[cand[np.einsum("nd,nd->n", m, m) < INSIDE]] = False
        return free

    def boxes_blocked(self, low: np.ndarray, high: np.ndarray) -> np.ndarray:
        """True where an axis-aligned box lies wholly in an ellipse's interior.

        Ellipses are convex, so a box is inside iff its four corners are.
        """
        corners = [
            np.stack([low[:, 0], low[:, 1]], 1),
            np.stack([high[:, 0], low[:, 1]], 1),
            np.stack([low[:, 0], high[:, 1]], 1),
            np.stack([high[:, 0], high[:, 1]], 1),
        ]
        inside = None
        for c in corners:
            u = (c[:, None, :] - self._c) * self._inv_r
            ins = np.einsum("nkd,nkd->nk", u, u) < INSIDE
            inside = ins if inside is None else inside & ins
        return np.any(inside, axis=1)

    def close(self) -> None:
        """Nothing to release; present for the world protocol."""


def random_instance(seed: int, jitter: float = 1.0) -> np.ndarray:
    """A random obstacle space like those of figure ``app-varying-obstacles``.

    Three ellipses in the fixed instance's arrangement (a wall rising from the floor, a
    hanging ellipse, a second wall), with centres and semi-axes drawn uniformly around it:
    the same topology with "a limited level of randomness". Instances whose start or goal
    is blocked are redrawn (deterministically from ``seed``).
    """
    rng = np.random.default_rng(seed)
    base = np.asarray(FIXED_INSTANCE)
    spread = jitter * np.array(
        [[0.05, 0.05, 0.02, 0.1], [0.08, 0.1, 0.02, 0.08], [0.05, 0.05, 0.02, 0.1]]
    )
    for _ in range(1000):
        e = base + rng.uniform(-1.0, 1.0, size=base.shape) * spread
        world = EllipseWorld(e)
        pts = np.array([START, GOAL, (1.0 - GOAL_SIZE, 0.0)])
        tops = e[:, 1] + e[:, 3]
        if not world.in_collision(pts).any() and np.all(tops < 0.97):
            return e
    raise RuntimeError(f"no admissible random ellipse instance for seed {seed}")  # pragma: no cover


def make_problem(
    ellipses: Sequence[Sequence[float]] | np.ndarray = FIXED_INSTANCE,
    mass: float = 1.0,
    g: float = 1.0,
    resolution: float | None = None,
    name: str = "ellipses",
) -> EscapeProblem:
    """The escape problem of an ellipse instance (start (0,0), goal (1,0))."""
    world = EllipseWorld(ellipses)
    check_goal_clear(world)
    if resolution is None:
        # edges are tested exactly; the resolution only spaces the dense certificate
        resolution = 0.25 * world.min_feature
    return EscapeProblem(
        model=PointMass(dim=2, mass=mass, g=g),
        collision=world,
        low=np.zeros(2),
        high=np.ones(2),
        start=np.asarray(START),
        goal=GoalRegion(low=(GOAL[0] - GOAL_SIZE, GOAL[1]), high=GOAL),
        resolution=resolution,
        name=name,
    )




@dataclass
class EllipsesScenario:
    """The 2D benchmark of the appendix (point mass among ellipses, E = m g y).

    Attributes
    ----------
    instance : ``fixed`` (the instance of figure app-varying-gammas, escape energy
        0.85 J), ``random`` (drawn from ``instance_seed``), or ``given`` (``ellipses``).
    ellipses : rows ``[cx, cy, rx, ry]`` in metres; setting it implies ``given``.
    mass : kg; ``g`` : m/s^2 (``m g = 1`` in the paper).
    resolution : certificate step in metres (null: a quarter of the thinnest ellipse);
        edges are tested exactly.
    """

    name: str = "ellipses"
    instance: str = "fixed"
    instance_seed: int = 0
    ellipses: list[list[float]] | None = None
    mass: float = 1.0
    g: float = 1.0
    resolution: float | None = None


def _frames(cfg: EllipsesScenario) -> FrameSet:
    return FrameSet("ellipses", [Frame(0, "", np.asarray(START, float))],
                    meta={"how": "one frame: the start (0, 0) of the appendix"}, coords=["x", "y"])


def _build(cfg: EllipsesScenario, frame: Frame) -> Scene:
    if cfg.ellipses is not None:
        inst = check_ellipses(cfg.ellipses)
    elif cfg.instance == "fixed":
        inst = np.asarray(FIXED_INSTANCE)
    elif cfg.instance == "random":
        inst = random_instance(cfg.instance_seed)
    elif cfg.instance == "given":
        raise InvalidConfig("scenario.ellipses", None, "instance=given needs a list of ellipses")
    else:
        raise InvalidConfig("scenario.instance", cfg.instance, "one of fixed, random, given")
    for name in ("mass", "g"):
        v = getattr(cfg, name)
        if not v > 0:
            raise InvalidConfig(f"scenario.{name}", v, "a positive number")
    if cfg.resolution is not None and not (cfg.resolution > 0 and math.isfinite(cfg.resolution)):
        raise InvalidConfig("scenario.resolution", cfg.resolution,
                            "null or a positive certificate step in m")
    problem = make_problem(inst, mass=cfg.mass, g=cfg.g, resolution=cfg.resolution)
    fixed = cfg.ellipses is None and cfg.instance == "fixed"
    return Scene(
        problem=problem, world=None, frame=frame,
        reference=FIXED_INSTANCE_ESCAPE_ENERGY * cfg.mass * cfg.g if fixed else None,
        reference_note="exact: the top of the third ellipse" if fixed else "",
    )


SPEC = ScenarioSpec(
    name="ellipses",
    schema=EllipsesScenario,
    make_frames=_frames,
    build=_build,
    frame_params=lambda cfg: {},
    description="appendix 2D benchmark: point mass among axis-aligned ellipses",
    stored=False,
)


@njit(cache=True)
def _point_hits(x, y, c, inv_r) -> bool:
    for k in range(c.shape[0]):
        u = (x - c[k, 0]) * inv_r[k, 0]
        v = (y - c[k, 1]) * inv_r[k, 1]
        if u * u + v * v < INSIDE:
            return True
    return False


@njit(cache=True)
def _segment_hits(ax, ay, bx, by, c, inv_r) -> bool:
    """Scalar :meth:`EllipseWorld.segments_free` (negated) for one segment."""
    if bx < ax or (bx == ax and by < ay):  # canonical direction, as the vectorised test
        ax, ay, bx, by = bx, by, ax, ay
    lox, hix, loy, hiy = min(ax, bx), max(ax, bx), min(ay, by), max(ay, by)
    for k in range(c.shape[0]):
        rx, ry = 1.0 / inv_r[k, 0], 1.0 / inv_r[k, 1]
        if not (hix > c[k, 0] - rx and lox < c[k, 0] + rx
                and hiy > c[k, 1] - ry and loy < c[k, 1] + ry):
            continue
        px, py = (ax - c[k, 0]) * inv_r[k, 0], (ay - c[k, 1]) * inv_r[k, 1]
        dx, dy = (bx - ax) * inv_r[k, 0], (by - ay) * inv_r[k, 1]
        dd = dx * dx + dy * dy
        t = 0.0
        if dd > 0:
            t = min(max(-(px * dx + py * dy) / dd, 0.0), 1.0)
        mx, my = px + t * dx, py + t * dy
        if mx * mx + my * my < INSIDE:
            return True
    return False
