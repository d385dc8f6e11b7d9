"""A rope loop carrying blood bags, grasped by a three-fingered gripper (``tab-scenarios``
rope, figure ``fig-additional-scenarios`` bottom left: 18 DoF, gravity of the bags only,
RRT*).

Object (:class:`sfx.objects.rope.Rope`): a closed rope loop of 0.6 m, six points joined by
inextensible segments of at most L = 0.1 m (3 x 6 = 18 DoF), the paper's links with k = 0
(Eq. 1) as a loop of points (the model's docstring says why). Masses: 10 g of rope at
every point, and two transfusion bags of 0.45 kg (a 450 mL unit of blood) hung at points 2
and 4: E = sum m_i g z_i (J), 0.96 kg in all. The bags are masses only (the paper counts
their gravity; their shape is not an obstacle); pictures draw them as spheres of water of
their mass.

Fixture: a Robotiq-like three-finger gripper made of capsules (m): a palm of three
capsules (r 25 mm, 0.1 m long) under the palm face; finger A alone on one side of the
palm, fingers B and C (8 cm apart) on the other, 9 cm across from A; each finger three
phalanges (57, 38 and 33 mm, r 11 mm). Gripper frame G: palm face z_G = 0, fingers along
+z_G when open, B and C at x_G = -+0.04, y_G = -0.045, A at y_G = +0.045. Closing by c in
[0, 1] turns the phalanges by c x (0.6, 0.9, 0.6) rad towards the palm's middle.

Motion (scripted, frames evenly in time): the palm faces sideways at first, the fingers
open and horizontal (+x), A on top; the loop hangs over finger A, the bags below it. The
wrist turns the palm up by 90 degrees about the world y axis (the fingers rise to point up,
A ends on the -x side), and from a third of the way on the fingers close to
``closing``. Each frame is the loop at rest (a quasi-static overdamped flow of
E + a stiff penalty on stretched segments + a contact penalty with a 2 mm skin, the
gripper moved in small steps between frames), then projected onto the constraint
(|r_i - r_{i-1}| <= L exactly). Each frame records ``energy`` (J) and ``scripted_bound``
(J): the certified cost (Eq. 4) of the scripted escape :func:`escape_path`: a finger
drags the loop's top point up along finger A and off its tip (the rest of the loop at
rest under gravity, following), then the loop is carried out of the hand and down into
the goal.

Goal: every point in a box below the gripper (lower than every obstacle; any loop shape).
Collision: backend ``capsules`` (exact, compiled segment-capsule tests), wrapped with the
inextensibility constraint (:func:`sfx.collision.constrained.with_constraint`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from sfx.collision.base import CollisionBase
from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet, key_frame_indices
from sfx.geometry import Capsule, Pose, Shape, Sphere, quat_from_z_to
from sfx.objects import G
from sfx.objects.rope import Rope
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

__all__ = ["RopeScenario", "escape_path", "gripper_capsules", "gripper_pose", "make_model",
           "make_problem", "make_world", "scripted_bounds", "simulate"]

Capsules = list[tuple[np.ndarray, np.ndarray, float]]

PALM = ((-0.05, 0.05), (-0.05, 0.0, 0.05), -0.025, 0.025)
"""Palm capsules: x_G range, y_G of each, z_G of their axes, radius (m)."""
FINGER_BASES = {"A": (0.0, 0.06), "B": (-0.04, -0.06), "C": (0.04, -0.06)}
"""(x_G, y_G) of each finger's base on the palm face (m)."""
PHALANGES = (0.057, 0.038, 0.033)
FINGER_RADIUS = 0.011
CLOSE_ANGLES = (0.2, 0.2, 0.2)
HOLD_GAP = 0.03
"""Phalanx turns (rad) at full closing c = 1."""


