"""The physical experiment's objects: exact piece unions, mass properties, sim shapes.

Every object is built from the measured facts (:mod:`sfx.bowls.facts`) in its **mesh
frame**, the frame of the authors' meshes, so that ``facts.load().poses[(obj, bowl)]
.pose7()`` places it as they did: origin at the centre of mass (uniform density), axes as
in the meshes. Metres, kilograms.

* ``tennis_ball``: a ball of radius 31.42 mm.
* ``tape_roll``: the **solid** disc that was simulated (no hole): radius 26.85 mm, width
  19.96 mm along body z.
* ``glue_stick``: a solid cylinder, radius 12.93 mm, length 106.14 mm along body z.
* ``banana``: 134.5 mm tip to tip along body y; the centreline is a circular arc of radius
  86.5 mm in the body x-y plane with its centre of curvature on body +x. Chosen section and
  taper (documented, not measured): at ``BANANA_STATIONS`` = 9 stations equally spaced in
  arc angle, ``s = -1 .. 1`` tip to tip, the section is the union of three discs of radius
  ``rho(s)`` centred on the centreline and ``d(s)`` to either side of it in the curvature
  plane (a stadium whose flanks dip by <= 0.15 mm), with
  ``rho(s) = r_tip + (t/2 - r_tip)(1 - s^4)``, ``d(s) = (w - t)/2 (1 - s^4)``,
  ``w = 30.7 mm`` (body x), ``t = 23.3 mm`` (body z), ``r_tip`` =
  ``BANANA_TIP_RADIUS`` = 2 mm; between stations each of the three lines is a
  :class:`sfx.collision.sdf.TaperedSegment` (radius linear between stations). The arc's half angle
  ``asin((134.5/2 - r_tip) / 86.5) = 49.0 deg`` makes the tips 134.5 mm apart (arc
  97.9 deg, centreline 147.8 mm: the facts give 97-102 deg and ~146 mm). The box is
  47.0 x 134.5 x 23.3 mm: the facts' 54 mm in body x cannot be met together with the
  86.5 mm centreline, 134.5 mm tip to tip and a 30.7 mm section symmetric about the
  centreline (the mesh's tips must curl further in); the 23.6 mm height is the mesh's
  two printed halves, not quite flat. The exponent 4 gives a body that is full over most
  of its length, like the mesh: its volume (64.4 cm^3) gives 32 g at 0.50 g/cm^3, close
  to the printed tori's 0.475 g/cm^3, and its centre of mass lies 80.3 mm from the centre
  of curvature (the facts' start pose places the mesh's about 79 mm from it). Where the
  authors' banana touches the plate's corner at its start poses, this one reaches 1.7 mm
  (S, M) / 2.1 mm (L) into the plate: :func:`sfx.bowls.geometry.free_start` moves it
  out by the shortest translation (no lift frees it from a vertical face).
* ``torus_45/60/90/120``: a solid torus (centre-circle and tube radius from the facts)
  about body z with the sector ``cut_deg`` removed by two radial planes through the axis
  (**flat** cut faces: :class:`sfx.collision.sdf.TorusSector`), the gap centred at
  ``gap_azimuth_deg`` about the torus centre, which lies ``(R + a^2/(4R)) sin(alpha/2) /
  (alpha/2)`` (alpha = 360 deg - cut) from the centre of mass toward the gap.

Each :class:`BowlObject` carries the exact kernel description (``pieces``), the mass
(facts) and inertia tensor about the centre of mass (closed forms; the banana's by
integration on a 0.4 mm grid), at most 16 pybullet primitives (``sim_shapes``) that
approximate it for dynamics, and a triangle mesh for pictures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cache

import numpy as np

from sfx.bowls import facts as bowl_facts
from sfx.collision.sdf import (
    Ball,
    Piece,
    SolidCylinder,
    TaperedSegment,
    TorusSector,
    contains_points,
    piece_rows,
    transformed,
)
from sfx.errors import InvalidConfig, UnknownName
from sfx.geometry import Cylinder, Mesh, Pose, Shape, Sphere, capsule_chain, quat_from_z_to
from sfx.objects import ExactBody, G

__all__ = ["OBJECT_NAMES", "BowlObject", "integrate", "make_object"]

OBJECT_NAMES = bowl_facts.OBJECTS + bowl_facts.TORI
"""The four objects and the four cut tori."""
BANANA_TIP_RADIUS = 0.002
"""Radius of the banana's tips (m), chosen."""
BANANA_TAPER_POWER = 4
"""Exponent of the banana's taper ``1 - s^p`` (chosen)."""
BANANA_STATIONS = 9
"""Stations of the banana's section along the arc, tip to tip."""
INTEGRATION_STEP = 0.4e-3
"""Grid step of the banana's mass-property integration (m)."""
TORUS_SIM_CAPSULES = 14
"""Capsules along a torus's arc in its ``sim_shapes`` (plus two cut-face cylinders)."""


