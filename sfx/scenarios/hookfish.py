"""A frozen fish on a table, pierced by a fishing hook through its gill and lifted (the
paper's first figure, scenario 3, and ``fig-additional-scenarios``, second row): a rigid
body (6 DoF, E = m g z_com).

Geometry (m; gravity along -z; the table top is z = 0):

* fish (``fish_length`` 0.30, ``fish_mass`` 0.40 kg, a frozen trout-sized fish): a spine
  along the body's local x (mouth at +x) swept by seven capsules whose radii taper from
  ``body_radius`` 0.025 (a 5 cm thick body) to the snout and the tail, and a tail fin of
  two thin capsules. The hook goes in through the gill and out of the mouth; the jaw and
  gill arch it passes through are modelled as a loop ``jaw_length`` 0.012 in front of the
  snout (a jaw capsule joins them), in the fish's frontal plane (local xz; its axis is
  the dorsal direction, local y): a ring of ``loop_segments`` = 16 capsules of centre
  radius ``loop_radius`` 0.018 and tube ``loop_tube`` 0.004, its hole wholly outside the
  body. The body frame is the centre of mass of the union (uniform density, 2 mm grid).
* hook (obstacle ``hook``, its pose per frame): a J hook of wire ``wire_radius`` 0.0015
  in its local yz plane: a shank at y = 2 ``bend_radius`` (0.008) rising ``shank_length``
  0.05 above the bend's centre, a half-circle bend (``bend_segments`` 12 chords; lowest
  centre-line point at (0, bend_radius, 0) of the hook frame), a point rising
  ``tip_height`` 0.014 at y = 0, and the fishing line: a capsule of the wire's radius
  ``line_length`` 0.6 up from the shank's top, beyond the C-space's top (the loop can
  come off over the point only).
* table (obstacle ``table``): a box ``table_size`` 0.5 square, ``table_thickness`` 0.03,
  centred under the lying fish's centre of mass.

Frames: a pybullet forward simulation (own ``DIRECT`` client, ``time_step`` 1/480 s,
deterministic). The fish lies on its side (sagittal plane horizontal), its loop standing
upright in front of the snout with the hook's bend through it (the wire's lowest point at
the loop's centre, the hook's plane across the loop's). The hook, held
upright by a fixed constraint, is lifted by ``lift_height`` 0.40 at ``lift_speed`` 0.1 m/s
and then held for ``hold_time`` 1.0 s: the bend catches the loop, the head rises while
the tail slides on the table, and the fish hangs free. ``n_frames`` = 16 frames evenly
spaced over lift and hold; each frame's fish pose (pybullet lets bodies interpenetrate by
~0.1 mm) is moved by the least translation along one of ten directions (up, sideways, up
and sideways, down) that frees it in the exact capsule geometry, plus ``clearance`` 1e-5
(params ``nudge`` and its components; lifting alone can push the loop into the wire).
Labels: ``A`` the first frame (on the table), ``C`` the first frame whose lowest point is
5 mm above the table (the fish hangs free), ``B`` halfway between (head up, tail on the
table), ``D`` the last frame.

Bound and reference: every escape passes the hook's point through the loop's disk (the
line bars the other end), and at that moment the point's end t is at least
c = loop_tube + wire_radius from the loop's polygon, so the loop's centre is at least at
z_crit = z_t - R + c / cos(pi / n) (as for the ring on the hook, :mod:`sfx.scenarios.hook`)
and the centre of mass, d from it, at least at z_crit - d: ``info["lower_bound"]`` =
max(0, m g (z_crit - d) - E(x_init)) for every frame. It is attained by x*_max, the loop
upright (its axis along y) with a vertex over its centre just below the point's end and
the fish hanging straight below it; where the path through it (lift 3 mm, turn about the
loop's centre, slide the loop along the bend with the wire through it up to x*_max, off
along -y, down into the goal) certifies (a fish hanging clear of the table), the
reference is exact up to ``path_margin`` (``Scene.reference``); otherwise
there is no reference, only the lower bound (on the table the tail rests on it and the
fish escapes by tilting: the bound is loose).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.geometry import Box, Capsule, Pose, Shape, capsule_chain, torus_capsules
from sfx.objects import RigidBody
from sfx.objects.quaternion import quat_rotate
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

IDENTITY7 = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
HALF = math.sqrt(0.5)
Q_HANG = np.array([0.0, -HALF, 0.0, HALF])
"""x*_max's orientation: the spine (local x) up, the loop's axis (local y, the dorsal
side) along world y, the fish's left side (local z) along -x."""
Q_LOOP = np.array([-HALF, 0.0, 0.0, HALF])
"""The loop's ring (axis its local z) turned so that its axis is the fish's local y."""
SPINE = ((0.46, 0.45), (0.40, 0.80), (0.28, 1.00), (0.10, 1.00), (-0.10, 0.85),
         (-0.26, 0.60), (-0.36, 0.35), (-0.42, 0.0))
