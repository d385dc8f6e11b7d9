"""The mask scenario (figure ``fig-qual`` top): a mask strap hooked behind an ear.

Object: an open elastic strap (:class:`sfx.models.Band`, Eq. 2, elastic energy only),
6 free points between two ends fixed at the mask edge (18 DoF), k = 1.6 N/m on all seven
springs, rest lengths [0.5, 0.05, 0.05, 0.1, 0.1, 0.1, 0.52] m (design.md). A strap is in
collision when any of its seven segments (those to the fixed ends too) touches an obstacle.

Axes: x forward (to the face), y out of the side of the head, z up; metres, at the scale
of the published model (the ear ~0.32 x 0.57 m, about 9 times a real one).

Geometry (one sphere and capsules, built in code):

* head: a sphere of radius 1.2 centred at (-0.1, -1.2, 0), tangent to y = 0 near the ear
  (flatter than a real head, so the strap's long straight segments clear the cheek).
* ear: a D-shaped flap attached to the head along its straight front edge, the root (a
  capsule of r 0.05 on the axis x = 0.08, y = -0.04, sunk into the head, z in
  [-0.22, 0.25]). The rim (16 capsules, r 0.04) runs behind it along (0.08 - 0.235 cos p,
  -0.04 + 0.305 cos p, 0.015 + 0.235 sin p), p in [-pi/2, pi/2]: the flap flares back and
  out, 0.3 off the head at the back. Horizontal ribs (r 0.035) from the root axis to the
  11 middle rim joints close it (neighbours overlap: no segment passes through; near the
  top and bottom root and rim overlap by themselves). Box 0.325 front-back x 0.57 tall x
  0.395 across (published: ~0.32 x 0.57 x 0.56). The strap sits in the wedge between the
  flap and the head.
* mask edge: the strap's ends are fixed at (0.62, -0.17, +-0.36), 0.13 off the cheek in
  front of the ear. The mask does not move (held, as in the paper); it and the hand are
  not obstacles.

Collision: backend ``capsules`` (:class:`sfx.collision.capsules.CapsuleWorld`), the exact
segment-capsule test screened by bounding boxes (~1.5 us per strap). The Scene's
pybullet world holds the same shapes (pictures, cross-checks in the tests).

Frames (deterministic, no random numbers): a quasi-static overdamped gradient flow
x <- x - a grad F, F = E_b + a contact penalty 1/2 k_c max(r + skin - d, 0)^2 over every
segment-capsule pair (d their distance; the 0.035 m skin, a strap's half-thickness at
this scale, keeps frames collision-free). Two fingers hold points 1 and 6 and carry them
(frames evenly along their paths, the other points following and settling) from beside
the face, strap slack, back past the outside of the ear (one finger above it, one below)
and in behind it. Then the strap is released and contracts into the wedge; released
frames are taken after growing numbers of steps, until it is at rest. Each frame records
its start energy ``energy`` (J) and ``removal_bound`` (J, :func:`removal_bound`): a
certified upper bound from a scripted removal, 0 until the strap is hooked.

Goal ("the strap relaxed away from the head"; as in the paper, zero energy, from where the
mask can be taken away without stretching): all free points in a 0.08 m box around
(0.6, 0, 0), in front of the ear and >= 0.13 m off the cheek, with E = 0. Without gravity
the "goal below the obstacles" rule does not apply. No closed-form reference exists.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import partial
from typing import TYPE_CHECKING

import numpy as np

from sfx.collision.base import CollisionBase
from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.geometry import Capsule, Pose, Sphere, quat_from_z_to
from sfx.objects import Band
from sfx.problem import EscapeProblem, GoalRegion, default_resolution
from sfx.scenarios.base import Camera, ScenarioConfig, ScenarioSpec, Scene, collision_of

if TYPE_CHECKING:
    from sfx.collision.world import CollisionWorld


def __getattr__(name: str) -> object:
    """``StrapWorld`` moved to :mod:`sfx.collision.capsules` (imported on first use)."""
    if name == "StrapWorld":
        from sfx.collision.capsules import StrapWorld

        return StrapWorld
    raise AttributeError(f"module 'sfx.scenarios.mask' has no attribute {name!r}")

REST_LENGTHS = (0.5, 0.05, 0.05, 0.1, 0.1, 0.1, 0.52)
"""Rest lengths of the seven springs, mask end to mask end (m)."""
MASK_TOP = (0.62, -0.17, 0.36)
MASK_BOTTOM = (0.62, -0.17, -0.36)
"""The strap's fixed end points at the mask edge (m)."""

