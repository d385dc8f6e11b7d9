"""Seed paths and bottleneck refinement on their own (sfx.seeds, sfx.refine)."""

import numpy as np
import pytest

from sfx.refine import refine_bottleneck
from sfx.scenarios.toys import ball_in_cup
from sfx.seeds import best_seed, candidates, evaluate, named_candidates, slide_escapes


def test_a_cage_without_a_lift_path_has_no_seed():
    toy = ball_in_cup()  # its goal lies under the cup: every lift comes down through it
    try:
        paths = list(candidates(toy.problem, np.random.default_rng(0)))
        assert len(paths) == 4 * 4  # per goal state: the straight edge and three lifts
        assert best_seed(toy.problem, seed=0) is None
    finally:
        toy.close()


def test_a_band_seed_rolls_over_the_rim_below_the_papers_reference():
    from sfx.config import compose
    from sfx.scenarios import load_scene

    with load_scene(compose(["scenario=band"]).scenario, "n4") as scene:
        p = scene.problem
        named = list(named_candidates(p, np.random.default_rng(0)))
        assert len(named) == 4 * 5 + 1  # per goal state the straight edge and four
        assert named[-1][0].startswith("rolled over the rim")  # stretches; the roll-off
        found = evaluate(p, seed=0)
        cert = p.certify(found.path)
        assert cert.valid
        assert cert.cost == pytest.approx(found.cost, abs=1e-12)
        assert found.name.startswith("rolled over the rim")
        # the tilted band passes the rim with less stretch than the paper's horizontal one
        assert 0.0 < found.cost < 0.97 * scene.reference
        stretches = [o.cost for o in found.outcomes if o.name.startswith("model motion")]
        assert found.cost < 0.5 * min(stretches)


def test_refinement_lowers_the_bottleneck_and_stays_certified(fixed_problem):
    p = fixed_problem
    high = np.array([[0, 0], [0.0, 0.97], [0.98, 0.97], [1.0, 0.0]])
    before = p.certify(high).cost
    r = refine_bottleneck(p, high, 60.0, seed=0, iterations=400)
    after = p.certify(r.path)
    assert after.valid
    assert 0.85 - 1e-9 <= after.cost < before - 0.05
    assert r.bottleneck - p.e_start == pytest.approx(after.cost, abs=1e-9)
    again = refine_bottleneck(p, high, 60.0, seed=0, iterations=400)
    np.testing.assert_array_equal(again.path, r.path)  # deterministic for a seed and budget


def _open_ball_in_cup():
    """The ball in its cup with the goal anywhere below the table (not only under the
    cup): a slide over the wall then certifies m g (h_wall + r - z_0) exactly."""
    from dataclasses import replace

    from sfx.problem import GoalRegion

    toy = ball_in_cup()
    lo, hi = toy.problem.goal.low, toy.problem.goal.high
    goal = GoalRegion(low=(-0.4, -0.4, lo[2]), high=(0.4, 0.4, hi[2]))
    return toy, replace(toy.problem, goal=goal)


def test_slide_escapes_lift_by_the_least_height_that_clears_the_wall():
    toy, p = _open_ball_in_cup()
    try:
        named = list(slide_escapes(p))
        assert len(named) == 8  # every direction: over a wall (corners included)
        costs = []
        for name, path in named:
            cert = p.certify(path)
            assert cert.valid, name
            costs.append(cert.cost)
        exact = toy.escape_energy
        assert min(costs) >= exact - 1e-9  # certified upper bounds of the exact value
        assert min(costs) <= exact + 2e-3  # the bisection's lift is within 2 mm of it
        # the plain cup (goal only under the cup) has no slide: every one comes down on it
        assert not list(slide_escapes(toy.problem))
    finally:
        toy.close()


def test_refinement_lowers_a_plateau_of_equally_high_waypoints():
    """A slide lifted twice as high as needed: every waypoint of the slide is equally
    high, so no single move lowers the bottleneck; the refinement lowers them one by one."""
    toy, p = _open_ball_in_cup()
    try:
        x0 = p.start
        a, b = x0.copy(), x0.copy()
        a[2] = b[2] = x0[2] + 2 * toy.escape_energy  # m g = 1
        b[0] = 0.35
        c = b.copy()
        c[2] = -0.43
        high = np.stack([x0, a, b, c])
        before = p.certify(high).cost
        r = refine_bottleneck(p, high, 60.0, seed=0, iterations=1500)
        after = p.certify(r.path)
        assert after.valid
        assert toy.escape_energy - 1e-9 <= after.cost < 0.8 * before
        assert sum(v[1] for k, v in r.moves.items() if not k.startswith("window")) == r.accepted
    finally:
        toy.close()


def test_tangent_moves_invert_on_se3():
    from sfx.refine import log_map, retract

    toy, p = _open_ball_in_cup()
    try:
        rng = np.random.default_rng(4)
        x = p.start.copy()
        for _ in range(20):
            v = np.r_[0.01 * rng.normal(size=3), 0.3 * rng.normal(size=3)]
            y = retract(p, x, v)
            assert abs(np.linalg.norm(y[3:7]) - 1.0) < 1e-12
            np.testing.assert_allclose(log_map(p, x, y), v, atol=1e-9)
    finally:
        toy.close()
