"""Figure ``fig-additional-scenarios``, part 1: the fish on a fishing hook, the Rubik cube
between two grippers and the 2D snap lock, escape energy over frames with four key frames.

Every run goes through :func:`sfx.studies.quantitative.run_grid` (result store, joblib
processes) with the configuration spelled out here: BIT* from the best certified seed
path (the model's motions and the scenario's scripted escapes) with a share of the budget
refining the bottleneck (:data:`REFINE`), at the profile's budget per scenario
(``<name>_iterations`` planner iterations, deterministic, with ``<name>_time_s`` as a
wall-clock safety net; the paper profile runs the paper's time budgets instead, with its
samples per batch). A run without a certified path has escape energy inf; no frame ever
shows it as a number: tables and figures label it :data:`CAGE_LABEL`, and add that the
cage is proved where the scene proves one (the cube's inscribed-ball flood fill).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

SCENARIOS = ("hookfish", "cube", "snaplock")
"""The scenarios of this part of the figure (the deformable ones are issue 14's)."""
CAGE_LABEL = "suspected cage (no certified path within budget)"
PROVED = "caged (proved: inscribed ball)"
REFINE = {"hookfish": 0.5, "cube": 0.5, "snaplock": 0.9}
"""Share of the budget spent refining the bottleneck (sfx's tuned defaults, conf/tuned)."""
PAPER_SPB = {"hookfish": 2000, "cube": 5000, "snaplock": 1000}
"""BIT*'s samples per batch in the paper's tab-scenarios (its "hook", "cube", "lock")."""
SPB = 100
"""Samples per batch at the quick and smoke profiles (sfx's tuned default)."""
PAPER_COLUMN = {"hookfish": "hook", "cube": "cube", "snaplock": "lock"}


def status(escape_energy: float, proved_cage: bool) -> str:
    """What a frame's result is: ``certified``, or the cage label (never a number)."""
    if math.isfinite(escape_energy):
        return "certified"
    return CAGE_LABEL + ("; " + PROVED if proved_cage else "")


def budget(profile: Any, name: str) -> dict[str, Any]:
    """The profile's budget of scenario ``name``: time_s (s), iterations (or None), seeds."""
    return {"time_s": float(getattr(profile, f"{name}_time_s")),
            "iterations": getattr(profile, f"{name}_iterations"),
            "seeds": int(getattr(profile, f"{name}_seeds"))}


def configuration(profile: Any, name: str) -> tuple[str, str, str, tuple[str, ...]]:
    """``(label, estimator, planner, overrides)`` of the runs of scenario ``name``."""
    b = budget(profile, name)
    spb = PAPER_SPB[name] if profile.name == "paper" else SPB
    extra = ("estimator.seed_path=true", f"estimator.refine={REFINE[name]}",
             f"planner.samples_per_batch={spb}")
    if b["iterations"] is not None:
        extra += (f"budget.iterations={int(b['iterations'])}",)
    return ("BIT* + seed + refine (sfx)", "optimal", "bitstar", extra)


def frame_info(name: str) -> pd.DataFrame:
    """Per frame of ``name``: label, params, reference (J or NaN), lower bound (J), cage
    flag, reporting scale and unit (the snap lock reports mJ)."""
    from sfx.config import compose
    from sfx.scenarios import frames_of, load_scene

    cfg = compose([f"scenario={name}"]).scenario
    fs = frames_of(cfg)
    rows = []
    for f in fs:
        with load_scene(cfg, f.index, frames=fs) as scene:
            rows.append({**dict(f.params), "frame": f.index, "label": f.label,
                         "reference": np.nan if scene.reference is None else scene.reference,
                         "lower_bound": float(scene.info.get("lower_bound", 0.0)),
                         "caged": bool(scene.info.get("caged", False)),
                         "e_start": scene.problem.e_start, "scale": scene.energy_scale,
                         "unit": scene.unit, "dof": scene.problem.model.n_dof})
    return pd.DataFrame(rows)


def key_frames(info: pd.DataFrame) -> dict[str, int]:
    """The frames labelled A-D."""
    return {r.label: int(r.frame) for r in info.itertuples() if r.label in ("A", "B", "C", "D")}


def frames_to_run(info: pd.DataFrame, step: int) -> list[int]:
    """Every ``step``-th frame, the last one and the key frames."""
    n = len(info)
    return sorted(set(range(0, n, max(1, step))) | {n - 1} | set(key_frames(info).values()))


def run(name: str, profile: Any, frames: Sequence[int], *, store: str = "results",
        n_jobs: int = 2, progress: bool = True) -> pd.DataFrame:
    """Every (frame, seed) of scenario ``name`` at the profile's budget: tidy rows."""
    from sfx.studies.quantitative import run_grid

    b = budget(profile, name)
    df, _ = run_grid(name, list(frames), [configuration(profile, name)], b["time_s"],
                     list(range(b["seeds"])), store=store, n_jobs=n_jobs, progress=progress)
    return df


def per_frame(runs: pd.DataFrame, info: pd.DataFrame) -> pd.DataFrame:
    """Per frame: mean and std over the runs with a certified path (J), found/runs, the
    reference and lower bound, and the status (certified, or the cage label)."""
    d = runs.assign(_v=runs["escape_energy"].where(np.isfinite(runs["escape_energy"])))
    g = d.groupby(["frame", "label"], sort=True)
    out = g.agg(mean=("_v", "mean"), std=("_v", "std"), min=("_v", "min"), max=("_v", "max"),
                found=("_v", "count"), runs=("seed", "count"),
                wall_time_s=("wall_time_s", "sum")).reset_index()
    out["std"] = out["std"].fillna(0.0)
    cols = ["frame", "reference", "lower_bound", "caged", "e_start", "scale", "unit"]
    out = out.merge(info[cols], on="frame", how="left")
    out["status"] = [status(m if f > 0 else math.inf, bool(c))
                     for m, f, c in zip(out["mean"], out["found"], out["caged"], strict=True)]
    out["spread"] = out["max"] - out["min"]
    return out


def shown_table(per: pd.DataFrame) -> pd.DataFrame:
    """The per-frame table as printed: energies in the scenario's unit as text, the cage
    label in place of a number where no run certified a path."""
    unit = per["unit"].iloc[0]
    scale = float(per["scale"].iloc[0])

    def fmt(v: float) -> str:
        return "-" if not np.isfinite(v) else f"{v / scale:.4g}"

    rows = []
    for r in per.itertuples():
        value = (f"{r.mean / scale:.4g} +- {r.std / scale:.2g}" if r.found else r.status)
        rows.append({"frame": r.frame, "label": r.label, f"escape energy ({unit})": value,
                     "found/runs": f"{r.found}/{r.runs}", f"reference ({unit})": fmt(r.reference),
                     f"lower bound ({unit})": fmt(r.lower_bound), "status": r.status})
    return pd.DataFrame(rows)


def draw_curve(ax: Any, per: pd.DataFrame, keys: dict[str, int], caption: str = "") -> Any:
    """Mean and std over runs vs frame, the reference (dashed) and lower bound (dotted),
    frames without a certified path marked at the top as cages, key frames A-D."""
    unit, scale = per["unit"].iloc[0], float(per["scale"].iloc[0])
    found = per["found"] > 0  # the line breaks where no run certified a path
    x = per["frame"]
    m = (per["mean"] / scale).where(found)
    s = (per["std"] / scale).where(found)
    line, = ax.plot(x, m, "o-", ms=3, label="BIT* + seed + refine (sfx): mean")
    ax.fill_between(x, m - s, m + s, color=line.get_color(), alpha=0.25, label="+- std")
    if per["reference"].notna().any():
        ax.plot(per["frame"], per["reference"] / scale, "k--", lw=1, label="reference")
    if (per["lower_bound"] > 0).any():
        ax.plot(per["frame"], per["lower_bound"] / scale, ":", color="tab:green", lw=1.2,
                label="lower bound")
    cages = per[per["found"] == 0]
    if len(cages):
        peak = float(np.nanmax(m)) if found.any() else 0.0
        top = 1.15 * peak if peak > 0 else 1.0
        for f, proved in zip(cages["frame"], cages["caged"], strict=True):
            ax.axvspan(f - 0.5, f + 0.5, color="tab:red" if proved else "tab:orange",
                       alpha=0.15, lw=0)
        ax.plot(cages["frame"], np.full(len(cages), top), "x", color="tab:red",
                label="no certified path: suspected cage (shaded red: proved)")
    for label, i in keys.items():
        ax.axvline(i, color="gray", lw=0.7, ls=":")
        ax.annotate(label, (i, 1.0), xycoords=("data", "axes fraction"), ha="center",
                    va="bottom", fontsize=8)
    ax.set_xlabel("frame")
    ax.set_ylabel(f"escape energy ({unit})")
    ax.legend(fontsize=6, loc="best")
    ax.grid(alpha=0.3)
    if caption:
        import textwrap

        ax.set_title(textwrap.fill(caption, 110), fontsize=7, pad=14)
    return ax


def figure(per: pd.DataFrame, keys: dict[str, int], pictures: dict[str, Path],
           title: str = "", caption: str = "") -> Any:
    """The curve with the four key frames beside it (like ``fig-qual``)."""
    from sfx import plots

    return plots.key_frames_figure(lambda ax: draw_curve(ax, per, keys, caption), pictures,
                                   title=title)


def render_key_frames(name: str, keys: dict[str, int], out_dir: str | Path) -> dict[str, Path]:
    """A picture of each key frame's start: ``<out_dir>/<name>-<K>.png``."""
    from sfx.studies.qualitative import render_key_frames as render

    return render(name, keys, out_dir)


def summary(name: str, runs: pd.DataFrame, per: pd.DataFrame, info: pd.DataFrame,
            profile: Any) -> dict[str, Any]:
    """Numbers for the closing note: frames, DoF, escape-energy range over frames (J),
    fraction of runs certified, seed spread (J), compute (s)."""
    finite = runs[np.isfinite(runs["escape_energy"])]
    open_frames = info[~info["caged"]]["frame"]
    runs_open = runs[runs["frame"].isin(open_frames)]
    b = budget(profile, name)
    return {
        "scenario": name, "paper_column": PAPER_COLUMN[name], "n_frames": int(len(info)),
        "frames_run": int(runs["frame"].nunique()), "dof": int(info["dof"].iloc[0]),
        "unit": str(info["unit"].iloc[0]), "scale": float(info["scale"].iloc[0]),
        "runs": int(len(runs)), "certified": int(runs["certified"].sum()),
        "certified_fraction": float(runs["certified"].mean()) if len(runs) else 0.0,
        "certified_fraction_open_frames": (float(runs_open["certified"].mean())
                                           if len(runs_open) else math.nan),
        "proved_cages": int(info["caged"].sum()),
        "frames_without_path": [int(f) for f in per[per["found"] == 0]["frame"]],
        "energy_min_J": float(finite["escape_energy"].min()) if len(finite) else math.nan,
        "energy_max_J": float(finite["escape_energy"].max()) if len(finite) else math.nan,
        "seed_spread_max_J": float(per["spread"].max()) if per["found"].any() else math.nan,
        "seed_spread_mean_J": float(per["spread"].mean()) if per["found"].any() else math.nan,
        "compute_s": float(runs["wall_time_s"].sum()), "budget": b,
        "configuration": list(configuration(profile, name)[3]),
        "key_mean_J": {k: float(per.set_index("frame").loc[i, "mean"])
                       if per.set_index("frame").loc[i, "found"] else "suspected cage"
                       for k, i in key_frames(info).items()
                       if i in set(per["frame"])},
    }
