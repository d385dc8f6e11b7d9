"""Plots of results (matplotlib); each function draws on an Axes it is given or makes."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.patches import Ellipse

NO_PATH_COLOR = "tab:red"


def found_label(label: str, found: int, runs: int) -> str:
    """A legend entry that counts the runs with a certified path: ``BIT* (7/8 certified)``."""
    return f"{label} ({found}/{runs} certified)"


def mark_no_path(ax: Axes, missing: int, runs: int, loc: str = "lower left",
                 what: str = "runs") -> None:
    """Say on the axes how many of ``runs`` found no certified path (nothing if none):
    their values are infinite and cannot be drawn, so a figure must not hide them."""
    if missing <= 0:
        return
    if loc == "below":  # under the x label, clear of every curve and legend
        ax.text(0.0, -0.2, f"{missing} of {runs} {what}: no certified path (not drawn)",
                transform=ax.transAxes, ha="left", va="top", fontsize=7,
                color=NO_PATH_COLOR)
        return
    x, ha = (0.02, "left") if "left" in loc else (0.98, "right")
    y, va = (0.03, "bottom") if "lower" in loc else (0.97, "top")
    ax.text(x, y, f"{missing} of {runs} {what}: no certified path (not drawn)",
            transform=ax.transAxes, ha=ha, va=va, fontsize=7, color=NO_PATH_COLOR,
            bbox={"facecolor": "white", "edgecolor": NO_PATH_COLOR, "alpha": 0.85,
                  "boxstyle": "round,pad=0.25"})


def ellipse_scene(ax: Axes, ellipses: np.ndarray, path: np.ndarray | None = None,
                  title: str = "", *, others: Sequence[tuple[np.ndarray, str]] = (),
                  goal: tuple[float, float, float, float] = (0.98, 0.0, 1.0, 0.02),
                  legend: bool = False, labels: bool = True) -> Axes:
    """Ellipses (orange) in the unit box, an escape path (green), start and goal.

    ``others``: more paths ``(path, label)`` drawn dashed (e.g. another strategy);
    ``goal``: the goal box ``(x0, y0, x1, y1)`` (m). A missing path is said on the axes.
    Axes in metres (the point mass's position; gravity along -y, E = m g y).
    """
    from matplotlib.patches import Rectangle

    for cx, cy, rx, ry in np.asarray(ellipses):
        ax.add_patch(Ellipse((cx, cy), 2 * rx, 2 * ry, color="tab:orange", alpha=0.8, lw=0))
    for k, (q, lbl) in enumerate(others):
        ax.plot(q[:, 0], q[:, 1], color=("tab:purple", "tab:gray")[k % 2], lw=1.4, ls="--",
                label=lbl)
    if path is not None:
        ax.plot(path[:, 0], path[:, 1], color="tab:green", lw=1.8, label="sfx path")
    else:
        ax.text(0.5, 0.5, "no certified path", transform=ax.transAxes, ha="center",
                va="center", color=NO_PATH_COLOR, fontsize=9,
                bbox={"facecolor": "white", "edgecolor": NO_PATH_COLOR, "alpha": 0.85})
    x0, y0, x1, y1 = goal
    ax.add_patch(Rectangle((x0, y0), x1 - x0, max(y1 - y0, 0.012), color="tab:blue",
                           alpha=0.9, lw=0, clip_on=False, zorder=4))
    ax.plot([0], [0], "ko", ms=5, clip_on=False, zorder=5, label="start")
    ax.annotate("start", (0, 0), xytext=(3, 5), textcoords="offset points", fontsize=7)
    ax.annotate("goal", (1, 0), xytext=(-3, 5), textcoords="offset points", fontsize=7,
                ha="right", color="tab:blue")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    if labels:
        ax.set_xlabel("x (m)", fontsize=8)
        ax.set_ylabel("y (m)  (E = m g y)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.set_title(title, fontsize=8)
    if legend:
        ax.legend(fontsize=6, loc="lower center", framealpha=0.9)
    return ax


def gamma_curve(table: pd.DataFrame, ax: Axes | None = None, caption: str = "") -> Axes:
    """C-bar vs gamma (figure app-gamma), ours with std bars and the paper's points."""
    ax = ax or plt.subplots(figsize=(4.5, 3.2))[1]
    runs = int(table["runs"].sum() + table["no_path"].sum()) if "no_path" in table else None
    label = "sfx (BIT*)"
    if runs is not None:
        label = found_label(label, int(table["runs"].sum()), runs)
    ax.errorbar(table["gamma"], table["sfx_mean"], yerr=table["sfx_std"], fmt="o-",
                capsize=3, label=label)
    if runs is not None:
        mark_no_path(ax, int(table["no_path"].sum()), runs, loc="upper left")
    paper = table.dropna(subset=["paper_mean"])
    ax.errorbar(paper["gamma"], paper["paper_mean"], yerr=paper["paper_std"], fmt="s--",
                capsize=3, color="gray", label="paper")
    ax.set_xscale("symlog", linthresh=1e-4)
    ax.set_xlabel(r"mixture parameter $\gamma$ (1/m; symlog scale)")
    ax.set_ylabel(r"normalised cost $\overline{C}(\hat\sigma^*)$ (1)")
    ax.legend(fontsize=8)
    if caption:
        ax.set_title(_wrap(caption, 75), fontsize=8)
    ax.grid(alpha=0.3)
    return ax


def scene_grid(scenes: Sequence[tuple], ncols: int = 3, suptitle: str = "",
               note: str = ""):
    """A row/grid of ellipse scenes: ``(ellipses, path, title)`` or ``(ellipses, path,
    title, others)`` each (``others`` as in :func:`ellipse_scene`); ``note`` goes below
    the panels (wrapped), ``suptitle`` above."""
    n = len(scenes)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.3 * ncols, 3.5 * nrows + 0.3),
                             squeeze=False)
    for ax, sc in zip(axes.ravel(), scenes, strict=False):
        e, p, t = sc[:3]
        others = sc[3] if len(sc) > 3 else ()
        ellipse_scene(ax, e, p, t, others=others, legend=bool(others))
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    if suptitle:
        fig.suptitle(_wrap(suptitle, 40 * ncols), fontsize=9)
    fig.tight_layout()
    if note:
        fig.subplots_adjust(bottom=0.11 + 0.028 * _wrap(note, 55 * ncols).count("\n"))
        fig.text(0.01, 0.01, _wrap(note, 55 * ncols), fontsize=7, va="bottom", ha="left")
    return fig


