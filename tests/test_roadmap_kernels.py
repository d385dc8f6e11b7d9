"""The roadmap's compiled layers against their numpy and Python twins.

* every kernel adapter (:mod:`sfx.roadmap.adapters`) gives the answers of its collision
  test's ``in_collision`` on thousands of states where both answers occur, and every
  compiled energy the model's ``energy``;
* the C-space layer's metric, interpolation and sampling are :mod:`sfx.models`'
  displacement, interpolation and bounds (uniform orientations: a known moment);
* the neighbour search returns the exact k nearest (brute force in numpy), and its
  approximate mode keeps its guarantee.
"""

import math

import numpy as np
import pytest

from sfx.config import compose
from sfx.models import random_quaternions
from sfx.roadmap import adapters, core, neighbours
from sfx.roadmap.cspace import (
    cspace_of,
    distance,
    interpolate,
    near_distance,
    perturb,
    rng_state,
    sample_uniform,
)
from sfx.scenarios import load_scene
from sfx.scenarios.ellipses import make_problem
from sfx.scenarios.toys import ball_in_cup, strap_on_rod


def _scene(name: str, frame):
    return load_scene(compose([f"scenario={name}"]).scenario, frame)


@pytest.fixture(scope="module")
def problems():
    """One problem of every kernel the adapters know, and the scenes to close."""
    scenes = [_scene("hook", "B"), _scene("fish", "D"), _scene("band", "n5"),
              _scene("mask", 43)]
    toys = [ball_in_cup(), strap_on_rod()]
    out = {"ellipses": make_problem(), "hook": scenes[0].problem, "fish": scenes[1].problem,
           "band": scenes[2].problem, "mask": scenes[3].problem, "cup": toys[0].problem,
           "strap": toys[1].problem}
    yield out
    for s in scenes:
        s.close()
    for t in toys:
        t.close()