"""Spine stations (fraction of the length from the middle, + towards the mouth) and the
radius (fraction of ``body_radius``) of the capsule that starts there (the last ends)."""


@dataclass
class HookfishScenario(ScenarioConfig):
    """A rigid fish hooked through its gill and lifted off a table (see the module
    docstring; lengths m, masses kg, times s).

    Attributes
    ----------
    fish_length, body_radius : m; fish_mass : kg.
    loop_radius, loop_tube : the gill loop's centre radius and tube radius, m;
        loop_segments : its capsules; jaw_length : m between the snout and the loop.
    wire_radius, bend_radius, shank_length, tip_height, line_length : the hook, m;
        bend_segments : chords of the bend.
    table_size, table_thickness : m.
    g : m/s^2 (energy and simulation); time_step, lift_speed (m/s), lift_height (m),
        hold_time : the simulation; friction : Coulomb coefficient of fish and table.
    n_frames; clearance : m, gap left after lifting a penetrating frame free.
    resolution : motion-checking step, m (null: a quarter of the thinnest feature).
    bounds_margin, goal_depth : m. path_margin : m above the critical height of the
        reference path.
    collision : backend (null: ``auto``, the exact compiled capsule kernels).
    """

    name: str = "hookfish"
    fish_length: float = 0.30
    body_radius: float = 0.025
    fish_mass: float = 0.40
    loop_radius: float = 0.018
    loop_tube: float = 0.004
    loop_segments: int = 16
    jaw_length: float = 0.012
    wire_radius: float = 0.0015
    bend_radius: float = 0.008
    shank_length: float = 0.05
    tip_height: float = 0.014
    line_length: float = 0.6
    bend_segments: int = 12
    table_size: float = 0.5
    table_thickness: float = 0.03
    g: float = 9.81
    time_step: float = 1.0 / 480.0
    lift_speed: float = 0.1
    lift_height: float = 0.40
    hold_time: float = 1.0
    friction: float = 0.6
    n_frames: int = 16
    clearance: float = 1e-5
    resolution: float | None = problem_field(None)
    bounds_margin: float = problem_field(0.03)
    goal_depth: float = problem_field(0.03)
    path_margin: float = problem_field(2e-5)


# ----------------------------------------------------------------------------- checks


