"""Exact compiled collision tests of rigid objects among solids with signed distances.

Obstacles are solids whose signed distance ``sd`` (m, negative inside) is exact:

* :class:`Revolution`: the solid of revolution of a closed polygon in the half-plane
  ``(r, z), r >= 0`` whose closing edge lies on the axis (a bowl's shell). For a point p,
  ``sd(p)`` is the signed 2D distance of ``(sqrt(px^2 + py^2), pz)`` to the polygon, the
  closing edge excluded from the boundary: the nearest point of a surface of revolution
  lies in p's own meridian half-plane, so this is the exact 3D distance. The sign comes
  from the nearest feature (edge side or vertex pseudo-normal; far points: a crossing
  count);
* boxes (:class:`sfx.geometry.Box`), any pose.

The obstacles' ``sd`` is the minimum over them: 1-Lipschitz and exact outside.

The object is a union of pieces in its body frame (origin at the centre of mass):

* :class:`Ball`, :class:`TaperedSegment` (the union of balls of linearly varying radius
  along a segment: a sphere, a capsule, a round cone);
* :class:`SolidCylinder`: a ball-swept core along the axis (where ``length > 2 r``) and
  two solid end zones;
* :class:`TorusSector`: a torus with a sector removed by two radial planes through its
  axis (flat cut faces): balls of the tube radius swept along the centre arc where they
  stay between the cut planes, and two solid end zones at the cuts.

Each piece is parametrised (segment and arc parameter; polar cylinder and torus
coordinates for the solid zones; arclength along a profile and azimuth for their boundary
surfaces) and its cells are bounded by balls: a cell with centre ``c`` carries an inner
radius ``r_in`` (the ball ``B(c, r_in)`` lies in the piece; 0 for solid and surface
cells, whose centre lies in the piece) and an outer radius ``r_out`` (``B(c, r_out)``
contains the cell). Branch and bound (certified because ``sd`` is 1-Lipschitz):

* ``sd(c) <= r_in``: collision (a point of the piece has ``sd <= 0``; contact counts);
* ``sd(c) > r_out``: the cell is free;
* otherwise split the cell, down to ``r_out - r_in < tolerance``: such an undecided cell
  is called a collision (the object is then within ``tolerance`` of an obstacle), as is a
  query that needs more than ``max_cells`` cells (counted in :attr:`SdfCollision.stats`).

The collision test (:func:`hits_one`) refines only boundaries: the swept balls whole,
and of each solid zone its boundary surface (a cylinder zone's side and end discs as one
surface of revolution of a profile polyline; a torus end zone's cut disc and tube as one
surface, so that cells span the edges where contacts happen). An object meets the
obstacles iff a boundary does, or it lies inside an obstacle (then the first cell's
centre does), or an obstacle lies inside it (a reference point of each obstacle whose
bounding ball fits in the object's is tested for containment). So "free" is always
certified, "collision" is certified up to ``tolerance`` (default 1e-6 m). The object's
bounding sphere and each row's bounding ball are tested first; the ball
``B(com, sd(com))`` is obstacle-free and clears every row inside it.

:meth:`SdfCollision.clearance` gives certified lower and upper bounds of ``min over the
object of sd`` (the distance to the obstacles; negative: the depth of the object's
deepest point inside them) by a best-first search over the same cells: the boundary
where the object is free (the distance has no minimum inside it), the solid zones where
it is not.

Swept balls and surfaces also get a bound through each shell's (r, z) plane (the exact
ranges of r^2 and z over the cell, :func:`_swept_bound`, :func:`_surface_bound`): a torus
or disc turning about the bowl's own axis projects to its section there, so a contact
all around the rim of a coaxial tube or disc is decided in a few hundred cells (the 3D
ball bound alone needed tens of thousands at 10 um).

Measured in the bowls (2 shared cores, loaded): flags agree with a brute-force oracle on
thousands of poses per object outside its 1 mm sampling band (``tests/test_sdf.py``);
per query 3-120 us at random poses in a bowl and 3-300 us within 2 mm of the authors'
start poses, where pybullet on a revolved concave mesh takes 0.5-4 ms and 0.04-4 ms;
0.3-0.8 us per cell.

Everything per configuration runs in one compiled call (numba, no Python per piece);
:func:`kernel` hands the per-configuration function and its arrays to compiled callers.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from sfx.errors import InvalidConfig
from sfx.geometry import Box, Pose

__all__ = ["Ball", "Piece", "Revolution", "SdfCollision", "SolidCylinder", "TaperedSegment",
           "TorusSector", "kernel", "least_lift", "least_shift", "least_translation",
           "piece_feature", "transformed"]

SEG, ARC, CYL, TOR, REV, TEND = range(6)
"""Row types: tapered swept ball, ball swept along an arc, solid cylinder zone, solid
torus zone (both for clearances), and the boundary surfaces of those zones (for the
collision test): a surface of revolution of a profile polyline (a cylinder zone's side
and end discs), a torus end zone's cut disc and tube."""
ROW, SHELL, EDGE, CHUNK, BOX = 32, 24, 11, 6, 17
"""Widths of the kernel's rows (see :func:`piece_rows` and :func:`obstacle_rows`)."""
CHUNK_EDGES = 6
"""Polygon edges per chunk (a chunk's bounding rectangle prunes its edges)."""
MAX_STACK = 256
"""Depth-first stack of cells per query (binary splits: far more than needed)."""
BIG = 1e9
HEAP = 1 << 19
"""Open cells of the best-first clearance search."""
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
            torus_zone(p, *sorted((cut, cut + side * span)), TOR)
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

    def orient(a, b, c) -> float:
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


def obstacle_rows(solids: Sequence[Revolution], boxes: Sequence[Box]) -> tuple:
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
    shells, edges, chunks, ptrs, idxs, brows, refs = [], [], [], [], [], [], []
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
        counts, idx = _edge_grid(e, 0.0, z0, GRID_CELL, nr, nz)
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


# ----------------------------------------------------------------------------- kernels
# Obstacle arrays everywhere below: sh, ed, ch, gp, gi, bx = the shells, edges, chunks,
# grid_ptr, grid_idx and boxes of obstacle_rows (passed one by one: numba increfs every
# array taken out of a tuple, which doubled the cost of a distance in a loop).


@njit(cache=True, inline="always")
def _edge_d2(ed, e, qr, qz):
    ax, az, dx, dz = ed[e, 0], ed[e, 1], ed[e, 2], ed[e, 3]
    t = min(max(((qr - ax) * dx + (qz - az) * dz) * ed[e, 4], 0.0), 1.0)
    ex, ez = ax + t * dx - qr, az + t * dz - qz
    return ex * ex + ez * ez, t


@njit(cache=True)
def _rect_edge_d(ed, e, r0, r1, z0, z1):
    """Distance between edge ``e`` and the rectangle ``[r0, r1] x [z0, z1]``."""
    ax, az, dx, dz = ed[e, 0], ed[e, 1], ed[e, 2], ed[e, 3]
    lo, hi = 0.0, 1.0  # Liang-Barsky: does the segment meet the rectangle?
    meets = True
    for p, q in ((-dx, ax - r0), (dx, r1 - ax), (-dz, az - z0), (dz, z1 - az)):
        if p == 0.0:
            if q < 0.0:
                meets = False
        else:
            t = q / p
            if p < 0.0:
                lo = max(lo, t)
            else:
                hi = min(hi, t)
    if meets and lo <= hi:
        return 0.0
    best = np.inf
    for qr, qz in ((r0, z0), (r1, z0), (r0, z1), (r1, z1)):
        best = min(best, _edge_d2(ed, e, qr, qz)[0])
    for px, pz in ((ax, az), (ax + dx, az + dz)):
        ddr = max(r0 - px, 0.0, px - r1)
        ddz = max(z0 - pz, 0.0, pz - z1)
        best = min(best, ddr * ddr + ddz * ddz)
    return np.sqrt(best)


