"""The exact collision test (sfx.sdf) against independent numpy oracles.

The oracle of a configuration samples the object's surface on parametric grids whose
steps are <= GAP along both directions (every surface point lies within GAP of a sample)
and evaluates the obstacles' signed distance at the samples in numpy: distances to the
shell polygon's edges in (r, z), the sign from matplotlib's point-in-polygon, the boxes'
exact distance. ``c`` = min over the samples: ``c < 0`` means a sample is inside
(collision); ``c > GAP`` means every surface point is at least ``c - GAP > 0`` away and no
obstacle lies inside the object (the obstacles are larger than it), so it is free. Flags
must agree outside the band ``0 <= c <= GAP``.
"""

import math
import zlib

import numpy as np
import pytest
from numba import njit
from scipy.interpolate import PchipInterpolator
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from sfx.bowls import facts
from sfx.bowls.geometry import bowl_collision, handle_boxes, shell_polygon, shell_solid
from sfx.bowls.objects import OBJECT_NAMES, make_object
from sfx.collision.sdf import (
    Ball,
    Revolution,
    SdfCollision,
    SolidCylinder,
    TaperedSegment,
    TorusSector,
    kernel,
    least_lift,
)
from sfx.errors import InvalidConfig
from sfx.geometry import Box, Pose

GAP = 1.0e-3
"""Oracle's sampling step (m): the undecided band is [0, GAP]."""
COARSE = 4.0e-3


# ----------------------------------------------------------------------------- the oracle


def _frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    e = axis / np.linalg.norm(axis)
    n1 = np.cross(e, [1.0, 0.0, 0.0] if abs(e[0]) < 0.9 else [0.0, 1.0, 0.0])
    n1 /= np.linalg.norm(n1)
    return n1, np.cross(e, n1)


def _sphere(c, r, g):
    n_th = max(3, math.ceil(math.pi * r / g) + 1)
    pts = []
    for th in np.linspace(0.0, math.pi, n_th):
        n_ph = max(1, math.ceil(2 * math.pi * r * math.sin(th) / g))
        ph = 2 * math.pi * np.arange(n_ph) / n_ph
        pts.append(np.stack([r * math.sin(th) * np.cos(ph), r * math.sin(th) * np.sin(ph),
                             np.full(n_ph, r * math.cos(th))], 1))
    return np.vstack(pts) + np.asarray(c)


def _surface(piece, g: float) -> np.ndarray:
    """Points on the piece's surface, every surface point within g of one."""
    if isinstance(piece, Ball):
        return _sphere(piece.centre, piece.radius, g)
    if isinstance(piece, TaperedSegment):
        a, b = np.asarray(piece.a), np.asarray(piece.b)
        length = np.linalg.norm(b - a)
        out = [_sphere(a, piece.ra, g), _sphere(b, piece.rb, g)]
        if length > 0:
            e = (b - a) / length
            k = (piece.rb - piece.ra) / length
            n1, n2 = _frame(e)
            rmax = max(piece.ra, piece.rb)
            n_t = math.ceil((length + abs(piece.rb - piece.ra)) / g) + 1
            n_p = math.ceil(2 * math.pi * rmax / g)
            t = np.linspace(0.0, 1.0, n_t)[:, None, None]
            ps = 2 * math.pi * np.arange(n_p)[None, :, None] / n_p
            u = -k * e + math.sqrt(max(1 - k * k, 0.0)) * (np.cos(ps) * n1 + np.sin(ps) * n2)
            r = piece.ra + t * (piece.rb - piece.ra)
            out.append((a + t * (b - a) + r * u).reshape(-1, 3))
        return np.vstack(out)
    if isinstance(piece, SolidCylinder):
        r, h = piece.radius, 0.5 * piece.length
        n_p = math.ceil(2 * math.pi * r / g)
        ps = 2 * math.pi * np.arange(n_p) / n_p
        t = np.linspace(-h, h, math.ceil(2 * h / g) + 1)
        side = np.stack(np.broadcast_arrays(r * np.cos(ps)[None], r * np.sin(ps)[None],
                                            t[:, None]), -1).reshape(-1, 3)
        discs = []
        for s in np.linspace(0.0, r, math.ceil(r / g) + 1):
            m = max(1, math.ceil(2 * math.pi * s / g))
            q = 2 * math.pi * np.arange(m) / m
            for z in (-h, h):
                discs.append(np.stack([s * np.cos(q), s * np.sin(q), np.full(m, z)], 1))
        return piece.pose.apply(np.vstack([side, *discs]))
    big, a = piece.major, piece.minor
    span = piece.phi1 - piece.phi0
    phi = piece.phi0 + span * np.linspace(0, 1, math.ceil(span * (big + a) / g) + 1)
    n_p = math.ceil(2 * math.pi * a / g)
    ps = 2 * math.pi * np.arange(n_p) / n_p
    rho = big + a * np.cos(ps)[None]
    tube = np.stack(np.broadcast_arrays(rho * np.cos(phi)[:, None], rho * np.sin(phi)[:, None],
                                        a * np.sin(ps)[None]), -1).reshape(-1, 3)
    caps = []
    if span < 2 * math.pi - 1e-9:
        for f in (piece.phi0, piece.phi1):
            for s in np.linspace(0.0, a, math.ceil(a / g) + 1):
                m = max(1, math.ceil(2 * math.pi * s / g))
                q = 2 * math.pi * np.arange(m) / m
                rr = big + s * np.cos(q)
                caps.append(np.stack([rr * math.cos(f), rr * math.sin(f), s * np.sin(q)], 1))
    return piece.pose.apply(np.vstack([tube, *caps]))