def check(cfg: HookfishScenario) -> None:
    """Refuse sizes that do not make a fish hooked through a loop (InvalidConfig)."""
    for f in ("fish_length", "body_radius", "fish_mass", "loop_radius", "loop_tube",
              "jaw_length", "wire_radius", "bend_radius", "shank_length", "tip_height", "line_length",
              "table_size", "table_thickness", "g", "time_step", "lift_speed", "lift_height",
              "hold_time", "friction", "clearance", "bounds_margin", "goal_depth",
              "path_margin"):
        v = getattr(cfg, f)
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise InvalidConfig(f"scenario.{f}", v, "a positive number")
    for f, lo in (("loop_segments", 6), ("bend_segments", 2), ("n_frames", 2)):
        v = getattr(cfg, f)
        if not (isinstance(v, int) and lo <= v <= (16 if f == "loop_segments" else 10 ** 6)):
            raise InvalidConfig(f"scenario.{f}", v, f"an integer >= {lo}"
                                + (" and <= 16" if f == "loop_segments" else ""))
    if cfg.resolution is not None and not (isinstance(cfg.resolution, int | float)
                                           and math.isfinite(cfg.resolution)
                                           and cfg.resolution > 0):
        raise InvalidConfig("scenario.resolution", cfg.resolution,
                            "null or a positive motion-checking step in m")
    if not cfg.loop_tube < 0.5 * cfg.loop_radius:
        raise InvalidConfig("scenario.loop_tube", cfg.loop_tube,
                            f"< half the loop radius ({0.5 * cfg.loop_radius:.4g} m)")
    if not cfg.body_radius < 0.2 * cfg.fish_length:
        raise InvalidConfig("scenario.body_radius", cfg.body_radius,
                            f"< a fifth of the fish length ({0.2 * cfg.fish_length:.4g} m)")
    hole = cfg.loop_radius - cfg.loop_tube
    if not cfg.wire_radius < 0.5 * hole:
        raise InvalidConfig("scenario.wire_radius", cfg.wire_radius,
                            f"a wire that passes the loop's hole (< {0.5 * hole:.4g} m)")
    if not cfg.bend_radius > cfg.loop_tube + cfg.wire_radius:
        raise InvalidConfig("scenario.bend_radius", cfg.bend_radius,
                            "a bend whose point and shank clear the loop's plane (> "
                            f"{cfg.loop_tube + cfg.wire_radius:.4g} m)")
    if not 2 * (cfg.bend_radius - cfg.wire_radius) > 2 * cfg.loop_tube:
        raise InvalidConfig("scenario.bend_radius", cfg.bend_radius,
                            "a bend whose gap exceeds the loop's tube diameter")
    if not cfg.body_radius > cfg.loop_radius + cfg.loop_tube:
        raise InvalidConfig("scenario.loop_radius", cfg.loop_radius,
                            "a loop that stands on the lying fish's spine clear of the "
                            f"table (radius + tube < body_radius = {cfg.body_radius} m)")
    # x*_max: the point, and the bend where it is near the loop's plane, inside its hole
    c = cfg.loop_tube + cfg.wire_radius
    drop = math.sqrt(max(cfg.bend_radius ** 2 - (cfg.bend_radius - c) ** 2, 0.0))
    room = 2 * cfg.loop_radius - c - c / math.cos(math.pi / cfg.loop_segments) - drop
    if not cfg.tip_height < room:
        raise InvalidConfig("scenario.tip_height", cfg.tip_height,
                            f"a point short enough to pass through the loop (< {room:.4g} m)")


# ----------------------------------------------------------------------------- geometry


def _design_shapes(cfg: HookfishScenario) -> list[Shape]:
    """Fish shapes in the design frame (spine on the x axis, its middle at the origin)."""
    L, rb = cfg.fish_length, cfg.body_radius
    shapes: list[Shape] = []
    for (s0, f0), (s1, _) in zip(SPINE[:-1], SPINE[1:], strict=True):
        a, b = np.array([s0 * L, 0.0, 0.0]), np.array([s1 * L, 0.0, 0.0])
        shapes += capsule_chain(np.stack([a, b]), f0 * rb)
    tail = np.array([SPINE[-1][0] * L, 0.0, 0.0])
    fin = 0.12 * rb
    for sign in (1.0, -1.0):
        end = np.array([-0.5 * L + fin, sign * 0.08 * L, 0.0])
        shapes += capsule_chain(np.stack([tail, end]), fin)
    centre = loop_design_centre(cfg)
    snout = np.array([snout_x(cfg) - cfg.loop_tube, 0.0, 0.0])
    jaw_end = centre - np.array([cfg.loop_radius, 0.0, 0.0])
    shapes += capsule_chain(np.stack([snout, jaw_end]), cfg.loop_tube)
    shapes += torus_capsules(cfg.loop_radius, cfg.loop_tube, cfg.loop_segments,
                             pose=Pose(tuple(centre), tuple(Q_LOOP)))  # type: ignore[arg-type]
    return shapes


def snout_x(cfg: HookfishScenario) -> float:
    """x of the snout's tip in the design frame (m)."""
    return SPINE[0][0] * cfg.fish_length + SPINE[0][1] * cfg.body_radius


def loop_design_centre(cfg: HookfishScenario) -> np.ndarray:
    """The loop's centre in the design frame: ``jaw_length`` beyond the snout's tip (a
    jaw capsule of the loop's tube radius joins them)."""
    return np.array([snout_x(cfg) + cfg.jaw_length + cfg.loop_radius, 0.0, 0.0])