HEAD_CENTRE = (-0.1, -1.2, 0.0)
HEAD_RADIUS = 1.2
EAR_ROOT_X, EAR_ROOT_Y = 0.08, -0.04
"""The root axis (m): vertical at (x, y), sunk 0.04 m into the head."""
EAR_Z = (-0.22, 0.25)
"""Bottom and top of the root axis (m)."""
EAR_BACK, EAR_OUT = 0.235, 0.305
"""How far the rim's axis reaches behind (-x) and out of (+y) the root axis (m)."""
ROOT_RADIUS, RIM_RADIUS, RIB_RADIUS = 0.05, 0.04, 0.035
N_RIM = 16
"""Capsules along the rim (ribs end at its joints 3 to 13)."""

TOP_FINGER = ((0.5, 0.25, 0.2), (0.15, 0.5, 0.45), (-0.35, 0.45, 0.45), (-0.35, 0.08, 0.42))
BOTTOM_FINGER = ((0.5, 0.25, -0.2), (0.15, 0.5, -0.45), (-0.35, 0.45, -0.43), (-0.35, 0.08, -0.38))
"""Waypoints (m) of the fingers holding points 1 and 6 while the strap is carried."""
REMOVAL = ((-0.3, 0.1, 0.0), (-0.3, 0.45, 0.0), (0.3, 0.45, 0.0), (0.6, 0.0, 0.0))
"""Waypoints (m) of the finger that takes point 4 off the ear (:func:`removal_bound`)."""

LOW = (-0.45, -0.25, -0.55)
HIGH = (0.72, 0.6, 0.55)
"""C-space bounds of every free point (m)."""

Capsules = list[tuple[np.ndarray, np.ndarray, float]]


# ----------------------------------------------------------------------------- geometry


def rim_points(n: int = N_RIM) -> np.ndarray:
    """The rim's axis, ``n + 1`` joints equally spaced in arc length, bottom to top (m)."""
    p = np.linspace(-0.5 * math.pi, 0.5 * math.pi, 4001)
    zc, h = 0.5 * (EAR_Z[0] + EAR_Z[1]), 0.5 * (EAR_Z[1] - EAR_Z[0])
    c = np.stack([EAR_ROOT_X - EAR_BACK * np.cos(p), EAR_ROOT_Y + EAR_OUT * np.cos(p),
                  zc + h * np.sin(p)], 1)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(c, axis=0), axis=1))])
    u = np.interp(np.linspace(0.0, s[-1], n + 1), s, p)
    return np.stack([EAR_ROOT_X - EAR_BACK * np.cos(u), EAR_ROOT_Y + EAR_OUT * np.cos(u),
                     zc + h * np.sin(u)], 1)


def ear_capsules() -> Capsules:
    """The auricle as capsules ``(p0, p1, radius)``: root, rim, then the ribs (m)."""
    rim = rim_points()
    root = [(np.array([EAR_ROOT_X, EAR_ROOT_Y, EAR_Z[0]]),
             np.array([EAR_ROOT_X, EAR_ROOT_Y, EAR_Z[1]]), ROOT_RADIUS)]
    rims = [(rim[i], rim[i + 1], RIM_RADIUS) for i in range(len(rim) - 1)]
    ribs = [(np.array([EAR_ROOT_X, EAR_ROOT_Y, q[2]]), q, RIB_RADIUS) for q in rim[3:-3]]
    return root + rims + ribs


