"""The gamma study of the appendix (table tab-gamma, figures app-gamma, app-varying-*).

Normalised total cost C-bar = (C_e + gamma C_l) / e* (appendix, Eq. for C-bar) of BIT*'s
path under the hybrid cost, over random ellipse instances and seeds; e* from the grid
estimator's certified bracket.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from sfx.result import EscapeResult
from sfx.studies.runner import run_many

GAMMAS = (0.0, 1e-4, 1e-3, 1e-2, 0.05, 0.1, 0.2, 0.5, 1.0)
"""The gamma values of figure app-gamma."""

PAPER_TABLE = pd.DataFrame(
    {"gamma": [0.0, 1e-3, 1e-2, 1e-1], "paper_mean": [1.021, 1.032, 1.041, 1.393],
     "paper_std": [0.012, 0.016, 0.009, 0.065]}
)
"""Table tab-gamma of the paper (8 runs of 10 s, BIT* 2000 samples/batch, rewire 0.5)."""


def instance_overrides(instance: int) -> list[str]:
    """Scenario overrides of random instance ``instance`` (instance -1: the fixed one)."""
    if instance < 0:
        return ["scenario=ellipses", "scenario.instance=fixed"]
    return ["scenario=ellipses", "scenario.instance=random", f"scenario.instance_seed={instance}"]


def reference_energies(
    instances: Sequence[int], *, cells: int = 800, store: str = "results", n_jobs: int = 2,
    progress: bool = True,
) -> pd.DataFrame:
    """e* of each instance from the grid estimator: certified [lower, upper]."""
    res = run_many(
        [[*instance_overrides(i), "estimator=grid", f"estimator.cells={cells}",
          f"store={store}"] for i in instances],
        n_jobs=n_jobs, progress=progress, desc="grid references",
    )
    return pd.DataFrame(
        {"instance": list(instances), "e_star": [r.escape_energy for r in res],
         "e_star_lower": [r.lower_bound for r in res]}
    )


def run_gamma_study(
    gammas: Sequence[float] = GAMMAS,
    instances: Sequence[int] = (0, 1, 2, 3),
    seeds: Sequence[int] = (0, 1),
    *,
    time_s: float = 10.0,
    planner: str = "bitstar",
    planner_overrides: Sequence[str] = (),
    store: str = "results",
    n_jobs: int = 2,
    progress: bool = True,
) -> pd.DataFrame:
    """One row per (gamma, instance, seed): C_e, C_l, C-bar and the run's facts."""
    refs = reference_energies(instances, store=store, n_jobs=n_jobs, progress=progress)
    keys, overrides = [], []
    for g in gammas:
        for i in instances:
            for s in seeds:
                keys.append((g, i, s))
                overrides.append([
                    *instance_overrides(i), "estimator=optimal", f"estimator.gamma={g}",
                    f"planner={planner}", *planner_overrides, f"budget.time_s={time_s}",
                    f"seed={s}", f"store={store}",
                ])
    res = run_many(overrides, n_jobs=n_jobs, progress=progress, desc="gamma runs")
    rows = []
    e_star = dict(zip(refs["instance"], refs["e_star"], strict=True))
    e_low = dict(zip(refs["instance"], refs["e_star_lower"], strict=True))
    for (g, i, s), r in zip(keys, res, strict=True):
        rows.append(_row(g, i, s, r, e_star[i], e_low[i]))
    return pd.DataFrame(rows)


def _row(gamma: float, instance: int, seed: int, r: EscapeResult, e_star: float,
         e_star_lower: float) -> dict:
    c_e = r.escape_energy
    c_l = r.path_length if r.path_length is not None else np.inf
    return {
        "gamma": gamma, "instance": instance, "seed": seed, "C_e": c_e, "C_l": c_l,
        "e_star": e_star, "e_star_lower": e_star_lower, "C_bar": (c_e + gamma * c_l) / e_star, "certified": r.certified,
        "time_s": r.config.get("budget", {}).get("time_s"), "wall_time_s": r.wall_time_s,
        "planner": r.planner,
    }


def gamma_table(df: pd.DataFrame) -> pd.DataFrame:
    """C-bar mean and std per gamma, with the paper's values beside ours (tab-gamma).

    Mean and std are over the runs that found a certified path (``runs``); ``no_path``
    counts those that found none within the budget.
    """
    finite = df[np.isfinite(df["C_bar"])]
    t = finite.groupby("gamma")["C_bar"].agg(["mean", "std", "count"])
    t = t.reindex(sorted(df["gamma"].unique())).reset_index()
    t["no_path"] = df.groupby("gamma")["C_bar"].apply(lambda c: int((~np.isfinite(c)).sum())
                                                      ).to_numpy()
    t["count"] = t["count"].fillna(0).astype(int)
    t = t.merge(PAPER_TABLE, on="gamma", how="left")
    return t.rename(columns={"mean": "sfx_mean", "std": "sfx_std", "count": "runs"})


def fixed_instance_paths(
    gammas: Sequence[float] = (0.0, 1.0, 10.0), *, seed: int = 0, time_s: float = 10.0,
    planner: str = "bitstar", store: str = "results", n_jobs: int = 2, progress: bool = True,
) -> dict[float, EscapeResult]:
    """BIT* paths on the fixed instance for figure app-varying-gammas."""
    res = run_many(
        [[*instance_overrides(-1), "estimator=optimal", f"estimator.gamma={g}",
          f"planner={planner}", f"budget.time_s={time_s}", f"seed={seed}", f"store={store}"]
         for g in gammas],
        n_jobs=n_jobs, progress=progress, desc="fixed-instance paths",
    )
    return dict(zip(gammas, res, strict=True))
