"""The mask scenario: exact geometry, frames, and the escape energy before and after the
strap is hooked behind the ear (figure ``fig-qual`` top)."""

import numpy as np
import pytest

from sfx.analytic import CapsuleWorld
from sfx.collision import collision_for
from sfx.config import compose
from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.scenarios import SPECS, frames_of, load_scene
from sfx.scenarios.mask import (
    HEAD_CENTRE,
    HEAD_RADIUS,
    HIGH,
    LOW,
    MaskScenario,
    StrapWorld,
    ear_capsules,
    make_model,
    make_problem,
    make_world,
    obstacle_capsules,
    removal_bound,
    removal_paths,
    rim_points,
    simulate,
)

CFG = MaskScenario()
EARLY, LATE = 5, 43
"""An early frame (strap carried beside the ear, not hooked) and the last (at rest)."""


# ------------------------------------------------------------------- independent geometry


def point_segment_distance(p, c, d):
    """Distance of points p to segments c-d (closed-form projection), broadcasting."""
    cd = d - c
    n2 = np.sum(cd * cd, -1)
    t = np.clip(np.sum((p - c) * cd, -1) / np.where(n2 > 0, n2, 1.0), 0.0, 1.0)
    return np.linalg.norm(p - (c + t[..., None] * cd), axis=-1)


def segment_capsule_clearance(a, b, c, d, r, iterations=64):
    """min over the segment a-b of the distance to axis c-d, minus r: golden-section search
    of a convex function of the segment parameter (no shared code with sfx)."""
    a, b, c, d = np.broadcast_arrays(a, b, c, d)
    f = lambda s: point_segment_distance(a + s[..., None] * (b - a), c, d)  # noqa: E731
    g = (np.sqrt(5.0) - 1.0) / 2.0
    lo, hi = np.zeros(a.shape[:-1]), np.ones(a.shape[:-1])
    m1, m2 = hi - g, lo + g
    f1, f2 = f(m1), f(m2)
    for _ in range(iterations):
        left = f1 < f2  # the minimum lies in [lo, m2]: m1 becomes the new m2
        hi, lo = np.where(left, m2, hi), np.where(left, lo, m1)
        m2n = np.where(left, m1, lo + g * (hi - lo))
        m1n = np.where(left, hi - g * (hi - lo), m2)
        new = f(np.where(left, m1n, m2n))
        f2, f1 = np.where(left, f1, new), np.where(left, new, f2)
        m1, m2 = m1n, m2n
    best = np.minimum(np.minimum(f(0.5 * (lo + hi)), f(np.zeros_like(lo))), f(np.ones_like(lo)))
    return best - r


def capsule_arrays():
    caps = obstacle_capsules()
    return (np.array([c[0] for c in caps]), np.array([c[1] for c in caps]),
            np.array([c[2] for c in caps]))


def strap_clearance(model, x):
    """Smallest clearance of every strap x (N, 18) to any obstacle (negative: inside)."""
    p0, p1, r = capsule_arrays()
    q = model.points(x)
    return segment_capsule_clearance(q[:, :-1, None], q[:, 1:, None], p0, p1, r).min(axis=(1, 2))


@pytest.fixture(scope="module")
def frames():
    return frames_of(CFG)


@pytest.fixture(scope="module")
def samples(frames):
    """Straps uniform in the bounds and straps near every frame (many near contact)."""
    rng = np.random.default_rng(0)
    uni = rng.uniform(np.tile(LOW, 6), np.tile(HIGH, 6), size=(400, 18))
    near = np.array([frames[int(i)].object for i in rng.integers(0, len(frames), 800)])
    return np.concatenate([uni, near + rng.normal(0.0, 0.03, near.shape)])


@pytest.fixture(scope="module")
def clearances(samples):
    return strap_clearance(make_model(CFG), samples)


# ------------------------------------------------------------------- geometry


def test_ear_sizes_and_closed_flap():
    p0, p1, r = (np.array(v) for v in zip(*ear_capsules(), strict=True))
    lo = np.min(np.minimum(p0, p1) - r[:, None], 0)
    hi = np.max(np.maximum(p0, p1) + r[:, None], 0)
    np.testing.assert_allclose(hi - lo, [0.325, 0.395, 0.57], atol=2e-3)
    # the flap's mid-surface (quads between neighbouring ribs, root to rim) lies inside
    # the capsules with a margin: no segment can pass through the ear
    rim = rim_points()
    root = rim.copy()
    root[:, :2] = p0[0, :2]
    u = np.linspace(0.0, 1.0, 25)[:, None, None]
    v = np.linspace(0.0, 1.0, 25)[None, :, None]
    worst = -np.inf
    for j in range(len(rim) - 1):
        pts = (1 - u) * ((1 - v) * root[j] + v * rim[j]) + u * ((1 - v) * root[j + 1]
                                                               + v * rim[j + 1])
        d = point_segment_distance(pts.reshape(-1, 1, 3), p0, p1) - r
        worst = max(worst, float(d.min(axis=1).max()))
    assert worst < -0.004
    # the root meets the head (no gap between them)
    c = np.asarray(HEAD_CENTRE)
    root_axis = np.linspace(p0[0], p1[0], 50)
    assert np.all(np.linalg.norm(root_axis - c, axis=1) < HEAD_RADIUS + r[0])


