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


def _wrap(text: str, width: int = 60) -> str:
    import textwrap

    return textwrap.fill(text, width)


def frames_curve(pf: pd.DataFrame, refs: pd.DataFrame | None = None,
                 keys: dict[str, int] | None = None, ax: Axes | None = None,
                 ylabel: str = "escape energy (J)", caption: str = "",
                 ref_label: str = "reference") -> Axes:
    """Mean (line) and std band over runs per method vs frame; reference; key frames."""
    ax = ax or plt.subplots(figsize=(6, 3.5))[1]
    for method, d in pf.groupby("method", sort=False):
        line, = ax.plot(d["frame"], d["mean"], "o-", ms=3, label=method)
        ax.fill_between(d["frame"], d["mean"] - d["std"], d["mean"] + d["std"],
                        color=line.get_color(), alpha=0.2)
    if refs is not None and refs["reference"].notna().any():
        ax.plot(refs["frame"], refs["reference"], "k--", lw=1, label=ref_label)
    for label, i in (keys or {}).items():
        ax.axvline(i, color="gray", lw=0.7, ls=":")
        ax.annotate(label, (i, 1.0), xycoords=("data", "axes fraction"), ha="center",
                    va="bottom", fontsize=8)
    ax.set_xlabel("frame")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    if caption:
        ax.set_title(_wrap(caption, 110), fontsize=8, pad=14)
    return ax


def convergence_band(stats: pd.DataFrame, reference: float | None = None,
                     ax: Axes | None = None, ylabel: str = "best escape energy (J)",
                     caption: str = "") -> Axes:
    """Mean and std over runs of the best cost vs time (where every run has a path)."""
    ax = ax or plt.subplots(figsize=(5.5, 3.5))[1]
    for method, d in stats.groupby("method", sort=False):
        line, = ax.plot(d["time_s"], d["mean"], label=method)
        ax.fill_between(d["time_s"], d["mean"] - d["std"], d["mean"] + d["std"],
                        color=line.get_color(), alpha=0.2)
    if reference is not None:
        ax.axhline(reference, color="k", lw=0.8, ls="--", label="reference")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    if caption:
        ax.set_title(_wrap(caption), fontsize=8)
    return ax


def _spread(d: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """Mean - std and mean + std, never below 0 J (escape energies are >= 0)."""
    lo = np.maximum(d["mean"].to_numpy(float) - d["std"].to_numpy(float), 0.0)
    return lo, d["mean"].to_numpy(float) + d["std"].to_numpy(float)


def _method_label(method: str, d: pd.DataFrame) -> str:
    missing = int((d["found"] == 0).sum())
    label = f"{method}: mean, std ({int(d['found'].sum())}/{int(d['runs'].sum())} runs found a path"
    return label + (f"; {missing} frame(s) with none, x)" if missing else ")")


def deformable_curve(pf: pd.DataFrame, series: dict[str, pd.DataFrame] | None = None,
                     keys: dict[str, int] | None = None, ax: Axes | None = None,
                     ylabel: str = "escape energy (J)", caption: str = "") -> Axes:
    """Figure ``fig-qual``'s curve: per method (``pf`` of
    :func:`sfx.studies.quantitative.per_frame`) the mean over runs with a certified path
    and its std band (clipped at 0 J), frames where no run found one marked x on the
    axis and counted in the legend; ``series`` (label -> frame, value) drawn as their own
    labelled lines (the best-known values, the mask's scripted removal bound); the key
    frames as dotted lines."""
    ax = ax or plt.subplots(figsize=(6, 3.5))[1]
    styles = [dict(color="k", marker="s", ms=3.5, lw=0.9, ls="-"),
              dict(color="tab:red", marker="", lw=1.0, ls="--"),
              dict(color="tab:green", marker="", lw=1.0, ls="-.")]
    for (label, d), style in zip((series or {}).items(), styles, strict=False):
        d = d.sort_values("frame")
        finite = np.isfinite(d["value"].to_numpy(float))
        ax.plot(d["frame"][finite], d["value"][finite], label=label, zorder=3, **style)
    for method, d in pf.groupby("method", sort=False):
        d = d.sort_values("frame")
        ok = d["found"] > 0
        line, = ax.plot(d["frame"][ok], d["mean"][ok], "o-", ms=3, lw=1.2,
                        label=_method_label(method, d))
        lo, hi = _spread(d[ok])
        ax.fill_between(d["frame"][ok], lo, hi, color=line.get_color(), alpha=0.2, lw=0)
        if (~ok).any():
            ax.plot(d["frame"][~ok], np.zeros(int((~ok).sum())), "x", ms=7, mew=1.5,
                    color=line.get_color(), clip_on=False, zorder=4)
    for label, i in (keys or {}).items():
        ax.axvline(i, color="gray", lw=0.7, ls=":")
        ax.annotate(label, (i, 1.0), xycoords=("data", "axes fraction"), ha="center",
                    va="bottom", fontsize=8)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("frame")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=6.5)
    ax.grid(alpha=0.3)
    if caption:
        ax.set_title(_wrap(caption, 110), fontsize=8, pad=14)
    return ax


