"""A Rubik cube examined between two grippers (the paper's first figure, scenario 7,
``tab-scenarios`` and ``fig-additional-scenarios``, fourth row): a rigid body (6 DoF,
E = m g z), caged for part of the sequence.

Geometry (m, kg; gravity along -z):

* cube: ``cube_size`` 0.057 (a standard 3x3 Rubik cube), ``cube_mass`` 0.09, a box about
  its centre of mass.
* grippers (Robotiq-like two-finger grippers, obstacles ``a_palm``, ``a_finger_p``,
  ``a_finger_n``, ``b_palm``, ``b_finger_p``, ``b_finger_n``): a palm block
  ``palm_size`` 0.09 x 0.048 x 0.02 whose face is the gripper frame's z = 0 plane, and two
  finger pads ``finger_thickness`` 0.01 thick and ``finger_width`` 0.022 wide (the pads of a
  Robotiq 2F-85) standing on it
  along +z, closing along the gripper's x axis to ``clearance`` 1 mm from the cube's faces.
  Gripper A (the hand) holds the cube in its palm, fingers ``finger_a_length`` 0.025 long;
  gripper B covers it from the top, turned a quarter about z (its fingers on the other two
  faces) and upside down, fingers ``finger_b_length`` 0.045 long. Each palm is narrower
  than the other gripper's finger spacing, so the fingers pass beside it.

Frames (labels A-D; a pybullet simulation with the grippers moved kinematically in small
steps, each step followed by a short settle, the cube's pose recorded at rest):
``n_approach`` = 6 positions of B descending from ``approach_height`` 0.1 above its final
pose (1 mm over the cube; ``A`` the first) -- the cube can slide out sideways, then (B's
fingers past the cube's top) only over A's fingers, then not at all: a cage (``B`` the
last); ``n_rotate`` = 6 positions of both grippers turning together about the cube's
centre by 90 degrees about y until their approach axes are horizontal (``C`` the last);
``n_open`` = 6 positions of B's fingers opening by up to ``open_stroke`` 0.045 each (a
2F-140's stroke; ``D`` the last): the cube, resting on A's lower finger, can drop off it
sideways once B's fingers are far enough out. Each stored pose is moved free by the least translation along one of ten
directions (pybullet lets boxes interpenetrate by ~0.1 mm), plus ``clearance_free`` 1e-5.

Cages: the cube contains its inscribed ball (radius s/2, centred at its centre of mass),
so if that ball cannot get away neither can the cube. Per frame, a flood fill of the
ball centre's free space on a ``cage_grid`` 2 mm grid, one cube size about the cube's
centre each way (a cell is blocked
when its centre is closer than s/2 - half the cell's diagonal to an obstacle box, so every
ball centred in it hits; cells connect through faces, edges and corners) that never
reaches the grid's boundary proves a cage (param ``caged`` = 1). For those frames the
escape energy is infinite (no finite upper bound exists), ``Scene.reference`` is None and
the note says so; the estimators report inf and ``certified = False`` there, which the
studies label "suspected cage (no certified path within budget)", never as a number.
Elsewhere there is no reference: ``info["lower_bound"]`` is 0, and escapes are upper
bounds. The scene offers scripted escapes as seeds (``problem.seed_paths``: lift by 0-4.5
cm, slide along +-x or +-y by 0.75 or 1.25 cube sizes or out to the side, drop), since
the generic lift of a rigid body runs into the covering gripper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.geometry import Box, Pose, Shape
from sfx.objects import RigidBody
from sfx.objects.quaternion import quat_mul, quat_rotate, rotation_matrix
from sfx.problem import EscapeProblem, GoalRegion, default_resolution
from sfx.scenarios.base import (
    Camera,
    ScenarioConfig,
    ScenarioSpec,
    Scene,
    collision_of,
    frame_fields,
    problem_field,
)

HALF = math.sqrt(0.5)
PARTS = ("a_palm", "a_finger_p", "a_finger_n", "b_palm", "b_finger_p", "b_finger_n")
Q_B = (HALF, HALF, 0.0, 0.0)
"""Gripper B's orientation: upside down (x -> x, z -> -z) after a quarter turn about z
(its fingers along world y): Rz(90) Rx(180)."""
CAGE_NOTE = ("caged: proved (the cube's inscribed ball cannot leave; flood fill of its "
             "centre's free space): no escape path exists, the escape energy is infinite")
NUDGES = np.array([[0, 0, 1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0],
                   [1, 0, 1], [-1, 0, 1], [0, 1, 1], [0, -1, 1], [0, 0, -1]], float)


@dataclass
class CubeScenario(ScenarioConfig):
    """A Rubik cube between two grippers (module docstring; m, kg, s, degrees).

    Attributes
    ----------
    cube_size : m; cube_mass : kg.
    palm_size : [x, y, z] of each palm block, m; finger_thickness, finger_width,
        finger_a_length, finger_b_length : m; clearance : m between finger and cube.
    approach_height : m B starts above its final pose; open_stroke : m each of B's
        fingers opens; rotate_deg : degrees both grippers turn about y.
    n_approach, n_rotate, n_open : frames of each phase.
    g : m/s^2; time_step : s; step_time : s to move between two frames, settle_time : s
        to rest after; friction : Coulomb coefficient.
    clearance_free : m left after moving a penetrating frame free. cage_grid : m.
    resolution : motion-checking step, m (null: a quarter of the thinnest feature).
    bounds_margin, goal_depth : m.
    collision : backend (null: ``auto``; pybullet: the cube is a box).
    """

    name: str = "cube"
    cube_size: float = 0.057
    cube_mass: float = 0.09
    palm_size: list[float] | None = None
    finger_thickness: float = 0.01
    finger_width: float = 0.022
    finger_a_length: float = 0.025
    finger_b_length: float = 0.045
    clearance: float = 0.001
    approach_height: float = 0.1
    open_stroke: float = 0.045
    rotate_deg: float = 90.0
    n_approach: int = 6
    n_rotate: int = 6
    n_open: int = 6
    g: float = 9.81
    time_step: float = 1.0 / 480.0
    step_time: float = 0.25
    settle_time: float = 0.25
    friction: float = 0.5
    clearance_free: float = 1e-5
    cage_grid: float = 0.002
    resolution: float | None = problem_field(None)
    bounds_margin: float = problem_field(0.02)
    goal_depth: float = problem_field(0.02)


def palm(cfg: CubeScenario) -> tuple[float, float, float]:
    """Palm block size [x, y, z] (m); default 0.09 x 0.048 x 0.02."""
    p = cfg.palm_size if cfg.palm_size is not None else [0.09, 0.048, 0.02]
    return float(p[0]), float(p[1]), float(p[2])


def check(cfg: CubeScenario) -> None:
    """Refuse sizes that do not make two grippers around a cube (InvalidConfig)."""
    for f in ("cube_size", "cube_mass", "finger_thickness", "finger_width", "finger_a_length",
              "finger_b_length", "clearance", "approach_height", "open_stroke", "rotate_deg",
              "g", "time_step", "step_time", "settle_time", "friction", "clearance_free",
              "cage_grid", "bounds_margin", "goal_depth"):
        v = getattr(cfg, f)
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise InvalidConfig(f"scenario.{f}", v, "a positive number")
    if cfg.palm_size is not None and (len(cfg.palm_size) != 3 or not all(
            isinstance(v, int | float) and math.isfinite(v) and v > 0 for v in cfg.palm_size)):
        raise InvalidConfig("scenario.palm_size", cfg.palm_size, "null or 3 positive numbers (m)")
    for f, lo in (("n_approach", 2), ("n_rotate", 1), ("n_open", 1)):
        v = getattr(cfg, f)
        if not (isinstance(v, int) and v >= lo):
            raise InvalidConfig(f"scenario.{f}", v, f"an integer >= {lo}")
    if cfg.resolution is not None and not (isinstance(cfg.resolution, int | float)
                                           and math.isfinite(cfg.resolution)
                                           and cfg.resolution > 0):
        raise InvalidConfig("scenario.resolution", cfg.resolution,
                            "null or a positive motion-checking step in m")
    px, py, _ = palm(cfg)
    inner = 0.5 * cfg.cube_size + cfg.clearance
    if not 0.5 * py < inner:
        raise InvalidConfig("scenario.palm_size", list(palm(cfg)),
                            f"a palm narrower (y) than the other gripper's fingers ({2 * inner:.4g} m)")
    if not 0.5 * cfg.finger_width <= 0.5 * py:
        raise InvalidConfig("scenario.finger_width", cfg.finger_width,
                            f"<= the palm's width {py:.4g} m")
    if not px >= 2 * (inner + cfg.finger_thickness):
        raise InvalidConfig("scenario.palm_size", list(palm(cfg)),
                            "a palm long enough (x) to carry both fingers")
    for f in ("finger_a_length", "finger_b_length"):
        if not getattr(cfg, f) < cfg.cube_size:
            raise InvalidConfig(f"scenario.{f}", getattr(cfg, f),
                                f"< cube_size = {cfg.cube_size} m (it must not reach the other palm)")


# ----------------------------------------------------------------------------- geometry


def part_shapes(cfg: CubeScenario, part: str) -> list[Shape]:
    """The box of one gripper part in its own frame (centred)."""
    px, py, pz = palm(cfg)
    if part.endswith("palm"):
        return [Box((0.5 * px, 0.5 * py, 0.5 * pz))]
    length = cfg.finger_a_length if part.startswith("a") else cfg.finger_b_length
    return [Box((0.5 * cfg.finger_thickness, 0.5 * cfg.finger_width, 0.5 * length))]


def _local_offsets(cfg: CubeScenario, open_b: float) -> dict[str, np.ndarray]:
    """Part centres in their gripper's frame (m): palm below the face, fingers on it."""
    pz = palm(cfg)[2]
    inner = 0.5 * cfg.cube_size + cfg.clearance
    out = {}
    for g, length, extra in (("a", cfg.finger_a_length, 0.0), ("b", cfg.finger_b_length, open_b)):
        out[f"{g}_palm"] = np.array([0.0, 0.0, -0.5 * pz])
        x = inner + extra + 0.5 * cfg.finger_thickness
        out[f"{g}_finger_p"] = np.array([x, 0.0, 0.5 * length])
        out[f"{g}_finger_n"] = np.array([-x, 0.0, 0.5 * length])
    return out


