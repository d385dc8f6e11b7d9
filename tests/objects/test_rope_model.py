"""The rope loop (sfx.objects.rope): energy by hand, the inextensibility constraint and its
convexity along edges, goals, and the constraint added to a collision test."""

import numpy as np
import pytest

from sfx.collision.capsules import CapsuleWorld
from sfx.collision.constrained import with_constraint
from sfx.objects import ObjectModel, PointChain
from sfx.objects.rope import Rope


def hexagon(side, z=0.0):
    a = 2 * np.pi * np.arange(6) / 6
    rho = side  # a regular hexagon's circumradius is its side
    return np.stack([rho * np.cos(a), rho * np.sin(a), np.full(6, z)], 1).reshape(-1)


def test_energy_is_the_sum_of_m_g_z():
    rope = Rope(n_points=4, masses=(1.0, 0.0, 2.0, 0.5), segment_length=1.0, g=10.0)
    x = np.array([0, 0, 1.0, 1, 0, 2.0, 1, 1, -1.0, 0, 1, 4.0])
    assert rope.energy(x) == pytest.approx(10 * (1 * 1 + 0 * 2 + 2 * -1 + 0.5 * 4))
    lifted = x + np.tile([0, 0, 0.3], 4)
    assert rope.energy(lifted) - rope.energy(x) == pytest.approx(10 * 3.5 * 0.3)
    np.testing.assert_allclose(rope.energy(np.stack([x, lifted])),
                               [rope.energy(x), rope.energy(lifted)], rtol=1e-12)
    assert rope.total_mass == pytest.approx(3.5)
    assert isinstance(rope, ObjectModel)
    assert rope.n_dof == 12
    assert rope.energy_terms == (True, False)


def test_the_constraint_bounds_every_segment_and_is_convex_along_edges():
    rope = Rope(n_points=6, masses=0.1, segment_length=0.1)
    x = hexagon(0.1)
    np.testing.assert_allclose(rope.segment_lengths(x), 0.1, rtol=1e-12)
    assert not rope.overstretched(x)
    assert rope.overstretched(1.01 * x)
    assert not rope.overstretched(0.5 * x)  # a rope can fold (shorter is fine)
    rng = np.random.default_rng(3)
    for _ in range(200):  # random valid pairs: every state between them is valid
        a = rope.translated(hexagon(0.1) * rng.uniform(0.3, 1.0), rng.normal(size=3))
        b = hexagon(0.1) * rng.uniform(0.3, 1.0)
        b = rope.translated((b.reshape(6, 3) @ np.linalg.qr(rng.normal(size=(3, 3)))[0]
                             ).reshape(-1), rng.normal(size=3))
        t = np.linspace(0, 1, 41)
        states = rope.interpolate(a, b, t)
        assert not rope.overstretched(states).any()
        e = rope.energy(states)
        np.testing.assert_allclose(e, e[0] + t * (e[-1] - e[0]), atol=1e-12)  # linear
    assert rope.edge_max_at_endpoints


def test_goal_samples_are_valid_loops_in_the_box():
    rope = Rope(n_points=6, masses=(0.01, 0.01, 0.46, 0.46, 0.01, 0.01), segment_length=0.1)
    rng = np.random.default_rng(0)
    lo, hi = np.array([-0.1, -0.1, -0.8]), np.array([0.1, 0.1, -0.6])
    for _ in range(20):
        g = rope.sample_goal(rng, lo, hi)
        p = g.reshape(6, 3)
        assert np.all((p >= lo) & (p <= hi))
        assert not rope.overstretched(g)
        assert rope.goal_residual(g) == 0.0
        assert rope.energy(g) <= rope.goal_energy_sup(lo, hi) + 1e-12


def test_bad_values_name_the_field():
    with pytest.raises(ValueError, match="Rope.n_points"):
        Rope(n_points=2, masses=0.1, segment_length=0.1)
    with pytest.raises(ValueError, match="Rope.masses"):
        Rope(n_points=4, masses=(0.1, 0.1), segment_length=0.1)
    with pytest.raises(ValueError, match="Rope.masses"):
        Rope(n_points=4, masses=-1.0, segment_length=0.1)
    with pytest.raises(ValueError, match="Rope.segment_length"):
        Rope(n_points=4, masses=0.1, segment_length=0.0)


def test_constraint_added_to_a_collision_test():
    """A loop around a vertical post: the capsule test, plus the constraint."""
    rope = Rope(n_points=6, masses=0.1, segment_length=0.1)
    assert isinstance(rope.geometry(), PointChain)
    post = [(np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 1.0]), 0.02)]
    inner = CapsuleWorld(post, rope)
    col = with_constraint(inner, rope.overstretched)
    around = hexagon(0.1, 0.0)  # sides at 0.087 m from the axis: free
    stretched = 1.2 * around
    through = hexagon(0.1, 0.0) * 0.1  # a small hexagon cut by the post
    flags = col.in_collision(np.stack([around, stretched, through]))
    assert flags.tolist() == [False, True, True]
    assert inner.in_collision(np.stack([around, stretched, through])).tolist() == [
        False, False, True]
    assert col.motion_free(around, stretched) is False
    assert col.motion_free(around, around + 0.01) is None  # the capsule test samples edges
    assert col.min_feature == inner.min_feature
    assert col.n_queries == inner.n_queries
    col.close()
