"""Worked example: a new object model is one module and a test, nothing else.

``SpringPoint`` below is a complete model written against :class:`sfx.objects.ObjectModel`
only (no sfx file knows it): a point mass on a spring anchored at ``anchor``,
E = m g z + 1/2 k max(|x - anchor| - L, 0)^2. Problem, planning, seeds, refinement and the
collision backends (exact capsules and pybullet) take it as it is.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pytest

from sfx.collision import make_collision
from sfx.collision.capsules import CapsuleWorld
from sfx.estimators import Budget, estimate
from sfx.geometry import Capsule, Pose, Sphere, segment_distance
from sfx.objects import CSpace, DisplacementMetric, ObjectModel, PointChain
from sfx.objects.base import lift_paths
from sfx.problem import EscapeProblem, GoalRegion, default_resolution
from sfx.refine import refine_bottleneck
from sfx.seeds import best_seed


@dataclass(frozen=True)
class SpringPoint:
    """A point mass (kg) on a spring (N/m, rest length m) anchored at ``anchor`` (m)."""

    mass: float = 1.0
    g: float = 1.0
    k: float = 0.0
    rest: float = 1.0
    anchor: tuple[float, float, float] = (0.0, 0.0, 1.0)

    space = CSpace((3,), False, 2, ("x", "y", "z"))
    dim, n_dof, coordinate_names = 3, 3, ["x", "y", "z"]
    bounded_indices = np.arange(3)
    edge_max_at_endpoints = True  # linear + convex along a straight edge
    reach, linear_energy, energy_terms, deformable = 0.0, None, (True, True), False

    def energy(self, x):
        x = np.asarray(x, float)
        d = np.linalg.norm(x - np.asarray(self.anchor), axis=-1)
        return self.mass * self.g * x[..., 2] + 0.5 * self.k * np.maximum(d - self.rest, 0) ** 2

    def interpolate(self, a, b, t):
        return a + np.asarray(t, float)[:, None] * (b - a)

    def displacement(self, a, b):
        return float(np.linalg.norm(b - a))

    metric = DisplacementMetric(1, 3)  # the displacement as numbers: one point, |b - a|

    def anchors(self, x):
        return np.asarray(x)[..., None, :]

    def anchor_box(self, low, high):
        return low, high

    def goal_residual(self, x):
        return np.zeros(np.shape(x)[:-1])

    def sample_goal(self, rng, low, high):
        return rng.uniform(low, high)

    def goal_energy_sup(self, low, high):
        corners = np.array(np.meshgrid(*zip(low, high, strict=True))).reshape(3, -1).T
        return float(np.max(self.energy(corners)))  # E is convex: a corner is the max

    def perturb(self, x, sigma, rng):
        return x + sigma * rng.normal(size=3) / math.sqrt(3.0)

    def seed_paths(self, x0, goal, low, high) -> Iterator[np.ndarray]:
        yield from lift_paths(x0, goal, 2, float(high[2]))

    def points(self, x):
        return np.asarray(x, float)[..., None, :]

    def geometry(self):
        return PointChain(self.points, closed=False)

    def shapes_at(self, x):
        return [[Sphere(0.01, pose=Pose(tuple(np.asarray(x, float))))]]

    def reference_point(self, x):
        return np.atleast_2d(x)

    def compiled_energy(self):
        return None


WALL = 0.3  # m: the axis height of the cup's rim capsules
R = 0.02


def cup_capsules():
    """An open square cup of capsules (floor at z = 0, rim axis at z = WALL)."""
    w = 0.2
    rows = []
    for z in np.arange(0.0, WALL + 1e-9, R):
        c = [(-w, -w, z), (w, -w, z), (w, w, z), (-w, w, z)]
        rows += [(np.array(c[i]), np.array(c[(i + 1) % 4]), R) for i in range(4)]
    for y in np.arange(-w, w + 1e-9, R):
        rows.append((np.array([-w, y, 0.0]), np.array([w, y, 0.0]), R))
    return rows


def problem_of(model, collision):
    return EscapeProblem(
        model=model, collision=collision, low=np.array([-0.5, -0.5, -0.6]),
        high=np.array([0.5, 0.5, 0.6]), start=np.array([0.0, 0.0, 0.05]),
        goal=GoalRegion(low=(0.3, -0.1, -0.55), high=(0.45, 0.1, -0.45)),
        resolution=default_resolution(2 * R), name="spring point in a cup",
        require_goal_below=-R)


def test_the_model_fulfils_the_contract():
    assert isinstance(SpringPoint(), ObjectModel)
    m = SpringPoint(k=2.0, rest=0.5)
    x = np.array([0.3, 0.0, 0.2])
    d = math.dist(x, m.anchor)
    assert m.energy(x) == pytest.approx(0.2 + 0.5 * 2.0 * (d - 0.5) ** 2)


def test_problem_planner_seeds_and_refinement_take_it():
    model = SpringPoint(k=0.0)  # no spring: the escape energy is m g (rim top - z0)
    problem = problem_of(model, CapsuleWorld(cup_capsules(), model))
    exact = WALL + R - 0.05
    seed = best_seed(problem, seed=0)
    assert seed is not None
    assert problem.certify(seed).cost >= exact - 1e-9
    r = estimate("optimal", problem, planner="bitstar", budget=Budget(time_s=30, iterations=2000),
                 seed=1, seed_path=True, refine=0.5)
    assert r.certified
    assert exact - 1e-9 <= r.escape_energy <= 1.05 * exact
    refined = refine_bottleneck(problem, r.path, 5.0, seed=0, iterations=300)
    cert = problem.certify(refined.path)
    assert cert.valid
    assert exact - 1e-9 <= cert.cost <= r.escape_energy + 1e-12


def test_every_polyline_backend_takes_it():
    from sfx.collision.world import CollisionWorld

    model = SpringPoint()
    rows = cup_capsules()
    x = np.random.default_rng(0).uniform(-0.3, 0.4, size=(300, 3))
    exact = make_collision(model, rows, "capsules").in_collision(x)
    with CollisionWorld() as world:
        shapes = [Capsule(r, float(np.linalg.norm(b - a)),
                          pose=Pose(tuple(0.5 * (a + b)), _z_to(b - a))) for a, b, r in rows]
        world.add_obstacle(shapes, name="cup")
        bullet = make_collision(model, world, "pybullet").in_collision(x)
        from_world = make_collision(model, world, "capsules").in_collision(x)
    np.testing.assert_array_equal(from_world, exact)
    # pybullet counts contact as collision, the exact test does not: they agree off contact
    d = np.min([segment_distance(x, x, a, b) for a, b, _ in rows], axis=0)
    away = np.abs(d - R) > 1e-3
    assert exact.any()
    assert (~exact).any()
    np.testing.assert_array_equal(bullet[away], exact[away])


def _z_to(d):
    from sfx.objects.quaternion import quat_from_z_to

    return quat_from_z_to(d)
