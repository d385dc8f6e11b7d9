"""Catching a starfish with a bowl (``tab-scenarios`` starfish, ``fig-additional-scenarios``
top: 16 DoF, gravity only, BIT*).

Object (:class:`sfx.objects.star.Star`): a starfish of five arms on a central body, each
arm a spoke of 2 cm (part of the body) and two links of 3 cm, capsules of radius 12 mm
(body), 9 mm and 6 mm (links): 18.4 cm across, 0.15 kg (body 50 g, links 12 g and 8 g).
Its 10 joints bend the arms out of the body's plane, limits +-0.6 rad, no springs (the
paper: gravity only): 6 + 10 = 16 DoF, E = sum m_i g z_i.

Obstacles (boxes and capsules, m): ``bowl``, a spherical bowl of inner radius 0.14 m cut at
55 degrees from its bottom (0.115 m rim radius, 6 cm deep), its 8 mm shell made of 65
boxes tangent to the inner sphere (a bottom tile and four bands of 16; their faces make a
polyhedral inner surface no point of which is nearer the sphere's centre than 0.14 m)
and a rim of 24 capsules (r 4 mm); ``hand``, holding the rim on the bowl's -x side: a
thumb over the rim, four fingers under it and a palm outside (it moves with the bowl);
``palm``, the other hand's flat palm and four fingers, level above the bowl with the
starfish lying on it at first.

Frames (40 over 5.4 s, deterministic pybullet simulation, 1 ms steps): the starfish (a
multibody of the planning capsules, masses and limits; joint damping 2e-4 N m s, friction
0.4) rests on the palm, which tilts 40 degrees about its wrist edge so the starfish
slides off its fingertips into the bowl (0.4-1.2 s) and is then taken away; the bowl,
held by the hand, wobbles back and forth by +-14 degrees about the y axis through its
rim (1.8-4.6 s), and comes to rest level. Each stored state is valid for the planning
geometry (joints clipped to their limits, the least lift that frees it: param ``lift``).
Each frame records ``energy`` (J) and ``scripted_bound`` (J): the certified cost (Eq. 4)
of the scripted escape :func:`escape_path`, the starfish lifted straight up by the least
height (searched) from which a horizontal move in one of 8 directions carries it out
over the rim (or off the palm), then lowered outside and into the goal.

Goal (Sec. IV): a 10 cm slab whose top lies 1 cm plus the starfish's reach below the
lowest obstacle, any orientation, joints at rest; bounds: the obstacles' footprint plus
``margin``, their top plus 15 cm. Collision: backend ``polylines`` (exact compiled
capsule/box tests of the arms' capsule polylines); ``pybullet`` tests the same shapes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.geometry import Box, Capsule, Pose, Shape, quat_from_z_to
from sfx.objects import G
from sfx.objects.star import Star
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

__all__ = ["StarfishScenario", "bowl_shapes", "escape_path", "hand_shapes", "make_frames",
           "make_model", "make_problem", "palm_shapes", "planning_world", "scripted_bound",
           "simulate"]

HEADROOM, GOAL_DEPTH, DAMPING, FRICTION = 0.15, 0.1, 2e-4, 0.4
"""Bounds above the obstacles (m); goal slab height (m); joint damping in the simulation
(N m s/rad, not in the energy); friction coefficient of the starfish."""
N_DIRECTIONS = 8
"""Horizontal directions the scripted escape tries."""


@dataclass
class StarfishScenario(ScenarioConfig):
    """A starfish caught with a bowl (module docstring); m, kg, rad, degrees, s.

    Attributes
    ----------
    spoke, link_lengths, radii : the arms: spoke (body), links, capsule radii (body,
        links), m.
    body_mass, link_masses : kg.
    limits : joint limits +-, one per link of an arm, rad.
    bowl_radius, bowl_thickness, rim_deg, rim_radius : the bowl: inner sphere radius,
        shell thickness, polar angle of the rim from the bottom (deg), rim capsules'
        radius (m).
    palm_height : palm top above the bowl's inner bottom at first, m; ``palm_x``: its
        wrist edge's x, m.
    tilt_deg, wobble_deg, wobble_period : the palm's tilt, the bowl's wobble amplitude
        (deg) and period (s).
    n_frames, sim_dt : frames over the motion, simulation step (s).
    margin : room around the obstacles' footprint in the bounds, m.
    resolution_fraction : motion-checking step as a fraction of the thinnest feature.
    collision : backend (null: ``polylines``, exact and compiled; ``pybullet``).
    """

    name: str = "starfish"
    spoke: float = 0.02
    link_lengths: list[float] = field(default_factory=lambda: [0.03, 0.03])
    radii: list[float] = field(default_factory=lambda: [0.012, 0.009, 0.006])
    body_mass: float = 0.05
    link_masses: list[float] = field(default_factory=lambda: [0.012, 0.008])
    limits: list[float] = field(default_factory=lambda: [0.6, 0.6])
    bowl_radius: float = 0.14
    bowl_thickness: float = 0.008
    rim_deg: float = 55.0
    rim_radius: float = 0.004
    palm_height: float = 0.1
    palm_x: float = 0.16
    tilt_deg: float = 40.0
    wobble_deg: float = 14.0
    wobble_period: float = 1.4
    n_frames: int = 40
    sim_dt: float = 0.001
    margin: float = problem_field(0.15)
    resolution_fraction: float = problem_field(0.25)


def check(cfg: StarfishScenario) -> None:
    """Refuse impossible settings, naming the field, the value and what is valid."""
    def positive(name: str, value: Any, valid: str = "a positive number") -> None:
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise InvalidConfig(f"scenario.{name}", value, valid)

    for name in ("spoke", "body_mass", "bowl_radius", "bowl_thickness", "rim_radius",
                 "palm_height", "palm_x", "wobble_period", "sim_dt", "margin",
                 "resolution_fraction"):
        positive(name, getattr(cfg, name))
    for name, n in (("link_lengths", None), ("link_masses", len(cfg.link_lengths)),
                    ("limits", len(cfg.link_lengths)), ("radii", len(cfg.link_lengths) + 1)):
        v = np.asarray(getattr(cfg, name), float)
        if v.ndim != 1 or not v.size or (n is not None and v.size != n) or np.any(v <= 0) \
                or not np.all(np.isfinite(v)):
            want = f"{n} positive numbers" if n is not None else "positive lengths (m)"
            raise InvalidConfig(f"scenario.{name}", getattr(cfg, name), want)
    if not 10.0 <= cfg.rim_deg <= 80.0:
        raise InvalidConfig("scenario.rim_deg", cfg.rim_deg, "an angle in [10, 80] degrees")
    for name in ("tilt_deg", "wobble_deg"):
        v = getattr(cfg, name)
        if not (isinstance(v, int | float) and 0.0 <= v <= 60.0):
            raise InvalidConfig(f"scenario.{name}", v, "an angle in [0, 60] degrees")
    if not (isinstance(cfg.n_frames, int) and cfg.n_frames >= 2):
        raise InvalidConfig("scenario.n_frames", cfg.n_frames, "an integer >= 2")
    reach = cfg.spoke + sum(cfg.link_lengths)
    if reach >= cfg.bowl_radius * math.sin(math.radians(cfg.rim_deg)):
        raise InvalidConfig("scenario.link_lengths", cfg.link_lengths,
                            "a starfish narrower than the bowl's rim "
                            f"({cfg.bowl_radius * math.sin(math.radians(cfg.rim_deg)):.3f} m)")


def make_model(cfg: StarfishScenario, escapes: Any = None) -> Star:
    return Star(n_arms=5, spoke=float(cfg.spoke), lengths=tuple(map(float, cfg.link_lengths)),
                radii=tuple(map(float, cfg.radii)), body_mass=float(cfg.body_mass),
                link_masses=tuple(map(float, cfg.link_masses)),
                limits=tuple(map(float, cfg.limits)), g=G, escapes=escapes)


# ----------------------------------------------------------------------------- geometry


def _frame_quat(x_axis: np.ndarray, z_axis: np.ndarray) -> tuple[float, float, float, float]:
    """xyzw quaternion of the frame with these (orthonormal) x and z axes."""
    from scipy.spatial.transform import Rotation

    y_axis = np.cross(z_axis, x_axis)
    m = np.stack([x_axis, y_axis, z_axis], axis=1)
    q = Rotation.from_matrix(m).as_quat()
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def bowl_shapes(cfg: StarfishScenario) -> list[Shape]:
    """The bowl in its frame (origin at the inner bottom, z up): 65 shell boxes tangent to
    the inner sphere (centre (0, 0, R)) and 24 rim capsules."""
    r, t = cfg.bowl_radius, cfg.bowl_thickness
    rim = math.radians(cfg.rim_deg)
    cap, n_bands, n_az = math.radians(7.0), 4, 16
    centre = np.array([0.0, 0.0, r])
    mid = r + 0.5 * t
    shapes: list[Shape] = [Box((r * math.tan(cap) * 1.05, r * math.tan(cap) * 1.05, 0.5 * t),
                               pose=Pose((0.0, 0.0, -0.5 * t)))]
    dth = (rim - cap) / n_bands
    dph = 2.0 * math.pi / n_az
    for j in range(n_bands):
        th = cap + (j + 0.5) * dth
        top = th + 0.5 * dth
        for i in range(n_az):
            ph = (i + 0.5 * (j % 2)) * dph
            n = np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph),
                          -math.cos(th)])
            ex = np.array([math.cos(th) * math.cos(ph), math.cos(th) * math.sin(ph),
                           math.sin(th)])
            hx = (r + t) * math.tan(0.5 * dth) * 1.1
            hy = (r + t) * math.sin(top) * math.tan(0.5 * dph) * 1.1
            shapes.append(Box((hx, hy, 0.5 * t), pose=Pose(tuple(centre + mid * n),
                                                            _frame_quat(ex, n))))
    ring = 24
    z = r - (r + 0.5 * t) * math.cos(rim)
    rr = (r + 0.5 * t) * math.sin(rim)
    pts = [np.array([rr * math.cos(a), rr * math.sin(a), z])
           for a in np.linspace(0.0, 2.0 * math.pi, ring + 1)]
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        shapes.append(Capsule(cfg.rim_radius, float(np.linalg.norm(b - a)),
                              pose=Pose(tuple(0.5 * (a + b)), quat_from_z_to(b - a))))
    return shapes


def rim_point(cfg: StarfishScenario, azimuth: float) -> np.ndarray:
    """The rim's axis at ``azimuth`` (rad) in the bowl frame (m)."""
    r, rim = cfg.bowl_radius + 0.5 * cfg.bowl_thickness, math.radians(cfg.rim_deg)
    return np.array([r * math.sin(rim) * math.cos(azimuth), r * math.sin(rim) * math.sin(azimuth),
                     cfg.bowl_radius - r * math.cos(rim)])


def hand_shapes(cfg: StarfishScenario) -> list[Shape]:
    """The hand holding the rim at azimuth pi (-x), in the bowl frame: a thumb along the
    rim's top, four fingers under it outside, a palm further out."""
    p = rim_point(cfg, math.pi)
    out = np.array([-1.0, 0.0, 0.0])
    shapes: list[Shape] = [Capsule(0.009, 0.05, pose=Pose(tuple(p + np.array([0.004, 0.0, 0.012])),
                                                          quat_from_z_to((0.0, 1.0, 0.0))))]
    for k in range(4):
        y = (k - 1.5) * 0.019
        a = p + np.array([0.0, y, -0.02])
        shapes.append(Capsule(0.0085, 0.045, pose=Pose(tuple(a + 0.02 * out),
                                                       quat_from_z_to(out))))
    shapes.append(Box((0.012, 0.045, 0.04), pose=Pose(tuple(p + np.array([-0.05, 0.0, -0.03])))))
    return shapes


def palm_shapes() -> list[Shape]:
    """A flat hand in its frame (origin at the wrist edge of the palm's top face, fingers
    along -x): the palm a box 9 x 9 x 2 cm, four fingers (r 9 mm, 8 cm)."""
    shapes: list[Shape] = [Box((0.045, 0.045, 0.01), pose=Pose((-0.045, 0.0, -0.01)))]
    for k in range(4):
        y = (k - 1.5) * 0.022
        shapes.append(Capsule(0.009, 0.08, pose=Pose((-0.09 - 0.04, y, -0.009),
                                                     quat_from_z_to((1.0, 0.0, 0.0)))))
    return shapes


