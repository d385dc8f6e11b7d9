"""The appendix's fixed ellipse instance (exact escape energy 0.85): every estimator
against the exact value, with the grid's certified bracket as the reference."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from sfx.result import EscapeResult
from sfx.scenarios.ellipses import FIXED_INSTANCE_ESCAPE_ENERGY
from sfx.studies.budgets import StudyBudget, as_budget
from sfx.studies.runner import run_many

ESTIMATORS: tuple[tuple[str, str], ...] = (
    ("optimal", "bitstar"), ("optimal", "rrtstar"), ("optimal", "informed_rrtstar"),
    ("conservative", "rrt"), ("binary", "rrt"),
)


def run_overrides(estimator: str, planner: str, seed: int, budget: StudyBudget | float,
                  store: str = "results") -> list[str]:
    """The overrides of one run of the study (the fixed instance)."""
    o = ["scenario=ellipses", "scenario.instance=fixed", f"estimator={estimator}",
         f"seed={seed}", *as_budget(budget, "fixed").overrides(estimator, planner),
         f"store={store}"]
    o.append(f"planner={planner}" if estimator == "optimal" else f"estimator.planner={planner}")
    return o


GRID_OVERRIDES = ("scenario=ellipses", "scenario.instance=fixed", "estimator=grid")
"""The grid reference of the fixed instance (800^2 cells, the estimator's default)."""


def run_fixed(
    seeds: Sequence[int], budget: StudyBudget | float, *, estimators=ESTIMATORS,
    store: str = "results", n_jobs: int = 2, progress: bool = True,
) -> tuple[pd.DataFrame, EscapeResult, dict[str, list[EscapeResult]]]:
    """One row per (estimator, planner, seed); the grid result; results by estimator.

    ``budget``: the study's :class:`~sfx.studies.budgets.StudyBudget` or seconds per run.
    """
    keys = [(e, p, s) for e, p in estimators for s in seeds]
    res = run_many([run_overrides(e, p, s, budget, store) for e, p, s in keys], n_jobs=n_jobs,
                   progress=progress, desc="fixed instance")
    grid = run_many([[*GRID_OVERRIDES, f"store={store}"]], n_jobs=1, progress=False)[0]
    e = FIXED_INSTANCE_ESCAPE_ENERGY
    rows = [{
        "estimator": k[0], "planner": k[1], "seed": k[2], "escape_energy": r.escape_energy,
        "C_bar": r.escape_energy / e, "certified": r.certified, "lower_bound": r.lower_bound,
        "lower_bound_kind": r.lower_bound_kind,
        "iterations_to_2pct": reach(r, 1.02 * e, "iterations"),
        "time_to_2pct_s": reach(r, 1.02 * e, "time_s"), "iterations": r.iterations,
        "validity_checks": r.n_validity_checks, "wall_time_s": r.wall_time_s,
        "config_hash": r.config_hash,
    } for k, r in zip(keys, res, strict=True)]
    groups: dict[str, list[EscapeResult]] = {}
    for k, r in zip(keys, res, strict=True):
        groups.setdefault(f"{k[0]}/{k[1]}", []).append(r)
    return pd.DataFrame(rows), grid, groups


def reach(r: EscapeResult, value: float, axis: str = "time_s") -> float:
    """First time (s; ``axis="time_s"``) or iteration count (``"iterations"``) at which
    the anytime trace is at or below ``value`` (inf if never)."""
    col = 0 if axis == "time_s" else 1
    for row in r.trace:
        if row[2] <= value:
            return float(row[col])
    return float("inf")


def time_to(r: EscapeResult, value: float) -> float:
    """First time the anytime trace is at or below ``value`` (inf if never)."""
    return reach(r, value, "time_s")


def fixed_table(df: pd.DataFrame, grid: EscapeResult, axis: str = "iterations"
                ) -> pd.DataFrame:
    """Median / worst C-bar per estimator, the issue's targets, and the grid row.

    ``axis``: how the speed is measured, ``iterations`` (median planner iterations to
    reach 2 % above the exact value: deterministic with iteration budgets) or ``time_s``
    (median seconds). ``runs`` counts every run, ``no_path`` those without a certified
    path (C-bar = inf: the median and worst include them). The grid row's ``best`` is its
    certified lower bound / 0.85; its target (0.2 %) is on the bracket only (its wall
    time is in the study's summary).
    """
    col, name = (("iterations_to_2pct", "median_iterations_to_2pct") if axis == "iterations"
                 else ("time_to_2pct_s", "median_time_to_2pct_s"))
    g = df.groupby(["estimator", "planner"], sort=False)
    t = g["C_bar"].agg(median="median", worst="max", best="min", runs="count").reset_index()
    t["no_path"] = g["C_bar"].apply(lambda c: int((~np.isfinite(c)).sum())).to_numpy()
    t[name] = g[col].median().to_numpy()
    t["all_certified"] = g["certified"].all().to_numpy()
    t["target_median"] = np.where(t["estimator"] == "optimal", 1.005, 1.05)
    t["meets_target"] = (t["median"] <= t["target_median"]) & (t["best"] >= 0.849 / 0.85)
    e = FIXED_INSTANCE_ESCAPE_ENERGY
    grid_row = pd.DataFrame([{
        "estimator": "grid", "planner": "-", "median": grid.escape_energy / e,
        "worst": grid.escape_energy / e, "best": (grid.lower_bound or np.nan) / e, "runs": 1,
        "no_path": int(not grid.found), name: np.nan, "all_certified": grid.certified,
        "target_median": 1.002, "meets_target": abs(grid.escape_energy / e - 1) <= 2e-3,
    }])
    return pd.concat([t, grid_row], ignore_index=True)


def planned_runs(profile: str) -> int:
    """Runs the fixed-instance notebook asks for at ``profile``: every estimator x seed,
    and the grid."""
    from sfx.studies.budgets import profile_config

    return len(ESTIMATORS) * profile_config(profile).fixed_seeds + 1
