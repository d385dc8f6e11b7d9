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
from sfx.scenarios.ellipses import FIXED_INSTANCE
from sfx.studies.budgets import StudyBudget, as_budget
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


BELOW_MIDDLE = (0.5, 1.0, 0.05, 0.12)
"""An ellipse closing the gap above the fixed instance's middle ellipse (its top is at
y = 0.9): with it, every escape path passes below the middle ellipse, the strategy of the
paper's gamma = 1 panel ("a compromise"), and the planner finds the best path of that kind."""


def reference_energies(
    instances: Sequence[int], *, cells: int = 800, store: str = "results", n_jobs: int = 2,
    progress: bool = True,
) -> pd.DataFrame:
    """e* of each instance from the grid estimator: certified [lower, upper] (J)."""
    res = run_many(
        [[*instance_overrides(i), "estimator=grid", f"estimator.cells={cells}",
          f"store={store}"] for i in instances],
        n_jobs=n_jobs, progress=progress, desc="grid references",
    )
    return pd.DataFrame(
        {"instance": list(instances), "e_star": [r.escape_energy for r in res],
         "e_star_lower": [r.lower_bound for r in res]}
    )


def run_overrides(instance: int, gamma: float, seed: int, budget: StudyBudget | float, *,
                  planner: str = "bitstar", planner_overrides: Sequence[str] = (),
                  store: str = "results") -> list[str]:
    """The overrides of one BIT* run of the study (``instance`` -1: the fixed one)."""
    return [*instance_overrides(instance), "estimator=optimal", f"estimator.gamma={gamma}",
            f"planner={planner}", *planner_overrides,
            *as_budget(budget, "gamma").overrides("optimal", planner), f"seed={seed}",
            f"store={store}"]


def run_gamma_study(
    gammas: Sequence[float] = GAMMAS,
    instances: Sequence[int] = (0, 1, 2, 3),
    seeds: Sequence[int] = (0, 1),
    *,
    budget: StudyBudget | float = 10.0,
    planner: str = "bitstar",
    planner_overrides: Sequence[str] = (),
    store: str = "results",
    n_jobs: int = 2,
    progress: bool = True,
) -> pd.DataFrame:
    """One row per (gamma, instance, seed): C_e, C_l, C-bar and the run's facts.

    ``budget``: the study's :class:`~sfx.studies.budgets.StudyBudget` (iteration budgets:
    deterministic), or seconds per run.
    """
    refs = reference_energies(instances, store=store, n_jobs=n_jobs, progress=progress)
    keys = [(g, i, s) for g in gammas for i in instances for s in seeds]
    res = run_many([run_overrides(i, g, s, budget, planner=planner,
                                  planner_overrides=planner_overrides, store=store)
                    for g, i, s in keys], n_jobs=n_jobs, progress=progress, desc="gamma runs")
    e_star = dict(zip(refs["instance"], refs["e_star"], strict=True))
    e_low = dict(zip(refs["instance"], refs["e_star_lower"], strict=True))
    return pd.DataFrame([_row(g, i, s, r, e_star[i], e_low[i])
                         for (g, i, s), r in zip(keys, res, strict=True)])


def _row(gamma: float, instance: int, seed: int, r: EscapeResult, e_star: float,
         e_star_lower: float) -> dict:
    c_e = r.escape_energy
    c_l = r.path_length if r.path_length is not None else np.inf
    budget = r.config.get("budget", {})
    return {
        "gamma": gamma, "instance": instance, "seed": seed, "C_e": c_e, "C_l": c_l,
        "e_star": e_star, "e_star_lower": e_star_lower, "C_bar": (c_e + gamma * c_l) / e_star,
        "certified": r.certified, "iterations": r.iterations,
        "budget_iterations": budget.get("iterations"), "time_s": budget.get("time_s"),
        "wall_time_s": r.wall_time_s, "planner": r.planner, "config_hash": r.config_hash,
    }


def gamma_table(df: pd.DataFrame) -> pd.DataFrame:
    """C-bar mean and std per gamma, with the paper's values beside ours (tab-gamma).

    Mean and std are over the runs that found a certified path (``runs``); ``no_path``
    counts those that found none within the budget (C-bar = inf, left out of the mean).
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
    gammas: Sequence[float] = (0.0, 1.0, 10.0), *, seed: int = 0,
    budget: StudyBudget | float = 10.0, planner: str = "bitstar", store: str = "results",
    n_jobs: int = 2, progress: bool = True, below_middle: bool = False,
) -> dict[float, EscapeResult]:
    """BIT* paths on the fixed instance for figure app-varying-gammas; ``below_middle``:
    with the gap above the middle ellipse closed (:data:`BELOW_MIDDLE`), the best path of
    the paper's gamma = 1 strategy."""
    scenario: list[str] = []
    if below_middle:
        rows = [*FIXED_INSTANCE, BELOW_MIDDLE]
        scenario = ["scenario.instance=given",
                    "scenario.ellipses=[" + ",".join(f"[{','.join(map(str, e))}]"
                                                     for e in rows) + "]"]
    res = run_many([[*run_overrides(-1, g, seed, budget, planner=planner, store=store),
                     *scenario] for g in gammas],
                   n_jobs=n_jobs, progress=progress,
                   desc="paths below the middle ellipse" if below_middle else "fixed-instance paths")
    return dict(zip(gammas, res, strict=True))


def tidy_path(result: EscapeResult, overrides: Sequence[str] = ("scenario=ellipses",
                                                               "scenario.instance=fixed")):
    """The certified path of ``result`` shortened with its escape energy kept (ties in the
    max energy broken by length: :func:`sfx.refine.shorten`), and its new length; the
    path as it is when there is none or shortening does not certify."""
    from sfx.config import compose
    from sfx.refine import shorten
    from sfx.scenarios import load_scene

    if result.path is None:
        return None, None
    scene = load_scene(compose(list(overrides)).scenario, 0)
    try:
        return shorten(scene.problem, result.path)
    finally:
        scene.close()


FIGURE_GAMMAS = (0.0, 1.0, 10.0)
"""The gamma values of figure app-varying-gammas."""


def planned_runs(profile: str) -> int:
    """Runs the gamma notebook asks for at ``profile`` (stored ones included): the grid
    references, the study, the figure's paths (and the two below the middle ellipse),
    and the gamma = 0 paths of figure app-varying-obstacles."""
    from sfx.studies.budgets import profile_config

    prof = profile_config(profile)
    return (prof.instances + len(GAMMAS) * prof.instances * prof.seeds
            + len(FIGURE_GAMMAS) + 2 + prof.instances)
