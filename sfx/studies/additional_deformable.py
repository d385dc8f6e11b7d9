"""Figure ``fig-additional-scenarios``, deformable part (with the ``tab-scenarios`` rows):
the radish band, the starfish in a bowl and the rope loop of blood bags, escape energy
over frames, mean and spread over runs, key frames A-D rendered beside the curve.

Every run is sfx's recommended configuration with the paper's planner of the scenario
(``tab-scenarios``: BIT* for the radish and the starfish, RRT* for the rope): the
planner starts from the best certified seed path, the scenario's scripted escape among
them (``estimator.seed_path=true``), and half of the budget lowers the found path's
bottleneck (``estimator.refine=0.5``). Budgets are deterministic iteration budgets with a
wall-clock safety net (:data:`BUDGETS`, per profile); with a fixed seed a run gives the
same value on any machine. The paper profile runs the paper's time budgets and runs.

Each frame carries ``scripted_bound``: the certified cost of its scripted escape (the
radish band pushed off the tips, the starfish lifted over the rim, the rope loop slid off
the fingers or lifted out), an upper bound that no run can exceed (it is one of the
seeds); :func:`summary` reports the gap between the runs and it at the key frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["BUDGETS", "PLANNERS", "SCENARIOS", "StudyBudget", "budget", "configuration",
           "frame_info", "frames_to_run", "key_frames", "render_key_frames", "run",
           "summary"]

SCENARIOS = ("radish", "starfish", "rope")
PLANNERS = {"radish": "bitstar", "starfish": "bitstar", "rope": "rrtstar"}
"""The paper's planner per scenario (``tab-scenarios``)."""
PAPER_SPB = {"radish": 1000, "starfish": 2000}
"""The paper's BIT* samples per batch (``tab-scenarios`` s.p.b.)."""


@dataclass(frozen=True)
class StudyBudget:
    """The budget of one scenario at one profile.

    Attributes
    ----------
    iterations : planner iterations per run (half of them refine the bottleneck); None:
        the time budget alone decides (the paper profile).
    time_s : wall-clock budget per run, s (the safety net of an iteration budget).
    seeds : runs per frame (seeds 0..n-1).
    frame_step : every n-th frame (and the key frames A-D).
    samples_per_batch : BIT*'s batch size (unused by RRT*).
    """

    iterations: int | None
    time_s: float
    seeds: int
    frame_step: int
    samples_per_batch: int = 100


BUDGETS: dict[str, dict[str, StudyBudget]] = {
    "smoke": {"radish": StudyBudget(60, 20.0, 1, 6), "starfish": StudyBudget(40, 20.0, 1, 19),
              "rope": StudyBudget(60, 20.0, 1, 8)},
    "quick": {"radish": StudyBudget(300, 30.0, 2, 2), "starfish": StudyBudget(100, 30.0, 2, 8),
              "rope": StudyBudget(200, 30.0, 2, 4)},
    # tab-scenarios: radish 300 s (runs "-": 5 here), starfish 200 s x 6, rope 200 s x 16
    "paper": {"radish": StudyBudget(None, 300.0, 5, 1, 1000),
              "starfish": StudyBudget(None, 200.0, 6, 1, 2000),
              "rope": StudyBudget(None, 200.0, 16, 1)},
}


def budget(profile: str, scenario: str) -> StudyBudget:
    """The study budget of ``scenario`` at ``profile`` (smoke, quick, paper)."""
    from sfx.errors import InvalidConfig, UnknownName

    if profile not in BUDGETS:
        raise UnknownName("profile", profile, BUDGETS)
    if scenario not in BUDGETS[profile]:
        raise InvalidConfig("scenario", scenario, f"one of {list(SCENARIOS)}")
    return BUDGETS[profile][scenario]


def configuration(scenario: str, b: StudyBudget) -> tuple[str, str, str, tuple[str, ...]]:
    """The run configuration ``(label, estimator, planner, overrides)``."""
    planner = PLANNERS[scenario]
    extra = ["estimator.seed_path=true", "estimator.refine=0.5"]
    if b.iterations is not None:
        extra.append(f"budget.iterations={b.iterations}")
    if planner == "bitstar":
        extra.append(f"planner.samples_per_batch={b.samples_per_batch}")
    name = {"bitstar": "BIT*", "rrtstar": "RRT*"}[planner]
    return (f"{name} + seed + refine (sfx)", "optimal", planner, tuple(extra))


def frame_info(scenario: str) -> pd.DataFrame:
    """Per frame: label and params (start energy, scripted bound, ...)."""
    from sfx.config import compose
    from sfx.scenarios import frames_of

    fs = frames_of(compose([f"scenario={scenario}"]).scenario)
    return pd.DataFrame([{"frame": f.index, "label": f.label, **dict(f.params)} for f in fs])


