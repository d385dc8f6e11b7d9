"""Objects resting in bowls on a robot flange (figure ``fig-phys`` ii): e / (m g) in dm.

Geometry (primitives only; m; z = 0 is the flange face the bowl stands on; t = wall_radius):

* bowl (obstacle ``bowl``): a surface of revolution. Floor: a solid disc (``Cylinder``,
  radius 2.5 cm, z in [0, floor_thickness = 8 mm]). Wall: stacked capsule rings (tube
  radius t = 5 mm, a 1 cm wall) whose centre circles follow a quarter ellipse in (r, z)
  from (floor_radius, floor_thickness - t), tangent to the floor (tube tops flush with
  it), to (rim_radius, rim_height - t), vertical there. The top ring is the rim: crest at
  ``rim_height`` (3.8 / 5.3 / 6.9 cm for S / M / L) on the circle of ``rim_radius``
  (7.6 / 8.2 / 8.7 cm). Rings are <= ``ring_spacing`` = 6 mm apart along the profile
  (< 2 t: the wall is closed, its thinnest spot 2 sqrt(t^2 - (s/2)^2) >= 7 mm), chord sag
  <= 1 mm: 202 / 263 / 326 shapes (:class:`CollisionWorld` chunks them by 16).
* flange (obstacle ``flange``): a cylinder (radius 3.15 cm, 1.1 cm) under the bowl and
  the arm link under it (radius 4 cm, 5 cm).
* objects (6 DoF, E = m g z_com; the model origin is the centre of mass of the union of
  the primitives, on a 1 mm grid): tennis ball, a sphere (r 3.1 cm, 58 g); tape roll
  (outer radius 2.7 cm, chosen inner radius 1.9 cm, width 2 cm, 32 g), 16 boxes around
  the annulus (exact section, outer 16-gon inscribed in the 2.7 cm circle); glue stick, a
  cylinder (r 1.3 cm, 10.6 cm, 20 g); banana, 13.5 cm tip to tip, 6 capsules of radius
  1.5 cm on an arc of radius 9 cm (67 degrees), 32 g.

Frames (labels ``S/tennis_ball`` ...): pybullet forward simulation. The object (model
shapes, mass, grid inertia) is released at rest over the floor centre, its lowest point
1 cm above the floor, lying (tape and banana flat, glue stick horizontal), tilted by
``drop_tilt_deg`` = 10 degrees about a horizontal axis and turned about z (both drawn from
``seed`` and the frame), and simulated at 1/240 s until it rests (speed < 1 mm/s, spin
< 0.02 rad/s for 0.5 s; at most 10 s), with Bullet's 1 mm margins (near-zero margins let
it sink through the floor disc). The resting pose is lifted along +z by the least amount
(bisection) that frees it in the planning geometry, plus 10 um (parameter ``lift``).

Problem: goal = a box below every obstacle, any orientation. Reference: the ball's centre
must pass over the rim's crest, e_ref = m g (rim_height + r - z_0), exact. Where the centre
of mass lies in the solid (ball, glue stick, banana) it cannot cross the closed wall, so it
must cross the crest plane: ``info["lower_bound"]`` = m g max(rim_height - z_0, 0).
``info["pure_lift"]``: a certified upper bound for every frame, the path that lifts the
object in its start orientation until its lowest point clears the crest, moves it out
radially and drops it into the goal: m g (rim_height - lowest point + 0.1 mm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.geometry import (
    Box,
    Capsule,
    Cylinder,
    Pose,
    Shape,
    Sphere,
    aabb,
    capsule_chain,
    quat_multiply,
    quat_rotate,
    torus_capsules,
)
from sfx.objects import RigidBody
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

if TYPE_CHECKING:
    from sfx.collision.world import CollisionWorld

OBJECTS = ("tennis_ball", "tape_roll", "glue_stick", "banana")
IDENTITY7 = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
SIM_MARGIN = 1e-3
"""Bullet's default collision margin (m), restored in the simulation world."""
SIM_GROUP = 8  # collision group of the simulated body: obstacles, not checkers, see it