@njit(cache=True)
def _brute_one(x, y, z, poly, boxes):
    """Signed distance by brute force: every edge of the open chain (the closing edge on
    the axis is no boundary), the sign by a crossing count of the closed polygon along +r,
    every box in full (centre, half extents; axis-aligned)."""
    qr, qz = np.sqrt(x * x + y * y), z
    n = poly.shape[0]
    best = np.inf
    inside = False
    for i in range(n):
        ar, az = poly[i, 0], poly[i, 1]
        br, bz = poly[(i + 1) % n, 0], poly[(i + 1) % n, 1]
        if (az > qz) != (bz > qz) and ar + (qz - az) / (bz - az) * (br - ar) > qr:
            inside = not inside
        if i == n - 1:
            continue
        dr, dz = br - ar, bz - az
        t = min(max(((qr - ar) * dr + (qz - az) * dz) / (dr * dr + dz * dz), 0.0), 1.0)
        best = min(best, np.sqrt((ar + t * dr - qr) ** 2 + (az + t * dz - qz) ** 2))
    v = -best if inside else best
    p = (x, y, z)
    for j in range(boxes.shape[0]):
        out2, deep = 0.0, -np.inf
        for c in range(3):
            q = abs(p[c] - boxes[j, c]) - boxes[j, 3 + c]
            out2 += max(q, 0.0) ** 2
            deep = max(deep, q)
        v = min(v, np.sqrt(out2) + min(deep, 0.0))
    return v


@njit(cache=True)
def _brute_sd(points, poly, boxes):
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        out[k] = _brute_one(points[k, 0], points[k, 1], points[k, 2], poly, boxes)
    return out


@njit(cache=True)
def _level(m, px, py, pz, pts, near, dist, prev, out, poly, boxes, gap):
    """sd at a level's samples, or its lower bound ``prev[near] - dist`` where that
    exceeds ``gap`` (then the sample cannot bring the minimum below gap)."""
    low = np.inf
    for i in range(pts.shape[0]):
        bound = prev[near[i]] - dist[i] if near.shape[0] else -np.inf
        if bound > gap:
            out[i] = bound
        else:
            w = m @ pts[i]
            out[i] = _brute_one(w[0] + px, w[1] + py, w[2] + pz, poly, boxes)
        low = min(low, out[i])
    return low


