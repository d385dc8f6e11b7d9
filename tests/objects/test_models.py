"""Energies (Eq. 1, Eq. 2) against hand calculations; interpolation and motion bounds."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from sfx.geometry import Sphere
from sfx.models import Band, Chain, PointMass, RigidBody, quat_rotate, slerp


def test_point_mass_energy_is_mgy():
    m = PointMass(dim=2, mass=2.0, g=1.5)
    x = np.array([[0.3, 0.5], [0.0, -1.0]])
    np.testing.assert_allclose(m.energy(x), [1.5, -3.0])


def test_rigid_energy_is_mgz_of_the_com():
    body = RigidBody(shapes=(Sphere(radius=0.1),), mass=0.5, g=9.81)
    x = np.array([1.0, 2.0, 0.3, 0, 0, 0, 1])
    assert body.energy(x) == pytest.approx(0.5 * 9.81 * 0.3)


def test_slerp_matches_scipy():
    rng = np.random.default_rng(0)
    a, b = Rotation.random(2, random_state=1).as_quat()
    t = rng.random(7)
    ours = Rotation.from_quat(slerp(a, b, t))
    ref = Slerp([0, 1], Rotation.from_quat([a, b]))(t)
    np.testing.assert_allclose((ours.inv() * ref).magnitude(), 0, atol=1e-9)


def test_quat_rotate_matches_scipy():
    q = Rotation.random(5, random_state=3).as_quat()
    v = np.random.default_rng(1).normal(size=(5, 3))
    np.testing.assert_allclose(quat_rotate(q, v), Rotation.from_quat(q).apply(v), atol=1e-12)


def two_link(k=2.0):
    return Chain(lengths=(0.2, 0.1), radius=0.01, masses=(1.0, 0.5), stiffness=(k,),
                 limits=(1.0,), g=10.0)


def test_chain_energy_by_hand():
    c = two_link()
    # base at z = 1, identity orientation: link 0 centre at z=1, joint at x=0.1
    # joint about z by a: link 1 stays horizontal -> z = 1; elastic 1/2 k a^2
    a = 0.3
    x = np.array([0, 0, 1.0, 0, 0, 0, 1, a])
    assert c.energy(x) == pytest.approx(10 * (1.0 * 1 + 0.5 * 1) + 0.5 * 2.0 * a * a)
    # base rolled 90 deg about x: the joint axis (local z) becomes horizontal (-y), so the
    # joint lifts link 1: its centre is 0.05 m from the joint along (cos a, 0, sin a)
    q = Rotation.from_euler("x", 90, degrees=True).as_quat()
    x = np.array([0, 0, 1.0, *q, a])
    z1 = 1.0 + 0.05 * math.sin(a)
    assert c.energy(x) == pytest.approx(10 * (1.0 + 0.5 * z1) + 0.5 * 2.0 * a * a)


def test_chain_displacement_bounds_every_point():
    c = Chain(lengths=(0.2, 0.1, 0.1), radius=0.01, masses=(1, 1, 1), stiffness=(1, 1),
              limits=(1, 1))
    rng = np.random.default_rng(2)
    for _ in range(20):
        a = np.r_[rng.normal(size=3) * 0.1, Rotation.random(random_state=rng).as_quat(),
                  rng.uniform(-1, 1, 2)]
        b = np.r_[a[:3] + rng.normal(size=3) * 0.05,
                  (Rotation.from_quat(a[3:7]) * Rotation.from_rotvec(rng.normal(size=3) * 0.2)
                   ).as_quat(), a[7:] + rng.uniform(-0.2, 0.2, 2)]
        ca, cb = c.link_centres(a)[0], c.link_centres(b)[0]
        pa, pb = c.link_frames(a)[0][0], c.link_frames(b)[0][0]
        moved = max(np.linalg.norm(cb - ca, axis=1).max(), np.linalg.norm(pb - pa, axis=1).max())
        assert moved <= c.displacement(a, b) + 1e-12


@pytest.mark.parametrize("model", [
    PointMass(2), PointMass(3), RigidBody(shapes=(Sphere(0.13),)),
    Chain(lengths=(0.2, 0.1, 0.1), radius=0.01, masses=(1, 1, 1), stiffness=(1, 1),
          limits=(1, 1)),
    Band(5, 1.0, 0.1), Band(2, 1.0, 0.1, closed=False, fixed_start=(0, 0, 0),
                            fixed_end=(1, 0, 0))], ids=lambda m: type(m).__name__)
def test_the_metric_is_the_displacement(model):
    """``model.metric`` (numbers compiled code reads) gives ``model.displacement``."""
    from sfx.objects import ObjectModel

    assert isinstance(model, ObjectModel)
    rng = np.random.default_rng(3)
    space = model.space
    for _ in range(50):
        a, b = rng.normal(size=(2, model.dim))
        if space.se3:
            a[3:7], b[3:7] = (Rotation.random(2, random_state=rng).as_quat())
        d = model.metric.distance(space, a, b)
        assert d == pytest.approx(model.displacement(a, b), rel=1e-12, abs=1e-15)
        assert model.metric.distance(space, a, a) == pytest.approx(0.0, abs=1e-7)  # acos(1 - ulp)


def test_chain_interpolation_slerps_the_base_and_lerps_the_joints():
    c = Chain(lengths=(0.2, 0.1, 0.1), radius=0.01, masses=(1, 1, 1), stiffness=(1, 1),
              limits=(1, 1))
    q = Rotation.from_euler("z", 90, degrees=True).as_quat()
    a = np.array([0, 0, 0, 0, 0, 0, 1, 0.2, -0.4])
    b = np.array([1, 2, 3, *q, 0.6, 0.4])
    mid = c.interpolate(a, b, np.array([0.0, 0.5, 1.0]))
    assert mid.shape == (3, c.dim)
    assert np.allclose(mid[0], a)
    assert np.allclose(mid[2], b)
    assert np.allclose(mid[1, :3], [0.5, 1, 1.5])
    assert np.allclose(mid[1, 7:], [0.4, 0.0])
    half = Rotation.from_euler("z", 45, degrees=True).as_quat()
    assert abs(abs(mid[1, 3:7] @ half) - 1) < 1e-12


def test_closed_band_energy_eq2():
    # square of side 1, rest length 0.8, k = 3: four springs stretched by 0.2
    band = Band(n_points=4, stiffness=3.0, rest_lengths=0.8)
    x = np.array([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], float)
    assert band.energy(x) == pytest.approx(4 * 0.5 * 3.0 * 0.2**2)
    # springs are tension-only: a compressed band has zero energy
    assert band.energy(0.5 * x) == 0.0


def test_open_band_counts_every_spring():
    band = Band(n_points=1, stiffness=(1.0, 2.0), rest_lengths=(0.5, 0.5), closed=False,
                fixed_start=(-1, 0, 0), fixed_end=(1, 0, 0))
    # free point at the origin: both springs of length 1, stretched by 0.5
    assert band.energy(np.zeros(3)) == pytest.approx(0.5 * 1 * 0.25 + 0.5 * 2 * 0.25)
    assert band.n_springs == 2


def test_band_energy_convex_along_edges():
    band = Band(n_points=5, stiffness=5.0, rest_lengths=0.1)
    rng = np.random.default_rng(4)
    for _ in range(50):
        a, b = rng.normal(size=15) * 0.2, rng.normal(size=15) * 0.2
        e = band.energy(band.interpolate(a, b, np.linspace(0, 1, 101)))
        assert e.max() <= max(e[0], e[-1]) + 1e-12


def test_goal_samples_are_goals():
    rng = np.random.default_rng(0)
    lo, hi = np.array([-0.5, -0.5, -2.0]), np.array([0.5, 0.5, -1.0])
    band = Band(n_points=6, stiffness=6.0, rest_lengths=0.2)
    x = band.sample_goal(rng, lo, hi)
    assert band.energy(x) == 0.0
    assert np.all((x.reshape(-1, 3) >= lo) & (x.reshape(-1, 3) <= hi))
    c = two_link()
    x = c.sample_goal(rng, lo, hi)
    assert np.all(x[7:] == 0)
    assert np.linalg.norm(x[3:7]) == pytest.approx(1.0)


def test_model_validation_names_the_field():
    with pytest.raises(ValueError, match="Band.n_points"):
        Band(n_points=2, stiffness=1.0, rest_lengths=0.1)
    with pytest.raises(ValueError, match="Chain.stiffness"):
        Chain(lengths=(0.1, 0.1), radius=0.01, masses=(1, 1), stiffness=(), limits=(1,))


def test_refinement_perturbs_chains_within_their_joint_limits():
    from sfx.refine import perturb

    c = Chain(lengths=(0.2, 0.1, 0.1), radius=0.01, masses=(1, 1, 1), stiffness=(1, 1),
              limits=(0.5, 0.3))

    class P:
        model = c

    rng = np.random.default_rng(0)
    x = np.array([0, 0, 0, 0, 0, 0, 1, 0.49, -0.29])
    for _ in range(50):
        y = perturb(P, x, 0.05, rng)
        assert np.all(np.abs(y[7:]) <= [0.5, 0.3])
        assert abs(np.linalg.norm(y[3:7]) - 1) < 1e-12


def test_a_frozen_chain_is_the_chain_with_its_joints_held():
    """Chain.frozen: the rigid body's shapes at its start pose are the chain's link shapes
    at x, its energy is the chain's less the joints' springs at every pose, and unfreeze
    maps the start pose back to x exactly."""
    from sfx.models import random_quaternions

    c = Chain(lengths=(0.1, 0.06, 0.08), radius=0.01, masses=(1.0, 0.5, 0.7),
              stiffness=(2.0, 3.0), limits=(1.0, 1.0), joint_axis=(0.0, 0.0, 1.0), g=9.81)
    rng = np.random.default_rng(0)
    q = random_quaternions(rng, 1)[0]
    x = np.array([0.2, -0.1, 0.5, *q, 0.4, -0.7])
    body, offset = c.frozen(x)
    p0 = np.r_[x[:3] - quat_rotate(q, offset), q]
    np.testing.assert_allclose(c.unfreeze(x, offset, p0)[0], x, atol=1e-15)
    chain_axes = [(s.pose.pos, s.pose.quat) for link in c.shapes_at(x) for s in link]
    body_axes = [(s.pose.pos, s.pose.quat) for s in body.shapes_at(p0)[0]]
    for (pb, qb), (pc, qc) in zip(body_axes, chain_axes, strict=True):
        np.testing.assert_allclose(pb, pc, atol=1e-12)
        assert abs(abs(float(np.dot(qb, qc))) - 1.0) < 1e-12  # same rotation
    springs = 0.5 * (2.0 * 0.4**2 + 3.0 * 0.7**2)
    poses = np.concatenate([rng.normal(size=(5, 3)), random_quaternions(rng, 5)], axis=1)
    np.testing.assert_allclose(c.energy(c.unfreeze(x, offset, poses)) - body.energy(poses),
                               springs, atol=1e-12)
    assert body.mass == pytest.approx(2.2)