@dataclass
class BowlParams(ScenarioConfig):
    """Bowls, flange, simulation and problem settings shared by ``bowl`` and ``tori``.

    Attributes
    ----------
    bowls : bowl names; ``rim_heights`` (flange face to rim crest) and ``rim_radii``
        (rim ring's centre circle), m, one per bowl.
    wall_radius, floor_thickness, floor_radius, ring_spacing, max_sag : the bowl, m.
    flange_radius, flange_thickness, arm_radius, arm_length : flange and arm link, m.
    g : m/s^2. time_step, max_sim_time : s. friction : the object's Coulomb coefficient
        (the bowl's is 1; Bullet multiplies them). rolling_friction : m. damping : linear
        and angular. drop_gap, clearance : m. drop_tilt_deg : deg. seed : drop poses.
    bounds_margin, goal_depth, resolution : m (resolution null: feature / 4).
    collision : backend (null: ``auto``: pybullet, the bowl has cylinders).
    """

    name: str = "bowl"
    bowls: list[str] = field(default_factory=lambda: ["S", "M", "L"])
    rim_heights: list[float] = field(default_factory=lambda: [0.038, 0.053, 0.069])
    rim_radii: list[float] = field(default_factory=lambda: [0.076, 0.082, 0.087])
    wall_radius: float = 0.005
    floor_thickness: float = 0.008
    floor_radius: float = 0.025
    ring_spacing: float = 0.006
    max_sag: float = 0.001
    flange_radius: float = 0.0315
    flange_thickness: float = 0.011
    arm_radius: float = 0.04
    arm_length: float = 0.05
    g: float = 9.81
    time_step: float = 1.0 / 240.0
    max_sim_time: float = 10.0
    friction: float = 0.5
    rolling_friction: float = 1e-4
    damping: float = 0.1
    drop_gap: float = 0.01
    drop_tilt_deg: float = 10.0
    clearance: float = 1e-5
    seed: int = 0
    bounds_margin: float = problem_field(0.02)
    goal_depth: float = problem_field(0.02)
    resolution: float | None = problem_field(None)


@dataclass
class BowlScenario(BowlParams):
    """Four objects in three bowls; see the module docstring (lengths m, masses kg)."""

    objects: list[str] = field(default_factory=lambda: list(OBJECTS))
    ball_radius: float = 0.031
    ball_mass: float = 0.058
    tape_outer_radius: float = 0.027
    tape_inner_radius: float = 0.019
    tape_width: float = 0.02
    tape_mass: float = 0.032
    tape_segments: int = 16
    glue_radius: float = 0.013
    glue_length: float = 0.106
    glue_mass: float = 0.02
    banana_length: float = 0.135
    banana_radius: float = 0.015
    banana_bend_radius: float = 0.09
    banana_mass: float = 0.032
    banana_segments: int = 6


@dataclass(frozen=True)
class Item:
    """A fixtured object: shapes about its centre of mass, mass (kg), lying orientation."""

    name: str
    shapes: tuple[Shape, ...]
    mass: float
    inertia: tuple[float, float, float]
    lying: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


# ----------------------------------------------------------------------------- checks

def check_positive(cfg: object, *names: str) -> None:
    for n in names:
        v = getattr(cfg, n)
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise InvalidConfig(f"scenario.{n}", v, "a positive number")


