"""Cages with closed-form escape energies, solved end to end by the estimators."""

import numpy as np
import pytest

from sfx.estimators import Budget, estimate
from sfx.planning import PlannerSettings
from sfx.scenarios.toys import ball_in_cup, strap_on_rod

BITSTAR = PlannerSettings(samples_per_batch=200, rewire_factor=0.5)


@pytest.fixture(scope="module")
def cup():
    toy = ball_in_cup()
    yield toy
    toy.close()


def test_ball_in_cup_se3_within_3_percent(cup):
    """Rigid ball (SE(3), quaternions, pybullet) over a 0.1 m wall: e = m g (h + r - z0)."""
    assert cup.escape_energy == pytest.approx(0.099)
    ratios = []
    for seed in range(3):
        r = estimate("optimal", cup.problem, planner="bitstar", seed=seed,
                     budget=Budget(time_s=60.0, iterations=4000), settings=BITSTAR)
        assert r.certified
        assert r.escape_energy >= cup.escape_energy * (1 - 1e-3)  # an upper bound
        ratios.append(r.escape_energy / cup.escape_energy)
    assert np.median(ratios) <= 1.03, ratios


@pytest.mark.slow
def test_strap_on_rod_band_within_3_percent():
    """Open band (Eq. 2: two springs, one free point) around a rod end: closed form.

    A deterministic iteration budget (about 12 s each here): 1.046, 1.028, 1.014.
    """
    toy = strap_on_rod()
    ratios = []
    for seed in range(3):
        r = estimate("optimal", toy.problem, planner="bitstar", seed=seed,
                     budget=Budget(time_s=120.0, iterations=250_000), settings=BITSTAR)
        assert r.certified
        assert toy.escape_energy * (1 - 2e-3) <= r.escape_energy <= toy.escape_energy * 1.06
        ratios.append(r.escape_energy / toy.escape_energy)
    assert np.median(ratios) <= 1.03, ratios


def test_strap_analytic_and_pybullet_collisions_agree():
    a, b = strap_on_rod(), strap_on_rod(backend="pybullet")
    rng = np.random.default_rng(0)
    x = rng.uniform([-0.05, -0.3, -0.15], [0.05, 0.3, 0.15], size=(3000, 3))
    ca = a.problem.collision.in_collision(x)
    assert 0.05 < ca.mean() < 0.95
    np.testing.assert_array_equal(ca, b.problem.collision.in_collision(x))
    np.testing.assert_array_equal(ca, a.problem.collision.in_collision_numpy(x))
    b.close()


def test_band_kernel_matches_numpy():
    toy = strap_on_rod()
    m = toy.problem.model
    x = np.random.default_rng(1).normal(size=(200, 3)) * 0.2
    np.testing.assert_allclose([m.energy(xi) for xi in x], m.energy(x), rtol=1e-12)