@dataclass(frozen=True)
class BowlObject:
    """One object of the physical experiment, in its mesh frame (origin at the centre of
    mass).

    Attributes
    ----------
    name : one of :data:`OBJECT_NAMES`.
    mass : kg (facts).
    volume : m^3 of the modelled solid.
    inertia : (3, 3) inertia tensor about the centre of mass, mesh axes (kg m^2).
    pieces : the exact description for :class:`sfx.collision.sdf.SdfCollision`.
    sim_shapes : <= 16 :mod:`sfx.geometry` primitives approximating it (for pybullet
        dynamics and comparisons; not exact).
    radius : bounding radius about the centre of mass (m).
    dims : the dimensions it was built from (m, deg), by name.
    """

    name: str
    mass: float
    volume: float
    inertia: np.ndarray
    pieces: tuple[Piece, ...]
    sim_shapes: tuple[Shape, ...]
    radius: float
    dims: dict[str, float]

    @property
    def inertia_diagonal(self) -> np.ndarray:
        """Principal moments of inertia (kg m^2), ascending."""
        return np.linalg.eigvalsh(self.inertia)

    @property
    def inertia_frame(self) -> tuple[float, float, float, float]:
        """xyzw quaternion of the principal axes (columns in :attr:`inertia_diagonal`'s
        order) in the mesh frame: pybullet's inertial-frame orientation."""
        from scipy.spatial.transform import Rotation

        _, vecs = np.linalg.eigh(self.inertia)
        if np.linalg.det(vecs) < 0:
            vecs[:, 2] *= -1
        return tuple(float(v) for v in Rotation.from_matrix(vecs).as_quat())

    def model(self, g: float = G, escapes: tuple[np.ndarray, ...] = ()) -> ExactBody:
        """The rigid-body model (E = m g z of the centre of mass, Sec. III): the exact
        :attr:`pieces` for the ``sdf`` backend, :attr:`sim_shapes` for pybullet, the
        pieces' mesh for pictures, and scripted ``escapes`` (waypoints from a start pose
        into the goal region) offered as seed paths."""
        verts, faces = self.mesh()
        return ExactBody(shapes=self.sim_shapes, mass=self.mass, g=g, pieces=self.pieces,
                         bound=self.radius, escapes=tuple(escapes),
                         picture=(Mesh(verts, faces, concave=True),))

    def mesh(self, n: int = 24) -> tuple[np.ndarray, np.ndarray]:
        """A triangle mesh (vertices (V, 3) m, faces (F, 3)) of the pieces for pictures:
        each piece's surface, overlapping where pieces overlap; ``n`` segments around."""
        verts, faces = [], []
        for p in self.pieces:
            v, f = _piece_mesh(p, n)
            faces.append(f + sum(len(x) for x in verts))
            verts.append(v)
        return np.vstack(verts), np.vstack(faces)


def _dim(name: str, fieldname: str, value: object) -> float:
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        x = math.nan
    if not (math.isfinite(x) and x > 0):
        raise InvalidConfig(f"{name}.{fieldname}", value, "a finite number > 0 (m, kg or deg)")
    return x


