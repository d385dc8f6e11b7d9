"""The star of arms (sfx.objects.star) and its exact backend (sfx.collision.polylines):
kinematics and energy by hand and against a numpy twin, motion bounds, and collision
answers against independent distances and pybullet."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sfx.collision import make_collision
from sfx.collision.world import CollisionWorld
from sfx.geometry import Box, Capsule, Pose, Sphere, segment_distance
from sfx.objects import ObjectModel
from sfx.objects.star import Star


def star(**kw):
    args = dict(n_arms=5, spoke=0.02, lengths=(0.03, 0.03), radii=(0.012, 0.009, 0.006),
                body_mass=0.05, link_masses=(0.012, 0.008), limits=(0.6, 0.6), g=10.0)
    return Star(**(args | kw))


def random_states(s, rng, n, spread=0.1):
    return np.concatenate([rng.normal(size=(n, 3)) * spread,
                           Rotation.random(n, random_state=rng).as_quat(),
                           rng.uniform(-0.6, 0.6, (n, s.n_joints))], axis=1)


def test_layout_and_contract():
    s = star()
    assert isinstance(s, ObjectModel)
    assert s.n_dof == 16  # the paper's starfish: 6 + 5 arms x 2 joints
    assert s.dim == 17
    assert s.mass == pytest.approx(0.05 + 5 * 0.02)
    assert s.reach == pytest.approx(0.02 + 0.06 + 0.012)
    assert s.energy_terms == (True, False)


def test_flat_star_by_hand():
    s = star()
    x = np.r_[0.1, -0.2, 0.3, 0, 0, 0, 1, np.zeros(10)]
    v = s.polylines(x)[0]
    # arm k along azimuth 2 pi k / 5: tip at 0.08 m from the centre, all at z = 0.3
    for k in range(5):
        a = 2 * math.pi * k / 5
        np.testing.assert_allclose(v[k, -1], [0.1 + 0.08 * math.cos(a), -0.2 + 0.08 * math.sin(a),
                                               0.3], atol=1e-12)
    assert s.energy(x) == pytest.approx(10 * s.mass * 0.3)


def test_bent_arm_by_hand():
    """Arm 0 (along +x) with joints a1, a2 about its y axis: links turn down by a1 and
    a1 + a2 (local direction (cos b, 0, -sin b))."""
    s = star()
    a1, a2 = 0.3, -0.5
    x = np.r_[0, 0, 1.0, 0, 0, 0, 1, a1, a2, np.zeros(8)]
    v = s.polylines(x)[0, 0]
    j1 = np.array([0.02, 0, 1.0])
    j2 = j1 + 0.03 * np.array([math.cos(a1), 0, -math.sin(a1)])
    tip = j2 + 0.03 * np.array([math.cos(a1 + a2), 0, -math.sin(a1 + a2)])
    np.testing.assert_allclose(v, [[0, 0, 1.0], j1, j2, tip], atol=1e-12)
    z1, z2 = 0.5 * (j1[2] + j2[2]), 0.5 * (j2[2] + tip[2])
    e = 10 * (0.05 * 1.0 + 4 * 0.02 * 1.0 + 0.012 * z1 + 0.008 * z2)
    assert s.energy(x) == pytest.approx(e, rel=1e-12)


def test_compiled_kinematics_and_energy_match_numpy():
    s = star()
    x = random_states(s, np.random.default_rng(0), 300)
    np.testing.assert_allclose(s.polylines(x), s.polylines_numpy(x), atol=1e-12)
    batch = s.energy(x)
    np.testing.assert_allclose([s.energy(xi) for xi in x], batch, rtol=1e-12, atol=1e-15)
    springy = star(stiffness=0.5)
    np.testing.assert_allclose(springy.energy(x) - batch,
                               0.5 * 0.5 * np.sum(x[:, 7:] ** 2, axis=1), atol=1e-12)
    assert springy.energy_terms == (True, True)


def test_part_shapes_follow_the_polylines():
    s = star()
    x = random_states(s, np.random.default_rng(1), 1)[0]
    v = s.polylines(x)[0]
    parts = s.shapes_at(x)
    assert len(parts) == 1 + s.n_joints
    for k in range(5):
        np.testing.assert_allclose(parts[0][k].endpoints(), v[k, :2], atol=1e-12)
        for j in range(2):
            np.testing.assert_allclose(parts[1 + 2 * k + j][0].endpoints(), v[k, j + 1:j + 3],
                                       atol=1e-12)


def test_displacement_bounds_every_vertex():
    s = star()
    rng = np.random.default_rng(2)
    for _ in range(50):
        a = random_states(s, rng, 1)[0]
        b = a.copy()
        b[:3] += rng.normal(size=3) * 0.02
        b[3:7] = (Rotation.from_quat(a[3:7]) * Rotation.from_rotvec(rng.normal(size=3) * 0.2)
                  ).as_quat()
        b[7:] = np.clip(a[7:] + rng.uniform(-0.2, 0.2, 10), -0.6, 0.6)
        states = s.interpolate(a, b, np.linspace(0, 1, 21))
        v = s.polylines(states)
        moved = np.linalg.norm(v - v[0], axis=-1).max()
        assert moved <= s.displacement(a, b) + 1e-12


def test_goal_samples_and_perturbations_stay_valid():
    s = star()
    rng = np.random.default_rng(0)
    lo, hi = np.array([-1.0, -1.0, -2.0]), np.array([1.0, 1.0, -1.0])
    g = s.sample_goal(rng, lo, hi)
    assert s.goal_residual(g) == 0.0
    assert np.all((g[:3] >= lo) & (g[:3] <= hi))
    x = random_states(s, rng, 1)[0]
    for _ in range(20):
        y = s.perturb(x, 0.01, rng)
        assert np.all(np.abs(y[7:]) <= 0.6)
        assert abs(np.linalg.norm(y[3:7]) - 1) < 1e-12


def test_bad_values_name_the_field():
    with pytest.raises(ValueError, match="Star.radii"):
        star(radii=(0.01, 0.01))
    with pytest.raises(ValueError, match="Star.limits"):
        star(limits=(0.6,))
    with pytest.raises(ValueError, match="Star.n_arms"):
        star(n_arms=0)


# ------------------------------------------------------------------ the polylines backend


def segment_box_distance(a, b, centre, rot, half, iterations=60):
    """Distance from segment a-b to a box: golden-section search of the convex distance
    along the segment (independent of sfx's closed form)."""
    def dist(t):
        p = (a + t * (b - a) - centre) @ rot  # into the box frame
        return np.linalg.norm(np.maximum(np.abs(p) - half, 0.0))

    lo, hi = 0.0, 1.0
    g = (math.sqrt(5) - 1) / 2
    for _ in range(iterations):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        lo, hi = (lo, m2) if dist(m1) < dist(m2) else (m1, hi)
    return min(dist(0.5 * (lo + hi)), dist(0.0), dist(1.0))


OBSTACLES = [
    Box((0.05, 0.04, 0.01), pose=Pose((0.0, 0.0, -0.02))),
    Box((0.02, 0.06, 0.02), pose=Pose((0.06, 0.02, 0.01),
                                      tuple(Rotation.from_euler("xyz", [20, 10, 35],
                                                                degrees=True).as_quat()))),
    Capsule(0.008, 0.1, pose=Pose((-0.05, 0.0, 0.02), tuple(
        Rotation.from_euler("x", 60, degrees=True).as_quat()))),
    Sphere(0.015, pose=Pose((0.0, -0.07, 0.03))),
]


def clearance(s, x):
    """Smallest (distance - radius) of any of the star's capsules to any obstacle."""
    v = s.polylines(x)
    r = np.asarray(s.radii)
    out = np.full(len(x), np.inf)
    for n in range(len(x)):
        for k in range(s.n_arms):
            for i in range(len(r)):
                a, b = v[n, k, i], v[n, k, i + 1]
                for o in OBSTACLES:
                    if isinstance(o, Box):
                        rot = Rotation.from_quat(o.pose.quat).as_matrix()
                        d = segment_box_distance(a, b, np.asarray(o.pose.pos), rot,
                                                 np.asarray(o.half_extents))
                    else:
                        p0, p1 = (o.endpoints() if isinstance(o, Capsule)
                                  else (np.asarray(o.pose.pos),) * 2)
                        d = float(segment_distance(a, b, np.asarray(p0), np.asarray(p1))) - o.radius
                    out[n] = min(out[n], d - r[i])
    return out


@pytest.fixture(scope="module")
def samples():
    s = star()
    rng = np.random.default_rng(5)
    x = random_states(s, rng, 200, spread=0.05)
    return s, x, clearance(s, x)


def test_polylines_backend_is_exact(samples):
    s, x, clear = samples
    with CollisionWorld() as world:
        for o in OBSTACLES:
            world.add_obstacle([o])
        col = make_collision(s, world, "polylines")
        hits = col.in_collision(x)
        away = np.abs(clear) > 1e-7
        assert 0.2 < hits.mean() < 0.8
        np.testing.assert_array_equal(hits[away], clear[away] < 0)
        assert col.n_queries == len(x)
        assert col.min_feature == pytest.approx(min(2 * 0.006, 2 * 0.008, 0.02))
        # the pybullet backend (the model's RigidParts) agrees away from contact
        pyb = make_collision(s, world, "pybullet")
        far = np.abs(clear) > 1e-4
        np.testing.assert_array_equal(pyb.in_collision(x[far]), hits[far])


def test_polylines_backend_refuses_other_objects():
    from sfx.collision.base import UnsupportedBackend
    from sfx.collision.polylines import polylines_collision
    from sfx.objects import PointMass

    with CollisionWorld() as world:
        world.add_obstacle([Sphere(0.1)])
        with pytest.raises(UnsupportedBackend, match="polylines"):
            polylines_collision(PointMass(dim=3), world)