def _states(problem, n: int, seed: int = 0) -> np.ndarray:
    """Half uniform in the bounds, half near the start (both answers occur)."""
    rng = np.random.default_rng(seed)
    cs = cspace_of(problem.model, problem.low, problem.high)
    st = rng_state(seed)
    x = np.empty((n, cs.dim))
    for i in range(n // 2):
        sample_uniform(x[i], st, cs.ci, cs.lo, cs.hi, cs.bounded, math.inf)
    reach = 0.25 * float(np.mean(problem.high - problem.low))
    for i in range(n // 2, n):
        sigma = reach * float(rng.uniform(0.01, 1.0))
        while not perturb(x[i], problem.start, sigma, float(rng.random()), st, cs.ci, cs.cf,
                          cs.jw, cs.lo, cs.hi, cs.bounded):
            sigma *= 0.7
    return x


KINDS = ("ellipses", "hook", "fish", "band", "mask", "cup", "strap")


@pytest.mark.parametrize("kind", KINDS)
def test_adapter_matches_in_collision(problems, kind):
    p = problems[kind]
    k = adapters.compile_problem(p)
    assert k.hits is not None, k.backend
    x = _states(p, 3000)
    want = np.asarray(p.collision.in_collision(x), bool)
    assert 0.02 < want.mean() < 0.98, want.mean()  # both answers occur
    got = np.array([k.hits(xi, *k.hargs) for xi in x])
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("kind", KINDS)
def test_compiled_energy_matches_the_model(problems, kind):
    p = problems[kind]
    k = adapters.compile_problem(p)
    x = _states(p, 500, seed=1)
    got = np.array([k.energy(xi, *k.eargs) for xi in x])
    want = np.array([float(p.model.energy(xi)) for xi in x])
    np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-12)


def test_exact_segment_test_of_the_ellipses(problems):
    p = problems["ellipses"]
    k = adapters.compile_problem(p)
    assert k.exact
    rng = np.random.default_rng(4)
    a, b = rng.random((2000, 2)), rng.random((2000, 2))
    want = ~p.collision.segments_free(a, b)
    assert 0.1 < want.mean() < 0.9
    got = np.array([k.seg(a[i], b[i], *k.sargs) for i in range(len(a))])
    np.testing.assert_array_equal(got, want)


def test_unknown_collision_test_has_no_kernel():
    from sfx.collision import collision_for

    toy = ball_in_cup()
    toy.problem.collision = collision_for(toy.problem.model, toy.world, backend="pybullet")
    k = adapters.compile_problem(toy.problem)
    assert k.hits is None
    assert k.backend == "RigidCollision"
    toy.close()


@pytest.mark.parametrize("kind", ["ellipses", "hook", "fish", "band", "mask"])
def test_metric_and_interpolation_are_the_models(problems, kind):
    p = problems[kind]
    cs = cspace_of(p.model, p.low, p.high)
    x = _states(p, 200, seed=2)
    out = np.empty(cs.dim)
    for a, b in zip(x[:100], x[100:], strict=True):
        d = distance(a, b, cs.ci, cs.cf, cs.jw)
        assert d == pytest.approx(p.model.displacement(a, b), rel=1e-12, abs=1e-14)
        near = near_distance(a, b, math.inf, cs.ci, cs.cf, cs.jw)
        assert near == pytest.approx(d, abs=5e-8 * cs.cf[0] + 1e-14)
        for t in (0.0, 0.3, 1.0):
            interpolate(a, b, t, cs.ci, out)
            np.testing.assert_allclose(out, p.model.interpolate(a, b, np.array([t]))[0],
                                       rtol=0, atol=1e-13)


def test_uniform_samples_fill_the_bounds_and_so3(problems):
    p = problems["hook"]
    cs = cspace_of(p.model, p.low, p.high)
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
    from sfx.roadmap.cspace import rng_normal, rng_uniform

    a, b = rng_state(3), rng_state(3)
    u = np.array([rng_uniform(a) for _ in range(20000)])
    assert np.array_equal(u, np.array([rng_uniform(b) for _ in range(20000)]))
    assert 0.0 <= u.min()
    assert u.max() < 1.0
    assert u.mean() == pytest.approx(0.5, abs=0.01)
    z = np.array([rng_normal(a) for _ in range(20000)])
    assert z.mean() == pytest.approx(0.0, abs=0.03)
    assert z.std() == pytest.approx(1.0, abs=0.03)


@pytest.mark.parametrize("slack", [1.0, 2.0])
def test_neighbours_against_brute_force(slack):
    """Rigid-body states (positions and orientations weigh alike): exact k nearest at
    slack 1; at slack s every found neighbour within s times the true k-th distance."""
    from sfx.geometry import Sphere
    from sfx.models import RigidBody

    model = RigidBody(shapes=(Sphere(0.13),))
    cs = cspace_of(model, np.array([-.3, -.3, -.3]), np.array([.3, .3, .2]))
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


def test_kruskal_finds_the_bottleneck_of_a_small_graph():
    """A hand-made graph: two routes from node 0 to the goal node 3, the lower one's
    highest edge at 2 J; the lazy pass returns it and the forest path follows it."""
    X = np.zeros((5, 2))
    E = np.array([0.0, 3.0, 1.0, 0.0, 2.0])
    goal = np.array([0, 0, 0, 1, 0], np.uint8)
    ca = np.array([0, 1, 0, 2, 4], np.int64)
    cb = np.array([1, 3, 2, 4, 3], np.int64)
    ck = np.maximum(E[ca], E[cb])
    cstat = np.full(5, core.VALID, np.int8)
    cw = ck.copy()
    cnt = np.zeros(len(core.COUNTERS), np.int64)
    cnt[core.N_NODES] = 5
    out = [np.empty(5, np.int64), np.empty(5, np.int64), np.empty(5)]
    ci = np.array([2, -1, 1, 2, 1, 2], np.int64)
    qlo, qhi = core.bisection_scratch(4)
    joined, bott, m = core.kruskal(
        X, E, goal, np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0), 0, ca, cb, ck,
        cstat, cw, 5, math.inf, *out, np.empty(6, np.int64), np.empty(6, np.int64),
        np.empty(10), np.empty(10, np.int64), adapters.no_hits, (), adapters.energy_linear,
        (np.int64(1), 1.0), adapters.no_segment, (), False, True, 0.1, 0.01, False, ci,
        np.zeros(2), np.zeros(2), cnt, np.empty((0, 2)), np.empty(2), qlo, qhi)
    assert joined
    assert bott == 2.0
    idx, w = core.forest_path(out[0], out[1], out[2], m, 5, goal)
    assert idx.tolist() == [0, 2, 4, 3]
    assert w.tolist() == [1.0, 2.0, 2.0]
