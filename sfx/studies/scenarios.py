"""Frame-by-frame studies of the manipulation scenarios (one run per frame and seed).

    python -m sfx.studies.scenarios hook --time 20 --seeds 0        # BIT*, every frame
    python -m sfx.studies.scenarios band --time 60 --seeds 0 1 2 --extra estimator.refine=0.5

Runs go through the result store (resumable, skipped when stored) on joblib processes;
the table is written to ``reports/scenarios/<name>-<estimator>-<planner>-<time>s.{md,csv}``
with its budget, runs and seeds in the caption.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from sfx.result import EscapeResult
from sfx.studies.budgets import StudyBudget
from sfx.studies.runner import run_many


def overrides(scenario: str, frame: int, estimator: str, planner: str,
              time_s: float | StudyBudget, seed: int, store: str,
              extra: Sequence[str] = (), iterations: int | None = None) -> list[str]:
    """The overrides of one run; ``time_s``: seconds per run or a study's
    :class:`~sfx.studies.budgets.StudyBudget` (iteration budgets by method); with
    ``iterations`` (a plain float ``time_s``) an iteration budget (``budget.iterations``)
    and ``time_s`` its wall-clock safety net."""
    budget = (time_s.overrides(estimator, planner) if isinstance(time_s, StudyBudget)
              else [f"budget.time_s={time_s}"])
    if iterations is not None and not isinstance(time_s, StudyBudget):
        budget.append(f"budget.iterations={int(iterations)}")
    o = [f"scenario={scenario}", f"frame={frame}", f"estimator={estimator}", *budget,
         f"seed={seed}", f"store={store}"]
    if planner not in (None, "-"):  # the roadmap has no planner
        o.append(f"planner={planner}" if estimator == "optimal"
                 else f"estimator.planner={planner}")
    return o + list(extra)


def first_solution_s(r: EscapeResult) -> float:
    return next((float(t) for t, _, c in r.trace if math.isfinite(c)), math.inf)


def row(r: EscapeResult) -> dict:
    ref = r.reference
    rel = (r.escape_energy - ref) / ref if ref and math.isfinite(r.escape_energy) else np.nan
    return {
        "scenario": r.scenario, "frame": r.frame, "label": r.frame_label,
        "estimator": r.estimator, "planner": r.planner or "-", "seed": r.seed,
        "e_start": r.e_start, "escape_energy": r.escape_energy, "certified": r.certified,
        "normalised": r.escape_energy / r.energy_scale, "unit": r.unit,
        "reference": np.nan if ref is None else ref, "rel_error": rel,
        "lower_bound": np.nan if r.lower_bound is None else r.lower_bound,
        "lower_bound_kind": r.lower_bound_kind or "-",
        "first_solution_s": first_solution_s(r), "wall_time_s": r.wall_time_s,
        "validity_checks": r.n_validity_checks, "iterations": r.iterations,
        "over_budget": bool(r.over_budget), "budget_overrun_s": r.budget_overrun_s,
        "seed_path": r.seed_path, "config_hash": r.config_hash,
    }


def run_frames(
    scenario: str,
    *,
    frames: Sequence[int] | None = None,
    estimator: str = "optimal",
    planner: str = "bitstar",
    time_s: float = 20.0,
    seeds: Sequence[int] = (0,),
    extra: Sequence[str] = (),
    store: str = "results",
    n_jobs: int = 2,
    progress: bool = True,
) -> pd.DataFrame:
    """One row per (frame, seed) of ``scenario`` (every frame when ``frames`` is None)."""
    from sfx.config import compose
    from sfx.scenarios import frames_of

    if frames is None:
        frames = range(len(frames_of(compose([f"scenario={scenario}"]).scenario)))
    keys = [(f, s) for f in frames for s in seeds]
    res = run_many([overrides(scenario, f, estimator, planner, time_s, s, store, extra)
                    for f, s in keys], n_jobs=n_jobs, progress=progress, desc=scenario)
    return pd.DataFrame([row(r) for r in res])


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per frame: median certified escape energy over seeds, and its spread."""
    g = df.groupby(["frame", "label"], sort=True)
    out = g.agg(e_start=("e_start", "first"), median=("escape_energy", "median"),
                min=("escape_energy", "min"), max=("escape_energy", "max"),
                normalised=("normalised", "median"), unit=("unit", "first"),
                reference=("reference", "first"), runs=("seed", "count"),
                all_certified=("certified", "all"),
                first_solution_s=("first_solution_s", "median")).reset_index()
    out["rel_error"] = (out["median"] - out["reference"]) / out["reference"]
    return out


def _tag(override: str) -> str:
    """A file-name-safe tag of an override: ``estimator.refine=0.5`` -> ``refine0p5``."""
    key, _, value = override.partition("=")
    key = key.split(".")[-1]
    return re.sub(r"[^A-Za-z0-9_]", "", key + value.replace(".", "p"))


def main(argv: list[str] | None = None) -> int:
    from sfx.errors import SfxError
    from sfx.reports import write_table

    ap = argparse.ArgumentParser(prog="python -m sfx.studies.scenarios")
    ap.add_argument("scenario")
    ap.add_argument("--frames", type=int, nargs="*", default=None)
    ap.add_argument("--estimator", default="optimal")
    ap.add_argument("--planner", default="bitstar")
    ap.add_argument("--time", type=float, default=20.0)
    ap.add_argument("--seeds", type=int, nargs="*", default=[0])
    ap.add_argument("--extra", nargs="*", default=[], help="more Hydra overrides")
    ap.add_argument("--store", default="results")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="reports/scenarios")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    try:
        df = run_frames(a.scenario, frames=a.frames, estimator=a.estimator, planner=a.planner,
                        time_s=a.time, seeds=a.seeds, extra=a.extra, store=a.store,
                        n_jobs=a.jobs, progress=not a.no_progress)
    except SfxError as err:
        sys.stderr.write(f"error: {err}\n")
        return 2
    tag = "-".join([a.scenario, a.estimator, a.planner, f"{a.time:g}s"]
                   + [_tag(e) for e in a.extra])
    caption = (f"{a.scenario}: {a.estimator}/{a.planner}, budget {a.time:g} s per run, "
               f"seeds {a.seeds}, {len(df)} runs{' (' + ' '.join(a.extra) + ')' if a.extra else ''}"
               ". escape_energy: certified upper bound (J); normalised: in the scenario's "
               "unit; rel_error against the scenario's reference where it has one.")
    out = Path(a.out)
    write_table(df, out / f"{tag}-runs", caption)
    s = summary(df)
    write_table(s, out / tag, caption)
    with pd.option_context("display.width", 200, "display.max_rows", 200):
        sys.stdout.write(s.to_string(index=False) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
