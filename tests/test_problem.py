"""EscapeProblem on its own: input checks, edges and the certificate (Eq. 4)."""

import math

import numpy as np
import pytest

from sfx.collision.ellipses import EllipseWorld
from sfx.errors import InvalidConfig, InvalidGoalRegion, StartOutOfBounds
from sfx.geometry import Sphere
from sfx.objects import Chain, PointMass, RigidBody
from sfx.problem import EscapeProblem, GoalRegion, default_resolution
from sfx.scenarios.ellipses import FIXED_INSTANCE


def _ellipses(**kw):
    args = dict(model=PointMass(dim=2), collision=EllipseWorld(FIXED_INSTANCE),
                low=np.zeros(2), high=np.ones(2), start=np.zeros(2),
                goal=GoalRegion((0.98, 0.0), (1.0, 0.0)), resolution=0.01)
    args.update(kw)
    return EscapeProblem(**args)


def test_inputs_are_checked_naming_the_field():
    with pytest.raises(StartOutOfBounds, match="y"):
        _ellipses(start=np.array([0.0, 1.5]))
    with pytest.raises(InvalidGoalRegion, match="energy <= E"):
        _ellipses(goal=GoalRegion((0.98, 0.0), (1.0, 0.2)))
    with pytest.raises(InvalidConfig, match="resolution"):
        _ellipses(resolution=0.0)
    with pytest.raises(InvalidConfig, match="min_feature"):
        default_resolution(-1.0)


def test_quaternions_of_se3_models_must_be_unit():
    from sfx.collision import CollisionBase

    class Free(CollisionBase):
        def in_collision(self, x):
            return np.zeros(len(np.atleast_2d(x)), bool)

    for model, x in ((RigidBody(shapes=(Sphere(0.1),)), np.r_[0, 0, 0, 0, 0, 0, 2.0]),
                     (Chain((0.1, 0.1), 0.01, (1, 1), (1,), (0.5,)), np.r_[0, 0, 0, 0, 0, 0, 2, 0.])):
        k = len(model.bounded_indices)
        with pytest.raises(InvalidConfig, match="start quaternion"):
            EscapeProblem(model, Free(), -np.ones(k), np.ones(k), x,
                          GoalRegion((-0.1, -0.1, -1.0), (0.1, 0.1, -0.9)), resolution=0.01)


def test_edges_are_exact_for_analytic_worlds():
    p = _ellipses()
    ok, e = p.edge(np.array([0.0, 0.0]), np.array([0.1, 0.9]))
    assert ok
    assert e == pytest.approx(0.9)
    ok, e = p.edge(np.array([0.0, 0.0]), np.array([0.5, 0.0]))  # through the first ellipse
    assert not ok
    assert e == math.inf


def test_the_certificate_recomputes_the_cost_and_names_failures():
    p = _ellipses()
    over = np.array([[0, 0], [0.0, 0.95], [0.98, 0.95], [1.0, 0.0]])
    cert = p.certify(over)
    assert cert.valid
    assert cert.cost == pytest.approx(0.95)
    assert "begin at x_init" in p.certify(over[1:]).failure
    assert "end in the goal" in p.certify(over[:-1]).failure
    bad = np.array([[0, 0], [0.5, 0.0], [1.0, 0.0]])
    assert "invalid" in p.certify(bad).failure or "collision" in p.certify(bad).failure


def test_an_edge_cache_gives_the_same_certificate_with_fewer_checks():
    """Certificates of paths that share edges (a roadmap's successive best paths) may
    share a cache of dense edge checks: same answers, each shared edge checked once."""
    from sfx.scenarios.toys import ball_in_cup

    toy = ball_in_cup()
    try:
        p = toy.problem
        z0 = p.start[2]  # lift the ball over the wall, carry it out and down under the cup
        path = np.array([[0, 0, z0], [0, 0, 0.2], [0.3, 0, 0.2], [0.3, 0, -0.43],
                         [0, 0, -0.43]], float)
        path = np.concatenate([path, np.tile(p.start[3:], (len(path), 1))], axis=1)
        cache: dict = {}
        plain = p.certify(path)
        first = p.certify(path, cache)
        again = p.certify(path, cache)
        assert plain.valid
        assert first.valid
        assert again.valid
        assert plain.cost == first.cost == again.cost
        assert first.n_checks == plain.n_checks > 0
        assert again.n_checks < first.n_checks  # only the waypoints are checked again
        assert len(cache) == len(path) - 1
        # a failing edge is cached as failing: the answer does not change either
        through = np.array([p.start, path[-1]])  # straight through the cup's floor
        assert not p.certify(through).valid
        assert not p.certify(through, cache).valid
        assert not p.certify(through, cache).valid
    finally:
        toy.close()
