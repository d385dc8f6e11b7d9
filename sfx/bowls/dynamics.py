"""pybullet dynamics of the physical experiment: a movable bowl, the objects, settling.

Everything is in metres, kilograms, seconds and radians, in the bowl frame of
:mod:`sfx.bowls.facts` (axis ``z``, ``z = 0`` at the bowl's lowest outer point) unless a
docstring says otherwise.

**The bowl as a body that can move** (:func:`bowl_model`, :func:`bowl_body`). pybullet's
concave triangle meshes only collide when their body is static, so the shell of
revolution (:func:`sfx.bowls.geometry.shell_polygon`) is cut into convex pieces: its
cross-section into convex sections between *rungs* from inner-profile points along the
wall's normal to the outer surface, each section spanning as many profile segments as
keep its hull within ``profile_tol`` of the inner profile (:func:`shell_sections`), each
revolved over ``n_azimuth`` equal sectors as the convex hull of its corners
(:func:`shell_pieces`: 15 / 17 / 21 sections x 48 sectors for S / M / L by default). The
pieces share their faces. With the handle's plate and blocks (8-corner hulls) they go
into one multi-object OBJ file, which pybullet loads as one compound of convex hulls
(``createConvexHullFromShapes``: one hull per OBJ object and no limit on their number,
unlike the 16 children that ``createCollisionShapeArray`` keeps; tested: a probe touches
every piece). The bowl is a rigid body in maximal coordinates.

**Collision margins.** pybullet inflates every convex hull by its collision margin:
:data:`HULL_MARGIN` = 1 mm for hulls loaded from OBJ files (measured in
``tests/test_bowl_dynamics.py``); the bowl's is set to ``bowl_margin`` = 0.2 mm (the lip's
bead is thinner than 2 mm). Each piece's *outer* faces (those not shared with another
piece) are moved inward by the margin before loading (:func:`erode_pieces`), so that the
inflated pieces put the contact surface back on the exact one; shared faces stay, so no
grooves open at the seams. Spheres, capsules and implicit cylinders keep their exact size.

**Largest deviation from the exact surface** (:func:`shell_deviation`, measured by
probes in the tests): the sectors' corners sit at :func:`mean_radius_factor` times the
profile's radius so that their chords straddle the circles, within
``+-r (1 - cos(pi/n)) / (1 + cos(pi/n))`` (0.09 mm at the rim of bowl L with 48 sectors,
0.21 mm with 32); merged sections fill the inner profile's concave chords by at most
``profile_tol``; the crest is rounded with the margin's radius; the profile itself is
piecewise linear between the measured points (< 0.02 mm, :mod:`sfx.bowls.geometry`).
Probed at every inner-profile point in every sector (middle and seam): within 0.09 /
0.11 / 0.08 mm for S / M / L with the defaults (bound 0.13 / 0.14 / 0.14) and 0.19 / 0.25
/ 0.21 mm with the quick profile's 32 sectors and 0.1 mm (bound 0.28 / 0.30 / 0.31); the
crest point itself lies 0.28 / 0.20 / 0.10 mm outside the rounded crest.

**Objects** (:func:`object_model`): the replaceable builder is
``sfx.bowls.objects.make_object(name)`` (``.sim_shapes``, ``.mass``, ``.inertia``) with
``object_model(name, source="objects")``; by default the objects are built here from the facts, about their
centre of mass with the authors' mesh axes: the ball a sphere; the tape roll and the glue
stick solid cylinders along body z; the banana a tapered elliptic tube along a circular
arc (tip to tip along body y, centre of curvature on body +x; 12 convex pieces); a cut
torus a chain of 14 capsules between two short cylinders whose outer faces are the flat
cut faces (axis body z, its centre offset from the centroid toward the gap). Mass from
the facts; inertia for uniform density, exact (the banana's tiled pieces by the
divergence theorem, the cut torus in closed form, :func:`cut_torus_mass`). Objects are
rigid bodies in maximal coordinates that never sleep.

**Settling** (:func:`settle`): the object released at rest from a pose in the static
bowl, simulated until its speed and spin stay under thresholds for a while (or a time
cap): the resting pose and a :class:`SettleRecord`.
"""

from __future__ import annotations

import logging
import math
import tempfile
import time
from dataclasses import asdict, dataclass, field, replace
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, cKDTree
from scipy.spatial.transform import Rotation

from sfx.bowls import facts as _facts
from sfx.bowls.geometry import handle_boxes
from sfx.errors import InvalidConfig, StartInCollision, UnknownName
from sfx.geometry import Box, Capsule, Cylinder, Mesh, Pose, Shape, Sphere, quat_from_z_to
from sfx.world import BulletClient, pb, quiet_fds

__all__ = [
    "HULL_MARGIN",
    "NAMES",
    "ObjectModel",
    "SettleRecord",
    "SimConfig",
    "StaticBowl",
    "BowlModel",
    "bowl_body",
    "bowl_model",
    "erode_pieces",
    "mass_properties",
    "object_model",
    "object_shapes",
    "object_urdf",
    "settle",
    "settle_all",
    "shell_deviation",
    "shell_pieces",
    "shell_sections",
    "write_obj",
]

log = logging.getLogger(__name__)

HULL_MARGIN = 1e-3
"""pybullet's collision margin of convex hulls loaded from OBJ files (m),
``gUrdfDefaultCollisionMargin``; the objects' hull pieces are eroded by it (see the module
docstring)."""
BOWL_MARGIN = 2e-4
"""m, the collision margin set on the bowl (``changeDynamics(collisionMargin=...)``) and
taken off its pieces: small, because the lip's bead is thinner than 2 mm."""

NAMES = {(o, b) for o in _facts.OBJECTS for b in _facts.BOWLS} | {(t, "S") for t in _facts.TORI}
"""The 16 (object, bowl) points of the experiment: 4 objects x 3 bowls and 4 tori in S."""


# ----------------------------------------------------------------------------- config


