"""Seed paths: escape motions that give an estimator a first certified bound.

In high dimensions (a band of 9 points: 27 DoF) a sampling planner may find no path at
all within its budget, although escaping is easy for a person: stretch the band, lift it
over the end, let go. The seeds here are such motions. Every one is checked like any
path (the dense certificate of Eq. 4); a seed that collides is dropped, with its reason
logged. They are a starting bound only: the planner (with sublevel pruning) and the
refinement (:mod:`sfx.refine`) then lower it.

Four sources (:func:`named_candidates`):

* the scenario's scripted escape paths, where it has some (``EscapeProblem.seed_paths``,
  unchecked waypoints: a ring threaded on a hook does not come off by a generic motion);
* every model: the straight edge from x_init to goal states;
* the model's own motions (:meth:`sfx.objects.ObjectModel.seed_paths`, which see no
  obstacles): rigid bodies, chains and point masses lift straight up towards the top of
  the bounds, move across above the goal and come down into it; closed bands scale about
  their centroid by 1.25-3x, are carried to the goal box and shrink into a goal state;
* the scenario's scripted escapes (``EscapeProblem.seed_motions``), which know the
  fixture: the fish lifted by the least height that clears its way and slid off the
  shovel or the table (:func:`slide_escapes`), the strap pulled off the ear
  (:func:`sfx.scenarios.mask.removal_paths`), the band rolled over the rim of the wrist
  (:func:`sfx.scenarios.band.rolloff_paths`), the fish's shape frozen and moved as a
  rigid body by the compiled roadmap (:func:`sfx.frozen.frozen_escapes`). A scripted
  motion repairs itself where it can (a slide is lifted until it clears the hand) and
  otherwise yields nothing, with a logged reason.

:func:`evaluate` certifies them all and keeps the names, so that a result can say which
motion gave its bound; :func:`best_seed` returns the lowest certified path.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from sfx.objects.band import SCALES
from sfx.problem import Certificate, EscapeProblem

__all__ = ["SCALES", "ZERO_J", "SeedOutcome", "SeedSearch", "best_seed",
           "candidates", "evaluate", "named_candidates", "slide_escapes"]

log = logging.getLogger(__name__)

ZERO_J = 1e-12
"""A certified cost at most this (J) is 0 up to rounding: nothing can be lower."""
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


def named_candidates(problem: EscapeProblem, rng: np.random.Generator,
                     n_goals: int = 4) -> Iterator[tuple[str, np.ndarray]]:
    """Candidate seed paths ``(name, waypoints)``, not yet checked: the scenario's scripted
    escape paths (``problem.seed_paths``), to each goal state the
    straight edge and the model's own escape motions, then the scenario's scripted
    escapes (``problem.seed_motions``)."""
    m, x0 = problem.model, problem.start
    for k, path in enumerate(problem.seed_paths):
        yield f"scripted escape {k}", np.asarray(path, dtype=float)
    for k, g in enumerate(_goal_states(problem, rng, n_goals)):
        yield f"straight to goal state {k}", np.stack([x0, g])
        for j, path in enumerate(m.seed_paths(x0, g, problem.low, problem.high)):
            yield f"model motion {j} to goal state {k}", path
    for motion in problem.seed_motions:
        yield from motion(problem)


def candidates(problem: EscapeProblem, rng: np.random.Generator, n_goals: int = 4):
    """The paths of :func:`named_candidates` (without their names)."""
    for _, path in named_candidates(problem, rng, n_goals):
        yield path


@dataclass(frozen=True)
class SeedOutcome:
    """One candidate's certificate: its name, C(sigma) (J; inf if it failed) and why."""

    name: str
    cost: float
    note: str = ""


@dataclass
class SeedSearch:
    """What :func:`evaluate` found: the best certified path, its name, cost (J) and
    certificate, every candidate's outcome and the wall time spent (s)."""

    path: np.ndarray | None
    name: str
    cost: float
    outcomes: list[SeedOutcome]
    wall_time_s: float
    certificate: Certificate | None = None

    @property
    def note(self) -> str:
        """``"<name>: C = <cost> J"``, or "" without a certified seed."""
        return f"{self.name}: C = {self.cost:.6g} J" if self.path is not None else ""


def evaluate(problem: EscapeProblem, seed: int = 0, n_goals: int = 4) -> SeedSearch:
    """Certify every candidate (Eq. 4, dense); keep the lowest. Deterministic for a seed.

    A zero-cost path (at most :data:`ZERO_J`, rounding) cannot be beaten (C(sigma) >= 0
    for every path): the search stops there.
    """
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    best, best_name, best_cost, best_cert = None, "", math.inf, None
    outcomes = []
    for name, path in named_candidates(problem, rng, n_goals):
        path = np.asarray(path, float)
        if not problem.in_bounds(path).all():
            outcomes.append(SeedOutcome(name, math.inf, "leaves the C-space bounds"))
            continue
        cert = problem.certify(path)
        outcomes.append(SeedOutcome(name, cert.cost if cert.valid else math.inf, cert.failure))
        if cert.valid and cert.cost < best_cost:
            best, best_name, best_cost, best_cert = path, name, cert.cost, cert
            if best_cost <= ZERO_J:
                break
    log.debug("%s: seeds %s", problem.name,
              "; ".join(f"{o.name}: {o.cost:.4g} {o.note}" for o in outcomes))
    return SeedSearch(best, best_name, best_cost, outcomes, time.perf_counter() - t0,
                      best_cert)


def best_seed(problem: EscapeProblem, seed: int = 0, n_goals: int = 4) -> np.ndarray | None:
    """The candidate seed path with the lowest certified cost, or None if none is valid."""
    return evaluate(problem, seed, n_goals).path


