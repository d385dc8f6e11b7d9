"""The planar model (a rigid base with elastic arms, Eq. 1 in 2D): energy by hand, poses,
motion bounds, the goal, seeds and bad input; planned with OMPL through its C-space."""

import math

import numpy as np
import pytest

from sfx.estimators import Budget, estimate
from sfx.objects import ObjectModel
from sfx.objects.planar import PlanarArm, PlanarBody, polygon_width, prism
from sfx.problem import EscapeProblem, GoalRegion
from sfx.seeds import candidates

SQUARE = np.array([[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01], [-0.01, 0.01]])
BEAM = np.array([[0.0, -0.001], [0.03, -0.001], [0.03, 0.001], [0.0, 0.001]])


def body(k=0.5, mass=0.0, g=0.0):
    arm = PlanarArm((BEAM,), (0.01, 0.005), k, (-0.4, 0.3))
    return PlanarBody((SQUARE,), (arm,), mass=mass, g=g, depth=0.004)


def _rot(a):
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


def test_it_is_an_object_model_with_a_planar_real_cspace():
    m = body()
    assert isinstance(m, ObjectModel)
    assert m.space.workspace_dim == 2
    assert not m.space.se3
    assert m.space.blocks == [("real", 0, 4)]
    assert m.coordinate_names == ["x", "y", "theta", "a1"]
    assert m.n_dof == 4
    assert m.deformable
    assert m.energy_terms == (False, True)
    assert m.linear_energy is None
    assert body(k=0.0, mass=2.0, g=9.81).linear_energy == (1, 2.0 * 9.81)


def test_energy_is_eq1_by_hand():
    m = body(k=0.5, mass=0.2, g=9.81)
    x = np.array([[0.1, 0.3, 1.0, -0.2], [0.0, -0.1, 0.0, 0.25]])
    want = 0.2 * 9.81 * x[:, 1] + 0.5 * 0.5 * x[:, 3] ** 2
    np.testing.assert_allclose(m.energy(x), want, rtol=1e-14)
    assert float(m.energy(x[0])) == pytest.approx(want[0], rel=1e-14)  # the scalar path


def test_part_poses_place_the_polygons_by_hand():
    m = body()
    x = np.array([0.02, -0.03, 0.7, -0.3])
    polys = m.polygons_at(x)
    np.testing.assert_allclose(polys[0], SQUARE @ _rot(0.7).T + x[:2], atol=1e-15)
    pivot = x[:2] + _rot(0.7) @ np.array([0.01, 0.005])
    np.testing.assert_allclose(polys[1], BEAM @ _rot(0.4).T + pivot, atol=1e-15)
    # the batched and the one-state paths agree
    xs = np.array([x, [0.0, 0.0, -2.0, 0.1]])
    np.testing.assert_allclose(m.part_poses(xs)[0], m.part_poses(x)[0], atol=1e-15)


def test_displacement_bounds_every_vertex_along_an_edge():
    m = body()
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.0, 401)
    for _ in range(100):
        a = np.r_[rng.uniform(-0.1, 0.1, 2), rng.uniform(-3, 3), rng.uniform(-0.4, 0.3)]
        b = np.r_[rng.uniform(-0.1, 0.1, 2), rng.uniform(-3, 3), rng.uniform(-0.4, 0.3)]
        states = m.interpolate(a, b, t)
        pts = np.array([np.vstack(m.polygons_at(s)) for s in states])
        moved = np.linalg.norm(np.diff(pts, axis=0), axis=-1).sum(axis=0).max()
        assert moved <= m.displacement(a, b) * (1 + 1e-9)


def test_reach_holds_the_body_at_any_joint_angle():
    m = body()
    for a in np.linspace(-0.4, 0.3, 15):
        pts = np.vstack(m.polygons_at(np.array([0.0, 0.0, 0.3, a])))
        assert np.linalg.norm(pts, axis=1).max() <= m.reach + 1e-15


def test_goal_sampling_and_residual():
    m = body(mass=0.1, g=9.81)
    rng = np.random.default_rng(1)
    lo, hi = np.array([-0.5, -0.4]), np.array([-0.3, -0.2])
    for _ in range(20):
        g = m.sample_goal(rng, lo, hi)
        assert np.all(m.anchors(g)[0] >= lo)
        assert np.all(m.anchors(g)[0] <= hi)
        assert m.goal_residual(g) == 0.0
        assert m.energy(g) <= m.goal_energy_sup(lo, hi) + 1e-15
    assert m.goal_residual(np.array([0, 0, 0, 0.2])) == pytest.approx(0.2)


