"""The 2D benchmark of the appendix: a point mass among axis-aligned ellipses.

Unit box ``[0, 1]^2``, gravity along ``-y``, ``m g = 1`` (so E = y), start (0, 0), goal at
(1, 0). Collision tests are exact and analytic (:mod:`sfx.collision.ellipses`): a point
is in collision when it lies strictly inside an ellipse, and a straight edge when it
passes strictly inside one (the closure of the free space is free, as in Sec. III).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sfx.collision import make_collision
from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.objects import PointMass
from sfx.problem import EscapeProblem, GoalRegion
from sfx.scenarios.base import ScenarioConfig, ScenarioSpec, Scene, problem_field

if TYPE_CHECKING:
    from sfx.collision.ellipses import EllipseWorld


def __getattr__(name: str) -> object:
    """``EllipseWorld``, ``check_ellipses`` and ``INSIDE`` moved to
    :mod:`sfx.collision.ellipses` (imported here on first use, with numba)."""
    if name in ("EllipseWorld", "check_ellipses", "INSIDE"):
        from sfx.collision import ellipses

        return getattr(ellipses, name)
    raise AttributeError(f"module 'sfx.scenarios.ellipses' has no attribute {name!r}")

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
GOAL_SIZE = 0.02
"""Width of the goal segment ``[1 - GOAL_SIZE, 1] x {0}`` on the floor at (1, 0), m."""


def check_goal_clear(world: EllipseWorld, field: str = "scenario.ellipses") -> None:
    """Refuse an ellipse overlapping the goal segment ``[1 - GOAL_SIZE, 1] x {0}``."""
    from sfx.collision.ellipses import EllipseWorld

    a, b = np.array([[GOAL[0] - GOAL_SIZE, GOAL[1]]]), np.array([GOAL])
    for i, row in enumerate(world.ellipses):
        if not EllipseWorld(row[None]).segments_free(a, b)[0]:
            raise InvalidConfig(
                f"{field}[{i}]", row.tolist(),
                f"an ellipse clear of the goal segment [{GOAL[0] - GOAL_SIZE:g}, {GOAL[0]:g}] x "
                f"{{{GOAL[1]:g}}} (the goal must not overlap an obstacle)")


def random_instance(seed: int, jitter: float = 1.0) -> np.ndarray:
    """A random obstacle space like those of figure ``app-varying-obstacles``.

    Three ellipses in the fixed instance's arrangement (a wall rising from the floor, a
    hanging ellipse, a second wall), with centres and semi-axes drawn uniformly around it:
    the same topology with "a limited level of randomness". Instances whose start or goal
    is blocked are redrawn (deterministically from ``seed``).
    """
    from sfx.collision.ellipses import EllipseWorld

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
    collision: str | None = None,
) -> EscapeProblem:
    """The escape problem of an ellipse instance (start (0,0), goal (1,0)); ``collision``
    names the backend (null: ``ellipses``, the exact analytic test)."""
    from sfx.collision.ellipses import EllipseWorld

    world = EllipseWorld(ellipses)
    check_goal_clear(world)
    if resolution is None:
        # edges are tested exactly; the resolution only spaces the dense certificate
        resolution = 0.25 * world.min_feature
    model = PointMass(dim=2, mass=mass, g=g)
    return EscapeProblem(
        model=model,
        collision=make_collision(model, world, collision or "ellipses"),
        low=np.zeros(2),
        high=np.ones(2),
        start=np.asarray(START),
        goal=GoalRegion(low=(GOAL[0] - GOAL_SIZE, GOAL[1]), high=GOAL),
        resolution=resolution,
        name=name,
    )




@dataclass
class EllipsesScenario(ScenarioConfig):
    """The 2D benchmark of the appendix (point mass among ellipses, E = m g y).

    Attributes
    ----------
    instance : ``fixed`` (the instance of figure app-varying-gammas, escape energy
        0.85 J), ``random`` (drawn from ``instance_seed``), or ``given`` (``ellipses``).
    ellipses : rows ``[cx, cy, rx, ry]`` in metres; setting it implies ``given``.
    mass : kg; ``g`` : m/s^2 (``m g = 1`` in the paper).
    resolution : certificate step in metres (null: a quarter of the thinnest ellipse);
        edges are tested exactly.
    collision : ``ellipses`` (the only backend for planar points; null: it).
    """

    name: str = "ellipses"
    instance: str = "fixed"
    """``fixed``, ``random`` or ``given``."""
    instance_seed: int = 0
    """Seed of a random instance."""
    ellipses: list[list[float]] | None = None
    """Rows ``[cx, cy, rx, ry]`` (m); setting it implies ``given``."""
    mass: float = 1.0
    """kg."""
    g: float = 1.0
    """m/s^2."""
    resolution: float | None = problem_field(None)
    """Certificate step, m (null: a quarter of the thinnest ellipse)."""


def _frames(cfg: EllipsesScenario) -> FrameSet:
    return FrameSet("ellipses", [Frame(0, "", np.asarray(START, float))],
                    meta={"how": "one frame: the start (0, 0) of the appendix"}, coords=["x", "y"])


def _build(cfg: EllipsesScenario, frame: Frame) -> Scene:
    from sfx.collision.ellipses import check_ellipses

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
    problem = make_problem(inst, mass=cfg.mass, g=cfg.g, resolution=cfg.resolution,
                           collision=cfg.collision)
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
    collision="ellipses",
)
