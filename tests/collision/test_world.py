"""Tests of sfx.geometry and sfx.world against independent exact geometry.

Every collision count is compared with an analytic test, so that a silently dropped
shape (pybullet keeps 16 children per compound) or a rounded corner (collision margins)
cannot pass. Run this file as a script to print timings of the hot paths.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from sfx.geometry import (
    Box,
    Capsule,
    Cylinder,
    Mesh,
    Pose,
    Sphere,
    aabb,
    bounding_radius,
    capsule_chain,
    min_feature_size,
    quat_rotate,
    torus_capsules,
)
from sfx.world import CollisionWorld, pb

SHELL = 2e-4  # points this close to a surface are not compared


# ----------------------------------------------------------------- analytic references


def seg_dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances (N, S) from points p (N, 3) to segments a-b (S, 3)."""
    ab = b - a
    ap = p[:, None, :] - a[None]
    t = np.clip((ap * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    return np.linalg.norm(ap - t[..., None] * ab[None], axis=-1)


def capsules_dist(p: np.ndarray, caps: list[Capsule]) -> np.ndarray:
    """Signed-ish distance (N,) from points to a union of capsules (< 0 inside)."""
    ends = np.array([c.endpoints() for c in caps])
    radii = np.array([c.radius for c in caps])
    return (seg_dist(p, ends[:, 0], ends[:, 1]) - radii).min(1)


def box_dist(p: np.ndarray, half: np.ndarray, pose: Pose) -> np.ndarray:
    """Distance (N,) from points to a posed box, negative inside."""
    inv = np.array(pose.quat) * np.array([-1, -1, -1, 1])
    local = quat_rotate(inv, p - np.asarray(pose.pos))
    q = np.abs(local) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(q.max(1), 0.0)
    return outside + inside


def segment_sphere_dist(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Distances (N,) from segments a[i]-b[i] to the point c."""
    ab = b - a
    t = np.clip(((c - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * ab - c, axis=1)


def random_quats(rng: np.random.Generator, n: int) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def hook_capsules(radius: float = 0.012) -> list[Capsule]:
    """A hook of 29 capsules: a 12-segment shank and a 17-segment curved tip."""
    shank = np.stack([np.zeros(13), np.zeros(13), np.linspace(0.25, 0.05, 13)], 1)
    ang = np.linspace(math.pi, 2.0 * math.pi, 18)[1:]
    tip = np.stack([0.05 + 0.05 * np.cos(ang), np.zeros(17), 0.05 + 0.05 * np.sin(ang)], 1)
    return capsule_chain(np.vstack([shank, tip]), radius)


@pytest.fixture
def world():
    with CollisionWorld() as w:
        yield w


# ----------------------------------------------------------------- geometry


def test_torus_capsules_chords_meet_on_centre_circle():
    caps = torus_capsules(0.1, 0.01, 24)
    assert len(caps) == 24
    chord = 2 * 0.1 * math.sin(math.pi / 24)
    assert all(c.length == pytest.approx(chord) for c in caps)
    ends = np.array([c.endpoints() for c in caps])
    np.testing.assert_allclose(np.linalg.norm(ends[..., :2], axis=-1), 0.1, atol=1e-12)
    np.testing.assert_allclose(ends[:-1, 1], ends[1:, 0], atol=1e-12)
    np.testing.assert_allclose(ends[-1, 1], ends[0, 0], atol=1e-12)
    assert bounding_radius(caps) == pytest.approx(0.11)
    assert min_feature_size(caps) == pytest.approx(0.02)
    low, high = aabb(caps)
    np.testing.assert_allclose(high, [0.11, 0.11 * math.cos(math.pi / 24) + 0.0, 0.01], atol=2e-3)
    np.testing.assert_allclose(low[2], -0.01)


def test_torus_sector_and_pose():
    pose = Pose((1.0, 0.0, 0.0), (math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)))
    caps = torus_capsules(0.1, 0.01, 6, pose=pose, sector=(0.0, math.pi))
    ends = np.array([c.endpoints() for c in caps])
    # rotated +90 deg about x: the ring's y axis becomes z, so the half ring is at z >= 0
    assert ends[..., 2].min() > -1e-12
    np.testing.assert_allclose(ends[0, 0], [1.1, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(ends[-1, 1], [0.9, 0.0, 0.0], atol=1e-12)


def test_feature_sizes_and_bounding_radius():
    cyl = Cylinder(0.2, 0.01, pose=Pose((0.0, 0.0, 1.0)))
    assert min_feature_size([Sphere(0.3), cyl]) == pytest.approx(0.01)
    assert bounding_radius([cyl]) == pytest.approx(math.hypot(1.005, 0.2))
    assert min_feature_size([Box((0.1, 0.02, 0.3))]) == pytest.approx(0.04)
    verts = np.array([[0, 0, 0], [1, 0, 0], [0, 0.5, 0], [0, 0, 0.25]], float)
    mesh = Mesh(verts, np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]))
    assert min_feature_size([mesh]) == pytest.approx(0.25)
    assert bounding_radius([mesh]) == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Sphere(0.0), r"Sphere\.radius = 0\.0: must be"),
        (lambda: Capsule(-0.1, 1.0), r"Capsule\.radius = -0\.1: must be .*> 0"),
        (lambda: Capsule(0.1, float("nan")), r"Capsule\.length = nan"),
        (lambda: Cylinder(0.1, -2.0), r"Cylinder\.length = -2\.0"),
        (lambda: Box((0.1, 0.0, 0.1)), r"Box\.half_extents = \(0\.1, 0\.0, 0\.1\)"),
        (lambda: Box((0.1, 0.1)), r"Box\.half_extents"),
        (lambda: Pose((0.0, float("inf"), 0.0)), r"Pose\.pos"),
        (lambda: Pose(quat=(0.0, 0.0, 0.0, 0.0)), r"Pose\.quat"),
        (lambda: Mesh(np.zeros((4, 2)), np.array([[0, 1, 2]])), r"Mesh\.vertices"),
        (lambda: Mesh(np.zeros((3, 3)), np.array([[0, 1, 3]])), r"Mesh\.faces"),
        (lambda: torus_capsules(0.1, 0.01, 0), r"n_segments = 0"),
        (lambda: capsule_chain([[0, 0, 0], [0, 0, 0]], 0.1), r"points\[0\] == points\[1\]"),
    ],
)
def test_shape_validation_names_the_field(make, match):
    with pytest.raises(ValueError, match=match):
        make()


# ----------------------------------------------------------------- rigid checker


def test_ring_of_24_capsules_matches_analytic(world):
    ring = torus_capsules(0.1, 0.01, 24)
    world.add_obstacle(ring, name="ring")
    point = world.rigid_checker([Sphere(1e-4)])
    rng = np.random.default_rng(0)
    n = 2000
    pts = rng.uniform([-0.12, -0.12, -0.015], [0.12, 0.12, 0.015], size=(n, 3))
    poses = np.hstack([pts, np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))])
    got = point.in_collision(poses)
    d = capsules_dist(pts, ring) - 1e-4  # distance from the tiny sphere's surface
    far = np.abs(d) > SHELL
    assert 200 < (d < 0).sum() < n - 200  # both outcomes are well represented
    assert np.array_equal(got[far], d[far] < 0)
    assert point.n_queries == n
    # capsules 17..24 (those beyond pybullet's 16 children), radially from their chord
    # midpoints: the centre circle, just inside and just outside the tube
    th = (np.arange(16, 24) + 0.5) * 2 * math.pi / 24
    chord_mid = 0.1 * math.cos(math.pi / 24)
    for r, expected in ((0.1, True), (chord_mid + 0.0098, True), (chord_mid + 0.0103, False)):
        centres = np.stack([r * np.cos(th), r * np.sin(th), np.zeros(8)], 1)
        flags = point.in_collision(np.hstack([centres, np.tile([0, 0, 0, 1.0], (8, 1))]))
        assert flags.tolist() == [expected] * 8


def test_ring_object_against_box_beyond_16_shapes(world):
    """The object side is split too: only capsule 21 of the ring can reach the box."""
    world.add_obstacle([Box((0.005, 0.005, 0.005))])
    ring = torus_capsules(0.1, 0.01, 24)
    checker = world.rigid_checker(ring)
    th = 20.5 * 2 * math.pi / 24
    # place the ring so that capsule 21's centre-line midpoint is at the box centre
    mid = 0.1 * math.cos(math.pi / 24)
    pos = -mid * np.array([math.cos(th), math.sin(th), 0.0])
    assert checker.in_collision_one(np.r_[pos, 0, 0, 0, 1.0])
    assert not checker.in_collision_one(np.r_[pos + [0, 0, 0.0151], 0, 0, 0, 1.0])


def test_sphere_vs_rotated_box_matches_analytic(world):
    half = np.array([0.1, 0.05, 0.2])
    box_pose = Pose((0.3, -0.2, 0.1), (0.2, -0.3, 0.4, 0.8))
    world.add_obstacle([Box(tuple(half))], pose=box_pose)
    radius = 0.03
    ball = world.rigid_checker([Sphere(radius, pose=Pose((0.02, 0.0, 0.0)))])
    rng = np.random.default_rng(1)
    n = 1500
    pos = np.asarray(box_pose.pos) + rng.uniform(-0.3, 0.3, size=(n, 3))
    quats = random_quats(rng, n)
    got = ball.in_collision(np.hstack([pos, quats]))
    centres = pos + np.array([quat_rotate(q, np.array([0.02, 0.0, 0.0])) for q in quats])
    d = box_dist(centres, half, box_pose) - radius
    far = np.abs(d) > SHELL
    assert 100 < (d < 0).sum() < n - 100
    assert np.array_equal(got[far], d[far] < 0)


def test_margins_are_zero_box_corner_and_cylinder_rim(world):
    world.add_obstacle([Box((0.1, 0.2, 0.3))])
    world.add_obstacle([Cylinder(0.1, 0.4)], pose=Pose((1.0, 0.0, 0.0)))
    ball = world.rigid_checker([Sphere(0.05)])
    u = np.array([0.1, 0.2, 0.3]) / np.linalg.norm([0.1, 0.2, 0.3])
    v = np.array([1.0, 0.0, 1.0]) / math.sqrt(2.0)
    for eps, expected in ((1e-5, False), (-1e-5, True)):
        corner = np.array([0.1, 0.2, 0.3]) + (0.05 + eps) * u
        rim = np.array([1.1, 0.0, 0.2]) + (0.05 + eps) * v
        assert ball.in_collision_one(np.r_[corner, 0, 0, 0, 1.0]) is expected
        assert ball.in_collision_one(np.r_[rim, 0, 0, 0, 1.0]) is expected


def test_meshes_convex_and_concave(world):
    v = np.array([[x, y, z] for x in (-0.1, 0.1) for y in (-0.1, 0.1) for z in (-0.1, 0.1)])
    f = np.array(
        [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1]]
        + [[2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    )
    world.add_obstacle([Mesh(v, f, concave=False)], name="hull")
    world.add_obstacle([Mesh(v, f, concave=True)], pose=Pose((1.0, 0.0, 0.0)), name="shell")
    ball = world.rigid_checker([Sphere(0.005)])
    cases = {
        (0.0, 0.0, 0.0): True,  # inside the convex hull
        (0.104, 0.0, 0.0): True,
        (0.106, 0.0, 0.0): False,
        (1.0, 0.0, 0.0): False,  # inside the closed concave surface: not touching it
        (1.096, 0.0, 0.0): True,
        (1.106, 0.0, 0.0): False,
    }
    for p, expected in cases.items():
        assert ball.in_collision_one([*p, 0.0, 0.0, 0.0, 1.0]) is expected, p
    with pytest.raises(ValueError, match="concave"):
        world.rigid_checker([Mesh(v, f, concave=True)])


def test_hook_of_29_capsules_every_capsule_counts(world):
    hook = hook_capsules()
    assert len(hook) == 29
    world.add_obstacle(hook, name="hook")
    point = world.rigid_checker([Sphere(1e-4)])
    mids = np.array([c.pose.pos for c in hook])
    assert point.in_collision(np.hstack([mids, np.tile([0, 0, 0, 1.0], (29, 1))])).all()
    lowest = min(c.endpoints()[:, 2].min() for c in hook) - 0.012
    np.testing.assert_allclose(world.obstacle_aabb()[0][2], lowest, atol=1e-12)
    assert world.min_feature_size() == pytest.approx(0.024)


def test_set_obstacle_pose_moves_every_link(world):
    ring = torus_capsules(0.1, 0.01, 24)
    world.add_obstacle(ring, name="ring")
    point = world.rigid_checker([Sphere(1e-4)])
    th = 22.5 * 2 * math.pi / 24
    p = [0.1 * math.cos(th), 0.1 * math.sin(th), 0.0]
    assert point.in_collision_one([*p, 0, 0, 0, 1.0])
    world.set_obstacle_pose("ring", Pose((0.0, 0.0, 0.5)))
    assert not point.in_collision_one([*p, 0, 0, 0, 1.0])
    assert point.in_collision_one([p[0], p[1], 0.5, 0, 0, 0, 1.0])
    np.testing.assert_allclose(world.obstacle_aabb()[0][2], 0.49)
    with pytest.raises(KeyError, match="valid are"):
        world.set_obstacle_pose("rong", Pose())


# ----------------------------------------------------------------- chain checker


def test_chain_checker_two_links(world):
    world.add_obstacle([Box((0.1, 0.1, 0.1))])
    chain = world.chain_checker([[Sphere(0.05)], [Box((0.05, 0.02, 0.02))]])
    unit = [0.0, 0.0, 0.0, 1.0]
    overlapping_links = [[0.5, 0.0, 0.0, *unit], [0.52, 0.0, 0.0, *unit]]
    link0_hits = [[0.14, 0.0, 0.0, *unit], [0.5, 0.0, 0.0, *unit]]
    link1_hits = [[0.5, 0.0, 0.0, *unit], [0.0, 0.0, 0.11, *unit]]
    link1_misses = [[0.5, 0.0, 0.0, *unit], [0.0, 0.0, 0.13, *unit]]
    got = chain.in_collision(np.array([overlapping_links, link0_hits, link1_hits, link1_misses]))
    assert got.tolist() == [False, True, True, False]
    assert chain.n_queries == 4
    # rotating link 1 by 90 deg about y puts its 0.05 half extent along z
    s = math.sqrt(0.5)
    assert chain.in_collision_one(np.array([[0.5, 0, 0, *unit], [0, 0, 0.14, 0, s, 0, s]]))
    with pytest.raises(ValueError, match="shape"):
        chain.in_collision(np.zeros((2, 3, 7)))


# ----------------------------------------------------------------- band checker


def test_band_checker_box_cases(world):
    world.add_obstacle([Box((0.1, 0.1, 0.1))], name="box")
    world.add_obstacle([Cylinder(0.1, 0.4)], pose=Pose((2.0, 0.0, 0.0)), name="wrist")
    band = world.band_checker()
    through = [[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]]
    inside = [[-0.05, 0.0, 0.0], [0.05, 0.02, 0.0]]
    missing = [[-0.5, 0.0, 0.2], [0.5, 0.0, 0.2]]
    got = band.in_collision(np.array([through, inside, missing]), closed=False)
    assert got.tolist() == [True, True, False]
    # octagon around the cylinder: its sides are 0.15 cos(pi / 8) = 0.139 from the axis
    ang = np.arange(8) * 2 * math.pi / 8
    octagon = np.stack([2.0 + 0.15 * np.cos(ang), 0.15 * np.sin(ang), np.zeros(8)], 1)
    assert band.in_collision(octagon[None], closed=True).tolist() == [False]
    squeezed = octagon.copy()
    squeezed[:, :2] = [2.0, 0.0] + 0.105 * (octagon[:, :2] - [2.0, 0.0]) / 0.15
    # vertices outside (0.105) but sides at 0.097 cut the cylinder
    assert band.in_collision(squeezed[None], closed=True).tolist() == [True]
    # open polyline: the missing closing segment is what would have touched
    open_band = np.array([[[2.0, 0.3, 0.0], [2.3, 0.3, 0.0], [2.3, -0.3, 0.0], [2.0, -0.09, 0.0]]])
    assert band.in_collision(open_band, closed=False).tolist() == [True]  # last point inside
    open_band[0, 3] = [2.0, -0.3, 0.0]
    assert band.in_collision(open_band, closed=False).tolist() == [False]
    assert band.in_collision(open_band, closed=True).tolist() == [True]


def cylinder_sd(p: np.ndarray, radius: float, half: float) -> np.ndarray:
    """Signed distance (...,) to a z-axis cylinder centred at the origin."""
    dr = np.linalg.norm(p[..., :2], axis=-1) - radius
    dz = np.abs(p[..., 2]) - half
    out = np.hypot(np.maximum(dr, 0.0), np.maximum(dz, 0.0))
    return np.where((dr > 0) | (dz > 0), out, np.maximum(dr, dz))


def check_random_segments(band, centre, dist, n, scale, rng, radius=0.0):
    """Random segments near ``centre``: flags must match ``dist(a, b) < radius``."""
    a = centre + rng.uniform(-scale, scale, size=(n, 3))
    b = a + rng.normal(scale=0.5 * scale, size=(n, 3))
    got = band.in_collision(np.stack([a, b], 1), closed=False)
    d = dist(a, b) - radius
    far = np.abs(d) > SHELL
    assert 0.1 * n < (d < 0).sum() < 0.9 * n
    assert np.array_equal(got[far], d[far] < 0)
    return a, b


@pytest.mark.parametrize("radius", [0.0, 0.02])
def test_band_random_segments_vs_sphere(world, radius):
    centre = np.array([0.1, -0.2, 0.3])
    world.add_obstacle([Sphere(0.15)], pose=Pose(tuple(centre)))
    # other checkers' bodies must not be hit by the band's rays
    world.rigid_checker([Box((0.5, 0.5, 0.5))]).in_collision_one([0.1, -0.2, 1.5, 0, 0, 0, 1])
    band = world.band_checker(radius)
    n = 1500 if radius == 0 else 400

    def dist(a, b):
        return segment_sphere_dist(a, b, centre) - 0.15

    rng = np.random.default_rng(2)
    a, b = check_random_segments(band, centre, dist, n, 0.25, rng, radius)
    inside = (np.linalg.norm(a - centre, axis=1) < 0.15) & (
        np.linalg.norm(b - centre, axis=1) < 0.15
    )
    assert inside.sum() > 5  # segments wholly inside the obstacle are part of the sample
    assert band.n_queries == n


def test_band_grazing_rays_are_confirmed(world):
    """Rays report segments passing within ~1 mm of a sphere: those must not count."""
    world.add_obstacle([Sphere(0.1)])
    band = world.band_checker()
    rng = np.random.default_rng(4)
    normal = rng.normal(size=(300, 3))
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    tangent = np.cross(normal, rng.normal(size=(300, 3)))
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    for gap, expected in ((5e-4, False), (-5e-4, True)):
        foot = (0.1 + gap) * normal
        segs = np.stack([foot - 0.3 * tangent, foot + 0.3 * tangent], 1)
        assert band.in_collision(segs, closed=False).tolist() == [expected] * 300


@pytest.mark.parametrize("kind", ["box", "cylinder"])
def test_band_random_segments_vs_box_and_cylinder(world, kind):
    """Rays miss zero-margin boxes and small-margin cylinders: both paths are checked."""
    shape = Box((0.1, 0.1, 0.1)) if kind == "box" else Cylinder(0.1, 0.2)
    world.add_obstacle([shape])
    band = world.band_checker()
    t = np.linspace(0.0, 1.0, 801)

    def dist(a, b):  # dense sampling along the segment: accurate to ~1e-4 for |d| > SHELL
        p = a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]
        if kind == "box":
            q = np.abs(p) - 0.1
            sd = np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(-1), 0.0)
        else:
            sd = cylinder_sd(p, 0.1, 0.1)
        return sd.min(1)

    check_random_segments(band, np.zeros(3), dist, 1000, 0.2, np.random.default_rng(3))


def test_band_against_ring_links(world):
    """Segments that cross only capsules 17..24 of a ring obstacle."""
    world.add_obstacle(torus_capsules(0.1, 0.01, 24))
    band = world.band_checker()
    th = (np.arange(16, 24) + 0.5) * 2 * math.pi / 24
    r = 0.1 * math.cos(math.pi / 24)
    a = np.stack([r * np.cos(th), r * np.sin(th), np.full(8, -0.05)], 1)
    b = a + [0.0, 0.0, 0.1]
    assert band.in_collision(np.stack([a, b], 1), closed=False).all()
    assert not band.in_collision(np.stack([a * 0.8, b * 0.8], 1), closed=False).any()


# ----------------------------------------------------------------- lifetime and pictures


def test_close_disconnects_and_worlds_are_independent():
    a = CollisionWorld()
    b = CollisionWorld()
    assert a.client_id != b.client_id
    a.add_obstacle([Box((0.1, 0.1, 0.1))])
    ca = a.rigid_checker([Sphere(0.01)])
    cb = b.rigid_checker([Sphere(0.01)])
    origin = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    assert ca.in_collision_one(origin)
    assert not cb.in_collision_one(origin)
    assert a.n_queries == 1
    cid = a.client_id
    a.close()
    a.close()  # idempotent
    assert not a.is_connected
    assert a.client_id == -1
    with pytest.raises(pb.error):
        pb.getNumBodies(physicsClientId=cid)
    with pytest.raises(pb.error):
        ca.in_collision_one(origin)
    assert b.is_connected
    assert not cb.in_collision_one(origin)
    with CollisionWorld() as c:  # may reuse a's id: a's checker must still refuse
        c.add_obstacle([Box((0.1, 0.1, 0.1))])
        with pytest.raises(pb.error):
            ca.in_collision_one(origin)
    assert not c.is_connected
    b.close()


def test_render_shows_obstacles(world):
    world.add_obstacle([Box((0.1, 0.1, 0.1))], color=(1.0, 0.0, 0.0, 1.0))
    ring = world.rigid_checker(torus_capsules(0.1, 0.01, 24), color=(0.0, 0.0, 1.0, 1.0))
    ring.set_pose([0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 1.0])
    img = world.render((0.0, 0.0, 0.05), 0.8, yaw=30.0, pitch=-30.0, width=64, height=48)
    assert img.shape == (48, 64, 3)
    assert img.dtype == np.uint8
    red = (img[..., 0] > 150) & (img[..., 1] < 80) & (img[..., 2] < 80)
    blue = (img[..., 2] > 150) & (img[..., 0] < 80) & (img[..., 1] < 80)
    assert red.sum() > 20
    assert blue.sum() > 5


# ----------------------------------------------------------------- timings


def _us_per_call(fn, args: list, repeat: int = 3) -> float:
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        for x in args:
            fn(x)
        best = min(best, (time.perf_counter() - t) / len(args))
    return 1e6 * best


def _timings() -> dict[str, float]:  # pragma: no cover - run as a script
    rng = np.random.default_rng(0)
    n = 5000
    out = {}
    with CollisionWorld() as w:
        w.add_obstacle(torus_capsules(0.1, 0.01, 24))
        point = w.rigid_checker([Sphere(1e-4)])
        pts = rng.uniform([-0.12, -0.12, -0.015], [0.12, 0.12, 0.015], size=(n, 3))
        poses = np.hstack([pts, np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))])
        out["point vs 24-capsule ring, in_collision_one(list)"] = _us_per_call(
            point.in_collision_one, poses.tolist()
        )
        out["point vs 24-capsule ring, in_collision_one(ndarray)"] = _us_per_call(
            point.in_collision_one, list(poses)
        )
        ring_obj = w.rigid_checker(torus_capsules(0.1, 0.01, 24))
        ring_poses = np.hstack([rng.uniform(-0.15, 0.15, (n, 3)), random_quats(rng, n)])
        flags = ring_obj.in_collision(ring_poses)
        out[f"24-ring object vs 24-ring obstacle ({flags.mean():.0%} hit)"] = _us_per_call(
            ring_obj.in_collision_one, ring_poses.tolist()
        )
    with CollisionWorld() as w:
        w.add_obstacle(hook_capsules())
        point = w.rigid_checker([Sphere(1e-4)])
        pts = rng.uniform([-0.03, -0.03, -0.02], [0.12, 0.03, 0.27], size=(n, 3))
        poses = np.hstack([pts, np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))])
        out["point vs 29-capsule hook, in_collision_one(list)"] = _us_per_call(
            point.in_collision_one, poses.tolist()
        )
        ring_obj = w.rigid_checker(torus_capsules(0.1, 0.0155, 24))
        ring_poses = np.hstack(
            [rng.uniform([-0.1, -0.1, 0], [0.2, 0.1, 0.3], (n, 3)), random_quats(rng, n)]
        )
        flags = ring_obj.in_collision(ring_poses)
        out[f"24-ring object vs 29-capsule hook ({flags.mean():.0%} hit)"] = _us_per_call(
            ring_obj.in_collision_one, ring_poses.tolist()
        )
        t = time.perf_counter()
        ring_obj.in_collision(ring_poses)
        out["24-ring vs hook, in_collision batch, per pose"] = 1e6 * (time.perf_counter() - t) / n
    ang = np.arange(8) * 2 * math.pi / 8
    base = np.stack([0.25 * np.cos(ang), 0.25 * np.sin(ang), np.zeros(8)], 1)
    bands = base + rng.normal(scale=0.05, size=(n, 8, 3))
    ring64 = np.linspace(0.0, 2 * math.pi, 64, endpoint=False)
    frustum = np.vstack(
        [
            np.stack([0.199 * np.cos(ring64), 0.199 * np.sin(ring64), np.full(64, -0.2)], 1),
            np.stack([0.2717 * np.cos(ring64), 0.2717 * np.sin(ring64), np.full(64, 0.2)], 1),
        ]
    )
    wrists = {
        "frustum hull (128 vertices)": Mesh(frustum, np.array([[0, 1, 64]])),
        "cylinder (swept, no rays)": Cylinder(0.2, 0.4),
    }
    for label, shape in wrists.items():
        with CollisionWorld() as w:
            w.add_obstacle([shape])
            band = w.band_checker()
            flags = band.in_collision(bands, closed=True)
            out[f"band of 8 points vs {label} ({flags.mean():.0%} hit), one per call"] = (
                _us_per_call(
                    lambda b, band=band: band.in_collision(b[None], closed=True), list(bands)
                )
            )
            t = time.perf_counter()
            band.in_collision(bands, closed=True)
            out[f"band of 8 points vs {label}, batch of {n}, per band"] = (
                1e6 * (time.perf_counter() - t) / n
            )
    return out


if __name__ == "__main__":  # pragma: no cover
    for name, us in _timings().items():
        print(f"{us:8.2f} us  {name}")  # noqa: T201
