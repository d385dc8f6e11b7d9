"""Scooping a fish with a shovel (figure ``fig-qual`` bottom): a 10-link chain, 15 DoF.

Object (``design.md``): a :class:`sfx.objects.Chain` of 10 links of 3 cm (0.30 m), radius
1.25 cm, 0.1 kg each, 9 revolute joints about the links' y axis (one bending plane),
limits +-[.5 .4 .3 .25 .25 .2 .2 .15 .1] rad, k = 10 N m/rad: E = sum m g z_i + sum
1/2 k a_j^2 (Eq. 1), g = 9.81.

Obstacles (boxes and capsules): ``table``, a 0.6 x 0.6 x 0.03 m top with its upper face
at z = 0; ``shovel``, a dustpan: blade 0.36 m wide inside, 0.20 m deep, 8 mm thick, a
15 degree bevel at its front edge (a ramp, not a step), back lip and side walls 1 cm
thick and 9 cm high, a handle (capsule r 1.2 cm, 16 cm long, 35 degrees up) behind the
lip; its frame sits at the middle of the blade's front bottom edge, x out of the mouth,
z normal to the blade; ``hand``, a fist of capsules (palm, four fingers, thumb).

Frames (70 over 3.8 s): a deterministic pybullet simulation (1 ms steps). The fish is a
multibody with the planning capsules, limits, 0.1 kg links and torques -k a - c da/dt
(c = 0.01 N m s, simulation only), lying across the scooping direction. The shovel and
the hand follow smoothstep keyframes through fixed constraints. As in the paper, the hand
sweeps the fish up the bevel into the resting shovel (A, B: in the paper, hand, table and
shovel cage it; here B is not a cage, below), then takes the handle; the shovel lifts level (C: the open mouth lets the fish slide
out) and tilts the mouth up 30 degrees; the fish slides against the lip (D). Each stored
state is valid for the planning geometry: joints clipped to their limits, then the least
+z lift that frees the fish (pressed sideways: the least move along the summed contact
normals) plus 20 um, stored as ``param`` lift (0.03-0.1 mm).

Escape (Sec. IV): the goal is a 10 cm slab whose top lies 1 cm below the table's underside
minus the fish's reach, any orientation, joints at rest (the fish falls past the table's
edge); bounds: table footprint +- ``margin``, obstacles' top + 10 cm. No closed-form
reference (the tests certify a lower bound while the fish lies in the shovel: every point
of its axis must pass the rim's lowest height).

The plotted frames before the scoop (0, 2 = A, 4, 8 and 12) escape at 0 J: the fish lies
on the table across the shovel's mouth, spine along y, and nothing stops it sliding along
its spine off the table's edge into the goal (the quasi-static model has no friction),
so the scripted slide (:func:`sfx.seeds.slide_escapes`, "slide 90 deg, lift 0.0 mm")
certifies C(sigma) = 0 and every estimator returns it. Escaping there means leaving the
table, not the shovel: the shovel and the hand do not yet hold the fish. The value becomes
positive once the hand has swept the fish up the bevel (B, frame 16), but stays small
until the shovel lifts: in this geometry the hand is a narrow fist (about 7 cm across in
y) in front of a 36 cm mouth, so B is not a cage. The fish's shape frozen at x_init and
moved as a rigid body (:func:`sfx.frozen.frozen_escapes`) backs into the mouth, turns
round the fist in front of the side walls and slides off the table's side: certified
0.0010 J at B, 0.008 J at 20, 0.030 J at 24, 0.002 J at 28 (80 000 samples, roadmap
seeds 0 and 1, the lower), where the scripted slides over the front cost 0.8 J and the
15-DoF searches found nothing below 0.119 J at B.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.frozen import frozen_escapes
from sfx.geometry import Box, Capsule, Pose, Shape, quat_from_z_to
from sfx.objects import Chain, G
from sfx.problem import EscapeProblem, GoalRegion, default_resolution
from sfx.scenarios.base import (
    Camera,
    ScenarioConfig,
    ScenarioSpec,
    Scene,
    collision_of,
    problem_field,
)
from sfx.seeds import slide_escapes

if TYPE_CHECKING:
    from sfx.collision.world import CollisionWorld

FishChain = Chain
"""The fish's model: :class:`sfx.objects.Chain` (its compiled kinematics moved there)."""


