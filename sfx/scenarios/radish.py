"""Radishes held together by a rubber band (the paper's first scenario, ``tab-scenarios``:
18 DoF, elastic energy only, BIT*).

Object: a closed elastic band of ``n_points = 6`` key points (:class:`sfx.objects.Band`,
Eq. 2, 3 n_b = 18 DoF), relaxed circumference 0.07 m (a small kitchen rubber band; rest
length L = 0.07 / 6 m per spring), band stiffness 40 N/m (the whole band: the six
springs in series are k = 6 x 40 = 240 N/m each). No mass is modelled, as in the paper.

Fixture (sizes of real radishes; axes: z up along the bunch, tips down): three radishes,
each a bulb (a sphere of radius 25 mm) and a tapering taproot (tail) 75 mm long from the
bulb's centre to its tip, ten capsules whose radii step down from 6 mm to 1.5 mm. The
bulbs touch each other in a ring about the z axis (centres 28.9 mm from it, at z = 0);
the tails splay out by 15 degrees from the bunch axis, as the roots of a bunch tied at
the top do. Below the bulbs the bunch is narrowest where the tails leave them (the
waist); further down the splay widens it faster than the taper narrows it, up to the
tips (tip points 48 mm from the axis).

Frames (deterministic, no random numbers): quasi-static states of the band pushed along
the bunch towards the tips. A frame is the band at rest in the horizontal plane at the
height it is held at (an overdamped gradient flow of Eq. 2 plus a contact penalty
1/2 k_c max(r + skin - d, 0)^2 between every segment and capsule, the points' heights
fixed: fingers hold the band there; the fingers are not obstacles). Frame 0 (A) is the
band at rest without the fingers, at the waist (the flow in 3D, from the lowest planar
state below the bulbs); the others are spaced evenly down to just above the tips (D).
Each frame records its start energy ``energy`` (J) and ``scripted_bound`` (J): the
certified cost (Eq. 4) of the scripted escape :func:`escape_path`, the band pushed on
down in 1 mm steps (each step at rest in its plane), off the tips, contracted and moved
into the goal. The escape energy falls as the band nears the tips: the bunch is widest
at the tips, so the bound is the band's energy there minus its start energy.

Goal: every band point in a box ``goal_gap`` below the tips' lowest point and the band
relaxed (E = 0); no gravity, so nothing else is asked. Collision: backend ``capsules``
(:class:`sfx.collision.capsules.CapsuleWorld`, exact and compiled; a segment touching or
inside a capsule or bulb collides); the Scene's pybullet world holds the same shapes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from sfx.collision.base import CollisionBase
from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet, key_frame_indices
from sfx.geometry import Capsule, Pose, Shape, Sphere, quat_from_z_to
from sfx.objects import Band
from sfx.problem import EscapeProblem, GoalRegion, default_resolution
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

__all__ = ["BunchBand", "RadishScenario", "band_flow", "escape_path", "make_problem",
           "make_world", "radish_capsules", "scripted_bound"]

Capsules = list[tuple[np.ndarray, np.ndarray, float]]


@dataclass
class RadishScenario(ScenarioConfig):
    """A rubber band around a bunch of radishes (module docstring); m, N/m, degrees.

    Attributes
    ----------
    n_radishes : radishes in the bunch (>= 3), their bulbs touching in a ring.
    bulb_radius : bulb sphere radius, m.
    tail_length : bulb centre to tail tip along each radish's axis, m.
    tail_radius, tip_radius : radius of the tail's first and last capsule, m (tapering
        linearly in between).
    tail_segments : capsules per tail.
    splay_deg : angle between each radish's axis and the bunch axis, degrees.
    n_points : band key points n_b (3 n_b DoF; the paper: 6).
    circumference : relaxed band length, m (rest length per spring: circumference / n_b).
    band_stiffness : stiffness of the whole band, N/m (each spring: n_b times it).
    n_frames : frames, from the waist (A) to just above the tips (D).
    tip_clearance : height of the last frame's plane above the tails' lowest point, m.
    skin, contact_stiffness : contact skin (m) and penalty stiffness (N/m) of the flow.
    step : height step of the scripted escape, m.
    goal_gap, goal_depth, goal_half_width : the goal box below the tips (m).
    margin : room around the bunch in the C-space bounds, m.
    resolution_fraction : motion-checking step as a fraction of the thinnest feature.
    collision : backend (null: ``capsules``, exact and compiled; ``pybullet``).
    """

    name: str = "radish"
    n_radishes: int = 3
    bulb_radius: float = 0.025
    tail_length: float = 0.075
    tail_radius: float = 0.006
    tip_radius: float = 0.0015
    tail_segments: int = 10
    splay_deg: float = 15.0
    n_points: int = 6
    circumference: float = 0.07
    band_stiffness: float = 40.0
    n_frames: int = 12
    tip_clearance: float = 0.002
    skin: float = 0.002
    contact_stiffness: float = 20000.0
    step: float = 0.001
    goal_gap: float = problem_field(0.01)
    goal_depth: float = problem_field(0.03)
    goal_half_width: float = problem_field(0.03)
    margin: float = problem_field(0.03)
    resolution_fraction: float = problem_field(0.25)


def check(cfg: RadishScenario) -> None:
    """Refuse impossible settings, naming the field, the value and what is valid."""
    metres = ("bulb_radius", "tail_length", "tail_radius", "tip_radius", "circumference",
              "tip_clearance", "skin", "step", "goal_gap", "goal_depth", "goal_half_width",
              "margin")
    for name in metres:
        v = getattr(cfg, name)
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise InvalidConfig(f"scenario.{name}", v, "a positive length in m")
    for name, valid in (("band_stiffness", "a positive stiffness in N/m"),
                        ("contact_stiffness", "a positive stiffness in N/m"),
                        ("resolution_fraction", "a positive fraction")):
        v = getattr(cfg, name)
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise InvalidConfig(f"scenario.{name}", v, valid)
    for name, low in (("n_radishes", 3), ("tail_segments", 1), ("n_points", 3),
                      ("n_frames", 2)):
        v = getattr(cfg, name)
        if not (isinstance(v, int) and v >= low):
            raise InvalidConfig(f"scenario.{name}", v, f"an integer >= {low}")
    if not cfg.tip_radius <= cfg.tail_radius < cfg.bulb_radius:
        raise InvalidConfig("scenario.tail_radius", cfg.tail_radius,
                            f"between tip_radius = {cfg.tip_radius} and bulb_radius = "
                            f"{cfg.bulb_radius} m (a tail thinner than its bulb)")
    if not (isinstance(cfg.splay_deg, int | float) and 0.0 <= cfg.splay_deg < 60.0):
        raise InvalidConfig("scenario.splay_deg", cfg.splay_deg, "an angle in [0, 60) degrees")
    if cfg.tail_length <= cfg.bulb_radius:
        raise InvalidConfig("scenario.tail_length", cfg.tail_length,
                            f"longer than the bulb radius {cfg.bulb_radius} m")


# ----------------------------------------------------------------------------- geometry


def radish_capsules(cfg: RadishScenario) -> Capsules:
    """Every radish as capsule rows ``(p0, p1, radius)`` (m): per radish its bulb (a sphere,
    a capsule of zero length), then its tail capsules from the bulb to the tip."""
    n = cfg.n_radishes
    d0 = cfg.bulb_radius / math.sin(math.pi / n)
    splay = math.radians(cfg.splay_deg)
    s = np.linspace(0.0, cfg.tail_length, cfg.tail_segments + 1)
    out: Capsules = []
    for k in range(n):
        phi = 2.0 * math.pi * k / n
        c = np.array([d0 * math.cos(phi), d0 * math.sin(phi), 0.0])
        u = np.array([math.sin(splay) * math.cos(phi), math.sin(splay) * math.sin(phi),
                      -math.cos(splay)])
        out.append((c, c.copy(), float(cfg.bulb_radius)))
        for i in range(cfg.tail_segments):
            w = i / max(cfg.tail_segments - 1, 1)
            r = cfg.tail_radius + w * (cfg.tip_radius - cfg.tail_radius)
            out.append((c + s[i] * u, c + s[i + 1] * u, float(r)))
    return out


def lowest_point(capsules: Capsules) -> float:
    """The bunch's lowest height (m)."""
    return min(min(p0[2], p1[2]) - r for p0, p1, r in capsules)