def head_capsules() -> Capsules:
    """The head: one sphere, a capsule of zero length."""
    c = np.asarray(HEAD_CENTRE, float)
    return [(c, c.copy(), HEAD_RADIUS)]


def obstacle_capsules() -> Capsules:
    """Every obstacle of the scene: head first, then the ear."""
    return head_capsules() + ear_capsules()


def capsule_shapes(capsules: Capsules) -> list[Sphere | Capsule]:
    """pybullet shapes of the same capsules (a zero-length capsule is a sphere)."""
    shapes: list[Sphere | Capsule] = []
    for p0, p1, r in capsules:
        d, centre = np.asarray(p1) - p0, tuple(0.5 * (np.asarray(p0) + p1))
        length = float(np.linalg.norm(d))
        shapes.append(Sphere(r, pose=Pose(centre)) if length == 0.0 else
                      Capsule(r, length, pose=Pose(centre, quat_from_z_to(d))))
    return shapes


def make_world() -> CollisionWorld:
    """A pybullet world with the head and the ear (obstacles ``head`` and ``ear``)."""
    from sfx.collision.world import CollisionWorld

    world = CollisionWorld()
    world.add_obstacle(capsule_shapes(head_capsules()), name="head", color=(0.85, 0.7, 0.6, 1))
    world.add_obstacle(capsule_shapes(ear_capsules()), name="ear", color=(0.8, 0.6, 0.5, 1))
    return world


# ----------------------------------------------------------------------------- config


@dataclass
class MaskScenario(ScenarioConfig):
    """A mask strap hooked behind an ear (18 DoF, elastic); see the module docstring.

    Attributes
    ----------
    stiffness : spring constant k of every spring, N/m.
    rest_lengths : the seven rest lengths, mask top to mask bottom, m.
    n_frames : frames in all; ``n_carried`` of them while the fingers hold the strap.
    step : gradient-flow step a while no contact is near, m/N (capped at ``max_move``).
    max_move : largest move of a point in one flow step, m.
    contact_stiffness : penalty stiffness k_c of the contact skin, N/m.
    skin : thickness of the contact skin around every obstacle, m.
    settle_steps : flow steps after each carried frame's last finger move.
    release_steps : flow steps before the first released frame; each further released
        frame takes ``release_growth`` times the steps of the one before.
    goal_centre, goal_half_width : goal box of every free point, m.
    resolution_fraction : motion-checking step as a fraction of the thinnest obstacle.
    collision : backend (null: ``capsules``, the exact compiled test; ``pybullet``).
    """

    name: str = "mask"
    stiffness: float = 1.6
    rest_lengths: list[float] = field(default_factory=lambda: list(REST_LENGTHS))
    n_frames: int = 44
    n_carried: int = 20
    step: float = 0.05
    max_move: float = 0.002
    contact_stiffness: float = 100.0
    skin: float = 0.035
    settle_steps: int = 300
    release_steps: int = 20
    release_growth: float = 1.15
    goal_centre: list[float] = field(default_factory=lambda: [0.6, 0.0, 0.0])
    goal_half_width: float = 0.04
    resolution_fraction: float = 0.25