# ----------------------------------------------------------------------------- motion


def _smooth(u: float) -> float:
    u = min(max(u, 0.0), 1.0)
    return u * u * (3.0 - 2.0 * u)


def _quat_y(deg: float) -> tuple[float, float, float, float]:
    h = 0.5 * math.radians(deg)
    return (0.0, math.sin(h), 0.0, math.cos(h))


T_END = 5.4
"""Length of the motion (s)."""


def poses_at(cfg: StarfishScenario, t: float) -> dict[str, Pose]:
    """The scripted poses of the bowl and the palm at time t (s)."""
    # bowl: +-wobble about the y axis through its rim's -x point (the hand), 1.8-4.6 s
    u = (t - 1.8) / 2.8
    amp = cfg.wobble_deg * math.sin(math.pi * min(max(u, 0.0), 1.0))  # fades in and out
    ang = amp * math.sin(2.0 * math.pi * max(t - 1.8, 0.0) / cfg.wobble_period) if 0 < u < 1 else 0.0
    pivot = rim_point(cfg, math.pi)
    q = _quat_y(ang)
    from sfx.objects.quaternion import quat_rotate

    pos = pivot - quat_rotate(np.asarray(q), pivot)
    bowl = Pose(tuple(pos), q)  # type: ignore[arg-type]
    # palm: level, tilts 40 deg (fingers down, towards -x) about its wrist edge, leaves
    tilt = -cfg.tilt_deg * _smooth((t - 0.4) / 0.8)
    away = _smooth((t - 1.2) / 0.5)
    palm = Pose((cfg.palm_x + 0.15 * away, 0.0, cfg.palm_height + 0.12 * away), _quat_y(tilt))
    return {"bowl": bowl, "palm": palm}