def make_object(name: str, facts: bowl_facts.Facts | None = None) -> BowlObject:
    """Build object ``name`` (:data:`OBJECT_NAMES`) from ``facts`` (default: the
    recorded facts, :func:`sfx.bowls.facts.load`)."""
    if name not in OBJECT_NAMES:
        raise UnknownName("object", name, OBJECT_NAMES)
    f = facts if facts is not None else bowl_facts.load()
    if name in bowl_facts.TORI:
        t = f.tori[name]
        return _torus(name, *(_dim(name, k, getattr(t, k)) for k in (
            "centre_radius", "tube_radius", "cut_deg", "mass")), float(t.gap_azimuth_deg))
    o = f.objects[name]
    mass = _dim(name, "mass", o.mass)
    dims = {k: _dim(name, k, v) for k, v in o.dims.items()}
    if name == "tennis_ball":
        return _ball(mass, dims["radius"])
    if name in ("tape_roll", "glue_stick"):
        return _cylinder(name, mass, dims["radius"],
                         dims["width"] if name == "tape_roll" else dims["length"])
    return _banana(mass, dims["length"], dims["bend_radius"], dims["width"],
                   dims["thickness"])


# ----------------------------------------------------------------------------- builders


def _ball(mass: float, r: float) -> BowlObject:
    return BowlObject("tennis_ball", mass, 4.0 / 3.0 * math.pi * r**3,
                      np.eye(3) * 0.4 * mass * r * r, (Ball((0.0, 0.0, 0.0), r),),
                      (Sphere(r),), r, {"radius": r})


def _cylinder(name: str, mass: float, r: float, length: float) -> BowlObject:
    side = mass * (3 * r * r + length * length) / 12.0
    inertia = np.diag([side, side, 0.5 * mass * r * r])
    key = "width" if name == "tape_roll" else "length"
    return BowlObject(name, mass, math.pi * r * r * length, inertia,
                      (SolidCylinder(r, length),), (Cylinder(r, length),),
                      math.hypot(r, 0.5 * length), {"radius": r, key: length})


def torus_sector_properties(big: float, a: float, phi0: float, phi1: float
                            ) -> tuple[float, np.ndarray, np.ndarray]:
    """Closed-form volume (m^3), centroid (3,) and second moments ``int p p^T dV``
    (3, 3) about the torus centre of the solid torus sector ``phi0..phi1`` (flat cuts)."""
    span = phi1 - phi0
    disc2 = math.pi * a**4 / 4.0  # int u^2 over the tube's disc
    vol = span * math.pi * a * a * big
    m1 = math.pi * a * a * big * big + disc2  # int (R + u)^2
    first = np.array([m1 * (math.sin(phi1) - math.sin(phi0)),
                      m1 * (math.cos(phi0) - math.cos(phi1)), 0.0])
    k3 = math.pi * a * a * big**3 + 3.0 * big * disc2  # int (R + u)^3
    s2 = (math.sin(2 * phi1) - math.sin(2 * phi0)) / 4.0
    xx, yy = k3 * (span / 2 + s2), k3 * (span / 2 - s2)
    xy = k3 * (math.sin(phi1) ** 2 - math.sin(phi0) ** 2) / 2.0
    zz = span * big * disc2
    return vol, first / vol, np.array([[xx, xy, 0.0], [xy, yy, 0.0], [0.0, 0.0, zz]])


def _inertia(mass: float, volume: float, second: np.ndarray, com: np.ndarray) -> np.ndarray:
    """Inertia about the centre of mass from second moments about the origin."""
    s = second * mass / volume - mass * np.outer(com, com)  # central second moments
    return np.trace(s) * np.eye(3) - s


def _shift_shape(s: Shape, pose: Pose) -> Shape:
    return replace(s, pose=pose.compose(s.pose))


def _torus(name: str, big: float, a: float, cut_deg: float, mass: float,
           gap_deg: float) -> BowlObject:
    if a >= big:
        raise InvalidConfig(f"{name}.tube_radius", a, f"< the centre-circle radius {big}")
    if cut_deg >= 360.0:
        raise InvalidConfig(f"{name}.cut_deg", cut_deg, "a cut in (0, 360) degrees")
    gap, cut = math.radians(gap_deg), math.radians(cut_deg)
    phi0, phi1 = gap + 0.5 * cut, gap + 2 * math.pi - 0.5 * cut
    vol, com, second = torus_sector_properties(big, a, phi0, phi1)
    inertia = _inertia(mass, vol, second, com)
    shift = Pose(tuple(-com))
    pieces = (transformed(TorusSector(big, a, phi0, phi1), shift),)
    sim = [_shift_shape(s, shift) for s in torus_sim_shapes(big, a, phi0, phi1)]
    phis = np.linspace(phi0, phi1, 7201)
    circle = np.stack([big * np.cos(phis), big * np.sin(phis), np.zeros_like(phis)], 1) - com
    radius = float(np.linalg.norm(circle, axis=1).max()) + a + 1e-6
    dims = {"centre_radius": big, "tube_radius": a, "cut_deg": cut_deg,
            "gap_azimuth_deg": gap_deg, "centroid_offset": float(np.linalg.norm(com[:2]))}
    return BowlObject(name, mass, vol, inertia, pieces, tuple(sim), radius, dims)


