"""Elastic band around a conical frustum: a hair tie on a wrist (figure ``fig-quan`` iv).

Geometry (sizes of the published model): a solid frustum about the z axis standing on the
floor ``z = 0``, radius ``r_b = 0.199`` m at its base, ``r_t = 0.2717`` m at its top,
height ``h = 0.406`` m. The floor is the lower bound ``z >= 0`` of every band point, so a
band cannot pass under the frustum: it escapes over the wide top end only.

Object: a closed band of ``n_b`` points (``3 n_b`` DoF), stiffness ``k = n_b`` per spring,
rest length ``L = 2 r_1 tan(pi / n_b)`` with ``r_1 = 0.21`` m: relaxed, the band is the
regular ``n_b``-gon circumscribing a circle of radius ``r_1``.

Frames: one per ``n_b`` (3..9 by default, labels ``n3`` ... ``n9``): the relaxed polygon
around the frustum at ``start_height`` (where the frustum is narrower than ``r_1``, so the
start is free and ``E(x_init) = 0``). No simulation is needed: the relaxed polygon is the
resting state.

Reference (the paper's): the band stretched to the regular ``n_b``-gon around the top
rim, sides ``s_2 = 2 r_t tan(pi / n_b)``: ``e_ref = 1/2 k n_b (s_2 - s_1)^2`` with
``s_1 = L``. A certified path achieves it (slide the band up, tight against the frustum,
and off the top), so it is an *upper bound* on the escape energy, not its exact value: a
*tilted* band passes the rim with one side over the top while the opposite side is still
lower, where the frustum is narrower, and needs less stretch. sfx found certified paths
below it (n_b = 3: 0.163 J against 0.206 J, -20 %; the gap shrinks as n_b grows: -0.1 %
at n_b = 7). Relative errors against it can therefore be negative.

Collision tests are exact and analytic (backend ``frustum``,
:mod:`sfx.collision.frustum`: the gap between a segment and the frustum's surface is
convex along the segment). The Scene's world holds the frustum as a
:class:`sfx.geometry.Frustum` obstacle, which pybullet (``scenario.collision=pybullet``,
pictures, cross-checks) sees as a 64-sided convex hull that circumscribes it; the floor is
drawn only (the bounds are the floor).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

import numpy as np

from sfx.collision.base import CollisionBase
from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.geometry import Box, Frustum, Mesh, Pose
from sfx.objects import Band
from sfx.problem import EscapeProblem, GoalRegion
from sfx.scenarios.base import (
    Camera,
    ScenarioConfig,
    ScenarioSpec,
    Scene,
    collision_of,
    problem_field,
)
from sfx.validate import ranged

if TYPE_CHECKING:
    from sfx.collision.world import CollisionWorld

log = logging.getLogger(__name__)

PAPER_RELATIVE_ERROR = {3: 0.15, 4: 0.48, 5: 0.94, 6: 1.58, 7: 2.70, 8: 3.39, 9: 5.80}
"""The paper's relative error of BIT* against the reference at 300 s, per n_b."""


@dataclass
class BandScenario(ScenarioConfig):
    """Closed elastic band around a frustum (hair tie on a wrist).

    Attributes
    ----------
    n_points : the band sizes n_b, one frame each (>= 3).
    base_radius, top_radius, height : the frustum (m); the top is the wide end.
    rest_radius : r_1 (m): the relaxed band circumscribes a circle of this radius.
    stiffness : spring constant per spring (N/m); null: k = n_b as in the paper.
    start_height : height of the start polygon above the floor (m).
    goal_gap, goal_depth : the goal box starts ``goal_gap`` above the top and is
        ``goal_depth`` deep (m); goal bands are relaxed (E = 0).
    margin : room around the band's start polygon in the bounds (m).
    resolution : largest move of any band point between checked states of an edge (m).
    collision : backend (null: ``frustum``, the exact test; ``pybullet``: the hull).
    """

    name: str = "band"
    n_points: list[int] = ranged(default_factory=lambda: [3, 4, 5, 6, 7, 8, 9], low=3,
                                 high=1000)
    """Band sizes n_b (3..1000 points: 3 n_b DoF; pairwise arrays of n_b^2 grow past memory)."""
    base_radius: float = problem_field(0.199)
    top_radius: float = problem_field(0.2717)
    height: float = problem_field(0.406)
    rest_radius: float = 0.21
    stiffness: float | None = problem_field(None)
    start_height: float = 0.02
    goal_gap: float = problem_field(0.05)
    goal_depth: float = problem_field(0.2)
    margin: float = problem_field(0.12)
    resolution: float = problem_field(0.005)


