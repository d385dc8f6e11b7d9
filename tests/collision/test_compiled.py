"""The compiled hooks (Collision.compiled, ObjectModel.compiled_energy) agree with the
Python paths on random configurations, and can be called from other compiled code."""

import numpy as np
import pytest
from numba import njit

from sfx.config import compose
from sfx.scenarios import load_scene


@njit(cache=False)
def _count_hits(hits, xs, arrays):
    """Compiled caller: one kernel call per row, no Python crossing."""
    n = 0
    for i in range(xs.shape[0]):
        if hits(xs[i], *arrays):
            n += 1
    return n


@njit(cache=False)
def _energies(energy, xs, arrays):
    out = np.empty(xs.shape[0])
    for i in range(xs.shape[0]):
        out[i] = energy(xs[i], *arrays)
    return out


def _samples(problem, n, rng, spread):
    """Configurations around the start (half near it, half anywhere in the bounds)."""
    m = problem.model
    x = np.tile(problem.start, (n, 1))
    idx = m.bounded_indices
    near = x[: n // 2]
    near[:, idx] += rng.normal(scale=spread, size=(len(near), len(idx)))
    far = x[n // 2:]
    far[:, idx] = rng.uniform(problem.low, problem.high, size=(len(far), len(idx)))
    if m.space.quaternion is not None:
        q = rng.normal(size=(n, 4))
        x[n // 4:, 3:7] = (q / np.linalg.norm(q, axis=1, keepdims=True))[n // 4:]
    if m.space.se3 and m.dim > 7:
        lim = np.asarray(m.limits)
        x[:, 7:] = rng.uniform(-lim, lim, size=(n, m.dim - 7))
    return x


CASES = [("hook", "B", "primitives", 0.03), ("fish", "B", "primitives", 0.01),
         ("band", "n5", "frustum", 0.05), ("mask", 43, "capsules", 0.03),
         ("ellipses", 0, "ellipses", 0.2)]


@pytest.mark.parametrize(("scenario", "frame", "backend", "spread"), CASES)
def test_compiled_kernel_agrees_with_in_collision(scenario, frame, backend, spread):
    scene = load_scene(compose([f"scenario={scenario}"]).scenario, frame)
    try:
        p = scene.problem
        kernel = p.collision.compiled()
        assert kernel is not None, f"{scenario}: backend {backend} has a compiled kernel"
        x = _samples(p, 400, np.random.default_rng(3), spread)
        want = p.collision.in_collision(x)
        got = np.array([kernel(row) for row in x])
        np.testing.assert_array_equal(got, want)
        assert 20 < want.sum() < len(x) - 20 or scenario == "band", "both outcomes sampled"
        assert _count_hits(kernel.hits, np.ascontiguousarray(x), kernel.arrays) == want.sum()
    finally:
        scene.close()


@pytest.mark.parametrize(("scenario", "frame"), [("hook", "B"), ("fish", "B"), ("band", "n5"),
                                                 ("mask", 43), ("ellipses", 0)])
def test_compiled_energy_agrees_with_energy(scenario, frame):
    scene = load_scene(compose([f"scenario={scenario}"]).scenario, frame)
    try:
        p = scene.problem
        ce = p.model.compiled_energy()
        x = _samples(p, 200, np.random.default_rng(5), 0.05)
        want = p.model.energy(x)
        np.testing.assert_allclose([ce(row) for row in x], want, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(_energies(ce.energy, np.ascontiguousarray(x), ce.arrays),
                                   want, rtol=1e-12, atol=1e-12)
    finally:
        scene.close()


def test_pybullet_backend_has_no_kernel():
    scene = load_scene(compose(["scenario=hook", "scenario.collision=pybullet"]).scenario, "B")
    try:
        assert scene.problem.collision.compiled() is None
        assert scene.problem.collision.motion_free(scene.start, scene.start) is None
    finally:
        scene.close()


def test_the_ellipses_exact_segment_test_is_compiled():
    """The ellipses' kernel carries their exact edge test: ``segment`` is
    ``not motion_free``, from Python and from compiled code; sampled backends have none."""
    from sfx.scenarios.ellipses import make_problem

    world = make_problem().collision
    kernel = world.compiled()
    assert kernel.segment is not None
    rng = np.random.default_rng(4)
    a, b = rng.random((500, 2)), rng.random((500, 2))
    want = np.array([not world.motion_free(a[i], b[i]) for i in range(len(a))])
    assert 50 < want.sum() < 450
    np.testing.assert_array_equal([kernel.segment_hits(a[i], b[i]) for i in range(len(a))],
                                  want)
    np.testing.assert_array_equal(want, ~world.segments_free(a, b))
    assert _count_segments(kernel.segment, a, b, kernel.arrays) == want.sum()
    scene = load_scene(compose(["scenario=hook"]).scenario, "B")
    try:
        assert scene.problem.collision.compiled().segment is None
    finally:
        scene.close()


@njit(cache=False)
def _count_segments(segment, a, b, arrays):
    n = 0
    for i in range(a.shape[0]):
        if segment(a[i], b[i], *arrays):
            n += 1
    return n