def capsule_shapes(capsules: Capsules) -> list[Shape]:
    """pybullet shapes of capsule rows (a zero-length capsule is a sphere)."""
    shapes: list[Shape] = []
    for p0, p1, r in capsules:
        d = np.asarray(p1) - p0
        length = float(np.linalg.norm(d))
        centre = tuple(0.5 * (np.asarray(p0) + p1))
        shapes.append(Sphere(r, pose=Pose(centre)) if length == 0.0 else
                      Capsule(r, length, pose=Pose(centre, quat_from_z_to(d))))
    return shapes


def make_world(cfg: RadishScenario) -> CollisionWorld:
    """A pybullet world with one obstacle per radish (``radish0``, ...)."""
    from sfx.collision.world import CollisionWorld

    caps = radish_capsules(cfg)
    per = 1 + cfg.tail_segments
    world = CollisionWorld()
    for k in range(cfg.n_radishes):
        world.add_obstacle(capsule_shapes(caps[k * per:(k + 1) * per]), name=f"radish{k}",
                           color=(0.85, 0.2, 0.3, 1.0))
    return world


# ----------------------------------------------------------------------------- the band


@dataclass(frozen=True)
class BunchBand(Band):
    """:class:`sfx.objects.Band` whose first seed motions (:meth:`seed_paths`) are the
    scenario's scripted escapes ``escapes(x0)`` (waypoint arrays from x0 into the goal
    box), each with the goal state appended; without them the band's own
    stretch-and-lift motions. Drawn thin (1.5 mm)."""

    escapes: Callable[[np.ndarray], Sequence[np.ndarray]] | None = field(
        default=None, compare=False, repr=False)

    def seed_paths(self, x0: np.ndarray, goal: np.ndarray, low: np.ndarray,
                   high: np.ndarray) -> Iterator[np.ndarray]:
        scripted = list(self.escapes(x0)) if self.escapes is not None else []
        for path in scripted:
            yield np.vstack([path, goal[None]])
        if not scripted:
            yield from super().seed_paths(x0, goal, low, high)

    def shapes_at(self, x: np.ndarray, radius: float = 0.0015) -> list[list[Shape]]:
        return super().shapes_at(x, radius)


