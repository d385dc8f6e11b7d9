"""Exact bottleneck (minimax) search on a grid: a certified bracket for dim <= 3.

For a point mass with an analytic collision world the grid gives both bounds:

- **upper**: a path through grid vertices joined by straight edges between neighbours
  (including diagonals) that the world tests *exactly*; the minimax path is read from a
  minimum spanning tree (the bottleneck path between two nodes of a graph is the path in
  its MST). The energy is linear along edges, so C(sigma) is exact: a certified bound.
- **lower**: every continuous free path from x_init to the goal visits a chain of
  (corner-)adjacent cells that are not wholly inside an obstacle, and in each of them
  reaches at least the cell's minimum energy; the smallest threshold at which such a chain
  of cells connects start and goal is therefore a lower bound on the escape energy.

This is the reference the sampling estimators are measured against.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from sfx.collision.base import ExactGrid
from sfx.errors import InvalidConfig
from sfx.estimators.base import Budget, certified_result, configured, register
from sfx.planning import Counters
from sfx.problem import EscapeProblem
from sfx.result import EscapeResult

__all__ = ["GridEstimator", "available_memory", "check_resources", "grid", "lower_bound",
           "resources", "upper_bound"]

BYTES_PER_CELL_FACTOR = 1.6
"""Peak memory per cell is ~ 8 d (3 + 2^d) + 8 2^d + 64 bytes (points, cell boxes, their
corners and energies, labels) times this factor (numpy temporaries); measured: 310-330 B
per cell in 2D at 800 and 1600 cells, the formula gives 333."""

SECONDS_PER_CELL_EDGE = 2e-6
"""Wall time per cell and neighbour direction ((3^d - 1) / 2 of them): 6-7.5 us per cell
measured in 2D (4 directions) at 800 and 1600 cells on the 2-core development machine."""

TIME_SLACK = 4.0
"""The grid solver cannot stop at its budget: it is refused when its predicted time exceeds
this many times ``budget.time_s`` (and the budget plus 10 s)."""


@dataclass
class GridEstimator:
    """Exact bottleneck search on ``cells``^d cells (point masses, d <= 3)."""

    name: str = "grid"
    cells: int = 800
    """Cells per axis (>= 4)."""


def _require_grid_problem(problem: EscapeProblem) -> None:
    m, c = problem.model, problem.collision
    space = m.space
    point = (not space.se3 and space.dim == space.workspace_dim and m.linear_energy is not None
             and not m.deformable)
    if not point or space.dim > 3:
        raise InvalidConfig(
            "estimator", "grid",
            f"the grid solver needs a point mass of dimension <= 3; this problem's model is "
            f"{type(m).__name__} with {m.n_dof} DoF (use optimal/binary/conservative)",
        )
    if not isinstance(c, ExactGrid):
        raise InvalidConfig(
            "estimator", "grid",
            "the grid solver needs a world with exact segment and box tests (analytic worlds)",
        )


def available_memory() -> int:
    """Bytes of memory available to a new allocation (``MemAvailable`` of
    ``/proc/meminfo``; else the physical memory)."""
    import os

    try:
        with open("/proc/meminfo") as f:  # noqa: PTH123 - a pseudo-file, read once
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))


def resources(d: int, cells: int) -> tuple[float, float]:
    """Predicted peak memory (bytes) and wall time (s) of a ``cells``^d grid solve."""
    n = float(cells + 1) ** d
    per_cell = (8 * d * (3 + 2**d) + 8 * 2**d + 64) * BYTES_PER_CELL_FACTOR
    return n * per_cell, n * (3**d - 1) / 2 * SECONDS_PER_CELL_EDGE


def check_resources(d: int, cells: int, budget: Budget | None,
                    memory: int | None = None) -> None:
    """Refuse ``cells`` when the solve cannot fit in ``memory`` (default: what is
    available) or would take far longer than ``budget.time_s``, before allocating."""
    memory = available_memory() if memory is None else memory
    need, secs = resources(d, cells)
    limit_s = None if budget is None else max(TIME_SLACK * budget.time_s, budget.time_s + 10.0)

    def fits(c: int) -> bool:
        m, t = resources(d, c)
        return m <= 0.8 * memory and (limit_s is None or t <= limit_s)

    if fits(cells):
        return
    lo, hi = 4, cells
    while lo < hi:  # the largest number of cells that fits
        mid = (lo + hi + 1) // 2
        lo, hi = (mid, hi) if fits(mid) else (lo, mid - 1)
    gib = 2.0**30
    why = []
    if need > 0.8 * memory:
        why.append(f"~{need / gib:.3g} GiB of memory (limit: 80 % of the {memory / gib:.3g} "
                   "GiB available)")
    if limit_s is not None and secs > limit_s:
        why.append(f"~{secs:.3g} s (limit: {limit_s:.3g} s, {TIME_SLACK:g} x budget.time_s = "
                   f"{budget.time_s:g} s; the grid solver cannot stop early)")
    raise InvalidConfig("estimator.cells", cells,
                        f"at most {lo} cells per axis here: {cells}^{d} cells need "
                        + " and ".join(why))


def _neighbour_offsets(d: int) -> list[tuple[int, ...]]:
    """Half of the 3^d - 1 neighbourhood (each undirected edge once)."""
    offs = []
    for o in itertools.product((-1, 0, 1), repeat=d):
        if any(o) and next(v for v in o if v) > 0:
            offs.append(o)
    return offs


def _pairs(shape: tuple[int, ...], off: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Flat indices (a, b) of all grid nodes a and their neighbour b = a + off."""
    idx = np.arange(int(np.prod(shape))).reshape(shape)
    src = tuple(slice(max(0, -o), n - max(0, o)) for o, n in zip(off, shape, strict=True))
    dst = tuple(slice(max(0, o), n - max(0, -o)) for o, n in zip(off, shape, strict=True))
    return idx[src].ravel(), idx[dst].ravel()