@dataclass
class SimConfig:
    """Physics of the simulations (pybullet), validated at construction (the schema of
    the ``sim`` block of ``conf/perturbation/*.yaml``).

    Contact coefficients are the object's; the bowl and the arm carry friction 1,
    rolling and spinning friction 0 and restitution 1, so that pybullet's combination
    rules (products for friction and restitution, ``mu_r,a mu_b + mu_r,b mu_a`` for
    rolling) give exactly these values at every contact.
    """

    time_step: float = 1.0 / 240.0
    """s, fixed simulation step."""
    solver_iterations: int = 50
    """-, pybullet's constraint-solver iterations per step."""
    gravity: float = 9.81
    """m/s^2, along the world's -z."""
    friction: float = 0.5
    """-, Coulomb coefficient of the object's contacts."""
    rolling_friction: float = 5e-4
    """m, rolling resistance arm of the object's contacts (pybullet ``rollingFriction``)."""
    spinning_friction: float = 5e-4
    """m, spinning resistance arm of the object's contacts."""
    restitution: float = 0.0
    """-, coefficient of restitution of the object's contacts."""
    cone_friction: bool = True
    """Coulomb friction cone (pybullet's default); false: the cheaper pyramid."""
    linear_damping: float = 0.0
    """1/s, pybullet's linear velocity damping of the object."""
    angular_damping: float = 0.0
    """1/s, pybullet's angular velocity damping of the object."""
    n_azimuth: int = 48
    """-, azimuth sectors of the shell's convex decomposition (chord error
    +-r (1 - cos(pi/n)) / (1 + cos(pi/n)): 0.09 mm at the rim of bowl L for 48)."""
    bowl_margin: float = BOWL_MARGIN
    """m, collision margin of the bowl's hulls (eroded from the pieces; the lip's bead
    must be at least twice as thick to keep its shape)."""
    profile_tol: float = 5e-5
    """m, largest fill of the inner profile's concave chords when consecutive profile
    segments are merged into one convex section (0: one segment per section)."""
    bowl_density: float = 1240.0
    """kg/m^3, of the printed bowl (PLA), for its mass and inertia on the arm."""
    settle_speed: float = 1e-3
    """m/s, the object rests when its speed stays below this ..."""
    settle_spin: float = 0.02
    """rad/s, ... and its angular speed below this ..."""
    settle_hold_s: float = 0.5
    """s, ... for this long."""
    settle_max_s: float = 10.0
    """s, settling stops here even if the object is still moving."""
    lift_max: float = 0.005
    """m, a start pose that penetrates the bowl is lifted along the bowl axis by the least
    amount that frees it, at most this much (else :class:`StartInCollision`)."""
    clearance: float = 1e-5
    """m, gap added to that least lift."""

    def __post_init__(self) -> None:
        positive = ("time_step", "gravity", "settle_speed", "settle_spin", "settle_hold_s",
                    "settle_max_s", "bowl_density", "bowl_margin")
        nonneg = ("friction", "rolling_friction", "spinning_friction", "linear_damping",
                  "angular_damping", "lift_max", "clearance", "profile_tol")
        for name in positive:
            check_number(f"sim.{name}", getattr(self, name), "a finite number > 0", low=0.0,
                          strict=True)
        for name in nonneg:
            check_number(f"sim.{name}", getattr(self, name), "a finite number >= 0", low=0.0)
        check_number("sim.restitution", self.restitution, "a number in [0, 1]", low=0.0, high=1.0)
        if self.time_step > 0.02:
            raise InvalidConfig("sim.time_step", self.time_step, "a step in (0, 0.02] s")
        for name, low in (("solver_iterations", 1), ("n_azimuth", 8)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise InvalidConfig(f"sim.{name}", v, f"an integer >= {low}")
        if self.settle_hold_s > self.settle_max_s:
            raise InvalidConfig("sim.settle_hold_s", self.settle_hold_s,
                                f"at most sim.settle_max_s = {self.settle_max_s} s")


def check_number(name: str, value: object, valid: str, low: float | None = None,
                  high: float | None = None, strict: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InvalidConfig(name, value, valid)
    x = float(value)
    bad = not math.isfinite(x)
    bad |= low is not None and (x <= low if strict else x < low)
    bad |= high is not None and x > high
    if bad:
        raise InvalidConfig(name, value, valid)
    return x


def check_point(obj: str, bowl: str) -> None:
    """Raise :class:`UnknownName` unless ``(obj, bowl)`` is one of the 16 points."""
    if bowl not in _facts.BOWLS:
        raise UnknownName("bowl", bowl, _facts.BOWLS)
    known = (*_facts.OBJECTS, *_facts.TORI)
    if obj not in known:
        raise UnknownName("object", obj, known)
    if (obj, bowl) not in NAMES:
        raise UnknownName("object", f"{obj} (in bowl {bowl})",
                          sorted(o for o, b in NAMES if b == bowl))


# ----------------------------------------------------------------------------- shell


def _ray_hit(p: np.ndarray, d: np.ndarray, chain: np.ndarray) -> tuple[int, float, np.ndarray]:
    """First crossing of the ray ``p + s d`` (s > 0) with the polyline ``chain``:
    (segment index, fraction along it, point)."""
    best = (math.inf, -1, 0.0)
    for j in range(len(chain) - 1):
        a, b = chain[j], chain[j + 1]
        e = b - a
        den = d[0] * (-e[1]) - d[1] * (-e[0])
        if abs(den) < 1e-15:
            continue
        rhs = a - p
        s = (rhs[0] * (-e[1]) - rhs[1] * (-e[0])) / den
        t = (d[0] * rhs[1] - d[1] * rhs[0]) / den
        if s > 1e-12 and -1e-9 <= t <= 1 + 1e-9 and s < best[0]:
            best = (s, j, min(max(t, 0.0), 1.0))
    if best[1] < 0:
        raise ValueError(f"shell_sections: the rung from {p.tolist()} misses the outer surface")
    j, t = best[1], best[2]
    return j, t, chain[j] + t * (chain[j + 1] - chain[j])


def _inradius(poly: np.ndarray) -> float:
    """Radius (m) of the largest circle inside the convex CCW polygon (Chebyshev centre)."""
    e = np.roll(poly, -1, axis=0) - poly
    nrm = np.c_[e[:, 1], -e[:, 0]] / np.linalg.norm(e, axis=1)[:, None]  # outward
    res = linprog(np.r_[0.0, 0.0, -1.0], A_ub=np.c_[nrm, np.ones(len(poly))],
                  b_ub=np.einsum("ij,ij->i", nrm, poly), bounds=[(None, None)] * 2 + [(0, None)])
    return float(res.x[2]) if res.status == 0 else 0.0


def _sections_of(bowl: _facts.BowlFacts, profile_tol: float,
                 margin: float) -> tuple[np.ndarray, ...]:
    inner = bowl.inner
    if inner[-1, 0] < bowl.crest[0] - 1e-9:
        inner = np.vstack([inner, bowl.crest])
    outer = bowl.outer  # axis -> widest point
    n = len(inner)
    feet: dict[int, tuple[int, float, np.ndarray]] = {0: (0, 0.0, outer[0])}
    for k in range(1, n - 1):
        e0, e1 = inner[k] - inner[k - 1], inner[k + 1] - inner[k]
        nrm = (np.array([e0[1], -e0[0]]) / np.linalg.norm(e0)
               + np.array([e1[1], -e1[0]]) / np.linalg.norm(e1))
        feet[k] = _ray_hit(inner[k], nrm / np.linalg.norm(nrm), outer)

    def piece(a: int, b: int | None) -> np.ndarray:
        """The shell between the rungs at inner vertices a and b (None: up to the crest
        and over the lip), a counter-clockwise polygon."""
        j0 = feet[a][0]
        if b is not None:  # outer vertices after rung a's foot up to rung b's, descending
            poly = [*inner[a:b + 1], feet[b][2], *[outer[j] for j in range(feet[b][0], j0, -1)],
                    feet[a][2]]
        else:  # up to the crest, over the lip to the widest point, down the outside
            poly = [*inner[a:], *[outer[j] for j in range(len(outer) - 1, j0, -1)], feet[a][2]]
        pts = [poly[0]]
        for q in poly[1:]:
            if np.linalg.norm(q - pts[-1]) > 1e-9:
                pts.append(q)
        if np.linalg.norm(pts[0] - pts[-1]) <= 1e-9:
            pts.pop()
        # the polygon runs along the inside (outward), then down the outside: clockwise
        return np.array(pts[::-1])

    def hull(poly: np.ndarray) -> tuple[np.ndarray, float]:
        """The polygon's hull (CCW) and the farthest any polygon vertex lies inside it."""
        h = ConvexHull(poly)
        inside = np.setdiff1d(np.arange(len(poly)), h.vertices)
        gap = max((float(np.min(-(h.equations[:, :2] @ poly[i] + h.equations[:, 2])))
                   for i in inside), default=0.0)
        return poly[h.vertices], gap

    def inner_gap(a: int, b: int | None) -> float:
        """How far the hull of piece (a, b) fills the inner profile (m)."""
        poly = piece(a, b)
        h = ConvexHull(poly)
        prof = inner[a:] if b is None else inner[a:b + 1]
        return max(0.0, max(float(np.min(-(h.equations[:, :2] @ q + h.equations[:, 2])))
                            for q in prof))

    # greedy: each section spans as many profile segments as keep the hull within
    # profile_tol of the inner profile (it fills the concave chords)
    rungs, a = [0], 0
    while True:
        b = a + 1
        while b < n - 1 and inner_gap(a, b + 1 if b + 1 < n - 1 else None) <= profile_tol:
            b += 1
        if b >= n - 1:
            break
        rungs.append(b)
        a = b
    # the lip is thin: widen the last piece until the hull margin can be taken off its
    # outer faces (an inscribed circle of at least 1.5 margins)
    while len(rungs) > 1 and _inradius(hull(piece(rungs[-1], None))[0]) < 1.5 * margin:
        rungs.pop()
    return tuple(hull(piece(a, b))[0] for a, b in zip(rungs, [*rungs[1:], None], strict=True))


@cache
def _sections(name: str, profile_tol: float, margin: float) -> tuple[np.ndarray, ...]:
    return _sections_of(_facts.load().bowls[name], profile_tol, margin)


def shell_sections(bowl: str | _facts.BowlFacts, profile_tol: float = 0.0,
                   margin: float = BOWL_MARGIN) -> list[np.ndarray]:
    """The shell's cross-section cut into convex counter-clockwise polygons ``(k, 2)`` in
    ``(r, z)`` (m).

    The cuts are *rungs* from inner-profile vertices along the wall's normal (the
    bisector of the neighbouring segments' normals) to the outer surface. Each section
    is the convex hull of the shell between two rungs, spanning as many inner-profile
    segments as keep the hull within ``profile_tol`` (m) of the inner profile (the hull
    fills the profile's concave chords; 0: one segment per section, where the hull
    differs from the shell only at concave kinks of the measured outer profile, bowl M's
    below the lip). The last section takes the lip (the crest to the widest point),
    widened until a circle of 1.5 ``margin`` (m, the hull margin it will be eroded by)
    fits in it. With ``profile_tol = 0`` the sections tile the polygon of
    :func:`sfx.bowls.geometry.shell_polygon` (tested).
    """
    if isinstance(bowl, str):
        if bowl not in _facts.BOWLS:
            raise UnknownName("bowl", bowl, _facts.BOWLS)
        return [p.copy() for p in _sections(bowl, float(profile_tol), float(margin))]
    return list(_sections_of(bowl, float(profile_tol), float(margin)))


def mean_radius_factor(n_azimuth: int) -> float:
    """Radial scale of the pieces' corners, ``2 / (1 + cos(pi / n))``, that centres the
    chords' error: the facets lie within ``+-r (1 - cos(pi/n)) / (1 + cos(pi/n))`` of the
    circle of radius r."""
    return 2.0 / (1.0 + math.cos(math.pi / n_azimuth))


def shell_pieces(bowl: str | _facts.BowlFacts, n_azimuth: int = 48,
                 profile_tol: float = 0.0, margin: float = BOWL_MARGIN) -> list[np.ndarray]:
    """Convex pieces of the shell (bowl frame, m): each section of
    :func:`shell_sections` revolved over each of ``n_azimuth`` equal sectors, as the
    corner points ``(k, 3)`` whose convex hull is the piece (corners on the axis kept
    once). The corners lie at :func:`mean_radius_factor` times the profile's radius, so
    that the facets straddle the surface of revolution. Sector ``j`` spans azimuths
    ``[j, j + 1] 2 pi / n_azimuth``; pieces are ordered section-major.
    """
    phi = 2 * math.pi * np.arange(n_azimuth + 1) / n_azimuth
    f = mean_radius_factor(n_azimuth)
    out = []
    for sec in shell_sections(bowl, profile_tol, margin):
        for j in range(n_azimuth):
            pts = []
            for r, z in sec:
                if r <= 1e-12:
                    pts.append((0.0, 0.0, z))
                else:
                    pts += [(f * r * math.cos(phi[j]), f * r * math.sin(phi[j]), z),
                            (f * r * math.cos(phi[j + 1]), f * r * math.sin(phi[j + 1]), z)]
            out.append(np.array(pts))
    return out


def shell_deviation(bowl: str | _facts.BowlFacts, n_azimuth: int = 48,
                    profile_tol: float = 0.0, margin: float = BOWL_MARGIN) -> float:
    """Bound (m) on the distance of the pieces' surface from the revolved measured
    profile: ``profile_tol`` plus the chords' ``r (1 - cos(pi/n)) / (1 + cos(pi/n))`` at
    the shell's widest corner (the margin's rounding of convex edges aside: the lip's
    crest, where the shell is thinner than ``2 margin``, is rounded off)."""
    r = max(float(np.max(s[:, 0])) for s in shell_sections(bowl, profile_tol, margin))
    c = math.cos(math.pi / n_azimuth)
    return profile_tol + r * (1.0 - c) / (1.0 + c)


# ----------------------------------------------------------------------------- convex pieces


def _planes(points: np.ndarray) -> np.ndarray:
    """Unique outward face planes ``(n, 4)`` of the hull: ``n . x + d <= 0`` inside."""
    eq = ConvexHull(points).equations
    _, first = np.unique(np.round(eq, 9), axis=0, return_index=True)
    return eq[np.sort(first)]


def erode_pieces(pieces: list[np.ndarray], margin: float = HULL_MARGIN,
                 which: list[int] | None = None) -> list[np.ndarray]:
    """Move every outer face of the convex pieces inward by ``margin`` (m).

    A face is *shared* (kept) when another piece has the same plane with the opposite
    normal and the face's centre lies on that piece; every other face is outer. Loaded
    with pybullet's hull margin, the eroded pieces' contact surface is the exact pieces'
    outer surface (rounded at convex edges with the margin's radius).

    Returns the eroded pieces' corner points (of the pieces ``which``, default all: the
    others only count as neighbours); a piece thinner than ``2 margin`` raises
    ``ValueError``.
    """
    planes = [_planes(p) for p in pieces]
    owner = np.concatenate([np.full(len(pl), i) for i, pl in enumerate(planes)])
    allp = np.concatenate(planes)
    tree = cKDTree(allp)
    shared = np.zeros(len(allp), bool)
    centres = []
    for i, p in enumerate(pieces):
        for e in planes[i]:
            on = np.abs(p @ e[:3] + e[3]) < 1e-9
            centres.append(p[on].mean(0))
    for idx in range(len(allp)):
        for jdx in tree.query_ball_point(-allp[idx], 1e-8):
            j = owner[jdx]
            if j != owner[idx]:
                c = centres[idx]
                if np.all(planes[j][:, :3] @ c + planes[j][:, 3] <= 1e-8):
                    shared[idx] = True
                    break
    out = []
    starts = np.cumsum([0] + [len(pl) for pl in planes])
    for i in range(len(pieces)) if which is None else which:
        pl = planes[i]
        sh = shared[starts[i]:starts[i + 1]]
        hs = pl.copy()
        hs[~sh, 3] += margin
        inner = pieces[i].mean(0)
        if np.max(hs[:, :3] @ inner + hs[:, 3]) > -1e-7:
            res = linprog(np.r_[np.zeros(3), -1.0],
                          A_ub=np.c_[hs[:, :3], np.linalg.norm(hs[:, :3], axis=1)],
                          b_ub=-hs[:, 3], bounds=[(None, None)] * 3 + [(0, None)])
            if res.status != 0 or res.x[3] <= 1e-7:
                raise ValueError(f"erode_pieces: piece {i} is thinner than 2 x margin = "
                                 f"{2 * margin} m and vanishes when eroded")
            inner = res.x[:3]
        v = HalfspaceIntersection(hs, inner).intersections
        uniq: list[np.ndarray] = []
        for q in v:
            if not any(np.linalg.norm(q - u) < 1e-10 for u in uniq):
                uniq.append(q)
        out.append(np.array(uniq))
    return out


def write_obj(pieces: list[np.ndarray], path: Path | str) -> Path:
    """A multi-object OBJ (one ``o`` group per convex piece, its hull's triangles)."""
    lines, base = [], 1
    for k, v in enumerate(pieces):
        lines.append(f"o piece{k}")
        lines += [f"v {a:.10f} {b:.10f} {c:.10f}" for a, b, c in v]
        for tri in ConvexHull(v).simplices:
            lines.append("f " + " ".join(str(base + int(i)) for i in tri))
        base += len(v)
    path = Path(path)
    path.write_text("\n".join(lines) + "\n", encoding="ascii")
    return path


def mass_properties(pieces: list[np.ndarray]) -> tuple[float, np.ndarray, np.ndarray]:
    """Volume (m^3), centroid (3,) and second-moment tensor about the centroid (3, 3,
    m^5: ``int (x - c)(x - c)^T dV``) of the union of non-overlapping convex pieces,
    exact (divergence theorem: the tetrahedra from each piece's centre to its hull's
    triangles)."""
    tets, refs = [], []
    for p in pieces:
        h = ConvexHull(p)
        c0 = p.mean(0)
        tri = p[h.simplices] - c0  # (T, 3 vertices, 3)
        flip = np.einsum("ij,ij->i", np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]),
                         h.equations[:, :3]) < 0
        tri[flip] = tri[flip][:, [0, 2, 1]]
        tets.append(tri)
        refs.append(np.broadcast_to(c0, (len(tri), 3)))
    m = np.concatenate(tets).transpose(0, 2, 1)  # columns a, b, c
    c0 = np.concatenate(refs)
    det = np.linalg.det(m)
    v = det / 6.0
    vol = float(v.sum())
    s = m.sum(2)  # a + b + c
    com = (v[:, None] * (s / 4.0 + c0)).sum(0) / vol
    canon = (np.ones((3, 3)) + np.eye(3)) / 120.0
    cov = det[:, None, None] * np.einsum("tij,jk,tlk->til", m, canon, m)  # about each c0
    d = c0 - com
    second = (cov + (v / 4.0)[:, None, None] * (np.einsum("ti,tj->tij", d, s)
                                                  + np.einsum("ti,tj->tij", s, d))
              + v[:, None, None] * np.einsum("ti,tj->tij", d, d)).sum(0)
    return vol, com, second