def test_perturb_keeps_joint_limits_and_moves_about_sigma():
    m = body()
    rng = np.random.default_rng(2)
    x = np.array([0.0, 0.0, 0.0, 0.29])
    for _ in range(200):
        y = m.perturb(x, 0.01, rng)
        assert -0.4 <= y[3] <= 0.3
        assert m.displacement(x, y) < 0.2


def test_seed_paths_run_from_the_start_to_the_goal_and_relax_the_joints():
    m = body()
    x0, goal = np.array([0.0, 0.0, 0.0, -0.1]), np.array([-0.4, 0.2, 1.0, 0.0])
    paths = list(m.seed_paths(x0, goal, None, None))
    assert len(paths) == 2 * 2 + 2 * 2 * 10  # x0's joints held or relaxed, 10 fractions x 2 limits
    for p in paths:
        np.testing.assert_array_equal(p[0], x0)
        np.testing.assert_array_equal(p[-1], goal)
    bends = {round(float(p[1, 3]), 6) for p in paths}
    assert min(bends) == pytest.approx(-0.4)
    assert max(bends) == pytest.approx(0.3)


def test_prism_is_the_extruded_polygon():
    mesh = prism(SQUARE, 0.004)
    assert mesh.vertices.shape == (8, 3)
    assert set(np.round(mesh.vertices[:, 2], 6)) == {-0.002, 0.002}
    assert polygon_width(SQUARE) == pytest.approx(0.02)
    assert polygon_width(BEAM) == pytest.approx(0.002)


@pytest.mark.parametrize(("poly", "match"), [
    (np.array([[0, 0], [1, 0], [0, 1], [1, 1]]), "convex polygon"),  # self-crossing
    (SQUARE[::-1], "counter-clockwise"),
    (np.array([[0, 0], [1, 0]]), "k >= 3"),
])
def test_bad_polygons_are_refused(poly, match):
    with pytest.raises(ValueError, match=match):
        PlanarBody((poly,))


def test_bad_arms_are_refused():
    with pytest.raises(ValueError, match=r"PlanarArm.limits.*-pi <= lo < 0 < hi"):
        PlanarArm((BEAM,), (0.0, 0.0), 1.0, (0.1, 0.3))
    with pytest.raises(ValueError, match="PlanarArm.stiffness"):
        PlanarArm((BEAM,), (0.0, 0.0), -1.0, (-0.1, 0.3))
    with pytest.raises(ValueError, match="PlanarBody.depth"):
        PlanarBody((SQUARE,), depth=0.0)


def wall_with_slot():
    """A wall at x = 0.045..0.055 with a slot |y| < 0.012, as prisms (the planar backend
    reads them)."""
    from sfx.collision.world import CollisionWorld

    world = CollisionWorld()
    for lo, hi in ((0.012, 0.1), (-0.1, -0.012)):
        world.add_obstacle([prism(np.array([[0.045, lo], [0.055, lo], [0.055, hi],
                                            [0.045, hi]]), 0.01)], name=f"wall{lo}")
    return world


def test_ompl_plans_in_its_cspace_and_seeds_certify():
    """Escape through a slot: the C-space (one real block, bounded heading and joint)
    reaches OMPL as it is, the model's seeds certify, the result is certified."""
    from sfx.collision.planar import planar_collision

    m = body(k=0.5)
    world = wall_with_slot()
    start = np.array([0.08, 0.0, 0.0, 0.0])
    p = EscapeProblem(m, planar_collision(m, world), np.array([-0.2, -0.1, -math.pi, -0.4]),
                      np.array([0.2, 0.1, math.pi, 0.3]), start,
                      GoalRegion((-0.2, -0.05), (-0.15, 0.05)), resolution=0.0005)
    seeds = [c for c in candidates(p, np.random.default_rng(0), 1) if p.certify(c).valid]
    assert seeds  # sliding out through the slot along x, joints kept at rest
    r = estimate("optimal", p, budget=Budget(time_s=30, iterations=100), seed=0,
                 seed_path=True)
    assert r.certified
    assert r.escape_energy == pytest.approx(0.0, abs=1e-12)
    world.close()
