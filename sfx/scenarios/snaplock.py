"""A 2D snap lock: a key with an elastic snap arm entering, latching in and leaving a lock
(the paper's first figure, scenario 8, and ``tab-scenarios``: workspace dimension 2, 4 DoF,
elastic energy only).

Model (:class:`~sfx.objects.planar.PlanarBody`, ``x = [px, py, theta, a]``): a rigid key
in the plane and one cantilever snap arm hinged at its root; E = 1/2 k a^2 (Eq. 1, no
gravity). Sizes are those of a plastic snap-fit clip (POM/ABS, lengths in m):

* key (body frame: origin on the tongue's mid-line at the handle face, +x the insertion
  direction): a tongue ``tongue_length`` 0.030 x ``tongue_height`` 0.004 ahead of the
  origin, a handle ``handle_length`` 0.010 x ``handle_height`` 0.016 behind it (taller
  than the lock's opening: the end stop);
* snap arm: a beam ``arm_length`` 0.020 x ``arm_thickness`` 0.0012 above the tongue, a
  slot ``arm_gap`` 0.0025 between them, hinged at its root on the handle face; at its tip
  a barb ``barb_height`` 0.0015 high and ``barb_length`` 0.004 long with a
  ``ramp_angle_deg`` = 30 degree insertion ramp in front and a ``retention_angle_deg`` =
  90 degree (square) retention face behind;
* joint: a torsion spring of ``stiffness`` k = 0.32 N m/rad, the equivalent of a
  cantilever's tip stiffness 3 E I / L^3 with E = 2.5 GPa, a 6 mm wide (``depth``),
  1.2 mm thick, 20 mm long beam (k = 3 E I / L); limits: from the deflection at which the
  arm's tip touches the tongue (computed, about -0.126 rad) to ``arm_upper_limit`` 0.2 rad;
* lock (obstacles ``floor``, ``end_wall``, ``lip`` and ``ceiling``, walls
  ``wall_thickness`` 0.003 thick): a channel ``tongue_length + channel_extra`` long whose
  floor and ceiling leave ``clearance`` 0.0002 to the tongue and to the relaxed arm; in
  its ceiling a window (``barb_length + 2 play`` long) that the barb snaps into, so the
  lip before it (``chamfer`` 0.001 at its entrance) holds the barb's retention face; a
  latched key can back off by ``play`` 0.0005 before the barb meets the lip, and stops
  ``stop_gap`` 0.0003 short of the handle touching the housing;
* release pin (obstacle ``pin``): a 2 mm wide pin with a chamfered tip above the window.

Frames (a scripted quasi-static motion, labels A-D): ``n_insert`` = 14 positions of the
key from the barb ``approach`` = 2 mm before the entrance to full insertion (``B``, the
last: latched), then ``n_press`` = 6 positions of the pin, from ``press_margin`` 0.1 mm
above the relaxed barb down through the window until the barb's top lies
``press_margin`` below the lip (``C`` the middle one, ``D`` the last), then
``n_withdraw`` = 8 positions of the key pulled out with the pin held. In every frame the
arm takes the least deflection that clears the lock and the pin (bisection on the exact
test), ``1e-7`` rad more (``A``: the middle insertion frame, the arm bent under the lip).
The escape energy is 0 while the key goes in (pulling it out relaxes the arm), jumps to
the full deflection energy when the barb latches, and falls back to 0 as the pin presses
the barb below the lip.

Reference (``Scene.reference``, an upper bound; the grid estimator does not apply, it
needs a point mass): the withdrawal sweep. Along the insertion axis, with the key level
and against the channel floor (and, for comparison, centred), the least deflection that
clears the lock at every position is found by bisection on a grid of positions
``resolution / 2`` apart; holding at each grid point the largest deflection of it and its
neighbours plus ``sweep_margin`` rad, then relaxing outside the lock and moving into the
goal, is a path that is certified densely like any estimator's path: its C(sigma) is an
upper bound of the escape energy. ``info["lower_bound"]`` (latched and pressed frames): to
get out the barb's rear top corner must pass beneath the lip's underside while the tongue
stays on or above the channel floor (checked at its front corner and at a point that is
inside the channel then); minimising the deflection this allows over tilts of -0.2..0.2
rad (a 1e-5 rad grid, minus its Lipschitz slack) bounds the escape energy from below.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.objects.planar import PlanarArm, PlanarBody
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
HOUSING = ("floor", "end_wall", "lip", "ceiling")
"""The lock's obstacles (one prism each), in :func:`housing_polygons` order."""
FRAME_DEFLECTION_MARGIN = 1e-7
"""rad beyond the least clearing deflection in the stored frames."""
LB_TILT = 0.2
"""rad: the lower bound minimises over tilts in [-LB_TILT, LB_TILT]."""
LB_STEP = 1e-5
"""rad: its grid step."""