def __getattr__(name: str) -> object:
    """``FishCollision`` is :class:`sfx.collision.pybullet.BroadphaseChainCollision`."""
    if name == "FishCollision":
        from sfx.collision.pybullet import BroadphaseChainCollision

        return BroadphaseChainCollision
    raise AttributeError(f"module 'sfx.scenarios.fish' has no attribute {name!r}")


@dataclass
class FishScenario(ScenarioConfig):
    """Scooping a fish (module docstring); m, kg, N m/rad, rad, s, degrees.

    ``shovel_keys``: rows (t, x, z, pitch) of the blade's front bottom edge (pitch > 0
    tips the mouth down), smoothstep in between; ``hand_keys``: rows (t, x, z, pitch) of
    the hand (pitch 0: held axis along -x, palm up) until it takes the handle at
    ``grip_time``; ``fish_x``: the fish's line on the table (spine along y); bounds: the
    table footprint +- ``margin``; ``resolution``: motion-checking step (null:
    ``resolution_fraction`` of the thinnest feature, the 8 mm blade); ``collision``: the
    backend (null: ``primitives``, the exact compiled kernels; ``pybullet``).
    """

    name: str = "fish"
    link_length: float = 0.03
    link_radius: float = 0.0125
    link_mass: float = 0.1
    stiffness: float = 10.0
    limits: list[float] = field(default_factory=lambda: [.5, .4, .3, .25, .25, .2, .2, .15, .1])
    table_size: list[float] = field(default_factory=lambda: [0.6, 0.6, 0.03])
    blade_width: float = 0.36
    blade_depth: float = 0.2
    blade_thickness: float = 0.008
    lip_height: float = 0.09
    wall_height: float = 0.09
    shovel_keys: list[list[float]] = field(default_factory=lambda: [
        [0.0, -0.06, 0.0, 0.0], [2.0, -0.06, 0.0, 0.0], [2.5, -0.1, 0.1, 0.0],
        [2.7, -0.1, 0.1, 0.0], [3.5, -0.12, 0.15, -30.0], [3.8, -0.12, 0.15, -30.0]])
    hand_keys: list[list[float]] = field(default_factory=lambda: [
        [0.0, 0.12, 0.0355, 0.0], [0.15, 0.12, 0.0355, 0.0], [1.45, -0.11, 0.0355, 0.0],
        [1.6, -0.08, 0.16, 0.0], [1.8, -0.3, 0.2, 20.0]])
    grip_time: float = 2.0
    fish_x: float = 0.06
    n_frames: int = 70
    sim_dt: float = 0.001
    margin: float = problem_field(0.2)
    resolution: float | None = problem_field(None)
    resolution_fraction: float = problem_field(0.25)


WALL, BEVEL, HANDLE = 0.01, 15.0, (0.012, 0.16, 35.0)
"""Lip and wall thickness (m); bevel slope (deg); handle radius, length (m), elevation (deg)."""
HEADROOM, GOAL_DEPTH, DAMPING = 0.1, 0.1, 0.01
"""Bounds' reach above the obstacles' top (m); goal slab height (m); simulated joint
damping (N m s/rad, not in the energy)."""
LABELS = {"A": 0.1, "B": 0.9, "C": 2.6, "D": 3.8}
"""Frame labels (the paper's four pictures) at these times of the default script, s."""


# ----------------------------------------------------------------------------- geometry


def _quat(deg: float, hand: bool = False) -> tuple[float, float, float, float]:
    """``deg`` about y (after half a turn about z for the hand)."""
    s, c = math.sin(0.5 * math.radians(deg)), math.cos(0.5 * math.radians(deg))
    return (s, 0.0, c, 0.0) if hand else (0.0, s, 0.0, c)