@njit(cache=True)
def _edge_grid(ed, r0, z0, cell, nr, nz):
    """Candidate nearest ed of every grid cell (see :func:`obstacle_rows`)."""
    ne = ed.shape[0]
    counts = np.zeros(nr * nz, dtype=np.int64)
    keep = np.zeros((nr * nz, ne), dtype=np.bool_)
    for iz in range(nz):
        for ir in range(nr):
            ra, za = r0 + ir * cell, z0 + iz * cell
            rb, zb = ra + cell, za + cell
            ub = np.inf
            for e in range(ne):
                far = 0.0
                for qr, qz in ((ra, za), (rb, za), (ra, zb), (rb, zb)):
                    far = max(far, _edge_d2(ed, e, qr, qz)[0])
                ub = min(ub, np.sqrt(far))
            k = iz * nr + ir
            for e in range(ne):
                if _rect_edge_d(ed, e, ra, rb, za, zb) <= ub * (1 + 1e-12) + 1e-15:
                    keep[k, e] = True
                    counts[k] += 1
    idx = np.empty(counts.sum(), dtype=np.int64)
    n = 0
    for k in range(nr * nz):
        for e in range(ne):
            if keep[k, e]:
                idx[n] = e
                n += 1
    return counts, idx


@njit(cache=True)
def _shell_far(qr, qz, k, sh, ed, ch, cap):
    """:func:`_shell_sd` off the grid: the nearest edge within ``cap`` through the chunks'
    rectangles, ``(edge, t, d^2)``; edge -1 and ``(-1 inside / +1 outside)`` in ``t`` by a
    crossing count (a ray toward +r) when no edge is that close."""
    best2, bi, bt = cap * cap, -1, 0.0
    c0, c1 = int(sh[k, 12]), int(sh[k, 13])
    first, first_lb = -1, np.inf
    for c in range(c0, c1):
        dr = max(ch[c, 0] - qr, 0.0, qr - ch[c, 1])
        dz = max(ch[c, 2] - qz, 0.0, qz - ch[c, 3])
        if dr * dr + dz * dz < first_lb:
            first, first_lb = c, dr * dr + dz * dz
    for pas in range(2):
        for c in range(c0, c1):
            if (pas == 0) != (c == first):
                continue
            dr = max(ch[c, 0] - qr, 0.0, qr - ch[c, 1])
            dz = max(ch[c, 2] - qz, 0.0, qz - ch[c, 3])
            if dr * dr + dz * dz >= best2:
                continue
            for e in range(int(ch[c, 4]), int(ch[c, 5])):
                d2, t = _edge_d2(ed, e, qr, qz)
                if d2 < best2:
                    best2, bi, bt = d2, e, t
    if bi >= 0:
        return bi, bt, best2
    inside = False
    for c in range(c0, c1):
        if ch[c, 2] > qz or ch[c, 3] < qz or ch[c, 1] <= qr:
            continue
        for e in range(int(ch[c, 4]), int(ch[c, 5])):
            az, bz = ed[e, 1], ed[e, 1] + ed[e, 3]
            if (az <= qz < bz) or (bz <= qz < az):
                if ed[e, 0] + (qz - az) / ed[e, 3] * ed[e, 2] > qr:
                    inside = not inside
    return -1, -1.0 if inside else 1.0, best2


@njit(cache=True, inline="always")
def _shell_sd(qr, qz, k, sh, ed, ch, gp, gi, cap):
    """Signed distance of ``(qr, qz)`` to shell ``k``'s polygon: exact on its grid or if
    below ``cap`` in magnitude; otherwise ``cap`` (outside) or ``-cap`` (inside)."""
    gr = (qr - sh[k, 17]) * sh[k, 19]
    gz = (qz - sh[k, 18]) * sh[k, 19]
    ir, iz, nr = int(gr), int(gz), int(sh[k, 20])
    if gr >= 0.0 and gz >= 0.0 and ir < nr and iz < int(sh[k, 21]):
        cell = int(sh[k, 22]) + iz * nr + ir
        best2, bi, bt = np.inf, -1, 0.0
        for j in range(gp[cell], gp[cell + 1]):
            d2, t = _edge_d2(ed, gi[j], qr, qz)
            if d2 < best2:
                best2, bi, bt = d2, gi[j], t
    else:
        bi, bt, best2 = _shell_far(qr, qz, k, sh, ed, ch, cap)
        if bi < 0:
            return bt * cap
    d = np.sqrt(best2)
    ax, az, dx, dz = ed[bi, 0], ed[bi, 1], ed[bi, 2], ed[bi, 3]
    if 0.0 < bt < 1.0:
        s = dx * (qz - az) - dz * (qr - ax)  # > 0: left of the edge, inside (CCW)
    elif bt <= 0.0:
        s = -((qr - ax) * ed[bi, 7] + (qz - az) * ed[bi, 8])
    else:
        s = -((qr - ax - dx) * ed[bi, 9] + (qz - az - dz) * ed[bi, 10])
    return -d if s > 0.0 else d


@njit(cache=True, inline="always")
def _box_sd(x, y, z, j, bx):
    px, py, pz = x - bx[j, 0], y - bx[j, 1], z - bx[j, 2]
    out2, inside = 0.0, -np.inf
    for k in range(3):
        lk = bx[j, 3 + k] * px + bx[j, 6 + k] * py + bx[j, 9 + k] * pz
        q = abs(lk) - bx[j, 12 + k]
        if q > 0.0:
            out2 += q * q
        if q > inside:
            inside = q
    if out2 > 0.0:
        return np.sqrt(out2)
    return inside


@njit(cache=True, inline="always")
def _sd(x, y, z, cap, sh, ed, ch, gp, gi, bx):
    """Obstacles' signed distance at ``(x, y, z)``, exact below ``cap``; ``>= cap`` means
    at least ``cap``. With ``cap < BIG`` a value ``<= 0`` is returned as soon as one
    obstacle contains the point (its magnitude is then exact only below ``cap``)."""
    best = cap
    for k in range(sh.shape[0]):
        px, py, pz = x - sh[k, 0], y - sh[k, 1], z - sh[k, 2]
        lx = sh[k, 3] * px + sh[k, 6] * py + sh[k, 9] * pz
        ly = sh[k, 4] * px + sh[k, 7] * py + sh[k, 10] * pz
        lz = sh[k, 5] * px + sh[k, 8] * py + sh[k, 11] * pz
        qr = np.sqrt(lx * lx + ly * ly)
        dr = max(qr - sh[k, 14], 0.0)
        dz = max(sh[k, 15] - lz, 0.0, lz - sh[k, 16])
        if best > 0.0 and dr * dr + dz * dz >= best * best:
            continue
        v = _shell_sd(qr, lz, k, sh, ed, ch, gp, gi, best if best > 0.0 else BIG)
        if v < best:
            best = v
            if best <= 0.0 and cap < BIG:
                return best
    for j in range(bx.shape[0]):
        if best > 0.0:  # the box lies in its bounding ball: sd >= |p - c| - radius
            dx, dy, dz = x - bx[j, 0], y - bx[j, 1], z - bx[j, 2]
            reach = best + bx[j, 15]
            if dx * dx + dy * dy + dz * dz >= reach * reach:
                continue
        v = _box_sd(x, y, z, j, bx)
        if v < best:
            best = v
            if best <= 0.0 and cap < BIG:
                return best
    return best


@njit(cache=True)
def _pose_matrix(x7, m):
    """Rotation of pose ``x7`` into ``m`` (3, 3)."""
    qx, qy, qz, qw = x7[3], x7[4], x7[5], x7[6]
    n = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx, qy, qz, qw = qx / n, qy / n, qz / n, qw / n
    m[0, 0], m[0, 1], m[0, 2] = 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), \
        2 * (qx * qz + qy * qw)
    m[1, 0], m[1, 1], m[1, 2] = 2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), \
        2 * (qy * qz - qx * qw)
    m[2, 0], m[2, 1], m[2, 2] = 2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), \
        1 - 2 * (qx * qx + qy * qy)