@njit(cache=True)
def _oracle_batch(poses, levels, poly, boxes, gap):
    """Per pose (unit quaternions): min of sd over the finest samples where it is <= gap,
    else a value > gap no larger than that minimum. ``levels``: (samples, index of the
    nearest sample of the previous level, distance to it), coarse to fine."""
    out = np.empty(poses.shape[0])
    vals = [np.empty(lv[0].shape[0]) for lv in levels]
    for k in range(poses.shape[0]):
        px, py, pz, qx, qy, qz, qw = poses[k]
        m = np.array([
            [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
            [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
            [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])
        low = np.inf
        for j in range(len(levels)):
            prev = vals[j - 1] if j > 0 else vals[0]
            pts, near, dist = levels[j]
            low = min(low, _level(m, px, py, pz, pts, near, dist, prev, vals[j], poly,
                                  boxes, gap))
        out[k] = low
    return out


class Oracle:
    """Brute-force signed distance of the bowl's shell and (axis-aligned) boxes."""

    def __init__(self, bowl):
        self.poly = np.ascontiguousarray(shell_polygon(bowl))
        boxes = handle_boxes(bowl)
        assert all(b.pose.quat == (0.0, 0.0, 0.0, 1.0) for b in boxes)
        self.boxes = np.array([[*b.pose.pos, *b.half_extents] for b in boxes])

    def sd(self, p: np.ndarray) -> np.ndarray:
        return _brute_sd(np.ascontiguousarray(p), self.poly, self.boxes)


def _samples(obj, g):
    return np.vstack([_surface(p, g) for p in obj.pieces])


class Samples:
    """The object's surface samples at steps 8, 4, 2 and 1 mm (= GAP); a sample ``d`` from
    its nearest sample of the coarser level has ``sd >= sd(that one) - d``."""

    def __init__(self, obj):
        steps = (8 * GAP, 4 * GAP, 2 * GAP, GAP)
        pts = [_samples(obj, g) for g in steps]
        self.fine = pts[-1]
        levels = [(pts[0], np.zeros(0, np.int64), np.zeros(0))]
        for coarse, fine in zip(pts[:-1], pts[1:], strict=True):
            dist, near = cKDTree(coarse).query(fine)
            levels.append((fine, near.astype(np.int64), dist))
        self.levels = tuple(levels)

    def min_sd(self, oracle, poses) -> np.ndarray:
        """Per pose: the minimum of sd over the fine samples where it is <= GAP, else a
        value > GAP (never above the minimum over the fine samples)."""
        return _oracle_batch(np.ascontiguousarray(poses), self.levels, oracle.poly,
                             oracle.boxes, GAP)

    def exact_min(self, oracle, x) -> float:
        """The minimum of sd over all fine samples at pose ``x``."""
        return float(oracle.sd(Rotation.from_quat(x[3:]).apply(self.fine) + x[:3]).min())


def _poses(rng, bowl, obj, n):
    """Random poses around the bowl: positions in a cylinder about it, random turns."""
    rim_r, rim_z = bowl.crest
    r = np.sqrt(rng.random(n)) * (rim_r + 0.3 * obj.radius)
    az = rng.uniform(0, 2 * np.pi, n)
    z = rng.uniform(bowl.floor, rim_z + 0.8 * obj.radius, n)
    q = Rotation.random(n, random_state=rng.integers(1 << 31)).as_quat()
    return np.column_stack([r * np.cos(az), r * np.sin(az), z, q])


# ----------------------------------------------------------------------------- tests


def test_signed_distance_of_points_matches_numpy():
    f = facts.load()
    rng = np.random.default_rng(1)
    for bowl in f.bowls.values():
        test = bowl_collision(bowl, make_object("tennis_ball"))
        oracle = Oracle(bowl)
        r = 0.12 * np.sqrt(rng.random(20000))
        az = rng.uniform(0, 2 * np.pi, 20000)
        p = np.column_stack([r * np.cos(az), r * np.sin(az), rng.uniform(-0.05, 0.25, 20000)])
        # and points on and near the polygon's vertices, where the sign rules switch
        v = shell_polygon(bowl)
        near = np.repeat(v, 20, 0) + rng.normal(0, 2e-4, (len(v) * 20, 2))
        near[:, 0] = np.abs(near[:, 0])
        phi = rng.uniform(0, 2 * np.pi, len(near))
        p = np.vstack([p, np.column_stack([near[:, 0] * np.cos(phi), near[:, 0] * np.sin(phi),
                                           near[:, 1]])])
        assert test.sd(p) == pytest.approx(oracle.sd(p), abs=1e-12)


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_collision_flags_agree_with_the_sampling_oracle(name):
    """Thousands of random poses around S, M and L per object (plus perturbed start
    poses): flags agree wherever the oracle decides (min sample distance < 0 or > GAP)."""
    f = facts.load()
    obj = make_object(name)
    samples = Samples(obj)
    rng = np.random.default_rng(zlib.crc32(name.encode()) % 1000)  # fixed: str hash is salted
    checked = undecided = 0
    for bowl_name, n in (("S", 600), ("M", 300), ("L", 300)):
        bowl = f.bowls[bowl_name]
        test, oracle = bowl_collision(bowl, obj), Oracle(bowl)
        poses = _poses(rng, bowl, obj, n)
        start = f.poses.get((name, bowl_name))
        if start is not None:  # near contact: the start pose shaken by ~1 mm and 0.02 rad
            x0 = start.pose7()
            jit = np.tile(x0, (150, 1))
            jit[:, :3] += rng.normal(0, 1e-3, (150, 3))
            turn = Rotation.from_rotvec(rng.normal(0, 0.02, (150, 3)))
            jit[:, 3:] = (turn * Rotation.from_quat(x0[3:])).as_quat()
            poses = np.vstack([poses, jit])
        flags = test.in_collision(poses)
        c = samples.min_sd(oracle, poses)
        hit, free = c < 0, c > GAP
        assert not np.any(flags[free]), f"{name}/{bowl_name}: collision where the oracle is free"
        assert np.all(flags[hit]), f"{name}/{bowl_name}: free where a surface sample is inside"
        checked += int(hit.sum() + free.sum())
        undecided += int((~hit & ~free).sum())
        # clearance bounds: the lower bound never exceeds a sample's distance; where free
        # the upper bound is within GAP of the samples' minimum
        pick = np.flatnonzero(free & (c < COARSE))[:5]
        if len(pick):
            lo_up = test.clearance(poses[pick], tol=1e-5, max_cells=200_000)
            exact = np.array([samples.exact_min(oracle, x) for x in poses[pick]])
            assert np.all(lo_up[:, 0] <= exact + 1e-12)
            assert np.all(lo_up[:, 1] >= exact - GAP)
    assert checked > 0.9 * (checked + undecided)


def test_inner_surface_matches_the_profile_table():
    """A ball of 1 um probed down onto the built inner surface (shell only, no plate) at
    every table radius and midway between, at random azimuths, by bisection on the
    collision test itself. At the table radii the surface is the table (to the probe);
    midway, the chords lie off a smooth (PCHIP) profile through the table by at most
    0.28 mm along the normal (0.45 mm vertically), at bowl L's lip where the wall turns
    over; below the lip (r <= 0.07 m) by < 0.15 mm vertically."""
    f = facts.load()
    probe = 1e-6
    rng = np.random.default_rng(3)
    normal, vertical = {}, {}
    for bowl in f.bowls.values():
        test = SdfCollision([Ball((0.0, 0.0, 0.0), probe)], [shell_solid(bowl)])
        prof = bowl.inner
        if prof[-1, 0] < bowl.crest[0] - 1e-9:
            prof = np.vstack([prof, bowl.crest])
        smooth = PchipInterpolator(prof[:, 0], prof[:, 1])
        curve_r = np.linspace(0.0, prof[-1, 0], 100_001)
        curve = np.column_stack([curve_r, smooth(curve_r)])
        mids = 0.5 * (prof[1:, 0] + prof[:-1, 0])
        heights = []
        for r in np.concatenate([prof[:, 0], mids]):
            az = rng.uniform(0, 2 * np.pi)
            lo, hi = float(smooth(r)) - 1e-3, float(smooth(r)) + 3e-3
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                x = np.array([r * math.cos(az), r * math.sin(az), mid, 0, 0, 0, 1.0])
                lo, hi = (mid, hi) if test.in_collision(x)[0] else (lo, mid)
            heights.append(hi - probe)
        heights = np.array(heights)
        at_table = heights[:len(prof)] - prof[:, 1]
        assert np.abs(at_table).max() < 3e-6  # slopes up to 65 deg: probe / cos < 2.4 um
        z_mid = heights[len(prof):]
        vertical[bowl.name] = float(np.abs(z_mid - smooth(mids)).max())
        normal[bowl.name] = max(float(np.hypot(curve[:, 0] - r, curve[:, 1] - z).min())
                                for r, z in zip(mids, z_mid, strict=True))
        low = mids <= 0.07
        assert np.abs(z_mid - smooth(mids))[low].max() < 1.5e-4
    assert max(normal.values()) < 3e-4, normal
    assert max(vertical.values()) < 5e-4, vertical


def test_kernel_is_callable_from_compiled_code():
    f = facts.load()
    test = bowl_collision(f.bowls["S"], make_object("glue_stick"))
    fn, arrays = kernel(test)

    @njit
    def count(poses, *arrays):
        n = 0
        for k in range(poses.shape[0]):
            if fn(poses[k], *arrays):
                n += 1
        return n

    rng = np.random.default_rng(0)
    poses = _poses(rng, f.bowls["S"], make_object("glue_stick"), 300)
    assert count(poses, *arrays) == int(test.in_collision(poses).sum())
    assert test.n_queries == 600


def test_least_lift_frees_a_ball_on_a_plane_by_its_depth():
    floor = Box((0.1, 0.1, 0.01), pose=Pose((0.0, 0.0, -0.01)))
    test = SdfCollision([Ball((0.0, 0.0, 0.0), 0.02)], boxes=[floor])
    x = np.array([0.0, 0.0, 0.019, 0, 0, 0, 1.0])  # 1 mm deep
    lift = least_lift(test, x, clearance=1e-5)
    assert lift == pytest.approx(1e-3 + 1e-5, abs=2e-7)
    assert test.clearance(x)[0] == pytest.approx([-1e-3, -1e-3], abs=1e-9)


def test_torus_cut_faces_are_flat_and_the_gap_is_open():
    """A thin probe at the gap's centre passes; at the cut plane it touches; a ball just
    beyond the cut plane (in the gap) is free where a round cap would hit it."""
    big, a = 0.042, 0.0105
    ring = TorusSector(big, a, math.radians(30), math.radians(330))  # gap around +x
    wall = Box((0.001, 0.001, 0.001), pose=Pose((big, 0.0, 0.0)))
    test = SdfCollision([ring], boxes=[wall])
    assert not test.in_collision(np.array([0, 0, 0, 0, 0, 0, 1.0]))[0]
    # the cut plane at 30 deg: the box at (big cos 30, big sin 30) sits on it
    for phi, hit in ((30.5, True), (29.0, False)):
        # a tiny box just inside / outside the cut plane, on the centre circle
        p = big * np.array([math.cos(math.radians(phi)), math.sin(math.radians(phi)), 0.0])
        t = SdfCollision([ring], boxes=[Box((1e-5, 1e-5, 1e-5), pose=Pose(tuple(p)))])
        assert t.in_collision(np.array([0, 0, 0, 0, 0, 0, 1.0]))[0] == hit
    # a round cap would reach asin(a / big) = 14.5 deg beyond the plane
    p = big * np.array([math.cos(math.radians(20)), math.sin(math.radians(20)), 0.0])
    t = SdfCollision([ring], boxes=[Box((1e-4, 1e-4, 1e-4), pose=Pose(tuple(p)))])
    assert not t.in_collision(np.array([0, 0, 0, 0, 0, 0, 1.0]))[0]


def test_an_obstacle_inside_the_object_is_a_collision():
    """A small box wholly inside the tape roll (no surface touches it) and the roll wholly
    inside a big box both collide."""
    tape = make_object("tape_roll")
    small = Box((0.005, 0.005, 0.005), pose=Pose((0.3, 0.0, 0.0)))
    big = Box((0.1, 0.1, 0.1), pose=Pose((-0.5, 0.0, 0.0)))
    test = SdfCollision(tape.pieces, boxes=[small, big])
    flags = test.in_collision(np.array([[0.3, 0, 0, 0, 0, 0, 1.0], [-0.5, 0, 0, 0, 0, 0, 1.0],
                                        [0.0, 0, 0, 0, 0, 0, 1.0]]))
    assert flags.tolist() == [True, True, False]


def test_bad_inputs_name_the_field():
    with pytest.raises(InvalidConfig, match="Revolution.polygon"):
        Revolution(np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.01]]))
    with pytest.raises(InvalidConfig, match="Revolution.polygon"):
        Revolution(np.array([[0.0, 0.0], [0.01, 0.01], [0.01, 0.0], [0.0, 0.01]]))
    with pytest.raises(InvalidConfig, match="TaperedSegment.ra"):
        TaperedSegment((0, 0, 0), (1, 0, 0), float("nan"), 0.1)
    with pytest.raises(InvalidConfig, match="TorusSector.minor"):
        TorusSector(0.01, 0.02, 0.0, 1.0)
    with pytest.raises(InvalidConfig, match="tolerance"):
        SdfCollision([Ball((0, 0, 0), 0.01)], boxes=[Box((1, 1, 1))], tolerance=-1.0)
    with pytest.raises(InvalidConfig, match="x"):
        SdfCollision([Ball((0, 0, 0), 0.01)], boxes=[Box((1, 1, 1))]).in_collision(np.zeros(3))


