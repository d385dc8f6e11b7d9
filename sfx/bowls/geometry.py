"""The printed bowls as solids: a shell of revolution plus the handle post and blocks.

Built from the measured facts (:mod:`sfx.bowls.facts`), in the bowl frame (axis ``z``,
``z = 0`` at the bowl's lowest outer point), metres:

* the **shell**: the solid of revolution of one closed polygon in the half-plane
  ``(r, z), r >= 0``: the inner surface from the axis to the rim's crest, the crest to
  the outer surface's widest point (the lip's bead), and the outer surface back to the
  axis (:func:`shell_polygon`). Piecewise linear between the measured points (every
  2-2.5 mm in r): the built surface passes through the table (to 3 um, probed through the
  collision test); midway between points it lies off a smooth (PCHIP) profile through the
  table by < 0.15 mm vertically below r = 70 mm and by up to 0.28 mm along the normal
  (0.45 mm vertically) where the wall turns over into bowl L's lip
  (``tests/test_sdf.py``). Bowls S and L come from the printed models, M from the
  simulation mesh's azimuth mean (no printed model of it exists);
* the **handle**: a 10 x 20 mm plate standing on the inner floor at the axis up to
  ``PLATE_TOP``, and above ``BLOCKS_BASE`` three blocks and the gripper box
  (:func:`handle_boxes`), as in the simulation meshes that the authors' start poses were
  set in. The printed models' base fillet (the plate widening to 20 x 20 mm over its lowest
  9 mm) and their knob / separate block above the plate are not modelled.

For planning (:func:`bowl_collision`): the exact collision test of :mod:`sfx.collision.sdf` on the
shell as a :class:`sfx.collision.sdf.Revolution` and the handle boxes; :func:`free_start` checks and
frees the authors' start poses, :func:`escape_problem` builds the escape problem,
:func:`bowl_world` a pybullet world of the same bowl (a revolved triangle mesh) and
:func:`measure_against_pybullet` compares the two tests' costs and answers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sfx.bowls.facts import BLOCKS, BLOCKS_BASE, PLATE_SIZE, PLATE_TOP, BowlFacts, Facts, load
from sfx.bowls.objects import BowlObject, make_object
from sfx.collision.sdf import Revolution, SdfCollision, least_lift, least_translation
from sfx.errors import UnknownName
from sfx.geometry import Box, Mesh, Pose
from sfx.problem import EscapeProblem, GoalRegion, default_resolution


def shell_polygon(bowl: BowlFacts) -> np.ndarray:
    """The shell's cross-section, a closed counter-clockwise polygon ``(k, 2)`` in
    ``(r, z)``: the first vertex is the outer bottom on the axis, then the outer surface
    to the widest point, the lip's crest and the inner surface back to the last vertex,
    the inner floor on the axis (the closing edge lies on the axis, inside the solid of
    revolution)."""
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


# ----------------------------------------------------------------------------- planning


def shell_solid(bowl: BowlFacts) -> Revolution:
    """The shell as an exact solid of revolution (:class:`sfx.collision.sdf.Revolution`)."""
    return Revolution(shell_polygon(bowl))


def bowl_collision(bowl: BowlFacts, obj: BowlObject, **kwargs) -> SdfCollision:
    """The exact collision test of ``obj`` (centre-of-mass poses in the bowl frame) in
    ``bowl``: the shell and the handle boxes; ``kwargs`` go to :class:`SdfCollision`."""
    return SdfCollision(obj.pieces, [shell_solid(bowl)], handle_boxes(bowl), **kwargs)


def bowl_world(bowl: BowlFacts, n_azimuth: int = 96):
    """A pybullet world of the same bowl (for pictures, the ``pybullet`` backend and
    comparisons): the shell as a static concave triangle mesh (:func:`revolve`, chords up
    to r (1 - cos(pi / n_azimuth)) inside the surface) and the handle boxes, with the
    exact description (:class:`sfx.collision.sdf.SdfWorld`) as ``world.exact`` for the
    ``sdf`` backend."""
    from sfx.collision.sdf import SdfWorld
    from sfx.world import CollisionWorld

    world = CollisionWorld()
    verts, faces = revolve(shell_polygon(bowl), n_azimuth)
    world.add_obstacle([Mesh(verts, faces, concave=True)], name="shell",
                       color=(0.85, 0.85, 0.9, 1.0))
    world.add_obstacle(handle_boxes(bowl), name="handle", color=(0.55, 0.55, 0.6, 1.0))
    world.exact = SdfWorld((shell_solid(bowl),), tuple(handle_boxes(bowl)))
    return world


MAX_LIFT = 0.01
"""Lifts beyond this (m) count as not freeing a start pose (it penetrates a side face)."""


@dataclass(frozen=True)
class FreedStart:
    """A start pose checked against the exact geometry and freed.

    ``pose``: the start pose moved by ``shift`` (m), ``[x, y, z, qx, qy, qz, qw]``;
    ``lift``: the least lift along +z that clears the geometry by the clearance (m; inf:
    none up to the largest lift); ``shift``: the translation applied, ``(0, 0, lift)``
    or, where no lift frees the pose, the shortest freeing translation of
    :func:`sfx.collision.sdf.least_translation`; ``distance``: certified (lower, upper)
    signed distance of the object to the bowl at the given pose (m; negative: the depth
    of its deepest point inside); ``freed_distance``: the same after the shift;
    ``sim_distance``: the facts' value against the simulation mesh (pybullet; NaN for a
    pose that is not the authors').
    """

    obj: str
    bowl: str
    pose: np.ndarray
    lift: float
    shift: np.ndarray
    distance: tuple[float, float]
    freed_distance: tuple[float, float]
    sim_distance: float

    @property
    def by_translation(self) -> bool:
        """Whether no lift freed it (a penetrated side face): the shortest translation."""
        return not math.isfinite(self.lift)


def free_pose(test: SdfCollision, x: np.ndarray, clearance: float = 1e-5,
              max_lift: float = MAX_LIFT) -> tuple[np.ndarray, float, np.ndarray]:
    """``x`` moved by the least lift that clears the exact geometry of ``test`` by
    ``clearance`` (m) (:func:`sfx.collision.sdf.least_lift`), or, if no lift up to
    ``max_lift`` (m) does (a penetrated side face of the plate), by the shortest freeing
    translation up to ``max_lift`` (:func:`sfx.collision.sdf.least_translation`): the
    freed pose, the lift (inf if none) and the shift applied. A pose that no such
    translation frees raises :class:`~sfx.errors.InvalidConfig` (``max_shift``)."""
    x = np.asarray(x, dtype=float)[:7]
    lift = least_lift(test, x, clearance, max_lift=max_lift)
    shift = (np.array([0.0, 0.0, lift]) if math.isfinite(lift)
             else least_translation(test, x, clearance, max_shift=max_lift))
    freed = x.copy()
    freed[:3] += shift
    return freed, float(lift), shift


def free_start(obj: str, bowl: str, clearance: float = 1e-5,
               facts: Facts | None = None, pose: np.ndarray | None = None,
               max_lift: float = MAX_LIFT) -> FreedStart:
    """The authors' start pose of ``obj`` in ``bowl`` (or ``pose``, bowl frame), freed
    by :func:`free_pose` (clearance and largest lift in m)."""
    f = facts if facts is not None else load()
    key = (obj, bowl)
    if key not in f.poses:
        raise UnknownName("start pose", f"{obj}/{bowl}", [f"{o}/{b}" for o, b in f.poses])
    start = f.poses[key]
    test = bowl_collision(f.bowls[bowl], make_object(obj, f))
    x = start.pose7() if pose is None else np.asarray(pose, dtype=float)[:7]
    freed, lift, shift = free_pose(test, x, clearance, max_lift)
    before, after = test.clearance(np.stack([x, freed]))
    return FreedStart(obj, bowl, freed, lift, shift, (float(before[0]), float(before[1])),
                      (float(after[0]), float(after[1])),
                      start.min_distance if pose is None else math.nan)


def problem_bounds(bowl: BowlFacts, radius: float, margin: float = 0.02
                   ) -> tuple[np.ndarray, np.ndarray, GoalRegion]:
    """C-space bounds (m) and goal region of an object of bounding radius ``radius``
    (m) in ``bowl``: ``|x|, |y| <= w`` with ``w`` = the bowl's widest radius + radius +
    ``margin`` (the object clears the bowl sideways), ``z`` from ``-(radius + margin)``
    to the crest + 2 radius + ``margin`` (every escape over the rim needs less). Goal
    ``H`` (Sec. IV): every position of the bounds with ``z <= -(radius + 1 mm)``, any
    orientation: the object lies wholly below the bowl's lowest point (z = 0)."""
    w = bowl.widest[0] + radius + margin
    low = np.array([-w, -w, -(radius + margin)])
    high = np.array([w, w, bowl.crest[1] + 2 * radius + margin])
    return low, high, GoalRegion(tuple(low), (w, w, -(radius + 1e-3)))