@dataclass
class SnaplockScenario(ScenarioConfig):
    """A key with a snap arm in a lock (see the module docstring; lengths m, angles as
    named, stiffness N m/rad).

    Attributes
    ----------
    tongue_length, tongue_height, handle_length, handle_height : the key, m.
    arm_length, arm_thickness, arm_gap : the snap arm and the slot under it, m.
    barb_height, barb_length : m; ramp_angle_deg, retention_angle_deg : the barb's front
        and rear faces against the arm, degrees (90: square).
    stiffness : N m/rad of the arm's torsion spring; arm_upper_limit : rad.
    depth : out-of-plane width of key and lock, m (pictures, 3D backends).
    clearance, wall_thickness, channel_extra, chamfer, play, stop_gap : the lock, m.
    pin_width, pin_length, pin_park : the release pin and its rest height above the
        housing, m; press_margin : how far below the lip the pin pushes the barb, m.
    approach : m before the entrance of the barb's front in the first frame.
    n_insert, n_press, n_withdraw : frames of each phase.
    resolution : motion-checking step, m (null: a quarter of the thinnest feature).
    bounds_margin : m of C-space around lock and key; goal_width : m (goal box side).
    sweep_margin : rad of extra deflection of the reference sweep's path.
    collision : backend (null: ``planar``, the exact 2D test).
    """

    name: str = "snaplock"
    tongue_length: float = 0.030
    tongue_height: float = 0.004
    handle_length: float = 0.010
    handle_height: float = 0.016
    arm_length: float = 0.020
    arm_thickness: float = 0.0012
    arm_gap: float = 0.0025
    barb_height: float = 0.0015
    barb_length: float = 0.004
    ramp_angle_deg: float = 30.0
    retention_angle_deg: float = 90.0
    stiffness: float = 0.32
    arm_upper_limit: float = 0.2
    depth: float = 0.006
    clearance: float = 0.0002
    wall_thickness: float = 0.003
    channel_extra: float = 0.002
    chamfer: float = 0.001
    play: float = 0.0005
    stop_gap: float = 0.0003
    pin_width: float = 0.002
    pin_length: float = 0.012
    pin_park: float = 0.004
    press_margin: float = 0.0001
    approach: float = 0.002
    n_insert: int = 14
    n_press: int = 6
    n_withdraw: int = 8
    resolution: float | None = problem_field(None)
    bounds_margin: float = problem_field(0.01)
    goal_width: float = problem_field(0.02)
    sweep_margin: float = problem_field(2e-4)


# ----------------------------------------------------------------------------- checks