def shovel_shapes(cfg: FishScenario) -> list[Shape]:
    """Blade, bevel, back lip, two side walls and the handle, in the shovel frame."""
    d, w, t = cfg.blade_depth, 0.5 * cfg.blade_width + WALL, cfg.blade_thickness
    b = math.radians(BEVEL)  # the bevel's top face runs from (0, t) down to (t / tan b, 0)
    mid = 0.5 * t * np.array([1.0 / math.tan(b) - math.sin(b), 0.0, 1.0 - math.cos(b)])
    hl, hw = cfg.lip_height + t, cfg.wall_height + t
    out: list[Shape] = [
        Box((0.5 * d, w, 0.5 * t), pose=Pose((-0.5 * d, 0.0, 0.5 * t))),
        Box((0.5 * t / math.sin(b), w, 0.5 * t), pose=Pose(tuple(mid), _quat(BEVEL))),
        Box((0.5 * WALL, w, 0.5 * hl), pose=Pose((-d - 0.5 * WALL, 0.0, 0.5 * hl)))]
    for s in (1.0, -1.0):
        out.append(Box((0.5 * (d + WALL), 0.5 * WALL, 0.5 * hw),
                       pose=Pose((-0.5 * (d + WALL), s * (w - 0.5 * WALL), 0.5 * hw))))
    a, e = handle_axis(cfg)
    return [*out, Capsule(HANDLE[0], HANDLE[1], pose=Pose(tuple(0.5 * (a + e)),
                                                          quat_from_z_to(e - a)))]


def handle_axis(cfg: FishScenario) -> tuple[np.ndarray, np.ndarray]:
    """The handle's axis end points (shovel frame), from the middle of the lip's back."""
    a = np.array([-cfg.blade_depth - WALL, 0.0, 0.5 * (cfg.lip_height + cfg.blade_thickness)])
    e = math.radians(HANDLE[2])
    return a, a + HANDLE[1] * np.array([-math.cos(e), 0.0, math.sin(e)])


def grip(cfg: FishScenario) -> Pose:
    """The hand's pose in the shovel frame while it holds the handle, 4.5 cm from its end."""
    a, e = handle_axis(cfg)
    return Pose(tuple(e - 0.045 / HANDLE[1] * (e - a)), _quat(HANDLE[2], True))


def hand_shapes() -> list[Shape]:
    """A fist in its own frame: held axis along x, palm above (+z), fingers below."""
    fingers = [Capsule(0.009, 0.05, pose=Pose(((k - 1.5) * 0.019, 0.0, -0.02),
                                              quat_from_z_to((0, 1, 0)))) for k in range(4)]
    palm = Capsule(0.022, 0.07, pose=Pose((0.0, 0.0, 0.034), quat_from_z_to((1, 0, 0))))
    return [palm, *fingers,
            Capsule(0.01, 0.04, pose=Pose((-0.05, 0.02, 0.02), quat_from_z_to((1, 1, -1))))]


def table_shapes(cfg: FishScenario) -> list[Shape]:
    sx, sy, sz = cfg.table_size
    return [Box((0.5 * sx, 0.5 * sy, 0.5 * sz), pose=Pose((0.0, 0.0, -0.5 * sz)))]


# ----------------------------------------------------------------------------- the fish


def fish_model(cfg: FishScenario) -> FishChain:
    n = len(cfg.limits) + 1
    return FishChain(lengths=(cfg.link_length,) * n, radius=cfg.link_radius,
                     masses=(cfg.link_mass,) * n, stiffness=(cfg.stiffness,) * (n - 1),
                     limits=tuple(cfg.limits), joint_axis=(0.0, 1.0, 0.0), g=G)


# ----------------------------------------------------------------------------- simulation


def _script(keys: np.ndarray, t: float) -> np.ndarray:
    """(x, z, pitch) at time t: smoothstep between keyframes."""
    i = int(np.clip(np.searchsorted(keys[:, 0], t, side="right") - 1, 0, len(keys) - 2))
    tau = float(np.clip((t - keys[i, 0]) / (keys[i + 1, 0] - keys[i, 0]), 0.0, 1.0))
    return keys[i, 1:] + tau * tau * (3 - 2 * tau) * (keys[i + 1, 1:] - keys[i, 1:])


