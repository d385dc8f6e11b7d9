"""The 2D benchmark: exact collision tests, the grid reference, and every estimator."""

import math

import numpy as np
import pytest

from sfx.estimators import Budget, estimate
from sfx.planning import OPTIMAL_PLANNERS, PlannerSettings
from sfx.scenarios.ellipses import (
    FIXED_INSTANCE,
    FIXED_INSTANCE_ESCAPE_ENERGY,
    EllipseWorld,
    make_problem,
    random_instance,
)

E_STAR = FIXED_INSTANCE_ESCAPE_ENERGY


def test_segment_test_is_exact_against_dense_sampling():
    world = EllipseWorld(FIXED_INSTANCE)
    rng = np.random.default_rng(0)
    a, b = rng.random((500, 2)), rng.random((500, 2))
    t = np.linspace(0, 1, 4001)
    dense = np.array([world.in_collision(p + t[:, None] * (q - p)).any() for p, q in zip(a, b, strict=False)])
    exact = ~world.segments_free(a, b)
    # dense sampling can only miss grazing cuts, never invent collisions
    assert np.all(exact[dense])
    assert np.sum(exact & ~dense) <= 2


def test_grid_brackets_the_exact_value_within_0_2_percent(fixed_problem):
    r = estimate("grid", fixed_problem, cells=800)
    assert r.certified
    assert r.lower_bound_kind == "certified"
    assert r.lower_bound <= E_STAR <= r.escape_energy
    assert r.escape_energy == pytest.approx(E_STAR, rel=2e-3)
    assert r.lower_bound == pytest.approx(E_STAR, rel=2e-3)


def test_grid_single_wall_known_value():
    # one wall rising from the floor to y = 0.4: the escape energy is exactly 0.4
    p = make_problem([[0.5, 0.0, 0.05, 0.4]])
    r = estimate("grid", p, cells=200)
    assert r.lower_bound <= 0.4 <= r.escape_energy <= 0.4 + 1e-9


def test_grid_reports_a_cage_as_infinite():
    p = make_problem([[0.5, 0.5, 0.1, 0.8]])  # a wall across the whole box
    r = estimate("grid", p, cells=100)
    assert math.isinf(r.escape_energy)
    assert math.isinf(r.lower_bound)
    assert not r.certified


@pytest.mark.parametrize("planner", ["bitstar", "rrtstar"])
def test_optimal_certified_upper_bound(fixed_problem, planner):
    # an iteration budget (about 1 s on an idle 2-core machine): the result does not
    # depend on the machine's load
    budget = Budget(time_s=60.0, iterations={"bitstar": 30_000, "rrtstar": 1_000}[planner])
    r = estimate("optimal", fixed_problem, planner=planner, seed=0, budget=budget,
                 settings=PlannerSettings(samples_per_batch=1000, rewire_factor=0.5)
                 if planner == "bitstar" else PlannerSettings())
    assert r.certified
    assert E_STAR - 1e-9 <= r.escape_energy <= E_STAR * 1.03
    assert r.path[0] == pytest.approx([0, 0])
    assert r.path[-1][0] >= 0.98
    assert r.trace
    assert r.trace[-1][2] == pytest.approx(r.planner_cost)
    assert r.n_validity_checks > 0
    assert r.n_edges > 0


def test_every_optimal_planner_runs(fixed_problem):
    for planner in OPTIMAL_PLANNERS:
        r = estimate("optimal", fixed_problem, planner=planner, seed=1,
                     budget=Budget(time_s=0.7))
        assert not r.found or r.escape_energy >= E_STAR - 1e-9, planner


@pytest.mark.parametrize("name", ["conservative", "binary"])
def test_sublevel_estimators(fixed_problem, name):
    r = estimate(name, fixed_problem, seed=0, budget=Budget(time_s=3.0), iteration_time_s=0.3)
    assert r.certified
    assert E_STAR - 1e-9 <= r.escape_energy <= E_STAR * 1.15
    energies = [t[2] for t in r.trace if math.isfinite(t[2])]
    assert energies == sorted(energies, reverse=True)  # the bound only shrinks
    if name == "binary":
        assert r.lower_bound_kind == "probabilistic"
        assert 0 <= r.lower_bound <= r.escape_energy


def test_hybrid_cost_trades_energy_for_length(fixed_problem):
    s = PlannerSettings(samples_per_batch=1000, rewire_factor=0.5)
    b = Budget(time_s=60.0, iterations=30_000)  # deterministic, ~1 s on an idle machine
    r0 = estimate("optimal", fixed_problem, seed=0, gamma=0.0, budget=b, settings=s)
    r10 = estimate("optimal", fixed_problem, seed=0, gamma=10.0, budget=b, settings=s)
    assert r0.certified
    assert r10.certified
    assert r10.path_length < r0.path_length
    assert r10.escape_energy >= r0.escape_energy
    assert r10.hybrid_cost == pytest.approx(r10.escape_energy + 10 * r10.path_length)


def test_iteration_budget_is_deterministic(fixed_problem):
    b = Budget(time_s=60, iterations=1000)
    r1 = estimate("optimal", fixed_problem, planner="rrtstar", seed=5, budget=b)
    r2 = estimate("optimal", fixed_problem, planner="rrtstar", seed=5, budget=b)
    assert r1.iterations == r2.iterations == 1000
    assert r1.escape_energy == r2.escape_energy
    np.testing.assert_array_equal(r1.path, r2.path)


def test_random_instances_are_seeded_and_admissible():
    a, b = random_instance(3), random_instance(3)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, random_instance(4))
    r = estimate("grid", make_problem(a), cells=300)
    assert math.isfinite(r.escape_energy)
    assert r.lower_bound <= r.escape_energy


def test_certificate_rejects_a_path_through_an_obstacle(fixed_problem):
    path = np.array([[0, 0], [1, 0]], float)  # straight through the first wall
    cert = fixed_problem.certify(path)
    assert not cert.valid
    assert "edge 0->1" in cert.failure


@pytest.mark.slow
def test_hybrid_bitstar_never_outlives_its_budget():
    """BIT*'s informed sampler can loop forever under the hybrid cost (zero heuristics);
    the cost callbacks stop it at a hard deadline and the certified path is kept."""
    p = make_problem(random_instance(2))
    s = PlannerSettings(samples_per_batch=1000, rewire_factor=0.5)
    for gamma in (1e-4, 1e-3):
        r = estimate("optimal", p, gamma=gamma, seed=1, budget=Budget(time_s=3.0), settings=s)
        assert r.wall_time_s < 3.0 + 1.5
        assert r.certified
