"""Validity checks per second through OMPL, with sfx's collision tests and with baselines.

Each measure drives OMPL itself: ``SpaceInformation.isValid`` on states drawn by OMPL's
uniform sampler (one Python crossing per check, as a planner makes them), and
``SpaceInformation.checkMotion`` on short random edges (states checked per second,
counted by the collision test). The same states are used for every backend of a
scenario, so the ratios compare equal work.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
from ompl import base as ob
from ompl import util as ou

from sfx.collision import make_collision
from sfx.planning import Counters, MotionValidator, StateIO, ValidityChecker, make_space
from sfx.problem import EscapeProblem


def _space_information(problem: EscapeProblem):
    io = StateIO(problem.model.space)
    space = make_space(problem)
    si = ob.SpaceInformation(space)
    c = Counters()
    si.setStateValidityChecker(ValidityChecker(si, problem, io, c))
    si.setMotionValidator(MotionValidator(si, problem, io, c))
    si.setup()
    return si, io


def sample_states(problem: EscapeProblem, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``n`` uniform states and ``n`` edge ends near them (OMPL's sampler, seeded), as arrays.

    The edge ends lie ``10 x`` the motion-checking resolution away (in the space's metric)."""
    ou.RNG.setSeed(seed + 1)
    si, io = _space_information(problem)
    sampler = si.allocStateSampler()
    s, t = si.allocState(), si.allocState()
    xs, ys = [], []
    d = 10.0 * problem.resolution
    for _ in range(n):
        sampler.sampleUniform(s)
        sampler.sampleUniformNear(t, s, d)
        xs.append(io.read(s))
        ys.append(io.read(t))
    return np.array(xs), np.array(ys)


def measure(problem: EscapeProblem, xs: np.ndarray, ys: np.ndarray,
            min_time_s: float = 1.0) -> dict:
    """Checks per second of ``problem``'s collision test through OMPL on the given states."""
    si, io = _space_information(problem)
    states = []
    for x in xs:
        s = si.allocState()
        io.write(s, x)
        states.append(s)
    ends = []
    for y in ys:
        s = si.allocState()
        io.write(s, y)
        ends.append(s)

    def rate(fn: Callable[[int], None], n: int) -> float:
        fn(min(n, 50))  # warm up (compiled kernels, caches)
        reps, t0 = 0, time.perf_counter()
        while True:
            fn(n)
            reps += 1
            dt = time.perf_counter() - t0
            if dt >= min_time_s:
                return reps * n / dt

    n = len(states)
    valid = si.isValid
    valid_rate = rate(lambda k: [valid(states[i]) for i in range(k)], n)
    frac = sum(valid(s) for s in states) / n
    check = si.checkMotion
    m = min(n, 2000)
    q0 = problem.collision.n_queries
    t0 = time.perf_counter()
    for i in range(m):
        check(states[i], ends[i])
    dt = time.perf_counter() - t0
    edge_states = problem.collision.n_queries - q0
    return {"isvalid_per_s": valid_rate, "valid_fraction": frac,
            "edge_states_per_s": edge_states / dt if dt > 0 else math.nan,
            "states_per_edge": edge_states / m}


def with_collision(problem: EscapeProblem, collision) -> EscapeProblem:
    """A copy of ``problem`` with another collision test (same bounds, start and goal)."""
    from copy import copy

    p = copy(problem)
    p.collision = collision
    return p


def with_backend(problem: EscapeProblem, world, backend: str) -> EscapeProblem:
    """A copy of ``problem`` whose collision test is :func:`sfx.collision.make_collision`'s ``backend``."""
    return with_collision(problem, make_collision(problem.model, world, backend))