def _inertia(second: np.ndarray, volume: float, mass: float) -> np.ndarray:
    """Inertia tensor (kg m^2) from a second moment (m^5) at uniform density."""
    s = second * mass / volume
    return np.trace(s) * np.eye(3) - s


# ----------------------------------------------------------------------------- objects


@dataclass(frozen=True, eq=False)
class ObjectModel:
    """A rigid object for the simulation, in its body frame (origin at its centre of
    mass, the authors' mesh axes).

    Attributes
    ----------
    name : object name (``tennis_ball``, ..., ``torus_120``).
    shapes : its collision shapes (:mod:`sfx.geometry` primitives and convex meshes).
    mass : kg.
    inertia : (3, 3) inertia tensor about the centre of mass in body axes (kg m^2).
    eroded : whether the convex meshes are already eroded by :data:`HULL_MARGIN`
        (built here); meshes from elsewhere are eroded piece by piece when loaded.
    source : ``sfx.bowls.objects`` or ``sfx.bowls.dynamics`` (built from the facts).
    """

    name: str
    shapes: tuple[Shape, ...]
    mass: float
    inertia: np.ndarray
    eroded: bool = False
    source: str = "sfx.bowls.dynamics"

    def principal(self) -> tuple[np.ndarray, Rotation]:
        """Principal moments (3,) and the rotation from the principal to the body frame."""
        i = np.asarray(self.inertia, float)
        if np.max(np.abs(i - np.diag(np.diag(i)))) <= 1e-12 * np.trace(i):
            return np.diag(i).copy(), Rotation.identity()
        w, v = np.linalg.eigh(i)
        order = []  # the eigenvector closest to each body axis, so the frame turns least
        for k in range(3):
            free = [j for j in range(3) if j not in order]
            order.append(max(free, key=lambda j: abs(v[k, j])))
        w, v = w[order], v[:, order]
        v *= np.sign(np.diag(v))[None, :] + (np.diag(v) == 0)
        if np.linalg.det(v) < 0:
            v[:, 2] *= -1
        return w, Rotation.from_matrix(v)