@njit(cache=True)
def _world_row(row, m, x7, w):
    """``row`` (body frame) moved to the pose (rotation ``m``, position ``x7[:3]``)."""
    w[:] = row
    for i in range(3):
        w[1 + i] = m[i, 0] * row[1] + m[i, 1] * row[2] + m[i, 2] * row[3] + x7[i]
        w[17 + i] = m[i, 0] * row[17] + m[i, 1] * row[18] + m[i, 2] * row[19] + x7[i]
    if int(row[0]) == SEG:
        for i in range(3):
            w[4 + i] = m[i, 0] * row[4] + m[i, 1] * row[5] + m[i, 2] * row[6] + x7[i]
    else:
        for i in range(3):
            for j in range(3):
                w[4 + 3 * i + j] = (m[i, 0] * row[4 + j] + m[i, 1] * row[7 + j]
                                    + m[i, 2] * row[10 + j])


@njit(cache=True)
def _cell(w, c, out):
    """Centre (world), inner and outer radius of cell ``c`` of world row ``w`` into
    ``out[0:5]``; ``out[5]`` the first column of the range to split (1, 3 or 5)."""
    typ = int(w[0])
    if typ == SEG:
        tm, h = 0.5 * (c[1] + c[2]), 0.5 * (c[2] - c[1])
        for i in range(3):
            out[i] = w[1 + i] + tm * (w[4 + i] - w[1 + i])
        out[3] = w[7] + tm * (w[8] - w[7])
        out[4] = out[3] + h * (w[9] + w[10])
        out[5] = 1
        return
    um, hu = 0.5 * (c[1] + c[2]), 0.5 * (c[2] - c[1])
    vm, hv = 0.5 * (c[3] + c[4]), 0.5 * (c[4] - c[3])
    out[3] = 0.0
    if typ == ARC:
        lx, ly, lz = w[13] * np.cos(um), w[13] * np.sin(um), 0.0
        out[3] = w[14]
        out[4] = w[14] + 2.0 * w[13] * np.sin(0.5 * hu)
        out[5] = 1
    elif typ == CYL:  # (s, psi, t)
        tm, ht = 0.5 * (c[5] + c[6]), 0.5 * (c[6] - c[5])
        lx, ly, lz = um * np.cos(vm), um * np.sin(vm), tm
        ang = 2.0 * c[2] * np.sin(0.5 * hv)
        plane = hu + ang
        out[4] = np.sqrt(plane * plane + ht * ht)
        out[5] = 1 if hu >= ang and hu >= ht else (3 if ang >= ht else 5)
    elif typ == TOR:  # (phi, s, psi)
        pm, hp = 0.5 * (c[5] + c[6]), 0.5 * (c[6] - c[5])
        rho = w[13] + vm * np.cos(pm)
        lx, ly, lz = rho * np.cos(um), rho * np.sin(um), vm * np.sin(pm)
        af = 2.0 * (w[13] + c[4]) * np.sin(0.5 * hu)
        ap = 2.0 * c[4] * np.sin(0.5 * hp)
        out[4] = af + hv + ap
        out[5] = 1 if af >= hv and af >= ap else (3 if hv >= ap else 5)
    elif typ == REV:  # (w, psi): w arclength along the profile
        n = int(w[30])
        lx, ly, lz, sm = 0.0, 0.0, 0.0, 0.0
        acc = 0.0
        for j in range(n - 1):
            s0, t0, s1, t1 = w[22 + 2 * j], w[23 + 2 * j], w[24 + 2 * j], w[25 + 2 * j]
            seg = np.sqrt((s1 - s0) ** 2 + (t1 - t0) ** 2)
            if um <= acc + seg or j == n - 2:
                f = min(max((um - acc) / seg, 0.0), 1.0)
                sm, lz = s0 + f * (s1 - s0), t0 + f * (t1 - t0)
                break
            acc += seg
        lx, ly = sm * np.cos(vm), sm * np.sin(vm)
        # a move along the profile (<= hu, in the meridian plane at psi) plus the chord at
        # radius sm, whose part in that plane is radial, 2 sm sin^2(hv / 2)
        sv = np.sin(0.5 * hv)
        ang = 2.0 * sm * sv
        out[4] = np.sqrt(hu * hu + ang * ang + 2.0 * hu * ang * sv)
        out[5] = 1 if hu >= ang else 3
    else:  # TEND: (w, psi): the cut disc for w <= a, then the tube, w scaled by R + a
        big, a = w[13], w[14]
        if um <= a:
            sm, phi = um, w[15]
        else:
            sm, phi = a, w[15] + w[16] * (um - a) / (big + a)
        rho = big + sm * np.cos(vm)
        lx, ly, lz = rho * np.cos(phi), rho * np.sin(phi), sm * np.sin(vm)
        ang = 2.0 * sm * np.sin(0.5 * hv)
        out[4] = hu + ang
        out[5] = 1 if hu >= ang else 3
    for i in range(3):
        out[i] = w[1 + i] + w[4 + 3 * i] * lx + w[5 + 3 * i] * ly + w[6 + 3 * i] * lz


@njit(cache=True)
def _push_root(w, stack, n):
    typ = int(w[0])
    stack[n, :] = 0.0
    if typ == SEG:
        stack[n, 1], stack[n, 2] = 0.0, 1.0
    elif typ == ARC:
        stack[n, 1], stack[n, 2] = w[15], w[16]
    elif typ == CYL:
        stack[n, 1], stack[n, 2] = w[13], w[14]
        stack[n, 3], stack[n, 4] = 0.0, 2.0 * np.pi
        stack[n, 5], stack[n, 6] = w[15], w[16]
    elif typ == TOR:
        stack[n, 1], stack[n, 2] = w[15], w[16]
        stack[n, 3], stack[n, 4] = 0.0, w[14]
        stack[n, 5], stack[n, 6] = 0.0, 2.0 * np.pi
    elif typ == REV:
        stack[n, 1], stack[n, 2] = 0.0, w[31]
        stack[n, 3], stack[n, 4] = 0.0, 2.0 * np.pi
    else:  # TEND
        stack[n, 1], stack[n, 2] = 0.0, w[14] + (w[13] + w[14]) * w[21]
        stack[n, 3], stack[n, 4] = 0.0, 2.0 * np.pi
    return n + 1


@njit(cache=True)
def _split(stack, n, c, dim):
    mid = 0.5 * (c[dim] + c[dim + 1])
    stack[n, :] = c
    stack[n, dim + 1] = mid
    stack[n + 1, :] = c
    stack[n + 1, dim] = mid
    return n + 2


@njit(cache=True, inline="always")
def _wave_cs(p0, a, b, f0, f1, c0, s0, c1, s1):
    """Range of ``p0 + a cos(f) + b sin(f)`` over ``[f0, f1]``, given the cosines and
    sines of the ends: the ends, and the extremes where the derivative
    ``b cos f - a sin f`` changes sign inside (by the signs at the ends when the range is
    shorter than pi, by the extremes' angles otherwise)."""
    v0, v1 = p0 + a * c0 + b * s0, p0 + a * c1 + b * s1
    lo, hi = min(v0, v1), max(v0, v1)
    amp = np.sqrt(a * a + b * b)
    if amp == 0.0:
        return lo, hi
    if f1 - f0 < np.pi:
        g0, g1 = b * c0 - a * s0, b * c1 - a * s1
        if g0 > 0.0 and g1 < 0.0:
            hi = p0 + amp
        elif g0 < 0.0 and g1 > 0.0:
            lo = p0 - amp
        return lo, hi
    top = np.arctan2(b, a)  # the maximum; the minimum half a turn on
    if top + 2.0 * np.pi * np.ceil((f0 - top) / (2.0 * np.pi)) <= f1:
        hi = p0 + amp
    bot = top + np.pi
    if bot + 2.0 * np.pi * np.ceil((f0 - bot) / (2.0 * np.pi)) <= f1:
        lo = p0 - amp
    return lo, hi


