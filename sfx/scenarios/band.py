"""Elastic band around a conical frustum: a hair tie on a wrist (figure ``fig-quan`` iv).

Geometry (sizes of the published model): a solid frustum about the z axis standing on the
floor ``z = 0``, radius ``r_b = 0.199`` m at its base, ``r_t = 0.2717`` m at its top,
height ``h = 0.406`` m. The floor is the lower bound ``z >= 0`` of every band point, so a
band cannot pass under the frustum: it escapes over the wide top end only.

Object: a closed band of ``n_b`` points (``3 n_b`` DoF), stiffness ``k = n_b`` per spring,
rest length ``L = 2 r_1 tan(pi / n_b)`` with ``r_1 = 0.21`` m: relaxed, the band is the
regular ``n_b``-gon circumscribing a circle of radius ``r_1``.

Frames: one per ``n_b`` (3..9 by default, labels ``n3`` ... ``n9``): the relaxed polygon
around the frustum at ``start_height`` (where the frustum is narrower than ``r_1``, so the
start is free and ``E(x_init) = 0``). No simulation is needed: the relaxed polygon is the
resting state.

Reference (the paper's): the band stretched to the regular ``n_b``-gon around the top
rim, sides ``s_2 = 2 r_t tan(pi / n_b)``: ``e_ref = 1/2 k n_b (s_2 - s_1)^2`` with
``s_1 = L``. A certified path achieves it (slide the band up, tight against the frustum,
and off the top), so it is an *upper bound* on the escape energy, not its exact value: a
*tilted* band passes the rim with one side over the top while the opposite side is still
lower, where the frustum is narrower, and needs less stretch. sfx found certified paths
below it (n_b = 3: 0.163 J against 0.206 J, -20 %; the gap shrinks as n_b grows: -0.1 %
at n_b = 7). Relative errors against it can therefore be negative.

Collision tests are exact and analytic (backend ``frustum``,
:mod:`sfx.collision.frustum`: the gap between a segment and the frustum's surface is
convex along the segment). The Scene's world holds the frustum as a
:class:`sfx.geometry.Frustum` obstacle, which pybullet (``scenario.collision=pybullet``,
pictures, cross-checks) sees as a 64-sided convex hull that circumscribes it; the floor is
drawn only (the bounds are the floor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from sfx.collision.base import CollisionBase
from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.geometry import Box, Frustum, Mesh, Pose
from sfx.objects import Band
from sfx.problem import EscapeProblem, GoalRegion
from sfx.scenarios.base import (
    Camera,
    ScenarioConfig,
    ScenarioSpec,
    Scene,
    collision_of,
    problem_field,
)

if TYPE_CHECKING:
    from sfx.collision.world import CollisionWorld

PAPER_RELATIVE_ERROR = {3: 0.15, 4: 0.48, 5: 0.94, 6: 1.58, 7: 2.70, 8: 3.39, 9: 5.80}
"""The paper's relative error of BIT* against the reference at 300 s, per n_b."""


@dataclass
class BandScenario(ScenarioConfig):
    """Closed elastic band around a frustum (hair tie on a wrist).

    Attributes
    ----------
    n_points : the band sizes n_b, one frame each (>= 3).
    base_radius, top_radius, height : the frustum (m); the top is the wide end.
    rest_radius : r_1 (m): the relaxed band circumscribes a circle of this radius.
    stiffness : spring constant per spring (N/m); null: k = n_b as in the paper.
    start_height : height of the start polygon above the floor (m).
    goal_gap, goal_depth : the goal box starts ``goal_gap`` above the top and is
        ``goal_depth`` deep (m); goal bands are relaxed (E = 0).
    margin : room around the band's start polygon in the bounds (m).
    resolution : largest move of any band point between checked states of an edge (m).
    collision : backend (null: ``frustum``, the exact test; ``pybullet``: the hull).
    """

    name: str = "band"
    n_points: list[int] = field(default_factory=lambda: [3, 4, 5, 6, 7, 8, 9])
    base_radius: float = problem_field(0.199)
    top_radius: float = problem_field(0.2717)
    height: float = problem_field(0.406)
    rest_radius: float = 0.21
    stiffness: float | None = problem_field(None)
    start_height: float = 0.02
    goal_gap: float = problem_field(0.05)
    goal_depth: float = problem_field(0.2)
    margin: float = problem_field(0.12)
    resolution: float = problem_field(0.005)


def _check(cfg: BandScenario) -> None:
    for f in ("base_radius", "top_radius", "height", "rest_radius", "start_height",
              "goal_gap", "goal_depth", "margin", "resolution"):
        v = getattr(cfg, f)
        if not (isinstance(v, int | float) and v > 0 and math.isfinite(v)):
            raise InvalidConfig(f"scenario.{f}", v, "a positive number of metres")
    if cfg.stiffness is not None and not cfg.stiffness > 0:
        raise InvalidConfig("scenario.stiffness", cfg.stiffness, "a positive number or null")
    if not cfg.n_points or any(int(n) != n or n < 3 for n in cfg.n_points):
        raise InvalidConfig("scenario.n_points", cfg.n_points, "a non-empty list of integers >= 3")
    if cfg.start_height >= cfg.height:
        raise InvalidConfig("scenario.start_height", cfg.start_height,
                            f"below the frustum's top (height = {cfg.height})")
    if radius_at(cfg, cfg.start_height) >= cfg.rest_radius:
        raise InvalidConfig(
            "scenario.start_height", cfg.start_height,
            f"a height where the frustum is narrower than rest_radius = {cfg.rest_radius} "
            f"(there it is {radius_at(cfg, cfg.start_height):.4g} m)",
        )