@dataclass
class RopeScenario(ScenarioConfig):
    """A rope loop of bags grasped by a gripper (module docstring); m, kg, N/m, degrees.

    Attributes
    ----------
    n_points : loop points (3 n DoF; the paper: 18 DoF).
    loop_length : rope length of the loop, m (segments of loop_length / n_points).
    rope_mass : mass at every point, kg.
    bag_mass : mass of each bag, kg; ``bag_points``: the points that carry one.
    turn_deg : the wrist's turn (palm sideways -> up), degrees.
    closing : final closing c of the fingers (0 open, 1 fully closed).
    close_from : fraction of the motion after which the fingers start to close.
    n_frames : frames, evenly in time.
    hook_x : where along finger A (m from its base) the loop hangs at first.
    skin, contact_stiffness, segment_stiffness : the flow's contact skin (m), contact
        penalty (N/m) and stretched-segment penalty (N/m).
    max_step : largest fingertip move between flow runs, m.
    escape_step : step of the scripted escapes' drag and lift, m.
    goal_depth, goal_half_width, margin : the goal box below the gripper and the room
        around everything in the bounds, m.
    resolution_fraction : motion-checking step as a fraction of the thinnest feature.
    collision : backend (null: ``capsules``; ``pybullet``), always with the constraint.
    """

    name: str = "rope"
    n_points: int = 6
    loop_length: float = 0.6
    rope_mass: float = 0.01
    bag_mass: float = 0.45
    bag_points: list[int] = field(default_factory=lambda: [2, 3])
    turn_deg: float = 90.0
    closing: float = 1.0
    close_from: float = 0.0
    n_frames: int = 16
    hook_x: float = 0.07
    skin: float = 0.002
    contact_stiffness: float = 20000.0
    segment_stiffness: float = 20000.0
    max_step: float = 0.002
    escape_step: float = 0.002
    goal_depth: float = problem_field(0.1)
    goal_half_width: float = problem_field(0.1)
    margin: float = problem_field(0.08)
    resolution_fraction: float = problem_field(0.25)


def check(cfg: RopeScenario) -> None:
    """Refuse impossible settings, naming the field, the value and what is valid."""
    for name in ("loop_length", "hook_x", "skin", "max_step", "escape_step", "goal_depth",
                 "goal_half_width", "margin"):
        v = getattr(cfg, name)
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise InvalidConfig(f"scenario.{name}", v, "a positive length in m")
    for name in ("rope_mass", "bag_mass"):
        v = getattr(cfg, name)
        if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
            raise InvalidConfig(f"scenario.{name}", v, "a mass >= 0 in kg")
    for name in ("contact_stiffness", "segment_stiffness", "resolution_fraction"):
        v = getattr(cfg, name)
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise InvalidConfig(f"scenario.{name}", v, "a positive number")
    if not (isinstance(cfg.n_points, int) and cfg.n_points >= 3):
        raise InvalidConfig("scenario.n_points", cfg.n_points, "an integer >= 3")
    if not (isinstance(cfg.n_frames, int) and cfg.n_frames >= 2):
        raise InvalidConfig("scenario.n_frames", cfg.n_frames, "an integer >= 2")
    if any(not (isinstance(i, int) and 0 <= i < cfg.n_points) for i in cfg.bag_points) or len(
            set(cfg.bag_points)) != len(cfg.bag_points):
        raise InvalidConfig("scenario.bag_points", cfg.bag_points,
                            f"distinct point indices in 0..{cfg.n_points - 1}")
    if cfg.rope_mass * cfg.n_points + cfg.bag_mass * len(cfg.bag_points) <= 0:
        raise InvalidConfig("scenario.bag_mass", cfg.bag_mass, "masses that are not all zero")
    if not 0.0 <= cfg.closing <= 1.0:
        raise InvalidConfig("scenario.closing", cfg.closing, "a fraction in [0, 1]")
    if not 0.0 <= cfg.close_from < 1.0:
        raise InvalidConfig("scenario.close_from", cfg.close_from, "a fraction in [0, 1)")
    if not 0.0 <= cfg.turn_deg <= 120.0:
        raise InvalidConfig("scenario.turn_deg", cfg.turn_deg, "an angle in [0, 120] degrees")
    if cfg.hook_x >= sum(PHALANGES):
        raise InvalidConfig("scenario.hook_x", cfg.hook_x,
                            f"a point on finger A: below its length {sum(PHALANGES):.3f} m")