def planning_world(cfg: StarfishScenario, frame: Frame) -> CollisionWorld:
    """The obstacles of one frame: bowl, hand and palm at the frame's poses."""
    from sfx.collision.world import CollisionWorld

    world = CollisionWorld()
    bowl = Pose.from_array(frame.obstacles["bowl"])
    world.add_obstacle(bowl_shapes(cfg), bowl, name="bowl", color=(0.75, 0.8, 0.85, 1.0))
    world.add_obstacle(hand_shapes(cfg), bowl, name="hand", color=(0.9, 0.75, 0.6, 1.0))
    world.add_obstacle(palm_shapes(), Pose.from_array(frame.obstacles["palm"]), name="palm",
                       color=(0.9, 0.72, 0.58, 1.0))
    return world


def _star_body(client: Any, model: Star, pose: np.ndarray) -> int:
    """The starfish as a pybullet multibody: the planning capsules, masses (kg, at the
    links' midpoints), revolute joints about each link's y axis with the limits."""
    from sfx.collision.bodies import client_id, pb
    from sfx.objects.star import Z_TO_X

    cid = client_id(client)
    body_shapes = model.part_shapes()[0]
    base = pb.createCollisionShapeArray(
        [pb.GEOM_CAPSULE] * len(body_shapes), radii=[s.radius for s in body_shapes],
        lengths=[s.length for s in body_shapes],
        collisionFramePositions=[s.pose.pos for s in body_shapes],
        collisionFrameOrientations=[s.pose.quat for s in body_shapes], physicsClientId=cid)
    m = model.n_links
    cols, pos, orn, parents, inertial, masses, limits = [], [], [], [], [], [], []
    for k in range(model.n_arms):
        phi = 2.0 * math.pi * k / model.n_arms
        for j in range(m):
            length = model.lengths[j]
            cols.append(pb.createCollisionShape(
                pb.GEOM_CAPSULE, radius=model.radii[j + 1], height=length,
                collisionFramePosition=(0.5 * length, 0, 0), collisionFrameOrientation=Z_TO_X,
                physicsClientId=cid))
            if j == 0:
                pos.append((model.spoke * math.cos(phi), model.spoke * math.sin(phi), 0.0))
                orn.append((0.0, 0.0, math.sin(0.5 * phi), math.cos(0.5 * phi)))
                parents.append(0)
            else:
                pos.append((model.lengths[j - 1], 0.0, 0.0))
                orn.append((0.0, 0.0, 0.0, 1.0))
                parents.append(k * m + j)  # the link before (pybullet: 0 is the base)
            inertial.append((0.5 * length, 0.0, 0.0))
            masses.append(model.link_masses[j])
            limits.append(model.limits[j])
    n = len(cols)
    body = int(pb.createMultiBody(
        model.body_mass, base, -1, list(pose[:3]), list(pose[3:7]), linkMasses=masses,
        linkCollisionShapeIndices=cols, linkVisualShapeIndices=[-1] * n, linkPositions=pos,
        linkOrientations=orn, linkInertialFramePositions=inertial,
        linkInertialFrameOrientations=[(0, 0, 0, 1)] * n, linkParentIndices=parents,
        linkJointTypes=[pb.JOINT_REVOLUTE] * n, linkJointAxis=[(0, 1, 0)] * n,
        physicsClientId=cid))
    for j in range(-1, n):  # one setting per call (a rejected one drops all)
        if j >= 0:
            pb.changeDynamics(body, j, jointLowerLimit=-limits[j], jointUpperLimit=limits[j],
                              physicsClientId=cid)
        pb.changeDynamics(body, j, lateralFriction=FRICTION, physicsClientId=cid)
        pb.changeDynamics(body, j, collisionMargin=1e-4, physicsClientId=cid)
    pb.changeDynamics(body, -1, activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING,
                      physicsClientId=cid)
    pb.setJointMotorControlArray(body, list(range(n)), pb.VELOCITY_CONTROL, forces=[0.0] * n,
                                 physicsClientId=cid)
    return body


