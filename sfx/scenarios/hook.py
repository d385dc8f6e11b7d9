"""A rigid ring dropped onto a hook and swinging on it (figure ``fig-quan`` i-1, ii, iii).

Geometry (all in m; the hook lies in the xz plane, gravity along -z):

* ring: a torus of outer radius 0.112 and tube radius 0.0155 (centre-line radius
  R = 0.0965), made of ``n_segments = 24`` capsules (:func:`sfx.geometry.torus_capsules`):
  a regular 24-gon of circumradius R swept by a ball of radius 0.0155 (chord sag 0.8 mm).
  The body frame is the torus centre (the centre of mass), its axis is local z. Mass 1 kg
  and g = 1 m/s^2, so E = z of the centre (J); the pybullet simulation uses 9.81 m/s^2.
* hook: a wire of radius 0.006 along a J curve (:func:`sfx.geometry.capsule_chain`): a
  vertical shank at x = 0 from the base plate down to z = 0.04, a half-circle bend of
  centre-line radius 0.04 about (0.04, 0, 0.04) (16 chords, lowest centre-line point at
  the origin), and a straight tip rising at x = 0.08 to its end at z = 0.10; plus a base
  plate (box 0.17 x 0.25 x 0.01, x -0.045..0.125, z 0.19..0.20) holding the shank. The
  hook's bounding box is 0.17 x 0.25 x 0.206 m, 19 shapes (more than pybullet's 16 per
  compound: the world splits them).

Frames: a pybullet forward simulation (own ``DIRECT`` client, fixed step 1 ms, no
randomness): the ring, in the yz plane around the bend (local z along world x), is
released with its centre 0.04 m to the side (-y) and its upper arc 0.05 m above the bend;
it falls onto the bend and swings like a pendulum in its plane. Its pose is sampled every
0.05 s, 27 frames (0..1.3 s: release, landing, two half swings). Contact lets bodies
interpenetrate slightly: a stored frame is lifted along +z by the least amount that gives
a clearance of ``clearance`` (1e-5 m) under the exact capsule geometry (parameter
``lift``). ``B`` labels the middle frame (13, the bottom of the swing), ``A`` and ``C``
the turning points nearest before and after it.

Reference: every escape passes the hook's free end through the ring's disk (the base
plate, wider than the hole, cannot pass), and at that moment the tip's end point t is at
least c = tube + wire radius from the ring polygon, so |t - centre| <= R - c / cos(pi/n)
and z_centre >= z_t - R + c / cos(pi/n) = z_crit: a lower bound on the highest energy of
any escape path. z_crit is attained by the paper's x*_max: the ring in a vertical plane,
a vertex up, its centre below the tip, lifted until it just clears the tip (found here by
bisection on the lift with the exact capsule test, and checked against the closed form).
From every frame an explicit path through x*_max (lift 3 mm, turn upright while rising
to z_crit, slide off over the tip along +x, drop into the goal) is certified densely: the
reference E(x*_max) - E(x_init) is therefore exact (both bounds) up to ``path_margin``
(2e-5 m). The paper's other reading, a pure vertical lift in the frame's own orientation
(swing angle kept) until the ring slides off, is reported as ``info["pure_lift"]`` (J,
checked at 0.5 mm steps, not certified): higher than the reference on swung frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.geometry import (
    Box,
    Capsule,
    Pose,
    Shape,
    capsule_chain,
    segment_distance,
    torus_capsules,
)
from sfx.objects import RigidBody
from sfx.objects.quaternion import quat_mul, quat_rotate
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
Q_HANG = np.array([0.0, HALF, 0.0, HALF])
"""Ring axis (local z) along world x: the ring in the yz plane, vertex 0 pointing down."""
Q_UPRIGHT = quat_mul(Q_HANG, np.array([0.0, 0.0, 1.0, 0.0]))
"""The same plane with vertex 0 pointing up (half a turn about the ring's axis first)."""


@dataclass
class HookScenario(ScenarioConfig):
    """A ring (torus of capsules, 6 DoF, E = m g z) on a J hook; see the module docstring.

    Attributes
    ----------
    ring_outer_radius, tube_radius : m; n_segments : capsules of the ring.
    wire_radius, bend_radius (centre line), shank_length, tip_height (tip end above the
        bend centre) : m; bend_segments : chords of the half-circle bend.
    plate_x, plate_y, plate_thickness : base plate size, m.
    mass : kg; g : m/s^2 of the energy (m g = 1: E = z in J).
    sim_gravity : m/s^2; time_step : s; friction : Coulomb coefficient (both bodies).
    drop_offset : y of the ring centre at release, m; drop_height : height of the ring's
        upper arc above the bend's lowest centre-line point at release, m.
    n_frames; frame_interval : s between frames.
    clearance : m, gap left after lifting a penetrating frame free.
    resolution : motion-checking step, m (null: a quarter of the thinnest feature).
    bounds_margin : m; the C-space box reaches the ring's radius plus this beyond the hook
        wire (the plate, wider than the ring, bars the way over the top anyway).
    goal_depth : m, height of the goal box, whose top lies 0.01 m below the ring's reach
        under the lowest obstacle point.
    path_margin : m above the critical height of the certified reference path.
    collision : backend (null: ``auto``, the exact compiled capsule kernels).
    """

    name: str = "hook"
    ring_outer_radius: float = 0.112
    tube_radius: float = 0.0155
    n_segments: int = 24
    wire_radius: float = 0.006
    bend_radius: float = 0.04
    bend_segments: int = 16
    shank_length: float = 0.15
    tip_height: float = 0.06
    plate_x: float = 0.17
    plate_y: float = 0.25
    plate_thickness: float = 0.01
    mass: float = 1.0
    g: float = problem_field(1.0)
    sim_gravity: float = 9.81
    time_step: float = 0.001
    friction: float = 0.5
    drop_offset: float = -0.04
    drop_height: float = 0.05
    n_frames: int = 27
    frame_interval: float = 0.05
    clearance: float = 1e-5
    resolution: float | None = problem_field(None)
    bounds_margin: float = problem_field(0.03)
    goal_depth: float = problem_field(0.03)
    path_margin: float = problem_field(2e-5)


# ----------------------------------------------------------------------------- geometry


def check(cfg: HookScenario) -> None:
    """Refuse sizes that do not make a ring hanging on a hook (InvalidConfig)."""
    for f in ("ring_outer_radius", "tube_radius", "wire_radius", "bend_radius", "shank_length",
              "tip_height", "plate_x", "plate_y", "plate_thickness", "mass", "g", "sim_gravity",
              "time_step", "frame_interval", "clearance", "bounds_margin", "goal_depth",
              "path_margin"):
        v = getattr(cfg, f)
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise InvalidConfig(f"scenario.{f}", v, "a positive number")
    if cfg.resolution is not None and not (
            isinstance(cfg.resolution, int | float) and math.isfinite(cfg.resolution)
            and cfg.resolution > 0):
        raise InvalidConfig("scenario.resolution", cfg.resolution,
                            "null or a positive motion-checking step in m")
    for f, lo in (("n_segments", 6), ("bend_segments", 2), ("n_frames", 1)):
        v = getattr(cfg, f)
        if not (isinstance(v, int) and v >= lo):
            raise InvalidConfig(f"scenario.{f}", v, f"an integer >= {lo}")
    if not cfg.tube_radius < 0.5 * cfg.ring_outer_radius:
        raise InvalidConfig("scenario.tube_radius", cfg.tube_radius,
                            f"< half the outer radius ({0.5 * cfg.ring_outer_radius})")
    gap = 2 * cfg.bend_radius - 2 * cfg.wire_radius
    if not gap > 2 * cfg.tube_radius:
        raise InvalidConfig("scenario.bend_radius", cfg.bend_radius,
                            "a bend whose gap (2 bend - 2 wire radius) exceeds the tube diameter")
    hole = 2 * (ring_radius(cfg) * math.cos(math.pi / cfg.n_segments) - cfg.tube_radius)
    if not hole < min(cfg.plate_x, cfg.plate_y):
        raise InvalidConfig("scenario.plate_x", cfg.plate_x,
                            f"plate sides larger than the ring's hole ({hole:.4g} m)")
    if not cfg.bend_radius + cfg.tip_height + 2 * cfg.wire_radius < hole:
        raise InvalidConfig("scenario.tip_height", cfg.tip_height,
                            f"a tip lower than the ring's hole ({hole:.4g} m)")


def ring_radius(cfg: HookScenario) -> float:
    """Centre-line (polygon circum-) radius R of the ring, m."""
    return cfg.ring_outer_radius - cfg.tube_radius


def ring_shapes(cfg: HookScenario) -> list[Capsule]:
    return torus_capsules(ring_radius(cfg), cfg.tube_radius, cfg.n_segments)


def hook_curve(cfg: HookScenario) -> np.ndarray:
    """Centre line of the hook wire (P, 3): shank top (in the plate), bend, tip end."""
    rb = cfg.bend_radius
    top = rb + cfg.shank_length + 0.5 * cfg.plate_thickness
    th = np.linspace(math.pi, 2 * math.pi, cfg.bend_segments + 1)
    bend = np.stack([rb + rb * np.cos(th), np.zeros_like(th), rb + rb * np.sin(th)], 1)
    return np.vstack([[0.0, 0.0, top], bend, [2 * rb, 0.0, rb + cfg.tip_height]])


def plate_box(cfg: HookScenario) -> Box:
    z = cfg.bend_radius + cfg.shank_length + 0.5 * cfg.plate_thickness
    he = (0.5 * cfg.plate_x, 0.5 * cfg.plate_y, 0.5 * cfg.plate_thickness)
    return Box(he, pose=Pose((cfg.bend_radius, 0.0, z)))


def hook_shapes(cfg: HookScenario) -> list[Shape]:
    return [*capsule_chain(hook_curve(cfg), cfg.wire_radius), plate_box(cfg)]


def tip(cfg: HookScenario) -> np.ndarray:
    return hook_curve(cfg)[-1]


def ring_vertices(cfg: HookScenario, x: np.ndarray) -> np.ndarray:
    """Polygon vertices of the ring at poses ``x`` (..., 7): shape (..., n + 1, 3), closed."""
    x = np.asarray(x, float)
    a = 2 * math.pi * np.arange(cfg.n_segments + 1) / cfg.n_segments
    local = ring_radius(cfg) * np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], 1)
    q = np.broadcast_to(x[..., None, 3:7], (*x.shape[:-1], len(a), 4))
    return quat_rotate(q, np.broadcast_to(local, q.shape[:-1] + (3,))) + x[..., None, :3]


