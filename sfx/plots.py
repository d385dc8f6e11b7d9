"""Plots of results (matplotlib); each function draws on an Axes it is given or makes."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.patches import Ellipse


def ellipse_scene(ax: Axes, ellipses: np.ndarray, path: np.ndarray | None = None,
                  title: str = "") -> Axes:
    """Ellipses (orange) in the unit box, an escape path (green), start and goal."""
    for cx, cy, rx, ry in np.asarray(ellipses):
        ax.add_patch(Ellipse((cx, cy), 2 * rx, 2 * ry, color="tab:orange", alpha=0.8, lw=0))
    if path is not None:
        ax.plot(path[:, 0], path[:, 1], color="tab:green", lw=1.8)
    ax.plot([0], [0], "ko", ms=4)
    ax.plot([1], [0], "k*", ms=7)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    return ax


def gamma_curve(table: pd.DataFrame, ax: Axes | None = None, caption: str = "") -> Axes:
    """C-bar vs gamma (figure app-gamma), ours with std bars and the paper's points."""
    ax = ax or plt.subplots(figsize=(4.5, 3.2))[1]
    ax.errorbar(table["gamma"], table["sfx_mean"], yerr=table["sfx_std"], fmt="o-",
                capsize=3, label="sfx (BIT*)")
    paper = table.dropna(subset=["paper_mean"])
    ax.errorbar(paper["gamma"], paper["paper_mean"], yerr=paper["paper_std"], fmt="s--",
                capsize=3, color="gray", label="paper")
    ax.set_xscale("symlog", linthresh=1e-4)
    ax.set_xlabel(r"$\gamma$")
    ax.set_ylabel(r"$\overline{C}(\hat\sigma^*)$")
    ax.legend(fontsize=8)
    if caption:
        ax.set_title(caption, fontsize=8)
    ax.grid(alpha=0.3)
    return ax


def scene_grid(scenes: Sequence[tuple[np.ndarray, np.ndarray | None, str]], ncols: int = 3):
    """A row/grid of ellipse scenes: (ellipses, path, title) each."""
    n = len(scenes)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.2 * ncols, 3.2 * nrows), squeeze=False)
    for ax, (e, p, t) in zip(axes.ravel(), scenes, strict=False):
        ellipse_scene(ax, e, p, t)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.tight_layout()
    return fig


def convergence(runs: dict[str, list], reference: float, time_s: float,
                ax: Axes | None = None, caption: str = "") -> Axes:
    """Median (and min-max band) over runs of the best bound vs time, per estimator."""
    ax = ax or plt.subplots(figsize=(5.5, 3.5))[1]
    grid = np.linspace(0, time_s, 200)
    for label, results in runs.items():
        curves = []
        for r in results:
            t = np.array([row[0] for row in r.trace] + [time_s])
            c = np.array([row[2] for row in r.trace] + [r.trace[-1][2] if r.trace else np.inf])
            idx = np.searchsorted(t, grid, side="right") - 1
            curves.append(np.where(idx >= 0, c[np.clip(idx, 0, None)], np.inf) / reference)
        arr = np.array(curves)
        med = np.median(arr, axis=0)
        line, = ax.plot(grid, med, label=label)
        ax.fill_between(grid, arr.min(0), arr.max(0), color=line.get_color(), alpha=0.15)
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.set_ylim(0.99, 1.15)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("bound / exact")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    if caption:
        ax.set_title(caption, fontsize=8)
    return ax