def make_model(cfg: RadishScenario,
               escapes: Callable[[np.ndarray], Sequence[np.ndarray]] | None = None,
               ) -> BunchBand:
    """The band: ``n_points`` key points, each spring n_b x band_stiffness (N/m)."""
    n = cfg.n_points
    return BunchBand(n_points=n, stiffness=float(n * cfg.band_stiffness),
                     rest_lengths=float(cfg.circumference / n), closed=True, escapes=escapes)


def band_flow(cfg: RadishScenario) -> Any:
    """The band's quasi-static flow among the radishes (:class:`sfx.scenarios.sim.loop.LoopFlow`)."""
    from sfx.scenarios.sim.loop import LoopFlow

    n = cfg.n_points
    return LoopFlow(radish_capsules(cfg), n, n * cfg.band_stiffness, cfg.circumference / n,
                    skin=cfg.skin, contact_stiffness=cfg.contact_stiffness, closed=True)


def polygon(n: int, radius: float, z: float, phase: float = 0.0) -> np.ndarray:
    """A regular n-gon of circumradius ``radius`` at height z, (n, 3)."""
    a = phase + 2.0 * math.pi * np.arange(n) / n
    return np.stack([radius * np.cos(a), radius * np.sin(a), np.full(n, z)], axis=1)


def _at_rest(flow: Any, q: np.ndarray, z: float, planar: bool = True) -> np.ndarray:
    q = np.array(q, float)
    if planar:
        q[:, 2] = z
    out, _ = flow.run(q, n_steps=400_000, tol=1e-10, planar=planar)
    return out


def sweep(cfg: RadishScenario, flow: Any, q: np.ndarray, z_from: float, z_to: float,
          step: float) -> list[tuple[float, np.ndarray]]:
    """The band at rest in the planes z_from, z_from - step, ... down to z_to (each flow
    starts from the one before): ``(z, points)`` pairs."""
    out = []
    n = max(1, math.ceil((z_from - z_to) / step))
    for z in np.linspace(z_from, z_to, n + 1):
        q = _at_rest(flow, q, float(z))
        out.append((float(z), q.copy()))
    return out