def test_strap_world_is_exact(samples, clearances):
    model = make_model(CFG)
    clear = clearances
    away = np.abs(clear) > 1e-6
    assert away.mean() > 0.99
    fast = StrapWorld(obstacle_capsules(), model).in_collision(samples)
    assert 0.2 < fast.mean() < 0.8
    np.testing.assert_array_equal(fast[away], clear[away] < 0)
    shared = CapsuleWorld(obstacle_capsules(), model)
    np.testing.assert_array_equal(fast, shared.in_collision(samples))
    np.testing.assert_array_equal(fast, shared.in_collision_numpy(samples))


def _probes(rng, j, p0, p1, r, depth):
    """A point ``depth`` inside capsule j only, and one ``depth`` outside every capsule."""
    axis = p1[j] - p0[j]
    for _ in range(2000):
        n = rng.normal(size=3)
        if np.linalg.norm(axis) > 0:
            n -= (n @ axis) / (axis @ axis) * axis
        n /= np.linalg.norm(n)
        c = p0[j] + rng.uniform(0.0, 1.0) * axis
        inside, outside = c + (r[j] - depth) * n, c + (r[j] + depth) * n
        d_in = point_segment_distance(inside, p0, p1) - r
        d_out = point_segment_distance(outside, p0, p1) - r
        others = np.arange(len(r)) != j
        if np.all(d_in[others] > depth) and np.all(d_out > 0.5 * depth):
            return inside, outside, n
    raise AssertionError(f"no probe found for capsule {j}")


def test_pybullet_world_agrees_and_every_shape_counts(samples, clearances):
    model = make_model(CFG)
    world = make_world()
    try:
        checker = world.band_checker()
        p0, p1, r = capsule_arrays()
        rng = np.random.default_rng(1)
        lines_in, lines_out = [], []
        for j in range(len(r)):
            inside, outside, n = _probes(rng, j, p0, p1, r, depth=0.0015)
            lines_in.append([inside, inside - 1e-4 * n])
            lines_out.append([outside, outside + 1e-4 * n])
        hit_in = checker.in_collision(np.array(lines_in), closed=False)
        hit_out = checker.in_collision(np.array(lines_out), closed=False)
        assert hit_in.all(), np.flatnonzero(~hit_in)  # every one of the 29 shapes is there
        assert not hit_out.any(), np.flatnonzero(hit_out)
        pyb = collision_for(model, world).in_collision(samples[::2])
        clear = clearances[::2]
        away = np.abs(clear) > 1e-6
        np.testing.assert_array_equal(pyb[away], clear[away] < 0)
        fast = StrapWorld(obstacle_capsules(), model).in_collision(samples[::2])
        assert np.sum(pyb != fast) == np.sum((pyb != fast) & ~away) == 0
    finally:
        world.close()


# ------------------------------------------------------------------- frames


def test_every_frame_loads_with_a_valid_start(frames):
    assert len(frames) == 44
    model = make_model(CFG)
    energy = np.array([f.params["energy"] for f in frames])
    released = np.array([f.params["released"] for f in frames])
    assert released.tolist() == [0.0] * 20 + [1.0] * 24
    for f in frames:
        with SPECS["mask"].build(CFG, f) as scene:  # validates start, bounds and goal
            assert scene.problem.e_start == pytest.approx(f.params["energy"], abs=1e-12)
            assert not scene.problem.collision.in_collision(f.object)[0]
            assert scene.problem.in_bounds(f.object)
            assert scene.reference is None
    assert energy[0] < 1e-5  # (nearly) slack before it is carried
    assert energy[14] > 0.5  # stretched back past the ear by the fingers
    after = energy[20:]
    assert np.all(np.diff(after) <= 1e-6)  # contracts (the flow lowers E + contact penalty)
    assert 0.02 < after[-1] < 0.05  # at rest, hooked: still stretched around the ear
    np.testing.assert_allclose(frames[-1].object, frames[-2].object, atol=1e-3)
    # at rest the strap sits in the wedge behind the ear, within its skin
    clear = strap_clearance(model, np.array([frames[-1].object]))[0]
    assert 0.0 < clear < CFG.skin + 1e-3


