"""The bowl as a body that can move in pybullet: convex pieces of its shell and handle.

pybullet's concave triangle meshes only collide when their body is static, so the shell
of revolution (:func:`sfx.bowls.geometry.shell_polygon`) is cut into convex pieces: its
cross-section into convex sections between *rungs* from inner-profile points along the
wall's normal to the outer surface, each section spanning as many profile segments as
keep its hull within ``profile_tol`` of the inner profile (:func:`shell_sections`), each
revolved over ``n_azimuth`` equal sectors as the convex hull of its corners
(:func:`shell_pieces`: 15 / 17 / 21 sections x 48 sectors for S / M / L by default). The
pieces share their faces. With the handle's plate and blocks (8-corner hulls) they go
into one multi-object OBJ file (:func:`sfx.bowls.hulls.write_obj`), which pybullet loads
as one compound of convex hulls (tested: a probe touches every piece); the bowl is a
rigid body in maximal coordinates (:func:`bowl_body`).

**Collision margins.** The bowl's hulls get ``bowl_margin`` = 0.2 mm (the lip's bead is
thinner than 2 mm), eroded from their outer faces (:func:`sfx.bowls.hulls.erode_pieces`).

**Largest deviation from the exact surface** (:func:`shell_deviation`, measured by probes
in the tests): the sectors' corners sit at :func:`mean_radius_factor` times the profile's
radius so that their chords straddle the circles, within
``+-r (1 - cos(pi/n)) / (1 + cos(pi/n))`` (0.09 mm at the rim of bowl L with 48 sectors,
0.21 mm with 32); merged sections fill the inner profile's concave chords by at most
``profile_tol``; the crest is rounded with the margin's radius; the profile itself is
piecewise linear between the measured points (< 0.02 mm, :mod:`sfx.bowls.geometry`).
Probed at every inner-profile point in every sector (middle and seam): within 0.09 /
0.11 / 0.08 mm for S / M / L with the defaults (bound 0.13 / 0.14 / 0.14) and 0.19 / 0.25
/ 0.21 mm with the quick profile's 32 sectors and 0.1 mm (bound 0.28 / 0.30 / 0.31); the
crest point itself lies 0.28 / 0.20 / 0.10 mm outside the rounded crest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from sfx.bowls import facts as _facts
from sfx.bowls.geometry import handle_boxes
from sfx.bowls.hulls import erode_pieces, mass_properties, write_obj
from sfx.collision.bodies import pb, quiet_fds
from sfx.errors import UnknownName

__all__ = ["BOWL_MARGIN", "BowlModel", "bowl_body", "bowl_model", "mean_radius_factor",
           "shell_deviation", "shell_pieces", "shell_sections"]

BOWL_MARGIN = 2e-4
"""m, the collision margin set on the bowl (``changeDynamics(collisionMargin=...)``) and
taken off its pieces: small, because the lip's bead is thinner than 2 mm."""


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


def bowl_model(bowl: str, n_azimuth: int = 48, profile_tol: float = 0.0,
               margin: float = BOWL_MARGIN, density: float = 1240.0,
               gripper: bool = True) -> BowlModel:
    """The bowl ``bowl`` as convex pieces (cached): ``n_azimuth`` sectors, sections within
    ``profile_tol`` (m) of the inner profile, hull ``margin`` (m), the mass at
    ``density`` (kg/m^3), the gripper box on top if ``gripper`` (see
    :class:`sfx.bowls.sim.SimConfig` for these settings)."""
    if bowl not in _facts.BOWLS:
        raise UnknownName("bowl", bowl, _facts.BOWLS)
    return _bowl_model(bowl, int(n_azimuth), float(profile_tol), float(margin),
                       float(density), bool(gripper))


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

