"""Lower the bottleneck of a found escape path by local moves (path refinement).

A planner's escape path in a high-dimensional space (a band of 9 points has 27 DoF) is
far from optimal where it matters: at its bottleneck, the highest-energy state. Any
collision-free path from x_init to the goal gives an upper bound on the escape energy,
so a path can be improved locally and the improvement kept only if it stays valid:

1. densify the path (waypoints at most ``spacing`` apart, object displacement);
2. repeatedly take the bottleneck (the waypoint or edge of highest energy) and propose
   a new position for that waypoint: a step down the energy gradient (models in R^n:
   bands, point masses) or a random perturbation of adaptive size (every model, through
   its :meth:`~sfx.objects.ObjectModel.perturb`: SE(3) bases perturb position and
   orientation, joints their angles);
3. accept the move only if the new state is valid and both new edges are collision-free
   at the certificate's resolution with their maximum energy below the old bottleneck
   (refined paths hug obstacles: checks at the planner's coarser resolution would let
   edges graze them between checked states).

The bottleneck never rises, the path stays connected, its ends are fixed, and the result
is certified (dense re-check) like any planner path. Deterministic for a seed and an
iteration budget.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from sfx.problem import EscapeProblem

WINDOWS = (0, 1, 3, 8, 20)
"""Half-widths of the windows of waypoints moved together (Euclidean models)."""


@dataclass
class Refined:
    path: np.ndarray
    bottleneck: float
    """max energy along the path (J, absolute), at the checking resolution."""
    proposals: int
    accepted: int
    wall_time_s: float
    trace: list[tuple[float, float]] = field(default_factory=list)
    """Rows ``(time_s, bottleneck - E(x_init))`` as accepted moves lowered it (every move
    is checked at the certificate's resolution)."""


def densify(problem: EscapeProblem, path: np.ndarray, spacing: float) -> np.ndarray:
    """Insert interpolated states so that consecutive states move the object <= spacing."""
    m = problem.model
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(1, math.ceil(m.displacement(a, b) / spacing))
        out.extend(m.interpolate(a, b, np.arange(1, n + 1) / n))
    return np.asarray(out)


def perturb(problem: EscapeProblem, x: np.ndarray, sigma: float,
            rng: np.random.Generator) -> np.ndarray:
    """A random move of about ``sigma`` (m) of the object's points from ``x``
    (:meth:`sfx.objects.ObjectModel.perturb`)."""
    return problem.model.perturb(x, sigma, rng)


def _gradient_step(problem: EscapeProblem, x: np.ndarray, sigma: float) -> np.ndarray | None:
    """A step of length ``sigma`` (largest point move) down the energy gradient."""
    m = problem.model
    h = 1e-6
    eye = np.eye(len(x)) * h
    e = m.energy(np.concatenate([x + eye, x - eye]))
    g = (e[: len(x)] - e[len(x):]) / (2 * h)
    per_point = m.displacement(np.zeros_like(g), g)  # the largest point move of a step g
    if not per_point > 0:
        return None
    return x - sigma * g / per_point


def refine_bottleneck(
    problem: EscapeProblem,
    path: np.ndarray,
    time_s: float,
    seed: int = 0,
    iterations: int | None = None,
    spacing: float | None = None,
) -> Refined:
    """Lower the maximum energy along ``path`` by local moves for ``time_s`` seconds
    (or ``iterations`` proposals, which makes the result deterministic)."""
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    res = problem.resolution
    spacing = spacing or 10.0 * res
    p = list(densify(problem, np.asarray(path, float), spacing))
    energy = problem.model.energy
    e = [float(energy(x)) for x in p]
    em = [problem.edge(p[i], p[i + 1], dense=True)[1] for i in range(len(p) - 1)]
    euclid = not problem.model.space.se3  # gradient steps and windows in R^n
    sigma = 2.0 * res
    proposals = accepted = 0
    trace: list[tuple[float, float]] = []
    last = max(max(e), max(em)) if em else max(e)
    while True:
        if iterations is not None:
            if proposals >= iterations:
                break
        elif time.perf_counter() - t0 >= time_s:
            break
        ev, emv = np.asarray(e), np.asarray(em)
        iw, ie = int(np.argmax(ev[1:-1])) + 1 if len(p) > 2 else 0, int(np.argmax(emv))
        if len(p) <= 2:
            break
        if emv[ie] > ev[iw]:
            cands = [j for j in (ie, ie + 1) if 0 < j < len(p) - 1]
            if not cands:  # the bottleneck edge joins the fixed ends: split it
                mid = problem.model.interpolate(p[ie], p[ie + 1], np.array([0.5]))[0]
                p.insert(ie + 1, mid)
                e.insert(ie + 1, float(energy(mid)))
                em[ie:ie + 1] = [problem.edge(p[ie], mid, dense=True)[1],
                                  problem.edge(mid, p[ie + 2], dense=True)[1]]
                continue
            i = cands[int(rng.integers(len(cands)))]
            bottleneck = float(emv[ie])
        else:
            i, bottleneck = iw, float(ev[iw])
        proposals += 1
        x = p[i]
        y = _gradient_step(problem, x, sigma) if euclid and rng.random() < 0.5 else None
        if y is None:
            y = perturb(problem, x, sigma, rng)
        # Euclidean models move a window of neighbours with the bottleneck (tapered)
        w = int(rng.choice(WINDOWS)) if euclid else 0
        lo, hi = max(1, i - w), min(len(p) - 2, i + w)
        idx = range(lo, hi + 1)
        delta = y - x
        new = {k: p[k] + math.cos(0.5 * math.pi * (k - i) / (w + 1)) ** 2 * delta for k in idx}
        if not euclid:  # a plateau (neighbours at the bottleneck, e.g. a rigid body carried
            # level): no single waypoint can go below it, so the tied ones move together
            while hi + 1 < len(p) - 1 and e[hi + 1] >= bottleneck:
                hi += 1
                new[hi] = perturb(problem, p[hi], sigma, rng)
        new_e = {k: float(energy(v)) for k, v in new.items()}
        ok = all(v < bottleneck for v in new_e.values()) and all(
            problem.valid_one(v) for v in new.values())
        new_em: dict[int, float] = {}
        if ok:
            for j in range(lo - 1, hi + 1):
                a, b = new.get(j, p[j]), new.get(j + 1, p[j + 1])
                good, emax = problem.edge(a, b, bottleneck - problem.e_start, dense=True)
                if not (good and emax < bottleneck):
                    ok = False
                    break
                new_em[j] = emax
        if not ok:
            sigma = max(sigma * 0.95, res / 50.0)
            continue
        accepted += 1
        sigma = min(sigma * 1.5, 20.0 * res)
        for k, v in new.items():
            p[k], e[k] = v, new_e[k]
        for j, v in new_em.items():
            em[j] = v
        bott = max(max(e), max(em))
        if bott < last - 1e-9 * abs(last):
            last = bott
            trace.append((time.perf_counter() - t0, bott - problem.e_start))
        # keep neighbours close: split edges that grew beyond twice the spacing
        for j in range(hi, lo - 2, -1):
            a, b = p[j], p[j + 1]
            if problem.model.displacement(a, b) > 2.0 * spacing:
                mid = problem.model.interpolate(a, b, np.array([0.5]))[0]
                p.insert(j + 1, mid)
                e.insert(j + 1, float(energy(mid)))
                em[j:j + 1] = [problem.edge(a, mid, dense=True)[1],
                                 problem.edge(mid, b, dense=True)[1]]
    bott = max(max(e), max(em)) if em else max(e)
    return Refined(np.asarray(p), float(bott), proposals, accepted, time.perf_counter() - t0,
                   trace)