@pytest.mark.slow
def test_the_pybullet_comparison_reports_costs_and_agreement():
    from sfx.bowls.geometry import measure_against_pybullet

    out = measure_against_pybullet("glue_stick", "S", n=50)
    assert out["disagree"] < 0.05
    assert out["disagree_max_clearance"] < 5e-5  # mesh chords: 0.04 mm
    assert all(out[k] > 0 for k in out if k.endswith("_us"))


@pytest.mark.slow
@pytest.mark.parametrize(("name", "band"), [
    ("tennis_ball", 5e-5), ("tape_roll", 5e-5), ("glue_stick", 5e-5), ("banana", 2e-3),
    ("torus_45", 1e-3), ("torus_120", 1e-3)])
def test_pybullet_disagrees_only_near_contact(name, band):
    """pybullet (the shell as a concave mesh of 96 azimuths, the object's sim_shapes)
    against the exact test in bowl S, at random poses in the bowl and near the start:
    they disagree only where the exact clearance is within ``band`` of contact (mesh
    chords 0.04 mm inside the surface; the banana's capsules and the torus's capsule
    chain are approximations by up to ~1.5 / 0.5 mm)."""
    from sfx.bowls.geometry import bowl_world, free_start
    from sfx.collision import RigidCollision

    f = facts.load()
    bowl, obj = f.bowls["S"], make_object(name)
    rng = np.random.default_rng(7)
    poses = _poses(rng, bowl, obj, 300)
    start = free_start(name, "S").pose
    near = np.tile(start, (300, 1))
    near[:, :3] += rng.normal(0, 2e-3, (300, 3))
    turn = Rotation.from_rotvec(rng.normal(0, 0.05, (300, 3)))
    near[:, 3:] = (turn * Rotation.from_quat(start[3:])).as_quat()
    poses = np.vstack([poses, near])
    exact = bowl_collision(bowl, obj)
    world = bowl_world(bowl)
    try:
        flags_pb = RigidCollision(world, obj.model()).in_collision(poses)
    finally:
        world.close()
    flags = exact.in_collision(poses)
    differ = flags != flags_pb
    assert differ.mean() < 0.05
    if differ.any():
        c = exact.clearance(poses[differ], tol=1e-5, max_cells=200_000)
        assert np.all(c[:, 0] < band), c
        assert np.all(c[:, 1] > -band), c