# ----------------------------------------------------------------------------- slides


def _path_free(problem: EscapeProblem, path: np.ndarray, dense: bool) -> bool:
    """Every waypoint valid and every edge collision-free (checking or certificate
    resolution); edges are checked in order and the first failure ends the check."""
    if not problem.valid(path).all():
        return False
    return all(problem.edge(a, b, dense=dense)[0] for a, b in zip(path[:-1], path[1:],
                                                                    strict=True))


def slide_escapes(problem: EscapeProblem, directions: int = 8, bisections: int = 12,
                  shifts: tuple[float, ...] = (0.01, 0.02, 0.04, 0.08),
                  name: str = "slide") -> Iterator[tuple[str, np.ndarray]]:
    """Lift, slide and drop: for models with a leading SE(3) block (rigid bodies, chains).

    For each of ``directions`` horizontal directions u the object is lifted straight up
    by h, slid along u as far as the bounds allow (shape and orientation kept: the energy
    stays E(x_init) + m g h), lowered into the goal's height and brought to rest there
    (the goal state of :meth:`~sfx.objects.ObjectModel.sample_goal` at that position, with
    the slide's orientation). The least lift h that clears the way is found by bisection
    (``bisections`` halvings of the range up to the top of the bounds, at the checking
    resolution), then raised in 0.5 mm steps (doubling) until the path passes the
    certificate's resolution too. h = 0 when nothing is in the way (the fish sliding
    along its spine off the table: C(sigma) = 0).

    Where something hangs over the object (the hand's palm over the fish) the lift is
    repaired: the object first moves sideways at its own height by the least of
    ``shifts`` (m), in one of the ``directions``, from which the lift to the top of the
    bounds is free. A direction blocked even so yields nothing (logged). The cost of a
    rigid move is m g h; :mod:`sfx.seeds` certifies every path.
    """
    m = problem.model
    space = m.space
    if not space.se3 or space.workspace_dim != 3:
        return
    x0 = problem.start
    lo, hi = problem.low[:3], problem.high[:3]  # the position's bounds lead (CSpace.bounded)
    glo, ghi = np.asarray(problem.goal.low, float), np.asarray(problem.goal.high, float)
    if glo.shape != (3,):
        return
    up = space.up
    flat = [i for i in range(3) if i != up]
    box_lo, box_hi = np.maximum(lo, glo), np.minimum(hi, ghi)  # where the slide may end
    z_goal = 0.5 * (glo[up] + ghi[up])
    h_max = hi[up] - x0[up] - 1e-6
    quat = space.quaternion
    unit = []
    for k in range(directions):
        u = np.zeros(3)
        phi = 2.0 * math.pi * k / directions
        u[flat[0]], u[flat[1]] = math.cos(phi), math.sin(phi)
        unit.append((math.degrees(phi), u))

    def reach(p: np.ndarray, u: np.ndarray) -> float:
        """The longest slide from ``p`` along u that keeps the anchor in the goal's
        footprint (m)."""
        out = [((box_hi[i] - 1e-4 if u[i] > 0 else box_lo[i] + 1e-4) - p[i]) / u[i]
               for i in flat if abs(u[i]) > 1e-12]
        return min(out) if out else 0.0

    def path_at(h: float, prefix: list[np.ndarray], u: np.ndarray) -> np.ndarray:
        x1 = prefix[-1]
        a = x1.copy()
        a[up] += h
        b = a.copy()
        b[:3] += reach(x1, u) * u
        c = b.copy()
        c[up] = z_goal
        g = m.sample_goal(np.random.default_rng(0), c[:3], c[:3])  # at rest, at c
        if quat is not None:
            g[quat] = c[quat]
        return np.stack([*prefix, a, b, c, g])

    def lift_free(x1: np.ndarray) -> bool:
        top = x1.copy()
        top[up] = x0[up] + h_max
        return bool(problem.valid_one(x1) and problem.edge(x1, top)[0])

    prefixes: list[tuple[str, list[np.ndarray]]] = [("", [x0])]
    if not lift_free(x0):  # something over the object: move out from under it first
        for s in shifts:
            for deg, v in unit:
                x1 = x0.copy()
                x1[:3] += s * v
                if problem.in_bounds_one(x1) and problem.edge(x0, x1)[0] and lift_free(x1):
                    prefixes.append((f" after {1000 * s:.0f} mm at {deg:.0f} deg", [x0, x1]))
            if len(prefixes) > 1:
                break
        else:
            log.info("%s: %s: the way up is blocked from the start and from every shift "
                     "up to %g m", problem.name, name, max(shifts))
    for deg, u in unit:
        for shift, prefix in prefixes:
            label = f"{name} {deg:.0f} deg{shift}"
            if not reach(prefix[-1], u) > 0:
                continue
            if _path_free(problem, path_at(0.0, prefix, u), dense=False):
                h = 0.0
            elif h_max > 0 and _path_free(problem, path_at(h_max, prefix, u), dense=False):
                a, b = 0.0, h_max
                for _ in range(bisections):
                    mid = 0.5 * (a + b)
                    free = _path_free(problem, path_at(mid, prefix, u), dense=False)
                    a, b = (a, mid) if free else (mid, b)
                h = b
            else:
                continue
            step = 5e-4
            while not _path_free(problem, path_at(h, prefix, u), dense=True) and h < h_max:
                h = min(h + step, h_max)
                step *= 2.0
            if _path_free(problem, path_at(h, prefix, u), dense=True):
                yield f"{label}, lift {1000 * h:.1f} mm", path_at(h, prefix, u)
                break  # the first shift that works for this direction
        else:
            log.info("%s: %s %.0f deg: blocked at every lift up to the top of the bounds "
                     "(dropped)", problem.name, name, deg)