def _check(cfg: MaskScenario) -> None:
    def positive(name: str, value: float, valid: str = "a positive number") -> None:
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise InvalidConfig(f"scenario.{name}", value, valid)

    positive("stiffness", cfg.stiffness, "a positive spring constant in N/m")
    rest = np.asarray(cfg.rest_lengths, float)
    if rest.shape != (7,) or not np.all(np.isfinite(rest)) or np.any(rest <= 0):
        raise InvalidConfig("scenario.rest_lengths", cfg.rest_lengths,
                            "seven positive lengths in m (6 free points, 7 springs)")
    for name in ("step", "max_move", "contact_stiffness", "skin", "goal_half_width",
                 "resolution_fraction"):
        positive(name, getattr(cfg, name))
    if not 1.0 <= cfg.release_growth <= 3.0:
        raise InvalidConfig("scenario.release_growth", cfg.release_growth, "a factor in [1, 3]")
    if not (isinstance(cfg.n_carried, int) and isinstance(cfg.n_frames, int)
            and 2 <= cfg.n_carried < cfg.n_frames):
        raise InvalidConfig("scenario.n_carried", cfg.n_carried,
                            f"an integer in [2, n_frames = {cfg.n_frames})")
    for name in ("settle_steps", "release_steps"):
        if not (isinstance(getattr(cfg, name), int) and getattr(cfg, name) >= 1):
            raise InvalidConfig(f"scenario.{name}", getattr(cfg, name), "an integer >= 1")
    if len(cfg.goal_centre) != 3:
        raise InvalidConfig("scenario.goal_centre", cfg.goal_centre, "three numbers (m)")


def make_model(cfg: MaskScenario, goal_energy: float = 0.0) -> Band:
    """The strap: 6 free points, both ends fixed at the mask edge."""
    return Band(n_points=6, stiffness=float(cfg.stiffness),
                rest_lengths=tuple(float(v) for v in cfg.rest_lengths), closed=False,
                fixed_start=MASK_TOP, fixed_end=MASK_BOTTOM, goal_energy=goal_energy)


# ----------------------------------------------------------------------------- simulation


class StrapFlow:
    """Overdamped flow of the strap's free points under springs and contact penalties."""

    def __init__(self, cfg: MaskScenario, capsules: Capsules) -> None:
        p0, p1 = np.array([c[0] for c in capsules]), np.array([c[1] for c in capsules])
        r, skin = np.array([c[2] for c in capsules]), float(cfg.skin)
        reach = (r + skin)[:, None]
        self.args = (float(cfg.stiffness), np.asarray(cfg.rest_lengths, float), p0, p1, r,
                     np.minimum(p0, p1) - reach, np.maximum(p0, p1) + reach, skin,
                     float(cfg.contact_stiffness))
        self.q = np.array([MASK_TOP, *[(0.0, 0.0, 0.0)] * 6, MASK_BOTTOM], float)
        self.step, self.max_move = float(cfg.step), float(cfg.max_move)
        self.step_contact = 0.5 / float(cfg.contact_stiffness)
        from sfx.scenarios.sim.strap import flow_gradient

        self._gradient = flow_gradient

    def run(self, pts: np.ndarray, n_steps: int, held: tuple[int, ...] = ()) -> np.ndarray:
        """``n_steps`` flow steps from ``pts``; points ``held`` (by the fingers) stay put."""
        q = self.q
        q[1:-1] = pts
        free = np.ones(len(pts), bool)
        free[list(held)] = False
        for _ in range(n_steps):
            grad, touching = self._gradient(q, *self.args)
            move = -(self.step_contact if touching else self.step) * grad[1:-1][free]
            top = float(np.max(np.linalg.norm(move, axis=1)))
            if top > self.max_move:
                move *= self.max_move / top
            q[1:-1][free] += move
        return q[1:-1].copy()


