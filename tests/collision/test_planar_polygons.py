"""The exact 2D backend (sfx.collision.planar) against an independent numpy oracle and
against pybullet on the extruded prisms; what its factory refuses."""

import numpy as np
import pytest

from sfx.collision import make_collision
from sfx.collision.base import UnsupportedBackend
from sfx.collision.planar import PlanarCollision, convex_hull_2d, planar_collision
from sfx.collision.world import CollisionWorld
from sfx.config import compose
from sfx.geometry import Box, Pose, Sphere
from sfx.objects import RigidBody
from sfx.objects.planar import PlanarArm, PlanarBody, prism
from sfx.scenarios import load_scene


def _segments_cross(p, q, r, s):
    """Closed segments p-q and r-s intersect (orientation tests, collinear overlaps)."""
    def orient(a, b, c):
        return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))

    def on(a, b, c):
        return (min(a[0], b[0]) <= c[0] <= max(a[0], b[0])
                and min(a[1], b[1]) <= c[1] <= max(a[1], b[1]))

    o1, o2, o3, o4 = orient(p, q, r), orient(p, q, s), orient(r, s, p), orient(r, s, q)
    if o1 != o2 and o3 != o4:
        return True
    return ((o1 == 0 and on(p, q, r)) or (o2 == 0 and on(p, q, s))
            or (o3 == 0 and on(r, s, p)) or (o4 == 0 and on(r, s, q)))


def _inside(poly, pt):
    """Point in (or on) a convex counter-clockwise polygon."""
    d = np.roll(poly, -1, axis=0) - poly
    cross = d[:, 0] * (pt[1] - poly[:, 1]) - d[:, 1] * (pt[0] - poly[:, 0])
    return bool(np.all(cross >= -1e-12))


def oracle(a, b):
    """Two convex polygons intersect (touching included): an edge pair crosses, or one
    holds a vertex of the other. Independent of the separating-axis kernel."""
    for i in range(len(a)):
        for j in range(len(b)):
            if _segments_cross(a[i], a[(i + 1) % len(a)], b[j], b[(j + 1) % len(b)]):
                return True
    return _inside(a, b[0]) or _inside(b, a[0])


def test_convex_hull_is_counter_clockwise_and_drops_interior_points():
    rng = np.random.default_rng(0)
    pts = rng.uniform(-1, 1, (200, 2))
    hull = convex_hull_2d(pts)
    d = np.roll(hull, -1, axis=0) - hull
    cross = d[:, 0] * np.roll(d, -1, axis=0)[:, 1] - d[:, 1] * np.roll(d, -1, axis=0)[:, 0]
    assert np.all(cross > 0)
    assert all(_inside(hull, p) for p in pts)


def test_snaplock_kernel_agrees_with_the_oracle_and_with_pybullet():
    scene = load_scene(compose(["scenario=snaplock"]).scenario, "B")
    p = scene.problem
    assert isinstance(p.collision, PlanarCollision)  # the scenario's default backend
    pyb = make_collision(p.model, scene.world, "pybullet")
    rng = np.random.default_rng(1)
    n = 1500
    x = np.tile(p.start, (n, 1))
    x[:, :2] += rng.normal(0.0, 2e-4, (n, 2))
    x[:, 2] += rng.normal(0.0, 0.004, n)
    x[:, 3] = rng.uniform(-0.1, 0.02, n)
    got = p.collision.in_collision(x)
    assert 0.2 < got.mean() < 0.9  # both answers occur
    obstacles = [poly for ob in scene.world.obstacles.values() for s in ob.shapes
                 for poly in [convex_hull_2d(ob.pose.apply(s.vertices)[:, :2])]]
    want = np.array([any(oracle(a, b) for a in p.model.polygons_at(s) for b in obstacles)
                     for s in x])
    assert np.array_equal(got, want)
    assert np.array_equal(got, pyb.in_collision(x))
    assert p.collision.in_collision(x[3])[0] == got[3]  # the one-state path
    pyb.close()
    scene.close()


def test_touching_is_a_collision_and_a_gap_is_free():
    world = CollisionWorld()
    world.add_obstacle([Box((0.01, 0.01, 0.01))], name="b")  # spans z +-0.01
    m = PlanarBody((np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]]),),
                   depth=0.005)
    col = planar_collision(m, world)
    x = np.array([[0.01, 0.0, 0.0], [0.01 + 1e-9, 0.0, 0.0], [-0.02 - 1e-9, 0.0, 0.0]])
    assert col.in_collision(x).tolist() == [True, False, False]
    assert col.min_feature == pytest.approx(0.01)
    world.close()


def test_the_factory_refuses_what_it_cannot_test():
    world = CollisionWorld()
    world.add_obstacle([Box((0.01, 0.01, 0.001))], name="thin")  # 2 mm: thinner than the key
    m = PlanarBody((np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]]),),
                   depth=0.005)
    with pytest.raises(UnsupportedBackend, match="spans z"):
        planar_collision(m, world)
    tilted = CollisionWorld()
    tilted.add_obstacle([Box((0.01, 0.01, 0.01))], Pose(quat=(0.1, 0.0, 0.0, 1.0)), name="t")
    with pytest.raises(UnsupportedBackend, match="rotated about z only"):
        planar_collision(m, tilted)
    ball = CollisionWorld()
    ball.add_obstacle([Sphere(0.01)], name="s")
    with pytest.raises(UnsupportedBackend, match="not a prism or box"):
        planar_collision(m, ball)
    with pytest.raises(UnsupportedBackend, match="2D workspace"):
        planar_collision(RigidBody(shapes=(Sphere(0.01),)), world)
    for w in (world, tilted, ball):
        w.close()


def test_arms_and_prisms_from_the_model_geometry():
    """The backend reads the model's prisms: an arm bent into the obstacle collides."""
    beam = np.array([[0.0, -0.001], [0.03, -0.001], [0.03, 0.001], [0.0, 0.001]])
    m = PlanarBody((np.array([[-0.005, -0.005], [0.005, -0.005], [0.005, 0.005],
                              [-0.005, 0.005]]),),
                   (PlanarArm((beam,), (0.0, 0.0), 1.0, (-1.0, 1.0)),), depth=0.004)
    world = CollisionWorld()
    world.add_obstacle([prism(np.array([[0.0, 0.02], [0.04, 0.02], [0.04, 0.03],
                                        [0.0, 0.03]]), 0.01)], name="shelf")
    col = planar_collision(m, world)
    flags = col.in_collision(np.array([[0, 0, 0, 0.0], [0, 0, 0, 0.9], [0, 0, 0, -0.9]]))
    assert flags.tolist() == [False, True, False]
    world.close()
