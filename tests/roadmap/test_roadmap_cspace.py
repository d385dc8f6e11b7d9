"""The roadmap's compiled C-space layer (:mod:`sfx.roadmap.cspace`) is the models' own:

* built from the contract alone (``space``, ``metric``, ``linear_energy``), its metric is
  every model's ``displacement`` and its interpolation the model's ``interpolate``;
* uniform samples fill the bounds (the height below the energy cap) and SO(3) uniformly
  (a known moment); the generator is reproducible and uniform.
"""

import math

import numpy as np
import pytest
from roadmap_cases import KINDS, states

from sfx.roadmap.cspace import (
    compiled_space,
    distance,
    interpolate,
    near_distance,
    perturb,
    rng_normal,
    rng_state,
    rng_uniform,
    sample_uniform,
)


@pytest.mark.parametrize("kind", KINDS)
def test_metric_and_interpolation_are_the_models(problems, kind):
    p = problems[kind]
    cs = compiled_space(p.model, p.low, p.high)
    x = states(p, 200, seed=2)
    out = np.empty(cs.dim)
    for a, b in zip(x[:100], x[100:], strict=True):
        d = distance(a, b, cs.ci, cs.cf, cs.jw)
        assert d == pytest.approx(p.model.displacement(a, b), rel=1e-12, abs=1e-14)
        near = near_distance(a, b, math.inf, cs.ci, cs.cf, cs.jw)
        assert near == pytest.approx(d, abs=5e-8 * cs.cf[0] + 1e-14)
        # below the bound: within the fast angle's error; at or above it: >= the bound
        assert near_distance(a, b, 0.5 * d, cs.ci, cs.cf, cs.jw) >= 0.5 * d
        for t in (0.0, 0.3, 1.0):
            interpolate(a, b, t, cs.ci, out)
            np.testing.assert_allclose(out, p.model.interpolate(a, b, np.array([t]))[0],
                                       rtol=0, atol=1e-13)


def test_the_description_comes_from_the_contract(problems):
    """Rigid body: one point group, the quaternion at 3, R the bounding radius, E = m g z;
    chain: the joints weighted by their lever arms; band: n groups, no linear energy."""
    hook, fish, band = problems["hook"], problems["fish"], problems["band"]
    cs = compiled_space(hook.model, hook.low, hook.high)
    assert cs.ci.tolist()[:5] == [7, 3, 1, 3, 2]
    assert cs.cf[0] == hook.model.metric.rotation_reach > 0
    assert cs.lin == hook.model.linear_energy[1]
    cs = compiled_space(fish.model, fish.low, fish.high)
    assert cs.ci[5:].tolist() == [7, fish.model.dim]
    np.testing.assert_array_equal(cs.jw[7:], np.asarray(fish.model.metric.weights[7:]))
    assert np.all(np.diff(cs.jw[7:]) < 0)  # joints nearer the base move more of the chain
    cs = compiled_space(band.model, band.low, band.high)
    assert cs.ci.tolist() == [15, -1, 5, 3, -1, 15, 15]
    assert cs.bounded.all()


def test_uniform_samples_fill_the_bounds_and_so3(problems):
    p = problems["hook"]
    cs = compiled_space(p.model, p.low, p.high)
    st = rng_state(7)
    x = np.empty((20000, 7))
    for i in range(len(x)):
        sample_uniform(x[i], st, cs.ci, cs.lo, cs.hi, cs.bounded, 0.0)
    assert np.all(p.in_bounds(x))
    assert x[:, 2].max() <= 0.0  # the height below up_hi (a sublevel set of E = m g z)
    np.testing.assert_allclose(np.linalg.norm(x[:, 3:], axis=1), 1.0, atol=1e-12)
    # uniform on SO(3): E[q_k^2] = 1/4 and the rotation angle's mean is pi/2 + 2/pi
    np.testing.assert_allclose((x[:, 3:] ** 2).mean(0), 0.25, atol=0.01)
    ang = 2 * np.arccos(np.clip(np.abs(x[:, 6]), 0, 1))
    assert ang.mean() == pytest.approx(np.pi / 2 + 2 / np.pi, abs=0.02)


def test_random_numbers_are_reproducible_and_uniform():
    a, b = rng_state(3), rng_state(3)
    u = np.array([rng_uniform(a) for _ in range(20000)])
    assert np.array_equal(u, np.array([rng_uniform(b) for _ in range(20000)]))
    assert 0.0 <= u.min()
    assert u.max() < 1.0
    assert u.mean() == pytest.approx(0.5, abs=0.01)
    z = np.array([rng_normal(a) for _ in range(20000)])
    assert z.mean() == pytest.approx(0.0, abs=0.03)
    assert z.std() == pytest.approx(1.0, abs=0.03)


@pytest.mark.parametrize(("g0", "gn"), [(0, 1), (2, 3), (4, 3)])
def test_a_block_move_moves_only_its_groups(problems, g0, gn):
    """The band n5's points 2..4 (or 4, 0, 1: cyclically) move, the others are held."""
    p = problems["band"]
    cs = compiled_space(p.model, p.low, p.high)
    x0 = np.array(p.start, dtype=float)
    out = np.empty(cs.dim)
    st = rng_state(3)
    assert perturb(out, x0, 0.01, 0.3, st, cs.ci, cs.cf, cs.jw, cs.lo, cs.hi, cs.bounded,
                   g0, gn)
    moved = np.any((out != x0).reshape(-1, 3), axis=1)
    want = np.zeros(len(moved), bool)
    want[[(g0 + i) % len(moved) for i in range(gn)]] = True
    assert np.array_equal(moved, want)