def poses_at(cfg: FishScenario, t: float) -> dict[str, Pose]:
    """The scripted shovel and hand poses at time t."""
    keys = np.asarray(cfg.shovel_keys, float)
    x, z, p = _script(keys, t)
    shovel = Pose((x, 0.0, z), _quat(p))
    if t >= cfg.grip_time:
        return {"shovel": shovel, "hand": shovel.compose(grip(cfg))}
    x0, z0, p0 = _script(keys, cfg.grip_time)
    held = Pose((x0, 0.0, z0), _quat(p0)).compose(grip(cfg))
    hand = np.asarray([*cfg.hand_keys, [cfg.grip_time, held.pos[0], held.pos[2], p0 + HANDLE[2]]])
    x, z, p = _script(hand, t)
    return {"shovel": shovel, "hand": Pose((x, 0.0, z), _quat(p, True))}


def _body(client, shapes: list[Shape], mass: float = 0.0) -> int:
    """A simulation body of <= 16 primitives (collision margin 0.1 mm)."""
    from sfx.collision.bodies import MAX_COMPOUND, client_id, make_body

    if len(shapes) > MAX_COMPOUND:
        raise ValueError(f"{len(shapes)} shapes: at most {MAX_COMPOUND} in one simulated body")
    return make_body(client_id(client), shapes, mass=mass, margin=1e-4)


def _fish_body(client, model: FishChain, pose: np.ndarray) -> int:
    """The fish as a multibody (:func:`sfx.collision.bodies.make_chain_body`: the planning
    capsules, limits, friction 1, margin 0.1 mm), free joints, no sleeping."""
    from sfx.collision.bodies import client_id, make_chain_body, pb

    n = model.n_joints
    body = make_chain_body(client_id(client), model, pose.tolist(), margin=1e-4)
    client.changeDynamics(body, -1, activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING)
    client.setJointMotorControlArray(body, list(range(n)), pb.VELOCITY_CONTROL, forces=[0.0] * n)
    return body


def simulate(cfg: FishScenario, until: float | None = None) -> list[dict]:
    """Run the scoop: t, the fish state x and the obstacle poses per sample (to ``until`` s)."""
    from sfx.collision.bodies import BulletClient, pb, quiet_fds

    model = fish_model(cfg)
    with quiet_fds():
        client = BulletClient(connection_mode=pb.DIRECT)
    try:
        client.setGravity(0.0, 0.0, -G)
        client.setPhysicsEngineParameter(fixedTimeStep=cfg.sim_dt, numSolverIterations=50)
        table = _body(client, table_shapes(cfg))
        client.changeDynamics(table, -1, lateralFriction=1.0)
        movers = {"shovel": _body(client, shovel_shapes(cfg), 2.0),
                  "hand": _body(client, hand_shapes(), 0.5)}
        drives = {}
        for (name, body), (_, pose) in zip(movers.items(), poses_at(cfg, 0.0).items(), strict=True):
            client.changeDynamics(body, -1, lateralFriction=0.3 if name == "shovel" else 0.1)
            client.resetBasePositionAndOrientation(body, pose.pos, pose.quat)
            drives[name] = client.createConstraint(body, -1, -1, -1, pb.JOINT_FIXED, (0, 0, 0),
                                                   (0, 0, 0), pose.pos, (0, 0, 0, 1), pose.quat)
        for a, b in ((table, movers["shovel"]), (table, movers["hand"]), tuple(movers.values())):
            client.setCollisionFilterPair(a, b, -1, -1, 0)
        half = 0.5 * (0.5 * model.lengths[0] + sum(model.lengths[1:]))  # straight, along +y
        fish = _fish_body(client, model, np.r_[cfg.fish_x, 0.25 * model.lengths[0] - half,
                                               model.radius + 1e-4, 0, 0, 0.5**0.5, 0.5**0.5])
        joints, k = list(range(model.n_joints)), np.asarray(model.stiffness)
        n_steps = int(round(float(cfg.shovel_keys[-1][0]) / cfg.sim_dt))
        samples = set(np.linspace(0, n_steps, cfg.n_frames).round().astype(int).tolist())
        last = n_steps if until is None else min(n_steps, int(round(until / cfg.sim_dt)))
        out: list[dict[str, np.ndarray | float]] = []
        for step in range(last + 1):
            for name, pose in poses_at(cfg, step * cfg.sim_dt).items():
                client.changeConstraint(drives[name], pose.pos,
                                        jointChildFrameOrientation=pose.quat, maxForce=2000.0)
            st = client.getJointStates(fish, joints)
            a = np.array([s[0] for s in st])
            if step in samples:
                pose = {n: np.concatenate(client.getBasePositionAndOrientation(b))
                        for n, b in {"x": fish, **movers}.items()}
                out.append({"t": step * cfg.sim_dt, **pose, "x": np.r_[pose["x"], a]})
            tau = -k * a - DAMPING * np.array([s[1] for s in st])
            client.setJointMotorControlArray(fish, joints, pb.TORQUE_CONTROL, forces=tau.tolist())
            client.stepSimulation()
        return out
    finally:
        client.disconnect()


