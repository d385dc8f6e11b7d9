"""Figure ``fig-phys``: sfx's normalised escape energies of the bowl and tori frames beside
the recorded perturbation levels, and their correlation (:mod:`sfx.studies.physical`).

Frame labels map to the recorded file's names: ``S/tennis_ball`` -> object ``ball``, tool
``bowl_S``; ``cut45`` -> ``torus_cut_45`` in ``bowl_S`` (the tori sit in bowl S).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from sfx.studies.physical import OBJECTS, TORI, correlation

OBJECT_NAMES = {"tennis_ball": "ball", "tape_roll": "tape", "glue_stick": "glue",
                "banana": "banana"}


def recorded_names(label: str) -> tuple[str, str]:
    """(object, tool) of the recorded file for a bowl or tori frame label."""
    if label.startswith("cut"):
        return f"torus_cut_{label[3:]}", "bowl_S"
    size, obj = label.split("/", 1)
    return OBJECT_NAMES[obj], f"bowl_{size}"


def per_point(df: pd.DataFrame) -> pd.DataFrame:
    """Per (method, object, tool): mean and std of e / (m g) (dm) over runs with a path."""
    d = df.copy()
    names = [recorded_names(lbl) for lbl in d["label"]]
    d["object"] = [n[0] for n in names]
    d["tool"] = [n[1] for n in names]
    d["_v"] = d["normalised"].where(np.isfinite(d["normalised"]))
    d["_ref"] = d["reference"] / (d["escape_energy"] / d["normalised"])
    g = d.groupby(["method", "object", "tool"], sort=False)
    out = g.agg(sfx_mean=("_v", "mean"), sfx_std=("_v", "std"), found=("_v", "count"),
                runs=("seed", "count"), reference_dm=("_ref", "first")).reset_index()
    out["sfx_std"] = out["sfx_std"].fillna(0.0)
    return out


def merge_recorded(points: pd.DataFrame, levels: pd.DataFrame) -> pd.DataFrame:
    """Our points joined with the recorded levels and the paper's simulated values."""
    return points.merge(levels, on=["object", "tool"], how="left")


def correlations(merged: pd.DataFrame, method: str, n_boot: int = 10_000) -> pd.DataFrame:
    """Pearson / Spearman with CIs and a fitted line, for sfx's and the paper's values
    (``n_boot`` bootstrap resamples for Spearman's CI)."""
    rows = []
    for group, names in (("objects", OBJECTS), ("tori", TORI)):
        d = merged[(merged["method"] == method) & merged["object"].isin(names)]
        for source, col in (("sfx", "sfx_mean"),
                            ("paper", "paper_normalized_escape_energy_dm_mean")):
            base = {"group": group, "source": source}
            if col not in d.columns:  # a per-trial file carries no paper values
                rows.append({**base, "points": f"0/{len(d)}", "n": 0, "pearson_r": np.nan})
                continue
            ok = d[np.isfinite(d[col]) & np.isfinite(d["perturbation_level_mean"])]
            base["points"] = f"{len(ok)}/{len(d)}"
            if len(ok) < 3 or np.ptp(ok[col]) == 0:
                rows.append({**base, "n": len(ok), "pearson_r": np.nan})
                continue
            rows.append({**base, **correlation(ok[col].to_numpy(),
                                               ok["perturbation_level_mean"].to_numpy(),
                                               n_boot=n_boot)})
    return pd.DataFrame(rows)