def check(cfg: SnaplockScenario) -> None:
    """Refuse sizes that do not make a working snap lock (InvalidConfig naming the field)."""
    for f in ("tongue_length", "tongue_height", "handle_length", "handle_height", "arm_length",
              "arm_thickness", "arm_gap", "barb_height", "barb_length", "stiffness",
              "arm_upper_limit", "depth", "clearance", "wall_thickness", "channel_extra",
              "chamfer", "play", "stop_gap", "pin_width", "pin_length", "pin_park",
              "press_margin", "approach", "bounds_margin", "goal_width", "sweep_margin"):
        v = getattr(cfg, f)
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise InvalidConfig(f"scenario.{f}", v, "a positive number")
    for f, lo in (("n_insert", 2), ("n_press", 1), ("n_withdraw", 1)):
        v = getattr(cfg, f)
        if not (isinstance(v, int) and v >= lo):
            raise InvalidConfig(f"scenario.{f}", v, f"an integer >= {lo}")
    if cfg.resolution is not None and not (isinstance(cfg.resolution, int | float)
                                           and math.isfinite(cfg.resolution)
                                           and cfg.resolution > 0):
        raise InvalidConfig("scenario.resolution", cfg.resolution,
                            "null or a positive motion-checking step in m")
    for f in ("ramp_angle_deg", "retention_angle_deg"):
        v = getattr(cfg, f)
        if not (isinstance(v, int | float) and 10.0 <= v <= 90.0):
            raise InvalidConfig(f"scenario.{f}", v, "an angle in [10, 90] degrees")
    run = barb_runs(cfg)
    if not run[0] + run[1] < cfg.barb_length:
        raise InvalidConfig("scenario.barb_length", cfg.barb_length,
                            f"> {run[0] + run[1]:.4g} m (the ramp and retention faces' runs)")
    if not cfg.barb_length < cfg.arm_length:
        raise InvalidConfig("scenario.barb_length", cfg.barb_length,
                            f"< arm_length = {cfg.arm_length} m")
    if not cfg.arm_length < cfg.tongue_length:
        raise InvalidConfig("scenario.arm_length", cfg.arm_length,
                            f"< tongue_length = {cfg.tongue_length} m (the tongue leads)")
    handle = key_polygons(cfg)[1]
    floor, ceil, _ = channel(cfg)
    if not (handle[:, 1].min() < floor and handle[:, 1].max() > ceil):
        raise InvalidConfig("scenario.handle_height", cfg.handle_height,
                            f"a handle reaching below the channel floor ({floor:.4g} m) and "
                            f"above its ceiling ({ceil:.4g} m): the end stop")
    if not cfg.chamfer < cfg.wall_thickness:
        raise InvalidConfig("scenario.chamfer", cfg.chamfer,
                            f"< wall_thickness = {cfg.wall_thickness} m")
    if not cfg.pin_width < window(cfg)[1] - window(cfg)[0]:
        raise InvalidConfig("scenario.pin_width", cfg.pin_width,
                            f"narrower than the window ({window(cfg)[1] - window(cfg)[0]:.4g} m)")
    if not cfg.play + cfg.stop_gap < cfg.arm_length - cfg.barb_length:
        raise InvalidConfig("scenario.play", cfg.play, "a lip of positive length")
    lo = arm_lower_limit(cfg)
    need = -math.asin(min(1.0, (cfg.barb_height - cfg.clearance) / barb_corner(cfg)[0]))
    if not lo < need:
        raise InvalidConfig("scenario.arm_gap", cfg.arm_gap,
                            f"a slot deep enough for the arm to clear the lip (the arm would "
                            f"need {need:.4g} rad, it touches the tongue at {lo:.4g} rad)")


# ----------------------------------------------------------------------------- geometry


def barb_runs(cfg: SnaplockScenario) -> tuple[float, float]:
    """Horizontal runs (m) of the barb's ramp (front) and retention (rear) faces."""
    h = cfg.barb_height
    return (h / math.tan(math.radians(cfg.ramp_angle_deg)),
            h / math.tan(math.radians(cfg.retention_angle_deg)))


def arm_pivot_y(cfg: SnaplockScenario) -> float:
    """Height (m, key frame) of the arm's hinge: the arm's mid-line at rest."""
    return 0.5 * cfg.tongue_height + cfg.arm_gap + 0.5 * cfg.arm_thickness


def barb_polygon(cfg: SnaplockScenario) -> np.ndarray:
    """The barb (arm frame, m), counter-clockwise: rear foot, front foot, ramp top,
    retention top."""
    la, lb, t = cfg.arm_length, cfg.barb_length, 0.5 * cfg.arm_thickness
    ramp, ret = barb_runs(cfg)
    h = cfg.barb_height
    return np.array([[la - lb, t], [la, t], [la - ramp, t + h], [la - lb + ret, t + h]])


def barb_corner(cfg: SnaplockScenario) -> np.ndarray:
    """The barb's rear top corner B (arm frame, m): the highest point of a bent arm."""
    return barb_polygon(cfg)[3]


def arm_polygons(cfg: SnaplockScenario) -> list[np.ndarray]:
    la, t = cfg.arm_length, 0.5 * cfg.arm_thickness
    beam = np.array([[0.0, -t], [la, -t], [la, t], [0.0, t]])
    return [beam, barb_polygon(cfg)]