def _mesh(points: np.ndarray) -> Mesh:
    return Mesh(points, ConvexHull(points).simplices, concave=False)


def _ring(centre: np.ndarray, e1: np.ndarray, e2: np.ndarray, a1: float, a2: float,
          n: int) -> np.ndarray:
    psi = 2 * math.pi * np.arange(n) / n
    return centre + np.outer(a1 * np.cos(psi), e1) + np.outer(a2 * np.sin(psi), e2)


def _tiled(name: str, pieces: list[np.ndarray], mass: float) -> ObjectModel:
    vol, com, second = mass_properties(pieces)
    sim = erode_pieces([p - com for p in pieces], HULL_MARGIN)
    return ObjectModel(name, tuple(_mesh(p) for p in sim), mass, _inertia(second, vol, mass),
                       eroded=True)


def banana_pieces(length: float, bend_radius: float, width: float, thickness: float,
                  n_pieces: int = 16, tip_scale: float = 0.3, n_ring: int = 16) -> list[np.ndarray]:
    """The banana as convex pieces (uncentred): an elliptic tube of ``width`` (in the
    curvature plane) x ``thickness`` (body z) along a circular arc of ``bend_radius``
    whose centre lies on body +x, tapered toward the tips as
    ``sqrt(1 - (1 - tip_scale^2) u^2)`` (u = -1 .. 1 along the arc; the taper is an
    assumption), flat tip faces, tip to tip ``length`` along body y."""
    half = math.asin(min(1.0, 0.5 * length / (bend_radius + 0.5 * tip_scale * width)))
    rings = []
    for u in np.linspace(-1.0, 1.0, n_pieces + 1):
        phi = u * half
        s = math.sqrt(1.0 - (1.0 - tip_scale ** 2) * u * u)
        er = np.array([-math.cos(phi), math.sin(phi), 0.0])
        rings.append(_ring(bend_radius * er, er, np.array([0.0, 0.0, 1.0]), 0.5 * s * width,
                           0.5 * s * thickness, n_ring))
    return [np.vstack([rings[i], rings[i + 1]]) for i in range(n_pieces)]


