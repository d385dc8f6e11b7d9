"""Figure ``fig-phys``: sfx's normalised escape energies of the bowl and tori frames beside
the recorded perturbation levels, and their correlation (:mod:`sfx.studies.physical`).

Frame labels map to the recorded file's names: ``S/tennis_ball`` -> object ``ball``, tool
``bowl_S``; ``cut45`` -> ``torus_cut_45`` in ``bowl_S`` (the tori sit in bowl S).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from sfx.bowls import facts as bowl_facts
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


def tori_passages(points: pd.DataFrame) -> pd.DataFrame:
    """Why sfx's tori come out nearly equal: the width of each cut against the plate.

    Per torus (rows of ``points`` whose object is a torus, with sfx's and the paper's
    values merged): the cut's narrowest width for the plate, the chord between the two cut
    faces at the tube's inner edge, 2 (R - a) sin(cut / 2) (the wedge only widens outwards),
    beside the plate's 10 mm thickness and its 22.4 mm diagonal; and sfx's certified value
    against the paper's. A cut wider than the plate's diagonal lets the plate through in
    any orientation, so the cut is not the bottleneck of the quasi-static escape: the
    ring can be lifted level until its tube clears the crest and slid out over the rim,
    the plate passing through the cut (``level_lift_dm``, from :func:`bounds`), which
    costs nearly the same for every cut."""
    f = bowl_facts.load()
    plate = np.asarray(bowl_facts.PLATE_SIZE, float)
    rows = []
    for _, p in points[points["object"].isin(TORI)].iterrows():
        t = f.tori["torus_" + str(p["object"]).rsplit("_", 1)[-1]]
        inner = t.centre_radius - t.tube_radius
        chord = 2.0 * inner * np.sin(np.radians(t.cut_deg) / 2.0)
        paper = float(p.get("paper_normalized_escape_energy_dm_mean", np.nan))
        rows.append({
            "object": p["object"], "cut_deg": t.cut_deg, "mass_g": 1000 * t.mass,
            "com_from_centre_mm": 1000 * t.origin_offset,
            "gap_chord_inner_mm": 1000 * chord, "plate_thickness_mm": 1000 * plate.min(),
            "plate_diagonal_mm": 1000 * float(np.hypot(*plate)),
            "level_lift_dm": float(p.get("level_lift_dm", np.nan)),
            "sfx_mean_dm": float(p["sfx_mean"]), "paper_dm": paper,
            "sfx_below_paper_pct": 100 * (1 - float(p["sfx_mean"]) / paper),
            "recorded_tau": float(p.get("perturbation_level_mean", np.nan)),
        })
    return pd.DataFrame(rows)


def path_peaks(groups: dict[str, list[Any]]) -> pd.DataFrame:
    """Per torus frame: where its certified paths reach their highest energy, the ring's
    tilt (deg, the angle of its axis from the vertical) and its centre of mass above the
    level-lift height of :func:`bounds` (mm), max / min over the runs with a path."""
    from scipy.spatial.transform import Rotation

    facts = bowl_facts.load()
    rows = []
    for results in groups.values():
        label = results[0].frame_label
        if not label.startswith("cut"):
            continue
        t = facts.tori[f"torus_{label[3:]}"]
        level = facts.bowls["S"].crest[1] + t.tube_radius
        tilts, above = [], []
        for r in results:
            if r.path is None or not r.certified:
                continue
            p = np.asarray(r.path, float)
            i = int(np.argmax(p[:, 2]))
            axis = Rotation.from_quat(p[i, 3:7]).apply([0.0, 0.0, 1.0])
            tilts.append(float(np.degrees(np.arccos(np.clip(axis[2], -1.0, 1.0)))))
            above.append(1e3 * (float(p[i, 2]) - level))
        obj, _ = recorded_names(label)
        rows.append({"object": obj, "peak_tilt_deg_max": max(tilts, default=np.nan),
                     "peak_above_level_mm_min": min(above, default=np.nan),
                     "peak_above_level_mm_max": max(above, default=np.nan)})
    return pd.DataFrame(rows)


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


def method(prof: Any, study: str) -> tuple[tuple[str, str, str, tuple[str, ...]], float, str]:
    """The configuration (:data:`sfx.studies.quantitative.BITSTAR_SFX` with the iteration
    budget of ``prof.<study>_iterations`` when the profile has one), the time budget per
    run (s; the safety net with iterations) and the budget in words, for ``study``
    ``phys`` (the bowls) or ``tori``."""
    from sfx.studies.quantitative import BITSTAR_SFX

    label, est, planner, extra = BITSTAR_SFX
    time_s = float(getattr(prof, f"{study}_time_s"))
    its = dict(getattr(prof, f"{study}_iterations", None) or {})
    if planner in its:
        n = int(its[planner])
        return ((label, est, planner, (*extra, f"budget.iterations={n}")), time_s,
                f"{n} BIT* iterations per run (time limit {time_s:g} s as a safety net)")
    return (label, est, planner, extra), time_s, f"{time_s:g} s per run"


def plain_method(prof: Any) -> tuple[tuple[str, str, str, tuple[str, ...]], float, str]:
    """Plain BIT* (the paper's method, :data:`sfx.studies.quantitative.BITSTAR`) for the
    tori's convergence panel: ``prof.tori_plain_iterations`` iterations per run (or
    ``tori_time_s`` of wall clock), the time budget (s) and the budget in words."""
    from sfx.studies.quantitative import BITSTAR

    label, est, planner, extra = BITSTAR
    time_s = float(prof.tori_time_s)
    n = getattr(prof, "tori_plain_iterations", None)
    if n:
        return ((label, est, planner, (*extra, f"budget.iterations={int(n)}")), time_s,
                f"{int(n)} BIT* iterations per run (time limit {time_s:g} s as a safety net)")
    return (label, est, planner, extra), time_s, f"{time_s:g} s per run"


def bounds(scenario: str) -> pd.DataFrame:
    """Per frame of ``bowl`` or ``tori``: the references and bounds of its scene in dm
    (e / (m g)): ``reference_dm`` (the ball's exact value), ``lower_bound_dm`` (the
    centre-of-mass bound, where it holds), ``lift_out_dm`` (a certified lift-out, where
    one exists), ``scripted_dm`` (the certified scripted escape that seeds the runs),
    the freeing of the start pose (``free_lift_mm``, ``free_by_translation``,
    ``free_shift_mm``, ``start_distance_mm``) and, for the tori, ``level_lift_dm``: the
    rise of a level ring lifted until its tube clears the crest (not a bound: a tilted ring
    can pass lower; the value that a level slide over the rim through the cut costs)."""
    from sfx.config import compose
    from sfx.scenarios import frames_of, load_scene

    cfg = compose([f"scenario={scenario}"]).scenario
    fs = frames_of(cfg)
    facts = bowl_facts.load()
    rows = []
    for f in fs.frames:
        with load_scene(cfg, f.index, frames=fs) as scene:
            s = scene.energy_scale
            info = scene.info
            obj, tool = recorded_names(f.label)
            p = f.params
            rows.append({
                "label": f.label, "object": obj, "tool": tool,
                "reference_dm": np.nan if scene.reference is None else scene.reference / s,
                "lower_bound_dm": info.get("lower_bound", np.nan) / s,
                "lift_out_dm": info.get("lift_out", np.nan) / s,
                "scripted_dm": info["scripted"] / s,
                "free_lift_mm": 1e3 * p["free_lift"],
                "free_by_translation": bool(p["free_by_translation"]),
                "free_shift_mm": 1e3 * float(np.linalg.norm(
                    [p["free_shift_x"], p["free_shift_y"], p["free_shift_z"]])),
                "start_distance_mm": 1e3 * p["start_distance"],
                "level_lift_dm": _level_lift(facts, f.label, f.object) / 0.1,
            })
    out = pd.DataFrame(rows)
    out["lift_out_dm"] = out["lift_out_dm"].where(np.isfinite(out["lift_out_dm"]))
    return out


def _level_lift(facts: bowl_facts.Facts, label: str, x: np.ndarray) -> float:
    """For a torus (label ``cut<deg>``): the rise (m) of its centre of mass when the ring,
    kept level, is lifted until its tube clears bowl S's crest, z_crest + a - z_start (the
    centre of mass lies in the centre-circle's plane); NaN for the other objects."""
    if not label.startswith("cut"):
        return float("nan")
    t = facts.tori[f"torus_{label[3:]}"]
    return float(facts.bowls["S"].crest[1] + t.tube_radius - float(x[2]))


