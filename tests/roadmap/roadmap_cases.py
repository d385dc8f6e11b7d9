"""Problems of every kernel kind the roadmap meets, and states to test them on (shared
by the roadmap's tests; ``conftest.py`` makes the problems a fixture)."""

import math

import numpy as np

from sfx.config import compose
from sfx.roadmap.cspace import compiled_space, perturb, rng_state, sample_uniform
from sfx.scenarios import load_scene
from sfx.scenarios.ellipses import make_problem
from sfx.scenarios.toys import ball_in_cup, strap_on_rod

KINDS = ("ellipses", "hook", "fish", "band", "mask", "cup", "strap")
"""A planar point (ellipses), a rigid capsule ring (hook), a capsule chain (fish), a
closed band against a frustum (band), an open strap among capsules (mask), a rigid ball
among boxes (cup), an open one-point strap (strap)."""


def scene_of(name: str, frame):
    return load_scene(compose([f"scenario={name}"]).scenario, frame)


def make_problems():
    """One problem of each kind of :data:`KINDS`, and a function closing their scenes."""
    scenes = [scene_of("hook", "B"), scene_of("fish", "D"), scene_of("band", "n5"),
              scene_of("mask", 43)]
    toys = [ball_in_cup(), strap_on_rod()]
    out = {"ellipses": make_problem(), "hook": scenes[0].problem, "fish": scenes[1].problem,
           "band": scenes[2].problem, "mask": scenes[3].problem, "cup": toys[0].problem,
           "strap": toys[1].problem}

    def close():
        for s in [*scenes, *toys]:
            s.close()

    return out, close


def states(problem, n: int, seed: int = 0) -> np.ndarray:
    """``n`` states: half uniform in the bounds, half moved about the start by the
    roadmap's own perturbation (both collision answers occur)."""
    rng = np.random.default_rng(seed)
    cs = compiled_space(problem.model, problem.low, problem.high)
    st = rng_state(seed)
    x = np.empty((n, cs.dim))
    for i in range(n // 2):
        sample_uniform(x[i], st, cs.ci, cs.lo, cs.hi, cs.bounded, math.inf)
    reach = 0.25 * float(np.mean(problem.high - problem.low))
    start = np.array(problem.start, dtype=float)
    for i in range(n // 2, n):
        sigma = reach * float(rng.uniform(0.01, 1.0))
        while not perturb(x[i], start, sigma, float(rng.random()), st, cs.ci, cs.cf,
                          cs.jw, cs.lo, cs.hi, cs.bounded):
            sigma *= 0.7
    return x