@njit(cache=True, inline="always")
def _wave_range(p0, a, b, f0, f1):
    """Range of ``p0 + a cos(f) + b sin(f)`` over ``[f0, f1]``."""
    return _wave_cs(p0, a, b, f0, f1, np.cos(f0), np.sin(f0), np.cos(f1), np.sin(f1))


@njit(cache=True)
def _swept_bound(w, c, out, sh, ed, ch, gp, gi, bx):
    """A lower bound of sd over a swept-ball cell (SEG or ARC row ``w``, cell ``c``):
    for each shell, through the cell's axis projected into the shell's (r, z) plane
    (sd there is the 2D distance, 1-Lipschitz, and a ball of radius r stays within r of
    its centre's projection): the 2D distance at the centre of the projection's box
    (the exact ranges of r^2 and z along the axis: a convex quadratic along a segment,
    two harmonics along an arc) minus the box's half-diagonal and the largest ball
    radius. Where the axis runs around the shell's axis (a coaxial torus) the box is flat
    and the bound exact, where the 3D ball bound is first order in the cell's size.
    Boxes: the 3D ball bound."""
    typ = int(w[0])
    t0, t1 = c[1], c[2]
    rmax = max(w[7] + t0 * (w[8] - w[7]), w[7] + t1 * (w[8] - w[7])) if typ == SEG else w[14]
    best = np.inf
    for k in range(sh.shape[0]):
        # the axis in the shell's frame: P + t D (SEG), P + U cos f + V sin f (ARC)
        p0 = p1 = p2 = u0 = u1 = u2 = v0 = v1 = v2 = 0.0
        for j in range(3):
            dj = w[1 + j] - sh[k, j]
            p0 += sh[k, 3 + 3 * j] * dj
            p1 += sh[k, 4 + 3 * j] * dj
            p2 += sh[k, 5 + 3 * j] * dj
            if typ == SEG:
                ej = w[4 + j] - w[1 + j]
                u0 += sh[k, 3 + 3 * j] * ej
                u1 += sh[k, 4 + 3 * j] * ej
                u2 += sh[k, 5 + 3 * j] * ej
            else:
                uj, vj = w[13] * w[4 + 3 * j], w[13] * w[5 + 3 * j]
                u0 += sh[k, 3 + 3 * j] * uj
                u1 += sh[k, 4 + 3 * j] * uj
                u2 += sh[k, 5 + 3 * j] * uj
                v0 += sh[k, 3 + 3 * j] * vj
                v1 += sh[k, 4 + 3 * j] * vj
                v2 += sh[k, 5 + 3 * j] * vj
        p = (p0, p1, p2)
        u = (u0, u1, u2)
        v = (v0, v1, v2)
        if typ == SEG:
            z0, z1 = p[2] + t0 * u[2], p[2] + t1 * u[2]
            zlo, zhi = min(z0, z1), max(z0, z1)
            dd = u[0] * u[0] + u[1] * u[1]
            q0 = (p[0] + t0 * u[0]) ** 2 + (p[1] + t0 * u[1]) ** 2
            q1 = (p[0] + t1 * u[0]) ** 2 + (p[1] + t1 * u[1]) ** 2
            qhi = max(q0, q1)
            ts = min(max(-(p[0] * u[0] + p[1] * u[1]) / dd, t0), t1) if dd > 0 else t0
            qlo = (p[0] + ts * u[0]) ** 2 + (p[1] + ts * u[1]) ** 2
        else:
            zlo, zhi = _wave_range(p[2], u[2], v[2], t0, t1)
            pp = p[0] * p[0] + p[1] * p[1]
            uu, vv = u[0] * u[0] + u[1] * u[1], v[0] * v[0] + v[1] * v[1]
            l1, h1 = _wave_range(pp + 0.5 * (uu + vv), 2.0 * (p[0] * u[0] + p[1] * u[1]),
                                 2.0 * (p[0] * v[0] + p[1] * v[1]), t0, t1)
            l2, h2 = _wave_range(0.0, 0.5 * (uu - vv), u[0] * v[0] + u[1] * v[1],
                                 2.0 * t0, 2.0 * t1)
            qlo, qhi = l1 + l2, h1 + h2
        rlo, rhi = np.sqrt(max(qlo, 0.0)), np.sqrt(max(qhi, 0.0))
        half = 0.5 * np.sqrt((rhi - rlo) ** 2 + (zhi - zlo) ** 2)
        val = _shell_sd(0.5 * (rlo + rhi), 0.5 * (zlo + zhi), k, sh, ed, ch, gp, gi, BIG)
        best = min(best, val - half - rmax)
    for j in range(bx.shape[0]):
        dx, dy, dz = out[0] - bx[j, 0], out[1] - bx[j, 1], out[2] - bx[j, 2]
        if np.sqrt(dx * dx + dy * dy + dz * dz) - bx[j, 15] - out[4] >= best:
            continue
        best = min(best, _box_sd(out[0], out[1], out[2], j, bx) - out[4])
    return best


@njit(cache=True, inline="always")
def _imul(alo, ahi, blo, bhi):
    p1, p2, p3, p4 = alo * blo, alo * bhi, ahi * blo, ahi * bhi
    return min(p1, p2, p3, p4), max(p1, p2, p3, p4)


@njit(cache=True, inline="always")
def _isq(lo, hi):
    if lo >= 0.0:
        return lo * lo, hi * hi
    if hi <= 0.0:
        return hi * hi, lo * lo
    return 0.0, max(lo * lo, hi * hi)


@njit(cache=True)
def _proj_box(k, sh, w, alo, ahi, blo, bhi, f0, f1):
    """Box ``(r_lo, r_hi, z_lo, z_hi)`` in shell ``k``'s (r, z) plane around the points
    ``o + A (cos f u + sin f v) + B n`` for ``A in [alo, ahi]``, ``B in [blo, bhi]``,
    ``f in [f0, f1]`` (o, u, v, n: the world row's origin and local axes): interval
    arithmetic on z and on r^2 written in harmonics of f, so that a set turning about
    the shell's own axis gives a box as thin as its section."""
    o0 = o1 = o2 = u0 = u1 = u2 = v0 = v1 = v2 = n0 = n1 = n2 = 0.0
    for j in range(3):
        dj = w[1 + j] - sh[k, j]
        r0, r1, r2 = sh[k, 3 + 3 * j], sh[k, 4 + 3 * j], sh[k, 5 + 3 * j]
        o0 += r0 * dj
        o1 += r1 * dj
        o2 += r2 * dj
        u0 += r0 * w[4 + 3 * j]
        u1 += r1 * w[4 + 3 * j]
        u2 += r2 * w[4 + 3 * j]
        v0 += r0 * w[5 + 3 * j]
        v1 += r1 * w[5 + 3 * j]
        v2 += r2 * w[5 + 3 * j]
        n0 += r0 * w[6 + 3 * j]
        n1 += r1 * w[6 + 3 * j]
        n2 += r2 * w[6 + 3 * j]
    o, u, v, n = (o0, o1, o2), (u0, u1, u2), (v0, v1, v2), (n0, n1, n2)
    c0, s0, c1, s1 = np.cos(f0), np.sin(f0), np.cos(f1), np.sin(f1)
    d0, e0, d1, e1 = c0 * c0 - s0 * s0, 2.0 * s0 * c0, c1 * c1 - s1 * s1, 2.0 * s1 * c1
    glo, ghi = _wave_cs(0.0, u[2], v[2], f0, f1, c0, s0, c1, s1)
    z1lo, z1hi = _imul(alo, ahi, glo, ghi)
    z2lo, z2hi = _imul(blo, bhi, n[2], n[2])
    zlo, zhi = o[2] + z1lo + z2lo, o[2] + z1hi + z2hi
    uu, vv, uv = u[0] ** 2 + u[1] ** 2, v[0] ** 2 + v[1] ** 2, u[0] * v[0] + u[1] * v[1]
    elo, ehi = _wave_cs(0.5 * (uu + vv), 0.5 * (uu - vv), uv, 2.0 * f0, 2.0 * f1,
                        d0, e0, d1, e1)
    oelo, oehi = _wave_cs(0.0, o[0] * u[0] + o[1] * u[1], o[0] * v[0] + o[1] * v[1], f0, f1,
                          c0, s0, c1, s1)
    enlo, enhi = _wave_cs(0.0, u[0] * n[0] + u[1] * n[1], v[0] * n[0] + v[1] * n[1], f0, f1,
                          c0, s0, c1, s1)
    nn, on, oo = n[0] ** 2 + n[1] ** 2, o[0] * n[0] + o[1] * n[1], o[0] ** 2 + o[1] ** 2
    a2lo, a2hi = _isq(alo, ahi)
    b2lo, b2hi = _isq(blo, bhi)
    t1lo, t1hi = _imul(a2lo, a2hi, elo, ehi)
    t3lo, t3hi = _imul(alo, ahi, oelo, oehi)
    t4lo, t4hi = _imul(blo, bhi, on, on)
    ablo, abhi = _imul(alo, ahi, blo, bhi)
    t5lo, t5hi = _imul(ablo, abhi, enlo, enhi)
    qlo = oo + t1lo + b2lo * nn + 2.0 * (t3lo + t4lo + t5lo)
    qhi = oo + t1hi + b2hi * nn + 2.0 * (t3hi + t4hi + t5hi)
    return np.sqrt(max(qlo, 0.0)), np.sqrt(max(qhi, 0.0)), zlo, zhi