def part_poses(cfg: CubeScenario, b_height: float, angle: float, open_b: float
               ) -> dict[str, np.ndarray]:
    """World poses (7,) of the six parts: B's face ``b_height`` above A's, both turned by
    ``angle`` (rad) about the y axis through the resting cube's centre, B's fingers
    opened by ``open_b`` m each."""
    pivot = np.array([0.0, 0.0, 0.5 * cfg.cube_size])
    q_turn = np.array([0.0, math.sin(0.5 * angle), 0.0, math.cos(0.5 * angle)])
    frames = {"a": (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])),
              "b": (np.array([0.0, 0.0, b_height]), np.asarray(Q_B))}
    out = {}
    for name, local in _local_offsets(cfg, open_b).items():
        origin, q = frames[name[0]]
        p = origin + quat_rotate(q, local)
        pw = pivot + quat_rotate(q_turn, p - pivot)
        out[name] = np.r_[pw, quat_mul(q_turn, q)]
    return out


def make_world(cfg: CubeScenario, poses: dict[str, np.ndarray]):
    from sfx.collision.world import CollisionWorld

    world = CollisionWorld()
    colours = {"a": (0.35, 0.35, 0.4, 1.0), "b": (0.55, 0.4, 0.3, 1.0)}
    for name in PARTS:
        world.add_obstacle(part_shapes(cfg, name), Pose.from_array(poses[name]), name=name,
                           color=colours[name[0]])
    return world