def banana_pieces(length: float, bend: float, width: float, thickness: float,
                  tip: float = BANANA_TIP_RADIUS, power: float = BANANA_TAPER_POWER,
                  stations: int = BANANA_STATIONS) -> tuple[list[TaperedSegment], dict]:
    """The banana's pieces with the centre of curvature at the origin (the banana on -x),
    and the arc's half angle and station data (see the module)."""
    rho_max, d_max = 0.5 * thickness, 0.5 * (width - thickness)
    if d_max < 0:
        raise InvalidConfig("banana.width", width, f">= the thickness {thickness} (m)")
    if not tip < rho_max:
        raise InvalidConfig("banana tip radius", tip, f"< half the thickness {rho_max} (m)")
    reach = 0.5 * length - tip
    if not 0 < reach < bend:
        raise InvalidConfig("banana.bend_radius", bend,
                            f"> half the tip-to-tip length minus the tip radius ({reach} m)")
    alpha = math.asin(reach / bend)
    s = np.linspace(-1.0, 1.0, stations)
    taper = 1.0 - np.abs(s) ** power
    rho, d = tip + (rho_max - tip) * taper, d_max * taper
    phi = s * alpha
    out = np.stack([-np.cos(phi), np.sin(phi), np.zeros_like(phi)], 1)
    pieces = []
    for side in (-1.0, 0.0, 1.0):
        pts = (bend + side * d)[:, None] * out
        for k in range(stations - 1):
            pieces.append(TaperedSegment(tuple(pts[k]), tuple(pts[k + 1]), rho[k], rho[k + 1]))
    info = {"half_angle": alpha, "s": s, "rho": rho, "d": d, "out": out}
    return pieces, info


@cache
def _banana_properties(length: float, bend: float, width: float, thickness: float
                       ) -> tuple[float, np.ndarray, np.ndarray]:
    pieces, _ = banana_pieces(length, bend, width, thickness)
    return integrate(pieces, INTEGRATION_STEP)


def _banana(mass: float, length: float, bend: float, width: float,
            thickness: float) -> BowlObject:
    pieces, info = banana_pieces(length, bend, width, thickness)
    vol, com, second = _banana_properties(length, bend, width, thickness)
    com = np.array([com[0], 0.0, 0.0])  # y and z vanish by symmetry (the grid's are ~1e-7)
    inertia = _inertia(mass, vol, second, com)
    inertia[0, 1] = inertia[1, 0] = inertia[0, 2] = inertia[2, 0] = 0.0
    inertia[1, 2] = inertia[2, 1] = 0.0  # symmetric about y = 0 and z = 0
    shift = Pose(tuple(-com))
    body = tuple(transformed(p, shift) for p in pieces)
    sim = [_shift_shape(s, shift) for s in banana_sim_shapes(pieces)]
    radius = max(max(np.linalg.norm(p.a) + p.ra, np.linalg.norm(p.b) + p.rb) for p in body)
    dims = {"length": length, "bend_radius": bend, "width": width, "thickness": thickness,
            "tip_radius": BANANA_TIP_RADIUS, "half_angle_deg": math.degrees(info["half_angle"]),
            "centre_of_curvature_x": float(-com[0])}
    return BowlObject("banana", mass, vol, inertia, body, tuple(sim), float(radius), dims)