@njit(cache=True)
def _surface_bound(w, w0, w1, f0, f1, cx, cy, cz, rout, sh, ed, ch, gp, gi, bx):
    """A lower bound of sd over a surface cell (REV or TEND row ``w``, profile range
    ``w0..w1``, azimuth ``f0..f1``; centre ``c`` and outer radius ``rout`` in 3D): for
    each shell the 2D distance at the centre of the cell's projected box
    (:func:`_proj_box`) minus the box's half-diagonal; boxes: the 3D ball bound."""
    typ = int(w[0])
    best = np.inf
    for k in range(sh.shape[0]):
        if typ == REV:  # s and t ranges of the profile over [w0, w1]
            slo = tlo = np.inf
            shi = thi = -np.inf
            acc = 0.0
            for j in range(int(w[30]) - 1):
                s0, t0, s1, t1 = w[22 + 2 * j], w[23 + 2 * j], w[24 + 2 * j], w[25 + 2 * j]
                seg = np.sqrt((s1 - s0) ** 2 + (t1 - t0) ** 2)
                a, b = max(w0, acc), min(w1, acc + seg)
                if a <= b:
                    for q in (a, b):
                        g = (q - acc) / seg
                        sq, tq = s0 + g * (s1 - s0), t0 + g * (t1 - t0)
                        slo, shi = min(slo, sq), max(shi, sq)
                        tlo, thi = min(tlo, tq), max(thi, tq)
                acc += seg
            rlo, rhi, zlo, zhi = _proj_box(k, sh, w, slo, shi, tlo, thi, f0, f1)
        else:  # TEND: the cut disc (w <= a) and the tube, A = R + s cos psi, B = s sin psi
            big, a = w[13], w[14]
            clo, chi = _wave_range(0.0, 1.0, 0.0, f0, f1)
            snlo, snhi = _wave_range(0.0, 0.0, 1.0, f0, f1)
            rlo = zlo = np.inf
            rhi = zhi = -np.inf
            for part in range(2):
                if part == 0:
                    if w0 > a:
                        continue
                    sl, su = w0, min(w1, a)
                    p0 = p1 = w[15]
                else:
                    if w1 < a:
                        continue
                    sl, su = a, a
                    g0 = w[15] + w[16] * (max(w0, a) - a) / (big + a)
                    g1 = w[15] + w[16] * (w1 - a) / (big + a)
                    p0, p1 = min(g0, g1), max(g0, g1)
                alo, ahi = _imul(sl, su, clo, chi)
                blo, bhi = _imul(sl, su, snlo, snhi)
                r0, r1, q0, q1 = _proj_box(k, sh, w, big + alo, big + ahi, blo, bhi, p0, p1)
                rlo, rhi = min(rlo, r0), max(rhi, r1)
                zlo, zhi = min(zlo, q0), max(zhi, q1)
        half = 0.5 * np.sqrt((rhi - rlo) ** 2 + (zhi - zlo) ** 2)
        val = _shell_sd(0.5 * (rlo + rhi), 0.5 * (zlo + zhi), k, sh, ed, ch, gp, gi, BIG)
        best = min(best, val - half)
    for j in range(bx.shape[0]):
        dx, dy, dz = cx - bx[j, 0], cy - bx[j, 1], cz - bx[j, 2]
        if np.sqrt(dx * dx + dy * dy + dz * dz) - bx[j, 15] - rout >= best:
            continue
        best = min(best, _box_sd(cx, cy, cz, j, bx) - rout)
    return best


@njit(cache=True)
def _surface_split(w, c, out, d, sh, ed, ch, gp, gi, bx):
    """The range of a surface cell to split (1: w, 3: psi): the one whose collapse to
    its midpoint raises the cell's lower bound more, the bound being the better of the
    3D ball bound ``d - r_out`` and :func:`_surface_bound` (a coaxial surface's projected
    bound does not depend on its azimuth; near a box only the 3D bound counts)."""
    hu = 0.5 * (c[2] - c[1])
    ang = np.sqrt(max(out[4] * out[4] - hu * hu, 0.0)) if int(w[0]) == REV else out[4] - hu
    wm, fm = 0.5 * (c[1] + c[2]), 0.5 * (c[3] + c[4])
    by_w = max(d - ang, _surface_bound(w, wm, wm, c[3], c[4], out[0], out[1], out[2], ang,
                                       sh, ed, ch, gp, gi, bx))
    by_f = max(d - hu, _surface_bound(w, c[1], c[2], fm, fm, out[0], out[1], out[2], hu,
                                      sh, ed, ch, gp, gi, bx))
    if by_w == by_f:
        return int(out[5])
    return 1 if by_w > by_f else 3


@njit(cache=True)
def _contains(px, py, pz, rows):
    """Whether the body-frame point lies in the union of solid ``rows`` (closed sets)."""
    for i in range(rows.shape[0]):
        r = rows[i]
        dx, dy, dz = px - r[17], py - r[18], pz - r[19]
        if dx * dx + dy * dy + dz * dz > r[20] * r[20]:
            continue
        typ = int(r[0])
        if typ == SEG:
            length = r[9]
            ax, ay, az = px - r[1], py - r[2], pz - r[3]
            if length == 0.0:
                if ax * ax + ay * ay + az * az <= r[7] * r[7]:
                    return True
                continue
            ex, ey, ez = (r[4] - r[1]) / length, (r[5] - r[2]) / length, (r[6] - r[3]) / length
            along = ax * ex + ay * ey + az * ez
            perp = np.sqrt(max(ax * ax + ay * ay + az * az - along * along, 0.0))
            kk = (r[8] - r[7]) / length  # d r / d s
            if abs(kk) < 1.0:  # minimiser of |p - c(s)| - r(s), convex in s
                s = along + kk * perp / np.sqrt(1.0 - kk * kk)
            else:
                s = length if kk > 0 else 0.0  # one end ball contains the rest
            s = min(max(s, 0.0), length)
            rad = r[7] + kk * s
            if (along - s) ** 2 + perp * perp <= rad * rad:
                return True
            continue
        ox, oy, oz = px - r[1], py - r[2], pz - r[3]
        lx = r[4] * ox + r[7] * oy + r[10] * oz
        ly = r[5] * ox + r[8] * oy + r[11] * oz
        lz = r[6] * ox + r[9] * oy + r[12] * oz
        rho = np.sqrt(lx * lx + ly * ly)
        if typ == CYL:
            if r[13] <= rho <= r[14] and r[15] <= lz <= r[16]:
                return True
            continue
        phi = np.arctan2(ly, lx)
        phi = r[15] + (phi - r[15]) % (2.0 * np.pi)  # into [phi0, phi0 + 2 pi)
        if typ == TOR:
            if phi <= r[16] and (rho - r[13]) ** 2 + lz * lz <= r[14] * r[14]:
                return True
            continue
        if phi > r[16]:  # ARC beyond its range: the nearer end
            phi = r[16] if phi - r[16] <= 2.0 * np.pi - (phi - r[15]) else r[15]
        cx, cy = r[13] * np.cos(phi), r[13] * np.sin(phi)
        if (lx - cx) ** 2 + (ly - cy) ** 2 + lz * lz <= r[14] * r[14]:
            return True
    return False