def test_coaxial_contacts_are_decided_exactly_and_cheaply():
    """A torus (cut or whole) and the tape roll lying level and centred on bowl S's axis
    touch the shell all around a circle. Their exact clearance is a 2D one: the tube's
    section circle (the tape's section rectangle) against the profile polygon. 3 um above
    and below it the flags are right, in few cells (the projected (r, z) bounds)."""
    f = facts.load()
    bowl = f.bowls["S"]
    oracle = Oracle(bowl)
    oracle.boxes = np.zeros((0, 6))  # the shell alone (the tape would sit on the plate)
    shell = shell_solid(bowl)
    torus = make_object("torus_45")
    big, a = torus.dims["centre_radius"], torus.dims["tube_radius"]
    ring = TorusSector(big, a, 0.0, 2 * math.pi)
    tape = make_object("tape_roll")
    psi = np.linspace(0, 2 * np.pi, 20001)
    for name, pieces, section, centre in (
            ("full torus", [ring], lambda z: np.column_stack(
                [big + a * np.cos(psi), np.zeros_like(psi), z + a * np.sin(psi)]), (0, 0)),
            ("cut torus", torus.pieces, lambda z: np.column_stack(
                [big + a * np.cos(psi), np.zeros_like(psi), z + a * np.sin(psi)]),
             -torus.dims["centroid_offset"] * np.array(
                 [math.cos(math.radians(torus.dims["gap_azimuth_deg"])),
                  math.sin(math.radians(torus.dims["gap_azimuth_deg"]))])),
            ("tape", tape.pieces, lambda z: np.column_stack(
                [np.linspace(0, 0.02685, 20001), np.zeros(20001),
                 np.full(20001, z - 0.00998)]), (0, 0))):
        test = SdfCollision(pieces, [shell])
        # the height at which the section, lowered from above, touches the profile
        hi = 0.06
        while oracle.sd(section(hi - 5e-4)).min() > 0:
            hi -= 5e-4
        lo = hi - 5e-4
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if oracle.sd(section(mid)).min() <= 0 else (lo, mid)
        for dz, hit in ((3e-6, False), (-3e-6, True)):
            x = np.array([*np.asarray(centre, float), hi + dz, 0, 0, 0, 1.0])
            test.stats[:] = 0
            assert test.in_collision(x)[0] == hit, (name, dz)
            assert test.stats[1] < 3000, (name, int(test.stats[1]))