def check_params(cfg: BowlParams) -> None:
    """Validate the shared fields (raises :class:`InvalidConfig` naming the field)."""
    check_positive(cfg, "wall_radius", "floor_thickness", "floor_radius", "ring_spacing",
              "max_sag", "flange_radius", "flange_thickness", "arm_radius", "arm_length",
              "g", "time_step", "max_sim_time", "friction", "drop_gap", "clearance",
              "bounds_margin", "goal_depth")
    n = len(cfg.bowls)
    if n == 0 or len(set(cfg.bowls)) != n:
        raise InvalidConfig("scenario.bowls", cfg.bowls, "a non-empty list of distinct names")
    if not cfg.ring_spacing < 2 * cfg.wall_radius:
        raise InvalidConfig("scenario.ring_spacing", cfg.ring_spacing,
                            f"< 2 wall_radius = {2 * cfg.wall_radius} m (a closed wall)")
    for key, least in (("rim_heights", cfg.floor_thickness + cfg.wall_radius),
                       ("rim_radii", cfg.floor_radius + cfg.wall_radius)):
        vals = getattr(cfg, key)
        if len(vals) != n or not all(v > least for v in vals):
            raise InvalidConfig(f"scenario.{key}", vals, f"{n} values (one per bowl) > {least:.4g}")
    if cfg.resolution is not None and not cfg.resolution > 0:
        raise InvalidConfig("scenario.resolution", cfg.resolution, "null or a positive step in m")


def bowl_index(cfg: BowlParams, size: str, field: str = "scenario.bowls") -> int:
    """Index of bowl ``size`` in ``cfg.bowls`` (``field`` names the setting in errors)."""
    if size not in cfg.bowls:
        raise InvalidConfig(field, size, f"one of {cfg.bowls}")
    return cfg.bowls.index(size)


# ----------------------------------------------------------------------------- bowl geometry

def bowl_profile(cfg: BowlParams, size: str) -> np.ndarray:
    """Centre points (k, 2) ``(r, z)`` of the wall rings, floor edge to rim (see module doc)."""
    i = bowl_index(cfg, size)
    t = cfg.wall_radius
    rb, z0 = cfg.floor_radius, cfg.floor_thickness - t
    rr, z1 = cfg.rim_radii[i], cfg.rim_heights[i] - t
    theta = np.linspace(0.0, 0.5 * math.pi, 4001)
    pts = np.stack([rb + (rr - rb) * np.sin(theta), z1 - (z1 - z0) * np.cos(theta)], 1)
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]
    n = max(2, math.ceil(s[-1] / (0.999 * cfg.ring_spacing)) + 1)
    targets = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(targets, s, pts[:, 0]), np.interp(targets, s, pts[:, 1])], 1)


def ring_segments(radius: float, max_sag: float, minimum: int = 8) -> int:
    """Chords of a ring of ``radius`` whose sag ``r (1 - cos(pi / n))`` is <= ``max_sag``."""
    return max(minimum, math.ceil(math.pi / math.acos(max(-1.0, 1.0 - max_sag / radius))))


def bowl_shapes(cfg: BowlParams, size: str) -> list[Shape]:
    """The floor disc and the wall rings of bowl ``size`` (in the bowl frame)."""
    b = cfg.floor_thickness
    shapes: list[Shape] = [Cylinder(cfg.floor_radius, b, pose=Pose((0.0, 0.0, 0.5 * b)))]
    for r, z in bowl_profile(cfg, size):
        n = ring_segments(float(r), cfg.max_sag)
        shapes += torus_capsules(float(r), cfg.wall_radius, n, pose=Pose((0.0, 0.0, float(z))))
    return shapes


def flange_shapes(cfg: BowlParams) -> list[Shape]:
    """The robot flange under the bowl and the arm link under it."""
    f, a = cfg.flange_thickness, cfg.arm_length
    return [Cylinder(cfg.flange_radius, f, pose=Pose((0.0, 0.0, -0.5 * f))),
            Cylinder(cfg.arm_radius, a, pose=Pose((0.0, 0.0, -f - 0.5 * a)))]


def make_world(cfg: BowlParams, size: str, poses: dict | None = None) -> CollisionWorld:
    """A world with obstacles ``bowl`` and ``flange`` at ``poses`` (default: identity)."""
    from sfx.collision.world import CollisionWorld

    poses = poses or {}
    world = CollisionWorld()
    for name, shapes, color in (("bowl", bowl_shapes(cfg, size), (0.85, 0.85, 0.9, 1.0)),
                                ("flange", flange_shapes(cfg), (0.4, 0.4, 0.45, 1.0))):
        pose = Pose.from_array(poses.get(name, IDENTITY7))
        world.add_obstacle(shapes, pose=pose, name=name, color=color)
    return world


