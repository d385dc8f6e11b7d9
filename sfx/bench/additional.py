"""Benchmark section ``additional``: the tuned defaults of the fish on a hook, the Rubik
cube and the snap lock against plain BIT* (the paper's method), at iteration budgets.

One key frame each, where a bound tells how good a value is: the hook-fish's hanging frame
``D`` (exact value: the analytic bound, attained by x*_max), the cube's frame 3 (B's
fingers past the cube's top: it must go over A's fingers; no reference) and the snap lock's
latched frame ``B`` (the withdrawal sweep's certified upper bound, and the analytic lower
bound). Every run is fresh (:func:`sfx.bench.cases.run_case`).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from sfx.bench.cases import PLAIN, case

FRAMES = {"hookfish": "D", "cube": "3", "snaplock": "B"}
"""The key frame of each scenario."""
BUDGETS = {"hookfish": (300, 1000), "cube": (300, 1000), "snaplock": (2000, 8000)}
"""Planner iterations per run (the quick profile's, and more)."""
SAFETY_S = 120.0
"""Wall-clock safety net of every run (s)."""


def cases(seeds: int, budgets: dict[str, tuple[int, ...]] | None = None) -> list[dict]:
    """sfx's tuned default and plain BIT* on each scenario's key frame."""
    out = []
    for name, frame in FRAMES.items():
        for its in (budgets or BUDGETS)[name]:
            for seed in range(seeds):
                common = [f"scenario={name}", f"frame={frame}", f"budget.iterations={its}",
                          f"budget.time_s={SAFETY_S}", f"seed={seed}"]
                out.append(case("additional", "sfx default (tuned: seed + refine)", common,
                                iterations=its))
                out.append(case("additional", "BIT* plain", [*PLAIN, *common],
                                iterations=its))
    return out


def table(rows: list[dict]) -> pd.DataFrame:
    """Per scenario, configuration and budget: runs certified, mean and worst certified
    escape energy, the reference, mean wall time."""
    df = pd.DataFrame([r for r in rows if r["section"] == "additional"])
    if df.empty:
        return df
    df["value"] = df["escape_energy"].where(np.isfinite(df["escape_energy"]))
    g = df.groupby(["scenario", "frame_label", "name", "iterations"], sort=False)
    t = g.agg(runs=("value", "size"), certified=("value", "count"),
              mean_J=("value", "mean"), worst_J=("value", "max"),
              reference_J=("reference", "first"), wall_s=("run_wall_s", "mean")).reset_index()
    ref = t["reference_J"].astype(float)
    t["mean_vs_reference"] = [m / r - 1 if r and math.isfinite(r) and r > 0 else math.nan
                              for m, r in zip(t["mean_J"], ref, strict=True)]
    return t