def simulate(cfg: StarfishScenario) -> list[dict[str, Any]]:
    """Run the scripted motion: t, the starfish state x and the obstacle poses per frame."""
    from sfx.collision.bodies import BulletClient, client_id, make_body, pb, quiet_fds

    check(cfg)
    model = make_model(cfg)
    with quiet_fds():
        client = BulletClient(connection_mode=pb.DIRECT)
    try:
        cid = client_id(client)
        client.setGravity(0.0, 0.0, -G)
        client.setPhysicsEngineParameter(fixedTimeStep=cfg.sim_dt, numSolverIterations=60)
        start = poses_at(cfg, 0.0)
        movers = {"bowl": make_body(cid, bowl_shapes(cfg) + hand_shapes(cfg), start["bowl"],
                                    mass=2.0, margin=1e-4),
                  "palm": make_body(cid, palm_shapes(), start["palm"], mass=1.0, margin=1e-4)}
        drives = {}
        for name, body in movers.items():
            pose = start[name]
            for link in range(-1, client.getNumJoints(body)):
                client.changeDynamics(body, link, lateralFriction=FRICTION)
            drives[name] = client.createConstraint(body, -1, -1, -1, pb.JOINT_FIXED, (0, 0, 0),
                                                   (0, 0, 0), pose.pos, (0, 0, 0, 1), pose.quat)
        a, b = movers["bowl"], movers["palm"]
        for la in range(-1, client.getNumJoints(a)):
            for lb in range(-1, client.getNumJoints(b)):
                client.setCollisionFilterPair(a, b, la, lb, 0)
        # the starfish lying flat on the palm's fingers, its centre over their middle
        lie = np.array([cfg.palm_x - 0.1, 0.0, cfg.palm_height + model.radii[0] + 5e-4,
                        0.0, 0.0, 0.0, 1.0])
        star = _star_body(client, model, lie)
        joints = list(range(model.n_joints))
        n_steps = int(round(T_END / cfg.sim_dt))
        samples = set(np.linspace(0, n_steps, cfg.n_frames).round().astype(int).tolist())
        out: list[dict[str, Any]] = []
        for step in range(n_steps + 1):
            t = step * cfg.sim_dt
            for name, pose in poses_at(cfg, t).items():
                client.changeConstraint(drives[name], pose.pos, jointChildFrameOrientation=pose.quat,
                                        maxForce=500.0)
            st = client.getJointStates(star, joints)
            if step in samples:
                poses = {n: np.concatenate(client.getBasePositionAndOrientation(bd))
                         for n, bd in {"x": star, **movers}.items()}
                alpha = np.array([s[0] for s in st])
                out.append({"t": t, "bowl": poses["bowl"], "palm": poses["palm"],
                            "x": np.r_[poses["x"], alpha]})
            tau = -DAMPING * np.array([s[1] for s in st])
            client.setJointMotorControlArray(star, joints, pb.TORQUE_CONTROL, forces=tau.tolist())
            client.stepSimulation()
        return out
    finally:
        client.disconnect()


