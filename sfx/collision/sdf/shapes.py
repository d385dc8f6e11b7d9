"""What the exact backend tests: the object's pieces and the obstacles, as kernel rows.

The object is a union of pieces in its body frame (origin at the centre of mass):

* :class:`Ball`, :class:`TaperedSegment` (the union of balls of linearly varying radius
  along a segment: a sphere, a capsule, a round cone);
* :class:`SolidCylinder`: a ball-swept core along the axis (where ``length > 2 r``) and
  two solid end zones;
* :class:`TorusSector`: a torus with a sector removed by two radial planes through its
  axis (flat cut faces): balls of the tube radius swept along the centre arc where they
  stay between the cut planes, and two solid end zones at the cuts.

Obstacles: :class:`Revolution` (the solid of revolution of a closed polygon in the
half-plane ``(r, z), r >= 0``, a bowl's shell) and boxes (:class:`sfx.geometry.Box`).
:func:`piece_rows` and :func:`obstacle_rows` turn them into the arrays the compiled
kernels read (:mod:`sfx.collision.sdf.cells`, :mod:`sfx.collision.sdf.distance`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sfx.collision.sdf.distance import edge_grid
from sfx.errors import InvalidConfig
from sfx.geometry import Box, Pose

__all__ = ["ARC", "ARC_STEP", "BOX", "CHUNK", "CHUNK_EDGES", "CYL", "EDGE", "GRID_CELL",
           "GRID_MARGIN", "REV", "ROW", "SEG", "SHELL", "TEND", "TOR", "Ball", "Piece",
           "Revolution", "SolidCylinder", "TaperedSegment", "TorusSector", "edge_rows",
           "obstacle_rows", "piece_feature", "piece_rows", "transformed"]

SEG, ARC, CYL, TOR, REV, TEND = range(6)
"""Row types: tapered swept ball, ball swept along an arc, solid cylinder zone, solid
torus zone (both for clearances), and the boundary surfaces of those zones (for the
collision test): a surface of revolution of a profile polyline (a cylinder zone's side
and end discs), a torus end zone's cut disc and tube."""
ROW, SHELL, EDGE, CHUNK, BOX = 32, 24, 11, 6, 17
"""Widths of the kernel's rows (see :func:`piece_rows` and :func:`obstacle_rows`)."""
CHUNK_EDGES = 6
"""Polygon edges per chunk (a chunk's bounding rectangle prunes its edges)."""
ARC_STEP = math.pi / 6
"""Longest sub-arc of a swept-arc row (rad): keeps its bounding ball tight."""



