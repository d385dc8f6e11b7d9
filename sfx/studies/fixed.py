"""The appendix's fixed ellipse instance (exact escape energy 0.85): every estimator
against the exact value, with the grid's certified bracket as the reference."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from sfx.result import EscapeResult
from sfx.scenarios.ellipses import FIXED_INSTANCE_ESCAPE_ENERGY
from sfx.studies.runner import run_many

ESTIMATORS: tuple[tuple[str, str], ...] = (
    ("optimal", "bitstar"), ("optimal", "rrtstar"), ("optimal", "informed_rrtstar"),
    ("conservative", "rrt"), ("binary", "rrt"),
)


def _overrides(estimator: str, planner: str, seed: int, time_s: float, store: str):
    o = ["scenario=ellipses", "scenario.instance=fixed", f"estimator={estimator}",
         f"seed={seed}", f"budget.time_s={time_s}", f"store={store}"]
    o.append(f"planner={planner}" if estimator == "optimal" else f"estimator.planner={planner}")
    return o


def run_fixed(
    seeds: Sequence[int], time_s: float, *, estimators=ESTIMATORS, store: str = "results",
    n_jobs: int = 2, progress: bool = True,
) -> tuple[pd.DataFrame, EscapeResult, dict[str, list[EscapeResult]]]:
    """One row per (estimator, planner, seed); the grid result; results by estimator."""
    keys = [(e, p, s) for e, p in estimators for s in seeds]
    res = run_many([_overrides(e, p, s, time_s, store) for e, p, s in keys], n_jobs=n_jobs,
                   progress=progress, desc="fixed instance")
    grid = run_many([["scenario=ellipses", "scenario.instance=fixed", "estimator=grid",
                      f"store={store}"]], n_jobs=1, progress=False)[0]
    e = FIXED_INSTANCE_ESCAPE_ENERGY
    rows = [{
        "estimator": k[0], "planner": k[1], "seed": k[2], "escape_energy": r.escape_energy,
        "C_bar": r.escape_energy / e, "certified": r.certified, "lower_bound": r.lower_bound,
        "lower_bound_kind": r.lower_bound_kind, "time_to_2pct_s": time_to(r, 1.02 * e),
        "wall_time_s": r.wall_time_s, "validity_checks": r.n_validity_checks,
    } for k, r in zip(keys, res, strict=True)]
    groups: dict[str, list[EscapeResult]] = {}
    for k, r in zip(keys, res, strict=True):
        groups.setdefault(f"{k[0]}/{k[1]}", []).append(r)
    return pd.DataFrame(rows), grid, groups


def time_to(r: EscapeResult, value: float) -> float:
    """First time the anytime trace is at or below ``value`` (inf if never)."""
    for t, _, c in r.trace:
        if c <= value:
            return float(t)
    return float("inf")


def fixed_table(df: pd.DataFrame, grid: EscapeResult) -> pd.DataFrame:
    """Median / worst C-bar per estimator, the issue's targets, and the grid row."""
    g = df.groupby(["estimator", "planner"], sort=False)
    t = g["C_bar"].agg(median="median", worst="max", best="min", runs="count").reset_index()
    t["median_time_to_2pct_s"] = g["time_to_2pct_s"].median().to_numpy()
    t["all_certified"] = g["certified"].all().to_numpy()
    t["target_median"] = np.where(t["estimator"] == "optimal", 1.005, 1.05)
    t["meets_target"] = (t["median"] <= t["target_median"]) & (t["best"] >= 0.849 / 0.85)
    e = FIXED_INSTANCE_ESCAPE_ENERGY
    grid_row = pd.DataFrame([{
        "estimator": "grid", "planner": "-", "median": grid.escape_energy / e,
        "worst": grid.escape_energy / e, "best": (grid.lower_bound or np.nan) / e, "runs": 1,
        "median_time_to_2pct_s": grid.wall_time_s, "all_certified": grid.certified,
        "target_median": 1.002, "meets_target": abs(grid.escape_energy / e - 1) <= 2e-3
        and grid.wall_time_s < 2.0,
    }])
    return pd.concat([t, grid_row], ignore_index=True)