def _energy(model: Band, q: np.ndarray) -> float:
    return float(model.energy(np.asarray(q, float).reshape(-1)))


def simulate(cfg: RadishScenario) -> list[tuple[float, np.ndarray]]:
    """The frames' band states ``(height, points)``: the waist (at rest in 3D), then the
    band held in planes evenly spaced down to ``tip_clearance`` above the tips."""
    check(cfg)
    flow, model = band_flow(cfg), make_model(cfg)
    caps = radish_capsules(cfg)
    d0 = cfg.bulb_radius / math.sin(math.pi / cfg.n_radishes)
    start = polygon(cfg.n_points, 2.0 * (d0 + cfg.bulb_radius), -0.2 * cfg.bulb_radius,
                    math.pi / cfg.n_points)
    z_low = lowest_point(caps) + cfg.tip_clearance
    coarse = sweep(cfg, flow, start, -0.2 * cfg.bulb_radius, z_low, cfg.step)
    e = np.array([_energy(model, q) for _, q in coarse])
    # the waist: the first local minimum of the planar energy below the bulbs
    i = next((j for j in range(1, len(e) - 1) if e[j] <= e[j - 1] and e[j] <= e[j + 1]),
             int(np.argmin(e)))
    waist = _at_rest(flow, coarse[i][1], coarse[i][0], planar=False)
    z0 = float(waist[:, 2].mean())
    out = [(z0, waist)]
    q = waist.copy()
    for z in np.linspace(z0, z_low, cfg.n_frames)[1:]:
        q = _at_rest(flow, sweep(cfg, flow, q, float(q[:, 2].mean()), float(z), cfg.step)[-1][1],
                     float(z))
        out.append((float(z), q.copy()))
    return out


# ----------------------------------------------------------------------------- escape


def goal_box(cfg: RadishScenario) -> tuple[np.ndarray, np.ndarray]:
    """The goal box below the tips (m)."""
    top = lowest_point(radish_capsules(cfg)) - cfg.goal_gap
    h = cfg.goal_half_width
    return np.array([-h, -h, top - cfg.goal_depth]), np.array([h, h, top])


def escape_path(cfg: RadishScenario, x0: np.ndarray, flow: Any | None = None) -> np.ndarray:
    """The scripted escape from ``x0`` (flat, m): the band pushed down the bunch in planes
    ``step`` apart, each at rest (the flow), until it has passed the tips; then shrunk
    about its centre until relaxed (E = 0) and moved down into the middle of the goal
    box. Waypoints (k, 3 n_b), the first x0; unchecked (:func:`scripted_bound`)."""
    flow = flow if flow is not None else band_flow(cfg)
    n = cfg.n_points
    q = np.asarray(x0, float).reshape(n, 3)
    below = lowest_point(radish_capsules(cfg)) - cfg.skin - cfg.step
    states = [np.asarray(x0, float)]
    states += [p.reshape(-1) for _, p in sweep(cfg, flow, q, float(q[:, 2].mean()), below,
                                               cfg.step)]
    last = states[-1].reshape(n, 3)
    c = last.mean(axis=0)
    sides = np.linalg.norm(np.roll(last, 1, axis=0) - last, axis=1)
    shrink = min(1.0, 0.95 * (cfg.circumference / n) / float(sides.max()))
    relaxed = c + shrink * (last - c)
    states.append(relaxed.reshape(-1))
    lo, hi = goal_box(cfg)
    centre = 0.5 * (lo + hi)
    states.append((relaxed - relaxed.mean(axis=0) + centre).reshape(-1))
    return np.asarray(states)


def scripted_bound(cfg: RadishScenario, problem: EscapeProblem) -> float:
    """The certified cost C(sigma) (Eq. 4, J) of :func:`escape_path` from the problem's
    start, ending at a relaxed goal state (inf if the path does not certify)."""
    goal = problem.model.sample_goal(np.random.default_rng(0), np.asarray(problem.goal.low),
                                     np.asarray(problem.goal.high))
    path = np.vstack([escape_path(cfg, problem.start), goal[None]])
    cert = problem.certify(path)
    return cert.cost if cert.valid else math.inf