def key_polygons(cfg: SnaplockScenario) -> list[np.ndarray]:
    """Tongue and handle (key frame, m)."""
    lt, ht = cfg.tongue_length, 0.5 * cfg.tongue_height
    hl = cfg.handle_length
    mid = 0.5 * (arm_pivot_y(cfg) + 0.5 * cfg.arm_thickness + cfg.barb_height - ht)
    hh = 0.5 * cfg.handle_height
    tongue = np.array([[0.0, -ht], [lt, -ht], [lt, ht], [0.0, ht]])
    handle = np.array([[-hl, mid - hh], [0.0, mid - hh], [0.0, mid + hh], [-hl, mid + hh]])
    return [tongue, handle]


def arm_lower_limit(cfg: SnaplockScenario) -> float:
    """The deflection (rad, < 0) at which the arm's lower tip corner touches the tongue:
    L sin a - (t/2) cos a = -(gap + t/2)."""
    la, t = cfg.arm_length, 0.5 * cfg.arm_thickness
    drop = cfg.arm_gap + t  # pivot height above the tongue's top face
    r = math.hypot(la, t)
    # la sin a - t cos a = r sin(a - atan2(t, la)) = -drop
    return math.asin(-drop / r) + math.atan2(t, la)


def model(cfg: SnaplockScenario) -> PlanarBody:
    arm = PlanarArm(tuple(arm_polygons(cfg)), (0.0, arm_pivot_y(cfg)), cfg.stiffness,
                    (arm_lower_limit(cfg), cfg.arm_upper_limit))
    return PlanarBody(tuple(key_polygons(cfg)), (arm,), mass=0.0, g=0.0, depth=cfg.depth)


def channel(cfg: SnaplockScenario) -> tuple[float, float, float]:
    """Floor and ceiling heights and length of the lock's channel (world, m; the key's
    tongue centred on y = 0)."""
    floor = -0.5 * cfg.tongue_height - cfg.clearance
    ceiling = arm_pivot_y(cfg) + 0.5 * cfg.arm_thickness + cfg.clearance
    return floor, ceiling, cfg.tongue_length + cfg.channel_extra


def window(cfg: SnaplockScenario) -> tuple[float, float]:
    """x range (m) of the window in the ceiling: the barb of a fully inserted key, ``play``
    to either side."""
    rear = cfg.arm_length - cfg.barb_length - cfg.stop_gap
    return rear - cfg.play, rear + cfg.barb_length + cfg.play


def housing_polygons(cfg: SnaplockScenario) -> list[np.ndarray]:
    """The lock (world, m): floor, end wall, lip (chamfered), ceiling behind the window."""
    floor, ceil, length = channel(cfg)
    w = cfg.wall_thickness
    x0, x1 = window(cfg)
    c = cfg.chamfer
    end = length + w
    return [
        np.array([[0.0, floor - w], [end, floor - w], [end, floor], [0.0, floor]]),
        np.array([[length, floor], [end, floor], [end, ceil], [length, ceil]]),
        np.array([[0.0, ceil + c], [c, ceil], [x0, ceil], [x0, ceil + w], [0.0, ceil + w]]),
        np.array([[x1, ceil], [end, ceil], [end, ceil + w], [x1, ceil + w]]),
    ]


def pin_polygon(cfg: SnaplockScenario) -> np.ndarray:
    """The release pin (its frame: origin at its tip's centre, m)."""
    h, c = 0.5 * cfg.pin_width, 0.1 * cfg.pin_width
    return np.array([[-h + c, 0.0], [h - c, 0.0], [h, c], [h, cfg.pin_length],
                     [-h, cfg.pin_length], [-h, c]])


def pin_x(cfg: SnaplockScenario) -> float:
    """x (m) of the pin: over the middle of the latched barb's top."""
    b = barb_polygon(cfg)
    return float(0.5 * (b[2, 0] + b[3, 0]) - cfg.stop_gap)


def pin_park_y(cfg: SnaplockScenario) -> float:
    return channel(cfg)[1] + cfg.wall_thickness + cfg.pin_park


def _pose(x: float, y: float) -> np.ndarray:
    return np.array([x, y, 0.0, 0.0, 0.0, 0.0, 1.0])