def _check(cfg: BandScenario) -> None:
    for f in ("base_radius", "top_radius", "height", "rest_radius", "start_height",
              "goal_gap", "goal_depth", "margin", "resolution"):
        v = getattr(cfg, f)
        if not (isinstance(v, int | float) and v > 0 and math.isfinite(v)):
            raise InvalidConfig(f"scenario.{f}", v, "a positive number of metres")
    if cfg.stiffness is not None and not cfg.stiffness > 0:
        raise InvalidConfig("scenario.stiffness", cfg.stiffness, "a positive number or null")
    if not cfg.n_points or any(int(n) != n or n < 3 for n in cfg.n_points):
        raise InvalidConfig("scenario.n_points", cfg.n_points, "a non-empty list of integers >= 3")
    if cfg.start_height >= cfg.height:
        raise InvalidConfig("scenario.start_height", cfg.start_height,
                            f"below the frustum's top (height = {cfg.height})")
    if radius_at(cfg, cfg.start_height) >= cfg.rest_radius:
        raise InvalidConfig(
            "scenario.start_height", cfg.start_height,
            f"a height where the frustum is narrower than rest_radius = {cfg.rest_radius} "
            f"(there it is {radius_at(cfg, cfg.start_height):.4g} m)",
        )


def radius_at(cfg: BandScenario, z: float) -> float:
    return cfg.base_radius + (cfg.top_radius - cfg.base_radius) * z / cfg.height


def rest_length(cfg: BandScenario, n: int) -> float:
    return 2.0 * cfg.rest_radius * math.tan(math.pi / n)


def stiffness(cfg: BandScenario, n: int) -> float:
    return float(n) if cfg.stiffness is None else float(cfg.stiffness)


def reference_energy(cfg: BandScenario, n: int) -> float:
    """E = 1/2 k n_b (s_2 - s_1)^2, s = 2 r tan(pi / n_b)."""
    s1 = rest_length(cfg, n)
    s2 = 2.0 * cfg.top_radius * math.tan(math.pi / n)
    return 0.5 * stiffness(cfg, n) * n * (s2 - s1) ** 2


def polygon(n: int, inradius: float, z: float, phase: float = 0.0) -> np.ndarray:
    """The regular n-gon circumscribing the circle of ``inradius`` at height z, (n, 3)."""
    rho = inradius / math.cos(math.pi / n)
    phi = phase + 2.0 * math.pi * np.arange(n) / n
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), np.full(n, z)], axis=1)


def frustum(cfg: BandScenario) -> Frustum:
    """The wrist: a solid frustum standing on the floor z = 0 (m)."""
    return Frustum(cfg.base_radius, cfg.top_radius, cfg.height)


def frustum_mesh(cfg: BandScenario, sides: int = 64) -> Mesh:
    """A convex hull with ``sides`` facets circumscribing the frustum (what pybullet gets)."""
    return Frustum(cfg.base_radius, cfg.top_radius, cfg.height, sides=sides).hull()


def _frames(cfg: BandScenario) -> FrameSet:
    _check(cfg)
    frames = [
        Frame(i, f"n{n}", polygon(n, cfg.rest_radius, cfg.start_height).reshape(-1),
              params={"n_points": float(n)})
        for i, n in enumerate(cfg.n_points)
    ]
    return FrameSet("band", frames, meta={
        "how": "the relaxed regular polygon (inradius rest_radius) at start_height; no "
               "simulation needed (it is the resting state)",
        "generator": "sfx.scenarios.band",
    })


def build_world(cfg: BandScenario) -> CollisionWorld:
    """The world of the frustum (obstacle ``frustum``; the floor is drawn only)."""
    from sfx.collision.world import CollisionWorld

    world = CollisionWorld()
    world.add_obstacle([frustum(cfg)], name="frustum", color=(0.85, 0.7, 0.55, 1.0))
    world.add_visual([Box((0.8, 0.8, 0.01), pose=Pose((0.0, 0.0, -0.01)))],
                     color=(0.6, 0.6, 0.6, 1.0))
    return world