@functools.lru_cache(maxsize=8)
def _fish(key: tuple) -> tuple[tuple[Shape, ...], np.ndarray, tuple[float, float, float]]:
    from sfx.geometry import mass_properties

    cfg = HookfishScenario(**dict(key))
    shapes = _design_shapes(cfg)
    com, inertia = mass_properties(shapes, cfg.fish_mass, step=2e-3)
    moved = tuple(replace(s, pose=Pose(tuple(np.asarray(s.pose.pos) - com), s.pose.quat))
                  for s in shapes)
    return moved, loop_design_centre(cfg) - com, inertia


def _key(cfg: HookfishScenario) -> tuple:
    return tuple((f, getattr(cfg, f)) for f in ("fish_length", "body_radius", "fish_mass",
                                                "loop_radius", "loop_tube", "loop_segments",
                                                "jaw_length"))


def fish_shapes(cfg: HookfishScenario) -> tuple[Shape, ...]:
    """The fish's capsules about its centre of mass (body frame)."""
    return _fish(_key(cfg))[0]


def loop_centre(cfg: HookfishScenario) -> np.ndarray:
    """The loop's centre in the body frame (m)."""
    return _fish(_key(cfg))[1].copy()


def fish_inertia(cfg: HookfishScenario) -> tuple[float, float, float]:
    return _fish(_key(cfg))[2]


def lying_loop_z(cfg: HookfishScenario) -> float:
    """Height of the spine (and the loop's centre) of the fish lying on its side."""
    return cfg.body_radius


def hook_curve(cfg: HookfishScenario) -> np.ndarray:
    """Centre line of the hook wire (P, 3) in the hook frame: shank top, bend, point end."""
    rb = cfg.bend_radius
    th = np.linspace(0.0, math.pi, cfg.bend_segments + 1)
    bend = np.stack([np.zeros_like(th), rb + rb * np.cos(th), rb - rb * np.sin(th)], 1)
    return np.vstack([[0.0, 2 * rb, rb + cfg.shank_length], bend,
                      [0.0, 0.0, rb + cfg.tip_height]])


def hook_shapes(cfg: HookfishScenario) -> list[Shape]:
    """Wire capsules and the line (hook frame)."""
    curve = hook_curve(cfg)
    top = curve[0]
    line = Capsule(cfg.wire_radius, cfg.line_length,
                   pose=Pose((float(top[0]), float(top[1]), float(top[2] + 0.5 * cfg.line_length))))
    return [*capsule_chain(curve, cfg.wire_radius), line]


def table_centre(cfg: HookfishScenario) -> np.ndarray:
    """The table's top centre (m): under the lying fish's centre of mass."""
    return np.array([-loop_centre(cfg)[0], 0.0, 0.0])


def table_shapes(cfg: HookfishScenario) -> list[Shape]:
    h, c = 0.5 * cfg.table_size, table_centre(cfg)
    return [Box((h, h, 0.5 * cfg.table_thickness),
                pose=Pose((float(c[0]), 0.0, -0.5 * cfg.table_thickness)))]


def tip_end(cfg: HookfishScenario, hook_pose: np.ndarray) -> np.ndarray:
    """World position of the point's end (m) for the hook at ``hook_pose``."""
    return Pose.from_array(hook_pose).apply(hook_curve(cfg)[-1])


def lying_pose(cfg: HookfishScenario) -> np.ndarray:
    """The fish on its side (identity orientation) with its loop around the point."""
    c = loop_centre(cfg)
    return np.array([-c[0], -c[1], lying_loop_z(cfg), 0.0, 0.0, 0.0, 1.0])


def first_hook_pose(cfg: HookfishScenario) -> np.ndarray:
    """The hook with its bend through the loop of the lying fish (the wire's lowest
    centre-line point at the loop's centre, the hook's plane across the loop's)."""
    return np.array([0.0, -cfg.bend_radius, lying_loop_z(cfg), 0.0, 0.0, 0.0, 1.0])


def make_world(cfg: HookfishScenario, hook_pose: np.ndarray):
    from sfx.collision.world import CollisionWorld

    world = CollisionWorld()
    world.add_obstacle(table_shapes(cfg), name="table", color=(0.72, 0.6, 0.45, 1.0))
    world.add_obstacle(hook_shapes(cfg), Pose.from_array(hook_pose), name="hook",
                       color=(0.55, 0.55, 0.6, 1.0))
    return world


