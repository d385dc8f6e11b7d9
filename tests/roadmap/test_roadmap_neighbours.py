"""The roadmap's neighbour search (:mod:`sfx.roadmap.neighbours`) against brute force."""

import numpy as np
import pytest

from sfx.geometry import Sphere
from sfx.objects import RigidBody
from sfx.objects.quaternion import random_quaternions
from sfx.roadmap import neighbours
from sfx.roadmap.cspace import compiled_space, distance


@pytest.mark.parametrize("slack", [1.0, 2.0])
def test_neighbours_against_brute_force(slack):
    """Rigid-body states (positions and orientations weigh alike): exact k nearest at
    slack 1; at slack s every found neighbour within s times the true k-th distance."""
    model = RigidBody(shapes=(Sphere(0.13),))
    cs = compiled_space(model, np.array([-.3, -.3, -.3]), np.array([.3, .3, .2]))
    rng = np.random.default_rng(0)
    n = 3000
    X = np.concatenate([rng.uniform([-.3, -.3, -.3], [.3, .3, .2], (n, 3)),
                        random_quaternions(rng, n)], 1)
    nn = neighbours.new_state(n)
    dist = np.empty(n)
    for i in range(n):
        neighbours.insert(X, i, *nn, cs.ci, cs.cf, cs.jw, dist, np.zeros(n), 1.0)
    assert nn[2].sum() + nn[4][0] == n  # levels and buffer hold every node once
    k = 20
    kd, ki = np.empty(k), np.empty(k, np.int64)
    for q in np.concatenate([rng.uniform([-.3, -.3, -.3], [.3, .3, .2], (50, 3)),
                             random_quaternions(rng, 50)], 1):
        found = neighbours.knn(q, X, *nn, cs.ci, cs.cf, cs.jw, k, kd, ki, slack)
        assert found == k
        true = np.sort([distance(q, x, cs.ci, cs.cf, cs.jw) for x in X])[:k]
        if slack == 1.0:  # exact, to the fast angle's 5e-8 R
            np.testing.assert_allclose(kd, true, atol=1e-8)
        else:
            assert np.all(kd[-1] <= slack * true[-1] + 1e-8)
        assert len(set(ki.tolist())) == k