# ----------------------------------------------------------------------------- gripper


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


R0 = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
"""The gripper frame at the start (columns): x_G = world -y, y_G = world -z (finger A below,
B and C on top), z_G = world +x (the fingers horizontal)."""


def gripper_pose(cfg: RopeScenario, t: float) -> tuple[np.ndarray, float]:
    """Rotation (3, 3) of the gripper frame and the fingers' closing at time t in [0, 1]
    (smoothstep in time; the palm-face centre stays at the origin)."""
    s = t * t * (3.0 - 2.0 * t)
    rot = _rot_y(-math.radians(cfg.turn_deg) * s) @ R0
    u = max(0.0, (t - cfg.close_from) / (1.0 - cfg.close_from))
    return rot, cfg.closing * u * u * (3.0 - 2.0 * u)


def finger_axes(closing: float) -> dict[str, np.ndarray]:
    """Each finger's axis polyline in the gripper frame, base to tip (4, 3), m."""
    out = {}
    for name, (x, y) in FINGER_BASES.items():
        side = -1.0 if y > 0 else 1.0  # towards the palm's middle line y_G = 0
        p = np.array([x, y, 0.0])
        pts, phi = [p], 0.0
        for length, angle in zip(PHALANGES, CLOSE_ANGLES, strict=True):
            phi += closing * angle
            p = p + length * np.array([0.0, side * math.sin(phi), math.cos(phi)])
            pts.append(p)
        out[name] = np.array(pts)
    return out


def gripper_capsules(cfg: RopeScenario, t: float) -> Capsules:
    """The gripper at time t as capsule rows ``(p0, p1, radius)`` in the world (m): the
    palm's three capsules, then A's, B's and C's phalanges."""
    rot, c = gripper_pose(cfg, t)
    (x0, x1), ys, zp, rp = PALM
    rows: Capsules = [(rot @ np.array([x0, y, zp]), rot @ np.array([x1, y, zp]), rp) for y in ys]
    for pts in finger_axes(c).values():
        w = pts @ rot.T
        rows += [(w[i], w[i + 1], FINGER_RADIUS) for i in range(len(w) - 1)]
    return rows


def capsule_shapes(capsules: Capsules) -> list[Shape]:
    shapes: list[Shape] = []
    for p0, p1, r in capsules:
        d = np.asarray(p1) - p0
        length = float(np.linalg.norm(d))
        centre = tuple(0.5 * (np.asarray(p0) + p1))
        shapes.append(Sphere(r, pose=Pose(centre)) if length == 0.0 else
                      Capsule(r, length, pose=Pose(centre, quat_from_z_to(d))))
    return shapes


def make_world(cfg: RopeScenario, t: float) -> CollisionWorld:
    """A pybullet world with the gripper at time t (obstacles ``palm``, ``A``, ``B``, ``C``)."""
    from sfx.collision.world import CollisionWorld

    caps = gripper_capsules(cfg, t)
    world = CollisionWorld()
    world.add_obstacle(capsule_shapes(caps[:3]), name="palm", color=(0.25, 0.25, 0.28, 1.0))
    for k, name in enumerate("ABC"):
        world.add_obstacle(capsule_shapes(caps[3 + 3 * k:6 + 3 * k]), name=name,
                           color=(0.45, 0.45, 0.5, 1.0))
    return world


# ----------------------------------------------------------------------------- the loop


def masses(cfg: RopeScenario) -> np.ndarray:
    m = np.full(cfg.n_points, float(cfg.rope_mass))
    m[list(cfg.bag_points)] += cfg.bag_mass
    return m


def make_model(cfg: RopeScenario, escapes: Any = None) -> Rope:
    return Rope(n_points=cfg.n_points, masses=tuple(masses(cfg).tolist()),
                segment_length=cfg.loop_length / cfg.n_points, g=G, escapes=escapes)