def torus_sim_shapes(big: float, a: float, phi0: float, phi1: float,
                     n_capsules: int = TORUS_SIM_CAPSULES) -> list[Shape]:
    """The torus sector ``phi0..phi1`` (centre at the origin, axis z) as pybullet
    primitives for dynamics: at each cut a cylinder of the tube radius and length ``a``
    along the tangent, its outer face in the cut plane (the flat cut faces exact); between
    them a chain of ``n_capsules`` capsules of the tube radius whose inner vertices lie at
    ``2 / (1 + cos(d / 2))`` times the centre radius (d: the chords' angle) (the chords
    straddle the centre circle: within +-0.35 mm of it for 14 capsules over 315 deg; the
    chain's first and last vertex, the cylinders' inner face centres, lie
    sqrt(R^2 + a^2) - R = 1.3 mm outside it)."""
    ends, shapes = [], []
    for phi, into in ((phi0, 1.0), (phi1, -1.0)):
        tangent = np.array([-math.sin(phi), math.cos(phi), 0.0]) * into
        foot = big * np.array([math.cos(phi), math.sin(phi), 0.0])
        shapes.append(Cylinder(a, a, pose=Pose(tuple(foot + 0.5 * a * tangent),
                                               quat_from_z_to(tangent))))
        ends.append(foot + a * tangent)
    gap = math.atan2(a, big)
    inner = np.linspace(phi0 + gap, phi1 - gap, n_capsules + 1)[1:-1]
    f = 2.0 / (1.0 + math.cos(0.5 * (inner[1] - inner[0]))) if len(inner) > 1 else 1.0
    ring = f * big * np.stack([np.cos(inner), np.sin(inner), np.zeros_like(inner)], 1)
    return shapes + capsule_chain(np.vstack([ends[0], ring, ends[1]]), a)


SPHERE_POINTS = 96
"""Points per ball of the banana's sim hulls (a Fibonacci lattice)."""


def _sphere_lattice(n: int) -> tuple[np.ndarray, float]:
    """``n`` unit vectors (a Fibonacci lattice) scaled so that their hull's facets
    straddle the unit sphere, and the largest distance of the hull from the sphere."""
    from scipy.spatial import ConvexHull

    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    r = np.sqrt(1.0 - z * z)
    u = np.stack([r * np.cos(phi), r * np.sin(phi), z], 1)
    d_min = float(-ConvexHull(u).equations[:, 3].max())  # nearest facet plane
    f = 2.0 / (1.0 + d_min)
    return f * u, f - 1.0


def banana_sim_shapes(pieces: list[TaperedSegment]) -> list[Shape]:
    """The banana for dynamics: between consecutive stations, the convex hull of the six
    end balls of its three tapered segments (:func:`banana_pieces`, their order), as a
    convex :class:`~sfx.geometry.Mesh` (balls sampled by :data:`SPHERE_POINTS` points,
    scaled so that the hull straddles them: within +-1.4 % of a ball's radius, 0.16 mm).
    The hull of the balls contains the three segments' union and fills the section's
    flanks (<= 0.15 mm); pybullet erodes and re-inflates it by its hull margin."""
    from scipy.spatial import ConvexHull

    unit, _ = _sphere_lattice(SPHERE_POINTS)
    n = len(pieces) // 3
    out: list[Shape] = []
    for k in range(n):
        segs = [pieces[line * n + k] for line in range(3)]
        pts = np.vstack([np.asarray(c) + r * unit for s in segs
                         for c, r in ((s.a, s.ra), (s.b, s.rb))])
        hull = ConvexHull(pts)
        v = pts[hull.vertices]
        out.append(Mesh(v, ConvexHull(v).simplices, concave=False))
    return out


def integrate(pieces: list[Piece] | tuple[Piece, ...], step: float
              ) -> tuple[float, np.ndarray, np.ndarray]:
    """Volume (m^3), centroid (3,) and second moments ``int p p^T dV`` (3, 3) of the
    union of ``pieces`` by the midpoint rule on a grid of ``step`` (m), uniform density."""
    rows = piece_rows(pieces)
    lo = rows[:, 17:20] - rows[:, 20:21]
    hi = rows[:, 17:20] + rows[:, 20:21]
    seg = rows[:, 0] == 0  # tapered segments: the box of the two end balls is exact
    ends = np.stack([rows[seg, 1:4] - rows[seg, 7:8], rows[seg, 4:7] - rows[seg, 8:9],
                     rows[seg, 1:4] + rows[seg, 7:8], rows[seg, 4:7] + rows[seg, 8:9]])
    lo[seg], hi[seg] = ends.min(0), ends.max(0)
    lo, hi = lo.min(0), hi.max(0)
    # a grid centred on the box: a shape symmetric about its box centre integrates to a
    # symmetric set of points
    n = np.ceil((hi - lo) / step).astype(int)
    axes = [0.5 * (lo[k] + hi[k]) + (np.arange(n[k]) - 0.5 * (n[k] - 1)) * step
            for k in range(3)]
    gy, gz = np.meshgrid(axes[1], axes[2], indexing="ij")
    plane = np.stack([np.zeros(gy.size), gy.ravel(), gz.ravel()], 1)
    n, first, second = 0, np.zeros(3), np.zeros((3, 3))
    for x in axes[0]:
        plane[:, 0] = x
        pts = plane[contains_points(plane, rows)]
        n += len(pts)
        first += pts.sum(0)
        second += pts.T @ pts
    cell = step**3
    return n * cell, first / max(n, 1), second * cell