def test_frames_regenerate_deterministically(frames):
    again = simulate(CFG)
    assert len(again) == len(frames)
    for (pts, steps), b in zip(again, frames.frames, strict=True):
        np.testing.assert_allclose(pts.reshape(-1), b.object, rtol=0, atol=1e-9)
        assert steps == b.params["flow_steps"]
    for i in (EARLY, LATE):
        bound = removal_bound(CFG, make_problem(CFG, frames[i].object))
        assert bound == pytest.approx(frames[i].params["removal_bound"], abs=1e-9)


def test_removal_bound_is_zero_until_hooked_then_rises(frames):
    """The scripted removal (a certified upper bound): figure fig-qual's shape."""
    bound = np.array([f.params["removal_bound"] for f in frames])
    assert np.all(np.isfinite(bound))
    assert np.all(bound[:25] < 1e-12)  # carried, and just released: contracts off the ear
    assert np.all(np.diff(bound[24:36]) > 0.0)  # rising as it settles behind the ear
    assert 0.1 < bound[-1] < 0.13  # at rest: about 3 times its start energy


def test_goal_is_relaxed_and_away_from_the_head(frames):
    with load_scene(CFG, EARLY) as scene:
        p = scene.problem
        rng = np.random.default_rng(0)
        lo, hi = np.asarray(p.goal.low), np.asarray(p.goal.high)
        goals = np.array([p.model.sample_goal(rng, lo, hi) for _ in range(20)])
        assert np.all(p.model.energy(goals) == 0.0)
        assert p.valid(goals).all()
        corners = np.array(np.meshgrid(*zip(lo, hi, strict=True))).reshape(3, -1).T
        off = np.linalg.norm(corners - np.asarray(HEAD_CENTRE), axis=1) - HEAD_RADIUS
        assert off.min() > 0.13


def test_config_composes_and_checks_values():
    cfg = compose(["scenario=mask", "frame=3"])
    assert isinstance(cfg.scenario, MaskScenario)
    assert cfg.scenario.rest_lengths == [0.5, 0.05, 0.05, 0.1, 0.1, 0.1, 0.52]
    with load_scene(cfg.scenario, cfg.frame) as scene:
        assert scene.problem.model.n_dof == 18
        assert scene.problem.model.n_springs == 7
    with pytest.raises(InvalidConfig, match="scenario.rest_lengths"):
        SPECS["mask"].frame_params(MaskScenario(rest_lengths=[0.5] * 6))
    with pytest.raises(InvalidConfig, match="scenario.stiffness"):
        SPECS["mask"].frame_params(MaskScenario(stiffness=-1.0))


# ------------------------------------------------------------------- escape energy


def test_bitstar_early_frame_escapes_at_zero_energy(frames):
    """Carried beside the ear, not hooked: the strap contracts straight to the goal."""
    with load_scene(CFG, EARLY) as scene:
        assert scene.problem.e_start > 0.05
        r = estimate("optimal", scene.problem, planner="bitstar", seed=0,
                     budget=Budget(time_s=5.0, iterations=300))
    assert r.certified
    assert 0.0 <= r.escape_energy < 1e-3


@pytest.mark.slow
def test_bitstar_late_frame_is_hooked(frames):
    """At rest behind the ear: every escape path found stretches the strap further.

    A deterministic iteration budget (about 5 s on an idle 2-core machine). Measured:
    0.62 J, an upper bound well above the scripted removal's 0.11 J (BIT* is far from
    converged in 18 DoF at this budget)."""
    with load_scene(CFG, LATE) as scene:
        r = estimate("optimal", scene.problem, planner="bitstar", seed=0,
                     budget=Budget(time_s=60.0, iterations=1000))
        assert r.certified
        assert r.escape_energy > 0.05
        assert scene.problem.goal.distance(scene.problem.model, r.path[-1]) == 0.0


def test_scripted_removals_are_the_seeds_and_never_above_the_removal_bound(frames):
    """The problem's seed motions (sfx.scenarios.mask.removal_paths) hold the frames'
    removal and more routes; the best certified seed is at most the removal bound."""
    from sfx.seeds import evaluate

    for i in (LATE, len(frames) - 1):
        with load_scene(CFG, i) as scene:
            p = scene.problem
            names = [name for name, _ in removal_paths(CFG, p)]
            assert names[:2] == ["straight to a relaxed strap", "point 4 dragged around the rim"]
            assert any("over the top" in n for n in names)
            assert any("under the bottom" in n for n in names)
            found = evaluate(p, seed=0)
            assert found.certificate.valid
            assert found.cost <= frames[i].params["removal_bound"] + 1e-12
            assert found.cost > 0.0  # hooked behind the ear