def clearance(cfg: HookScenario, x: np.ndarray) -> np.ndarray:
    """Exact gap (m, < 0: penetration) between the ring at poses x (..., 7) and the wire.

    Segment-segment distances of the two capsule chains minus the radii. The base plate
    is not included: callers check that the ring stays below it (:func:`below_plate`).
    """
    v = ring_vertices(cfg, x)
    h = hook_curve(cfg)
    d = segment_distance(v[..., :-1, None, :], v[..., 1:, None, :], h[:-1], h[1:])
    return d.min(axis=(-1, -2)) - cfg.tube_radius - cfg.wire_radius


def below_plate(cfg: HookScenario, x: np.ndarray) -> np.ndarray:
    """Whether the ring at poses x (..., 7) lies wholly below the plate's lower face."""
    bottom = plate_box(cfg).pose.pos[2] - 0.5 * cfg.plate_thickness
    return ring_vertices(cfg, x)[..., 2].max(-1) + cfg.tube_radius < bottom


def lift_free(cfg: HookScenario, x: np.ndarray, gap: float) -> float:
    """Least lift h >= 0 (m, to 1e-9) with clearance(x + h e_z) >= gap (bisection)."""
    def ok(h: float) -> bool:
        return bool(clearance(cfg, x + np.r_[0, 0, h, 0, 0, 0, 0]) >= gap)

    if ok(0.0):
        return 0.0
    hi = 1e-4
    while not ok(hi):
        hi *= 2.0
        if hi > 1.0:
            raise RuntimeError(f"pose {x.tolist()} cannot be lifted free of the hook")
    lo = 0.0
    while hi - lo > 1e-9:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