def make_world(cfg: SnaplockScenario, pin_pose: np.ndarray):
    """The lock and the pin as prisms 1.2 x ``depth`` deep (they span the key's depth)."""
    from sfx.collision.world import CollisionWorld
    from sfx.geometry import Pose
    from sfx.objects.planar import prism

    world = CollisionWorld()
    d = 1.2 * cfg.depth
    for name, poly in zip(HOUSING, housing_polygons(cfg), strict=True):
        # one prism per obstacle: pybullet keeps a mesh's margin on a body's base only
        world.add_obstacle([prism(poly, d)], name=name, color=(0.55, 0.6, 0.7, 1.0))
    world.add_obstacle([prism(pin_polygon(cfg), d)], Pose.from_array(pin_pose), name="pin",
                       color=(0.8, 0.55, 0.3, 1.0))
    return world


# ----------------------------------------------------------------------------- deflections


def least_deflection(col, base: np.ndarray, lo: float, n_scan: int = 64,
                     tol: float = 1e-10) -> np.ndarray:
    """For base poses ``base`` (N, 3) = (x, y, theta): the largest a <= 0 (the least
    downward deflection, rad) at which the key is collision-free, to ``tol``; NaN where
    no a in [lo, 0] is free. Scans 0 -> lo in ``n_scan`` steps, then bisects."""
    base = np.atleast_2d(np.asarray(base, float))
    n = len(base)
    grid = np.linspace(0.0, lo, n_scan + 1)
    first = np.full(n, -1)
    for k, a in enumerate(grid):
        todo = np.flatnonzero(first < 0)
        if len(todo) == 0:
            break
        x = np.c_[base[todo], np.full(len(todo), a)]
        free = ~col.in_collision(x)
        first[todo[free]] = k
    out = np.full(n, np.nan)
    ok = first >= 0
    out[ok & (first == 0)] = 0.0
    idx = np.flatnonzero(ok & (first > 0))
    if len(idx):
        hi = grid[first[idx] - 1]  # colliding
        low = grid[first[idx]]  # free
        while np.max(hi - low) > tol:
            mid = 0.5 * (hi + low)
            free = ~col.in_collision(np.c_[base[idx], mid])
            low = np.where(free, mid, low)
            hi = np.where(free, hi, mid)
        out[idx] = low
    return out


# ----------------------------------------------------------------------------- frames


def _frame_specs(cfg: SnaplockScenario) -> list[tuple[float, float, int]]:
    """(key x, pin tip y, phase) per frame: 0 insert, 1 press, 2 withdraw."""
    x_full = -cfg.stop_gap
    x_start = -(cfg.arm_length + cfg.approach)
    park = pin_park_y(cfg)
    press = channel(cfg)[1] - cfg.press_margin
    out = [(float(x), park, 0) for x in np.linspace(x_start, x_full, cfg.n_insert)]
    touch = arm_pivot_y(cfg) + 0.5 * cfg.arm_thickness + cfg.barb_height  # relaxed barb top
    out += [(x_full, float(y), 1) for y in np.linspace(touch + cfg.press_margin, press,
                                                        cfg.n_press)]
    out += [(float(x), press, 2) for x in np.linspace(x_full, x_start, cfg.n_withdraw + 1)[1:]]
    return out