# ----------------------------------------------------------------------------- problem


def _collision(cfg: StarfishScenario, model: Star, world: CollisionWorld) -> Any:
    return collision_of(cfg, model, world, "polylines")


def extents(world: CollisionWorld, model: Star) -> dict[str, Any]:
    """Bounds, goal and the obstacles' footprint of one frame's world (m)."""
    lo, hi = world.obstacle_aabb()
    centre = 0.5 * (lo[:2] + hi[:2])
    radius = float(np.linalg.norm(0.5 * (hi[:2] - lo[:2])))
    z_goal = float(lo[2]) - model.reach - 0.01
    return {"lo": lo, "hi": hi, "centre": centre, "radius": radius, "z_goal": z_goal}


def bounds_of(cfg: StarfishScenario, model: Star, ext: dict[str, Any]
              ) -> tuple[np.ndarray, np.ndarray]:
    lim = np.tile(np.asarray(cfg.limits, float), model.n_arms)
    reach = ext["radius"] + model.reach + cfg.margin
    c = ext["centre"]
    low = np.r_[c - reach, ext["z_goal"] - GOAL_DEPTH, -lim]
    high = np.r_[c + reach, float(ext["hi"][2]) + HEADROOM, lim]
    return low, high


def make_problem(cfg: StarfishScenario, frame: Frame, world: CollisionWorld | None = None,
                 name: str = "starfish") -> EscapeProblem:
    """The escape problem of one frame: the configured backend (null: ``polylines``) among
    the frame's obstacles (a new :func:`planning_world`, owned by the test, if none is
    given); the model's first seed motions are the scripted escape (computed when first
    asked for)."""
    from sfx.collision.base import CollisionBase

    check(cfg)
    cache: dict[bytes, list[np.ndarray]] = {}
    holder: dict[str, EscapeProblem] = {}

    def escapes(x0: np.ndarray) -> list[np.ndarray]:
        key = np.asarray(x0, float).tobytes()
        if key not in cache:
            path = escape_path(holder["problem"], x0)
            cache[key] = [] if path is None else [path]
        return cache[key]

    model = make_model(cfg, escapes)
    own = world is None
    world = world if world is not None else planning_world(cfg, frame)
    collision = _collision(cfg, model, world)
    if own and isinstance(collision, CollisionBase):
        collision.own(world)
    ext = extents(world, model)
    low, high = bounds_of(cfg, model, ext)
    problem = EscapeProblem(
        model=model, collision=collision, low=low, high=high, start=frame.object,
        goal=GoalRegion(low=tuple(low[:3]), high=(high[0], high[1], ext["z_goal"])),
        resolution=default_resolution(collision.min_feature, cfg.resolution_fraction),
        name=name, require_goal_below=float(ext["lo"][2]))
    holder["problem"] = problem
    return problem


# ----------------------------------------------------------------------------- escape