def model(cfg: HookfishScenario) -> RigidBody:
    return RigidBody(shapes=fish_shapes(cfg), mass=cfg.fish_mass, g=cfg.g)


# ----------------------------------------------------------------------------- frames


NUDGES = np.array([[0, 0, 1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0],
                   [1, 0, 1], [-1, 0, 1], [0, 1, 1], [0, -1, 1], [0, 0, -1]], float)
"""Directions tried to free a penetrating simulated pose (normalised)."""


def free_pose(col, pose: np.ndarray, gap: float) -> np.ndarray:
    """The least translation (m) along one of :data:`NUDGES` (bisection to 1e-9, plus
    ``gap`` along it) that frees ``pose`` in ``col``; zero if it is free already."""
    def free(v: np.ndarray) -> bool:
        return not col.in_collision((pose + np.r_[v, 0, 0, 0, 0])[None])[0]

    if free(np.zeros(3)):
        return np.zeros(3)
    best = None
    for d in NUDGES / np.linalg.norm(NUDGES, axis=1)[:, None]:
        hi = 1e-5
        while not free(hi * d) and hi <= 0.01:
            hi *= 2.0
        if hi > 0.01 or (best is not None and hi > 2 * np.linalg.norm(best)):
            continue
        lo = 0.0
        while hi - lo > 1e-9:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if free(mid * d) else (mid, hi)
        v = (hi + gap) * d
        if free(v) and (best is None or np.linalg.norm(v) < np.linalg.norm(best)):
            best = v
    if best is None:
        raise RuntimeError(f"fish pose {pose.tolist()} is not freed by a 1 cm move")
    return best