def escape_problem(obj: str, bowl: str, clearance: float = 1e-5,
                   facts: Facts | None = None, **kwargs) -> EscapeProblem:
    """The escape problem of ``obj`` from its freed start pose in ``bowl`` (E = m g z of
    the centre of mass, Sec. III) with the exact collision test, bounds and goal of
    :func:`problem_bounds`. ``kwargs`` go to :class:`SdfCollision`. (The ``bowl`` and
    ``tori`` scenarios build the same problem, with scripted escapes as seeds.)
    """
    f = facts if facts is not None else load()
    item = make_object(obj, f)
    start = free_start(obj, bowl, clearance, f)
    b = f.bowls[bowl]
    test = bowl_collision(b, item, **kwargs)
    low, high, goal = problem_bounds(b, item.radius)
    return EscapeProblem(model=item.model(), collision=test, low=low, high=high,
                         start=start.pose, goal=goal,
                         resolution=default_resolution(test.min_feature),
                         name=f"{bowl}/{obj}", require_goal_below=0.0)


def measure_against_pybullet(obj: str, bowl: str, n: int = 300, seed: int = 0,
                             facts: Facts | None = None) -> dict[str, float]:
    """Cost per query (us, one pose per call as planners query) of the exact test and of
    pybullet (:func:`bowl_world` and the object's ``sim_shapes``), at the freed start
    pose, at ``n`` random poses in the bowl (centre of mass within the crest radius, up to
    half the object's radius above the crest, any orientation) and at ``n`` poses within
    ~2 mm / 0.05 rad of the start; and how often they disagree, with the largest exact
    clearance (m) where they do."""
    import time

    from scipy.spatial.transform import Rotation

    from sfx.collision import RigidCollision

    f = facts if facts is not None else load()
    b, item = f.bowls[bowl], make_object(obj, f)
    rng = np.random.default_rng(seed)
    exact = bowl_collision(b, item)
    world = bowl_world(b)
    try:
        pb = RigidCollision(world, item.model())
        start = free_start(obj, bowl, facts=f).pose
        r = np.sqrt(rng.random(n)) * b.crest[0]
        az = rng.uniform(0, 2 * np.pi, n)
        z = rng.uniform(b.floor, b.crest[1] + 0.5 * item.radius, n)
        quat = Rotation.random(n, random_state=int(rng.integers(1 << 31))).as_quat()
        rand = np.column_stack([r * np.cos(az), r * np.sin(az), z, quat])
        near = np.tile(start, (n, 1))
        near[:, :3] += rng.normal(0, 2e-3, (n, 3))
        turn = Rotation.from_rotvec(rng.normal(0, 0.05, (n, 3)))
        near[:, 3:] = (turn * Rotation.from_quat(start[3:])).as_quat()

        def cost(fn, poses: np.ndarray) -> float:
            fn(poses[:1])
            t = time.perf_counter()
            for x in poses:
                fn(x[None])
            return (time.perf_counter() - t) / len(poses) * 1e6

        out = {}
        for label, poses in (("start", np.tile(start, (20, 1))), ("random", rand),
                             ("near", near)):
            out[f"exact_{label}_us"] = cost(exact.in_collision, poses)
            out[f"pybullet_{label}_us"] = cost(pb.in_collision, poses)
        both = np.vstack([rand, near])
        differ = exact.in_collision(both) != pb.in_collision(both)
        out["disagree"] = float(differ.mean())
        out["disagree_max_clearance"] = float(np.abs(exact.clearance(
            both[differ], tol=1e-5, max_cells=200_000)).max()) if differ.any() else 0.0
        out["pybullet_start_hits"] = float(pb.in_collision(start[None])[0])
        return out
    finally:
        world.close()