def make_frames(cfg: SnaplockScenario) -> FrameSet:
    """Insert, press, withdraw (see the module docstring): the scripted frames."""
    check(cfg)
    m = model(cfg)
    frames = []
    specs = _frame_specs(cfg)
    n_ins = cfg.n_insert
    for i, (xk, ypin, phase) in enumerate(specs):
        pin = _pose(pin_x(cfg), ypin)
        world = make_world(cfg, pin)
        try:
            from sfx.collision.planar import planar_collision

            col = planar_collision(m, world)
            a = least_deflection(col, np.array([[xk, 0.0, 0.0]]), m.joint_limits[0][0])[0]
        finally:
            world.close()
        if not np.isfinite(a):
            raise InvalidConfig("scenario", cfg.name, f"a lock the key fits: frame {i} (key x "
                                f"{xk:.4g} m) has no free deflection")
        a = a - FRAME_DEFLECTION_MARGIN if a < 0 else 0.0
        label = ""
        if i == n_ins // 2:
            label = "A"
        elif i == n_ins - 1:
            label = "B"
        elif i == n_ins - 1 + (cfg.n_press + 1) // 2:
            label = "C"
        elif i == n_ins - 1 + cfg.n_press:
            label = "D"
        params = {"phase": float(phase), "key_x": xk, "pin_y": ypin, "deflection": float(a),
                  "e_start": float(m.energy(np.array([xk, 0.0, 0.0, a])))}
        frames.append(Frame(i, label, np.array([xk, 0.0, 0.0, a]),
                            {**{n: IDENTITY7.copy() for n in HOUSING}, "pin": pin}, params))
    meta = {"how": "scripted quasi-static motion: key inserted along +x, the release pin "
                   "pressed down through the window, the key withdrawn; the arm at the least "
                   "deflection that clears the lock (bisection on the exact 2D test)",
            "generator": "sfx.scenarios.snaplock.make_frames"}
    return FrameSet("snaplock", frames, meta, coords=list(m.coordinate_names))


frame_params = frame_fields


# ----------------------------------------------------------------------------- references


def withdrawal_sweep(cfg: SnaplockScenario, problem: EscapeProblem, goal: np.ndarray,
                     spacing: float, heights: tuple[float, ...]) -> tuple[np.ndarray, float]:
    """The reference path (module docstring): the certified withdrawal with the least
    cost over the key heights ``heights`` (m), and its C(sigma) (J; inf if none certifies).
    """
    col, m = problem.collision, problem.model
    lo = m.joint_limits[0][0]
    x0 = problem.start
    x_exit = -(cfg.tongue_length + cfg.clearance + 0.002)
    xs = np.arange(x0[0], x_exit, -spacing)
    xs = np.r_[xs, x_exit]
    best_path, best = None, math.inf
    for y in heights:
        a = least_deflection(col, np.c_[xs, np.full(len(xs), y), np.zeros(len(xs))], lo)
        if not np.all(np.isfinite(a)):
            continue
        hold = np.minimum(np.minimum(a, np.r_[a[1:], a[-1]]), np.r_[a[0], a[:-1]])
        hold = np.where(hold < 0, np.maximum(hold - cfg.sweep_margin, lo), 0.0)
        pts = [x0, np.r_[x0[0], y, 0.0, x0[3]]]
        pts += [np.r_[x, y, 0.0, h] for x, h in zip(xs, hold, strict=True)]
        pts += [np.r_[x_exit, y, 0.0, 0.0], goal]
        path = np.asarray(pts)
        cert = problem.certify(path)
        if cert.valid and cert.cost < best:
            best_path, best = path, cert.cost
    return (best_path if best_path is not None else np.zeros((0, 4))), best


def lower_bound(cfg: SnaplockScenario, e_start: float) -> float:
    """Lower bound (J) of the escape energy of a latched key (module docstring), or 0.

    At the moment the barb's rear top corner B passes under the lip's end, B lies below
    the ceiling and the tongue's bottom is above the floor at its front corner and at
    ``s1`` (a point still in the channel then). For a tilt t the base can sink no lower
    than the floor allows, the arm's angle p = t + a must satisfy
    y_pivot + b_x sin p + b_y cos p <= ceiling, and a = p - t; the bound is the least
    |a| over the tilts, minus the grid's Lipschitz slack.
    """
    floor, ceil, _ = channel(cfg)
    bx, by = barb_corner(cfg)
    ht, yp, lt = 0.5 * cfg.tongue_height, arm_pivot_y(cfg), cfg.tongue_length
    x0, _ = window(cfg)
    # s1: the key-frame abscissa of the tongue point at the entrance when B is at x0,
    # enlarged by what tilts of up to 2 LB_TILT can shift it (it then lies in the channel)
    r = math.hypot(bx, by) + yp
    s1 = max(0.0, bx - x0) + r * (1 - math.cos(2 * LB_TILT)) + r * math.sin(2 * LB_TILT)
    t = np.arange(-LB_TILT, LB_TILT + LB_STEP, LB_STEP)
    sb = np.where(t >= 0, s1, lt)
    y_base = floor + ht * np.cos(t) - sb * np.sin(t)
    room = ceil - (y_base + yp * np.cos(t))
    rho, beta = math.hypot(bx, by), math.atan2(by, bx)
    # bx sin p + by cos p = rho sin(p + beta) <= room: p <= asin(room / rho) - beta
    p = np.arcsin(np.clip(room / rho, -1.0, 1.0)) - beta
    a = p - t
    slack = LB_STEP * (1.0 + lt / rho + 1.0)  # |d a / d t| <= 1 + (s + yp) / rho
    a_lb = float(np.max(a)) + slack
    if a_lb >= 0:
        return 0.0
    return max(0.0, 0.5 * cfg.stiffness * a_lb * a_lb - e_start)