# ----------------------------------------------------------------------------- reference


def critical_height(cfg: HookScenario) -> float:
    """z of x*_max: the upright ring (vertex up) centred below the tip, just clear of it.

    Bisection on the centre height with the exact capsule test; equals
    z_tip - R + (tube + wire) / cos(pi / n) (see :func:`critical_height_closed_form`).
    """
    t = tip(cfg)
    c = cfg.tube_radius + cfg.wire_radius
    lo, hi = t[2] - ring_radius(cfg), t[2] - ring_radius(cfg) + 3 * c
    pose = np.r_[t[0], 0.0, 0.0, Q_UPRIGHT]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        pose[2] = mid
        lo, hi = (lo, mid) if clearance(cfg, pose) >= 0 else (mid, hi)
    pose[2] = hi
    if clearance(cfg, pose) < 0 or not below_plate(cfg, pose):
        raise RuntimeError("the critical pose x*_max is not free: check the hook sizes")
    return hi


def critical_height_closed_form(cfg: HookScenario) -> float:
    c = cfg.tube_radius + cfg.wire_radius
    return float(tip(cfg)[2] - ring_radius(cfg) + c / math.cos(math.pi / cfg.n_segments))


def slide_clear_x(cfg: HookScenario) -> float:
    """x of the ring's centre at which an upright ring is past the hook wire."""
    return float(hook_curve(cfg)[:, 0].max() + cfg.wire_radius + cfg.tube_radius + 0.02)


