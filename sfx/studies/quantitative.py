"""The quantitative studies of figure ``fig-quan`` and table ``tab``: the ring on the hook
(27 frames; convergence and planners at frame B) and the band on the wrist (n_b = 3..9).

Every run goes through :func:`sfx.studies.runner.run_many` (result store, joblib
processes). A *configuration* is ``(label, estimator, planner, extra overrides)``; the
paper's method is plain BIT*, sfx's recommended one adds the certified seed path and the
bottleneck refinement (``estimator.seed_path=true estimator.refine=0.5``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

import numpy as np
import pandas as pd

from sfx.result import EscapeResult
from sfx.studies.budgets import StudyBudget
from sfx.studies.runner import run_many
from sfx.studies.scenarios import overrides, row

Configuration = tuple[str, str, str, tuple[str, ...]]

SFX_RECOMMENDED: tuple[str, ...] = ("estimator.seed_path=true", "estimator.refine=0.5")
BITSTAR: Configuration = ("BIT*", "optimal", "bitstar", ())
BITSTAR_SFX: Configuration = ("BIT* + seed + refine (sfx)", "optimal", "bitstar",
                              SFX_RECOMMENDED)
HOOK_ESTIMATORS: tuple[Configuration, ...] = (
    BITSTAR, ("binary", "binary", "rrt", ()), ("conservative", "conservative", "rrt", ()),
)
HOOK_B_CONFIGS: tuple[Configuration, ...] = HOOK_ESTIMATORS + (
    ("Informed RRT*", "optimal", "informed_rrtstar", ()), ("RRT*", "optimal", "rrtstar", ()),
    ("SORRT*", "optimal", "sorrtstar", ()), BITSTAR_SFX,
)
BITSTAR_SEED: Configuration = ("BIT* + seed (sfx)", "optimal", "bitstar",
                               ("estimator.seed_path=true",))
BAND_CONFIGS: tuple[Configuration, ...] = (BITSTAR, BITSTAR_SFX)

# Table `tab` of the paper: deviation from the reference at hook frame B (%), 300 s x 5 runs.
PAPER_TAB: dict[str, tuple[float, float]] = {
    "BIT*": (4.02, 0.61), "binary": (4.53, 1.01), "conservative": (5.54, 0.62),
    "AIT*": (10.33, 0.90), "Informed RRT*": (15.43, 2.53), "RRT*": (18.71, 1.97),
}
NOT_BOUND = "not available in the OMPL Python bindings"


def grid_overrides(scenario: str, frames: Sequence[int], configs: Sequence[Configuration],
                   time_s: float | StudyBudget, seeds: Sequence[int], store: str = "results",
                   iterations: int | None = None) -> list[list[str]]:
    """The overrides of every run of :func:`run_grid`, in its order."""
    return [overrides(scenario, f, c[1], c[2], time_s, s, store, c[3], iterations)
            for c in configs for f in frames for s in seeds]


def run_grid(
    scenario: str, frames: Sequence[int], configs: Sequence[Configuration],
    time_s: float | StudyBudget, seeds: Sequence[int], *, store: str = "results",
    n_jobs: int = 2, progress: bool = True, iterations: int | None = None,
) -> tuple[pd.DataFrame, dict[str, list[EscapeResult]]]:
    """Every (configuration, frame, seed): the tidy rows (with ``method``) and the results
    by ``"<method>@<frame>"`` (for anytime traces). ``time_s``: seconds per run, or the
    study's :class:`~sfx.studies.budgets.StudyBudget` (iteration budgets); with
    ``iterations`` every run has that iteration budget (deterministic) and ``time_s``
    is its safety net."""
    keys = [(c, f, s) for c in configs for f in frames for s in seeds]
    res = run_many(grid_overrides(scenario, frames, configs, time_s, seeds, store, iterations),
                   n_jobs=n_jobs, progress=progress, desc=scenario)
    rows, groups = [], {}
    for (c, f, _), r in zip(keys, res, strict=True):
        rows.append({"method": c[0], **row(r)})
        groups.setdefault(f"{c[0]}@{f}", []).append(r)
    return pd.DataFrame(rows), groups


def frame_references(scenario: str) -> pd.DataFrame:
    """Per frame of ``scenario``: label, reference (J or NaN), its note, and the params."""
    from sfx.config import compose
    from sfx.scenarios import frames_of, load_scene

    cfg = compose([f"scenario={scenario}"]).scenario
    rows = []
    for f in frames_of(cfg):
        scene = load_scene(cfg, f.index)
        try:
            rows.append({"frame": f.index, "label": f.label,
                         "reference": np.nan if scene.reference is None else scene.reference,
                         "reference_note": scene.reference_note, **dict(f.params)})
        finally:
            scene.close()
    return pd.DataFrame(rows)


def per_frame(df: pd.DataFrame, value: str = "escape_energy") -> pd.DataFrame:
    """Per method and frame: mean and std over the runs that found a certified path."""
    d = df.assign(_v=df[value].where(np.isfinite(df[value])))
    g = d.groupby(["method", "frame", "label"], sort=False)
    agg = dict(mean=("_v", "mean"), median=("_v", "median"), std=("_v", "std"),
               found=("_v", "count"), runs=("seed", "count"), reference=("reference", "first"),
               e_start=("e_start", "first"))
    if "over_budget" in d:
        agg["over_budget"] = ("over_budget", "sum")
    out = g.agg(**agg).reset_index()
    out["std"] = out["std"].fillna(0.0)
    out["rel_error_pct"] = 100 * (out["mean"] - out["reference"]) / out["reference"]
    return out


def tuned_overrides(scenario: str, estimator: str = "optimal") -> tuple[str, ...]:
    """sfx's tuned default of a scenario (``conf/tuned/<scenario>_<estimator>.yaml`` and
    ``conf/tuned_planner/<scenario>_<planner>.yaml``) spelled out as overrides, so that a
    study states the configuration it runs (the studies leave the tuned groups out)."""
    from pathlib import Path

    import yaml

    from sfx.config import conf_dir

    out: list[str] = []
    root = Path(conf_dir())
    planner = "bitstar"
    tuned = root / "tuned" / f"{scenario}_{estimator}.yaml"
    if tuned.exists():
        doc = yaml.safe_load(tuned.read_text()) or {}
        for group in ("estimator", "planner"):
            for k, v in (doc.get(group) or {}).items():
                if group == "planner" and k == "name":
                    planner = str(v)
                out.append(f"{group}.{k}={str(v).lower() if isinstance(v, bool) else v}")
    tuned_p = root / "tuned_planner" / f"{scenario}_{planner}.yaml"
    if estimator == "optimal" and tuned_p.exists():  # the others run no `planner` group
        doc = yaml.safe_load(tuned_p.read_text()) or {}
        out += [f"planner.{k}={v}" for k, v in (doc.get("planner") or {}).items()]
    return tuple(out)


def sfx_configuration(scenario: str, estimator: str = "optimal") -> Configuration:
    """sfx's tuned default of ``scenario`` with ``estimator`` (``optimal`` or ``roadmap``),
    as a configuration (label, estimator, planner, overrides); the roadmap's label names
    it (``sfx (roadmap, ...)``) and its planner is ``-``."""
    extra = tuned_overrides(scenario, estimator)
    planner = next((o.split("=", 1)[1] for o in extra if o.startswith("planner.name=")),
                   "bitstar" if estimator == "optimal" else "-")
    shown = ", ".join(o.split(".", 1)[1] for o in extra if not o.startswith("planner.name"))
    if estimator != "optimal":
        shown = f"{estimator}, {shown}" if shown else estimator
    return (f"sfx ({shown})" if shown else "sfx", estimator, planner,
            tuple(o for o in extra if not o.startswith("planner.name")))


def versus_best_known(pf: pd.DataFrame, best: pd.DataFrame, frames: Sequence[int] | None = None,
                      tolerance_j: float = 1e-3) -> pd.DataFrame:
    """Per method and frame: the median, std and found/runs against the best-known value
    (:func:`sfx.studies.best_known.load_table`): ``error_pct`` = 100 (median - best) /
    best, and ``within_5pct`` (also true within ``tolerance_j`` J of a best of 0 J, where
    a relative error means nothing)."""
    b = best.set_index("frame")["best_known_J"]
    d = pf if frames is None else pf[pf["frame"].isin(list(frames))]
    d = d.assign(best_known=d["frame"].map(b))
    with np.errstate(divide="ignore", invalid="ignore"):
        err = 100.0 * (d["median"] - d["best_known"]) / d["best_known"]
        cv = 100.0 * d["std"] / d["mean"]
    within = (err.abs() <= 5.0) | ((d["median"] - d["best_known"]).abs() <= tolerance_j)
    return d.assign(error_pct=err.where(d["best_known"] > 0), std_over_mean_pct=cv.where(
        d["mean"] > 0), within_5pct=within & (d["found"] == d["runs"]))


def trace_matrix(results: Sequence[EscapeResult], grid: np.ndarray,
                 scale: float = 1.0, axis: str = "time_s") -> np.ndarray:
    """Best cost of each run at the points of ``grid`` (inf before its first path) / scale.

    ``axis``: ``time_s`` (grid in seconds) or ``iterations`` (grid in planner iterations:
    deterministic with iteration budgets). The run's certified value closes its trace at
    its wall time or last iteration.
    """
    col = 0 if axis == "time_s" else 1
    out = np.full((len(results), len(grid)), np.inf)
    for i, r in enumerate(results):
        if not r.trace:
            continue
        t = np.array([row_[col] for row_ in r.trace], float)
        c = np.array([row_[2] for row_ in r.trace], float)
        if math.isfinite(r.escape_energy):  # the certified value closes the trace
            end = r.wall_time_s if col == 0 else max(float(t[-1]), float(r.iterations))
            t, c = np.append(t, end), np.append(c, r.escape_energy)
        c = np.minimum.accumulate(c)
        idx = np.searchsorted(t, grid, side="right") - 1
        out[i] = np.where(idx >= 0, c[np.clip(idx, 0, None)], np.inf) / scale
    return out


def convergence_stats(groups: dict[str, Sequence[EscapeResult]], time_s: float,
                      scale: float = 1.0, n: int = 100, axis: str = "time_s") -> pd.DataFrame:
    """Mean and std over runs of the best cost vs time (``axis="time_s"``, up to
    ``time_s`` seconds) or vs planner iterations (``axis="iterations"``, up to the
    largest iteration count of the runs; ``time_s`` unused), where every run has a path;
    ``found``/``runs``: runs with a path at that point, runs in all."""
    if axis == "iterations":
        top = max((max([row_[1] for row_ in r.trace] + [r.iterations]) for rs in groups.values()
                   for r in rs), default=1)
        grid = np.linspace(0.0, float(top), n)
    else:
        grid = np.linspace(0.0, time_s, n)
    col = "time_s" if axis == "time_s" else "iterations"
    rows = []
    for label, results in groups.items():
        m = trace_matrix(results, grid, scale, axis)
        all_found = np.isfinite(m).all(axis=0)
        with np.errstate(invalid="ignore"):
            mean = np.where(all_found, m.mean(axis=0), np.nan)
            std = np.where(all_found, m.std(axis=0), np.nan)
        rows += [{"method": label, col: t, "mean": a, "std": b,
                  "found": int(np.isfinite(m[:, k]).sum()), "runs": len(results)}
                 for k, (t, a, b) in enumerate(zip(grid, mean, std, strict=True))]
    return pd.DataFrame(rows)


def planner_table(df: pd.DataFrame) -> pd.DataFrame:
    """Table ``tab``: deviation from the reference (%) per planner, ours beside the paper's."""
    rows = []
    for method, d in df.groupby("method", sort=False):
        err = 100 * d["rel_error"].dropna()
        rows.append({"planner": method, "sfx_mean_pct": err.mean() if len(err) else np.nan,
                     "sfx_std_pct": err.std(ddof=0) if len(err) else np.nan,
                     "found": f"{len(err)}/{len(d)}",
                     "paper_mean_pct": PAPER_TAB.get(method, (np.nan,))[0],
                     "paper_std_pct": PAPER_TAB.get(method, (np.nan, np.nan))[1],
                     "note": "sfx's recommended configuration" if "sfx" in method else ""})
    rows.insert(3, {"planner": "AIT*", "sfx_mean_pct": np.nan, "sfx_std_pct": np.nan,
                    "found": "-", "paper_mean_pct": PAPER_TAB["AIT*"][0],
                    "paper_std_pct": PAPER_TAB["AIT*"][1], "note": NOT_BOUND})
    return pd.DataFrame(rows)


