"""Lower the bottleneck of a found escape path by local moves (path refinement).

A planner's escape path in a high-dimensional space (a band of 9 points has 27 DoF) is
far from optimal where it matters: at its bottleneck, the highest-energy state. Any
collision-free path from x_init to the goal gives an upper bound on the escape energy
(Eq. 4), so a path can be improved locally and the improvement kept only if it stays
valid:

1. densify the path (waypoints at most ``spacing`` apart, object displacement);
2. repeatedly pick a waypoint at the top of the path (within a small tolerance of the
   bottleneck, the highest-energy state or edge, so that a plateau of equally high
   waypoints is lowered one by one) and propose a move in the model's tangent space
   (position, rotation vector and joints for an SE(3)-based model; the coordinates
   themselves in R^n): a step down the energy gradient, a step down the gradient of a
   random block of coordinates (several joints, or a few band points, at once, the
   others held), or a random perturbation of adaptive size
   (:meth:`~sfx.objects.ObjectModel.perturb`). The move is applied to a window of
   neighbouring waypoints too, tapered;
3. accept it only if the moved waypoint's energy drops, every new state is valid with
   energy below the bottleneck, and every new edge is collision-free at the
   certificate's resolution with its maximum energy at most the bottleneck (refined
   paths hug obstacles: checks at the planner's coarser resolution would let edges graze
   them between checked states). Each kind of move and each window width is proposed in
   proportion to its success so far, and each kind adapts its own step size.

The bottleneck never rises, the path stays connected, its ends are fixed, and the result
is certified (dense re-check) like any planner path. Deterministic for a seed and an
iteration budget.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from sfx import progress
from sfx.problem import EscapeProblem

WINDOWS = (0, 1, 3, 8, 20)
"""Half-widths of the windows of waypoints moved together."""
KINDS = ("gradient", "block", "random")
"""The kinds of move: down the full gradient, down a random block's, a random step."""


def _pick(rng: np.random.Generator, stats: list[list[int]]) -> int:
    """An option drawn in proportion to its success rate so far ((accepted + 1) /
    (proposed + 2), at least a tenth of the best's): moves that work on this path are
    proposed more often, and none is ever dropped."""
    rate = np.array([(a + 1.0) / (p + 2.0) for p, a in stats])
    rate = np.maximum(rate, 0.1 * rate.max())
    return int(rng.choice(len(stats), p=rate / rate.sum()))
PLATEAU = 1e-3
"""Waypoints within this fraction of C(sigma) of the bottleneck count as its top."""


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
    moves: dict[str, list[int]] = field(default_factory=dict)
    """Per kind of move (``gradient``, ``block``, ``random``, and ``window <w>``):
    ``[proposed, accepted]``."""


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


# ----------------------------------------------------------------------------- tangent space


def tangent_dim(problem: EscapeProblem) -> int:
    """Dimension of the model's tangent space (its degrees of freedom)."""
    return int(problem.model.space.n_dof)


