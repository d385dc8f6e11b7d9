"""The exact compiled backend (``scenario.collision=sdf``): rigid piece unions among
solids with exact signed distances.

Obstacles are solids whose signed distance ``sd`` (m, negative inside) is exact: solids
of revolution of a closed polygon in ``(r, z)`` (a bowl's shell) and boxes. The object is
a union of pieces in its body frame: balls, tapered segments (capsules, round cones),
solid cylinders, cut tori (flat cut faces). The modules, one concept each:

* :mod:`~sfx.collision.sdf.shapes`: the pieces and obstacles, and their kernel rows;
* :mod:`~sfx.collision.sdf.distance`: the obstacles' signed distance (compiled);
* :mod:`~sfx.collision.sdf.bounds`: lower bounds of ``sd`` over a cell projected into a
  shell's (r, z) plane (exact for sets turning about the shell's axis);
* :mod:`~sfx.collision.sdf.cells`: the object's cells (each bounded by an inner and an
  outer ball) and the two searches over them: the collision test (depth first, certified
  because ``sd`` is 1-Lipschitz; only boundaries are refined) and certified clearances
  (best first);
* :mod:`~sfx.collision.sdf.collision`: :class:`SdfCollision` (the
  :class:`~sfx.collision.Collision` with ``compiled()``), :class:`SdfWorld` and the
  registry's factory :func:`sdf_collision`;
* :mod:`~sfx.collision.sdf.freeing`: the least lift or translation that frees a pose.

"Free" is always certified, "collision" up to ``tolerance`` (default 1e-6 m): an
undecided cell below it, or a query that needs more than ``max_cells`` cells, counts as a
collision (counted in :attr:`SdfCollision.stats`).

Measured in the bowls (2 shared cores, loaded): flags agree with a brute-force oracle on
thousands of poses per object outside its 1 mm sampling band
(``tests/collision/test_sdf.py``); per query 3-120 us at random poses in a bowl and
3-300 us within 2 mm of the authors' start poses (about 1 ms for tight three-point
contacts), where pybullet on a revolved concave mesh takes 0.5-4 ms and 0.04-4 ms;
0.3-0.8 us per cell.
"""

from __future__ import annotations

from sfx.collision.sdf.cells import contains_points, hits_one
from sfx.collision.sdf.collision import (
    SdfCollision,
    SdfWorld,
    exact_world,
    kernel,
    pieces_of_shapes,
    sdf_collision,
)
from sfx.collision.sdf.freeing import SCAN_STEP, least_lift, least_shift, least_translation
from sfx.collision.sdf.shapes import (
    Ball,
    Piece,
    Revolution,
    SolidCylinder,
    TaperedSegment,
    TorusSector,
    edge_rows,
    obstacle_rows,
    piece_feature,
    piece_rows,
    transformed,
)

__all__ = ["SCAN_STEP", "Ball", "Piece", "Revolution", "SdfCollision", "SdfWorld",
           "SolidCylinder", "TaperedSegment", "TorusSector", "contains_points", "edge_rows",
           "exact_world", "hits_one", "kernel", "least_lift", "least_shift",
           "least_translation", "obstacle_rows", "piece_feature", "piece_rows",
           "pieces_of_shapes", "sdf_collision", "transformed"]