def torus_pieces(centre_radius: float, tube_radius: float, cut_deg: float,
                 gap_azimuth_deg: float, n_pieces: int = 48, n_ring: int = 24) -> list[np.ndarray]:
    """A cut torus as convex sectors (torus centre at the origin, axis z): the tube's
    ``n_ring``-gon swept from the gap's one cut face to the other in ``n_pieces`` equal
    steps, each piece the hull of two consecutive tube polygons (flat cut faces)."""
    gap, cut = math.radians(gap_azimuth_deg), math.radians(cut_deg)
    phis = gap + 0.5 * cut + (2 * math.pi - cut) * np.arange(n_pieces + 1) / n_pieces
    ez = np.array([0.0, 0.0, 1.0])
    rings = [_ring(centre_radius * np.array([math.cos(p), math.sin(p), 0.0]),
                   np.array([math.cos(p), math.sin(p), 0.0]), ez, tube_radius, tube_radius,
                   n_ring) for p in phis]
    return [np.vstack([rings[i], rings[i + 1]]) for i in range(n_pieces)]


def cut_torus_mass(centre_radius: float, tube_radius: float, cut_deg: float,
                   gap_azimuth_deg: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Exact volume (m^3), centroid (3,) and second moment about the centroid (3, 3; m^5)
    of a solid torus (axis z, centre at the origin) without the sector of ``cut_deg``
    centred at azimuth ``gap_azimuth_deg``.

    With the tube disc's integrals ``int rho dA = pi a^2 R``,
    ``int rho^2 dA = pi a^2 (R^2 + a^2 / 4)``, ``int rho^3 dA = pi a^2 R (R^2 + 3 a^2 / 4)``
    and ``int rho z^2 dA = pi a^4 R / 4`` over the kept azimuths.
    """
    big, a = centre_radius, tube_radius
    span = 2 * math.pi - math.radians(cut_deg)
    mid = math.radians(gap_azimuth_deg) + math.pi  # the kept sector's middle
    area = math.pi * a * a
    i1, i2 = area * big, area * (big * big + 0.25 * a * a)
    i3, iz = area * big * (big * big + 0.75 * a * a), 0.25 * math.pi * a ** 4 * big
    vol = span * i1
    c2, s2 = math.cos(2 * mid), math.sin(2 * mid)
    half = math.sin(span) / 2.0
    second = np.array([[i3 * (span / 2 + half * c2), i3 * half * s2, 0.0],
                       [i3 * half * s2, i3 * (span / 2 - half * c2), 0.0],
                       [0.0, 0.0, span * iz]])
    first = i2 * 2 * math.sin(span / 2) * np.array([math.cos(mid), math.sin(mid), 0.0])
    com = first / vol
    return vol, com, second - vol * np.outer(com, com)


def torus_shapes(centre_radius: float, tube_radius: float, cut_deg: float,
                 gap_azimuth_deg: float, n_shapes: int = 16, end_deg: float = 4.0) -> list[Shape]:
    """A cut torus (centre at the origin, axis z) as ``n_shapes`` primitives along its
    centre circle: a short cylinder of ``end_deg`` at each cut (its far face flat, tilted
    ``end_deg / 2`` from the radial cut plane) and capsules between them, whose chords
    join vertices at :func:`mean_radius_factor` times the centre radius (the tube's axis
    within ``+-R (1 - cos(d/2)) / (1 + cos(d/2))`` of the circle, d the capsules' angle)."""
    gap, cut, end = (math.radians(x) for x in (gap_azimuth_deg, cut_deg, end_deg))
    phi0, phi1 = gap + 0.5 * cut, gap + 2 * math.pi - 0.5 * cut
    inner = np.linspace(phi0 + end, phi1 - end, n_shapes - 1)
    phis = np.r_[phi0, inner, phi1]
    f = 2.0 / (1.0 + math.cos(0.5 * (inner[1] - inner[0])))
    pts = f * centre_radius * np.stack([np.cos(phis), np.sin(phis), np.zeros_like(phis)], 1)
    shapes: list[Shape] = []
    for i in range(n_shapes):
        d = pts[i + 1] - pts[i]
        pose = Pose(tuple(0.5 * (pts[i] + pts[i + 1])), quat_from_z_to(d))
        kind = Cylinder if i in (0, n_shapes - 1) else Capsule
        shapes.append(kind(tube_radius, float(np.linalg.norm(d)), pose=pose))
    return shapes


def _shifted(shapes: list[Shape], by: np.ndarray) -> tuple[Shape, ...]:
    return tuple(replace(s, pose=Pose(tuple(np.asarray(s.pose.pos) + by), s.pose.quat))
                 for s in shapes)


@cache
def _built(name: str) -> ObjectModel:
    f = _facts.load()
    if name == "tennis_ball":
        o = f.objects[name]
        r = o.dims["radius"]
        return ObjectModel(name, (Sphere(r),), o.mass, 0.4 * o.mass * r * r * np.eye(3))
    if name in ("tape_roll", "glue_stick"):
        o = f.objects[name]
        r, h = o.dims["radius"], o.dims["width" if name == "tape_roll" else "length"]
        ixx = o.mass * (3 * r * r + h * h) / 12.0
        return ObjectModel(name, (Cylinder(r, h),), o.mass,
                           np.diag([ixx, ixx, 0.5 * o.mass * r * r]))
    if name == "banana":
        o = f.objects[name]
        d = o.dims
        return _tiled(name, banana_pieces(d["length"], d["bend_radius"], d["width"],
                                          d["thickness"], n_pieces=12, n_ring=12), o.mass)
    if name in f.tori:
        t = f.tori[name]
        args = (t.centre_radius, t.tube_radius, t.cut_deg, t.gap_azimuth_deg)
        vol, com, second = cut_torus_mass(*args)
        return ObjectModel(name, _shifted(torus_shapes(*args), -com), t.mass,
                           _inertia(second, vol, t.mass))
    raise UnknownName("object", name, (*_facts.OBJECTS, *_facts.TORI))


def object_model(name: str, source: str = "dynamics") -> ObjectModel:
    """The simulation model of object ``name``.

    ``source="dynamics"`` (default): built from the facts here (see the module docstring);
    ``"objects"``: the planning models' primitive approximation,
    ``sfx.bowls.objects.make_object(name)`` (its ``sim_shapes``, ``mass``, ``inertia``).
    """
    known = (*_facts.OBJECTS, *_facts.TORI)
    if name not in known:
        raise UnknownName("object", name, known)
    if source not in ("dynamics", "objects"):
        raise InvalidConfig("source", source, "'dynamics' or 'objects'")
    if source == "objects":
        from sfx.bowls.objects import make_object

        o = make_object(name)
        inertia = np.asarray(o.inertia, float)
        if inertia.shape == (3,):
            inertia = np.diag(inertia)
        return ObjectModel(name, tuple(o.sim_shapes), float(o.mass), inertia,
                           eroded=False, source="sfx.bowls.objects")
    return _built(name)


def object_shapes(name: str) -> tuple[list[Shape], float, np.ndarray]:
    """``(shapes, mass, inertia)`` of :func:`object_model`: the shapes about the centre
    of mass (body frame, m), the mass (kg) and the inertia tensor (3, 3; kg m^2)."""
    m = object_model(name)
    return list(m.shapes), m.mass, m.inertia.copy()


# ----------------------------------------------------------------------------- URDF


def _origin(pose: Pose, rot: Rotation | None = None) -> str:
    r = Rotation.from_quat(pose.quat)
    pos = np.asarray(pose.pos)
    if rot is not None:
        pos, r = rot.apply(pos), rot * r
    rpy = r.as_euler("xyz")
    return (f'<origin xyz="{pos[0]:.10f} {pos[1]:.10f} {pos[2]:.10f}" '
            f'rpy="{rpy[0]:.12f} {rpy[1]:.12f} {rpy[2]:.12f}"/>')


def _inertial_xml(mass: float, com: np.ndarray, inertia: np.ndarray) -> str:
    i = inertia
    return (f'<inertial><origin xyz="{com[0]:.10f} {com[1]:.10f} {com[2]:.10f}"/>'
            f'<mass value="{mass:.10g}"/><inertia ixx="{i[0, 0]:.10g}" ixy="{i[0, 1]:.10g}" '
            f'ixz="{i[0, 2]:.10g}" iyy="{i[1, 1]:.10g}" iyz="{i[1, 2]:.10g}" '
            f'izz="{i[2, 2]:.10g}"/></inertial>')


def _shape_xml(s: Shape, rot: Rotation | None, mesh_file: str | None = None) -> str:
    o = _origin(s.pose, rot)
    if isinstance(s, Sphere):
        g = f'<sphere radius="{s.radius:.10g}"/>'
    elif isinstance(s, Capsule):
        g = f'<capsule radius="{s.radius:.10g}" length="{s.length:.10g}"/>'
    elif isinstance(s, Cylinder):
        g = f'<cylinder radius="{s.radius:.10g}" length="{s.length:.10g}"/>'
    elif isinstance(s, Box):
        h = s.half_extents
        g = f'<box size="{2 * h[0]:.10g} {2 * h[1]:.10g} {2 * h[2]:.10g}"/>'
    else:
        g = f'<mesh filename="{mesh_file}"/>'
    return f"<collision>{o}<geometry>{g}</geometry></collision>"


@dataclass(frozen=True, eq=False)
class BowlModel:
    """A bowl for the simulation, in the bowl frame.

    Attributes
    ----------
    name : ``S``, ``M`` or ``L``.
    pieces : convex pieces (corner points, m), eroded by ``margin``: the shell's
        (:func:`shell_pieces`) and the handle's plate and blocks (and the gripper box if
        ``gripper``).
    mass : kg, of the exact pieces at ``bowl_density``; ``com`` (m) and ``inertia``
        (3, 3; kg m^2, about the centre of mass, bowl axes) likewise.
    margin : m, the collision margin to set on the body; ``deviation`` (m): the bound of
        :func:`shell_deviation`.
    """

    name: str
    pieces: tuple[np.ndarray, ...]
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    margin: float
    deviation: float
    gripper: bool


@cache
def _bowl_model(name: str, n_azimuth: int, profile_tol: float, margin: float,
                density: float, gripper: bool) -> BowlModel:
    exact = shell_pieces(name, n_azimuth, profile_tol, margin)
    n_sec = len(exact) // n_azimuth
    # every sector is the first one turned about the axis: erode the first (beside its
    # two neighbours, which decide its shared faces), then turn it
    near = [exact[s * n_azimuth + j] for s in range(n_sec) for j in (0, 1, n_azimuth - 1)]
    first = erode_pieces(near, margin, which=list(range(0, len(near), 3)))
    eroded = [Rotation.from_rotvec([0.0, 0.0, 2 * math.pi * j / n_azimuth]).apply(first[s])
              for s in range(n_sec) for j in range(n_azimuth)]
    boxes = handle_boxes(_facts.load().bowls[name])[: None if gripper else -1]
    corners = [b.pose.apply(np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
                            * np.asarray(b.half_extents)) for b in boxes]
    floor = exact[: 2 * n_azimuth]  # the plate stands on the first sections
    eroded += erode_pieces([*corners, *floor], margin, which=list(range(len(corners))))
    vol, com, second = mass_properties(exact)
    first_moment = vol * com
    moment = second + vol * np.outer(com, com)  # about the origin, m^5
    for b in boxes:  # the plate's overlap with the lowest block is counted twice
        h = np.asarray(b.half_extents)
        v, c = 8 * float(h.prod()), np.asarray(b.pose.pos)
        vol += v
        first_moment += v * c
        moment += v * (np.diag(h * h) / 3.0 + np.outer(c, c))
    com = first_moment / vol
    moment = (moment - vol * np.outer(com, com)) * density
    inertia = np.trace(moment) * np.eye(3) - moment
    return BowlModel(name, tuple(eroded), density * vol, com, inertia, margin,
                     shell_deviation(name, n_azimuth, profile_tol, margin), gripper)


def bowl_model(bowl: str, cfg: SimConfig, gripper: bool = True) -> BowlModel:
    """The bowl ``bowl`` at the decomposition, margin and density of ``cfg`` (cached)."""
    if bowl not in _facts.BOWLS:
        raise UnknownName("bowl", bowl, _facts.BOWLS)
    return _bowl_model(bowl, cfg.n_azimuth, float(cfg.profile_tol), float(cfg.bowl_margin),
                       float(cfg.bowl_density), bool(gripper))


def bowl_body(client: Any, model: BowlModel, directory: Path, mass: float = 0.0,
              pose7: np.ndarray | None = None) -> int:
    """A pybullet rigid body (maximal coordinates) of the bowl, its frame at ``pose7``
    (world; default identity): one compound of the pieces' hulls (a multi-object OBJ
    written into ``directory``) with the bowl's margin, contact coefficients friction 1,
    rolling and spinning 0, restitution 1 (see :class:`SimConfig`). ``mass`` 0: static;
    otherwise dynamic with that mass (kg)."""
    obj = write_obj(list(model.pieces), Path(directory) / f"bowl_{model.name}.obj")
    pose7 = np.array([0, 0, 0, 0, 0, 0, 1.0]) if pose7 is None else np.asarray(pose7, float)
    with quiet_fds():
        col = client.createCollisionShape(pb.GEOM_MESH, fileName=str(obj))
        # changeDynamics(collisionMargin) reaches the hulls of a compound only through a
        # multibody (pybullet 3.2 ignores it for maximal-coordinate bodies): set it on the
        # shared shape through a static multibody that collides with nothing (removing it
        # would free the shape; tested: the probes of the surface)
        holder = client.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=col,
                                        basePosition=[0.0, 0.0, -100.0])
        client.setCollisionFilterGroupMask(holder, -1, 0, 0)
        client.changeDynamics(holder, -1, collisionMargin=model.margin)
        body = client.createMultiBody(baseMass=mass, baseCollisionShapeIndex=col,
                                      basePosition=pose7[:3].tolist(),
                                      baseOrientation=pose7[3:].tolist(),
                                      baseInertialFramePosition=model.com.tolist(),
                                      useMaximalCoordinates=True)
    # (pybullet estimates the inertia of a compound from its bounding box; setting
    # localInertiaDiagonal on a maximal-coordinate body makes its mass NaN in pybullet 3.2.
    # The driven bowl is reset every step, so its inertia does not matter.)
    client.changeDynamics(body, -1, lateralFriction=1.0, rollingFriction=0.0,
                          spinningFriction=0.0, restitution=1.0)
    return body


def object_urdf(model: ObjectModel, directory: Path) -> tuple[Path, Rotation]:
    """A URDF of the object whose link frame is its principal frame (origin at the centre
    of mass): the file and the rotation ``R`` from that frame to the body frame (a body
    pose ``(p, q)`` is the link pose ``(p, q R)``)."""
    moments, rot = model.principal()
    inv = rot.inv()
    directory = Path(directory)
    meshes = [s for s in model.shapes if isinstance(s, Mesh)]
    prims = [s for s in model.shapes if not isinstance(s, Mesh)]
    cols = [_shape_xml(s, inv) for s in prims]
    if meshes:
        pts = [s.pose.apply(s.vertices) for s in meshes]
        if not model.eroded:
            pts = [erode_pieces([p], HULL_MARGIN)[0] for p in pts]
        pts = [inv.apply(p) for p in pts]
        obj = write_obj(pts, directory / f"{model.name}.obj")
        cols.append(f'<collision><geometry><mesh filename="{obj}"/></geometry></collision>')
    xml = (f'<?xml version="1.0"?><robot name="{model.name}"><link name="body">'
           + _inertial_xml(model.mass, np.zeros(3), np.diag(moments)) + "".join(cols)
           + "</link></robot>")
    path = directory / f"{model.name}.urdf"
    path.write_text(xml, encoding="ascii")
    return path, rot


# ----------------------------------------------------------------------------- worlds


URDF_FLAGS = pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_IMPLICIT_CYLINDER
"""Inertias as written (not pybullet's box estimates); cylinders exact, not tessellated."""


class SimWorld:
    """A private pybullet client (DIRECT) with a temporary folder for generated files."""

    def __init__(self, cfg: SimConfig) -> None:
        self.cfg = cfg
        with quiet_fds():
            self.client = BulletClient(connection_mode=pb.DIRECT)
        self._tmp = tempfile.TemporaryDirectory(prefix="sfx-dyn-")
        self.dir = Path(self._tmp.name)
        c = self.client
        c.setGravity(0.0, 0.0, -cfg.gravity)
        c.setPhysicsEngineParameter(fixedTimeStep=cfg.time_step,
                                    numSolverIterations=cfg.solver_iterations,
                                    enableConeFriction=int(cfg.cone_friction),
                                    deterministicOverlappingPairs=1)
        self.object: int | None = None
        self.model: ObjectModel | None = None
        self._rot = Rotation.identity()
        self.steps = 0

    def close(self) -> None:
        if self._tmp is not None:
            with quiet_fds():
                self.client.disconnect()
            self._tmp.cleanup()
            self._tmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def load(self, urdf: Path, maximal: bool = True, **kw: Any) -> int:
        """Load a URDF; ``maximal``: as a rigid body in maximal coordinates (contacts
        between rigid bodies are solved several times faster than with multibody links)."""
        with quiet_fds():
            return self.client.loadURDF(str(urdf), flags=URDF_FLAGS,
                                        useMaximalCoordinates=maximal, **kw)

    def frame_pose(self, body: int, com: np.ndarray) -> np.ndarray:
        """World pose of a rigid body's URDF link frame, its centre of mass at ``com``
        (link frame, inertial axes parallel to the link's): pybullet reports the pose of
        the centre of mass (and getDynamicsInfo's inertial frame of maximal-coordinate
        bodies is unreliable, so the offset is passed in)."""
        p, q = self.client.getBasePositionAndOrientation(body)
        return np.r_[np.asarray(p) - Rotation.from_quat(q).apply(com), q]

    def add_object(self, model: ObjectModel, pose7: np.ndarray) -> int:
        """The dynamic object at world pose ``pose7`` (body frame)."""
        path, self._rot = object_urdf(model, self.dir)
        p, q = self._link_pose(pose7)
        body = self.load(path, basePosition=p, baseOrientation=q)
        cfg = self.cfg
        self.client.changeDynamics(body, -1, lateralFriction=cfg.friction,
                                   rollingFriction=cfg.rolling_friction,
                                   spinningFriction=cfg.spinning_friction,
                                   restitution=cfg.restitution, linearDamping=cfg.linear_damping,
                                   angularDamping=cfg.angular_damping,
                                   activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING)
        self.object, self.model = body, model
        return body

    def _link_pose(self, pose7: np.ndarray) -> tuple[list[float], list[float]]:
        q = Rotation.from_quat(pose7[3:]) * self._rot
        return list(map(float, pose7[:3])), q.as_quat().tolist()

    def object_pose(self) -> np.ndarray:
        """World pose ``[x, y, z, qx, qy, qz, qw]`` of the object's body frame."""
        p, q = self.client.getBasePositionAndOrientation(self.object)
        q = (Rotation.from_quat(q) * self._rot.inv()).as_quat()
        return np.r_[p, q]

    def set_object_pose(self, pose7: np.ndarray) -> None:
        p, q = self._link_pose(pose7)
        self.client.resetBasePositionAndOrientation(self.object, p, q)
        self.client.resetBaseVelocity(self.object, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])

    def min_distance(self, other: int, reach: float = 0.01) -> float:
        """Signed closest distance (m) of the object to body ``other`` (``reach`` if
        farther): negative is penetration."""
        pts = self.client.getClosestPoints(self.object, other, reach)
        return min((p[8] for p in pts), default=reach)

    def free(self, other: int, pose7: np.ndarray, axis: np.ndarray, field: str) -> np.ndarray:
        """Put the object at ``pose7`` moved by the least translation found that frees it
        of body ``other``, plus the clearance, and return that translation (m, world).

        First a lift along ``axis`` (bisection to 1e-7 m); if no lift up to
        ``sim.lift_max`` frees it (a penetration of a vertical face), pushes along the
        deepest contact's normal, repeated, from the original pose. Either must stay within
        ``sim.lift_max``, else :class:`StartInCollision` names ``field``.
        """
        cfg = self.cfg
        axis = np.asarray(axis, float)

        def dist(move: np.ndarray) -> float:
            self.set_object_pose(np.r_[pose7[:3] + move, pose7[3:]])
            return self.min_distance(other)

        if dist(np.zeros(3)) >= 0.0:
            return np.zeros(3)
        if dist(cfg.lift_max * axis) >= 0.0:
            lo, hi = 0.0, cfg.lift_max
            while hi - lo > 1e-7:
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if dist(mid * axis) < 0.0 else (lo, mid)
            move = (hi + cfg.clearance) * axis
            dist(move)
            return move
        move = np.zeros(3)
        for _ in range(100):
            self.set_object_pose(np.r_[pose7[:3] + move, pose7[3:]])
            pts = [p for p in self.client.getClosestPoints(self.object, other, 0.0) if p[8] < 0.0]
            if not pts:
                break
            deep = min(pts, key=lambda p: p[8])
            move = move + (cfg.clearance - deep[8]) * np.asarray(deep[7])  # normal: other -> object
            if np.linalg.norm(move) > cfg.lift_max:
                break
        if np.linalg.norm(move) > cfg.lift_max or dist(move) < 0.0:
            raise StartInCollision(
                pose7.round(6).tolist(),
                f"{field} still penetrates the bowl after a lift of sim.lift_max = "
                f"{cfg.lift_max} m along the bowl axis, and pushes along the contact normals "
                f"do not free it within that distance")
        return move