def simulate(cfg: HookfishScenario) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lift the hook with the fish on it: times (n,), fish poses (n, 7), hook poses (n, 7)."""
    from sfx.collision.bodies import BulletClient, client_id, make_body, pb, quiet_fds

    check(cfg)
    with quiet_fds():
        client = BulletClient(connection_mode=pb.DIRECT)
    try:
        client.setGravity(0, 0, -cfg.g)
        client.setPhysicsEngineParameter(fixedTimeStep=cfg.time_step,
                                         deterministicOverlappingPairs=1, numSolverIterations=50)
        cid = client_id(client)
        table = make_body(cid, table_shapes(cfg), Pose())
        h0 = first_hook_pose(cfg)
        hook = make_body(cid, hook_shapes(cfg), h0.tolist(), mass=0.05, chunk=12)
        x0 = lying_pose(cfg)
        x0[2] += 0.001
        fish = make_body(cid, list(fish_shapes(cfg)), x0.tolist(), mass=cfg.fish_mass,
                         inertia=fish_inertia(cfg), chunk=12)
        for body in (table, hook, fish):
            for link in range(-1, client.getNumJoints(body)):
                client.changeDynamics(body, link, lateralFriction=cfg.friction, restitution=0.0,
                                      linearDamping=0.05, angularDamping=0.05)
        client.changeDynamics(fish, -1, activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING)
        grip = client.createConstraint(hook, -1, -1, -1, pb.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                                       h0[:3].tolist())
        t_lift = cfg.lift_height / cfg.lift_speed
        total = t_lift + cfg.hold_time
        times = np.linspace(0.0, total, cfg.n_frames)
        steps = np.rint(times / cfg.time_step).astype(int)
        fish_poses, hook_poses, done = [], [], 0
        for k in steps:
            while done < k:
                done += 1
                z = h0[2] + cfg.lift_speed * min(done * cfg.time_step, t_lift)
                client.changeConstraint(grip, [h0[0], h0[1], z], maxForce=200.0)
                client.stepSimulation()
            p, q = client.getBasePositionAndOrientation(fish)
            fish_poses.append(np.r_[p, q])
            p, q = client.getBasePositionAndOrientation(hook)
            hook_poses.append(np.r_[p, q])
    finally:
        client.disconnect()
    return steps * cfg.time_step, np.array(fish_poses), np.array(hook_poses)


OFF_TABLE = 0.005
"""m: a fish whose lowest point is this high above the table top has left it."""


def _labels(n: int, off_table: list[bool]) -> list[str]:
    """A: the first frame (on the table); C: the first frame off the table; B: halfway
    between them (the head lifted, the tail on the table); D: the last frame."""
    labels = [""] * n
    labels[0] = "A"
    c = next((i for i in range(n) if off_table[i]), None)
    if c is not None and c > 1:
        labels[c] = "C"
        labels[c // 2] = "B"
    if labels[n - 1] == "":
        labels[n - 1] = "D"
    return labels


def make_frames(cfg: HookfishScenario) -> FrameSet:
    """Simulate the lift and store its frames (see the module docstring)."""
    from sfx.collision import make_collision

    times, fish, hooks = simulate(cfg)
    m = model(cfg)
    frames, off = [], []
    for t, x, h in zip(times, fish, hooks, strict=True):
        x = x.copy()
        x[3:] /= np.linalg.norm(x[3:])
        h = np.r_[h[:3], 0.0, 0.0, 0.0, 1.0]  # the constraint keeps it upright
        world = make_world(cfg, h)
        try:
            col = make_collision(m, world, "primitives")
            nudge = free_pose(col, x, cfg.clearance)
            x[:3] += nudge
            lowest = float(min(np.min(s.endpoints() @ _rot(x).T, axis=0)[2] + x[2] - s.radius
                               for s in fish_shapes(cfg) if isinstance(s, Capsule)))
        finally:
            world.close()
        off.append(lowest > OFF_TABLE)
        frames.append((t, x, h, nudge, lowest))
    labels = _labels(len(frames), off)
    out = [Frame(i, labels[i], x, {"table": IDENTITY7.copy(), "hook": h},
                 {"time_s": float(t), "nudge": float(np.linalg.norm(v)), "nudge_x": float(v[0]),
                  "nudge_y": float(v[1]), "nudge_z": float(v[2]), "hook_z": float(h[2]),
                  "lowest_z": float(low)})
           for i, (t, x, h, v, low) in enumerate(frames)]
    meta = {"how": "pybullet forward simulation: the hook lifted by a fixed constraint "
                   "through the loop of a fish lying on a table (DIRECT, fixed step, "
                   "deterministic); penetrating frames moved free by the least translation "
                   "along one of ten directions (params nudge, nudge_x/y/z)",
            "generator": "sfx.scenarios.hookfish.make_frames"}
    return FrameSet("hookfish", out, meta, coords=list(RigidBody.coordinate_names))


def _rot(x: np.ndarray) -> np.ndarray:
    from sfx.objects.quaternion import rotation_matrix

    return rotation_matrix(x[3:7])


frame_params = frame_fields


# ----------------------------------------------------------------------------- references


def critical_height(cfg: HookfishScenario, hook_pose: np.ndarray) -> float:
    """z (m) of the loop's centre at x*_max: z_t - R + (tube + wire) / cos(pi / n)."""
    c = cfg.loop_tube + cfg.wire_radius
    return float(tip_end(cfg, hook_pose)[2] - cfg.loop_radius
                 + c / math.cos(math.pi / cfg.loop_segments))


def lower_bound(cfg: HookfishScenario, hook_pose: np.ndarray, e_start: float) -> float:
    """max(0, m g (z_crit - d) - E(x_init)) (J): see the module docstring."""
    d = float(np.linalg.norm(loop_centre(cfg)))
    return max(0.0, cfg.fish_mass * cfg.g * (critical_height(cfg, hook_pose) - d) - e_start)


Q_FLIP = np.array([1.0, 0.0, 0.0, 0.0])
"""Half a turn about the spine (local x): the other x*_max orientation."""


def hang_orientation(start_q: np.ndarray) -> np.ndarray:
    """Of the two x*_max orientations (dorsal side along +x or -x), the one nearer
    ``start_q``, signed as it (the shorter slerp)."""
    from sfx.objects.quaternion import quat_mul

    best = None
    for q in (Q_HANG, quat_mul(Q_HANG, Q_FLIP)):
        d = float(np.dot(q, start_q))
        if best is None or abs(d) > abs(best[0]):
            best = (d, q if d >= 0 else -q)
    return np.asarray(best[1])


