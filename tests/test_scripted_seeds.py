"""Scripted escapes of a scenario (EscapeProblem.seed_paths) are offered as seeds and
certified like any path: a valid one is the bound to beat, an invalid one is dropped."""

from dataclasses import replace

import numpy as np
import pytest

from sfx.estimators import Budget, estimate
from sfx.scenarios.toys import ball_in_cup
from sfx.seeds import best_seed, candidates


def _over_the_wall(x0, clear):
    """Lift over the wall (``clear`` m above it), out beside the cup, down, in under it."""
    up = x0 + np.r_[0, 0, clear, 0, 0, 0, 0]
    out = up.copy()
    out[0] = 0.25
    down = out.copy()
    down[2] = -0.43
    under = down.copy()
    under[0] = 0.0
    return np.array([x0, up, out, down, under])


def test_a_scripted_escape_is_the_seed_where_generic_motions_fail():
    toy = ball_in_cup()  # its goal lies under the cup: every generic lift comes down through it
    try:
        p = toy.problem
        assert best_seed(p, seed=0) is None
        lift = 0.1 + 0.03 + 0.01 - p.start[2]  # top of the ball 1 cm over the wall
        through = np.array([p.start, p.start + np.r_[0.25, 0, 0, 0, 0, 0, 0]])  # the wall
        q = replace(p, seed_paths=(through, _over_the_wall(p.start, lift)))
        assert len(list(candidates(q, np.random.default_rng(0)))) == 2 + 4 * 4
        seed = best_seed(q, seed=0)
        assert seed is not None
        assert len(seed) == 5
        cost = q.certify(seed).cost
        assert cost == pytest.approx(lift, abs=1e-12)  # m g = 1
        assert cost >= toy.escape_energy
        r = estimate("optimal", q, budget=Budget(time_s=30, iterations=200), seed=0,
                     seed_path=True)
        assert r.certified
        assert toy.escape_energy - 1e-9 <= r.escape_energy <= cost + 1e-12
    finally:
        toy.close()