def key_frames(info: pd.DataFrame) -> dict[str, int]:
    """The frames labelled A-D (label -> index)."""
    return {str(r.label): int(r.frame) for r in info.itertuples() if r.label in ("A", "B", "C", "D")}


def frames_to_run(n_frames: int, step: int, keys: dict[str, int]) -> list[int]:
    """Every ``step``-th frame, the last one and the key frames."""
    return sorted(set(range(0, n_frames, max(1, step))) | {n_frames - 1} | set(keys.values()))


def run(scenario: str, profile: str, store: str = "results", n_jobs: int = 2,
        progress: bool = True) -> tuple[pd.DataFrame, dict]:
    """Run the study of ``scenario`` at ``profile``: the tidy runs (with ``method`` and
    ``scripted_bound``) and a description of what ran."""
    from sfx.studies.quantitative import run_grid

    b = budget(profile, scenario)
    info = frame_info(scenario)
    keys = key_frames(info)
    frames = frames_to_run(len(info), b.frame_step, keys)
    cfg = configuration(scenario, b)
    runs, _ = run_grid(scenario, frames, [cfg], b.time_s, list(range(b.seeds)), store=store,
                       n_jobs=n_jobs, progress=progress)
    runs = runs.merge(info[["frame", "scripted_bound"]], on="frame", how="left")
    what = {"scenario": scenario, "profile": profile, "frames": frames, "keys": keys,
            "n_frames": len(info), "seeds": list(range(b.seeds)), "method": cfg[0],
            "planner": cfg[2], "overrides": list(cfg[3]), "time_s": b.time_s,
            "iterations": b.iterations}
    return runs, what


def per_frame(runs: pd.DataFrame) -> pd.DataFrame:
    """Per frame: mean and std over the runs with a certified path, found/runs, the
    scripted bound and the mean's gap below it (J)."""
    from sfx.studies.quantitative import per_frame as pf

    out = pf(runs.assign(reference=runs["scripted_bound"]))
    out = out.rename(columns={"reference": "scripted_bound"}).drop(columns=["rel_error_pct"])
    out["gap_J"] = out["scripted_bound"] - out["mean"]
    return out


def summary(runs: pd.DataFrame, what: dict, model_dof: int) -> dict:
    """The numbers of the closing note: frames, DoF, escape-energy range over frames,
    fraction certified, seed spread, the gap to the scripted bound at the key frames and
    the compute spent."""
    p = per_frame(runs).set_index("frame")
    finite = p["mean"].replace([np.inf, -np.inf], np.nan).dropna()
    keys = what["keys"]
    return {
        **{k: what[k] for k in ("scenario", "profile", "n_frames", "frames", "keys", "seeds",
                                "method", "planner", "overrides", "time_s", "iterations")},
        "dof": int(model_dof), "runs": int(len(runs)),
        "certified_fraction": float(runs["certified"].mean()) if len(runs) else math.nan,
        "escape_energy_min": float(finite.min()) if len(finite) else math.nan,
        "escape_energy_max": float(finite.max()) if len(finite) else math.nan,
        "seed_spread_max": float(p["std"].max()) if len(p) else math.nan,
        "seed_spread_mean": float(p["std"].mean()) if len(p) else math.nan,
        "compute_s": float(runs["wall_time_s"].sum()),
        "key_frames": {k: {"frame": i, "mean": float(p.loc[i, "mean"]),
                           "std": float(p.loc[i, "std"]),
                           "scripted_bound": float(p.loc[i, "scripted_bound"]),
                           "gap": float(p.loc[i, "gap_J"])} for k, i in keys.items()
                       if i in p.index},
        "at_or_below_scripted_bound": bool(
            (runs["escape_energy"] <= runs["scripted_bound"] + 1e-9).all()),
    }


def render_key_frames(scenario: str, keys: dict[str, int], out_dir: str | Path,
                      width: int = 360, height: int = 270) -> dict[str, Path]:
    """A picture of each key frame's start: ``<out_dir>/<scenario>-<K>.png``."""
    from sfx.studies.qualitative import render_key_frames as render

    return render(scenario, keys, out_dir, width, height)


def figure(per: pd.DataFrame, keys: dict[str, int], pictures: dict[str, Path], title: str,
           unit: str = "J"):
    """The curve (mean and std over runs; the scripted bound dashed) above the four key
    frames."""
    from sfx import plots

    refs = per[["frame", "scripted_bound"]].rename(columns={"scripted_bound": "reference"})
    return plots.key_frames_figure(
        lambda ax: plots.frames_curve(per, refs, keys, ax=ax, ylabel=f"escape energy ({unit})",
                                      ref_label="scripted escape (upper bound)"),
        {k: str(v) for k, v in pictures.items()}, title=title)