def x_star(cfg: HookfishScenario, hook_pose: np.ndarray, margin: float,
           q: np.ndarray = Q_HANG) -> np.ndarray:
    """x*_max (``margin`` m higher): the loop upright below the point, the fish under it,
    at orientation ``q`` (one of the two of :func:`hang_orientation`)."""
    t = tip_end(cfg, hook_pose)
    centre = np.array([t[0], t[1], critical_height(cfg, hook_pose) + margin])
    com = centre - quat_rotate(q, loop_centre(cfg))
    return np.r_[com, q]


def _with_centre(cfg: HookfishScenario, centre: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The fish pose whose loop centre is ``centre`` at orientation ``q``."""
    return np.r_[centre - quat_rotate(q, loop_centre(cfg)), q]


def escape_path(cfg: HookfishScenario, start: np.ndarray, hook_pose: np.ndarray,
                goal_z: float, far_y: float) -> np.ndarray:
    """Lift 3 mm; turn about the loop's centre to the nearer x*_max orientation; raise
    the loop until the bend's wire runs through its centre; slide it along the bend
    towards the point (the wire staying inside the hole) and up to x*_max; slide off
    along -y (to ``far_y``, beyond the table); drop into the goal. The hook stands
    upright (its pose a translation)."""
    q = hang_orientation(start[3:])
    star = x_star(cfg, hook_pose, cfg.path_margin, q)
    lifted = start + np.r_[0, 0, 0.003, 0, 0, 0, 0]
    centre = lifted[:3] + quat_rotate(lifted[3:], loop_centre(cfg))
    turned = _with_centre(cfg, centre, q)
    rb, o = cfg.bend_radius, np.asarray(hook_pose[:3], float)
    y0 = float(np.clip(centre[1] - o[1], 0.25 * rb, 1.75 * rb))  # hook-frame y of the loop
    z_bend = o[2] + rb - math.sqrt(max(rb * rb - (y0 - rb) ** 2, 0.0))
    through = _with_centre(cfg, np.array([star[0] + quat_rotate(q, loop_centre(cfg))[0],
                                          o[1] + y0, z_bend]), q)  # the wire at its centre
    # beside the point (its wire just clear of the loop's plane), at x*_max's height
    near = cfg.loop_tube + cfg.wire_radius + 5e-4
    star_centre = star[:3] + quat_rotate(q, loop_centre(cfg))
    approach = _with_centre(cfg, np.array([star_centre[0], o[1] + near, star_centre[2]]), q)
    off = star.copy()
    off[1] -= cfg.loop_radius + cfg.loop_tube + 2 * cfg.wire_radius + 0.02
    far = off.copy()
    far[1] = far_y
    down = far.copy()
    down[2] = goal_z
    return np.array([start, lifted, turned, through, approach, star, off, far, down])


def lift_and_slide(cfg: HookfishScenario, start: np.ndarray, h: float, goal_z: float,
                   far_y: float) -> np.ndarray:
    """The scripted escape: lift ``h`` m in the start orientation, slide along the loop's
    axis (its horizontal part, towards -y: away from the shank) off the point, on along
    -y to ``far_y`` (beyond the table), down into the goal."""
    up = start + np.r_[0, 0, h, 0, 0, 0, 0]
    axis = quat_rotate(start[3:], np.array([0.0, 1.0, 0.0]))
    axis[2] = 0.0
    n = float(np.linalg.norm(axis))
    axis = axis / n if n > 1e-9 else np.array([0.0, -1.0, 0.0])
    axis = -axis if axis[1] > 0 else axis
    off = up.copy()
    off[:3] += (2 * (cfg.loop_radius + cfg.loop_tube + cfg.wire_radius) + 0.01) * axis
    far = off.copy()
    far[1] = far_y
    down = far.copy()
    down[2] = goal_z
    return np.array([start, up, off, far, down])


def pure_lift(cfg: HookfishScenario, problem: EscapeProblem, goal_z: float, far_y: float,
              h_max: float = 0.06, step: float = 5e-4) -> tuple[np.ndarray | None, float]:
    """The least lift (a scan in ``step`` m, then bisection to 20 um, on the first two
    edges at the planning resolution) after which :func:`lift_and_slide` escapes, and the
    path's certified cost (J; a little more lift if the dense certificate needs it;
    (None, inf) if no lift up to ``h_max`` m works: a higher lift drives the bend's wire
    into the loop)."""
    x0 = problem.start

    def frees(h: float) -> bool:
        p = lift_and_slide(cfg, x0, h, goal_z, far_y)
        return all(problem.edge(p[i], p[i + 1])[0] for i in (0, 1))

    lo, hi = None, None
    for k, h in enumerate(np.arange(0.0, h_max + 0.5 * step, step)):
        if frees(float(h)):
            hi, lo = float(h), float(h) - step if k else None
            break
    if hi is None:
        return None, math.inf
    if lo is not None:
        while hi - lo > 2e-5:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if frees(mid) else (mid, hi)
    for extra in (2e-5, 2e-4, 1e-3):
        path = lift_and_slide(cfg, x0, hi + extra, goal_z, far_y)
        cert = problem.certify(path)
        if cert.valid:
            return path, cert.cost
    return None, math.inf


# ----------------------------------------------------------------------------- problem


def build(cfg: HookfishScenario, frame: Frame) -> Scene:
    """The escape problem of one frame, its world, the lower bound and (hanging frames)
    the exact reference."""
    check(cfg)
    hook_pose = np.asarray(frame.obstacles.get("hook", first_hook_pose(cfg)), float)
    world = make_world(cfg, hook_pose)
    m = model(cfg)
    reach = m.radius + cfg.bounds_margin
    (lo, hi) = world.obstacle_aabb()
    half = 0.5 * cfg.table_size + reach
    cx = float(table_centre(cfg)[0])
    goal_top = float(lo[2]) - m.radius - 0.01
    line_top = float(hi[2])
    low = np.array([cx - half, -half, goal_top - cfg.goal_depth])
    high = np.array([cx + half, half, line_top - m.radius - 0.01])
    collision = collision_of(cfg, m, world)
    resolution = cfg.resolution or default_resolution(collision.min_feature)
    problem = EscapeProblem(
        model=m, collision=collision, low=low, high=high, start=np.asarray(frame.object, float),
        goal=GoalRegion(low=tuple(low), high=(cx + half, half, goal_top)), resolution=resolution,
        name=f"hookfish/{frame.index}", require_goal_below=float(lo[2]))
    mg = cfg.fish_mass * cfg.g
    lb = lower_bound(cfg, hook_pose, problem.e_start)
    goal_z, far_y = goal_top - 0.5 * cfg.goal_depth, -0.5 * cfg.table_size - m.radius - 0.5 * cfg.bounds_margin
    path = escape_path(cfg, problem.start, hook_pose, goal_z, far_y)
    cert = problem.certify(path)
    lift_path, lift_cost = pure_lift(cfg, problem, goal_z, far_y)
    # scripted escapes offered as seeds (estimator.seed_path): a threaded loop does not
    # come off by the rigid body's generic lift-and-move motions
    problem.seed_paths = tuple(p for p, ok in ((lift_path, lift_path is not None),
                                               (path, cert.valid)) if ok)
    exact = cert.valid and abs(cert.cost - lb) <= mg * 1.5 * cfg.path_margin
    if exact:
        reference, note = lb, ("exact: the lower bound from the point passing through the "
                               "loop's disk (centre of mass at most d below the loop's "
                               "centre), attained by x*_max; a path through it certified at "
                               f"{cert.cost:.6f} J")
    else:
        reference = None
        note = ("none: lower bound only (info lower_bound: the point through the loop's disk); "
                "the path through x*_max "
                + (f"certified at {cert.cost:.6f} J, above it" if cert.valid
                   else f"did not certify ({cert.failure})"))
    problem.collision.in_collision(problem.start[None])
    return Scene(
        problem=problem, world=world, frame=frame, reference=reference, reference_note=note,
        camera=Camera(target=(-0.07, 0.0, 0.12), distance=0.5, yaw=35.0, pitch=-15.0),
        info={"lower_bound": lb, "reference_path": path, "pure_lift": lift_cost,
              "pure_lift_path": lift_path,
              "reference_path_cost": cert.cost if cert.valid else math.inf,
              "reference_exact": exact, "z_crit": critical_height(cfg, hook_pose),
              "loop_distance": float(np.linalg.norm(loop_centre(cfg)))},
    )


SPEC = ScenarioSpec(
    name="hookfish",
    schema=HookfishScenario,
    make_frames=make_frames,
    build=build,
    description="a rigid frozen fish (6 DoF, 0.4 kg) pierced through its gill by a fishing "
                "hook and lifted off a table (16 frames)",
)