def make_problem(cfg: BandScenario, n: int, start: np.ndarray,
                 world: CollisionWorld | None = None) -> EscapeProblem:
    """The escape problem of the band of ``n`` points at ``start``; its collision test is
    the configured backend among ``world``'s obstacles (a new :func:`build_world`, owned by
    the test, if none is given)."""
    model = Band(n_points=n, stiffness=stiffness(cfg, n), rest_lengths=rest_length(cfg, n),
                 closed=True)
    reach = cfg.top_radius / math.cos(math.pi / n) + cfg.margin
    top = cfg.height + cfg.goal_gap + cfg.goal_depth + cfg.margin
    low = np.tile([-reach, -reach, 0.0], n)
    high = np.tile([reach, reach, top], n)
    g_lo = (-0.5 * reach, -0.5 * reach, cfg.height + cfg.goal_gap)
    g_hi = (0.5 * reach, 0.5 * reach, cfg.height + cfg.goal_gap + cfg.goal_depth)
    own = world is None
    world = world if world is not None else build_world(cfg)
    collision = collision_of(cfg, model, world, "frustum")
    if own and isinstance(collision, CollisionBase):
        collision.own(world)
    return EscapeProblem(
        model=model,
        collision=collision,
        low=low,
        high=high,
        start=start,
        goal=GoalRegion(low=g_lo, high=g_hi),
        resolution=cfg.resolution,
        name=f"band n_b={n}",
        seed_motions=(partial(rolloff_paths, cfg, n),),
    )


# ----------------------------------------------------------------------------- roll-off

ROLL_TILTS = (20.0,)
"""Tilts (deg) of the band's plane in the scripted roll-off (:func:`rolloff_paths`): the
least stretch in a coarse search over 12-24 degrees for n_b = 3, 5, 6, 7 (within 2 % of
the best of them at every n_b)."""


def _section(cfg: BandScenario, z0: float, t: float, m: int = 400) -> np.ndarray | None:
    """Boundary points of the solid's section by the plane z = z0 + t x, in the plane's
    coordinates (u along its slope, v = y), or None if the plane misses the solid. The
    frustum is convex, so the section is too: its support function is the maximum over
    these points (plus a margin in :func:`_tight_polygon`). The corners where the plane
    meets the top rim are included exactly."""
    rb, s = cfg.base_radius, (cfg.top_radius - cfg.base_radius) / cfg.height
    big = cfg.top_radius * 1.001
    x = np.linspace(-big, big, m)
    if t > 0:  # the chord on the top face: z = h at x = (h - z0) / t
        xh = (cfg.height - z0) / t
        if abs(xh) < cfg.top_radius:
            x = np.sort(np.r_[x, xh, np.nextafter(xh, -np.inf)])
    z = z0 + t * x
    r = rb + s * z
    inside = (z >= 0.0) & (z <= cfg.height) & (r >= np.abs(x))
    if not inside.any():
        return None
    x, r = x[inside], r[inside]
    y = np.sqrt(np.maximum(r * r - x * x, 0.0))
    u = x * math.sqrt(1.0 + t * t)
    return np.concatenate([np.stack([u, y], 1), np.stack([u, -y], 1)])


