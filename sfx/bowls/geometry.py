"""The printed bowls as solids: a shell of revolution plus the handle post and blocks.

Built from the measured facts (:mod:`sfx.bowls.facts`), in the bowl frame (axis ``z``,
``z = 0`` at the bowl's lowest outer point), metres:

* the **shell**: the solid of revolution of one closed polygon in the half-plane
  ``(r, z), r >= 0``: the inner surface from the axis to the rim's crest, the crest to
  the outer surface's widest point (the lip's bead), and the outer surface back to the
  axis (:func:`shell_polygon`). Piecewise linear between the measured points (every
  2-2.5 mm in r): on the bowls' wall (curvature radius >= 50 mm) a chord deviates from
  the smooth surface by < 0.02 mm. Bowls S and L come from the printed models, M from the
  simulation mesh's azimuth mean (no printed model of it exists);
* the **handle**: a 10 x 20 mm plate standing on the inner floor at the axis up to
  ``PLATE_TOP``, and above ``BLOCKS_BASE`` three blocks and the gripper box
  (:func:`handle_boxes`), as in the simulation meshes that the authors' start poses were
  set in. The printed models' base fillet (the plate widening to 20 x 20 mm over its lowest
  9 mm) and their knob / separate block above the plate are not modelled.
"""

from __future__ import annotations

import math

import numpy as np

from sfx.bowls.facts import BLOCKS, BLOCKS_BASE, PLATE_SIZE, PLATE_TOP, BowlFacts
from sfx.geometry import Box, Pose


def shell_polygon(bowl: BowlFacts) -> np.ndarray:
    """The shell's cross-section, a closed counter-clockwise polygon ``(k, 2)`` in
    ``(r, z)``: the first vertex is the inner floor on the axis, the last the outer bottom
    on the axis (the closing edge lies on the axis, inside the solid of revolution)."""
    inner = bowl.inner
    if inner[-1, 0] < bowl.crest[0] - 1e-9:
        inner = np.vstack([inner, bowl.crest])
    outer = bowl.outer[::-1]
    poly = np.vstack([inner, outer])
    # the polygon runs up the inside and down the outside: clockwise in (r, z); flip it
    return poly[::-1].copy()


def handle_boxes(bowl: BowlFacts) -> list[Box]:
    """The plate and the blocks above it, as boxes in the bowl frame."""
    floor = float(bowl.inner[0, 1])  # the inner floor on the axis, where the plate stands
    top = PLATE_TOP[bowl.name]
    px, py = PLATE_SIZE
    boxes = [Box((0.5 * px, 0.5 * py, 0.5 * (top - floor)),
                 pose=Pose((0.0, 0.0, 0.5 * (top + floor))))]
    z = BLOCKS_BASE[bowl.name]
    for sx, sy, sz in BLOCKS:
        boxes.append(Box((0.5 * sx, 0.5 * sy, 0.5 * sz), pose=Pose((0.0, 0.0, z + 0.5 * sz))))
        z += sz
    return boxes


def revolve(polygon: np.ndarray, n_azimuth: int = 96) -> tuple[np.ndarray, np.ndarray]:
    """A closed triangle mesh of the solid of revolution of ``polygon`` (for pictures and
    for pybullet's static concave meshes): vertices (V, 3), faces (F, 3), outward normals.

    Vertices on the axis (r = 0) are shared by all azimuths. The mesh's facets are chords:
    with ``n_azimuth`` = 96 they lie at most r (1 - cos(pi / 96)) inside the surface
    (0.04 mm at the rim of bowl L).
    """
    poly = np.asarray(polygon, float)
    phi = 2 * math.pi * np.arange(n_azimuth) / n_azimuth
    verts: list[np.ndarray] = []
    index: list[list[int]] = []
    for r, z in poly:
        if r <= 1e-12:
            index.append([len(verts)] * n_azimuth)
            verts.append(np.array([0.0, 0.0, z]))
        else:
            base = len(verts)
            index.append(list(range(base, base + n_azimuth)))
            verts.extend(np.stack([r * np.cos(phi), r * np.sin(phi), np.full(n_azimuth, z)], 1))
    faces = []
    k = len(poly)
    for i in range(k):
        a, b = index[i], index[(i + 1) % k]
        for j in range(n_azimuth):
            j1 = (j + 1) % n_azimuth
            # the polygon is counter-clockwise in (r, z): (a_j, a_j1, b_j) faces outward
            for tri in ((a[j], a[j1], b[j]), (a[j1], b[j1], b[j])):
                if len(set(tri)) == 3:
                    faces.append(tri)
    return np.asarray(verts), np.asarray(faces, dtype=np.int64)