@njit(cache=True)
def contains_points(points, rows):
    """Whether each body-frame point (N, 3) lies in the union of solid ``rows``."""
    out = np.zeros(points.shape[0], dtype=np.bool_)
    for k in range(points.shape[0]):
        out[k] = _contains(points[k, 0], points[k, 1], points[k, 2], rows)
    return out


@njit(cache=True)
def hits_one(x7, rows, solid, params, sh, ed, ch, gp, gi, bx, refs, stats, work):
    """Whether the object at pose ``x7`` ``[x, y, z, qx, qy, qz, qw]`` (its body origin)
    touches or penetrates the obstacles grown by ``params[2]`` (m).

    ``rows``, ``solid``: the surface and solid rows of :func:`piece_rows`; ``params``: tolerance
    (m), max cells per query, margin (m), the object's bounding radius about its origin
    (m); ``sh .. refs``: :func:`obstacle_rows`; ``stats`` (int64): queries, cells, capped
    queries; ``work``: scratch (>= :data:`MAX_STACK` + 2, 7).

    The object collides iff a boundary surface of one of its pieces meets the obstacles
    (cells of the surface rows; balls are tested whole), or it lies inside an obstacle
    (its first tested cell's centre is then inside), or an obstacle lies inside it (the
    obstacle's reference point, tested when its bounding ball fits in the object's).
    """
    tol, max_cells, margin, bound = params[0], params[1], params[2], params[3]
    stats[0] += 1
    d0 = _sd(x7[0], x7[1], x7[2], bound + margin + 1e-12, sh, ed, ch, gp, gi, bx) - margin
    if d0 > bound:
        return False
    m = np.empty((3, 3))
    _pose_matrix(x7, m)
    for k in range(refs.shape[0]):
        dx, dy, dz = refs[k, 3] - x7[0], refs[k, 4] - x7[1], refs[k, 5] - x7[2]
        if np.sqrt(dx * dx + dy * dy + dz * dz) + refs[k, 6] > bound + margin:
            continue
        ox, oy, oz = refs[k, 0] - x7[0], refs[k, 1] - x7[1], refs[k, 2] - x7[2]
        if _contains(m[0, 0] * ox + m[1, 0] * oy + m[2, 0] * oz,
                     m[0, 1] * ox + m[1, 1] * oy + m[2, 1] * oz,
                     m[0, 2] * ox + m[1, 2] * oy + m[2, 2] * oz, solid):
            return True
    w = np.empty(ROW)
    out = np.empty(6)
    c = np.empty(7)
    cells = 0
    for i in range(rows.shape[0]):
        _world_row(rows[i], m, x7, w)
        ux, uy, uz, br = w[17] - x7[0], w[18] - x7[1], w[19] - x7[2], w[20]
        if np.sqrt(ux * ux + uy * uy + uz * uz) + br < d0:
            continue
        if _sd(w[17], w[18], w[19], br + margin + 1e-12, sh, ed, ch, gp, gi, bx) - margin > br:
            continue
        n = _push_root(w, work, 0)
        while n > 0:
            n -= 1
            c[:] = work[n]
            _cell(w, c, out)
            cells += 1
            d = _sd(out[0], out[1], out[2], out[4] + margin + 1e-12, sh, ed, ch, gp, gi,
                    bx) - margin
            if d <= out[3]:
                stats[1] += cells
                return True
            if d > out[4]:
                continue
            dim = int(out[5])
            if w[0] <= ARC:
                if _swept_bound(w, c, out, sh, ed, ch, gp, gi, bx) > margin:
                    continue
            elif w[0] >= REV:
                sb = _surface_bound(w, c[1], c[2], c[3], c[4], out[0], out[1], out[2], out[4],
                                    sh, ed, ch, gp, gi, bx) - margin
                if sb > 0.0:
                    continue
                if sb > d - out[4]:  # the projected bound is the better: split for it
                    dim = _surface_split(w, c, out, d + margin, sh, ed, ch, gp, gi, bx)
            if out[4] - out[3] < tol or cells > max_cells or n + 2 > work.shape[0]:
                stats[1] += cells
                if out[4] - out[3] >= tol:
                    stats[2] += 1
                return True
            n = _split(work, n, c, dim)
    stats[1] += cells
    return False


@njit(cache=True)
def hits_batch(poses, rows, solid, params, sh, ed, ch, gp, gi, bx, refs, stats, work):
    """:func:`hits_one` of every row of ``poses`` (N, 7)."""
    flags = np.zeros(poses.shape[0], dtype=np.bool_)
    for k in range(poses.shape[0]):
        flags[k] = hits_one(poses[k], rows, solid, params, sh, ed, ch, gp, gi, bx, refs, stats,
                            work)
    return flags


@njit(cache=True)
def _grad(x, y, z, sh, ed, ch, gp, gi, bx):
    e = 1e-7
    gx = (_sd(x + e, y, z, BIG, sh, ed, ch, gp, gi, bx)
          - _sd(x - e, y, z, BIG, sh, ed, ch, gp, gi, bx))
    gy = (_sd(x, y + e, z, BIG, sh, ed, ch, gp, gi, bx)
          - _sd(x, y - e, z, BIG, sh, ed, ch, gp, gi, bx))
    gz = (_sd(x, y, z + e, BIG, sh, ed, ch, gp, gi, bx)
          - _sd(x, y, z - e, BIG, sh, ed, ch, gp, gi, bx))
    n = np.sqrt(gx * gx + gy * gy + gz * gz)
    if n == 0.0:
        return 0.0, 0.0, 1.0
    return gx / n, gy / n, gz / n


@njit(cache=True)
def _heap_push(keys, cells, n, key, c):
    """Push ``(key, c)`` onto the min-heap of ``n`` entries; returns the new size."""
    i = n
    while i > 0:
        parent = (i - 1) // 2
        if keys[parent] <= key:
            break
        keys[i] = keys[parent]
        cells[i, :] = cells[parent]
        i = parent
    keys[i] = key
    cells[i, :] = c
    return n + 1


@njit(cache=True)
def _heap_pop(keys, cells, n, c):
    """Pop the smallest entry into ``c`` (returns its key); the heap then has n - 1."""
    top = keys[0]
    c[:] = cells[0]
    n -= 1
    key, i = keys[n], 0
    while True:
        j = 2 * i + 1
        if j >= n:
            break
        if j + 1 < n and keys[j + 1] < keys[j]:
            j += 1
        if keys[j] >= key:
            break
        keys[i] = keys[j]
        cells[i, :] = cells[j]
        i = j
    keys[i] = key
    cells[i, :] = cells[n]
    return top