def time_to_within(results: list[Any], fraction: float = 0.02) -> list[float]:
    """Per run: the time (s, the trace's clock: the seed search included) at which its
    best certified cost first came within ``fraction`` of its final value (inf: no
    path)."""
    out = []
    for r in results:
        final = r.escape_energy
        if not np.isfinite(final):
            out.append(np.inf)
            continue
        t = [float(row[0]) for row in r.trace] + [float(r.wall_time_s)]
        c = [float(row[2]) for row in r.trace] + [float(final)]
        out.append(next(ti for ti, ci in zip(t, c, strict=True)
                        if ci <= final * (1 + fraction) + 1e-15))
    return out


def trial_tables(results: dict[tuple[str, str], Any]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """From :func:`sfx.bowls.perturbation.stored_study`'s results: one row per trial
    (``tau`` NaN when censored, wall / CPU / simulated seconds, simulated-to-real ratio)
    and one per point (``sim_tau_mean``, ``sim_tau_std`` over the uncensored trials,
    ``sim_censored``), with the recorded file's ``object`` / ``tool`` names."""
    trials, points = [], []
    for (obj, bowl), res in results.items():
        name = f"cut{obj[6:]}" if obj.startswith("torus_") else f"{bowl}/{obj}"
        o, tool = recorded_names(name)
        for t in res.trials:
            trials.append({"object": o, "tool": tool, "trial": t.trial,
                           "tau": np.nan if t.tau is None else t.tau, "censored": t.censored,
                           "wall_s": t.wall_s, "cpu_s": t.cpu_s, "sim_time_s": t.sim_time_s,
                           "sim_to_real": t.sim_time_s / t.wall_s if t.wall_s > 0 else np.nan})
        points.append({"object": o, "tool": tool, "sim_tau_mean": res.mean,
                       "sim_tau_std": res.std, "sim_censored": res.n_censored,
                       "sim_trials": len(res.trials)})
    pts = pd.DataFrame(points)
    for c in ("sim_tau_mean", "sim_tau_std"):
        pts[c] = pd.to_numeric(pts[c], errors="coerce")
    return pd.DataFrame(trials), pts


PAIRS = (
    ("sfx e/(mg) vs recorded tau", "sfx_mean", "perturbation_level_mean"),
    ("paper e/(mg) vs recorded tau", "paper_normalized_escape_energy_dm_mean",
     "perturbation_level_mean"),
    ("sfx e/(mg) vs simulated tau", "sfx_mean", "sim_tau_mean"),
    ("simulated tau vs recorded tau", "sim_tau_mean", "perturbation_level_mean"),
)
"""The correlations of the study: (name, x column, y column)."""


def pair_correlations(merged: pd.DataFrame, n_boot: int = 10_000) -> pd.DataFrame:
    """Pearson r (Fisher-z 95 % CI), Spearman rho (bootstrap 95 % CI) and the fitted line
    of every pair of :data:`PAIRS`, for the objects and the tori (``points``: pairs with
    both values / points)."""
    rows = []
    for group, names in (("objects", OBJECTS), ("tori", TORI)):
        d = merged[merged["object"].isin(names)]
        for pair, xc, yc in PAIRS:
            base = {"group": group, "pair": pair}
            if xc not in d.columns or yc not in d.columns:
                rows.append({**base, "points": f"0/{len(d)}", "n": 0, "pearson_r": np.nan})
                continue
            x, y = pd.to_numeric(d[xc], errors="coerce"), pd.to_numeric(d[yc], errors="coerce")
            ok = np.isfinite(x) & np.isfinite(y)
            base["points"] = f"{int(ok.sum())}/{len(d)}"
            if ok.sum() < 3 or np.ptp(x[ok]) == 0 or np.ptp(y[ok]) == 0:
                rows.append({**base, "n": int(ok.sum()), "pearson_r": np.nan})
                continue
            rows.append({**base, **correlation(x[ok].to_numpy(), y[ok].to_numpy(),
                                               n_boot=n_boot)})
    return pd.DataFrame(rows)