def _vec3(owner: str, name: str, v: object) -> tuple[float, float, float]:
    try:
        a = np.asarray(v, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidConfig(f"{owner}.{name}", v, "3 finite numbers (m)") from None
    if a.size != 3 or not np.all(np.isfinite(a)):
        raise InvalidConfig(f"{owner}.{name}", v, "3 finite numbers (m)")
    return float(a[0]), float(a[1]), float(a[2])


def _length(owner: str, name: str, v: object, zero: bool = False) -> float:
    try:
        x = float(v)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        x = math.nan
    if not (math.isfinite(x) and (x >= 0.0 if zero else x > 0.0)):
        raise InvalidConfig(f"{owner}.{name}", v,
                            f"a finite length {'>= 0' if zero else '> 0'} (m)")
    return x


# ----------------------------------------------------------------------------- pieces


@dataclass(frozen=True)
class Ball:
    """Solid ball: ``centre`` (m, body frame) and ``radius`` (m)."""

    centre: tuple[float, float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", _vec3("Ball", "centre", self.centre))
        object.__setattr__(self, "radius", _length("Ball", "radius", self.radius))


@dataclass(frozen=True)
class TaperedSegment:
    """Union of the balls centred on the segment ``a``-``b`` (m) whose radius varies
    linearly from ``ra`` to ``rb`` (m): a round cone (a capsule when equal)."""

    a: tuple[float, float, float]
    b: tuple[float, float, float]
    ra: float
    rb: float

    def __post_init__(self) -> None:
        for n in ("a", "b"):
            object.__setattr__(self, n, _vec3("TaperedSegment", n, getattr(self, n)))
        for n in ("ra", "rb"):
            object.__setattr__(self, n, _length("TaperedSegment", n, getattr(self, n), True))
        if max(self.ra, self.rb) <= 0.0:
            raise InvalidConfig("TaperedSegment.ra", (self.ra, self.rb), "a radius > 0")


@dataclass(frozen=True)
class SolidCylinder:
    """Solid cylinder of ``radius`` and ``length`` (m) along the local z axis, centred at
    ``pose.pos``."""

    radius: float
    length: float
    pose: Pose = field(default_factory=Pose, kw_only=True)

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _length("SolidCylinder", "radius", self.radius))
        object.__setattr__(self, "length", _length("SolidCylinder", "length", self.length))


@dataclass(frozen=True)
class TorusSector:
    """Solid torus (centre-circle radius ``major``, tube radius ``minor``, m) about the
    local z axis, kept between the azimuths ``phi0`` and ``phi1`` (rad, from local x):
    the rest is cut away by the two radial half-planes there (flat cut faces). A full
    ring has ``phi1 - phi0 = 2 pi``."""

    major: float
    minor: float
    phi0: float
    phi1: float
    pose: Pose = field(default_factory=Pose, kw_only=True)

    def __post_init__(self) -> None:
        object.__setattr__(self, "major", _length("TorusSector", "major", self.major))
        object.__setattr__(self, "minor", _length("TorusSector", "minor", self.minor))
        if self.minor >= self.major:
            raise InvalidConfig("TorusSector.minor", self.minor,
                                f"a tube radius < the centre-circle radius {self.major}")
        span = float(self.phi1) - float(self.phi0)
        if not (math.isfinite(span) and 0.0 < span <= 2 * math.pi + 1e-12):
            raise InvalidConfig("TorusSector.phi1", self.phi1,
                                f"phi0 = {self.phi0} < phi1 <= phi0 + 2 pi (rad)")


Piece = Ball | TaperedSegment | SolidCylinder | TorusSector


def transformed(piece: Piece, pose: Pose) -> Piece:
    """``piece`` expressed through ``pose`` (a piece in frame F, F at ``pose``)."""
    if isinstance(piece, Ball):
        return Ball(tuple(pose.apply(np.asarray(piece.centre))), piece.radius)
    if isinstance(piece, TaperedSegment):
        a, b = pose.apply(np.array([piece.a, piece.b]))
        return TaperedSegment(tuple(a), tuple(b), piece.ra, piece.rb)
    if isinstance(piece, SolidCylinder):
        return SolidCylinder(piece.radius, piece.length, pose=pose.compose(piece.pose))
    return TorusSector(piece.major, piece.minor, piece.phi0, piece.phi1,
                       pose=pose.compose(piece.pose))


def piece_feature(piece: Piece) -> float:
    """Smallest thickness of a piece (m): twice its smallest radius, a cylinder's length."""
    if isinstance(piece, Ball):
        return 2.0 * piece.radius
    if isinstance(piece, TaperedSegment):
        return 2.0 * min(r for r in (piece.ra, piece.rb) if r > 0)
    if isinstance(piece, SolidCylinder):
        return min(2.0 * piece.radius, piece.length)
    return 2.0 * piece.minor


def _rotation(q: Sequence[float]) -> np.ndarray:
    x, y, z, w = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def _framed(typ: int, pose: Pose, p13: Sequence[float], centre: np.ndarray,
            radius: float) -> np.ndarray:
    row = np.zeros(ROW)
    row[0] = typ
    row[1:4] = pose.pos
    row[4:13] = _rotation(pose.quat).ravel()
    row[13:17] = p13
    row[17:20] = centre
    row[20] = radius
    return row


def piece_rows(pieces: Sequence[Piece], surfaces: bool = False) -> np.ndarray:
    """The kernel rows (n, :data:`ROW`) of ``pieces``, body frame.

    ``surfaces=False``: solid rows (for :func:`clearance_one`, :func:`contains_points`);
    ``True``: the cylinders' and torus ends' solid zones are replaced by their boundary
    surfaces (for :func:`hits_one`; faces inside the swept-ball cores are left out).

    Columns: 0 type; SEG: 1-3 a, 4-6 b, 7 ra, 8 rb, 9 |b - a|, 10 |rb - ra|; the other
    types: 1-3 origin, 4-12 rotation (row-major, local axes as columns), 13-16 parameters
    (CYL ``s0, s1, t0, t1``; ARC, TOR ``R, a, phi0, phi1``; TEND ``R, a, phi_cut, side``
    with side +1 when the material lies at larger azimuths, and 21 the zone's azimuth
    span); 17-19 bounding-ball centre, 20 its radius; REV: 22-29 up to four profile
    vertices ``(s, t)`` (polar radius, axial), 30 their number, 31 the profile's length.
    """
    rows: list[np.ndarray] = []

    def seg(a: np.ndarray, b: np.ndarray, ra: float, rb: float) -> None:
        row = np.zeros(ROW)
        row[0], row[1:4], row[4:7], row[7], row[8] = SEG, a, b, ra, rb
        row[9], row[10] = float(np.linalg.norm(b - a)), abs(rb - ra)
        row[17:20], row[20] = 0.5 * (a + b), 0.5 * row[9] + max(ra, rb)
        rows.append(row)

    def cylinder_zone(p: SolidCylinder, t0: float, t1: float,
                      profile: list[tuple[float, float]]) -> None:
        r = p.radius
        mid = p.pose.apply(np.array([0.0, 0.0, 0.5 * (t0 + t1)]))
        radius = math.hypot(r, 0.5 * (t1 - t0))
        if not surfaces:
            rows.append(_framed(CYL, p.pose, (0.0, r, t0, t1), mid, radius))
            return
        row = _framed(REV, p.pose, (0.0, 0.0, 0.0, 0.0), mid, radius)
        prof = np.asarray(profile, float)
        row[22:22 + prof.size] = prof.ravel()
        row[30] = len(prof)
        row[31] = float(np.linalg.norm(np.diff(prof, axis=0), axis=1).sum())
        rows.append(row)

    def torus_zone(p: TorusSector, lo: float, hi: float, typ: int) -> None:
        big, a = p.major, p.minor
        n = max(1, math.ceil((hi - lo) / ARC_STEP - 1e-9))
        for k in range(n):
            g0, g1 = lo + (hi - lo) * k / n, lo + (hi - lo) * (k + 1) / n
            gm, hw = 0.5 * (g0 + g1), 0.5 * (g1 - g0)
            c = p.pose.apply(np.array([big * math.cos(gm), big * math.sin(gm), 0.0]))
            rows.append(_framed(typ, p.pose, (big, a, g0, g1), c,
                                a + 2.0 * big * math.sin(0.5 * hw)))

    def torus_end(p: TorusSector, cut: float, side: float, span: float) -> None:
        if not surfaces:
            lo, hi = sorted((cut, cut + side * span))
            torus_zone(p, lo, hi, TOR)
            return
        big, a = p.major, p.minor
        gm = cut + 0.5 * side * span
        c = p.pose.apply(np.array([big * math.cos(gm), big * math.sin(gm), 0.0]))
        row = _framed(TEND, p.pose, (big, a, cut, side), c,
                      a + 2.0 * big * math.sin(0.25 * span))
        row[21] = span
        rows.append(row)

    for p in pieces:
        if isinstance(p, Ball):
            c = np.asarray(p.centre)
            seg(c, c, p.radius, p.radius)
        elif isinstance(p, TaperedSegment):
            seg(np.asarray(p.a), np.asarray(p.b), p.ra, p.rb)
        elif isinstance(p, SolidCylinder):
            r, h = p.radius, 0.5 * p.length
            if h > r:  # balls of radius r along the axis stay inside for |t| <= h - r
                core = h - r
                a, b = p.pose.apply(np.array([[0.0, 0.0, -core], [0.0, 0.0, core]]))
                seg(a, b, r, r)
                cylinder_zone(p, core, h, [(r, core), (r, h), (0.0, h)])
                cylinder_zone(p, -h, -core, [(r, -core), (r, -h), (0.0, -h)])
            else:
                cylinder_zone(p, -h, h, [(0.0, -h), (r, -h), (r, h), (0.0, h)])
        elif isinstance(p, TorusSector):
            f0, f1 = float(p.phi0), float(p.phi1)
            beta = math.asin(p.minor / p.major)  # a ball at f0 + beta touches the cut plane
            if f1 - f0 >= 2 * math.pi - 1e-12:
                torus_zone(p, f0, f0 + 2 * math.pi, ARC)
            elif f1 - f0 > 2 * beta:
                torus_zone(p, f0 + beta, f1 - beta, ARC)
                torus_end(p, f0, 1.0, beta)
                torus_end(p, f1, -1.0, beta)
            else:
                torus_end(p, f0, 1.0, 0.5 * (f1 - f0))
                torus_end(p, f1, -1.0, 0.5 * (f1 - f0))
        else:
            raise InvalidConfig("pieces", type(p).__name__,
                                "Ball, TaperedSegment, SolidCylinder or TorusSector")
    return np.array(rows).reshape(-1, ROW)


# ----------------------------------------------------------------------------- obstacles


@dataclass(frozen=True, eq=False)
class Revolution:
    """Solid of revolution about the local z axis of ``polygon`` (k, 2) in ``(r, z)``
    (m): closed, simple, ``r >= 0``, first and last vertex on the axis (``r = 0``; the
    closing edge between them lies on the axis and is not part of the boundary). Either
    orientation; stored counter-clockwise."""

    polygon: np.ndarray
    pose: Pose = field(default_factory=Pose, kw_only=True)

    def __post_init__(self) -> None:
        p = np.array(self.polygon, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3 or not np.all(np.isfinite(p)):
            raise InvalidConfig("Revolution.polygon", f"shape {p.shape}",
                                "a finite (k, 2) array of (r, z) with k >= 3 (m)")
        if np.any(p[:, 0] < 0.0) or p[0, 0] != 0.0 or p[-1, 0] != 0.0:
            raise InvalidConfig("Revolution.polygon", p[[0, -1]].tolist(),
                                "r >= 0 everywhere, first and last vertex on the axis (r = 0)")
        seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
        if np.any(seg <= 0.0):
            raise InvalidConfig("Revolution.polygon", int(np.argmin(seg)),
                                "distinct consecutive vertices")
        r, z = p[:, 0], p[:, 1]
        area = 0.5 * float(np.sum(r * np.roll(z, -1) - np.roll(r, -1) * z))
        if area < 0:
            p = p[::-1].copy()
        if _self_intersects(p):
            raise InvalidConfig("Revolution.polygon", "self-intersecting", "a simple polygon")
        p.setflags(write=False)
        object.__setattr__(self, "polygon", p)

    def thickness(self) -> float:
        """Smallest wall thickness (m): over the vertices and edge midpoints, the length of
        the chord along the inward normal to the opposite boundary."""
        e = edge_rows(self.polygon)
        a, d = e[:, 0:2], e[:, 2:4]
        starts = np.vstack([a, a + 0.5 * d])
        normals = np.vstack([e[:, 7:9], e[:, 5:7]])
        own = np.concatenate([np.arange(len(e)), np.arange(len(e))])
        best = math.inf
        for q, n, i in zip(starts, normals, own, strict=True):
            u = -n / np.linalg.norm(n)
            for j in range(len(e)):
                if j in (i - 1, i, i + 1):
                    continue
                # q + s u = a_j + t d_j
                m = np.array([[u[0], -d[j, 0]], [u[1], -d[j, 1]]])
                det = np.linalg.det(m)
                if abs(det) < 1e-18:
                    continue
                s, t = np.linalg.solve(m, a[j] - q)
                if s > 1e-9 and -1e-12 <= t <= 1 + 1e-12:
                    best = min(best, float(s))
        return best


def _self_intersects(p: np.ndarray) -> bool:
    n = len(p)
    segs = [(p[i], p[(i + 1) % n]) for i in range(n)]

    def orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
        return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))

    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            a, b = segs[i]
            c, d = segs[j]
            if (orient(a, b, c) * orient(a, b, d) < 0) and (orient(c, d, a) * orient(c, d, b) < 0):
                return True
    return False


