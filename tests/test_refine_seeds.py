"""Seed paths and bottleneck refinement on their own (sfx.seeds, sfx.refine)."""

import numpy as np
import pytest

from sfx.refine import refine_bottleneck
from sfx.scenarios.toys import ball_in_cup
from sfx.seeds import best_seed, candidates, evaluate, named_candidates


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
        assert cert.valid and cert.cost == pytest.approx(found.cost, abs=1e-12)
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