def upper_bound(problem: EscapeProblem, cells: int) -> tuple[np.ndarray | None, float, int]:
    """Minimax path through the vertex grid; returns (path, C(path), n edge tests)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, minimum_spanning_tree

    d = problem.model.dim
    lo, hi = problem.low, problem.high
    axes = [np.linspace(lo[i], hi[i], cells + 1) for i in range(d)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, d)
    shape = (cells + 1,) * d
    n = len(pts)
    free = ~problem.collision.in_collision(pts)
    energy = problem.model.energy(pts)
    rows, cols, w = [], [], []
    n_tests = 0
    for off in _neighbour_offsets(d):
        a, b = _pairs(shape, off)
        keep = free[a] & free[b]
        a, b = a[keep], b[keep]
        ok = problem.collision.segments_free(pts[a], pts[b])
        n_tests += len(a)
        rows.append(a[ok])
        cols.append(b[ok])
        w.append(np.maximum(energy[a[ok]], energy[b[ok]]))
    # the start joins the vertices of its cell through exactly tested edges
    s = n
    cell = np.clip(np.floor((problem.start - lo) / (hi - lo) * cells), 0, cells - 1).astype(int)
    corners = np.array(list(itertools.product((0, 1), repeat=d))) + cell
    cflat = np.ravel_multi_index(corners.T, shape)
    ok = free[cflat] & problem.collision.segments_free(
        np.repeat(problem.start[None], len(cflat), 0), pts[cflat]
    )
    rows.append(np.full(int(ok.sum()), s))
    cols.append(cflat[ok])
    w.append(np.maximum(energy[cflat[ok]], problem.e_start))
    rows_a, cols_a, w_a = np.concatenate(rows), np.concatenate(cols), np.concatenate(w)
    base = min(float(w_a.min()), problem.e_start) - 1.0  # MST ignores zero weights: shift
    g = coo_matrix((w_a - base, (rows_a, cols_a)), shape=(n + 1, n + 1)).tocsr()
    mst = minimum_spanning_tree(g)
    order, pred = breadth_first_order(mst, s, directed=False, return_predecessors=True)
    goal_nodes = np.flatnonzero(free & _in_goal(problem, pts))
    reached = goal_nodes[np.isin(goal_nodes, order)]
    if len(reached) == 0:
        return None, math.inf, n_tests
    best_path, best_cost = None, math.inf
    for gnode in reached:
        path, v = [gnode], gnode
        while v != s:
            v = pred[v]
            path.append(v)
        path = path[::-1]
        xs = np.array([problem.start if k == s else pts[k] for k in path])
        c = float(np.max(problem.model.energy(xs))) - problem.e_start
        if c < best_cost:
            best_cost, best_path = c, xs
    return best_path, best_cost, n_tests


def _in_goal(problem: EscapeProblem, pts: np.ndarray) -> np.ndarray:
    lo, hi = np.asarray(problem.goal.low), np.asarray(problem.goal.high)
    return np.all((pts >= lo - 1e-12) & (pts <= hi + 1e-12), axis=1)


def lower_bound(problem: EscapeProblem, cells: int) -> float:
    """Smallest threshold at which possibly-free cells connect start and goal (certified)."""
    from scipy import ndimage

    d = problem.model.dim
    lo, hi = problem.low, problem.high
    h = (hi - lo) / cells
    idx = np.stack(np.meshgrid(*[np.arange(cells)] * d, indexing="ij"), -1).reshape(-1, d)
    clo = lo + idx * h
    chi = clo + h
    blocked = problem.collision.boxes_blocked(clo, chi)
    corners = np.stack(
        [np.where(np.array(c, bool), chi, clo) for c in itertools.product((0, 1), repeat=d)], 1
    )
    vmin = problem.model.energy(corners).min(axis=1)  # exact: E is linear in a point mass
    shape = (cells,) * d
    possible = (~blocked).reshape(shape)
    vmin = vmin.reshape(shape)
    start_cells = np.all((clo <= problem.start + 1e-12) & (chi >= problem.start - 1e-12), 1)
    glo, ghi = np.asarray(problem.goal.low), np.asarray(problem.goal.high)
    goal_cells = np.all((clo <= ghi + 1e-12) & (chi >= glo - 1e-12), 1)
    start_cells, goal_cells = start_cells.reshape(shape), goal_cells.reshape(shape)
    structure = np.ones((3,) * d, bool)
    levels = np.unique(vmin[possible])

    def connected(t: float) -> bool:
        lab, _ = ndimage.label(possible & (vmin <= t), structure=structure)
        s = set(np.unique(lab[start_cells & possible])) - {0}
        g = set(np.unique(lab[goal_cells & possible])) - {0}
        return bool(s & g)

    if not connected(levels[-1]):
        return math.inf
    i, j = 0, len(levels) - 1
    while i < j:
        k = (i + j) // 2
        if connected(levels[k]):
            j = k
        else:
            i = k + 1
    return max(0.0, float(levels[i]) - problem.e_start)


@register("grid", GridEstimator)
def grid(
    problem: EscapeProblem,
    config: GridEstimator | None = None,
    *,
    budget: Budget | None = None,
    seed: int = 0,
    frame: int = 0,
    **overrides: Any,
) -> EscapeResult:
    """Certified bracket [lower, upper] of the escape energy on a grid of ``cells``^d cells.

    ``seed`` is accepted for a uniform interface; the solver is deterministic and not
    anytime, so it cannot stop at ``budget.time_s``: a run that takes longer is marked
    ``over_budget`` in its result. ``overrides`` set :class:`GridEstimator` fields.
    """
    cells = configured(GridEstimator, config, overrides).cells
    _require_grid_problem(problem)
    if not (isinstance(cells, int) and cells >= 4):
        raise InvalidConfig("estimator.cells", cells, "an integer >= 4")
    check_resources(problem.model.dim, cells, budget)
    t0 = time.perf_counter()
    path, cost, n_tests = upper_bound(problem, cells)
    lb = lower_bound(problem, cells)
    wall = time.perf_counter() - t0
    counters = Counters(validity_checks=(cells + 1) ** problem.model.dim, motion_checks=n_tests)
    return certified_result(
        problem, path, estimator="grid", planner=None, seed=seed, counters=counters,
        wall_time_s=wall, trace=[(wall, 0, cost)], planner_cost=cost,
        lower_bound=lb, lower_bound_kind="certified", frame=frame,
        budget=budget, t_start=t0,
    )