def _polygon_energy(pts: np.ndarray, theta: np.ndarray, k: float, rest: float,
                    v_prev: np.ndarray, margin: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Energy (Eq. 2, plus the pull towards ``v_prev``) of the polygon of support lines at
    ``theta``, its gradient in ``theta`` (the support value's derivative is that of its
    touching point, the envelope theorem) and the vertices in band-point order (point j
    between sides j-1 and j). Infinite energy if the angles do not make a bounded polygon."""
    n = len(theta)
    gaps = np.diff(np.r_[theta, theta[0] + 2.0 * math.pi])
    if np.min(gaps) <= 1e-6 or np.max(gaps) >= math.pi - 1e-3:
        return math.inf, np.zeros(n), np.zeros((n, 2))
    nrm = np.stack([np.cos(theta), np.sin(theta)], 1)
    dn = np.stack([-np.sin(theta), np.cos(theta)], 1)
    proj = pts @ nrm.T
    arg = np.argmax(proj, axis=0)
    c = proj[arg, np.arange(n)] + margin
    dc = np.einsum("ij,ij->i", pts[arg], dn)  # d c_i / d theta_i
    j = np.roll(np.arange(n), -1)  # vertex i joins lines i and i + 1
    a11, a12, a21, a22 = nrm[:, 0], nrm[:, 1], nrm[j, 0], nrm[j, 1]
    det = a11 * a22 - a12 * a21
    vx = (c * a22 - c[j] * a12) / det
    vy = (a11 * c[j] - a21 * c) / det
    v = np.stack([vx, vy], 1)
    # d v_i / d theta_i = A^-1 [dc_i - dn_i . v_i, 0]; d v_i / d theta_{i+1} = A^-1 [0, ...]
    r1 = dc - np.einsum("ij,ij->i", dn, v)
    r2 = dc[j] - np.einsum("ij,ij->i", dn[j], v)
    dvi = np.stack([r1 * a22, -r1 * a21], 1) / det[:, None]
    dvj = np.stack([-r2 * a12, r2 * a11], 1) / det[:, None]
    pv = np.roll(v, 1, axis=0)  # band points: point m is vertex m - 1
    dpi, dpj = np.roll(dvi, 1, axis=0), np.roll(dvj, 1, axis=0)
    seg = pv - np.roll(pv, 1, axis=0)  # side m: point m-1 -> m
    length = np.linalg.norm(seg, axis=1)
    stretch = np.maximum(length - rest, 0.0)
    unit = seg / np.maximum(length, 1e-12)[:, None]
    d_point = k * stretch[:, None] * unit  # dE/d p_m from side m
    d_point = d_point - np.roll(k * stretch[:, None] * unit, -1, axis=0)  # and side m + 1
    d_point = d_point + 2.0 * (pv - v_prev)
    energy = float(0.5 * k * np.sum(stretch ** 2) + np.sum((pv - v_prev) ** 2))
    # point m = vertex m - 1 depends on theta_{m-1} (dpi) and theta_m (dpj)
    grad = np.roll(np.einsum("ij,ij->i", d_point, dpi), -1) + np.einsum("ij,ij->i", d_point, dpj)
    return energy, grad, pv


def _tight_polygon(pts: np.ndarray, k: float, rest: float, theta0: np.ndarray,
                   v_prev: np.ndarray, margin: float = 2e-3,
                   restart: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The polygon of least elastic energy (Eq. 2) around the section ``pts``, among
    polygons cut out by one support line per band side, from the angles ``theta0`` (a
    warm start) and, with ``restart``, from equal angles (no collapsed side). A pull of 1 J/m^2 towards the
    previous vertices ``v_prev`` (in the plane's coordinates; ~1e-4 J for a 1 cm move)
    keeps successive polygons of a sweep close and picks one where many are relaxed.
    Returns its vertices (in the plane, in band-point order) and angles."""
    from scipy.optimize import minimize

    def f(th: np.ndarray) -> tuple[float, np.ndarray]:
        e, g, _ = _polygon_energy(pts, th, k, rest, v_prev, margin)
        return (1e3, np.zeros_like(th)) if not math.isfinite(e) else (e, g)

    n = len(theta0)
    th, value = theta0, f(theta0)[0]
    regular = (np.mean(theta0 - 2.0 * math.pi * np.arange(n) / n)
               + 2.0 * math.pi * np.arange(n) / n)
    for start in (theta0, regular) if restart else (theta0,):
        best = minimize(f, start, jac=True, method="BFGS", options={"maxiter": 200})
        if best.fun < value:
            th, value = np.asarray(best.x, float), float(best.fun)
    e, _, v = _polygon_energy(pts, th, k, rest, v_prev, margin)
    if not math.isfinite(e):
        raise ValueError("no bounded polygon from these angles")
    return v, th


def rolloff_paths(cfg: BandScenario, n: int, problem: EscapeProblem,
                  tilts: tuple[float, ...] = ROLL_TILTS) -> Iterator[tuple[str, np.ndarray]]:
    """Scripted escapes: the band rolled over the wide top end, tilted (unchecked;
    :mod:`sfx.seeds` certifies them).

    The band stays in a plane that rises up the frustum tilting to ``tilt`` (reached
    0.15 m above the start), its high side passing over the top rim first; at each of
    the sweep's heights (1 cm apart, halved where the edge between two of them would
    touch the frustum) it is the polygon of least energy around the solid's section by
    that plane (:func:`_tight_polygon`: a plane section of a convex solid is convex, and
    a polygon around it in the plane touches nothing). Once the plane clears the top the
    band is lifted clear and shrinks into a relaxed goal state. In this model the narrow
    end stands on the floor (the bounds' z >= 0), so the wide end is the only way off. A
    tilted band passes the rim with less stretch than the horizontal one of the paper's
    reference, which is an upper bound for that reason.
    """
    k, rest = stiffness(cfg, n), rest_length(cfg, n)
    x0 = problem.start
    p0 = x0.reshape(n, 3)
    z_start = float(np.mean(p0[:, 2]))
    goal = problem.model.sample_goal(np.random.default_rng(0), np.asarray(problem.goal.low),
                                     np.asarray(problem.goal.high))

    def tilt_at(zc: float, t_max: float) -> float:
        return t_max * min(1.0, max(0.0, zc - z_start) / 0.15)

    def state(zc: float, t_max: float, theta: np.ndarray, prev: np.ndarray,
              restart: bool = True):
        t = tilt_at(zc, t_max)
        pts = _section(cfg, zc, t)
        if pts is None:
            return None, theta
        q = prev.reshape(n, 3)
        v, th = _tight_polygon(pts, k, rest, theta,
                               np.stack([q[:, 0] * math.sqrt(1.0 + t * t), q[:, 1]], 1),
                               restart=restart)
        xs = v[:, 0] / math.sqrt(1.0 + t * t)
        band = np.stack([xs, v[:, 1], zc + t * xs], 1)
        if np.any(band[:, 2] < 0.0):
            return None, theta
        return band.reshape(-1), th

    phi = np.unwrap(np.arctan2(p0[:, 1], p0[:, 0]))
    if phi[-1] < phi[0]:
        return  # the start polygon runs clockwise: not the relaxed start of this scenario
    # tilt the plane down towards the start polygon's vertex nearest to -x (a vertex on
    # the low side, a side passing the rim first on the high side): the frame turns by
    # psi about the axis, and back at the end
    j = int(np.argmin(np.abs(np.mod(phi - math.pi + math.pi, 2.0 * math.pi) - math.pi)))
    psi = float(phi[j] - math.pi)
    rot = np.array([[math.cos(psi), -math.sin(psi), 0.0], [math.sin(psi), math.cos(psi), 0.0],
                    [0.0, 0.0, 1.0]])
    x0 = (p0 @ rot).reshape(-1)  # the start in the turned frame (rot.T applied)
    phi = phi - psi
    for tilt in tilts:
        t_max = math.tan(math.radians(tilt))
        states, theta = [x0], phi + math.pi / n  # side j's normal, between points j, j+1
        zc, dz, restart = z_start, 0.01, True
        while _section(cfg, zc + dz, tilt_at(zc + dz, t_max)) is not None:
            x, th = state(zc + dz, t_max, theta, states[-1], restart)
            if x is not None and problem.edge(states[-1], x, dense=True)[0]:
                states.append(x)
                theta, zc, dz, restart = th, zc + dz, min(0.01, 2.0 * dz), True
            elif dz > 1e-3:
                dz *= 0.5
            elif restart:  # a jump to another arrangement: follow the present one instead
                dz, restart = 0.01, False
            else:
                break
        else:
            last = states[-1].reshape(n, 3)
            lifted = last + np.array([0.0, 0.0, max(0.0, cfg.height + 0.01 - last[:, 2].min())])
            states.append(lifted.reshape(-1))
            back = (np.array(states).reshape(len(states), n, 3) @ rot.T).reshape(len(states), -1)
            back[0] = problem.start
            yield f"rolled over the rim, tilted {tilt:g} deg", np.vstack([back, goal])
            continue
        log.info("%s: roll-off tilted %g deg: no collision-free sweep past %.3f m (dropped)",
                 problem.name, tilt, zc)


def _build(cfg: BandScenario, frame: Frame) -> Scene:
    _check(cfg)
    n = int(frame.params["n_points"])
    world = build_world(cfg)
    problem = make_problem(cfg, n, frame.object, world)
    return Scene(
        problem=problem,
        world=world,
        frame=frame,
        reference=reference_energy(cfg, n),
        reference_note="upper bound (the paper's reference): the band stretched horizontally "
                       "to the regular polygon around the top rim, 1/2 k n_b (s2 - s1)^2; "
                       "tilted bands can escape lower",
        camera=Camera(target=(0.0, 0.0, 0.2), distance=1.4, yaw=30.0, pitch=-30.0),
        info={"n_points": n, "paper_relative_error": PAPER_RELATIVE_ERROR.get(n)},
    )


SPEC = ScenarioSpec(
    name="band",
    schema=BandScenario,
    make_frames=_frames,
    build=_build,
    description="closed elastic band around a conical frustum (hair tie on a wrist)",
    collision="frustum",
)