def escape_path(cfg: HookScenario, start: np.ndarray, goal_z: float) -> np.ndarray:
    """Waypoints through x*_max: lift 3 mm, turn upright at the critical height, slide off
    over the tip (+x), drop into the goal box."""
    z = critical_height(cfg) + cfg.path_margin
    q = Q_UPRIGHT if np.dot(Q_UPRIGHT, start[3:]) >= 0 else -Q_UPRIGHT
    lifted = start + np.r_[0, 0, 0.003, 0, 0, 0, 0]
    up = np.r_[start[0], 0.0, z, q]
    over = np.r_[slide_clear_x(cfg), 0.0, z, q]
    down = np.r_[over[0], 0.0, goal_z, q]
    return np.array([start, lifted, up, over, down])


def pure_lift(cfg: HookScenario, start: np.ndarray, step: float = 5e-4) -> float:
    """Least vertical lift (m) after which the ring, orientation kept, slides off in +x.

    The slide is checked every ``step`` m with the exact test, the lift bisected to
    1e-5 m: an estimate of the energy through the paper's "lifted vertically" pose.
    """
    s = np.arange(0.0, slide_clear_x(cfg) - start[0] + step, step)

    def free(h: float) -> bool:
        poses = np.tile(start, (len(s), 1))
        poses[:, 0] += s
        poses[:, 2] += h
        return bool(np.all(clearance(cfg, poses) > 0) and np.all(below_plate(cfg, poses)))

    lo, hi = 0.0, max(critical_height(cfg) - start[2], 0.0)
    while not free(hi):
        lo, hi = hi, hi + 0.005
        if not below_plate(cfg, start + np.r_[0, 0, hi, 0, 0, 0, 0]):
            return math.inf
    while hi - lo > 1e-5:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if free(mid) else (mid, hi)
    return hi