# ----------------------------------------------------------------------------- meshes


def _grid(points: np.ndarray, offset: int = 0) -> np.ndarray:
    """Faces joining rings ``points`` (rows, cols, 3), cols closed around."""
    rows, cols = points.shape[:2]
    i, j = np.meshgrid(np.arange(rows - 1), np.arange(cols), indexing="ij")
    a = i * cols + j
    b = i * cols + (j + 1) % cols
    c, d = a + cols, b + cols
    return offset + np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3),
                                    np.stack([a, d, c], -1).reshape(-1, 3)])


def _piece_mesh(p: Piece, n: int) -> tuple[np.ndarray, np.ndarray]:
    psi = 2 * math.pi * np.arange(n) / n
    if isinstance(p, Ball | TaperedSegment):
        a = np.asarray(p.centre if isinstance(p, Ball) else p.a)
        b = a if isinstance(p, Ball) else np.asarray(p.b)
        ra, rb = (p.radius, p.radius) if isinstance(p, Ball) else (p.ra, p.rb)
        e = b - a
        length = float(np.linalg.norm(e))
        e = e / length if length > 0 else np.array([0.0, 0.0, 1.0])
        k = (rb - ra) / length if length > 0 else 0.0
        t_star = math.acos(min(max(k, -1.0), 1.0))
        n1 = np.cross(e, [1.0, 0.0, 0.0] if abs(e[0]) < 0.9 else [0.0, 1.0, 0.0])
        n1 /= np.linalg.norm(n1)
        n2 = np.cross(e, n1)
        th = np.concatenate([np.linspace(0, t_star, n // 2), np.linspace(t_star, math.pi, n // 2)])
        u = (-np.cos(th)[:, None, None] * e + np.sin(th)[:, None, None]
             * (np.cos(psi)[None, :, None] * n1 + np.sin(psi)[None, :, None] * n2))
        centre = np.where(np.arange(len(th))[:, None, None] < n // 2, a, b)
        radius = np.where(np.arange(len(th)) < n // 2, ra, rb)[:, None, None]
        pts = centre + radius * u
        return pts.reshape(-1, 3), _grid(pts)
    if isinstance(p, SolidCylinder):
        r, h = p.radius, 0.5 * p.length
        rad = np.array([0.0, r, r, 0.0])
        z = np.array([-h, -h, h, h])
        pts = np.stack([rad[:, None] * np.cos(psi), rad[:, None] * np.sin(psi),
                        np.repeat(z[:, None], n, 1)], -1)
        return p.pose.apply(pts.reshape(-1, 3)), _grid(pts)
    span = p.phi1 - p.phi0
    phi = p.phi0 + span * np.arange(max(n, int(n * span / math.pi)) + 1) / max(
        n, int(n * span / math.pi))
    rho = p.major + p.minor * np.cos(psi)
    ring = np.stack([rho[None, :] * np.cos(phi)[:, None], rho[None, :] * np.sin(phi)[:, None],
                     np.repeat((p.minor * np.sin(psi))[None, :], len(phi), 0)], -1)
    if span < 2 * math.pi - 1e-9:  # flat caps: shrink the first and last rings to centres
        ends = [np.array([p.major * math.cos(f), p.major * math.sin(f), 0.0]) for f in
                (phi[0], phi[-1])]
        ring = np.concatenate([np.repeat(ends[0][None, None], n, 1), ring,
                               np.repeat(ends[1][None, None], n, 1)])
    return p.pose.apply(ring.reshape(-1, 3)), _grid(ring)