def model(cfg: CubeScenario) -> RigidBody:
    h = 0.5 * cfg.cube_size
    return RigidBody(shapes=(Box((h, h, h)),), mass=cfg.cube_mass, g=cfg.g)


# ----------------------------------------------------------------------------- cages


def box_distance(points: np.ndarray, pose: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Exact distance (m) from points (N, 3) to a solid box (0 inside)."""
    local = (points - pose[:3]) @ rotation_matrix(pose[3:7])
    return np.linalg.norm(np.maximum(np.abs(local) - half, 0.0), axis=1)


def ball_caged(cfg: CubeScenario, poses: dict[str, np.ndarray], centre: np.ndarray) -> bool:
    """Whether the cube's inscribed ball, centred at ``centre``, provably cannot leave
    (see the module docstring): the flood fill of its centre's possible cells from the
    start cell never reaches the grid's boundary."""
    from scipy import ndimage

    r, h = 0.5 * cfg.cube_size, cfg.cage_grid
    span = cfg.cube_size
    n = int(math.ceil(2 * span / h))
    axis = (np.arange(n) + 0.5) * h - span
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), -1).reshape(-1, 3) + centre
    dist = np.full(len(grid), np.inf)
    for name in PARTS:
        half = np.asarray(part_shapes(cfg, name)[0].half_extents)  # type: ignore[union-attr]
        dist = np.minimum(dist, box_distance(grid, poses[name], half))
    blocked = (dist + 0.5 * math.sqrt(3.0) * h < r).reshape(n, n, n)
    start = (min(int(span // h), n - 1),) * 3
    if blocked[start]:
        return False  # the start cell itself looks blocked: nothing proved
    labels, _ = ndimage.label(~blocked, structure=np.ones((3, 3, 3), bool))
    region = labels == labels[start]
    boundary = (region[0].any() or region[-1].any() or region[:, 0].any()
                or region[:, -1].any() or region[:, :, 0].any() or region[:, :, -1].any())
    return not bool(boundary)


# ----------------------------------------------------------------------------- frames


def _schedule(cfg: CubeScenario) -> list[tuple[float, float, float, int]]:
    """(B's height, turn angle rad, B's opening, phase) per frame."""
    final = cfg.cube_size + cfg.clearance
    out = [(float(h), 0.0, 0.0, 0) for h in
           np.linspace(final + cfg.approach_height, final, cfg.n_approach)]
    turn = math.radians(cfg.rotate_deg)
    out += [(final, float(a), 0.0, 1) for a in np.linspace(0, turn, cfg.n_rotate + 1)[1:]]
    out += [(final, turn, float(d), 2) for d in np.linspace(0, cfg.open_stroke, cfg.n_open + 1)[1:]]
    return out


def free_pose(col, pose: np.ndarray, gap: float) -> np.ndarray:
    """The least translation (m) along one of :data:`NUDGES` (bisection to 1e-9, plus
    ``gap``) that frees ``pose`` in ``col``; zero if it is free already."""
    def free(v: np.ndarray) -> bool:
        return not col.in_collision((pose + np.r_[v, 0, 0, 0, 0])[None])[0]

    if free(np.zeros(3)):
        return np.zeros(3)
    best = None
    for d in NUDGES / np.linalg.norm(NUDGES, axis=1)[:, None]:
        hi = 1e-5
        while not free(hi * d) and hi <= 0.002:
            hi *= 2.0
        if hi > 0.002:
            continue
        lo = 0.0
        while hi - lo > 1e-9:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if free(mid * d) else (mid, hi)
        v = (hi + gap) * d
        if free(v) and (best is None or np.linalg.norm(v) < np.linalg.norm(best)):
            best = v
    if best is None:
        raise RuntimeError(f"cube pose {pose.tolist()} is not freed by a 2 mm move")
    return best


def simulate(cfg: CubeScenario) -> list[tuple[np.ndarray, dict[str, np.ndarray]]]:
    """The cube's resting pose (7,) and the parts' poses of every frame."""
    from sfx.collision.bodies import BulletClient, client_id, make_body, pb, quiet_fds

    check(cfg)
    sched = _schedule(cfg)
    with quiet_fds():
        client = BulletClient(connection_mode=pb.DIRECT)
    out = []
    try:
        client.setGravity(0, 0, -cfg.g)
        client.setPhysicsEngineParameter(fixedTimeStep=cfg.time_step,
                                         deterministicOverlappingPairs=1)
        cid = client_id(client)
        h0, a0, d0, _ = sched[0]
        poses = part_poses(cfg, h0, a0, d0)
        bodies = {n: make_body(cid, part_shapes(cfg, n), poses[n].tolist()) for n in PARTS}
        s = 0.5 * cfg.cube_size
        cube = make_body(cid, list(model(cfg).shapes), [0.0, 0.0, s + 0.002, 0, 0, 0, 1],
                         mass=cfg.cube_mass,
                         inertia=[cfg.cube_mass * cfg.cube_size ** 2 / 6.0] * 3)
        for b in (*bodies.values(), cube):
            client.changeDynamics(b, -1, lateralFriction=cfg.friction, restitution=0.0)
        client.changeDynamics(cube, -1, activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING,
                              linearDamping=0.2, angularDamping=0.2)
        n_move = max(1, round(cfg.step_time / cfg.time_step))
        n_settle = max(1, round(cfg.settle_time / cfg.time_step))
        prev = sched[0][:3]
        for _ in range(n_settle * 2):
            client.stepSimulation()
        for h, a, d, _ in sched:
            for k in range(1, n_move + 1):
                t = k / n_move
                cur = part_poses(cfg, prev[0] + t * (h - prev[0]), prev[1] + t * (a - prev[1]),
                                 prev[2] + t * (d - prev[2]))
                for n, b in bodies.items():
                    client.resetBasePositionAndOrientation(b, cur[n][:3].tolist(),
                                                           cur[n][3:].tolist())
                client.stepSimulation()
            for _ in range(n_settle):
                client.stepSimulation()
            prev = (h, a, d)
            p, q = client.getBasePositionAndOrientation(cube)
            out.append((np.r_[p, q], part_poses(cfg, h, a, d)))
    finally:
        client.disconnect()
    return out


def _labels(n_approach: int, n_rotate: int, n: int) -> list[str]:
    labels = [""] * n
    labels[0], labels[n_approach - 1] = "A", "B"
    labels[n_approach + n_rotate - 1] = "C"
    labels[n - 1] = "D"
    return labels


def make_frames(cfg: CubeScenario) -> FrameSet:
    """Simulate approach, turn and opening; store the frames with their cage flag."""
    from sfx.collision import make_collision

    sched = _schedule(cfg)
    sim = simulate(cfg)
    m = model(cfg)
    labels = _labels(cfg.n_approach, cfg.n_rotate, len(sim))
    frames = []
    for i, ((x, poses), (h, a, d, phase)) in enumerate(zip(sim, sched, strict=True)):
        x = x.copy()
        x[3:] /= np.linalg.norm(x[3:])
        world = make_world(cfg, poses)
        try:
            nudge = free_pose(make_collision(m, world, "pybullet"), x, cfg.clearance_free)
        finally:
            world.close()
        x[:3] += nudge
        caged = ball_caged(cfg, poses, x[:3])
        params = {"phase": float(phase), "b_height": h, "turn_deg": math.degrees(a),
                  "b_open": d, "nudge": float(np.linalg.norm(nudge)), "caged": float(caged)}
        frames.append(Frame(i, labels[i], x, poses, params))
    meta = {"how": "pybullet simulation: gripper B lowered over the cube held in gripper A, "
                   "both turned by 90 degrees about y, B's fingers opened (grippers moved "
                   "kinematically in small steps, the cube settled after each); frames moved "
                   "free by the least translation (param nudge); cages proved by the "
                   "inscribed ball's flood fill (param caged)",
            "generator": "sfx.scenarios.cube.make_frames"}
    return FrameSet("cube", frames, meta, coords=list(RigidBody.coordinate_names))


frame_params = frame_fields


SLIDE_LIFTS = (0.0, 0.01, 0.02, 0.03, 0.045)
"""m: the lifts of the scripted escapes."""
SLIDES = (0.75, 1.25, None)
"""The slides of the scripted escapes, in cube sizes (None: out to the C-space's side)."""


def slide_escapes(start: np.ndarray, low: np.ndarray, high: np.ndarray, goal_z: float,
                  reach: float, size: float) -> list[np.ndarray]:
    """Scripted escapes (unchecked): lift by one of :data:`SLIDE_LIFTS`, slide along +-x
    or +-y (orientation kept) by one of :data:`SLIDES`, drop into the goal below."""
    out = []
    for h in SLIDE_LIFTS:
        up = start + np.r_[0, 0, h, 0, 0, 0, 0]
        for axis in (0, 1):
            for side, edge in ((-1, low), (1, high)):
                for slide in SLIDES:
                    moved = up.copy()
                    moved[axis] = (edge[axis] - side * 0.5 * reach if slide is None
                                   else up[axis] + side * slide * size)
                    down = moved.copy()
                    down[2] = goal_z
                    out.append(np.array([start, up, moved, down]))
    return out


# ----------------------------------------------------------------------------- problem


def build(cfg: CubeScenario, frame: Frame) -> Scene:
    """The escape problem of one frame; a proved cage carries the note and no reference."""
    check(cfg)
    poses = {n: np.asarray(frame.obstacles[n], float) for n in PARTS}
    world = make_world(cfg, poses)
    m = model(cfg)
    lo, hi = world.obstacle_aabb()
    reach = m.radius + cfg.bounds_margin
    goal_top = float(lo[2]) - m.radius - 0.005
    low = np.r_[lo[:2] - reach, goal_top - cfg.goal_depth]
    high = np.r_[hi[:2] + reach, hi[2] + reach]
    collision = collision_of(cfg, m, world)
    resolution = cfg.resolution or default_resolution(collision.min_feature)
    problem = EscapeProblem(
        model=m, collision=collision, low=low, high=high, start=np.asarray(frame.object, float),
        goal=GoalRegion(low=tuple(low), high=(high[0], high[1], goal_top)),
        resolution=resolution, name=f"cube/{frame.index}", require_goal_below=float(lo[2]))
    problem.seed_paths = tuple(slide_escapes(problem.start, low, high,
                                             goal_top - 0.5 * cfg.goal_depth, m.radius,
                                             cfg.cube_size))
    caged = frame.params.get("caged", 0.0) > 0.5
    note = CAGE_NOTE if caged else ("none: escapes are upper bounds (the cube can leave; no "
                                    "closed form)")
    centre = 0.5 * (lo + hi)
    return Scene(problem=problem, world=world, frame=frame, reference=None, reference_note=note,
                 camera=Camera(target=tuple(float(v) for v in centre), distance=0.22,
                               yaw=40.0, pitch=-25.0),
                 info={"caged": caged, "lower_bound": 0.0})


SPEC = ScenarioSpec(
    name="cube",
    schema=CubeScenario,
    make_frames=make_frames,
    build=build,
    description="a Rubik cube (6 DoF, 0.09 kg) held in one gripper, covered by a second "
                "(a cage), both turned horizontal, the cover opened (18 frames)",
)