# ----------------------------------------------------------------------------- problem


def make_problem(cfg: RadishScenario, x: np.ndarray, name: str = "radish",
                 world: CollisionWorld | None = None) -> EscapeProblem:
    """The escape problem of the band at ``x``: exact capsule tests (backend ``capsules``
    on :func:`radish_capsules`) or the configured backend among ``world``'s obstacles (a
    new :func:`make_world`, owned by the test, if none is given). The model's first seed
    motion is the scripted escape (computed when first asked for)."""
    check(cfg)
    cache: dict[bytes, list[np.ndarray]] = {}

    def escapes(x0: np.ndarray) -> list[np.ndarray]:
        key = np.asarray(x0, float).tobytes()
        if key not in cache:
            cache[key] = [escape_path(cfg, x0)]
        return cache[key]

    model = make_model(cfg, escapes)
    caps = radish_capsules(cfg)
    backend = cfg.collision or "capsules"
    if backend == "capsules":
        collision = collision_of(cfg, model, caps, "capsules")
    else:
        own = world is None
        world = world if world is not None else make_world(cfg)
        collision = collision_of(cfg, model, world)
        if own and isinstance(collision, CollisionBase):
            collision.own(world)
    g_lo, g_hi = goal_box(cfg)
    pts = np.concatenate([np.stack([p0, p1]) for p0, p1, _ in caps])
    reach = float(np.max(np.linalg.norm(pts[:, :2], axis=1))) + cfg.tail_radius + cfg.margin
    top = cfg.bulb_radius + cfg.margin
    low = np.tile([-reach, -reach, float(g_lo[2])], cfg.n_points)
    high = np.tile([reach, reach, top], cfg.n_points)
    return EscapeProblem(
        model=model, collision=collision, low=low, high=high, start=np.asarray(x, float),
        goal=GoalRegion(low=tuple(g_lo), high=tuple(g_hi)),
        resolution=default_resolution(collision.min_feature, cfg.resolution_fraction),
        name=name)


def make_frames(cfg: RadishScenario) -> FrameSet:
    """The frames (see the module docstring), each with its start energy and the
    certified bound of its scripted escape."""
    check(cfg)
    labels = {i: k for k, i in key_frame_indices(cfg.n_frames).items()}
    model, flow = make_model(cfg), band_flow(cfg)
    frames = []
    for i, (z, q) in enumerate(simulate(cfg)):
        x = q.reshape(-1)
        problem = make_problem(cfg, x)  # refuses a start in collision or out of bounds
        goal = model.sample_goal(np.random.default_rng(0), np.asarray(problem.goal.low),
                                 np.asarray(problem.goal.high))
        cert = problem.certify(np.vstack([escape_path(cfg, x, flow), goal[None]]))
        frames.append(Frame(i, labels.get(i, ""), x, params={
            "height": z, "energy": float(model.energy(x)),
            "scripted_bound": cert.cost if cert.valid else math.inf}))
    return FrameSet("radish", frames, coords=model.coordinate_names, meta={
        "how": "quasi-static flow of the band (Eq. 2 + contact penalty): at rest at the waist, "
               "then held in horizontal planes down to the tips (sfx.scenarios.radish)",
        "deterministic": True})


def _build(cfg: RadishScenario, frame: Frame) -> Scene:
    world = make_world(cfg)
    problem = make_problem(cfg, frame.object, name=f"radish[{frame.index}]", world=world)
    return Scene(
        problem=problem, world=world, frame=frame, reference=None,
        reference_note="none in closed form; scripted_bound: the certified cost of pushing "
                       "the band on down and off the tips (an upper bound)",
        camera=Camera(target=(0.0, 0.0, -0.03), distance=0.32, yaw=35.0, pitch=-20.0),
        info={"e_start": problem.e_start,
              "scripted_bound": frame.params.get("scripted_bound", math.nan)})


SPEC = ScenarioSpec(
    name="radish", schema=RadishScenario, make_frames=make_frames, build=_build,
    description="tab-scenarios radish: a rubber band (6 points, 18 DoF) pushed down a bunch "
                "of three radishes towards their tips",
    collision="capsules")
