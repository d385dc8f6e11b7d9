"""Shape descriptions for collision worlds.

Conventions used everywhere in :mod:`sfx`:

* SI units: lengths in metres, angles in radians.
* Quaternions are ``(x, y, z, w)``, scalar last: pybullet's order (and the default of
  ``scipy.spatial.transform.Rotation.from_quat``), not the ``(w, x, y, z)`` of Eigen or
  MuJoCo.
* A 7-vector pose is ``[x, y, z, qx, qy, qz, qw]``.
* Every shape carries a :class:`Pose`: the pose of the shape in its parent body frame.
  Capsules and cylinders have their axis along the local ``z`` axis.

All shapes are frozen dataclasses validated at construction: a bad value raises
``ValueError`` naming the field, the value and what would be valid.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from sfx.objects.quaternion import quat_from_z_to, quat_multiply, quat_rotate

__all__ = [
    "Box",
    "Capsule",
    "Cylinder",
    "Frustum",
    "Mesh",
    "Pose",
    "Shape",
    "Sphere",
    "aabb",
    "bounding_radius",
    "capsule_chain",
    "inside_any",
    "mass_properties",
    "min_feature_size",
    "quat_from_z_to",
    "quat_multiply",
    "quat_rotate",
    "segment_distance",
    "torus_capsules",
]


def _finite_vector(owner: str, name: str, value: object, n: int) -> tuple[float, ...]:
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{name} = {value!r}: must be {n} finite numbers") from None
    if arr.size != n or not np.all(np.isfinite(arr)):
        raise ValueError(f"{owner}.{name} = {value!r}: must be {n} finite numbers")
    return tuple(float(x) for x in arr)


def _positive(owner: str, name: str, value: object) -> float:
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{name} = {value!r}: must be a finite number > 0") from None
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"{owner}.{name} = {value!r}: must be a finite number > 0")
    return x


# quaternions: one module, sfx.objects.quaternion (re-exported here)


# --------------------------------------------------------------------------- shapes


@dataclass(frozen=True)
class Pose:
    """Rigid transform: position (m) and unit quaternion in xyzw order.

    The quaternion is normalised at construction.
    """

    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        pos = _finite_vector("Pose", "pos", self.pos, 3)
        quat = np.array(_finite_vector("Pose", "quat", self.quat, 4))
        norm = float(np.linalg.norm(quat))
        if norm < 1e-9:
            raise ValueError(f"Pose.quat = {self.quat!r}: must be a non-zero xyzw quaternion")
        object.__setattr__(self, "pos", pos)
        object.__setattr__(self, "quat", tuple(float(x) for x in quat / norm))

    @classmethod
    def from_array(cls, pose7: Sequence[float]) -> Pose:
        """Build from a 7-vector ``[x, y, z, qx, qy, qz, qw]``."""
        a = np.asarray(pose7, dtype=float).reshape(-1)
        if a.size != 7:
            raise ValueError(f"pose7 = {pose7!r}: must have 7 entries [x, y, z, qx, qy, qz, qw]")
        return cls(tuple(a[:3]), tuple(a[3:]))  # type: ignore[arg-type]

    def as_array(self) -> np.ndarray:
        """The 7-vector ``[x, y, z, qx, qy, qz, qw]``."""
        return np.array(self.pos + self.quat)

    def compose(self, other: Pose) -> Pose:
        """``self * other``: ``other`` expressed in the frame of ``self``'s parent."""
        pos = np.asarray(self.pos) + quat_rotate(self.quat, np.asarray(other.pos))
        return Pose(tuple(pos), quat_multiply(self.quat, other.quat))  # type: ignore[arg-type]

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Map points (..., 3) from this frame to the parent frame."""
        return quat_rotate(self.quat, points) + np.asarray(self.pos)


@dataclass(frozen=True)
class Sphere:
    """Sphere of ``radius`` (m) centred at ``pose.pos``."""

    radius: float
    pose: Pose = field(default_factory=Pose, kw_only=True)

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive("Sphere", "radius", self.radius))


@dataclass(frozen=True)
class Capsule:
    """Capsule along local z: ``length`` (m) between the two hemisphere centres.

    ``length`` is pybullet's ``GEOM_CAPSULE`` height; the total extent is
    ``length + 2 * radius``.
    """

    radius: float
    length: float
    pose: Pose = field(default_factory=Pose, kw_only=True)

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive("Capsule", "radius", self.radius))
        object.__setattr__(self, "length", _positive("Capsule", "length", self.length))

    def endpoints(self) -> np.ndarray:
        """The two hemisphere centres (2, 3) in the parent frame."""
        h = 0.5 * self.length
        return self.pose.apply(np.array([[0.0, 0.0, -h], [0.0, 0.0, h]]))


@dataclass(frozen=True)
class Cylinder:
    """Solid cylinder along local z, ``length`` (m) between its flat faces."""

    radius: float
    length: float
    pose: Pose = field(default_factory=Pose, kw_only=True)

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive("Cylinder", "radius", self.radius))
        object.__setattr__(self, "length", _positive("Cylinder", "length", self.length))


@dataclass(frozen=True)
class Box:
    """Box with ``half_extents`` (m) along the local axes."""

    half_extents: tuple[float, float, float]
    pose: Pose = field(default_factory=Pose, kw_only=True)

    def __post_init__(self) -> None:
        he = _finite_vector("Box", "half_extents", self.half_extents, 3)
        if min(he) <= 0.0:
            raise ValueError(
                f"Box.half_extents = {self.half_extents!r}: must be 3 finite numbers > 0"
            )
        object.__setattr__(self, "half_extents", he)


@dataclass(frozen=True, eq=False)
class Mesh:
    """Triangle mesh: ``vertices`` (V, 3) in m, ``faces`` (F, 3) vertex indices.

    ``concave=False`` makes pybullet use the convex hull of the vertices (holes vanish).
    ``concave=True`` keeps the exact triangles (``GEOM_FORCE_CONCAVE_TRIMESH``); it is a
    *surface*: a point strictly inside a closed concave mesh is not in collision. Concave
    meshes are only allowed in static obstacles. Compared and hashed by identity.
    """

    vertices: np.ndarray
    faces: np.ndarray
    concave: bool = False
    pose: Pose = field(default_factory=Pose, kw_only=True)

    def __post_init__(self) -> None:
        v = np.array(self.vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 3 or not np.all(np.isfinite(v)):
            raise ValueError(
                f"Mesh.vertices with shape {v.shape}: must be a finite (V, 3) array, V >= 3"
            )
        f = np.array(self.faces)
        if (
            f.ndim != 2
            or f.shape[1] != 3
            or f.shape[0] < 1
            or not np.issubdtype(f.dtype, np.integer)
        ):
            raise ValueError(
                f"Mesh.faces with shape {f.shape} and dtype {f.dtype}: "
                "must be an integer (F, 3) array, F >= 1"
            )
        if f.min() < 0 or f.max() >= v.shape[0]:
            raise ValueError(
                f"Mesh.faces index range [{f.min()}, {f.max()}]: must lie in [0, {v.shape[0] - 1}]"
            )
        v.setflags(write=False)
        f = f.astype(np.int64)
        f.setflags(write=False)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)
        object.__setattr__(self, "concave", bool(self.concave))


@dataclass(frozen=True)
class Frustum:
    """A solid conical frustum about the local ``z`` axis: radius ``bottom`` (m) at z = 0,
    ``top`` at z = ``height``. Exact backends test it analytically
    (:mod:`sfx.collision.frustum`); pybullet gets :meth:`hull`, a convex hull of
    ``sides`` facets that circumscribes it.
    """

    bottom: float
    top: float
    height: float
    pose: Pose = field(default_factory=Pose, kw_only=True)
    sides: int = field(default=64, kw_only=True)

    def __post_init__(self) -> None:
        for name in ("bottom", "top", "height"):
            object.__setattr__(self, name, _positive("Frustum", name, getattr(self, name)))
        if int(self.sides) != self.sides or self.sides < 3:
            raise ValueError(f"Frustum.sides = {self.sides!r}: must be an integer >= 3")

    def radius_at(self, z: float) -> float:
        """Radius (m) at height z (local frame)."""
        return self.bottom + (self.top - self.bottom) * z / self.height

    def hull(self) -> Mesh:
        """The circumscribing convex hull with ``sides`` facets (outward faces)."""
        n = int(self.sides)
        phi = 2.0 * math.pi * (np.arange(n) + 0.5) / n
        out = 1.0 / math.cos(math.pi / n)
        rings = [np.stack([r * out * np.cos(phi), r * out * np.sin(phi), np.full(n, z)], 1)
                 for r, z in ((self.bottom, 0.0), (self.top, self.height))]
        v = np.concatenate(rings)
        faces = [[0, i + 1, i] for i in range(1, n - 1)]  # outward normals: -z at the base
        faces += [[n, n + i, n + i + 1] for i in range(1, n - 1)]
        for i in range(n):
            j = (i + 1) % n
            faces += [[i, j, n + j], [i, n + j, n + i]]
        return Mesh(v, np.asarray(faces, dtype=np.int64), pose=self.pose)


Shape = Sphere | Capsule | Cylinder | Box | Mesh | Frustum
"""Any shape accepted by :class:`sfx.world.CollisionWorld`."""


# --------------------------------------------------------------------------- builders


def torus_capsules(
    major_radius: float,
    minor_radius: float,
    n_segments: int,
    pose: Pose | None = None,
    sector: tuple[float, float] = (0.0, 2.0 * math.pi),
) -> list[Capsule]:
    """Approximate a torus (or a sector of it) by a ring of capsules.

    The centre circle of radius ``major_radius`` lies in the xy plane of ``pose`` (the
    torus axis is ``pose``'s z axis). It is split into ``n_segments`` equal arcs of the
    angular ``sector`` ``(start, end)`` (rad, from the x axis); each arc becomes a capsule
    of ``minor_radius`` whose length is the chord, so that neighbouring capsules' end
    spheres meet on the centre circle. A ring with a cut-out is a sector smaller than
    ``2 pi``.

    Returns
    -------
    list of Capsule
        Poses expressed in the parent frame of ``pose``.
    """
    major = _positive("torus_capsules", "major_radius", major_radius)
    minor = _positive("torus_capsules", "minor_radius", minor_radius)
    if int(n_segments) != n_segments or n_segments < 1:
        raise ValueError(f"torus_capsules.n_segments = {n_segments!r}: must be an integer >= 1")
    start, end = (float(x) for x in sector)
    span = end - start
    if not (math.isfinite(span) and 0.0 < span <= 2.0 * math.pi + 1e-12):
        raise ValueError(
            f"torus_capsules.sector = {sector!r}: must be (start, end) with 0 < end - start <= 2 pi"
        )
    base = pose if pose is not None else Pose()
    angles = start + span * np.arange(n_segments + 1) / n_segments
    pts = np.stack([major * np.cos(angles), major * np.sin(angles), np.zeros_like(angles)], 1)
    return capsule_chain(pts, minor, pose=base)


def capsule_chain(
    points: np.ndarray | Sequence[Sequence[float]], radius: float, pose: Pose | None = None
) -> list[Capsule]:
    """Capsules of ``radius`` along the polyline ``points`` (P, 3), one per segment.

    Segment ``i`` joins ``points[i]`` and ``points[i + 1]`` (hemisphere centres), so the
    union of the capsules is the polyline swept by a ball of ``radius``. ``pose`` (default
    identity) maps the points' frame to the parent frame.
    """
    r = _positive("capsule_chain", "radius", radius)
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 2 or not np.all(np.isfinite(pts)):
        raise ValueError(
            f"capsule_chain.points with shape {pts.shape}: must be a finite (P, 3) array, P >= 2"
        )
    base = pose if pose is not None else Pose()
    caps = []
    for i in range(len(pts) - 1):
        d = pts[i + 1] - pts[i]
        length = float(np.linalg.norm(d))
        if length <= 0.0:
            raise ValueError(
                f"capsule_chain.points[{i}] == points[{i + 1}]: segments need length > 0"
            )
        local = Pose(tuple(0.5 * (pts[i] + pts[i + 1])), quat_from_z_to(d))  # type: ignore[arg-type]
        caps.append(Capsule(r, length, pose=base.compose(local)))
    return caps


# --------------------------------------------------------------------------- measures


def _check_shapes(shapes: Sequence[Shape], who: str) -> None:
    if len(shapes) == 0:
        raise ValueError(f"{who}: shapes is empty: need at least one shape")
    for s in shapes:
        if not isinstance(s, Sphere | Capsule | Cylinder | Box | Mesh | Frustum):
            raise ValueError(
                f"{who}: {s!r} is not a shape: valid are Sphere, Capsule, Cylinder, Box, Mesh"
            )


def _box_corners(he: Sequence[float]) -> np.ndarray:
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    return signs * np.asarray(he)


def _extent(shape: Shape, pose: Pose) -> tuple[np.ndarray, np.ndarray]:
    """Exact world AABB of one shape whose parent frame is at ``pose``."""
    p = pose.compose(shape.pose)
    c = np.asarray(p.pos)
    if isinstance(shape, Sphere):
        return c - shape.radius, c + shape.radius
    if isinstance(shape, Capsule):
        e = p.apply(np.array([[0, 0, -0.5 * shape.length], [0, 0, 0.5 * shape.length]]))
        return e.min(0) - shape.radius, e.max(0) + shape.radius
    if isinstance(shape, Cylinder):
        a = quat_rotate(p.quat, np.array([0.0, 0.0, 1.0]))
        half = 0.5 * shape.length * np.abs(a) + shape.radius * np.sqrt(np.clip(1 - a * a, 0, 1))
        return c - half, c + half
    if isinstance(shape, Box):
        pts = p.apply(_box_corners(shape.half_extents))
    elif isinstance(shape, Frustum):
        pts = p.apply(shape.hull().vertices)
    else:
        pts = p.apply(shape.vertices)
    return pts.min(0), pts.max(0)


def aabb(shapes: Sequence[Shape], pose: Pose | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Exact axis-aligned bounding box ``(low, high)`` of ``shapes`` placed at ``pose``."""
    _check_shapes(shapes, "aabb")
    base = pose if pose is not None else Pose()
    lows, highs = zip(*(_extent(s, base) for s in shapes), strict=True)
    return np.min(lows, axis=0), np.max(highs, axis=0)


def _farthest(shape: Shape) -> float:
    p = shape.pose
    if isinstance(shape, Sphere):
        return float(np.linalg.norm(p.pos)) + shape.radius
    if isinstance(shape, Capsule):
        return float(np.linalg.norm(shape.endpoints(), axis=1).max()) + shape.radius
    if isinstance(shape, Cylinder):
        a = quat_rotate(p.quat, np.array([0.0, 0.0, 1.0]))
        best = 0.0
        for s in (-0.5, 0.5):
            rim = np.asarray(p.pos) + s * shape.length * a
            along = float(rim @ a)
            perp = float(np.linalg.norm(rim - along * a))
            best = max(best, math.hypot(along, perp + shape.radius))
        return best
    if isinstance(shape, Box):
        return float(np.linalg.norm(p.apply(_box_corners(shape.half_extents)), axis=1).max())
    if isinstance(shape, Frustum):
        return float(np.linalg.norm(p.apply(shape.hull().vertices), axis=1).max())
    return float(np.linalg.norm(p.apply(shape.vertices), axis=1).max())


def bounding_radius(shapes: Sequence[Shape]) -> float:
    """Radius (m) of the smallest origin-centred sphere containing all ``shapes``."""
    _check_shapes(shapes, "bounding_radius")
    return max(_farthest(s) for s in shapes)


def _thickness(shape: Shape) -> float:
    if isinstance(shape, Sphere | Capsule):
        return 2.0 * shape.radius
    if isinstance(shape, Cylinder):
        return min(2.0 * shape.radius, shape.length)
    if isinstance(shape, Box):
        return 2.0 * min(shape.half_extents)
    if isinstance(shape, Frustum):
        return min(2.0 * min(shape.bottom, shape.top), shape.height)
    v = shape.vertices
    return float((v.max(0) - v.min(0)).min())


def min_feature_size(shapes: Sequence[Shape]) -> float:
    """Smallest thickness (m) of any shape, to choose a motion-checking resolution.

    ``2 r`` for spheres and capsules, ``min(2 r, length)`` for cylinders (a flat disc is
    thin), ``2 min(half_extents)`` for boxes and the smallest side of the local bounding
    box for meshes (0 for a planar mesh).
    """
    _check_shapes(shapes, "min_feature_size")
    return min(_thickness(s) for s in shapes)


_EPS = 1e-15


def segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray
                     ) -> np.ndarray:
    """Distance between segments p1-q1 and p2-q2 (broadcasting over leading axes)."""
    p1, q1, p2, q2 = np.broadcast_arrays(p1, q1, p2, q2)
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("...i,...i->...", d1, d1)
    e = np.einsum("...i,...i->...", d2, d2)
    f = np.einsum("...i,...i->...", d2, r)
    c = np.einsum("...i,...i->...", d1, r)
    b = np.einsum("...i,...i->...", d1, d2)
    pa, pe = a <= _EPS, e <= _EPS
    a_s, e_s = np.where(pa, 1.0, a), np.where(pe, 1.0, e)
    denom = a * e - b * b
    # general case (both proper segments)
    s = np.where(denom > _EPS * a * e, np.clip((b * f - c * e) / np.where(denom > 0, denom, 1.0),
                                              0.0, 1.0), 0.0)
    t = (b * s + f) / e_s
    s = np.where(t < 0.0, np.clip(-c / a_s, 0.0, 1.0), s)
    s = np.where(t > 1.0, np.clip((b - c) / a_s, 0.0, 1.0), s)
    t = np.clip(t, 0.0, 1.0)
    # segment 2 a point
    s = np.where(pe & ~pa, np.clip(-c / a_s, 0.0, 1.0), s)
    t = np.where(pe, 0.0, t)
    # segment 1 a point
    t = np.where(pa & ~pe, np.clip(f / e_s, 0.0, 1.0), t)
    s = np.where(pa, 0.0, s)
    diff = (p1 + s[..., None] * d1) - (p2 + t[..., None] * d2)
    out: np.ndarray = np.sqrt(np.einsum("...i,...i->...", diff, diff))
    return out