# ----------------------------------------------------------------------------- frames


def planning_world(cfg: FishScenario, frame: Frame) -> CollisionWorld:
    """The obstacles of one frame: table, shovel and hand at the frame's poses."""
    from sfx.collision.world import CollisionWorld

    world = CollisionWorld()
    world.add_obstacle(table_shapes(cfg), name="table", color=(0.55, 0.4, 0.3, 1.0))
    world.add_obstacle(shovel_shapes(cfg), Pose.from_array(frame.obstacles["shovel"]),
                       name="shovel", color=(0.3, 0.45, 0.7, 1.0))
    world.add_obstacle(hand_shapes(), Pose.from_array(frame.obstacles["hand"]), name="hand",
                       color=(0.9, 0.75, 0.6, 1.0))
    return world


def make_valid(x: np.ndarray, model: FishChain, world: CollisionWorld, tol: float = 1e-6,
               clearance: float = 2e-5, most: float = 2e-3) -> tuple[np.ndarray, float]:
    """Clip the joints to their limits; lift the fish by the least +z (bisection to ``tol``)
    that frees it or, pressed sideways, move it along the summed distinct contact normals,
    at most ``most``; add ``clearance``. Returns the state and the move (m)."""
    from sfx.collision.bodies import pb

    x = x.copy()
    x[3:7] /= np.linalg.norm(x[3:7])
    x[7:] = np.clip(x[7:], -np.asarray(model.limits), np.asarray(model.limits))
    checker = world.chain_checker(model.link_shapes())
    poses = np.concatenate(model.link_frames(x), axis=-1)[0]

    def free(move: np.ndarray) -> bool:
        return not checker.in_collision_one(poses + np.r_[move, 0.0, 0.0, 0.0, 0.0])

    if free(np.zeros(3)):
        return x, 0.0
    u = np.array([0.0, 0.0, 1.0])
    if not free(most * u):
        checker.set_poses(poses)
        normals = {tuple(np.round(c[7], 2)) for body in checker.bodies for ob in world.obstacles
                   for c in pb.getClosestPoints(body, ob, 0.0, physicsClientId=world.client_id)}
        u = np.sum([np.asarray(n) / np.linalg.norm(n) for n in normals], axis=0)
        u /= np.linalg.norm(u)  # contact normals on the obstacles point at the fish
        if not free(most * u):
            raise RuntimeError(f"fish state {x.tolist()} penetrates by more than {most} m")
    lo, hi = 0.0, most
    while hi - lo > tol:
        lo, hi = (lo, 0.5 * (lo + hi)) if free(0.5 * (lo + hi) * u) else (0.5 * (lo + hi), hi)
    x[:3] += (hi + clearance) * u
    return x, hi + clearance


