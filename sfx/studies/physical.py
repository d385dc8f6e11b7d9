"""The physical experiment (figure fig-phys): recorded perturbation levels and their
correlation with normalised escape energy.

The recorded file ``data/recorded/perturbation_levels.csv`` holds, per object and tool,
the mean and std of the escape perturbation level over 8 trials, and the paper's
simulated normalised escape energies. A user's own per-trial file (``object, tool, trial,
perturbation_level``) is accepted in its place and summarised the same way.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from sfx.errors import InvalidData
from sfx.paths import data_dir

OBJECTS = ("ball", "glue", "banana", "tape")
TORI = ("torus_cut_45", "torus_cut_60", "torus_cut_90", "torus_cut_120")
TOOLS = ("bowl_S", "bowl_M", "bowl_L")

SUMMARY_COLUMNS = ("object", "tool", "n_trials", "perturbation_level_mean",
                   "perturbation_level_std")
TRIAL_COLUMNS = ("object", "tool", "trial", "perturbation_level")
PAPER_COLUMNS = ("paper_normalized_escape_energy_dm_mean",
                 "paper_normalized_escape_energy_dm_std")

DEFAULT_FILE = data_dir() / "recorded" / "perturbation_levels.csv"


def load_perturbation_levels(path: str | Path = DEFAULT_FILE) -> pd.DataFrame:
    """Read the summary file or a per-trial file; one row per (object, tool).

    Raises :class:`sfx.errors.InvalidData` naming the file, column, row and value when a
    column is missing, a value is not a number, or an object or tool is unknown.
    """
    path = Path(path)
    try:
        df = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise InvalidData(str(path), "-", "-", str(err), "a readable CSV file") from None
    per_trial = "trial" in df.columns
    required = TRIAL_COLUMNS if per_trial else SUMMARY_COLUMNS
    missing = [c for c in required if c not in df.columns]
    if missing:
        raise InvalidData(str(path), missing[0], "-", "missing",
                          f"columns {', '.join(required)} (per-trial files: "
                          f"{', '.join(TRIAL_COLUMNS)})")
    for col, valid in (("object", OBJECTS + TORI), ("tool", TOOLS)):
        bad = ~df[col].isin(valid)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InvalidData(str(path), col, i + 2, df[col].iloc[i], f"one of {', '.join(valid)}")
    numeric = [c for c in required if c not in ("object", "tool")]
    numeric += [c for c in PAPER_COLUMNS if c in df.columns]
    for col in numeric:
        vals = pd.to_numeric(df[col], errors="coerce")
        bad = vals.isna() | ~np.isfinite(vals)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InvalidData(str(path), col, i + 2, df[col].iloc[i], "a finite number")
        df[col] = vals
    _refuse_duplicates(df, path, ["object", "tool", "trial"] if per_trial else ["object", "tool"])
    if per_trial:
        g = df.groupby(["object", "tool"], sort=False)["perturbation_level"]
        df = g.agg(n_trials="count", perturbation_level_mean="mean",
                   perturbation_level_std="std").reset_index()
    return df


def _refuse_duplicates(df: pd.DataFrame, path: Path, key: list[str]) -> None:
    """Two rows for one (object, tool[, trial]): identical (a duplicate) or different (a
    conflict); either would change the correlations silently."""
    dup = df.duplicated(key, keep=False)
    if not dup.any():
        return
    first = df[dup].iloc[0]
    same = df[dup & (df[key] == first[key]).all(axis=1)]
    rows = [int(i) + 2 for i in same.index]
    kind = ("duplicated rows (identical)" if len(same.drop_duplicates()) == 1
            else "conflicting rows (different values)")
    what = ", ".join(f"{k}={first[k]}" for k in key)
    raise InvalidData(str(path), ", ".join(key), rows, what,
                      f"one row per {', '.join(key)}; rows {rows} are {kind}")


UNDEFINED = ("n", "pearson_r", "pearson_lo", "pearson_hi", "pearson_p", "spearman_rho",
             "spearman_lo", "spearman_hi", "slope", "slope_se", "intercept", "intercept_se")


def correlation(x: np.ndarray, y: np.ndarray, *, n_boot: int = 10_000, seed: int = 0,
                level: float = 0.95) -> dict[str, float]:
    """Pearson r (Fisher-z CI), Spearman rho (bootstrap CI) and a fitted line with errors.

    When ``x`` or ``y`` is constant the correlation is undefined: every statistic is NaN
    and ``undefined`` says why (no error, no number made up)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    n = len(x)
    if n < 3 or len(y) != n:
        raise ValueError(f"correlation needs >= 3 paired values; got {n} and {len(y)}")
    if np.ptp(x) == 0 or np.ptp(y) == 0:  # a constant has no correlation: say so
        which = "x (escape energies)" if np.ptp(x) == 0 else "y (perturbation levels)"
        out: dict = dict.fromkeys(UNDEFINED, math.nan)
        out.update(n=n, undefined=f"every value of {which} is equal: the correlation is "
                   "undefined")
        return out
    r = float(stats.pearsonr(x, y).statistic)
    z = math.atanh(min(max(r, -0.999999), 0.999999))
    q = stats.norm.ppf(0.5 + level / 2)
    half = q / math.sqrt(n - 3) if n > 3 else math.inf
    rho = float(stats.spearmanr(x, y).statistic)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(n_boot, n))
    boots = []
    for k in idx:
        if np.ptp(x[k]) > 0 and np.ptp(y[k]) > 0:
            boots.append(stats.spearmanr(x[k], y[k]).statistic)
    lo, hi = (np.nanpercentile(boots, [50 * (1 - level), 50 * (1 + level)]) if boots
              else (math.nan, math.nan))
    fit = stats.linregress(x, y)
    return {
        "n": n, "pearson_r": r, "pearson_lo": math.tanh(z - half), "pearson_hi": math.tanh(z + half),
        "pearson_p": float(stats.pearsonr(x, y).pvalue), "spearman_rho": rho,
        "spearman_lo": float(lo), "spearman_hi": float(hi), "slope": float(fit.slope),
        "slope_se": float(fit.stderr), "intercept": float(fit.intercept),
        "intercept_se": float(fit.intercept_stderr),
    }


def paper_correlations(path: str | Path = DEFAULT_FILE) -> pd.DataFrame:
    """Correlation of the paper's own simulated energies with the recorded levels."""
    df = load_perturbation_levels(path)
    rows = []
    for group, names in (("objects", OBJECTS), ("tori", TORI)):
        d = df[df["object"].isin(names)]
        c = correlation(d["paper_normalized_escape_energy_dm_mean"], d["perturbation_level_mean"])
        rows.append({"group": group, **c})
    return pd.DataFrame(rows)
