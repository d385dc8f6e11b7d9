"""Exact collision tests in a 2D workspace: convex polygons against convex polygons.

For models whose C-space says ``workspace_dim == 2`` and whose geometry is rigid parts
made of prisms about the plane z = 0 (:class:`~sfx.objects.planar.PlanarBody`), posed by
rotations about z, among obstacles of a :class:`~sfx.collision.world.CollisionWorld` that
are prisms or boxes standing on the same plane (rotated about z only, spanning the
object's depth). In that setting the 3D test is the 2D test of the polygons, done here
exactly and compiled:

* each shape becomes the convex hull of its vertices projected onto the plane (the
  prism's cross-section; a box's rectangle);
* two convex polygons intersect iff no edge normal of either separates them (the
  separating axis theorem); touching counts as a collision (closed sets), a strictly
  positive gap along some normal as free;
* pairs are screened by bounding circles first.

Edges are sampled by the problem at its resolution (no exact swept test). The tests
check this against pybullet on the extruded prisms and against an independent numpy
oracle (segment crossings and point-in-polygon).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sfx.collision.base import CollisionBase, UnsupportedBackend
from sfx.geometry import Box, Mesh, Pose, Shape
from sfx.objects.base import ObjectModel, RigidParts

__all__ = ["PlanarCollision", "convex_hull_2d", "planar_collision", "polygons_hit",
           "shape_polygon"]

Array = NDArray[np.float64]
_FLAT = 1e-9
"""|qx|, |qy| above this: not a rotation about z."""


def convex_hull_2d(points: Array) -> Array:
    """Counter-clockwise convex hull (k, 2) of points (n, 2) (monotone chain; collinear
    points dropped)."""
    p = np.unique(np.round(np.asarray(points, float), 15), axis=0)
    if len(p) < 3:
        raise ValueError(f"convex_hull_2d: {len(p)} distinct points: need 3 or more")

    def half(pts: Array) -> list[Array]:
        out: list[Array] = []
        for q in pts:
            while len(out) >= 2 and (
                (out[-1][0] - out[-2][0]) * (q[1] - out[-2][1])
                - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(q)
        return out

    lower, upper = half(p), half(p[::-1])
    return np.asarray(lower[:-1] + upper[:-1], float)


def _is_z_rotation(q: Sequence[float]) -> bool:
    return abs(q[0]) <= _FLAT and abs(q[1]) <= _FLAT


def shape_polygon(shape: Shape, pose: Pose) -> tuple[Array, float, float]:
    """The cross-section of a prism or box ``shape`` placed at ``pose`` in the plane:
    (counter-clockwise polygon (k, 2), lowest z, highest z), m. Raises
    :class:`UnsupportedBackend` for other shapes or tilted poses."""
    p = pose.compose(shape.pose)
    if not _is_z_rotation(p.quat):
        raise UnsupportedBackend(f"planar: {type(shape).__name__} at {p} is not rotated "
                                 "about z only")
    if isinstance(shape, Box):
        hx, hy, hz = shape.half_extents
        local = np.array([[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1)
                          for sz in (-1, 1)])
    elif isinstance(shape, Mesh) and not shape.concave:
        local = np.asarray(shape.vertices, float)
    else:
        raise UnsupportedBackend(f"planar: {type(shape).__name__} is not a prism or box")
    world = p.apply(local)
    return convex_hull_2d(world[:, :2]), float(world[:, 2].min()), float(world[:, 2].max())


def _pack(polys: Sequence[Array]) -> tuple[Array, NDArray[np.int64], Array, Array]:
    """Vertices (V, 2), start offsets (n + 1,), centroids (n, 2), bounding radii (n,)."""
    verts = np.vstack(polys) if polys else np.zeros((0, 2))
    starts = np.cumsum([0] + [len(p) for p in polys]).astype(np.int64)
    cent = np.array([p.mean(0) for p in polys]).reshape(-1, 2)
    rad = np.array([np.linalg.norm(p - c, axis=1).max() for p, c in zip(polys, cent,
                                                                         strict=True)])
    return verts, starts, cent, rad


def _width(poly: Array) -> float:
    d = np.roll(poly, -1, axis=0) - poly
    n = np.stack([-d[:, 1], d[:, 0]], 1) / np.linalg.norm(d, axis=1)[:, None]
    proj = poly @ n.T
    return float((proj.max(0) - proj.min(0)).min())


@njit(cache=True)
def _separated(a: Any, na: int, b: Any, b0: int, nb: int) -> bool:
    """Whether an edge normal of convex CCW polygon a (first na rows) strictly separates
    it from polygon b (rows b0..b0+nb of b)."""
    for i in range(na):
        j = i + 1 if i + 1 < na else 0
        nx, ny = a[j, 1] - a[i, 1], a[i, 0] - a[j, 0]  # outward normal of edge i -> j
        lim = nx * a[i, 0] + ny * a[i, 1]
        out = True
        for k in range(nb):
            if nx * b[b0 + k, 0] + ny * b[b0 + k, 1] <= lim:
                out = False
                break
        if out:
            return True
    return False


@njit(cache=True)
def _pair_hits(a: Any, na: int, b: Any, b0: int, nb: int) -> bool:
    if _separated(a, na, b, b0, nb):
        return False
    # b's edges against a: copy b's rows to a scratch array starting at 0
    bb = b[b0:b0 + nb]
    return not _separated(bb, nb, a, 0, na)


@njit(cache=True)
def polygons_hit(poses: Any, obj_v: Any, obj_start: Any, obj_part: Any, obj_c: Any,
                 obj_r: Any, obs_v: Any, obs_start: Any, obs_c: Any, obs_r: Any) -> Any:
    """Collision flags (N,) of the object at part poses (N, parts, 7) (rotations about z):
    object polygons ``obj_v[obj_start[p]:obj_start[p + 1]]`` of part ``obj_part[p]`` (in
    the part's frame, bounding circle ``obj_c``, ``obj_r``) against the obstacle polygons
    (world frame)."""
    n = poses.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    n_obj, n_obs = obj_start.shape[0] - 1, obs_start.shape[0] - 1
    kmax = 0
    for p in range(n_obj):
        kmax = max(kmax, obj_start[p + 1] - obj_start[p])
    buf = np.empty((kmax, 2))
    for i in range(n):
        hit = False
        for p in range(n_obj):
            part = obj_part[p]
            qz, qw = poses[i, part, 5], poses[i, part, 6]
            c, s = qw * qw - qz * qz, 2.0 * qw * qz
            tx, ty = poses[i, part, 0], poses[i, part, 1]
            cx = tx + c * obj_c[p, 0] - s * obj_c[p, 1]
            cy = ty + s * obj_c[p, 0] + c * obj_c[p, 1]
            k0, k = obj_start[p], obj_start[p + 1] - obj_start[p]
            placed = False
            for o in range(n_obs):
                dx, dy = cx - obs_c[o, 0], cy - obs_c[o, 1]
                rr = obj_r[p] + obs_r[o]
                if dx * dx + dy * dy > rr * rr:
                    continue
                if not placed:
                    for v in range(k):
                        x, y = obj_v[k0 + v, 0], obj_v[k0 + v, 1]
                        buf[v, 0] = tx + c * x - s * y
                        buf[v, 1] = ty + s * x + c * y
                    placed = True
                if _pair_hits(buf, k, obs_v, obs_start[o], obs_start[o + 1] - obs_start[o]):
                    hit = True
                    break
            if hit:
                break
        out[i] = hit
    return out


class PlanarCollision(CollisionBase):
    """Exact 2D test of a planar model's polygons among a world's prism/box obstacles."""

    def __init__(self, model: ObjectModel, obstacles: Sequence[Array],
                 object_polygons: Sequence[Sequence[Array]]) -> None:
        geo = model.geometry()
        if not isinstance(geo, RigidParts):
            raise UnsupportedBackend("planar: rigid parts only")
        self._poses = geo.poses
        polys = [p for part in object_polygons for p in part]
        parts = [j for j, part in enumerate(object_polygons) for _ in part]
        self._obj = _pack(polys)
        self._obj_part = np.asarray(parts, dtype=np.int64)
        self._obs = _pack(list(obstacles))
        self.n_polygons = len(obstacles)
        widths = [_width(p) for p in polys] + [_width(p) for p in obstacles]
        self._min_feature = min(widths) if widths else math.inf
        self.n_queries = 0

    def in_collision(self, x: Array) -> NDArray[np.bool_]:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        self.n_queries += len(x)
        if self.n_polygons == 0:
            return np.zeros(len(x), dtype=bool)
        ov, os_, oc, orad = self._obj
        bv, bs, bc, brad = self._obs
        out: NDArray[np.bool_] = polygons_hit(
            np.ascontiguousarray(self._poses(x)), ov, os_, self._obj_part, oc, orad,
            bv, bs, bc, brad)
        return out


def planar_collision(model: ObjectModel, world: object) -> PlanarCollision:
    """The factory of backend ``planar`` (see the module docstring)."""
    from sfx.collision.world import CollisionWorld

    if not isinstance(world, CollisionWorld):
        raise UnsupportedBackend(f"planar: needs a CollisionWorld, not {type(world).__name__}")
    if model.space.workspace_dim != 2:
        raise UnsupportedBackend("planar: tests models of a 2D workspace only")
    try:
        geo = model.geometry()
    except TypeError as err:
        raise UnsupportedBackend(f"planar: {err}") from None
    if not isinstance(geo, RigidParts) or geo.pose_is_x:
        raise UnsupportedBackend("planar: rigid parts posed in the plane only")
    origin = Pose()
    zlo, zhi = math.inf, -math.inf
    parts = []
    for part in geo.shapes:
        polys = []
        for s in part:
            poly, lo, hi = shape_polygon(s, origin)
            polys.append(poly)
            zlo, zhi = min(zlo, lo), max(zhi, hi)
        parts.append(polys)
    obstacles = []
    for ob in world.obstacles.values():
        for s in ob.shapes:
            poly, lo, hi = shape_polygon(s, ob.pose)
            if lo > zlo + 1e-12 or hi < zhi - 1e-12:
                raise UnsupportedBackend(
                    f"planar: obstacle {ob.name!r} spans z {lo:.4g}..{hi:.4g} m, not the "
                    f"object's {zlo:.4g}..{zhi:.4g} m (the 2D test would miss passages "
                    "around it)")
            obstacles.append(poly)
    sample = geo.poses(np.zeros((1, model.dim)))
    if not np.all(np.abs(sample[..., 3:5]) <= _FLAT) or not np.all(np.abs(sample[..., 2]) <= _FLAT):
        raise UnsupportedBackend("planar: the model's parts are not posed in the plane z = 0")
    return PlanarCollision(model, obstacles, parts)