# ----------------------------------------------------------------------------- frames


def _sim_body(cid: int, shapes: list[Shape], pose: Pose, mass: float,
              inertia: tuple[float, float, float]) -> int:
    """A simulated body of capsules/boxes (:func:`sfx.collision.bodies.make_body`): base +
    fixed links of <= 12 shapes each, each part carrying its share of the mass and
    inertia about the body origin, restitution 0."""
    from sfx.collision.bodies import make_body, pb

    body = make_body(cid, shapes, pose, mass=mass, inertia=inertia if mass > 0 else None,
                     chunk=12)
    for link in range(-1, pb.getNumJoints(body, physicsClientId=cid)):
        pb.changeDynamics(body, link, restitution=0.0, physicsClientId=cid)
    return body


def release_pose(cfg: HookScenario) -> np.ndarray:
    """The ring at release: in the yz plane over the bend, centre at y = drop_offset."""
    r = ring_radius(cfg)
    y = cfg.drop_offset
    if not abs(y) < r - cfg.tube_radius - cfg.wire_radius:
        raise InvalidConfig("scenario.drop_offset", y, f"|offset| < {r - 0.03:.3g} m")
    z = cfg.drop_height - math.sqrt(r * r - y * y)
    return np.r_[cfg.bend_radius, y, z, Q_HANG]


def simulate(cfg: HookScenario) -> tuple[np.ndarray, np.ndarray]:
    """Drop the ring onto the hook; poses (n_frames, 7) at times (n_frames,) s."""
    check(cfg)
    r, rt = ring_radius(cfg), cfg.tube_radius
    i_axis, i_diam = r * r + 0.75 * rt * rt, 0.5 * r * r + 0.625 * rt * rt  # torus, per kg
    x0 = release_pose(cfg)
    if clearance(cfg, x0) <= 0:
        raise InvalidConfig("scenario.drop_height", cfg.drop_height,
                            "a release pose clear of the hook (raise it)")
    from sfx.collision.bodies import BulletClient, client_id, pb, quiet_fds

    with quiet_fds():
        client = BulletClient(connection_mode=pb.DIRECT)
    try:
        client.setGravity(0, 0, -cfg.sim_gravity)
        client.setTimeStep(cfg.time_step)
        client.setPhysicsEngineParameter(deterministicOverlappingPairs=1)
        cid = client_id(client)
        hook = _sim_body(cid, hook_shapes(cfg), Pose(), 0.0, (0, 0, 0))
        ring = _sim_body(cid, ring_shapes(cfg), Pose.from_array(x0), cfg.mass,
                         (cfg.mass * i_diam, cfg.mass * i_diam, cfg.mass * i_axis))
        for body in (hook, ring):
            for link in range(-1, client.getNumJoints(body)):
                client.changeDynamics(body, link, lateralFriction=cfg.friction)
        times = cfg.frame_interval * np.arange(cfg.n_frames)
        steps = np.rint(times / cfg.time_step).astype(int)
        poses, done = [], 0
        for k in steps:
            for _ in range(k - done):
                client.stepSimulation()
            done = k
            p, q = client.getBasePositionAndOrientation(ring)
            poses.append(np.r_[p, q])
    finally:
        client.disconnect()
    return steps * cfg.time_step, np.array(poses)


def _labels(z: np.ndarray) -> list[str]:
    """B: the middle frame; A, C: the nearest turning points (local maxima of z) around it."""
    n = len(z)
    labels = [""] * n
    b = n // 2
    labels[b] = "B"
    peaks = [i for i in range(1, n - 1) if z[i] >= z[i - 1] and z[i] >= z[i + 1]]
    before = [i for i in peaks if i < b]
    after = [i for i in peaks if i > b]
    if before:
        labels[before[-1]] = "A"
    if after:
        labels[after[0]] = "C"
    return labels