def make_frames(cfg: FishScenario, until: float | None = None) -> FrameSet:
    """The scoop's frames (those up to ``until`` s), valid for the planning geometry."""
    check(cfg)
    model = fish_model(cfg)
    dt = float(cfg.shovel_keys[-1][0]) / (cfg.n_frames - 1)
    labels = {int(round(t / dt)): k for k, t in LABELS.items() if t <= cfg.shovel_keys[-1][0]}
    frames = []
    for i, s in enumerate(simulate(cfg, until)):
        obstacles = {"shovel": np.asarray(s["shovel"]), "hand": np.asarray(s["hand"])}
        with planning_world(cfg, Frame(i, "", s["x"], obstacles)) as world:
            x, lift = make_valid(np.asarray(s["x"]), model, world)
        frames.append(Frame(i, labels.get(i, ""), x, obstacles, {"t": float(s["t"]), "lift": lift}))
    return FrameSet("fish", frames, coords=model.coordinate_names, meta={
        "how": "pybullet simulation of the scripted scoop (sfx.scenarios.fish.simulate); joints "
               "clipped to their limits, penetrations removed by the least lift (param lift, m)"})


def _keys_ok(k: np.ndarray) -> bool:
    return bool(k.ndim == 2 and k.shape[1] == 4 and len(k) > 1 and np.all(np.diff(k[:, 0]) > 0))


def check(cfg: FishScenario) -> None:
    """Refuse impossible settings, naming the field."""
    positive = (lambda v: v.size and np.all(np.isfinite(v) & (v > 0)), "positive numbers")
    tests = dict.fromkeys(("link_length", "link_radius", "link_mass", "limits", "blade_width",
                           "blade_depth", "blade_thickness", "lip_height", "wall_height",
                           "sim_dt", "margin", "resolution_fraction"), positive) | {
        "stiffness": (lambda v: np.isfinite(v) and v >= 0, "a number >= 0 (N m/rad)"),
        "table_size": (lambda v: v.shape == (3,) and np.all(v > 0), "3 lengths > 0 (m)"),
        "n_frames": (lambda v: v >= 2, "an integer >= 2"),
        "resolution": (lambda v: v.size == 0 or v > 0, "null or a positive step (m)"),
        "shovel_keys": (_keys_ok, "rows [t, x, z, pitch] with rising t"),
        "hand_keys": (_keys_ok, "rows [t, x, z, pitch] with rising t")}
    for f, (ok, valid) in tests.items():
        v = getattr(cfg, f)
        if not ok(np.asarray([] if v is None else v, float)):
            raise InvalidConfig(f"scenario.{f}", v, valid)
    if not cfg.hand_keys[-1][0] < cfg.grip_time <= cfg.shovel_keys[-1][0]:
        raise InvalidConfig("scenario.grip_time", cfg.grip_time,
                            "after the last hand key and within the shovel's script (s)")

# ----------------------------------------------------------------------------- scenes


def _build(cfg: FishScenario, frame: Frame) -> Scene:
    check(cfg)
    model = fish_model(cfg)
    world = planning_world(cfg, frame)
    # exact compiled kernels (backend primitives): 2-3 us a state against ~20 us for
    # pybullet queries behind a broad phase, with identical answers (tests/collision/)
    collision = collision_of(cfg, model, world, "primitives")
    bottom, top = (float(b[2]) for b in world.obstacle_aabb())
    xy = 0.5 * np.asarray(cfg.table_size[:2]) + cfg.margin
    z_goal, lim = bottom - model.reach - 0.01, np.asarray(model.limits)
    low = np.r_[-xy, z_goal - GOAL_DEPTH, -lim]
    high = np.r_[xy, top + HEADROOM, lim]
    problem = EscapeProblem(
        model=model, collision=collision, low=low, high=high, start=frame.object,
        goal=GoalRegion(low=tuple(low[:3]), high=(high[0], high[1], z_goal)),
        resolution=cfg.resolution or default_resolution(collision.min_feature,
                                                        cfg.resolution_fraction),
        name=f"fish[{frame.index}]", require_goal_below=bottom,
        seed_motions=(slide_escapes, frozen_escapes))
    return Scene(problem, world, frame, reference=None, reference_note=(
        "none in closed form (tests/scenarios/test_fish.py certifies a lower bound while the "
        "fish lies in the shovel)"), camera=Camera((-0.12, 0.0, 0.08), 0.8, 60.0, -35.0))


SPEC = ScenarioSpec(
    name="fish", schema=FishScenario, make_frames=make_frames, build=_build,
    description="fig-qual bottom: a 10-link fish swept into a shovel and scooped (15 DoF)",
    collision="primitives")