# ----------------------------------------------------------------------------- objects

def inside_any(shapes: tuple[Shape, ...] | list[Shape], pts: np.ndarray) -> np.ndarray:
    """Whether points (N, 3) lie in the union of primitive shapes (exact, numpy)."""
    hit = np.zeros(len(pts), bool)
    for s in shapes:
        q = s.pose.quat
        p = quat_rotate((-q[0], -q[1], -q[2], q[3]), pts - np.asarray(s.pose.pos))  # local
        if isinstance(s, Sphere):
            hit |= np.einsum("ij,ij->i", p, p) <= s.radius ** 2
        elif isinstance(s, Capsule):
            c = p.copy()
            c[:, 2] -= np.clip(p[:, 2], -0.5 * s.length, 0.5 * s.length)
            hit |= np.einsum("ij,ij->i", c, c) <= s.radius ** 2
        elif isinstance(s, Cylinder):
            hit |= (np.abs(p[:, 2]) <= 0.5 * s.length) & (p[:, 0] ** 2 + p[:, 1] ** 2 <= s.radius ** 2)
        elif isinstance(s, Box):
            hit |= np.all(np.abs(p) <= np.asarray(s.half_extents), axis=1)
        else:
            raise TypeError(f"inside_any: {type(s).__name__} is not a primitive")
    return hit