def radius_at(cfg: BandScenario, z: float) -> float:
    return cfg.base_radius + (cfg.top_radius - cfg.base_radius) * z / cfg.height


def rest_length(cfg: BandScenario, n: int) -> float:
    return 2.0 * cfg.rest_radius * math.tan(math.pi / n)


def stiffness(cfg: BandScenario, n: int) -> float:
    return float(n) if cfg.stiffness is None else float(cfg.stiffness)


def reference_energy(cfg: BandScenario, n: int) -> float:
    """E = 1/2 k n_b (s_2 - s_1)^2, s = 2 r tan(pi / n_b)."""
    s1 = rest_length(cfg, n)
    s2 = 2.0 * cfg.top_radius * math.tan(math.pi / n)
    return 0.5 * stiffness(cfg, n) * n * (s2 - s1) ** 2


def polygon(n: int, inradius: float, z: float, phase: float = 0.0) -> np.ndarray:
    """The regular n-gon circumscribing the circle of ``inradius`` at height z, (n, 3)."""
    rho = inradius / math.cos(math.pi / n)
    phi = phase + 2.0 * math.pi * np.arange(n) / n
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), np.full(n, z)], axis=1)


def frustum(cfg: BandScenario) -> Frustum:
    """The wrist: a solid frustum standing on the floor z = 0 (m)."""
    return Frustum(cfg.base_radius, cfg.top_radius, cfg.height)


def frustum_mesh(cfg: BandScenario, sides: int = 64) -> Mesh:
    """A convex hull with ``sides`` facets circumscribing the frustum (what pybullet gets)."""
    return Frustum(cfg.base_radius, cfg.top_radius, cfg.height, sides=sides).hull()


def _frames(cfg: BandScenario) -> FrameSet:
    _check(cfg)
    frames = [
        Frame(i, f"n{n}", polygon(n, cfg.rest_radius, cfg.start_height).reshape(-1),
              params={"n_points": float(n)})
        for i, n in enumerate(cfg.n_points)
    ]
    return FrameSet("band", frames, meta={
        "how": "the relaxed regular polygon (inradius rest_radius) at start_height; no "
               "simulation needed (it is the resting state)",
        "generator": "sfx.scenarios.band",
    })


def build_world(cfg: BandScenario) -> CollisionWorld:
    """The world of the frustum (obstacle ``frustum``; the floor is drawn only)."""
    from sfx.collision.world import CollisionWorld

    world = CollisionWorld()
    world.add_obstacle([frustum(cfg)], name="frustum", color=(0.85, 0.7, 0.55, 1.0))
    world.add_visual([Box((0.8, 0.8, 0.01), pose=Pose((0.0, 0.0, -0.01)))],
                     color=(0.6, 0.6, 0.6, 1.0))
    return world


def make_problem(cfg: BandScenario, n: int, start: np.ndarray,
                 world: CollisionWorld | None = None) -> EscapeProblem:
    """The escape problem of the band of ``n`` points at ``start``; its collision test is
    the configured backend among ``world``'s obstacles (a new :func:`build_world`, owned by
    the test, if none is given)."""
    model = Band(n_points=n, stiffness=stiffness(cfg, n), rest_lengths=rest_length(cfg, n),
                 closed=True)
    reach = cfg.top_radius / math.cos(math.pi / n) + cfg.margin
    top = cfg.height + cfg.goal_gap + cfg.goal_depth + cfg.margin
    low = np.tile([-reach, -reach, 0.0], n)
    high = np.tile([reach, reach, top], n)
    g_lo = (-0.5 * reach, -0.5 * reach, cfg.height + cfg.goal_gap)
    g_hi = (0.5 * reach, 0.5 * reach, cfg.height + cfg.goal_gap + cfg.goal_depth)
    own = world is None
    world = world if world is not None else build_world(cfg)
    collision = collision_of(cfg, model, world, "frustum")
    if own and isinstance(collision, CollisionBase):
        collision.own(world)
    return EscapeProblem(
        model=model,
        collision=collision,
        low=low,
        high=high,
        start=start,
        goal=GoalRegion(low=g_lo, high=g_hi),
        resolution=cfg.resolution,
        name=f"band n_b={n}",
    )


def _build(cfg: BandScenario, frame: Frame) -> Scene:
    _check(cfg)
    n = int(frame.params["n_points"])
    world = build_world(cfg)
    problem = make_problem(cfg, n, frame.object, world)
    return Scene(
        problem=problem,
        world=world,
        frame=frame,
        reference=reference_energy(cfg, n),
        reference_note="upper bound (the paper's reference): the band stretched horizontally "
                       "to the regular polygon around the top rim, 1/2 k n_b (s2 - s1)^2; "
                       "tilted bands can escape lower",
        camera=Camera(target=(0.0, 0.0, 0.2), distance=1.4, yaw=30.0, pitch=-30.0),
        info={"n_points": n, "paper_relative_error": PAPER_RELATIVE_ERROR.get(n)},
    )


SPEC = ScenarioSpec(
    name="band",
    schema=BandScenario,
    make_frames=_frames,
    build=_build,
    description="closed elastic band around a conical frustum (hair tie on a wrist)",
    collision="frustum",
)