@njit(cache=True)
def _best_first(x7, rows, sh, ed, ch, gp, gi, bx, keys, cells, tol, max_cells):
    """Best-first bounds ``(lower, upper)`` of the minimum of ``sd`` over the union of
    ``rows`` at pose ``x7``: pop the cell of least lower bound ``sd(c) - r_out``; stop
    when it is within ``tol`` of the best point value, or when ``max_cells`` cells or the
    heap are spent (then the least lower bound left is returned). ``cells`` rows are
    ``(row index, ranges)``. Balls (SEG, ARC rows) are not split inside: where one dips
    into an obstacle, the upper bound is the value at the point ``r`` deep along
    ``-grad sd`` (exact at a flat face), the lower bound ``sd(c) - r``."""
    m = np.empty((3, 3))
    _pose_matrix(x7, m)
    world = np.empty((rows.shape[0], ROW))
    out = np.empty(6)
    c = np.zeros(8)
    upper = BIG
    n = 0
    cap = keys.shape[0] - 2
    for i in range(rows.shape[0]):
        _world_row(rows[i], m, x7, world[i])
        _push_root(world[i], cells[n:n + 1, 1:], 0)
        cells[n, 0] = i
        db = _sd(world[i, 17], world[i, 18], world[i, 19], BIG, sh, ed, ch, gp, gi, bx)
        n = _heap_push(keys, cells, n, db - world[i, 20], cells[n].copy())
    spent = 0
    final = BIG  # least lower bound of the cells refined to tol
    while n > 0:
        if keys[0] >= upper - tol or spent >= max_cells or n >= cap:
            return min(final, keys[0], upper), upper, spent
        _heap_pop(keys, cells, n, c)
        n -= 1
        w = world[int(c[0])]
        _cell(w, c[1:], out)
        spent += 1
        d = _sd(out[0], out[1], out[2], BIG, sh, ed, ch, gp, gi, bx)
        if d >= out[3]:
            up = d - out[3]
        else:  # a ball that dips in: a point deeper in it, along -grad sd
            gx, gy, gz = _grad(out[0], out[1], out[2], sh, ed, ch, gp, gi, bx)
            r = out[3]
            up = min(d, _sd(out[0] - r * gx, out[1] - r * gy, out[2] - r * gz, BIG, sh, ed, ch,
                            gp, gi, bx))
        upper = min(upper, up)
        lo = d - out[4]
        projected = False
        if w[0] <= ARC:
            lo = max(lo, _swept_bound(w, c[1:], out, sh, ed, ch, gp, gi, bx))
        elif w[0] >= REV:
            sb = _surface_bound(w, c[2], c[3], c[4], c[5], out[0], out[1], out[2], out[4],
                                sh, ed, ch, gp, gi, bx)
            projected = sb > lo
            lo = max(lo, sb)
        if lo >= upper - tol:
            final = min(final, lo)
            continue
        if out[4] - out[3] <= tol:
            final = min(final, lo)
            continue
        dim = int(out[5]) + 1
        if projected:
            dim = _surface_split(w, c[1:], out, d, sh, ed, ch, gp, gi, bx) + 1
        mid = 0.5 * (c[dim] + c[dim + 1])
        for half in range(2):
            child = c.copy()
            if half == 0:
                child[dim + 1] = mid
            else:
                child[dim] = mid
            _cell(w, child[1:], out)
            dc = _sd(out[0], out[1], out[2], BIG, sh, ed, ch, gp, gi, bx)
            spent += 1
            if dc >= out[3]:
                upper = min(upper, dc - out[3])
            key = dc - out[4]
            if w[0] <= ARC:
                key = max(key, _swept_bound(w, child[1:], out, sh, ed, ch, gp, gi, bx))
            elif w[0] >= REV:
                key = max(key, _surface_bound(w, child[2], child[3], child[4], child[5],
                                              out[0], out[1], out[2], out[4], sh, ed, ch,
                                              gp, gi, bx))
            n = _heap_push(keys, cells, n, key, child)
    return min(final, upper), upper, spent


@njit(cache=True)
def clearance_one(x7, rows, solid, sh, ed, ch, gp, gi, bx, refs, keys, cells, tol, max_cells):
    """Certified bounds ``(lower, upper)`` of ``min over the object of sd`` at ``x7``
    (m; negative: the depth of the deepest object point in an obstacle), and the cells
    spent. The object's boundary decides where it is free (outside the obstacles the
    distance has no minimum inside the object), its solid rows where it is not."""
    lo, up, spent = _best_first(x7, rows, sh, ed, ch, gp, gi, bx, keys, cells, tol, max_cells)
    if lo > 0.0:
        m = np.empty((3, 3))
        _pose_matrix(x7, m)
        inside = False
        for k in range(refs.shape[0]):
            ox, oy, oz = refs[k, 0] - x7[0], refs[k, 1] - x7[1], refs[k, 2] - x7[2]
            if _contains(m[0, 0] * ox + m[1, 0] * oy + m[2, 0] * oz,
                         m[0, 1] * ox + m[1, 1] * oy + m[2, 1] * oz,
                         m[0, 2] * ox + m[1, 2] * oy + m[2, 2] * oz, solid):
                inside = True
        if not inside:
            return lo, up, spent
    lo2, up2, spent2 = _best_first(x7, solid, sh, ed, ch, gp, gi, bx, keys, cells, tol, max_cells)
    return lo2, min(up, up2), spent + spent2


@njit(cache=True)
def clearance_batch(poses, rows, solid, sh, ed, ch, gp, gi, bx, refs, keys, cells, tol, max_cells):
    out = np.empty((poses.shape[0], 3))
    for k in range(poses.shape[0]):
        out[k, 0], out[k, 1], out[k, 2] = clearance_one(
            poses[k], rows, solid, sh, ed, ch, gp, gi, bx, refs, keys, cells, tol, max_cells)
    return out


@njit(cache=True)
def sd_points(points, sh, ed, ch, gp, gi, bx):
    """The obstacles' exact signed distance at ``points`` (N, 3) (m)."""
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        out[k] = _sd(points[k, 0], points[k, 1], points[k, 2], BIG, sh, ed, ch, gp, gi, bx)
    return out


# ----------------------------------------------------------------------------- adapter