def convergence(runs: dict[str, list], reference: float, time_s: float | None = None,
                ax: Axes | None = None, caption: str = "", *, axis: str = "time_s",
                grid_bracket: tuple[float, float] | None = None,
                grid_label: str = "grid (certified bracket)") -> Axes:
    """Median (line) and min-max band over runs of the best certified bound / reference,
    per estimator, vs time (``axis="time_s"``, up to ``time_s``) or vs planner iterations
    (``axis="iterations"``, log scale: each estimator up to its own budget).

    Runs without a path at a point count as infinite (the median is drawn once more than
    half have one); legends count the runs that ended with a certified path.
    ``grid_bracket``: the grid estimator's certified [lower, upper] / reference, drawn as
    a band (it has no anytime trace).
    """
    ax = ax or plt.subplots(figsize=(6, 3.8))[1]
    col = 0 if axis == "time_s" else 1
    tops, missing, total = [], 0, 0
    for label, results in runs.items():
        ends = [max([row[col] for row in r.trace]
                    + ([r.wall_time_s] if col == 0 else [r.iterations])) for r in results]
        end = float(time_s) if (col == 0 and time_s) else max(ends + [1.0])
        grid = (np.linspace(0, end, 300) if col == 0
                else np.unique(np.geomspace(1.0, end, 300)))
        curves = []
        for r in results:
            t = np.array([row[col] for row in r.trace], float)
            c = np.array([row[2] for row in r.trace], float)
            if np.isfinite(r.escape_energy):
                t = np.append(t, max(t[-1] if len(t) else 0.0,
                                     r.wall_time_s if col == 0 else r.iterations))
                c = np.append(c, r.escape_energy)
            if not len(t):
                curves.append(np.full(len(grid), np.inf))
                continue
            c = np.minimum.accumulate(c)
            idx = np.searchsorted(t, grid, side="right") - 1
            curves.append(np.where(idx >= 0, c[np.clip(idx, 0, None)], np.inf) / reference)
        arr = np.array(curves)
        found = int(sum(np.isfinite(r.escape_energy) for r in results))
        missing += len(results) - found
        total += len(results)
        med = np.median(arr, axis=0)
        med = np.where(np.isfinite(med), med, np.nan)
        line, = ax.plot(grid, med, label=found_label(label, found, len(results)))
        lo, hi = arr.min(0), arr.max(0)
        ok = np.isfinite(hi)
        ax.fill_between(grid[ok], lo[ok], hi[ok], color=line.get_color(), alpha=0.12)
        if np.isfinite(med).any():
            tops.append(float(np.nanmax(med)))
    ax.axhline(1.0, color="k", lw=0.8, ls="--", label="exact value")
    if grid_bracket is not None:
        lo_g, hi_g = grid_bracket
        ax.axhspan(lo_g, hi_g, color="k", alpha=0.25, lw=0,
                   label=f"{grid_label}: [{lo_g:.4f}, {hi_g:.4f}]")
    top = max(tops + [1.01])
    ax.set_ylim(min(0.995, grid_bracket[0] - 0.001) if grid_bracket else 0.995,
                1.0 + 1.05 * (top - 1.0))
    if col == 1:
        ax.set_xscale("log")
        ax.set_xlabel("planner iterations (log scale; an iteration is one sample or edge of "
                      "that planner)", fontsize=8)
    else:
        ax.set_xlabel("time (s)")
    ax.set_ylabel("best certified bound / exact value")
    title = (f"{missing} of {total} runs: no certified path (not drawn)" if missing
             else None)
    leg = ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2,
                    frameon=False, title=title, title_fontsize=7)
    if title:
        leg.get_title().set_color(NO_PATH_COLOR)
    ax.grid(alpha=0.3)
    if caption:
        ax.set_title(_wrap(caption, 90), fontsize=8)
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
    missing, total = 0, 0
    for method, d in pf.groupby("method", sort=False):
        label = method
        if "found" in d and "runs" in d:
            label = found_label(method, int(d["found"].sum()), int(d["runs"].sum()))
            missing += int((d["runs"] - d["found"]).sum())
            total += int(d["runs"].sum())
        line, = ax.plot(d["frame"], d["mean"], "o-", ms=3, label=label)
        ax.fill_between(d["frame"], d["mean"] - d["std"], d["mean"] + d["std"],
                        color=line.get_color(), alpha=0.2)
        if "found" in d and "runs" in d:
            none = d[d["found"] < d["runs"]]
            if len(none):  # frames where some run of this method found no certified path
                ax.plot(none["frame"], np.zeros(len(none)), "x", color=line.get_color(),
                        ms=6, mew=1.5, transform=ax.get_xaxis_transform(), clip_on=False)
    if refs is not None and refs["reference"].notna().any():
        ax.plot(refs["frame"], refs["reference"], "k--", lw=1, label=ref_label)
    for label, i in (keys or {}).items():
        ax.axvline(i, color="gray", lw=0.7, ls=":")
        ax.annotate(label, (i, 1.0), xycoords=("data", "axes fraction"), ha="center",
                    va="bottom", fontsize=8)
    ax.set_xlabel("frame (index)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    if missing:
        mark_no_path(ax, missing, total, loc="below", what="runs (x on the frame axis)")
    ax.grid(alpha=0.3)
    if caption:
        ax.set_title(_wrap(caption, 110), fontsize=8, pad=14)
    return ax


def convergence_band(stats: pd.DataFrame, reference: float | None = None,
                     ax: Axes | None = None, ylabel: str = "best escape energy (J)",
                     caption: str = "") -> Axes:
    """Mean and std over runs of the best cost vs time or planner iterations (the stats'
    ``time_s`` or ``iterations`` column; drawn where every run has a path). Legends count
    the runs with a certified path at the end; a method some of whose runs never found one
    is said on the axes."""
    ax = ax or plt.subplots(figsize=(5.5, 3.5))[1]
    col = "time_s" if "time_s" in stats else "iterations"
    missing, total = 0, 0
    for method, d in stats.groupby("method", sort=False):
        last = d.iloc[-1]
        found, runs = int(last.get("found", 0)), int(last.get("runs", 0))
        missing += runs - found
        total += runs
        line, = ax.plot(d[col], d["mean"], label=found_label(method, found, runs) if runs
                        else method)
        ax.fill_between(d[col], d["mean"] - d["std"], d["mean"] + d["std"],
                        color=line.get_color(), alpha=0.2)
    if reference is not None:
        ax.axhline(reference, color="k", lw=0.8, ls="--", label="reference")
    mark_no_path(ax, missing, total, loc="below")
    if col == "iterations":
        ax.set_xscale("symlog", linthresh=100)
        ax.set_xlabel("planner iterations (symlog scale; an iteration is one sample or edge "
                      "of that planner)", fontsize=8)
    else:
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
    # the reference series under the methods' curves, open markers and dotted, so that a
    # curve lying on them stays visible
    styles = [dict(color="k", marker="s", ms=5, mfc="none", lw=0.9, ls=":"),
              dict(color="tab:red", marker="", lw=1.0, ls="--"),
              dict(color="tab:green", marker="", lw=1.0, ls="-.")]
    for (label, d), style in zip((series or {}).items(), styles, strict=False):
        d = d.sort_values("frame")
        finite = np.isfinite(d["value"].to_numpy(float))
        ax.plot(d["frame"][finite], d["value"][finite], label=_wrap(label, 45), zorder=2,
                **style)
    for k, (method, d) in enumerate(pf.groupby("method", sort=False)):
        d = d.sort_values("frame")
        ok = d["found"] > 0
        line, = ax.plot(d["frame"][ok], d["mean"][ok], "o-" if k == 0 else "^--",
                        ms=3.5, lw=1.2, zorder=4 - 0.1 * k,
                        label=_wrap(_method_label(method, d), 45))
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
    # beside the axes: inside, it hides the curves wherever they run
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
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
        ax.plot(best_known["n_b"], best_known["value"], "ks", ms=4, lw=0.9, ls=":",
                label="best known (data/best_known)", zorder=3)
    ref = pf.drop_duplicates("n_b")
    ax.plot(ref["n_b"], ref["reference"], "g--", label="paper's reference (an upper bound)")
    ax.set_xlabel("number of control points $n_b$")
    ax.set_ylabel("escape energy (J)")
    ax.set_yscale("log")
    # below the axes: inside, it hides curves wherever they are
    ax.legend(fontsize=6.5, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=1,
              frameon=False)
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
        fig.suptitle(_wrap(title, 150), fontsize=8)
    fig.tight_layout()
    return fig