def loop_flow(cfg: RopeScenario, capsules: Capsules) -> Any:
    from sfx.scenarios.sim.loop import LoopFlow

    return LoopFlow(capsules, cfg.n_points, cfg.segment_stiffness, cfg.loop_length / cfg.n_points,
                    weights=masses(cfg) * G, skin=cfg.skin, contact_stiffness=cfg.contact_stiffness,
                    closed=True)


def project(q: np.ndarray, length: float, sweeps: int = 200) -> np.ndarray:
    """Shorten stretched segments to ``length`` (Gauss-Seidel; each move splits between
    the two points): the inextensibility constraint, exactly (1e-12 relative slack)."""
    q = np.array(q, float)
    n = len(q)
    target = length * (1.0 - 1e-12)
    for _ in range(sweeps):
        worst = 0.0
        for i in range(n):
            j = (i + 1) % n
            d = q[j] - q[i]
            ln = float(np.linalg.norm(d))
            if ln > target:
                corr = 0.5 * (ln - target) / ln * d
                q[i] += corr
                q[j] -= corr
                worst = max(worst, ln - target)
        if worst <= 0.0:
            break
    return q


def initial_loop(cfg: RopeScenario) -> np.ndarray:
    """The loop hung over fingers B and C at ``hook_x`` before the flow (m), in the plane
    x = hook_x: the first and last points on the outer top of B and C (one segment
    between them), the others down the fingers' outer sides and below."""
    n, seg = cfg.n_points, cfg.loop_length / cfg.n_points
    bx, by = FINGER_BASES["B"]
    r = FINGER_RADIUS + cfg.skin + 1e-3
    top = np.array([0.5 * seg, -by + 0.6 * r])
    rest = (cfg.loop_length - seg) / 2.0  # rope down each side
    pts = []
    k = (n - 2) // 2  # points below the top pair on each side
    for i in range(k):
        w = (i + 1) / k
        pts.append((0.5 * seg + (abs(bx) + 2 * r - 0.5 * seg) * math.sin(math.pi * w) + 0.005,
                    top[1] - 0.95 * rest * w))
    side = [tuple(top)] + pts
    out = [(cfg.hook_x, y, z) for y, z in side]
    if n % 2:
        out.append((cfg.hook_x, 0.0, top[1] - 0.95 * rest - 0.02))
    out += [(cfg.hook_x, -y, z) for y, z in reversed(side)]
    return np.array(out, float)


def simulate(cfg: RopeScenario) -> list[tuple[float, np.ndarray]]:
    """The frames' loop states ``(t, points)`` (see the module docstring)."""
    check(cfg)
    seg = cfg.loop_length / cfg.n_points
    q = initial_loop(cfg)
    q, _ = loop_flow(cfg, gripper_capsules(cfg, 0.0)).run(q, n_steps=200_000, tol=1e-9)
    times = np.linspace(0.0, 1.0, cfg.n_frames)
    out = []
    t_prev = 0.0
    for t in times:
        # small steps: the fingertips move at most max_step between flow runs
        tips_prev = np.array([r[1] for r in gripper_capsules(cfg, t_prev)])
        tips = np.array([r[1] for r in gripper_capsules(cfg, float(t))])
        n_sub = max(1, math.ceil(float(np.max(np.linalg.norm(tips - tips_prev, axis=1)))
                                 / cfg.max_step))
        for k in range(1, n_sub + 1):
            tk = t_prev + (float(t) - t_prev) * k / n_sub
            q, _ = loop_flow(cfg, gripper_capsules(cfg, tk)).run(q, n_steps=2000, tol=1e-7)
        q, _ = loop_flow(cfg, gripper_capsules(cfg, float(t))).run(q, n_steps=200_000, tol=1e-9)
        q = project(q, seg)
        out.append((float(t), q.copy()))
        t_prev = float(t)
    return out


# ----------------------------------------------------------------------------- problem


