"""Seed paths: simple escape motions that give a planner a first certified bound.

In high dimensions (a band of 9 points: 27 DoF) a sampling planner may find no path at
all within its budget, although escaping is easy for a person: stretch the band, lift it
over the end, let go. The seeds here are such motions, built from the model's own
interpolation and checked like any path (dense certificate); a seed that collides is
dropped. They are a starting bound only: the planner (with sublevel pruning) and the
refinement (:mod:`sfx.refine`) then lower it.

* every model: the straight edge from x_init to goal states;
* the model's own motions (:meth:`sfx.objects.ObjectModel.seed_paths`): rigid bodies,
  chains and point masses lift straight up to the top of the bounds, move across above
  the goal and come down into it; closed bands scale about their centroid by 1.25-3x,
  are carried to the goal box and shrink into a goal state.
"""

from __future__ import annotations

import numpy as np

from sfx.objects.band import SCALES
from sfx.problem import EscapeProblem

__all__ = ["SCALES", "best_seed", "candidates"]


def _goal_states(problem: EscapeProblem, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    out = []
    for _ in range(50 * n):
        g = problem.model.sample_goal(rng, np.asarray(problem.goal.low),
                                      np.asarray(problem.goal.high))
        if problem.valid_one(g):
            out.append(g)
            if len(out) == n:
                break
    return out


def candidates(problem: EscapeProblem, rng: np.random.Generator, n_goals: int = 4):
    """Candidate seed paths (arrays of waypoints), not yet checked: to each goal state the
    straight edge, then the model's own escape motions (:meth:`ObjectModel.seed_paths`)."""
    m, x0 = problem.model, problem.start
    for g in _goal_states(problem, rng, n_goals):
        yield np.stack([x0, g])
        yield from m.seed_paths(x0, g, problem.low, problem.high)


def best_seed(problem: EscapeProblem, seed: int = 0, n_goals: int = 4) -> np.ndarray | None:
    """The candidate seed path with the lowest certified cost, or None if none is valid."""
    rng = np.random.default_rng(seed)
    best, best_cost = None, np.inf
    seen: set[bytes] = set()
    for path in candidates(problem, rng, n_goals):
        key = np.ascontiguousarray(path, dtype=float).tobytes()
        if key in seen or not problem.in_bounds(path).all():
            continue  # a model's motions that ignore the goal state come once per goal
        seen.add(key)
        cert = problem.certify(path)
        if cert.valid and cert.cost < best_cost:
            best, best_cost = path, cert.cost
    return best