def edge_rows(poly: np.ndarray) -> np.ndarray:
    """Open-chain edge rows of a counter-clockwise polygon (closing edge excluded):
    ``a (2), d = b - a (2), 1 / |d|^2, outward unit normal (2), pseudo-normals of the
    start and end vertex (2 + 2)``; the axis vertices' pseudo-normals include the closing
    edge's normal (-1, 0)."""
    a, b = poly[:-1], poly[1:]
    d = b - a
    length = np.linalg.norm(d, axis=1)
    n = np.stack([d[:, 1], -d[:, 0]], 1) / length[:, None]
    prev = np.vstack([[-1.0, 0.0], n[:-1]])
    nxt = np.vstack([n[1:], [-1.0, 0.0]])
    pn0 = prev + n
    pn1 = n + nxt
    out = np.zeros((len(a), EDGE))
    out[:, 0:2], out[:, 2:4], out[:, 4] = a, d, 1.0 / length**2
    out[:, 5:7], out[:, 7:9], out[:, 9:11] = n, pn0, pn1
    return out


GRID_CELL = 1e-3
"""Cell of a shell's candidate-edge grid in (r, z) (m)."""
GRID_MARGIN = 0.05
"""The grid covers the polygon's box grown by this much (m); farther points use chunks."""


def obstacle_rows(solids: Sequence[Revolution], boxes: Sequence[Box]) -> tuple[Any, ...]:
    """Kernel arrays of the obstacles, ``(shells, edges, chunks, grid_ptr, grid_idx,
    boxes, refs)``:

    * shells (S, :data:`SHELL`): frame origin, rotation (row-major, local axes as
      columns), chunk range, bounding rectangle ``rho_max, z_min, z_max`` in (r, z),
      then the candidate grid: ``r0, z0, 1 / cell, nr, nz, first cell``;
    * edges (E, :data:`EDGE`) of :func:`edge_rows`; chunks (C, :data:`CHUNK`): bounding
      rectangle ``r_min, r_max, z_min, z_max`` and edge range of 6 consecutive edges;
    * grid_ptr, grid_idx (int64): for every grid cell, the edges that can be nearest to a
      point of it (an edge whose distance to the cell exceeds the smallest largest
      distance of any edge cannot be);
    * boxes (B, :data:`BOX`): centre, rotation (box axes as columns), half extents,
      bounding radius;
    * refs (K, 8): one point of each obstacle, its bounding-ball centre and radius (an
      obstacle inside the object is found through its point).
    """
    shells: list[np.ndarray] = []
    edges: list[np.ndarray] = []
    chunks: list[list[float]] = []
    ptrs: list[np.ndarray] = []
    idxs: list[np.ndarray] = []
    brows: list[np.ndarray] = []
    refs: list[np.ndarray] = []
    n_cells = 0
    n_edges = 0
    for s in solids:
        if not isinstance(s, Revolution):
            raise InvalidConfig("solids", type(s).__name__, "Revolution")
        e = edge_rows(s.polygon)
        c_first = len(chunks)
        for k in range(0, len(e), CHUNK_EDGES):
            part = e[k:k + CHUNK_EDGES]
            pts = np.vstack([part[:, 0:2], part[:, 0:2] + part[:, 2:4]])
            chunks.append([pts[:, 0].min(), pts[:, 0].max(), pts[:, 1].min(), pts[:, 1].max(),
                           n_edges + k, n_edges + k + len(part)])
        rot = _rotation(s.pose.quat)
        row = np.zeros(SHELL)
        rmax, zmin, zmax = s.polygon[:, 0].max(), s.polygon[:, 1].min(), s.polygon[:, 1].max()
        row[0:3], row[3:12] = s.pose.pos, rot.ravel()
        row[12], row[13], row[14], row[15], row[16] = c_first, len(chunks), rmax, zmin, zmax
        z0 = zmin - GRID_MARGIN
        nr = math.ceil((rmax + GRID_MARGIN) / GRID_CELL)
        nz = math.ceil((zmax - zmin + 2 * GRID_MARGIN) / GRID_CELL)
        row[17:23] = 0.0, z0, 1.0 / GRID_CELL, nr, nz, n_cells
        counts, idx = edge_grid(e, 0.0, z0, GRID_CELL, nr, nz)
        ptrs.append(np.cumsum(counts) - counts + sum(len(i) for i in idxs))
        idxs.append(idx + n_edges)
        n_cells += nr * nz
        shells.append(row)
        edges.append(e)
        n_edges += len(e)
        ref = np.zeros(8)
        ref[0:3] = s.pose.apply(np.array([s.polygon[0, 0], 0.0, s.polygon[0, 1]]))
        ref[3:6] = s.pose.apply(np.array([0.0, 0.0, 0.5 * (zmin + zmax)]))
        ref[6] = math.hypot(rmax, 0.5 * (zmax - zmin))
        refs.append(ref)
    for b in boxes:
        if not isinstance(b, Box):
            raise InvalidConfig("boxes", type(b).__name__, "sfx.geometry.Box")
        row = np.zeros(BOX)
        row[0:3], row[3:12] = b.pose.pos, _rotation(b.pose.quat).ravel()
        row[12:15], row[15] = b.half_extents, float(np.linalg.norm(b.half_extents))
        brows.append(row)
        ref = np.zeros(8)
        ref[0:3], ref[3:6], ref[6] = b.pose.pos, b.pose.pos, row[15]
        refs.append(ref)
    total = sum(len(i) for i in idxs)
    grid_ptr = np.concatenate(ptrs + [np.array([total])]).astype(np.int64) if ptrs else \
        np.zeros(1, dtype=np.int64)
    grid_idx = np.concatenate(idxs).astype(np.int64) if idxs else np.zeros(0, dtype=np.int64)
    return (np.array(shells).reshape(-1, SHELL),
            (np.vstack(edges) if edges else np.zeros((0, EDGE))),
            np.array(chunks, dtype=float).reshape(-1, CHUNK), grid_ptr, grid_idx,
            np.array(brows).reshape(-1, BOX), np.array(refs).reshape(-1, 8))