class StaticBowl(SimWorld):
    """A static bowl at the world origin (identity pose) and, once added, an object."""

    def __init__(self, bowl: str, cfg: SimConfig, gripper: bool = True) -> None:
        super().__init__(cfg)
        if bowl not in _facts.BOWLS:
            raise UnknownName("bowl", bowl, _facts.BOWLS)
        self.name = bowl
        self.bowl_model = bowl_model(bowl, cfg, gripper)
        self.bowl_com = self.bowl_model.com
        self.bowl = bowl_body(self.client, self.bowl_model, self.dir)

    def step_until_rest(self) -> tuple[int, bool]:
        """Step until the object rests (see :class:`SimConfig`) or the time cap: the
        steps taken and whether it rested."""
        cfg, c = self.cfg, self.client
        need = max(1, math.ceil(cfg.settle_hold_s / cfg.time_step))
        n_max = math.ceil(cfg.settle_max_s / cfg.time_step)
        calm = steps = 0
        while steps < n_max and calm < need:
            c.stepSimulation()
            steps += 1
            v, w = c.getBaseVelocity(self.object)
            ok = math.hypot(*v) < cfg.settle_speed and math.hypot(*w) < cfg.settle_spin
            calm = calm + 1 if ok else 0
        self.steps += steps
        return steps, calm >= need