def barb_in_window(cfg: SnaplockScenario, x: np.ndarray) -> bool:
    """Whether the barb's rear top corner of key configuration ``x`` lies beyond the lip's
    end (in the window): the lower bound's argument starts there."""
    th, a = float(x[2]), float(x[3])
    bx, by = barb_corner(cfg)
    piv_x = x[0] - arm_pivot_y(cfg) * math.sin(th)
    corner_x = piv_x + bx * math.cos(th + a) - by * math.sin(th + a)
    return bool(corner_x > window(cfg)[0])


# ----------------------------------------------------------------------------- problem


def build(cfg: SnaplockScenario, frame: Frame) -> Scene:
    """The escape problem of one frame, its world and the sweep reference."""
    check(cfg)
    m = model(cfg)
    world = make_world(cfg, np.asarray(frame.obstacles.get("pin", _pose(pin_x(cfg),
                                                                      pin_park_y(cfg)))))
    floor, ceil, length = channel(cfg)
    reach = m.reach + cfg.bounds_margin
    low = np.array([-(cfg.tongue_length + cfg.handle_length + reach + cfg.goal_width),
                    floor - cfg.wall_thickness - reach, -math.pi, m.joint_limits[0][0]])
    high = np.array([length + cfg.wall_thickness + reach,
                     pin_park_y(cfg) + cfg.pin_length + reach, math.pi, m.joint_limits[1][0]])
    goal_hi_x = low[0] + cfg.goal_width
    goal = GoalRegion(low=(low[0], -0.5 * cfg.goal_width), high=(goal_hi_x, 0.5 * cfg.goal_width))
    from sfx.collision.planar import planar_collision

    feature = planar_collision(m, world).min_feature
    resolution = cfg.resolution or default_resolution(feature)
    problem = EscapeProblem(
        model=m, collision=collision_of(cfg, m, world, default="planar"), low=low, high=high,
        start=np.asarray(frame.object, float), goal=goal, resolution=resolution,
        name=f"snaplock/{frame.index}")
    goal_state = np.array([0.5 * (low[0] + goal_hi_x), 0.0, 0.0, 0.0])
    y_low = floor + 0.5 * cfg.tongue_height + 1e-6
    path, ref = withdrawal_sweep(cfg, problem, goal_state, 0.5 * resolution, (y_low, 0.0))
    lb = lower_bound(cfg, problem.e_start) if barb_in_window(cfg, problem.start) else 0.0
    note = ("upper bound: the certified withdrawal sweep (key level and on the channel floor "
            "or centred, the arm at the least clearing deflection plus "
            f"{cfg.sweep_margin:g} rad at every position); the grid estimator needs a point "
            "mass and does not apply to this 4-DoF key")
    if not math.isfinite(ref):
        note = "none: the withdrawal sweep's path did not certify"
    return Scene(
        problem=problem, world=world, frame=frame,
        reference=ref if math.isfinite(ref) else None, reference_note=note,
        energy_scale=1e-3, unit="mJ",
        camera=Camera(target=(0.008, 0.004, 0.0), distance=0.058, yaw=0.0, pitch=-89.9),
        info={"reference_path": path, "lower_bound": lb, "arm_lower_limit": m.joint_limits[0][0],
              "deflection": float(problem.start[3])},
    )


SPEC = ScenarioSpec(
    name="snaplock",
    schema=SnaplockScenario,
    make_frames=make_frames,
    build=build,
    description="2D snap lock: a key with an elastic snap arm (4 DoF, elastic energy) "
                "inserted, latched, released by a pin and withdrawn (28 frames)",
    collision="planar",
)