def make_frames(cfg: HookScenario) -> FrameSet:
    times, poses = simulate(cfg)
    frames, lifts = [], []
    for pose in poses:
        pose = pose.copy()
        pose[3:] /= np.linalg.norm(pose[3:])
        h = lift_free(cfg, pose, cfg.clearance)
        pose[2] += h
        lifts.append(h)
        frames.append(pose)
    labels = _labels(np.array([f[2] for f in frames]))
    out = [Frame(i, labels[i], f, params={"time_s": float(t), "lift": float(h)})
           for i, (f, t, h) in enumerate(zip(frames, times, lifts, strict=True))]
    meta = {"how": "pybullet forward simulation of the ring dropped onto the hook "
                   "(DIRECT, fixed step, deterministic); penetrating frames lifted along +z "
                   "by the least amount giving `clearance` (param `lift`)"}
    return FrameSet("hook", out, meta=meta, coords=list(RigidBody.coordinate_names))


frame_params = frame_fields
"""The fields the frames depend on (all but the problem fields)."""


# ----------------------------------------------------------------------------- problem


def build(cfg: HookScenario, frame: Frame) -> Scene:
    """The escape problem of one frame, its world and the certified reference."""
    from sfx.collision.world import CollisionWorld

    check(cfg)
    world = CollisionWorld()
    world.add_obstacle(hook_shapes(cfg), name="hook")
    model = RigidBody(shapes=tuple(ring_shapes(cfg)), mass=cfg.mass, g=cfg.g)
    lo, hi = world.obstacle_aabb()
    wire = hook_curve(cfg)
    reach = model.radius + cfg.bounds_margin
    goal_top = lo[2] - model.radius - 0.01
    low = np.r_[wire[:, :2].min(0) - cfg.wire_radius - reach, goal_top - cfg.goal_depth]
    high = np.r_[wire[:, :2].max(0) + cfg.wire_radius + reach, hi[2]]
    resolution = cfg.resolution or default_resolution(
        min(world.min_feature_size(), 2 * cfg.tube_radius))
    problem = EscapeProblem(
        model=model, collision=collision_of(cfg, model, world), low=low, high=high,
        start=np.asarray(frame.object, float),
        goal=GoalRegion(low=tuple(low), high=(high[0], high[1], goal_top)),
        resolution=resolution, name=f"hook/{frame.index}", require_goal_below=float(lo[2]))
    mg = cfg.mass * cfg.g
    z_crit = critical_height(cfg)
    path = escape_path(cfg, problem.start, goal_top - 0.5 * cfg.goal_depth)
    cert = problem.certify(path)
    reference = mg * (z_crit - problem.start[2])
    lift = pure_lift(cfg, problem.start)
    exact = cert.valid and abs(cert.cost - reference) <= mg * 1.5 * cfg.path_margin
    note = ("exact (for the 24-capsule ring and capsule hook): lower bound from the tip "
            "passing through the ring's disk, attained by x*_max (upright ring just over the "
            f"tip, z = {z_crit:.6f} m); a path through it certified at {cert.cost:.6f} J")
    if not exact:
        note = ("lower bound only: x*_max energy minus the start energy; the explicit path "
                f"through it did not certify ({cert.failure or cert.cost})")
    return Scene(
        problem=problem, world=world, frame=frame, reference=reference, reference_note=note,
        camera=Camera(target=(0.05, 0.0, 0.0), distance=0.55, yaw=60.0, pitch=-15.0),
        info={"z_crit": z_crit, "reference_path": path, "reference_path_cost": cert.cost,
              "reference_exact": exact, "pure_lift": mg * lift, "lower_bound": reference},
    )


SPEC = ScenarioSpec(
    name="hook",
    schema=HookScenario,
    make_frames=make_frames,
    build=build,
    description="rigid ring (6 DoF, m g = 1) dropped onto a hook, 27 frames of its swing",
)