def _carry(problem: EscapeProblem, x0: np.ndarray, lift: float, direction: np.ndarray,
           ) -> np.ndarray:
    """Waypoints: x0 lifted by ``lift``, carried horizontally along ``direction`` until
    the starfish is clear of the bounds' middle by the obstacles' footprint radius plus
    its reach, lowered to 5 mm under the goal's top."""
    model = problem.model
    lo, hi = problem.low[:3], problem.high[:3]
    centre = 0.5 * (lo[:2] + hi[:2])
    need = 0.5 * float(np.min(hi[:2] - lo[:2])) - 0.5 * model.reach  # inside the bounds
    up = x0.copy()
    up[2] += lift
    p = up[:2] - centre
    # the distance s >= 0 along direction at which |p + s d| = need
    b = float(p @ direction)
    s = -b + math.sqrt(max(b * b - float(p @ p) + need * need, 0.0))
    out = up.copy()
    out[:2] += s * direction
    down = out.copy()
    down[2] = float(problem.goal.high[2]) - 0.005
    return np.stack([x0, up, out, down])


def _edges_free(problem: EscapeProblem, path: np.ndarray) -> bool:
    return all(problem.edge(a, b)[0] for a, b in zip(path[:-1], path[1:], strict=True))


def escape_path(problem: EscapeProblem, x0: np.ndarray, tol: float = 0.003,
                ) -> np.ndarray | None:
    """The scripted escape from ``x0``: lifted straight up by the least height (bisection
    to ``tol`` m, edges checked at the problem's resolution) from which a horizontal move
    along one of :data:`N_DIRECTIONS` directions carries the starfish clear of the
    obstacles, then lowered outside them into the goal's height (:func:`_carry`); the
    lowest such lift over the directions whose path passes the dense certificate. None
    if no direction works. Waypoints (4, dim)."""
    x0 = np.asarray(x0, float)
    top = float(problem.high[2]) - model_top_room(problem) - x0[2]
    best: tuple[float, np.ndarray] | None = None
    for k in range(N_DIRECTIONS):
        a = 2.0 * math.pi * k / N_DIRECTIONS
        d = np.array([math.cos(a), math.sin(a)])
        if not _edges_free(problem, _carry(problem, x0, top, d)):
            continue
        lo, hi = 0.0, top
        if _edges_free(problem, _carry(problem, x0, 0.0, d)):
            hi = 0.0
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if _edges_free(problem, _carry(problem, x0, mid, d)) else (mid, hi)
        for lift in (hi, hi + tol, hi + 4 * tol, min(top, hi + 16 * tol)):
            path = _carry(problem, x0, lift, d)
            if best is not None and lift >= best[0]:
                break
            goal = path[-1].copy()
            goal[3:7], goal[7:] = (0.0, 0.0, 0.0, 1.0), 0.0
            if problem.certify(np.vstack([path, goal[None]])).valid:
                best = (lift, path)
                break
    return None if best is None else best[1]


def model_top_room(problem: EscapeProblem) -> float:
    """Room kept under the bounds' top for the lifted starfish (its reach), m."""
    return float(problem.model.reach)


def scripted_bound(problem: EscapeProblem) -> float:
    """The certified cost C(sigma) (Eq. 4, J) of :func:`escape_path` from the problem's
    start, ending at the goal state below its last waypoint (inf if none certifies)."""
    path = escape_path(problem, problem.start)
    if path is None:
        return math.inf
    goal = path[-1].copy()
    goal[3:7], goal[7:] = (0.0, 0.0, 0.0, 1.0), 0.0
    cert = problem.certify(np.vstack([path, goal[None]]))
    return cert.cost if cert.valid else math.inf


# ----------------------------------------------------------------------------- frames