def mass_properties(shapes: list[Shape], mass: float, step: float = 1e-3):
    """Centre of mass (3,) and inertia diagonal about it: uniform density, the union of
    the shapes sampled at the cell centres of a ``step`` grid (the objects are symmetric
    about their model axes, so these are principal axes)."""
    lo, hi = aabb(shapes)
    axes = [np.arange(a + 0.5 * step, b, step) for a, b in zip(lo, hi, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    pts = grid[inside_any(shapes, grid)]
    com = pts.mean(0)
    sq = (pts - com) ** 2
    inertia = mass * np.array([sq[:, 1] + sq[:, 2], sq[:, 0] + sq[:, 2], sq[:, 0] + sq[:, 1]]).mean(1)
    return com, tuple(float(v) for v in inertia)


def make_item(name: str, shapes: list[Shape], mass: float,
              lying: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)) -> Item:
    """An :class:`Item` whose shapes are re-expressed about their centre of mass."""
    com, inertia = mass_properties(shapes, mass)
    moved = tuple(replace(s, pose=Pose(tuple(np.asarray(s.pose.pos) - com), s.pose.quat))
                  for s in shapes)
    return Item(name, moved, mass, inertia, lying)


def object_item(cfg: BowlScenario, name: str) -> Item:
    """The model of object ``name`` (one of :data:`OBJECTS`)."""
    h = math.sqrt(0.5)
    if name == "tennis_ball":
        return make_item(name, [Sphere(cfg.ball_radius)], cfg.ball_mass)
    if name == "tape_roll":
        n, ro, ri = cfg.tape_segments, cfg.tape_outer_radius, cfg.tape_inner_radius
        face = ro * math.cos(math.pi / n)
        if not (isinstance(n, int) and 8 <= n <= 16 and 0 < ri < face):
            raise InvalidConfig("scenario.tape_inner_radius/tape_segments", (ri, n),
                                f"8..16 segments and 0 < inner radius < {face:.4g} m")
        he, c = (0.5 * (face - ri), ro * math.sin(math.pi / n), 0.5 * cfg.tape_width), 0.5 * (face + ri)
        boxes = [Box(he, pose=Pose((c * math.cos(a), c * math.sin(a), 0.0),
                                   (0.0, 0.0, math.sin(a / 2), math.cos(a / 2))))
                 for a in 2 * math.pi * np.arange(n) / n]
        return make_item(name, boxes, cfg.tape_mass)
    if name == "glue_stick":
        return make_item(name, [Cylinder(cfg.glue_radius, cfg.glue_length)], cfg.glue_mass,
                         lying=(0.0, h, 0.0, h))
    if name == "banana":
        r, rho, n = cfg.banana_radius, cfg.banana_bend_radius, cfg.banana_segments
        arc = (cfg.banana_length - 2 * r) / rho
        if not (isinstance(n, int) and 1 <= n <= 16 and 0 < arc < 1.5 * math.pi):
            raise InvalidConfig("scenario.banana_length", cfg.banana_length,
                                "> 2 banana_radius, with 1..16 segments and a bend < 270 deg")
        phi = 0.5 * math.pi + arc * (np.arange(n + 1) / n - 0.5)
        pts = np.stack([rho * np.cos(phi), rho * np.sin(phi), np.zeros_like(phi)], 1)
        return make_item(name, capsule_chain(pts, r), cfg.banana_mass)
    raise InvalidConfig("scenario.objects", name, f"one of {', '.join(OBJECTS)}")


# ----------------------------------------------------------------------------- simulation

def _sim_body(world: CollisionWorld, item: Item, pose7: np.ndarray, cfg: BowlParams) -> int:
    """A dynamic pybullet body of the item's shapes (<= 16) in the world's client."""
    from sfx.collision.bodies import MAX_COMPOUND, make_body

    if len(item.shapes) > MAX_COMPOUND:
        raise ValueError(f"{item.name}: {len(item.shapes)} shapes, at most {MAX_COMPOUND} for "
                         "the simulation")
    c = world.client
    body = make_body(world.client_id, item.shapes, pose7.tolist(), mass=item.mass)
    c.changeDynamics(body, -1, localInertiaDiagonal=list(item.inertia),
                     lateralFriction=cfg.friction, rollingFriction=cfg.rolling_friction,
                     spinningFriction=cfg.rolling_friction, restitution=0.0,
                     linearDamping=cfg.damping, angularDamping=cfg.damping)
    c.setCollisionFilterGroupMask(body, -1, SIM_GROUP, -1)
    for body_id, link in ((b, k) for b in world.obstacles for k in range(-1, c.getNumJoints(b))):
        c.changeDynamics(body_id, link, lateralFriction=1.0, restitution=0.0,
                         collisionMargin=SIM_MARGIN)
    return body


def drop_pose(cfg: BowlParams, item: Item, rng: np.random.Generator) -> np.ndarray:
    """Release pose over the floor centre: lying pose, seeded tilt and heading."""
    axis, half_yaw = rng.uniform(0.0, 2 * math.pi), 0.5 * rng.uniform(0.0, 2 * math.pi)
    tilt = 0.5 * math.radians(cfg.drop_tilt_deg)  # half angles of the quaternions
    q_tilt = (math.sin(tilt) * math.cos(axis), math.sin(tilt) * math.sin(axis), 0.0, math.cos(tilt))
    q = quat_multiply((0.0, 0.0, math.sin(half_yaw), math.cos(half_yaw)),
                      quat_multiply(q_tilt, item.lying))
    low = aabb(list(item.shapes), Pose((0.0, 0.0, 0.0), q))[0][2]
    return np.array([0.0, 0.0, cfg.floor_thickness + cfg.drop_gap - low, *q])


def lift_free(checker, pose7: np.ndarray, clearance: float) -> float:
    """Least +z lift (m, bisection to 1e-7) making ``pose7`` collision-free, plus clearance."""
    if not checker.in_collision_one(pose7):
        return 0.0

    def free(dz: float) -> bool:
        return not checker.in_collision_one(pose7 + np.r_[0.0, 0.0, dz, 0, 0, 0, 0])

    lo, hi = 0.0, 1e-4
    while not free(hi):
        if hi > 0.05:
            raise RuntimeError(f"pose {pose7.tolist()} is not freed by a 5 cm lift")
        hi *= 2.0
    while hi - lo > 1e-7:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if free(mid) else (mid, hi)
    return hi + clearance


def settle(cfg: BowlParams, size: str, item: Item,
           rng: np.random.Generator) -> tuple[np.ndarray, dict[str, float]]:
    """Drop ``item`` into bowl ``size``, simulate until it rests: the free resting pose (7,)
    and parameters ``t_settle`` (s), ``settled`` (1: rested in time) and ``lift`` (m)."""
    with make_world(cfg, size) as world, make_world(cfg, size) as sim:
        checker = world.rigid_checker(list(item.shapes))
        x = drop_pose(cfg, item, rng)
        while checker.in_collision_one(x):  # the tilted object must start free
            x[2] += 0.005
        c = sim.client
        c.setGravity(0.0, 0.0, -cfg.g)
        c.setPhysicsEngineParameter(fixedTimeStep=cfg.time_step, deterministicOverlappingPairs=1)
        body = _sim_body(sim, item, x, cfg)
        steps, calm, need = 0, 0, math.ceil(0.5 / cfg.time_step)
        n_max = math.ceil(cfg.max_sim_time / cfg.time_step)
        while steps < n_max and calm < need:
            c.stepSimulation()
            steps += 1
            v, w = c.getBaseVelocity(body)
            calm = calm + 1 if np.linalg.norm(v) < 1e-3 and np.linalg.norm(w) < 0.02 else 0
        pos, quat = c.getBasePositionAndOrientation(body)
        pose = np.r_[pos, np.asarray(quat) / np.linalg.norm(quat)]
        lift = lift_free(checker, pose, cfg.clearance)
    pose[2] += lift
    return pose, {"t_settle": steps * cfg.time_step, "settled": float(calm >= need), "lift": lift}


def make_frame(cfg: BowlScenario, size: str, obj: str, index: int = 0) -> Frame:
    """The frame of object ``obj`` settled in bowl ``size``."""
    item = object_item(cfg, obj)
    rng = np.random.default_rng([int(cfg.seed), bowl_index(cfg, size), OBJECTS.index(obj)])
    pose, params = settle(cfg, size, item, rng)
    obstacles = {"bowl": IDENTITY7.copy(), "flange": IDENTITY7.copy()}
    return Frame(index, f"{size}/{obj}", pose, obstacles, params)


def make_frames(cfg: BowlScenario) -> FrameSet:
    """Every bowl x object, bowls outer (see the module docstring)."""
    check(cfg)
    frames = [make_frame(cfg, s, o, i * len(cfg.objects) + j)
              for i, s in enumerate(cfg.bowls) for j, o in enumerate(cfg.objects)]
    meta = {"how": "pybullet forward simulation: each object dropped into each bowl, settled, "
                   "lifted free of the planning geometry (param lift)", "seed": cfg.seed,
            "generator": "sfx.scenarios.bowl.make_frames", "pybullet": pybullet_version()}
    return FrameSet("bowl", frames, meta, coords=list(RigidBody.coordinate_names))


def pybullet_version() -> int:
    from sfx.collision.bodies import pb

    return int(pb.getAPIVersion())


# ----------------------------------------------------------------------------- scenes

def pure_lift(problem: EscapeProblem, crest: float, r_out: float) -> float:
    """Certified upper bound (J): lift in the start orientation until the lowest point is
    0.1 mm over the crest height, move out to radius ``r_out``, drop into the goal."""
    x0 = problem.start
    up = x0.copy()
    up[2] += crest + 1e-4 - aabb(list(problem.model.shapes), Pose.from_array(x0))[0][2]
    n = float(np.linalg.norm(x0[:2]))
    out = np.r_[r_out * (x0[:2] / n if n > 1e-9 else np.array([1.0, 0.0])), up[2:]]
    down = np.r_[out[:2], problem.goal.high[2], out[3:]]
    cert = problem.certify(np.array([x0, up, out, down]))
    problem.collision.in_collision(x0[None])  # leave the object at its start (pictures)
    return cert.cost if cert.valid else math.inf


def make_scene(cfg: BowlParams, size: str, item: Item, frame: Frame, name: str) -> Scene:
    """The escape problem of ``item`` at the frame's pose in bowl ``size`` (see module doc)."""
    world = make_world(cfg, size, dict(frame.obstacles))
    model = RigidBody(shapes=item.shapes, mass=item.mass, g=cfg.g)
    collision = collision_of(cfg, model, world)
    (lo, hi), ro = world.obstacle_aabb(), model.radius
    w = float(max(-lo[0], hi[0], -lo[1], hi[1])) + ro + cfg.bounds_margin
    z_goal = float(lo[2]) - ro - 1e-3  # the whole object below every obstacle
    low = np.array([-w, -w, z_goal - cfg.goal_depth])
    high = np.array([w, w, float(hi[2]) + ro + cfg.bounds_margin])
    res = cfg.resolution or default_resolution(collision.min_feature)
    problem = EscapeProblem(
        model=model, collision=collision, low=low, high=high, start=np.asarray(frame.object),
        goal=GoalRegion(low=tuple(low), high=(w, w, z_goal)), resolution=res,
        name=f"{name}/{frame.label}", require_goal_below=float(lo[2]))
    h, z0 = float(cfg.rim_heights[bowl_index(cfg, size)]), float(frame.object[2])
    info = {"bowl": size, "object": item.name, "rim_height": h, "mass": item.mass, "z_start": z0}
    if inside_any(item.shapes, np.zeros((1, 3)))[0]:  # the centre of mass is in the solid
        info["lower_bound"] = item.mass * cfg.g * max(h - z0, 0.0)
    info["pure_lift"] = pure_lift(problem, h, float(max(hi[0], hi[1])) + ro + 1e-3)
    return Scene(problem=problem, world=world, frame=frame, energy_scale=item.mass * cfg.g / 10,
                 unit="dm", camera=Camera(target=(0.0, 0.0, 0.5 * h), distance=0.4,
                                          yaw=30.0, pitch=-40.0), info=info)


def build(cfg: BowlScenario, frame: Frame) -> Scene:
    """The scene of one frame (label ``<bowl>/<object>``); the ball's carry the reference."""
    check(cfg)
    size, _, obj = frame.label.partition("/")
    if size not in cfg.bowls or obj not in OBJECTS:
        raise InvalidConfig("frame", frame.label, f"<bowl>/<object>, bowl in {cfg.bowls}, "
                                                  f"object in {list(OBJECTS)}")
    item = object_item(cfg, obj)
    scene = make_scene(cfg, size, item, frame, "bowl")
    if obj == "tennis_ball":
        z = cfg.ball_radius + scene.info["rim_height"]
        scene.reference = item.mass * cfg.g * (z - float(frame.object[2]))
        scene.reference_note = "exact: the ball's centre must pass over the rim's crest + r"
    else:
        scene.reference_note = "none; see info lower_bound (if any) and pure_lift"
    return scene


def check(cfg: BowlScenario) -> None:
    """Validate the config (raises :class:`InvalidConfig` naming the field)."""
    check_params(cfg)
    check_positive(cfg, "ball_radius", "ball_mass", "tape_outer_radius", "tape_inner_radius",
              "tape_width", "tape_mass", "glue_radius", "glue_length", "glue_mass",
              "banana_length", "banana_radius", "banana_bend_radius", "banana_mass")
    if not cfg.objects or any(o not in OBJECTS for o in cfg.objects):
        raise InvalidConfig("scenario.objects", cfg.objects, f"a list of {', '.join(OBJECTS)}")


frame_params = frame_fields
"""Every field the frames depend on: all but the problem settings (bowl and tori)."""


SPEC = ScenarioSpec(
    name="bowl", schema=BowlScenario, make_frames=make_frames, build=build,
    frame_params=frame_params, description="tennis ball, tape roll, glue stick, banana in "
    "bowls S/M/L on a robot flange (fig-phys ii); e / (m g) in dm")