@dataclass(frozen=True)
class SettleRecord:
    """How an object came to rest (:func:`settle`).

    Attributes
    ----------
    obj, bowl : names.
    time_s : simulated time to rest or to the cap (s); ``steps`` the steps taken.
    settled : whether speed and spin stayed under the thresholds for ``settle_hold_s``.
    lift : m, length of the translation that freed the start pose (0 if it was free;
        see :meth:`SimWorld.free`).
    moved : m, distance of the resting centre of mass from the start pose's.
    turned : rad, rotation angle from the start orientation to the resting one.
    start, rest : the start and resting poses ``[x, y, z, qx, qy, qz, qw]`` (bowl frame).
    wall_s : s, wall time of the simulation.
    """

    obj: str
    bowl: str
    time_s: float
    steps: int
    settled: bool
    lift: float
    moved: float
    turned: float
    start: list[float]
    rest: list[float]
    wall_s: float
    config: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return asdict(self)


def settle(obj: str, bowl: str, pose7: np.ndarray | None, cfg: SimConfig) -> tuple[np.ndarray, SettleRecord]:
    """Release object ``obj`` at rest from ``pose7`` (bowl frame; None: the authors'
    start pose) in the static bowl ``bowl`` and simulate until it rests.

    A start pose that penetrates the bowl is first lifted along the bowl axis by the
    least amount that frees it (at most ``cfg.lift_max``). Returns the resting pose
    ``[x, y, z, qx, qy, qz, qw]`` and a :class:`SettleRecord`.
    """
    check_point(obj, bowl)
    start = (_facts.load().poses[(obj, bowl)].pose7() if pose7 is None
             else np.asarray(pose7, float).copy())
    t0 = time.perf_counter()
    with StaticBowl(bowl, cfg) as w:
        w.add_object(object_model(obj), start)
        lift = float(np.linalg.norm(w.free(w.bowl, start, np.array([0.0, 0.0, 1.0]),
                                           f"the start pose of {obj} in bowl {bowl}")))
        steps, ok = w.step_until_rest()
        rest = w.object_pose()
    turned = (Rotation.from_quat(rest[3:]) * Rotation.from_quat(start[3:]).inv()).magnitude()
    rec = SettleRecord(obj, bowl, steps * cfg.time_step, steps, ok, lift,
                       float(np.linalg.norm(rest[:3] - start[:3])), float(turned),
                       start.tolist(), rest.tolist(), time.perf_counter() - t0, asdict(cfg))
    log.info("settled %s in %s: %s after %.2f s, moved %.4f m, turned %.3f rad", obj, bowl,
             "at rest" if ok else "NOT at rest", rec.time_s, rec.moved, rec.turned)
    return rest, rec


def settle_all(cfg: SimConfig) -> dict[tuple[str, str], tuple[np.ndarray, SettleRecord]]:
    """The ``settled`` frame set: every one of the 16 points' start poses settled
    (:func:`settle`), objects in S, M, L, then the tori in S."""
    points = [(o, b) for o in _facts.OBJECTS for b in _facts.BOWLS] + [(t, "S") for t in _facts.TORI]
    return {(o, b): settle(o, b, None, cfg) for o, b in points}