def obstacles_box(capsules: Capsules) -> tuple[np.ndarray, np.ndarray]:
    """The obstacles' bounding box (m)."""
    lo = np.min([np.minimum(p0, p1) - r for p0, p1, r in capsules], axis=0)
    hi = np.max([np.maximum(p0, p1) + r for p0, p1, r in capsules], axis=0)
    return lo, hi


def bounds(cfg: RopeScenario) -> tuple[np.ndarray, np.ndarray]:
    """The box every loop point stays in (m): the gripper's reach at any time, the hanging
    loop below it and the goal, plus ``margin``."""
    reach = sum(PHALANGES) + 0.08 + 0.3  # the hand, and the escape's carry out of it
    lo = np.array([-reach, -reach, -cfg.loop_length - cfg.goal_depth]) - cfg.margin
    hi = np.array([reach, reach, reach]) + cfg.margin
    return lo, hi


def goal_box(cfg: RopeScenario) -> tuple[np.ndarray, np.ndarray]:
    """The goal: a box under the gripper, below every obstacle at any time (m)."""
    lo, _ = bounds(cfg)
    h = cfg.goal_half_width
    top = lo[2] + cfg.margin + cfg.goal_depth
    return np.array([-h, -h, top - cfg.goal_depth]), np.array([h, h, top])


# ----------------------------------------------------------------------------- escape