def make_valid(x: np.ndarray, model: Star, collision: Any, tol: float = 1e-6,
               clearance: float = 2e-5, most: float = 3e-3) -> tuple[np.ndarray, float]:
    """Clip the joints to their limits and lift the starfish by the least +z (bisection to
    ``tol``, at most ``most``) that frees it, plus ``clearance`` (m). Returns the state
    and the lift."""
    x = np.array(x, float)
    x[3:7] /= np.linalg.norm(x[3:7])
    x[7:] = np.clip(x[7:], -model.joint_limits, model.joint_limits)

    def free(h: float) -> bool:
        return not bool(collision.in_collision(model.translated(x, np.array([0.0, 0.0, h]))
                                               [None])[0])

    if free(0.0):
        return x, 0.0
    if not free(most):
        raise RuntimeError(f"starfish state {x.tolist()} penetrates by more than {most} m")
    lo, hi = 0.0, most
    while hi - lo > tol:
        lo, hi = (lo, 0.5 * (lo + hi)) if free(0.5 * (lo + hi)) else (0.5 * (lo + hi), hi)
    x[2] += hi + clearance
    return x, hi + clearance


LABELS = {"A": 0.2, "B": 1.5, "C": 2.9, "D": 5.4}
"""Key frames at these times (s): on the palm (A), fallen into the bowl (B), the bowl
tilted in its wobble (C), at rest (D)."""


def make_frames(cfg: StarfishScenario) -> FrameSet:
    """The frames (module docstring), each valid for the planning geometry, with its
    start energy and the certified bound of its scripted escape."""
    check(cfg)
    model = make_model(cfg)
    dt = T_END / (cfg.n_frames - 1)
    labels = {int(round(t / dt)): k for k, t in LABELS.items()}
    frames = []
    for i, s in enumerate(simulate(cfg)):
        obstacles = {"bowl": np.asarray(s["bowl"]), "palm": np.asarray(s["palm"])}
        raw = Frame(i, "", np.asarray(s["x"]), obstacles)
        with planning_world(cfg, raw) as world:
            collision = _collision(cfg, model, world)
            x, lift = make_valid(np.asarray(s["x"]), model, collision)
            frame = Frame(i, labels.get(i, ""), x, obstacles)
            problem = make_problem(cfg, frame, world)
            bound = scripted_bound(problem)
            collision.close()
        frames.append(Frame(i, labels.get(i, ""), x, obstacles, {
            "t": float(s["t"]), "lift": lift, "energy": float(model.energy(x)),
            "scripted_bound": bound}))
    return FrameSet("starfish", frames, coords=model.coordinate_names, meta={
        "how": "pybullet simulation of the scripted palm tilt and bowl wobble "
               "(sfx.scenarios.starfish.simulate); joints clipped to their limits, "
               "penetrations removed by the least lift (param lift, m)"})


def _build(cfg: StarfishScenario, frame: Frame) -> Scene:
    world = planning_world(cfg, frame)
    problem = make_problem(cfg, frame, world, name=f"starfish[{frame.index}]")
    return Scene(
        problem=problem, world=world, frame=frame, reference=None,
        reference_note="none in closed form; scripted_bound: the certified cost of the least "
                       "straight lift from which a horizontal move clears the obstacles",
        camera=Camera(target=(0.0, 0.0, 0.04), distance=0.6, yaw=30.0, pitch=-35.0),
        info={"e_start": problem.e_start,
              "scripted_bound": frame.params.get("scripted_bound", math.nan)})


def _frame_params(cfg: StarfishScenario) -> dict[str, Any]:
    """The frame parameters: the config's fields and a hash of the code's constants that
    shape the frames (obstacle shapes, the motion's timing, the simulation's damping and
    friction, the scripted escape's directions): frames follow them."""
    import hashlib
    import json

    from sfx.scenarios.base import frame_fields

    check(cfg)
    shapes = [repr(s) for s in (*bowl_shapes(cfg), *hand_shapes(cfg), *palm_shapes())]
    blob = json.dumps([shapes, HEADROOM, GOAL_DEPTH, DAMPING, FRICTION, N_DIRECTIONS, T_END,
                       LABELS])
    return frame_fields(cfg) | {"geometry": hashlib.sha256(blob.encode()).hexdigest()[:12]}


SPEC = ScenarioSpec(
    name="starfish", schema=StarfishScenario, make_frames=make_frames, build=_build,
    frame_params=_frame_params,
    description="tab-scenarios starfish: a five-armed starfish (16 DoF) dropped from a "
                "tilting palm into a bowl that a hand wobbles",
    collision="polylines")