def test_a_moved_shell_equals_the_object_moved_back():
    """The same scene in two frames: the shell (and plate) at a pose P with the object at
    x, and at the identity with the object at P^-1 x: equal flags and clearances."""
    f = facts.load()
    bowl = f.bowls["M"]
    pose = Pose((0.03, -0.02, 0.05), tuple(Rotation.from_rotvec([0.3, -0.2, 0.5]).as_quat()))
    rng = np.random.default_rng(11)
    for name in ("torus_90", "tape_roll", "banana"):
        obj = make_object(name)
        here = bowl_collision(bowl, obj)
        boxes = [Box(b.half_extents, pose=pose.compose(b.pose)) for b in handle_boxes(bowl)]
        moved = SdfCollision(obj.pieces, [Revolution(shell_polygon(bowl), pose=pose)], boxes)
        local = _poses(rng, bowl, obj, 300)
        start = f.poses.get((name, "S"), f.poses[("tape_roll", "S")]).pose7()
        local = np.vstack([local, np.tile(start, (50, 1)) + np.column_stack(
            [rng.normal(0, 1e-3, (50, 3)), np.zeros((50, 4))])])
        local[:, 3:] /= np.linalg.norm(local[:, 3:], axis=1, keepdims=True)
        rot = Rotation.from_quat(pose.quat)
        world = np.column_stack([rot.apply(local[:, :3]) + pose.pos,
                                 (rot * Rotation.from_quat(local[:, 3:])).as_quat()])
        assert np.array_equal(here.in_collision(local), moved.in_collision(world)), name
        c0 = here.clearance(local[-5:], tol=1e-5, max_cells=50_000)
        c1 = moved.clearance(world[-5:], tol=1e-5, max_cells=50_000)
        assert np.all(c1[:, 0] <= c0[:, 1] + 1e-9)
        assert np.all(c0[:, 0] <= c1[:, 1] + 1e-9)
