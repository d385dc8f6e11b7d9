"""Small cages whose escape energy is known in closed form (tests and benchmarks).

- :func:`ball_in_cup`: a rigid ball (SE(3), 6 DoF) resting on the floor of an open box;
  it escapes over a wall: e = m g (h_wall + r - z_0).
- :func:`strap_on_rod`: an open elastic strap, one free point between two fixed ends
  (3 DoF), hooked under a horizontal rod; it escapes around the rod's end:
  e = 2 * 1/2 k (sqrt(a^2 + y*^2) - L)^2 with y* the offset at which both segments
  just clear the rod's end cap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sfx.collision import make_collision
from sfx.collision.capsules import CapsuleWorld
from sfx.collision.world import CollisionWorld
from sfx.geometry import Box, Capsule, Pose, Sphere
from sfx.objects import Band, RigidBody
from sfx.problem import EscapeProblem, GoalRegion, default_resolution


@dataclass(frozen=True)
class Toy:
    problem: EscapeProblem
    world: CollisionWorld
    escape_energy: float

    def close(self) -> None:
        self.world.close()


def ball_in_cup(radius: float = 0.03, wall: float = 0.1, half_width: float = 0.15,
                thickness: float = 0.02, mass: float = 1.0, g: float = 1.0) -> Toy:
    """A ball in an open box-shaped cup with its floor top at z = 0."""
    t = 0.5 * thickness
    w = half_width
    world = CollisionWorld()
    shapes = [Box((w + t, w + t, t), pose=Pose((0, 0, -t)))]
    for sx, sy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        he = (t, w + t, 0.5 * wall) if sx else (w + t, t, 0.5 * wall)
        shapes.append(Box(he, pose=Pose((sx * w, sy * w, 0.5 * wall))))
    world.add_obstacle(shapes, name="cup")
    model = RigidBody(shapes=(Sphere(radius),), mass=mass, g=g)
    z0 = radius + 1e-3
    bottom = world.obstacle_aabb()[0][2]
    problem = EscapeProblem(
        model=model,
        collision=make_collision(model, world),
        low=np.array([-0.4, -0.4, -0.5]),
        high=np.array([0.4, 0.4, 0.4]),
        start=np.array([0.0, 0.0, z0, 0, 0, 0, 1]),
        goal=GoalRegion(low=(-0.1, -0.1, -0.48), high=(0.1, 0.1, -0.38)),
        resolution=default_resolution(min(thickness, 2 * radius)),
        name="ball_in_cup",
        require_goal_below=bottom,
    )
    return Toy(problem, world, mass * g * (wall + radius - z0))


def strap_on_rod(k: float = 10.0, half_span: float = 0.3, rest: float = 0.25,
                 rod_half_length: float = 0.15, rod_radius: float = 0.05,
                 backend: str = "analytic") -> Toy:
    """A strap from (-a, 0, 0) to (a, 0, 0) through one free point hooked under a rod.

    The rod is a capsule along y through the origin. The free point starts below it,
    stretched (E_0 > 0), and the goal is above it with E <= E_0. ``backend``: the exact
    analytic capsule test (:class:`sfx.collision.capsules.CapsuleWorld`) or ``"pybullet"``.
    """
    a, y_end, rp = half_span, rod_half_length, rod_radius
    start = np.array([0.0, 0.0, -(rp + 0.03)])
    e0 = k * (math.hypot(a, start[2]) - rest) ** 2
    model = Band(n_points=1, stiffness=k, rest_lengths=rest, closed=False,
                 fixed_start=(-a, 0.0, 0.0), fixed_end=(a, 0.0, 0.0), goal_energy=e0)
    if backend == "analytic":
        world = CapsuleWorld([((0.0, -y_end, 0.0), (0.0, y_end, 0.0), rp)], model)
        collision = world
    elif backend == "pybullet":
        world = CollisionWorld()
        axis_y = (-math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5))  # capsule z axis onto y
        world.add_obstacle([Capsule(rp, 2 * y_end, pose=Pose((0, 0, 0), axis_y))], name="rod")
        collision = make_collision(model, world)
    else:
        raise ValueError(f"backend = {backend!r}: 'analytic' or 'pybullet'")
    # the free point at z = 0 beyond the cap: both segments clear the cap's sphere when
    # y = y_end + c with c = rp * sqrt(1 + y^2 / a^2) (fixed point, converges fast)
    c = rp
    for _ in range(50):
        c = rp * math.sqrt(1.0 + ((y_end + c) / a) ** 2)
    y_star = y_end + c
    stretch = math.sqrt(a * a + y_star * y_star) - rest
    problem = EscapeProblem(
        model=model,
        collision=collision,
        low=np.array([-0.01, -0.02, -0.15]),
        high=np.array([0.01, 0.3, 0.15]),
        start=start,
        goal=GoalRegion(low=(-0.001, -0.01, rp + 0.005), high=(0.001, 0.01, rp + 0.02)),
        resolution=default_resolution(2 * rp, fraction=0.05),
        name="strap_on_rod",
    )
    return Toy(problem, world, k * stretch * stretch - e0)