def inside_any(shapes: Sequence[Shape], pts: np.ndarray) -> np.ndarray:
    """Whether points (N, 3) (m) lie in the union of primitive shapes (spheres, capsules,
    cylinders, boxes; exact, numpy)."""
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
            hit |= ((np.abs(p[:, 2]) <= 0.5 * s.length)
                    & (p[:, 0] ** 2 + p[:, 1] ** 2 <= s.radius ** 2))
        elif isinstance(s, Box):
            hit |= np.all(np.abs(p) <= np.asarray(s.half_extents), axis=1)
        else:
            raise TypeError(f"inside_any: {type(s).__name__} is not a primitive")
    return hit


def mass_properties(shapes: Sequence[Shape], mass: float, step: float = 1e-3
                    ) -> tuple[np.ndarray, tuple[float, ...]]:
    """Centre of mass (3,) (m) and inertia diagonal about it (kg m^2) of ``mass`` (kg)
    spread uniformly over the union of the shapes, sampled at the cell centres of a
    ``step`` (m) grid (principal axes where the shapes are symmetric about their model
    axes). Moved here from the old bowl scenario, which no longer uses primitives."""
    lo, hi = aabb(shapes)
    axes = [np.arange(a + 0.5 * step, b, step) for a, b in zip(lo, hi, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    pts = grid[inside_any(shapes, grid)]
    com = pts.mean(0)
    sq = (pts - com) ** 2
    inertia = mass * np.array([sq[:, 1] + sq[:, 2], sq[:, 0] + sq[:, 2],
                               sq[:, 0] + sq[:, 1]]).mean(1)
    return com, tuple(float(v) for v in inertia)