def retract(problem: EscapeProblem, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The state reached from ``x`` by the tangent vector ``v``: an SE(3) block moves its
    position by ``v[:3]`` (m) and turns by the rotation vector ``v[3:6]`` (rad, world
    frame, about the block's position); real coordinates add. Bounded coordinates are
    clipped to the problem's bounds."""
    space = problem.model.space
    if space.se3:
        from sfx.objects.quaternion import axis_angle_quat, quat_mul

        y = x.copy()
        y[:3] += v[:3]
        w = v[3:6]
        angle = float(np.linalg.norm(w))
        if angle > 0.0:
            q = quat_mul(axis_angle_quat(w / angle, np.array([angle])), x[3:7][None])[0]
            y[3:7] = q / np.linalg.norm(q)
        y[7:] += v[6:]
    else:
        y = x + v
    idx = problem.model.bounded_indices
    y[idx] = np.clip(y[idx], problem.low, problem.high)
    return y


def log_map(problem: EscapeProblem, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The tangent vector at ``x`` that :func:`retract` maps to ``y`` (inverse, before
    clipping)."""
    if not problem.model.space.se3:
        return np.asarray(y - x, float)
    from sfx.objects.quaternion import quat_mul

    qx = x[3:7] * np.array([-1.0, -1.0, -1.0, 1.0])
    d = quat_mul(y[3:7][None], qx[None])[0]  # y = d x
    if d[3] < 0:
        d = -d
    s = float(np.linalg.norm(d[:3]))
    w = np.zeros(3) if s < 1e-15 else d[:3] / s * 2.0 * math.atan2(s, d[3])
    return np.concatenate([y[:3] - x[:3], w, y[7:] - x[7:]])


def _scales(problem: EscapeProblem, x: np.ndarray, h: float = 1e-4) -> np.ndarray:
    """How far (m) the object's points move per unit of each tangent coordinate."""
    m, n = problem.model, tangent_dim(problem)
    eye = np.eye(n) * h
    return np.array([max(m.displacement(x, retract(problem, x, eye[j])) / h, 1e-9)
                     for j in range(n)])


def _gradient_step(problem: EscapeProblem, x: np.ndarray, sigma: float,
                   block: np.ndarray | None = None) -> np.ndarray | None:
    """A step down the energy gradient (in coordinates scaled to metres of point motion)
    whose largest point move is ``sigma``; only the coordinates in ``block`` move if it
    is given."""
    m, n = problem.model, tangent_dim(problem)
    scale = _scales(problem, x)
    h = 1e-6
    basis = np.eye(n) * (h / scale)[:, None]
    states = np.array([retract(problem, x, s * b) for b in basis for s in (1.0, -1.0)])
    e = m.energy(states).reshape(n, 2)
    g = (e[:, 0] - e[:, 1]) / (2 * h)  # dE per metre of point motion, per coordinate
    if block is not None:
        g = np.where(block, g, 0.0)
    if not np.any(g):
        return None
    v = -g / scale
    d = m.displacement(x, retract(problem, x, v))
    if not d > 0:
        return None
    return retract(problem, x, v * (sigma / d))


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
    e = [float(v) for v in energy(np.asarray(p))]
    em = [problem.edge(p[i], p[i + 1], dense=True)[1] for i in range(len(p) - 1)]
    n_tan = tangent_dim(problem)
    sigmas = dict.fromkeys(KINDS, 2.0 * res)  # each kind of move adapts its own size
    proposals = accepted = 0
    trace: list[tuple[float, float]] = []
    moves: dict[str, list[int]] = {k: [0, 0] for k in (*KINDS, *(f"window {w}" for w in WINDOWS))}
    last = max(max(e), max(em)) if em else max(e)
    while len(p) > 2:
        if iterations is not None:
            if proposals >= iterations:
                break
        elif time.perf_counter() - t0 >= time_s:
            break
        ev, emv = np.asarray(e), np.asarray(em)
        bottleneck = float(max(ev.max(), emv.max()))
        if bottleneck - problem.e_start <= 1e-12:
            break  # C(sigma) = 0 (up to rounding) cannot be lowered
        tol = PLATEAU * (bottleneck - problem.e_start)
        top = set(np.flatnonzero(ev[1:-1] >= bottleneck - tol) + 1)
        for j in np.flatnonzero(emv >= bottleneck - tol):
            ends = [k for k in (j, j + 1) if 0 < k < len(p) - 1]
            if not ends:  # a top edge joins the fixed ends: split it
                mid = problem.model.interpolate(p[j], p[j + 1], np.array([0.5]))[0]
                p.insert(j + 1, mid)
                e.insert(j + 1, float(energy(mid)))
                em[j:j + 1] = [problem.edge(p[j], mid, dense=True)[1],
                               problem.edge(mid, p[j + 2], dense=True)[1]]
                top = set()
                break
            top.update(ends)
        if not top:
            continue
        cands = sorted(top)
        i = cands[int(rng.integers(len(cands)))]
        proposals += 1
        x = p[i]
        kind = KINDS[_pick(rng, [moves[k] for k in KINDS])]
        sigma = sigmas[kind]
        y = None
        if kind != "random":  # down the gradient: every coordinate, or a random block
            block = None
            if kind == "block" and n_tan > 1:
                block = rng.random(n_tan) < rng.uniform(0.1, 0.5)
            y = _gradient_step(problem, x, sigma, block)
        if y is None:
            kind = "random"
            sigma = sigmas[kind]
            y = perturb(problem, x, sigma, rng)
        v = log_map(problem, x, y)
        w = WINDOWS[_pick(rng, [moves[f"window {w_}"] for w_ in WINDOWS])]
        for key in (kind, f"window {w}"):
            moves[key][0] += 1
        lo, hi = max(1, i - w), min(len(p) - 2, i + w)
        new = {k: (y if k == i else retract(problem, p[k],
                                             math.cos(0.5 * math.pi * (k - i) / (w + 1)) ** 2 * v))
               for k in range(lo, hi + 1)}
        new_e = dict(zip(new, (float(v_) for v_ in energy(np.asarray(list(new.values())))),
                         strict=True))
        ok = new_e[i] < e[i] and all(v_ < bottleneck for v_ in new_e.values()) and all(
            problem.valid_one(v_) for v_ in new.values())
        new_em: dict[int, float] = {}
        if ok:
            for j in range(lo - 1, hi + 1):
                a, b = new.get(j, p[j]), new.get(j + 1, p[j + 1])
                good, emax = problem.edge(a, b, bottleneck - problem.e_start, dense=True)
                if not (good and emax <= bottleneck):
                    ok = False
                    break
                new_em[j] = emax
        if not ok:
            sigmas[kind] = max(sigma * 0.95, res / 50.0)
            continue
        accepted += 1
        for key in (kind, f"window {w}"):
            moves[key][1] += 1
        sigmas[kind] = min(sigma * 1.5, 20.0 * res)
        for k, v_ in new.items():
            p[k], e[k] = v_, new_e[k]
        for j, v_ in new_em.items():
            em[j] = v_
        bott = max(max(e), max(em))
        if bott < last - 1e-9 * abs(last):
            last = bott
            trace.append((time.perf_counter() - t0, bott - problem.e_start))
            progress.report(bott - problem.e_start)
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
                   trace, moves)


def shorten(problem: EscapeProblem, path: np.ndarray, *, spacing: float | None = None,
            passes: int = 2) -> tuple[np.ndarray, float]:
    """A shorter path with the same certified escape energy: ties in the max cost of
    Eq. 4 broken by length.

    Energy-only planning (gamma = 0) leaves every path below the bottleneck equally good,
    so a planner's path may wander (and cross itself) wherever the energy stays below
    C(sigma). This greedy shortcut pass (deterministic) replaces runs of waypoints by the
    farthest straight edge that is collision-free and stays at or below the path's
    C(sigma) at the certificate's resolution (:meth:`EscapeProblem.edge`), on the path
    densified to ``spacing`` (default: 20 x the checking resolution), ``passes`` times.

    Returns
    -------
    (path, length) : the shortened path if it certifies with C(sigma) no higher than the
        original's, else the original; its C-space length (m for points).
    """
    from sfx.planning import path_length

    path = np.asarray(path, float)
    cert = problem.certify(path)
    if not cert.valid:
        return path, float(path_length(path))
    limit = cert.cost
    spacing = spacing or 20.0 * problem.resolution
    best = path
    for _ in range(passes):
        p = densify(problem, best, spacing)
        out, i = [p[0]], 0
        while i < len(p) - 1:
            j = len(p) - 1
            while j > i + 1 and not problem.edge(p[i], p[j], limit, dense=True)[0]:
                j -= 1
            out.append(p[j])
            i = j
        cand = np.asarray(out)
        c = problem.certify(cand)
        if not (c.valid and c.cost <= limit + 1e-12 * max(1.0, abs(limit))):
            break
        if path_length(cand) >= path_length(best) - 1e-12:
            break
        best = cand
    return best, float(path_length(best))