class SdfCollision:
    """:class:`sfx.problem.Collision` of a rigid object (``pieces``, body frame, origin
    at the centre of mass) among solids of revolution and boxes, exact to ``tolerance``.

    Parameters
    ----------
    pieces : the object's pieces (:data:`Piece`), body frame, m.
    solids : :class:`Revolution` obstacles.
    boxes : :class:`sfx.geometry.Box` obstacles (their poses in the world frame).
    tolerance : undecided cells with ``r_out - r_in`` below it count as collisions (m).
    max_cells : cells per query beyond which a query counts as a collision.
    margin : the obstacles are grown by this much (m; 0: the exact test).

    Configurations are ``x = [px, py, pz, qx, qy, qz, qw]`` of the body origin in the
    obstacles' frame. Edges are checked by sampling: :meth:`motion_free` returns None.
    """

    def __init__(self, pieces: Sequence[Piece], solids: Sequence[Revolution] = (),
                 boxes: Sequence[Box] = (), *, tolerance: float = 1e-6,
                 max_cells: int = 200_000, margin: float = 0.0) -> None:
        self.pieces = tuple(pieces)
        if not self.pieces:
            raise InvalidConfig("pieces", [], "at least one piece")
        self.solids, self.boxes = tuple(solids), tuple(boxes)
        if not self.solids and not self.boxes:
            raise InvalidConfig("solids/boxes", (), "at least one obstacle")
        if not (isinstance(tolerance, float | int) and math.isfinite(tolerance)
                and tolerance > 0):
            raise InvalidConfig("tolerance", tolerance, "a positive length (m)")
        if not (isinstance(max_cells, int) and max_cells > 0):
            raise InvalidConfig("max_cells", max_cells, "a positive integer")
        if not (isinstance(margin, float | int) and math.isfinite(margin) and margin >= 0):
            raise InvalidConfig("margin", margin, "a length >= 0 (m)")
        self.rows = piece_rows(self.pieces, surfaces=True)
        self.solid_rows = piece_rows(self.pieces)
        self.obstacles = _obstacles(self.solids, self.boxes)
        self.bound = float(np.max(np.linalg.norm(self.rows[:, 17:20], axis=1)
                                  + self.rows[:, 20]))
        self.tolerance, self.max_cells, self.margin = float(tolerance), max_cells, float(margin)
        self.params = np.array([tolerance, float(max_cells), margin, self.bound])
        self.stats = np.zeros(4, dtype=np.int64)
        """queries, cells evaluated, queries cut by ``max_cells`` (counted as collisions)."""
        self.work = np.zeros((MAX_STACK + 2, 7))
        self._heap: tuple[np.ndarray, np.ndarray] | None = None
        self.clearance_cells = np.zeros(0, dtype=np.int64)
        features = [piece_feature(p) for p in self.pieces]
        features += [s.thickness() for s in self.solids]
        features += [2.0 * min(b.half_extents) for b in self.boxes]
        self._min_feature = float(min(features))

    # the protocol of sfx.problem.EscapeProblem
    @property
    def n_queries(self) -> int:
        return int(self.stats[0])

    @property
    def min_feature(self) -> float:
        """Smallest feature of obstacles and object (m): sets the checking resolution."""
        return self._min_feature

    def in_collision(self, x: np.ndarray) -> np.ndarray:
        """Collision flags (N,) of poses ``x`` (N, 7) (or one pose (7,))."""
        x = np.asarray(x, dtype=np.float64)
        if x.ndim == 1:
            x = x.reshape(1, -1)
        if x.ndim != 2 or x.shape[1] < 7:
            raise InvalidConfig("x", f"shape {x.shape}", "(N, 7) poses [x, y, z, qx, qy, qz, qw]")
        if x.shape[1] != 7 or not x.flags.c_contiguous:
            x = np.ascontiguousarray(x[:, :7])
        return hits_batch(x, *self.arrays())

    def motion_free(self, a: np.ndarray, b: np.ndarray) -> None:
        return None

    def close(self) -> None:
        """Nothing to release (no simulator behind it)."""

    # beyond the protocol
    def arrays(self) -> tuple:
        """The arguments that follow ``x7`` in :func:`hits_one`."""
        return (self.rows, self.solid_rows, self.params, *self.obstacles, self.stats,
                self.work)

    def clearance(self, x: np.ndarray, tol: float = 1e-6,
                  max_cells: int = 1_000_000) -> np.ndarray:
        """Certified ``[lower, upper]`` (N, 2) of the object's signed distance to the
        obstacles at poses ``x`` (N, 7) (m; negative: depth of the deepest object point
        inside an obstacle), refined best-first to ``tol`` (m) or until ``max_cells``
        cells per pose (or :data:`HEAP` open cells) are spent. The margin is not applied;
        :attr:`clearance_cells` holds the cells spent per pose."""
        x = np.ascontiguousarray(np.atleast_2d(np.asarray(x, dtype=np.float64))[:, :7])
        if self._heap is None:
            self._heap = (np.empty(HEAP), np.empty((HEAP, 8)))
        out = clearance_batch(x, self.rows, self.solid_rows, *self.obstacles, *self._heap,
                              float(tol), float(max_cells))
        self.clearance_cells = out[:, 2].astype(np.int64)
        return out[:, :2]

    def sd(self, points: np.ndarray) -> np.ndarray:
        """The obstacles' signed distance at world points (N, 3) (m)."""
        p = np.ascontiguousarray(np.atleast_2d(np.asarray(points, dtype=np.float64)))
        return sd_points(p, *self.obstacles[:6])

    def with_margin(self, margin: float) -> SdfCollision:
        """The same test with the obstacles grown by ``margin`` (m)."""
        other = copy.copy(self)
        other.margin = float(margin)
        other.params = self.params.copy()
        other.params[2] = margin
        other.stats = np.zeros(4, dtype=np.int64)
        other.work = np.zeros_like(self.work)
        other._heap = None
        return other

    def kernel(self):
        """``(hits_one, arrays)``: ``hits_one(x7, *arrays) -> bool`` (see :func:`kernel`)."""
        return kernel(self)


_OBSTACLE_CACHE: dict = {}


def _obstacles(solids: tuple[Revolution, ...], boxes: tuple[Box, ...]) -> tuple:
    """:func:`obstacle_rows`, cached per set of obstacles (the edge grids take ~0.1 s)."""
    key = (tuple((s.polygon.tobytes(), s.pose) for s in solids), boxes)
    if key not in _OBSTACLE_CACHE:
        if len(_OBSTACLE_CACHE) > 32:
            _OBSTACLE_CACHE.clear()
        _OBSTACLE_CACHE[key] = obstacle_rows(solids, boxes)
    return _OBSTACLE_CACHE[key]


def kernel(test: SdfCollision):
    """The compiled per-configuration test and its arguments:
    ``fn(x7, *arrays) -> bool`` for compiled callers (numba functions take ``fn`` as a
    first-class function). The arguments include ``test``'s statistics and scratch space:
    one caller at a time."""
    return hits_one, test.arrays()


SCAN_STEP = 1e-4
"""Step (m) of the scan for the first freeing shift (:func:`least_shift`)."""


def least_lift(test: SdfCollision, x: np.ndarray, clearance: float = 1e-5,
               tol: float = 1e-7, max_lift: float = 1.0) -> float:
    """Smallest lift along +z (m, rounded up to ``tol``) at which the object at pose
    ``x`` clears the obstacles by ``clearance`` (m): the exact test with the obstacles
    grown by ``clearance``, scanned upward in steps of :data:`SCAN_STEP` and bisected in
    the first free step (a free window narrower than a step can be missed); 0 if ``x``
    already has that clearance, ``inf`` if no lift up to ``max_lift`` (m) frees it."""
    return least_shift(test, x, np.array([0.0, 0.0, 1.0]), clearance, tol, max_lift)


def least_shift(test: SdfCollision, x: np.ndarray, direction: np.ndarray,
                clearance: float = 1e-5, tol: float = 1e-7, max_shift: float = 1.0) -> float:
    """:func:`least_lift` along a unit ``direction`` (3,)."""
    x = np.asarray(x, dtype=float)[:7]
    u = np.asarray(direction, float) / np.linalg.norm(direction)
    grown = test.with_margin(test.margin + clearance)

    def hit(t: float) -> bool:
        y = x.copy()
        y[:3] += t * u
        return bool(grown.in_collision(y[None])[0])

    if not hit(0.0):
        return 0.0
    lo = 0.0
    while True:
        hi = min(lo + SCAN_STEP, max_shift)
        if not hit(hi):
            break
        if hi >= max_shift:
            return math.inf
        lo = hi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if hit(mid):
            lo = mid
        else:
            hi = mid
    return hi


def least_translation(test: SdfCollision, x: np.ndarray, clearance: float = 1e-5,
                      n_directions: int = 400, tol: float = 1e-7,
                      max_shift: float = 0.02) -> np.ndarray:
    """The shortest translation (3,) (m) among ``n_directions`` directions of the upper
    half sphere (a Fibonacci lattice, z >= 0, with +z and the four horizontal axes) at
    which the object at ``x`` clears the obstacles by ``clearance`` (m); zeros if it
    already does. Each direction that frees the object within the best length so far is
    scanned and bisected as in :func:`least_shift`."""
    k = np.arange(n_directions) + 0.5
    z = k / n_directions
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    r = np.sqrt(1.0 - z * z)
    dirs = np.vstack([[[0, 0, 1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]],
                      np.stack([r * np.cos(phi), r * np.sin(phi), z], 1)])
    x = np.asarray(x, dtype=float)[:7]
    grown = test.with_margin(test.margin + clearance)
    if not grown.in_collision(x[None])[0]:
        return np.zeros(3)
    best, best_dir = max_shift, None
    for u in dirs:
        y = x.copy()
        y[:3] += best * u
        if grown.in_collision(y[None])[0]:
            continue
        t = least_shift(test, x, u, clearance, tol, best)
        if t <= best:
            best, best_dir = t, u
    if best_dir is None:
        raise InvalidConfig("max_shift", max_shift,
                            f"a translation that frees the pose {x.tolist()}")
    return best * best_dir