def band_curve(pf: pd.DataFrame, ax: Axes | None = None, caption: str = "",
               best_known: pd.DataFrame | None = None) -> Axes:
    """Escape energy vs number of band points: per method the mean and std over runs
    (bars clipped at 0 J; n_b where no run found a path marked x and counted in the
    legend), the best-known values (``best_known``: n_b, value) and the paper's reference
    (an upper bound), each its own labelled series."""
    ax = ax or plt.subplots(figsize=(4.8, 3.4))[1]
    pf = pf.assign(n_b=np.array([int(s[1:]) for s in pf["label"]]))
    floor = None
    for method, d in pf.groupby("method", sort=False):
        ok = d["found"] > 0
        lo, _ = _spread(d[ok])
        yerr = np.stack([d["mean"][ok] - lo, d["std"][ok]])
        bars = ax.errorbar(d["n_b"][ok], d["mean"][ok], yerr=yerr, fmt="o-", ms=4, capsize=3,
                           label=_method_label(method, d))
        if (~ok).any():
            floor = floor or float(np.nanmin(pf["reference"])) * 0.5
            ax.plot(d["n_b"][~ok], np.full(int((~ok).sum()), floor), "x", ms=7, mew=1.5,
                    color=bars.lines[0].get_color())
    if best_known is not None:
        ax.plot(best_known["n_b"], best_known["value"], "ks", ms=4, lw=0.9, ls="-",
                label="best known (long searches, scripted roll-off)", zorder=3)
    ref = pf.drop_duplicates("n_b")
    ax.plot(ref["n_b"], ref["reference"], "g--", label="paper's reference (an upper bound)")
    ax.set_xlabel("number of control points $n_b$")
    ax.set_ylabel("escape energy (J)")
    ax.set_yscale("log")
    ax.legend(fontsize=6.5)
    ax.grid(alpha=0.3)
    if caption:
        ax.set_title(_wrap(caption), fontsize=8)
    return ax


TOOL_MARKERS = {"bowl_S": "s", "bowl_M": "^", "bowl_L": "D"}


def fit_band(ax: Axes, x: np.ndarray, y: np.ndarray, color: str, label: str) -> None:
    """Least-squares line with its 95 % confidence band of the mean response."""
    from scipy import stats

    x, y = np.asarray(x, float), np.asarray(y, float)
    n = len(x)
    if n < 3 or np.ptp(x) == 0:
        return
    fit = stats.linregress(x, y)
    xs = np.linspace(x.min(), x.max(), 50)
    resid = y - (fit.intercept + fit.slope * x)
    s = np.sqrt(np.sum(resid ** 2) / (n - 2))
    se = s * np.sqrt(1 / n + (xs - x.mean()) ** 2 / np.sum((x - x.mean()) ** 2))
    q = stats.t.ppf(0.975, n - 2)
    yhat = fit.intercept + fit.slope * xs
    ax.plot(xs, yhat, color=color, lw=1, label=label)
    ax.fill_between(xs, yhat - q * se, yhat + q * se, color=color, alpha=0.12)


def phys_scatter(merged: pd.DataFrame, ax: Axes | None = None, caption: str = "",
                 paper: bool = True) -> Axes:
    """Perturbation level vs e/(m g): means, std ellipses, markers by bowl, fitted lines."""
    ax = ax or plt.subplots(figsize=(5, 3.8))[1]
    series = [("sfx_mean", "sfx_std", "tab:blue", "sfx")]
    if paper and "paper_normalized_escape_energy_dm_mean" in merged.columns:
        series.append(("paper_normalized_escape_energy_dm_mean",
                       "paper_normalized_escape_energy_dm_std", "gray", "paper"))
    for xcol, scol, color, name in series:
        d = merged[np.isfinite(merged[xcol])]
        for _, r in d.iterrows():
            ax.add_patch(Ellipse((r[xcol], r["perturbation_level_mean"]),
                                 2 * max(r[scol], 1e-4), 2 * r["perturbation_level_std"],
                                 color=color, alpha=0.15, lw=0))
            ax.plot(r[xcol], r["perturbation_level_mean"], TOOL_MARKERS.get(r["tool"], "o"),
                    color=color, ms=5)
            ax.annotate(r["object"].replace("torus_", ""), (r[xcol], r["perturbation_level_mean"]),
                        fontsize=6, xytext=(3, 3), textcoords="offset points")
        fit_band(ax, d[xcol], d["perturbation_level_mean"], color, f"{name}: fit, 95 % band")
    ax.set_xlabel(r"normalised escape energy $e/(mg)$ (dm)")
    ax.set_ylabel(r"perturbation level $\tau$")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    if caption:
        ax.set_title(_wrap(caption), fontsize=8)
    return ax


def key_frames_figure(draw_curve, images: dict[str, str], title: str = ""):
    """A curve (``draw_curve(ax)``) above four key-frame pictures A-D (figure fig-qual)."""
    import matplotlib.image as mpimg

    fig = plt.figure(figsize=(9, 5.2))
    gs = fig.add_gridspec(2, 4, height_ratios=[1.3, 1])
    draw_curve(fig.add_subplot(gs[0, :]))
    for k, (label, path) in enumerate(images.items()):
        ax = fig.add_subplot(gs[1, k])
        ax.imshow(mpimg.imread(path))
        ax.set_title(label, fontsize=9)
        ax.axis("off")
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig
