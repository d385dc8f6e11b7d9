"""The OMPL glue on its own: state I/O per C-space layout, and the anytime run."""

import math

import numpy as np
import pytest

from sfx.collision import CollisionBase
from sfx.geometry import Sphere
from sfx.objects import Band, Chain, PointMass, RigidBody
from sfx.planning import OmplSetup, PlanImpl, PlannerSettings, StateIO, plan, planner_spec
from sfx.planning.registry import Counters
from sfx.problem import EscapeProblem, GoalRegion


class NoObstacles(CollisionBase):
    """An empty world: nothing is ever in collision."""

    _min_feature = 0.1

    def in_collision(self, x):
        x = np.atleast_2d(x)
        self.n_queries += len(x)
        return np.zeros(len(x), bool)


def _problem(model, start):
    k = len(model.bounded_indices)
    lo, hi = -np.ones(k), np.ones(k)
    if model.space.se3 and model.dim > 7:
        lo[3:], hi[3:] = -np.asarray(model.limits), np.asarray(model.limits)
    a = model.anchors(start).shape[-1]
    return EscapeProblem(model, NoObstacles(), lo, hi, start,
                         GoalRegion((-0.2,) * (a - 1) + (-0.9,), (0.2,) * (a - 1) + (-0.8,)),
                         resolution=0.05)


MODELS = [
    (PointMass(dim=2), np.array([0.1, 0.2])),
    (Band(n_points=3, stiffness=1.0, rest_lengths=1.0), np.array(
        [0.1, 0, 0, -0.1, 0.1, 0, -0.1, -0.1, 0])),
    (RigidBody(shapes=(Sphere(0.05),)), np.array([0.1, 0.2, 0.3, 0, 0, 0.6, 0.8])),
    (Chain(lengths=(0.1, 0.1, 0.1), radius=0.01, masses=(1, 1, 1), stiffness=(1, 1),
           limits=(0.5, 0.5)), np.array([0.1, 0.2, 0.3, 0, 0, 0.6, 0.8, 0.2, -0.3])),
]


@pytest.mark.parametrize(("model", "x"), MODELS, ids=lambda m: type(m).__name__)
def test_state_io_round_trips_every_layout(model, x):
    p = _problem(model, x)
    setup = OmplSetup(p, planner_spec("rrt"), PlannerSettings(), objective="feasible",
                      gamma=0.0, energy_limit=math.inf, seed=0, counters=Counters(),
                      impl=PlanImpl())
    s = setup.si.allocState()
    setup.io.write(s, x)
    np.testing.assert_allclose(setup.io.read(s), x, rtol=0, atol=1e-15)
    assert setup.io.energy_fn(model)(s) == pytest.approx(float(model.energy(x)), abs=1e-12)


def test_state_io_handles_several_real_blocks():
    from sfx.objects import CSpace

    io = StateIO(CSpace((2, 3), False, 1, tuple("abcde")))
    assert io.read.__name__ == "_read_any"


def test_the_anytime_run_is_deterministic_under_an_iteration_budget(fixed_problem):
    runs = [plan(fixed_problem, "bitstar", PlannerSettings(samples_per_batch=100), 60.0,
                 iterations=3000, seed=7, prune_sublevel=True) for _ in range(2)]
    a, b = runs
    assert a.iterations == b.iterations == 3000
    assert a.bound_trace, "a certified path within the budget"
    assert [(n, c) for _, n, c in a.trace] == [(n, c) for _, n, c in b.trace]
    np.testing.assert_array_equal(a.path, b.path)
    cert = fixed_problem.certify(a.path)
    assert cert.valid
    assert cert.cost >= 0.85 - 1e-9  # a certified bound never undercuts the exact value
    costs = [c for _, c in a.bound_trace]
    assert costs == sorted(costs, reverse=True)


def test_a_certified_seed_path_is_the_bound_to_beat(fixed_problem):
    over = np.array([[0, 0], [0.0, 0.95], [0.98, 0.95], [1.0, 0.0]])
    cert = fixed_problem.certify(over)
    assert cert.valid
    out = plan(fixed_problem, "rrtstar", PlannerSettings(), 30.0, iterations=50, seed=0,
               initial_path=over)
    assert out.bound_trace[0] == (0.0, pytest.approx(cert.cost))
    assert out.trace[0][2] == pytest.approx(cert.cost)
