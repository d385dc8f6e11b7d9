"""The roadmap's kernels (:mod:`sfx.roadmap.kernels`) are the contracts' own, called as
first-class functions from the roadmap's compiled code:

* every collision kernel, called through the roadmap's batch loop, gives the answers of
  its collision test's ``in_collision`` on thousands of states where both answers occur;
* every compiled energy, so called, the model's ``energy``;
* the ellipses' exact segment test is the contract's ``segment`` and agrees with the
  vectorised exact test;
* a collision test without a compiled kernel, or a model without a compiled energy, gets
  placeholders and a fallback message naming it.
"""

import numpy as np
import pytest
from roadmap_cases import KINDS, states

from sfx.roadmap import core
from sfx.roadmap.kernels import call, kernels_of


@pytest.mark.parametrize("kind", KINDS)
def test_collision_kernel_matches_in_collision(problems, kind):
    p = problems[kind]
    k = kernels_of(p)
    assert k.compiled_hits, k.fallback
    assert k.fallback == ""
    x = states(p, 3000)
    want = np.asarray(p.collision.in_collision(x), bool)
    assert 0.02 < want.mean() < 0.98, want.mean()  # both answers occur
    got = np.empty(len(x), np.bool_)
    cnt = np.zeros(len(core.COUNTERS), np.int64)
    call(core.batch_hits, k.hits, x, len(x), got, cnt, np.empty((0, x.shape[1])))
    np.testing.assert_array_equal(got, want)
    assert cnt[core.N_STATES] == len(x)


@pytest.mark.parametrize("kind", KINDS)
def test_compiled_energy_matches_the_model(problems, kind):
    p = problems[kind]
    k = kernels_of(p)
    x = states(p, 500, seed=1)
    got = np.empty(len(x))
    call(core.batch_energy, k.energy, x, len(x), got)
    want = np.array([float(p.model.energy(xi)) for xi in x])
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-12)


def test_exact_segment_test_of_the_ellipses(problems):
    p = problems["ellipses"]
    k = kernels_of(p)
    assert k.exact
    rng = np.random.default_rng(4)
    a, b = rng.random((2000, 2)), rng.random((2000, 2))
    want = ~p.collision.segments_free(a, b)
    assert 0.1 < want.mean() < 0.9
    got = np.array([k.segment(a[i], b[i]) for i in range(len(a))])
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("kind", ["hook", "fish", "band", "mask"])
def test_sampled_backends_have_no_exact_segment(problems, kind):
    assert not kernels_of(problems[kind]).exact


def test_missing_kernels_are_named_in_the_fallback():
    from dataclasses import replace

    from sfx.collision import make_collision
    from sfx.scenarios.toys import ball_in_cup

    toy = ball_in_cup()
    try:
        toy.problem.collision = make_collision(toy.problem.model, toy.world, "pybullet")
        k = kernels_of(toy.problem)
        assert not k.compiled_hits
        assert k.compiled_energy
        assert not k.compiled
        assert k.collision == "RigidCollision"
        assert "RigidCollision has no compiled kernel" in k.fallback
        assert k.hits(toy.problem.start)  # the placeholder says "hit": never trusted

        class NoCompiledEnergy:
            """The ball, without its compiled energy (any other member is the ball's)."""

            def __init__(self, model):
                self._m = model

            def __getattr__(self, name):
                return getattr(self._m, name)

            def compiled_energy(self):
                return None

        p = replace(toy.problem, model=NoCompiledEnergy(toy.problem.model))
        k = kernels_of(p)
        assert not k.compiled_energy
        assert "NoCompiledEnergy has no compiled energy" in k.fallback
    finally:
        toy.close()
