"""Every named error: the message names the field, the value and what is valid."""

import math

import numpy as np
import pytest

from sfx.errors import (
    InvalidBudget,
    InvalidConfig,
    InvalidGoalRegion,
    StartInCollision,
    StartOutOfBounds,
    UnknownName,
)
from sfx.estimators import Budget, estimate
from sfx.models import PointMass
from sfx.planning import planner_spec
from sfx.problem import EscapeProblem, GoalRegion
from sfx.scenarios.ellipses import FIXED_INSTANCE, EllipseWorld, make_problem


def problem(start=(0.0, 0.0), goal=((0.98, 0.0), (1.0, 0.0)), world=FIXED_INSTANCE):
    return EscapeProblem(
        model=PointMass(dim=2), collision=EllipseWorld(world), low=np.zeros(2),
        high=np.ones(2), start=np.asarray(start), goal=GoalRegion(*goal), resolution=0.01,
    )


def test_start_in_collision():
    with pytest.raises(StartInCollision, match=r"start = \[0.2, 0.1\] is in collision"):
        problem(start=(0.2, 0.1))


def test_start_out_of_bounds_names_the_coordinate_and_range():
    with pytest.raises(StartOutOfBounds, match=r"start\[1\] \(y\) = 1.5 .* \[0.0, 1.0\]"):
        problem(start=(0.0, 1.5))


def test_goal_above_the_start_is_refused():
    with pytest.raises(InvalidGoalRegion, match=r"energy <= E\(x_init\) = 0"):
        problem(goal=((0.9, 0.0), (1.0, 0.1)))


def test_goal_outside_the_bounds_is_refused():
    with pytest.raises(InvalidGoalRegion, match="inside the C-space bounds"):
        problem(goal=((0.98, 0.0), (1.2, 0.0)))


def test_goal_box_must_be_ordered():
    with pytest.raises(InvalidGoalRegion, match="high"):
        GoalRegion(low=(1.0, 0.0), high=(0.9, 0.0))


def test_goal_not_below_the_obstacles():
    from sfx.scenarios import toys

    toy = toys.ball_in_cup()
    p = toy.problem
    with pytest.raises(InvalidGoalRegion, match="below every obstacle"):
        EscapeProblem(model=p.model, collision=p.collision, low=p.low, high=p.high,
                      start=p.start, goal=GoalRegion((-0.1, -0.1, -0.1), (0.1, 0.1, -0.03)),
                      resolution=p.resolution, require_goal_below=toy.world.obstacle_aabb()[0][2])
    toy.close()


@pytest.mark.parametrize("value", [-1.0, 0.0, math.inf, math.nan])
def test_budget_must_be_positive(value):
    with pytest.raises(InvalidBudget, match=r"budget.time_s = .* positive number of seconds"):
        Budget(time_s=value)


def test_iteration_budget_must_be_a_positive_integer():
    with pytest.raises(InvalidBudget, match="budget.iterations"):
        Budget(iterations=-5)


def test_unknown_planner_lists_the_valid_ones():
    with pytest.raises(UnknownName, match="unknown planner 'aitstar'; valid planners are: "
                       "bitstar, informed_rrtstar, rrt, rrtconnect, rrtstar, sorrtstar"):
        planner_spec("aitstar")
    with pytest.raises(UnknownName, match="optimizing planner 'rrt'"):
        estimate("optimal", make_problem(), planner="rrt", budget=Budget(time_s=0.1))


def test_unknown_estimator_lists_the_valid_ones():
    with pytest.raises(UnknownName, match="binary, conservative, grid, optimal"):
        estimate("anneal", make_problem())


@pytest.mark.parametrize(
    ("ellipses", "field"),
    [([], "scenario.ellipses"), ([[0.5, 0.5, -0.1, 0.2]], r"scenario.ellipses\[0\]"),
     ([[0.5, 0.5, 0.1]], "scenario.ellipses"), ("abc", "scenario.ellipses")],
)
def test_malformed_ellipses(ellipses, field):
    with pytest.raises(InvalidConfig, match=field):
        make_problem(ellipses) if ellipses != "abc" else EllipseWorld([["a", "b", "c", "d"]])


def test_grid_refuses_problems_it_cannot_certify():
    from sfx.scenarios import toys

    toy = toys.ball_in_cup()
    with pytest.raises(InvalidConfig, match="point mass of dimension <= 3"):
        estimate("grid", toy.problem)
    toy.close()


def test_negative_gamma():
    with pytest.raises(InvalidConfig, match="estimator.gamma = -1"):
        estimate("optimal", make_problem(), gamma=-1.0, budget=Budget(time_s=0.1))