def _along(path: np.ndarray, u: float) -> np.ndarray:
    """The point at arc-length fraction ``u`` of a polyline (k, 3)."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)]) / np.sum(seg)
    i = min(int(np.searchsorted(s, u, side="right")) - 1, len(seg) - 1)
    w = (u - s[i]) / max(s[i + 1] - s[i], 1e-15)
    out: np.ndarray = path[i] + w * (path[i + 1] - path[i])
    return out


def _closest_on_polyline(path: np.ndarray, p: np.ndarray) -> tuple[int, float, np.ndarray]:
    """Segment index, parameter and point of the polyline nearest to p."""
    best = (0, 0.0, path[0], math.inf)
    for i in range(len(path) - 1):
        a, d = path[i], path[i + 1] - path[i]
        t = float(np.clip((p - a) @ d / (d @ d), 0.0, 1.0))
        c = a + t * d
        dist = float(np.linalg.norm(p - c))
        if dist < best[3]:
            best = (i, t, c, dist)
    return best[0], best[1], best[2]


def finger_paths(cfg: RopeScenario, t: float, x0: np.ndarray
                 ) -> tuple[list[int], list[np.ndarray]]:
    """The points the escape drags and their paths (each (k, 3), m): every loop point
    resting on a finger (within three skins of its surface; if none, the highest point and
    its nearest finger), along that finger at its start offset from the axis (turned
    with the phalanges) to the tip and 0.05 m beyond."""
    rot, c = gripper_pose(cfg, t)
    axes = {k: v @ rot.T for k, v in finger_axes(c).items()}
    q = np.asarray(x0, float).reshape(cfg.n_points, 3)
    near = []
    for i, p in enumerate(q):
        gaps = {k: float(np.linalg.norm(p - _closest_on_polyline(a, p)[2])) - FINGER_RADIUS
                for k, a in axes.items()}
        k = min(gaps, key=gaps.get)  # type: ignore[arg-type]
        near.append((gaps[k], i, k))
    handles = [(i, k) for g, i, k in near if g < HOLD_GAP]
    if not handles:
        i = int(np.argmax(q[:, 2]))
        handles = [(i, min(near, key=lambda v: v[0] if v[1] == i else math.inf)[2])]
    idx, paths = [], []
    for i, k in handles:
        axis = axes[k]
        j0, _, foot = _closest_on_polyline(axis, q[i])
        offset = q[i] - foot
        pts = [q[i]]
        for j in range(j0, len(axis) - 1):
            d = (axis[j + 1] - axis[j]) / np.linalg.norm(axis[j + 1] - axis[j])
            o = offset - (offset @ d) * d
            o *= np.linalg.norm(offset) / max(float(np.linalg.norm(o)), 1e-12)
            pts.append(axis[j + 1] + o)
        d = (axis[-1] - axis[-2]) / np.linalg.norm(axis[-1] - axis[-2])
        pts.append(pts[-1] + 0.05 * d)
        idx.append(i)
        paths.append(np.array(pts))
    return idx, paths


def _leave(cfg: RopeScenario, caps: Capsules, q: np.ndarray, states: list[np.ndarray],
           out: np.ndarray) -> None:
    """Carry the loop (rigidly) out of the gripper's footprint along ``out`` (horizontal),
    1 cm at a time, then straight down until its lowest point is 1 cm above the goal
    box's floor, and across under the goal box's middle: waypoints appended to
    ``states``."""
    lo, hi = obstacles_box(caps)
    for _ in range(60):
        qlo, qhi = q.min(axis=0), q.max(axis=0)
        if np.any(qhi[:2] < lo[:2] - cfg.skin) or np.any(qlo[:2] > hi[:2] + cfg.skin):
            break
        q = q + 0.01 * out
        states.append(q.reshape(-1).copy())
    g_lo, g_hi = goal_box(cfg)
    down = q + np.array([0.0, 0.0, g_lo[2] + 0.01 - q[:, 2].min()])
    states.append(down.reshape(-1))
    centre = 0.5 * (g_lo + g_hi)
    shift = np.array([centre[0] - q[:, 0].mean(), centre[1] - q[:, 1].mean(), 0.0])
    states.append((down + shift).reshape(-1))


def _horizontal(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    h = np.array([v[0], v[1], 0.0])
    if np.linalg.norm(h) < 1e-3:
        h = np.array([fallback[0], fallback[1], 0.0])
    out: np.ndarray = h / max(float(np.linalg.norm(h)), 1e-12)
    return out


def slide_path(cfg: RopeScenario, t: float, x0: np.ndarray, step: float = 0.002,
               flow_steps: int = 300) -> np.ndarray:
    """Scripted escape 1, the loop slid off the fingers: its points resting on the fingers
    dragged along :func:`finger_paths` off the fingertips in steps of ``step`` (m;
    ``flow_steps`` flow steps after each, the other points following under gravity), then
    carried out of the hand horizontally and down into the goal (:func:`_leave`).
    Waypoints (k, 3 n), the first x0; unchecked."""
    caps = gripper_capsules(cfg, t)
    flow = loop_flow(cfg, caps)
    seg = cfg.loop_length / cfg.n_points
    held, paths = finger_paths(cfg, t, x0)
    q = np.asarray(x0, float).reshape(cfg.n_points, 3).copy()
    states = [np.asarray(x0, float)]
    length = max(float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))) for p in paths)
    n = max(1, math.ceil(length / step))
    for k in range(1, n + 1):
        for i, p in zip(held, paths, strict=True):
            q[i] = _along(p, k / n)
        q = _settle(flow, q, states, seg, flow_steps, held=tuple(held))
    lo, hi = obstacles_box(caps)
    out = _horizontal(np.mean([p[-1] - p[-2] for p in paths], axis=0),
                      q[held].mean(axis=0) - 0.5 * (lo + hi))
    _leave(cfg, caps, q, states, out)
    return np.asarray(states)


def _settle(flow: Any, q: np.ndarray, states: list[np.ndarray], seg: float, n_steps: int,
            record: float = 0.0015, chunk: int = 25, **kw: Any) -> np.ndarray:
    """Run the flow from ``q`` for up to ``n_steps`` steps in chunks, appending a state
    (on the constraint) whenever a point has moved ``record`` (m) since the last one."""
    last = states[-1].reshape(q.shape)
    for _ in range(max(1, n_steps // chunk)):
        q, steps = flow.run(q, n_steps=chunk, tol=1e-7, **kw)
        if float(np.max(np.linalg.norm(q - last, axis=1))) > record:
            q = project(q, seg)
            states.append(q.reshape(-1).copy())
            last = q
        if steps < chunk:
            break
    q = project(q, seg)
    if float(np.max(np.abs(q - last))) > 0.0:
        states.append(q.reshape(-1).copy())
    return q


def lift_path(cfg: RopeScenario, t: float, x0: np.ndarray, step: float = 0.002,
              flow_steps: int = 300, pull: float = 300.0) -> np.ndarray:
    """Scripted escape 2, the loop and its bags lifted out of the hand: springs of ``pull``
    (N/m, weak against the contacts) draw every point along the fingers' direction (the
    gripper's z_G) to 4 cm beyond the fingertips, the targets moving in steps of ``step``
    (m) and the flow keeping the loop off the gripper (points under a curled finger slide
    along it), then the loop is carried out of the hand and down into the goal
    (:func:`_leave`). Waypoints (k, 3 n), the first x0; unchecked."""
    caps = gripper_capsules(cfg, t)
    flow = loop_flow(cfg, caps)
    seg = cfg.loop_length / cfg.n_points
    rot, _ = gripper_pose(cfg, t)
    up = rot[:, 2]
    ends = np.concatenate([np.stack([p0, p1]) for p0, p1, _ in caps])
    top = float(np.max(ends @ up)) + FINGER_RADIUS + 0.04
    q0 = np.asarray(x0, float).reshape(cfg.n_points, 3).copy()
    final = q0 + np.maximum(top - q0 @ up, 0.0)[:, None] * up
    n = max(1, math.ceil(float(np.max(np.linalg.norm(final - q0, axis=1))) / step))
    q, states = q0.copy(), [np.asarray(x0, float)]
    for k in range(1, n + 1):
        q = _settle(flow, q, states, seg, flow_steps, targets=q0 + (final - q0) * k / n,
                    target_stiffness=pull)
    for _ in range(20):  # until every point is past the fingertips
        if np.all(q @ up > top - 0.02):
            break
        q = _settle(flow, q, states, seg, 10 * flow_steps, targets=final,
                    target_stiffness=pull)
    lo, hi = obstacles_box(caps)
    _leave(cfg, caps, q, states, _horizontal(up, q.mean(axis=0) - 0.5 * (lo + hi)))
    return np.asarray(states)


ESCAPES = {"slide": slide_path, "lift": lift_path}
"""The scripted escapes, by name."""


def escape_path(cfg: RopeScenario, t: float, x0: np.ndarray, kind: str = "slide",
                ) -> np.ndarray:
    """The scripted escape ``kind`` (:data:`ESCAPES`) from ``x0`` at time ``t``."""
    return ESCAPES[kind](cfg, t, x0, step=cfg.escape_step)


def scripted_bounds(cfg: RopeScenario, t: float, problem: EscapeProblem) -> dict[str, float]:
    """The certified cost C(sigma) (Eq. 4, J) of each scripted escape from the problem's
    start, ending at a goal state (inf where a path does not certify)."""
    goal = problem.model.sample_goal(np.random.default_rng(0), np.asarray(problem.goal.low),
                                     np.asarray(problem.goal.high))
    out = {}
    for kind in ESCAPES:
        cert = problem.certify(np.vstack([escape_path(cfg, t, problem.start, kind), goal[None]]))
        out[kind] = cert.cost if cert.valid else math.inf
    return out


# ----------------------------------------------------------------------------- scenes


def make_problem(cfg: RopeScenario, t: float, x: np.ndarray, name: str = "rope",
                 world: CollisionWorld | None = None) -> EscapeProblem:
    """The escape problem of the loop at ``x`` with the gripper at time ``t``: exact capsule
    tests (backend ``capsules`` on :func:`gripper_capsules`) or the configured backend
    among ``world``'s obstacles (a new :func:`make_world`, owned by the test, if none is
    given), with the inextensibility constraint added. The model's first seed motions are
    the scripted escapes (computed when first asked for)."""
    from sfx.collision.constrained import with_constraint

    check(cfg)
    cache: dict[bytes, list[np.ndarray]] = {}

    def escapes(x0: np.ndarray) -> list[np.ndarray]:
        key = np.asarray(x0, float).tobytes()
        if key not in cache:
            cache[key] = [escape_path(cfg, t, x0, kind) for kind in ESCAPES]
        return cache[key]

    model = make_model(cfg, escapes)
    caps = gripper_capsules(cfg, t)
    backend = cfg.collision or "capsules"
    if backend == "capsules":
        inner = collision_of(cfg, model, caps, "capsules")
    else:
        own = world is None
        world = world if world is not None else make_world(cfg, t)
        inner = collision_of(cfg, model, world)
        if own and isinstance(inner, CollisionBase):
            inner.own(world)
    collision = with_constraint(inner, model.overstretched)
    lo, hi = bounds(cfg)
    g_lo, g_hi = goal_box(cfg)
    return EscapeProblem(
        model=model, collision=collision, low=np.tile(lo, cfg.n_points),
        high=np.tile(hi, cfg.n_points), start=np.asarray(x, float),
        goal=GoalRegion(low=tuple(g_lo), high=tuple(g_hi)),
        resolution=default_resolution(collision.min_feature, cfg.resolution_fraction),
        name=name)


def make_frames(cfg: RopeScenario) -> FrameSet:
    """The frames (module docstring), each with the time, the gripper's closing, the start
    energy and the certified bounds of the scripted escapes (J)."""
    check(cfg)
    labels = {i: k for k, i in key_frame_indices(cfg.n_frames).items()}
    model = make_model(cfg)
    frames = []
    for i, (t, q) in enumerate(simulate(cfg)):
        x = q.reshape(-1)
        problem = make_problem(cfg, t, x)  # refuses a start in collision or out of bounds
        bounds_ = scripted_bounds(cfg, t, problem)
        frames.append(Frame(i, labels.get(i, ""), x, params={
            "t": t, "closing": gripper_pose(cfg, t)[1], "energy": float(model.energy(x)),
            **{f"{k}_bound": v for k, v in bounds_.items()},
            "scripted_bound": min(bounds_.values())}))
    return FrameSet("rope", frames, coords=model.coordinate_names, meta={
        "how": "quasi-static flow of the loop (gravity + stiff segments + contact penalty) as "
               "the scripted gripper turns and closes, projected onto |r_i - r_i-1| <= L "
               "(sfx.scenarios.rope)", "deterministic": True})


def _build(cfg: RopeScenario, frame: Frame) -> Scene:
    t = float(frame.params["t"])
    world = make_world(cfg, t)
    problem = make_problem(cfg, t, frame.object, name=f"rope[{frame.index}]", world=world)
    return Scene(
        problem=problem, world=world, frame=frame, reference=None,
        reference_note="none in closed form; scripted_bound: the lower certified cost of two "
                       "scripted escapes (slid off the fingers, lifted out): an upper bound",
        camera=Camera(target=(0.0, 0.0, -0.02), distance=0.55, yaw=50.0, pitch=-20.0),
        info={"e_start": problem.e_start,
              "scripted_bound": frame.params.get("scripted_bound", math.nan)})


def _frame_params(cfg: RopeScenario) -> dict[str, Any]:
    """The frame parameters: the config's fields and a hash of the gripper's geometry and
    the escapes' constants (frames follow them)."""
    import hashlib
    import json

    from sfx.scenarios.base import frame_fields

    check(cfg)
    blob = json.dumps([PALM, FINGER_BASES, PHALANGES, FINGER_RADIUS, CLOSE_ANGLES, HOLD_GAP,
                       R0.tolist(), sorted(ESCAPES)])
    return frame_fields(cfg) | {"geometry": hashlib.sha256(blob.encode()).hexdigest()[:12]}


SPEC = ScenarioSpec(
    name="rope", schema=RopeScenario, make_frames=make_frames, build=_build,
    frame_params=_frame_params,
    description="tab-scenarios rope: a loop of two blood bags (6 points, 18 DoF) grasped by a "
                "three-fingered gripper that turns its palm up and closes",
    collision="capsules")
