"""The frozen-shape seed motion: a deformable object's shape at x_init held and its rigid
motion planned by the compiled roadmap (:func:`frozen_escapes`), one of the scenarios'
scripted escapes (``EscapeProblem.seed_motions``, evaluated by :mod:`sfx.seeds`).

Its own module because it runs the roadmap estimator, which itself starts from
:func:`sfx.seeds.best_seed`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator

import numpy as np

from sfx.objects.quaternion import quat_rotate
from sfx.problem import EscapeProblem

__all__ = ["FROZEN_SAMPLES", "FROZEN_SEEDS", "FROZEN_TURN_DEG", "frozen_escapes"]

log = logging.getLogger(__name__)

FROZEN_SAMPLES = 80_000
"""Samples of each rigid-body roadmap behind :func:`frozen_escapes` (the compiled roadmap
in SE(3), 6 DoF instead of the fish's 15: 3.5-4.7 s per seed on the fish, mapping back
and certificate included)."""
FROZEN_SEEDS = (0, 1)
"""The roadmap seeds of :func:`frozen_escapes`, fixed: a run's seed does not change its
seed paths. Measured on the fish (certified cost, J, seeds 0 / 1; 80 000 samples): frame
16 (B) 0.0017 / 0.0010, 20: 0.0084 / 0.033, 24: 0.50 / 0.030, 28: 0.0019 / 0.0018; at
60 000 samples 24 gave 0.55 / 0.071, at 40 000 0.70 / 0.25: one seed alone is noise in
the narrow way round the hand."""
FROZEN_TURN_DEG = 0.25
"""Largest turn (degrees) of one edge of a frozen-shape path once mapped back: the chain
interpolates its base linearly, the rigid body its centre of mass, and the two sweeps
differ by about |offset| theta^2 / 8 (2e-7 m at this step, 1e-5 m at 2 degrees, enough to
touch an obstacle the rigid path grazes)."""


def frozen_escapes(problem: EscapeProblem, samples: int = FROZEN_SAMPLES,
                   seeds: tuple[int, ...] = FROZEN_SEEDS,
                   name: str = "frozen shape") -> Iterator[tuple[str, np.ndarray]]:
    """The object's shape at x_init frozen, its rigid motion planned in SE(3).

    For models with :meth:`~sfx.objects.Chain.frozen` (chains with a free base: the fish)
    in a problem whose goal lies below the obstacles (``require_goal_below``). The rigid
    body (the links' capsules, the chain's mass at its centre of mass) gets the compiled
    bottleneck roadmap (:mod:`sfx.roadmap`, ``samples`` samples, once per seed of
    ``seeds``: deterministic) in the same world, with bounds that keep the chain's base
    in the problem's and a goal where the whole body is below the obstacles; its energy is the chain's less the
    constant elastic energy of the held joints, so the cost is the same. The path is
    mapped back with the joints held (:meth:`~sfx.objects.Chain.unfreeze`; edges split to
    at most :data:`FROZEN_TURN_DEG`), carried straight into the goal slab and brought to
    rest. A high-dimensional search from such a path only has to lower what bending adds:
    on fish frame B it finds a way round the hand that the fish's 15-DoF searches missed
    (0.0010 J against their 0.119 J).

    Yields nothing (logged) where the model has no frozen shape, the collision test has
    no compiled rigid kernel for the world, or the roadmap finds no path.
    """
    from sfx.collision.base import UnsupportedBackend
    from sfx.collision.primitives import PrimitiveRigidCollision
    from sfx.estimators.base import Budget
    from sfx.estimators.roadmap import RoadmapEstimator
    from sfx.objects.quaternion import quat_angle
    from sfx.problem import GoalRegion
    from sfx.roadmap.estimator import run_roadmap

    m, x0 = problem.model, problem.start
    world = getattr(problem.collision, "world", None)
    bottom = problem.require_goal_below
    if not hasattr(m, "frozen") or world is None or bottom is None or samples <= 0:
        return
    body, offset = m.frozen(x0)
    try:
        collision = PrimitiveRigidCollision(world, body)
    except (UnsupportedBackend, TypeError) as err:
        log.info("%s: %s: no compiled rigid test (%s)", problem.name, name, err)
        return
    r = float(np.linalg.norm(offset))
    low, high = problem.low[:3] + r, problem.high[:3] - r  # the base stays in the bounds
    top = bottom - body.radius - 1e-3  # the whole body below the obstacles
    low[2] = min(low[2], top - 0.05)
    glo, ghi = np.asarray(problem.goal.low, float), np.asarray(problem.goal.high, float)
    if glo.shape != (3,) or not (np.all(low < high) and low[2] < top):
        return
    start = np.r_[x0[:3] - quat_rotate(x0[3:7], offset), x0[3:7]]  # the body's centre of mass
    rigid = EscapeProblem(
        model=body, collision=collision, low=low, high=high, start=start,
        goal=GoalRegion(low=tuple(low), high=(high[0], high[1], top)),
        resolution=problem.resolution, name=f"{problem.name} ({name})")
    if not rigid.valid_one(rigid.start):
        return
    for seed in seeds:
        run = run_roadmap(rigid, RoadmapEstimator(), seed=seed, budget=Budget(
            time_s=30.0 * (1 + samples / 1e4), iterations=samples))
        if run.result.path is None:
            log.info("%s: %s: no rigid path in %d samples (seed %d)", problem.name, name,
                     samples, seed)
            continue
        path = run.result.path
        poses = [path[:1]]
        for a, b in zip(path[:-1], path[1:], strict=True):
            turn = float(quat_angle(a[3:7], b[3:7]))
            k = max(1, math.ceil(turn / math.radians(FROZEN_TURN_DEG)))
            poses.append(body.interpolate(a, b, np.linspace(0.0, 1.0, k + 1)[1:]))
        states = m.unfreeze(x0, offset, np.concatenate(poses))
        c = states[-1].copy()
        c[2] = 0.5 * (glo[2] + ghi[2])  # straight down (or up) below the obstacles
        g = c.copy()
        g[7:] = 0.0  # at rest
        yield (f"{name}, rigid roadmap of {samples} samples (seed {seed})",
               np.concatenate([states, c[None], g[None]]))
