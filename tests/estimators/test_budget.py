"""budget.time_s covers the whole run (seed search, planning, refinement, certificate);
a run past it by more than the tolerance says so (EscapeResult.over_budget)."""

import json
import math

import pytest

from sfx.estimators import Budget, estimate
from sfx.estimators.base import OVERRUN_MIN_S, budget_overrun
from sfx.result import EscapeResult
from sfx.scenarios.toys import ball_in_cup


def test_the_tolerance_is_five_percent_or_half_a_second():
    assert budget_overrun(10.0, 10.4) == pytest.approx((0.4, False))
    assert budget_overrun(10.0, 10.6)[1]
    assert budget_overrun(100.0, 104.0) == pytest.approx((4.0, False))
    assert budget_overrun(100.0, 105.5)[1]
    assert budget_overrun(10.0, 9.0) == (0.0, False)


@pytest.mark.parametrize(("estimator", "kw"), [
    ("optimal", {"planner": "bitstar", "seed_path": True, "refine": 0.5}),
    ("optimal", {"planner": "rrtstar"}),
    ("conservative", {"iteration_time_s": 0.2}),
    ("binary", {"iteration_time_s": 0.2}),
])
def test_time_budgets_hold_with_everything_counted(estimator, kw):
    toy = ball_in_cup()
    try:
        r = estimate(estimator, toy.problem, budget=Budget(time_s=1.5), seed=0, **kw)
        assert r.budget_time_s == 1.5
        assert r.wall_time_s <= 1.5 + max(0.05 * 1.5, OVERRUN_MIN_S)
        assert not r.over_budget
        assert r.budget_overrun_s == pytest.approx(max(0.0, r.wall_time_s - 1.5))
    finally:
        toy.close()


def test_a_seed_search_longer_than_the_budget_is_reported():
    from sfx.config import compose
    from sfx.scenarios import load_scene

    with load_scene(compose(["scenario=mask"]).scenario, 43) as scene:  # scripted drags ~1 s
        r = estimate("optimal", scene.problem, planner="bitstar", seed=0, seed_path=True,
                     refine=0.5, budget=Budget(time_s=0.05))
    assert r.certified  # the seed path stands
    assert r.over_budget
    assert r.budget_overrun_s > OVERRUN_MIN_S
    assert "over its 0.05 s budget" in r.summary()
    assert r.seed_path.startswith("point")  # the scripted removal that gave the bound


def test_a_zero_cost_seed_ends_the_run():
    from sfx.config import compose
    from sfx.scenarios import load_scene

    with load_scene(compose(["scenario=fish"]).scenario, 0) as scene:
        r = estimate("optimal", scene.problem, planner="bitstar", seed=0, seed_path=True,
                     refine=0.5, budget=Budget(time_s=30.0, iterations=5000))
    assert r.escape_energy <= 1e-12
    assert r.certified
    assert r.iterations == 0  # nothing was planned: nothing is lower than 0 J
    assert r.wall_time_s < 10.0
    assert "slide" in r.seed_path


def test_results_stored_before_the_budget_fields_still_load():
    toy = ball_in_cup()
    try:
        r = estimate("optimal", toy.problem, budget=Budget(time_s=0.5), seed=0)
    finally:
        toy.close()
    d = json.loads(r.to_json())
    for key in ("budget_time_s", "budget_overrun_s", "over_budget", "seed_path"):
        d.pop(key)
    old = EscapeResult.from_dict(d)
    assert old.budget_time_s is None
    assert old.over_budget is False
    assert old.seed_path == ""
    assert math.isclose(old.escape_energy, r.escape_energy)