def _along(path: np.ndarray, u: float) -> np.ndarray:
    """The point at arc-length fraction ``u`` of a polyline."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)]) / np.sum(seg)
    i = min(int(np.searchsorted(s, u, side="right")) - 1, len(seg) - 1)
    w = (u - s[i]) / (s[i + 1] - s[i])
    return path[i] + w * (path[i + 1] - path[i])


def simulate(cfg: MaskScenario, n_frames: int | None = None) -> list[tuple[np.ndarray, int]]:
    """The first ``n_frames`` (default all) strap configurations and their flow steps."""
    _check(cfg)
    n_frames = cfg.n_frames if n_frames is None else min(n_frames, cfg.n_frames)
    flow = StrapFlow(cfg, obstacle_capsules())
    top, bottom = np.asarray(TOP_FINGER, float), np.asarray(BOTTOM_FINGER, float)
    pts = np.linspace(top[0], bottom[0], 6)
    out: list[tuple[np.ndarray, int]] = []
    steps, u_prev = 0, 0.0
    total = max(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)) for p in (top, bottom))
    for f in range(min(n_frames, cfg.n_carried)):
        u = f / (cfg.n_carried - 1)
        n_sub = max(1, math.ceil((u - u_prev) * total / (0.5 * cfg.max_move)))
        for j in range(1, n_sub + 1):
            v = u_prev + (u - u_prev) * j / n_sub
            pts[0], pts[-1] = _along(top, v), _along(bottom, v)
            pts = flow.run(pts, 1, held=(0, 5))
        pts = flow.run(pts, cfg.settle_steps, held=(0, 5))
        steps, u_prev = steps + n_sub + cfg.settle_steps, u
        out.append((pts.copy(), steps))
    for j in range(n_frames - cfg.n_carried):
        k = round(cfg.release_steps * cfg.release_growth**j)
        pts, steps = flow.run(pts, k), steps + k
        out.append((pts.copy(), steps))
    return out


def _drag(cfg: MaskScenario, problem: EscapeProblem,
          legs: tuple[tuple[int, tuple[tuple[float, float, float], ...]], ...]) -> np.ndarray:
    """Fingers drag free points one after another: each leg ``(point, waypoints)`` moves
    that point from where it is along ``waypoints`` (m) while the points of earlier legs
    stay where their legs left them; the other points follow the flow (two steps per
    1 mm of the finger). Then the strap relaxes (2000 steps) and moves straight to a
    relaxed goal state. The path keeps every 10th state (and the last ones)."""
    lo, hi = np.asarray(problem.goal.low), np.asarray(problem.goal.high)
    goal = problem.model.sample_goal(np.random.default_rng(0), lo, hi)
    flow = StrapFlow(cfg, obstacle_capsules())
    pts = problem.start.reshape(6, 3).copy()
    states = [problem.start]
    held: tuple[int, ...] = ()
    for point, waypoints in legs:
        finger = np.array([pts[point], *waypoints])
        n = math.ceil(np.sum(np.linalg.norm(np.diff(finger, axis=0), axis=1))
                      / (0.5 * cfg.max_move))
        held = (*held, point)
        for i in range(1, n + 1):
            pts[point] = _along(finger, i / n)
            pts = flow.run(pts, 2, held=held)
            if i % 10 == 0 or i == n:
                states.append(pts.reshape(-1).copy())
    states += [flow.run(pts, 2000).reshape(-1), goal]
    return np.array(states)


OVER_TOP = ((-0.12, 0.06, 0.42), (0.3, 0.0, 0.42), (0.6, 0.0, 0.0))
UNDER_BOTTOM = ((-0.12, 0.06, -0.42), (0.3, 0.0, -0.42), (0.6, 0.0, 0.0))
"""Finger routes (m) over the top and under the bottom of the ear (:func:`removal_paths`)."""
ROUTES = (("around the rim", REMOVAL, ((3,), (2,))),
          ("over the top", OVER_TOP, ((1, 2, 3, 4), (2, 1, 3, 4))),
          ("under the bottom", UNDER_BOTTOM, ((4, 3, 2, 1), (3, 4, 2, 1))))
"""Scripted removals: a route and the orders (0-based free points) in which fingers drag
points along it, one after another."""


def removal_paths(cfg: MaskScenario, problem: EscapeProblem,
                  routes: tuple = ROUTES) -> Iterator[tuple[str, np.ndarray]]:
    """Scripted removals of the strap (unchecked; :mod:`sfx.seeds` certifies them): the
    straight edge to a relaxed goal state, then fingers dragging free points one after
    another along each of ``routes`` (around the rim, over the top, under the bottom of
    the ear) while the others follow the flow (:func:`_drag`). The problem's seed
    motions."""
    lo, hi = np.asarray(problem.goal.low), np.asarray(problem.goal.high)
    goal = problem.model.sample_goal(np.random.default_rng(0), lo, hi)
    yield "straight to a relaxed strap", np.array([problem.start, goal])
    for route, waypoints, orders in routes:
        for order in orders:
            names = ", ".join(str(i + 1) for i in order)
            yield (f"point{'s' if len(order) > 1 else ''} {names} dragged {route}",
                   _drag(cfg, problem, tuple((i, waypoints) for i in order)))


def removal_bound(cfg: MaskScenario, problem: EscapeProblem) -> float:
    """A certified upper bound (J, Eq. 4) of a frame's escape energy from two scripted paths.

    (a) Straight to a relaxed goal state. (b) A finger drags point 4 along ``REMOVAL``:
    back behind the rim, out, forward past the ear, to the goal box; the other points
    follow the flow; then the strap relaxes and moves straight to that goal state. The
    better certified path counts (inf if neither is valid). Deterministic. (The frames'
    ``removal_bound``; the problem's seed motions, :func:`removal_paths`, try more routes.)
    """
    paths = [path for _, path in removal_paths(cfg, problem, routes=ROUTES[:1])][:2]
    return min((c.cost for c in map(problem.certify, paths) if c.valid), default=math.inf)


def _frames(cfg: MaskScenario) -> FrameSet:
    model = make_model(cfg)
    frames = []
    for i, (pts, steps) in enumerate(simulate(cfg)):
        x = pts.reshape(-1)
        problem = make_problem(cfg, x)  # refuses a start in collision or out of bounds
        frames.append(Frame(i, "", x, params={
            "released": float(i >= cfg.n_carried), "flow_steps": float(steps),
            "energy": float(model.energy(x)), "removal_bound": removal_bound(cfg, problem)}))
    meta = {"how": "quasi-static overdamped gradient flow (springs + contact penalty), fingers "
                   "carry points 1 and 6 over/under the ear, then release (sfx.scenarios.mask)",
            "deterministic": True}
    return FrameSet("mask", frames, meta=meta, coords=model.coordinate_names)


def _frame_params(cfg: MaskScenario) -> dict:
    _check(cfg)
    keys = ("stiffness", "rest_lengths", "n_frames", "n_carried", "step", "max_move",
            "contact_stiffness", "skin", "settle_steps", "release_steps", "release_growth",
            "goal_centre", "goal_half_width", "resolution_fraction")
    out = {k: getattr(cfg, k) for k in keys}
    out["rest_lengths"] = [float(v) for v in cfg.rest_lengths]
    out["goal_centre"] = [float(v) for v in cfg.goal_centre]
    shapes = [[*map(float, p0), *map(float, p1), float(r)] for p0, p1, r in obstacle_capsules()]
    blob = json.dumps([shapes, MASK_TOP, MASK_BOTTOM, TOP_FINGER, BOTTOM_FINGER, REMOVAL, LOW,
                       HIGH])
    out["geometry"] = hashlib.sha256(blob.encode()).hexdigest()[:12]  # frames follow it
    return out


# ----------------------------------------------------------------------------- problem


def box_distances(capsules: Capsules, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Distance (m) from each capsule's axis segment to the box ``lo..hi`` (0: it enters).

    The distance from a point moving along a segment to a convex box is convex in the
    segment parameter, so a ternary search on every segment at once finds its minimum.
    """
    p0 = np.array([c[0] for c in capsules], float)
    d = np.array([c[1] for c in capsules], float) - p0

    def dist(t: np.ndarray) -> np.ndarray:
        q = p0 + t[:, None] * d
        return np.linalg.norm(q - np.clip(q, lo, hi), axis=1)

    a, b = np.zeros(len(p0)), np.ones(len(p0))
    for _ in range(80):
        m1, m2 = a + (b - a) / 3, b - (b - a) / 3
        left = dist(m1) <= dist(m2)
        a, b = np.where(left, a, m1), np.where(left, m2, b)
    return np.minimum.reduce([dist(a), dist(np.zeros(len(p0))), dist(np.ones(len(p0)))])


def check_goal(cfg: MaskScenario, model: Band, capsules: Capsules) -> None:
    """Refuse a goal box that overlaps an obstacle or holds no relaxed strap."""
    c, h = np.asarray(cfg.goal_centre, float), float(cfg.goal_half_width)
    gap = box_distances(capsules, c - h, c + h) - np.array([cap[2] for cap in capsules])
    if np.any(gap < 0):
        i = int(np.argmin(gap))
        what = "the head" if i == 0 else "the ear"
        raise InvalidConfig("scenario.goal_centre", cfg.goal_centre,
                            f"a goal box (half width {h:g} m) clear of the obstacles: it "
                            f"reaches {-gap[i]:.3g} m into {what}")
    try:
        model.sample_goal(np.random.default_rng(0), c - h, c + h)
    except ValueError:
        raise InvalidConfig(
            "scenario.goal_centre", cfg.goal_centre,
            f"a goal box (half width {h:g} m) where the strap can lie relaxed (goal energy "
            f"0 <= E(x_init)): within rest_lengths of its ends {MASK_TOP} and {MASK_BOTTOM}",
        ) from None


def make_problem(cfg: MaskScenario, x: np.ndarray, name: str = "mask",
                 world: CollisionWorld | None = None) -> EscapeProblem:
    """The escape problem of the strap at ``x``: exact capsule tests (backend ``capsules``
    on :func:`obstacle_capsules`), or the configured backend among ``world``'s obstacles
    (a new :func:`make_world`, owned by the test, if none is given)."""
    _check(cfg)
    model = make_model(cfg)
    check_goal(cfg, model, obstacle_capsules())
    backend = cfg.collision or "capsules"
    if backend == "capsules":  # the rows themselves, not their pybullet shapes
        collision = collision_of(cfg, model, obstacle_capsules(), "capsules")
    else:
        own = world is None
        world = world if world is not None else make_world()
        collision = collision_of(cfg, model, world)
        if own and isinstance(collision, CollisionBase):
            collision.own(world)
    c, h = np.asarray(cfg.goal_centre, float), float(cfg.goal_half_width)
    return EscapeProblem(
        model=model, collision=collision, low=np.tile(LOW, 6), high=np.tile(HIGH, 6),
        start=np.asarray(x, float), goal=GoalRegion(low=tuple(c - h), high=tuple(c + h)),
        resolution=default_resolution(collision.min_feature, cfg.resolution_fraction),
        name=name, seed_motions=(partial(removal_paths, cfg),))


def _build(cfg: MaskScenario, frame: Frame) -> Scene:
    world = make_world()
    problem = make_problem(cfg, frame.object, name=f"mask/{frame.index}", world=world)
    return Scene(
        problem=problem, world=world, frame=frame, reference=None,
        reference_note="none in closed form: zero until the strap is hooked behind the ear",
        camera=Camera(target=(0.0, 0.1, 0.0), distance=1.3, yaw=140.0, pitch=-15.0),
        info={"e_start": problem.e_start, "released": bool(frame.params.get("released", 0)),
              "removal_bound": frame.params.get("removal_bound", math.nan)},
    )


SPEC = ScenarioSpec(
    name="mask", schema=MaskScenario, make_frames=_frames, build=_build,
    frame_params=_frame_params,
    description="mask strap (open band, 18 DoF) hooked behind an ear: 44 frames",
    collision="capsules")
