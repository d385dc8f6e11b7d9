"""Convex pieces for pybullet: erosion by the collision margin, OBJ files, mass properties.

pybullet inflates every convex hull by its collision margin (:data:`HULL_MARGIN` = 1 mm
for hulls loaded from OBJ files, measured in ``tests/test_bowl_dynamics.py``). Each
piece's *outer* faces (those not shared with another piece) are moved inward by the
margin before loading (:func:`erode_pieces`), so that the inflated pieces put the contact
surface back on the exact one; shared faces stay, so no grooves open at the seams.
:func:`write_obj` writes pieces as one multi-object OBJ (pybullet loads it as a compound
of hulls, one per object, with no limit on their number); :func:`mass_properties` gives
the union's exact volume, centroid and second moment. Metres, kilograms.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, cKDTree

__all__ = ["HULL_MARGIN", "erode_pieces", "inertia_tensor", "mass_properties", "write_obj"]

HULL_MARGIN = 1e-3
"""pybullet's collision margin of convex hulls loaded from OBJ files (m),
``gUrdfDefaultCollisionMargin``; hull pieces are eroded by it (see the module docstring)."""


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


def inertia_tensor(second: np.ndarray, volume: float, mass: float) -> np.ndarray:
    """Inertia tensor (kg m^2) from a second moment (m^5) at uniform density."""
    s = second * mass / volume
    return np.trace(s) * np.eye(3) - s


# ----------------------------------------------------------------------------- objects