def band_table(df: pd.DataFrame, best: pd.DataFrame | None = None) -> pd.DataFrame:
    """Per n_b: DoF, the paper's reference and the best-known value (with how it was
    found), and per configuration our median, std, found/runs and error (%) against the
    best-known value (and against the paper's reference, an upper bound)."""
    p = per_frame(df)
    out = p[p["method"] == p["method"].iloc[0]][["frame", "label", "reference"]].copy()
    out.insert(2, "n_b", [int(lbl[1:]) for lbl in out["label"]])
    out.insert(3, "dof", 3 * out["n_b"])
    if best is not None:
        b = best.set_index("frame")
        out["best_known"] = out["frame"].map(b["best_known_J"]).to_numpy()
        out["best_known_by"] = out["frame"].map(b["found_by"]).to_numpy()
        out["best_vs_reference_pct"] = 100 * (out["best_known"] - out["reference"]) / out[
            "reference"]
    for method, d in p.groupby("method", sort=False):
        d = d.set_index("frame").loc[out["frame"]]
        tag = "sfx" if method.startswith("sfx") else re.sub(r"[^a-z0-9]+", "_",
                                                             method.lower()).strip("_")
        out[f"{tag}_median"] = d["median"].to_numpy()
        out[f"{tag}_std"] = d["std"].to_numpy()
        out[f"{tag}_found"] = [f"{a}/{b}" for a, b in zip(d["found"], d["runs"], strict=True)]
        if best is not None:
            out[f"{tag}_vs_best_pct"] = (100 * (d["median"].to_numpy() - out["best_known"])
                                         / out["best_known"])
        out[f"{tag}_vs_reference_pct"] = d["rel_error_pct"].to_numpy()
    return out.reset_index(drop=True)


def hook_frames(profile: str | object, n_frames: int = 27, b_index: int = 13) -> list[int]:
    """The frames of the hook curve at a profile: every ``hook_frame_step``-th and B."""
    from sfx.studies.budgets import profile_config

    prof = profile_config(profile)
    return sorted(set(range(0, n_frames, prof.hook_frame_step)) | {b_index})


def planned_hook_runs(profile: str) -> int:
    """Runs the hook notebook asks for at ``profile``: the frames curve and frame B."""
    from sfx.studies.budgets import profile_config

    prof = profile_config(profile)
    return (len(hook_frames(prof)) * len(HOOK_ESTIMATORS) * prof.hook_seeds
            + len(HOOK_B_CONFIGS) * prof.hook_b_seeds)
