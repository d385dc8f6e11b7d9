"""Scripted escapes from the experiment's bowls: certified upper bounds that seed the
planners, and the simple bounds of every point.

Every escape here is a path of poses ``[x, y, z, qx, qy, qz, qw]`` (the object's centre
of mass, bowl frame, m) from the start pose to the goal region below the bowl, made by
*resting* the object on the exact geometry (:func:`rest`) along a designed horizontal
route and orientation schedule, then certified densely like any planner path (Eq. 4).

* :func:`unstick`: the start poses touch the geometry (10 um clearance): the shortest of
  a few translations (up, radially out, both) that gives :data:`CLEARANCE`;
* :func:`rest`: at a new horizontal position and orientation, the object is lifted by the
  least amount that clears the obstacles by :data:`CLEARANCE` (grown test) or, if free,
  lowered until it nearly touches (at most ``max_drop``, and only as far as the straight
  edge from the previous pose stays clear): it slides quasi-statically over the floor,
  the wall and the rim;
* :class:`Script`: a route (from the start's azimuth, or round the post to another one),
  an exit azimuth and an orientation schedule (keep the start orientation, or turn to
  ``Rz(exit) Ry(pitch) Rz(yaw)``): :func:`scripted_path` rests the object along it,
  over the crest to outside the bowl, and straight down into the goal;
* :func:`torus_path`: a cut torus is turned about the bowl's axis so that its gap faces
  ``gap_deg``, tilted by ``tilt_deg`` about the horizontal axis across the exit, and
  slid away from its gap: the plate passes through the cut, the far side over the rim;
* :func:`design` tries a family of scripts, ranks them by the height they reach (cheap)
  and certifies the best few: the best certified one is the point's scripted escape;
* :func:`lift_out`: lift in the start orientation until the lowest point clears the
  crest, move out radially, drop: certified where no obstacle stops it (not for the
  tori, which encircle the plate);
* :func:`lowest_point`: the exact lowest point of the pieces at a pose.

Clearances cost energy: a script resting at 0.3 mm lies about m g 0.3 mm above the
contact path; the planners and the bottleneck refinement then lower it.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from sfx.bowls.facts import BowlFacts
from sfx.collision.sdf import SdfCollision, TaperedSegment, TorusSector
from sfx.collision.sdf.shapes import Ball, Piece, SolidCylinder
from sfx.problem import EscapeProblem

__all__ = ["CLEARANCE", "Script", "design", "lift_out", "lowest_point", "rest",
           "scripted_path", "torus_path", "unstick"]

log = logging.getLogger(__name__)

CLEARANCE = 3e-4
"""m, the gap every scripted pose keeps to the obstacles (queries near contact are
expensive, and the straight edges between rested poses must clear the lip's bead)."""
STEPS_PER_CM = 4
"""Rested poses per cm of the route's horizontal motion (and at least 8 per segment)."""
MAX_RISE = 6e-3
"""m, the largest lift between two rested poses: a larger one means the route is blocked
(a vertical face, the blocks above the post)."""
MAX_DROP = 3e-3
"""m, the largest drop between two rested poses."""


# ----------------------------------------------------------------------------- resting


def _free(test: SdfCollision, x: np.ndarray) -> bool:
    return not bool(test.in_collision(x[None])[0])


def rest(test: SdfCollision, grown: SdfCollision, prev: np.ndarray, x: np.ndarray,
         max_drop: float = MAX_DROP, max_rise: float = MAX_RISE,
         tol: float = 1e-5) -> np.ndarray | None:
    """``x`` moved vertically to rest on the geometry: lifted by the least amount that
    frees it in ``grown`` (the exact test grown by the clearance), or lowered until it
    nearly touches, by at most ``max_drop`` (m) and only as far as the straight edge
    from ``prev`` stays free in ``grown`` (checked at 4 inner states). None if no lift up
    to ``max_rise`` (m) frees it. ``tol``: m, the bisection's resolution."""
    x = np.array(x, dtype=float)
    if not _free(grown, x):
        lo, step = 0.0, 2.5e-4
        hi = lo + step
        while True:
            y = x.copy()
            y[2] += hi
            if _free(grown, y):
                break
            lo, hi = hi, hi + step
            if lo >= max_rise:
                return None
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            y[2] = x[2] + mid
            lo, hi = (mid, hi) if not _free(grown, y) else (lo, mid)
        x[2] += hi
        return x

    def ok(d: float) -> bool:
        y = x.copy()
        y[2] -= d
        if not _free(grown, y):
            return False
        inner = prev + np.linspace(0.2, 0.8, 4)[:, None] * (y - prev)
        inner[:, 3:] /= np.linalg.norm(inner[:, 3:], axis=1, keepdims=True)
        return not bool(np.any(grown.in_collision(inner)))

    if ok(max_drop):
        x[2] -= max_drop
        return x
    lo, hi = 0.0, max_drop  # ok(lo) holds (x itself is free and the edge was checked)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    x[2] -= lo
    return x


def unstick(test: SdfCollision, x: np.ndarray, clearance: float = CLEARANCE,
            limit: float = 0.01) -> np.ndarray | None:
    """``x`` moved by the shortest of a fan of translations that clears the obstacles by
    ``clearance`` (m): up tilted radially out or in from the bowl axis, or sideways
    across it, by 0, 10, ..., 90 deg (an object wedged between the plate's vertical face
    and the wall frees only by rising while it leaves the plate), scanned in 0.05 mm
    steps up to ``limit`` (m) and bisected; None if none does."""
    grown = test.with_margin(test.margin + clearance)
    x = np.asarray(x, dtype=float)
    if _free(grown, x):
        return x.copy()
    r = np.hypot(x[0], x[1])
    out = np.array([x[0] / r, x[1] / r, 0.0]) if r > 1e-9 else np.array([1.0, 0.0, 0.0])
    side = np.array([-out[1], out[0], 0.0])
    up = np.array([0.0, 0.0, 1.0])
    fan = [math.cos(a) * up + math.sin(a) * h for h in (out, -out, side, -side)
           for a in np.radians(np.arange(0.0, 91.0, 10.0))]
    best: np.ndarray | None = None
    for d in fan:
        reach = limit if best is None else float(np.linalg.norm(best - x[:3]))
        t, hit = 0.0, True
        while t < reach:
            t = min(t + 5e-5, reach)
            y = x.copy()
            y[:3] += t * d
            if _free(grown, y):
                hit = False
                break
        if hit:
            continue
        lo, hi = t - 5e-5, t
        while hi - lo > 1e-7:
            mid = 0.5 * (lo + hi)
            y[:3] = x[:3] + mid * d
            lo, hi = (mid, hi) if not _free(grown, y) else (lo, mid)
        best = x[:3] + hi * d
    if best is None:
        return None
    y = x.copy()
    y[:3] = best
    return y


# ----------------------------------------------------------------------------- scripts


@dataclass(frozen=True)
class Script:
    """A designed escape of a rigid object (not a torus) from a bowl.

    Attributes
    ----------
    exit_deg : azimuth (deg) of the radial line along which the object leaves over the
        rim; the object first goes round the post to it at ``via_radius`` if it differs
        from the start's azimuth.
    pitch_deg : the orientation it turns to on the way out, ``Rz(exit) Ry(pitch)
        Rz(yaw)`` of its mesh frame (deg); NaN keeps the start orientation.
    yaw_deg : see ``pitch_deg`` (deg).
    via_radius : m, radius of the route round the post.
    """

    exit_deg: float
    pitch_deg: float = math.nan
    yaw_deg: float = 0.0
    via_radius: float = 0.048

    def params(self) -> dict[str, float]:
        """The script as frame parameters (deg, m)."""
        return {"escape_exit_deg": self.exit_deg, "escape_pitch_deg": self.pitch_deg,
                "escape_yaw_deg": self.yaw_deg, "escape_via_radius": self.via_radius}



def _exit_radius(bowl: BowlFacts, radius: float) -> float:
    """m, radius at which the object (bounding radius ``radius``) is wholly outside the
    bowl's widest point."""
    return bowl.widest[0] + radius + 2e-3


def _edge_clear(grown: SdfCollision, a: np.ndarray, b: np.ndarray, n: int = 6) -> bool:
    """Whether ``n`` inner states of the straight edge a-b are free in ``grown`` (the
    clearance covers the chord's sag between them and the certificate's finer steps)."""
    t = np.linspace(0.0, 1.0, n + 2)[1:-1, None]
    inner = a + t * (b - a)
    inner[:, 3:] /= np.linalg.norm(inner[:, 3:], axis=1, keepdims=True)
    return not bool(np.any(grown.in_collision(inner)))


def _follow(problem: EscapeProblem, grown: SdfCollision, path: list[np.ndarray],
            pose_at: Callable[[float, float], np.ndarray], n: int, depth: int = 5,
            cap: float = math.inf) -> bool:
    """Rest the object at ``pose_at(t, z)`` for ``t`` from 0 to 1 in ``n`` steps (``z``:
    the previous pose's height), appending to ``path``; a step whose straight edge is not
    clear (:func:`_edge_clear`) is halved, up to ``depth`` times. False if blocked."""
    test = problem.collision
    x = path[-1]
    t_done = 0.0
    while t_done < 1.0 - 1e-12:
        h = 1.0 / n
        for _ in range(depth + 1):
            t = min(t_done + h, 1.0)
            rested = rest(test, grown, x, pose_at(t, float(x[2])))
            if rested is not None and _edge_clear(grown, x, rested):
                break
            h *= 0.5
        else:
            return False
        if not problem.in_bounds_one(rested) or rested[2] > cap:
            return False
        x, t_done = rested, t
        path.append(x)
    return True


def _slide(problem: EscapeProblem, grown: SdfCollision, path: list[np.ndarray],
           keys: Sequence[tuple[float, float, np.ndarray]], cap: float = math.inf) -> bool:
    """Rest the object along ``keys`` ``(r, azimuth rad, quaternion)`` from the last pose
    of ``path``: polar interpolation of the position, slerp of the orientation,
    :data:`STEPS_PER_CM` poses per cm (:func:`_follow`). False if blocked."""
    x = path[-1]
    r0, a0 = math.hypot(x[0], x[1]), math.atan2(x[1], x[0])
    q0 = x[3:]
    for r1, a1, q1 in keys:
        a1 = a0 + (a1 - a0 + math.pi) % (2 * math.pi) - math.pi  # the short way round
        arc = math.hypot(r1 - r0, 0.5 * (r0 + r1) * (a1 - a0))
        turn = Slerp([0.0, 1.0], Rotation.from_quat([q0, q1]))

        def at(t: float, z: float, r0: float = r0, a0: float = a0, r1: float = r1,
               a1: float = a1, turn: Slerp = turn) -> np.ndarray:
            r, a = r0 + t * (r1 - r0), a0 + t * (a1 - a0)
            return np.r_[r * math.cos(a), r * math.sin(a), z, turn([t]).as_quat()[0]]

        if not _follow(problem, grown, path, at, max(8, math.ceil(arc * 100 * STEPS_PER_CM)),
                       cap=cap):
            return False
        r0, a0, q0 = r1, a1, q1
    return True


def _finish(problem: EscapeProblem, path: list[np.ndarray]) -> np.ndarray:
    """Straight down from the last pose (outside the bowl) into the goal region."""
    down = path[-1].copy()
    down[2] = problem.goal.high[2] - 1e-3
    return np.array([*path, down])


def scripted_path(problem: EscapeProblem, bowl: BowlFacts, script: Script,
                  clearance: float = CLEARANCE, cap: float = math.inf) -> np.ndarray | None:
    """The object rested along ``script`` (see :class:`Script`) from the problem's start
    to outside the bowl, then down into the goal; None if blocked (not yet certified)."""
    test = problem.collision
    x0 = problem.start
    x = unstick(test, x0, clearance)
    if x is None:
        return None
    grown = test.with_margin(test.margin + clearance)
    path = [x0.copy(), x]
    exit_a = math.radians(script.exit_deg)
    if math.isnan(script.pitch_deg):
        target = Rotation.from_quat(x0[3:])
    else:
        target = Rotation.from_euler("ZYZ", [exit_a, math.radians(script.pitch_deg),
                                             math.radians(script.yaw_deg)])
    keys: list[tuple[float, float, np.ndarray]] = []
    start_a = math.atan2(x0[1], x0[0])
    if abs((exit_a - start_a + math.pi) % (2 * math.pi) - math.pi) > 1e-6:
        keys.append((max(script.via_radius, math.hypot(x0[0], x0[1])), exit_a, x0[3:].copy()))
    keys.append((bowl.crest[0], exit_a, target.as_quat()))
    keys.append((_exit_radius(bowl, problem.model.reach), exit_a, target.as_quat()))
    if not _slide(problem, grown, path, keys, cap):
        return None
    return _finish(problem, path)


def torus_path(problem: EscapeProblem, bowl: BowlFacts, gap_offset_deg: float,
               gap_deg: float, tilt_deg: float = 0.0,
               clearance: float = CLEARANCE, cap: float = math.inf) -> np.ndarray | None:
    """A cut torus's escape: unstuck, turned about the vertical through its centre so
    that its gap (at ``gap_offset_deg`` about the torus centre in its mesh frame) faces
    azimuth ``gap_deg``, tilted by ``tilt_deg`` (deg) about the horizontal axis across
    the exit (its far side up), then slid along the exit, away from its gap (the plate
    passes through the cut, the far side over the rim), out and down. None if blocked."""
    test = problem.collision
    x0 = problem.start
    x = unstick(test, x0, clearance)
    if x is None:
        return None
    grown = test.with_margin(test.margin + clearance)
    rot0 = Rotation.from_quat(x0[3:])
    gap_now = rot0.apply([math.cos(math.radians(gap_offset_deg)),
                          math.sin(math.radians(gap_offset_deg)), 0.0])
    turn = math.radians(gap_deg) - math.atan2(gap_now[1], gap_now[0])
    turn = (turn + math.pi) % (2 * math.pi) - math.pi
    exit_a = math.radians(gap_deg) + math.pi
    across = np.array([-math.sin(exit_a), math.cos(exit_a), 0.0])  # far side up: +tilt
    target = (Rotation.from_rotvec(-math.radians(tilt_deg) * across)
              * Rotation.from_rotvec([0.0, 0.0, turn]) * rot0)
    # the torus centre, which the turn keeps in place (the centroid lies off it)
    offset = rot0.apply(_centre_offset(problem))
    centre = x0[:3] + offset
    path = [x0.copy(), x]
    spin = Slerp([0.0, 1.0], Rotation.from_quat([x0[3:], target.as_quat()]))
    body_centre = _centre_offset(problem)

    def turned(t: float, z: float) -> np.ndarray:
        rot = spin([t])[0]
        return np.r_[centre[:2] - rot.apply(body_centre)[:2], z, rot.as_quat()]

    if not _follow(problem, grown, path, turned, max(8, math.ceil(abs(turn) / math.radians(4))),
                   cap=cap):
        return None
    out = _exit_radius(bowl, problem.model.reach)
    if not _slide(problem, grown, path, [(out, exit_a, target.as_quat())], cap):
        return None
    return _finish(problem, path)


def _centre_offset(problem: EscapeProblem) -> np.ndarray:
    """The torus centre in the body frame (m): the exact pieces' torus frame origin."""
    for p in getattr(problem.model, "pieces", ()):
        if isinstance(p, TorusSector):
            return np.asarray(p.pose.pos, dtype=float)
    return np.zeros(3)


def _certified(problem: EscapeProblem, path: np.ndarray) -> tuple[float, np.ndarray | None]:
    """The certified cost (J) of ``path`` (:meth:`EscapeProblem.certify`), or
    ``(inf, None)``."""
    cert = problem.certify(path)
    return (cert.cost, path) if cert.valid else (math.inf, None)


@dataclass(frozen=True)
class Designed:
    """The outcome of :func:`design`: the chosen parameters (frame params), the path and
    its certified cost (J), and how many candidates were tried and certified."""

    params: dict[str, float]
    path: np.ndarray | None
    cost: float
    tried: int
    certified: int


def _rank(candidates: list[tuple[dict[str, float], np.ndarray | None]],
          problem: EscapeProblem, keep: int) -> Designed:
    scored = [(float(np.max(problem.model.energy(p))), params, p)
              for params, p in candidates if p is not None]
    scored.sort(key=lambda s: s[0])
    best = Designed({}, None, math.inf, len(candidates), 0)
    n_cert = 0
    for _, params, path in scored[:keep]:
        cost, good = _certified(problem, path)
        n_cert += good is not None
        if cost < best.cost:
            best = Designed(params, good, cost, len(candidates), 0)
    return Designed(best.params, best.path, best.cost, len(candidates), n_cert)


OBJECT_PITCHES = (math.nan, -90.0, -60.0, -30.0, 0.0, 30.0, 60.0, 90.0)
"""deg, the orientation targets :func:`design` tries (NaN: keep the start's)."""
TORUS_TILTS = (0.0, 15.0)
"""deg, the tilts :func:`design` tries for a torus."""


def design(problem: EscapeProblem, bowl: BowlFacts, torus_gap_deg: float | None = None,
           keep: int = 3) -> Designed:
    """The best certified scripted escape of a family: for an object, exits along the
    start's azimuth and round the post at +-90 deg, each with the orientation targets of
    :data:`OBJECT_PITCHES` and yaws 0 and 90 deg; for a torus (``torus_gap_deg``: its
    gap's azimuth about the torus centre, mesh frame) gaps facing +-90 deg (the exit
    along -+y, the plate's 10 mm side across it) and its start gap's azimuth, each with
    the tilts of :data:`TORUS_TILTS`. Candidates are ranked by the highest energy along
    the rested path (m g z of the centre of mass: its highest z) and the ``keep`` best
    certified (:meth:`EscapeProblem.certify`); a candidate is abandoned as soon as it
    rises above the ``keep``-th best complete one (it could not be ranked among them),
    which saves most of the resting near tight contacts (the tape roll)."""
    cands: list[tuple[dict[str, float], np.ndarray | None]] = []
    tops: list[float] = []

    def cap() -> float:  # m: a candidate rising above the keep-th best so far is dropped
        return sorted(tops)[keep - 1] if len(tops) >= keep else math.inf

    def add(params: dict[str, float], path: np.ndarray | None) -> None:
        cands.append((params, path))
        if path is not None:
            tops.append(float(np.max(path[:, 2])))

    if torus_gap_deg is None:
        x0 = problem.start
        start_deg = math.degrees(math.atan2(x0[1], x0[0]))
        for exit_deg in (start_deg, start_deg + 90.0, start_deg - 90.0):
            for pitch in OBJECT_PITCHES:
                for yaw in ((0.0,) if math.isnan(pitch) else (0.0, 90.0)):
                    s = Script(exit_deg, pitch, yaw)
                    add(s.params(), scripted_path(problem, bowl, s, cap=cap()))
    else:
        rot0 = Rotation.from_quat(problem.start[3:])
        g = rot0.apply([math.cos(math.radians(torus_gap_deg)),
                        math.sin(math.radians(torus_gap_deg)), 0.0])
        start_gap = math.degrees(math.atan2(g[1], g[0]))
        for gap in (90.0, -90.0, start_gap):
            for tilt in TORUS_TILTS:
                params = {"escape_gap_deg": gap, "escape_tilt_deg": tilt}
                add(params, torus_path(problem, bowl, torus_gap_deg, gap, tilt, cap=cap()))
    return _rank(cands, problem, keep)


# ----------------------------------------------------------------------------- bounds


def lowest_point(pieces: Sequence[Piece], x: np.ndarray, n_arc: int = 3600) -> float:
    """The lowest z (m) of the union of ``pieces`` (body frame) at pose ``x``: exact for
    balls, tapered segments and cylinders; a torus sector's tube circles sampled every
    ``360 / n_arc`` deg of its arc (error below R (1 - cos(pi / n_arc)), 0.02 um)."""
    rot = Rotation.from_quat(x[3:7])
    best = math.inf
    for p in pieces:
        if isinstance(p, Ball):
            best = min(best, x[2] + rot.apply(p.centre)[2] - p.radius)
        elif isinstance(p, TaperedSegment):
            for c, r in ((p.a, p.ra), (p.b, p.rb)):
                best = min(best, x[2] + rot.apply(c)[2] - r)
        elif isinstance(p, SolidCylinder):
            prot = rot * Rotation.from_quat(p.pose.quat)
            c = x[2] + rot.apply(p.pose.pos)[2]
            nz = prot.apply([0.0, 0.0, 1.0])[2]
            best = min(best, c - 0.5 * p.length * abs(nz) - p.radius * math.sqrt(
                max(1.0 - nz * nz, 0.0)))
        else:
            prot = rot * Rotation.from_quat(p.pose.quat)
            origin = x[2] + rot.apply(p.pose.pos)[2]
            phi = np.linspace(p.phi0, p.phi1, n_arc)
            radial = prot.apply(np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], 1))
            axis_z = prot.apply([0.0, 0.0, 1.0])[2]
            low = origin + p.major * radial[:, 2] - p.minor * np.sqrt(radial[:, 2] ** 2
                                                                      + axis_z ** 2)
            best = min(best, float(low.min()))
    return float(best)


def lift_out(problem: EscapeProblem, bowl: BowlFacts, pieces: Sequence[Piece],
             margin: float = 1e-4) -> tuple[float, np.ndarray | None]:
    """Lift in the start orientation until the lowest point is ``margin`` (m) above the
    crest, move out radially (along the start's azimuth) until wholly outside the bowl,
    drop into the goal: its certified cost (J) and path, or ``(inf, None)`` where an
    obstacle stops it (the blocks above the post)."""
    x0 = problem.start
    up = x0.copy()
    up[2] += bowl.crest[1] + margin - lowest_point(pieces, x0)
    r = math.hypot(x0[0], x0[1])
    u = x0[:2] / r if r > 1e-9 else np.array([1.0, 0.0])
    out = up.copy()
    out[:2] = _exit_radius(bowl, problem.model.reach) * u
    path = _finish(problem, [x0, up, out])
    cert = problem.certify(path)
    return (cert.cost, path) if cert.valid else (math.inf, None)
