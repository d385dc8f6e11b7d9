# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---


# %% [markdown]
# # The physical experiment: figure `fig-phys` and the correlation study
#
# Four objects (tennis ball, tape roll as the solid disc that was simulated, glue stick,
# banana) in the three printed bowls S, M, L with their handle (ii), and four cut tori
# encircling the handle plate of bowl S (iii), all on the measured geometry
# (`data/recorded/physical_experiment_geometry.csv`, `sfx.bowls`) with the exact collision
# test (backend `sdf`). Every point starts at the paper authors' start pose, freed by the
# least lift (or, for the banana, which reaches 1.7-2.1 mm into the plate's side, the
# shortest translation). sfx computes the normalised escape energy e / (m g) (dm) of each
# point with BIT* from the point's certified scripted escape (its seed path), half the
# budget lowering the bottleneck (mean, std over seeds, at a fixed iteration budget: the
# same commit gives the same numbers). Beside it: the ball's exact value, the
# centre-of-mass lower bound, the certified lift-out (where one exists) and the scripted
# bound; the paper's simulated values and the perturbation levels tau at which the real
# objects escaped (recorded means and stds of 8 trials, read from the paper's figure);
# and tau simulated with pybullet on the Franka Panda (`sfx.bowls.perturbation`: the
# appendix's protocol; the quick profile's levels are coarser, see its config).
#
# The correlations (Pearson r with a Fisher-z 95 % CI, Spearman rho with a bootstrap CI, a
# least-squares line) are those of e-bar vs recorded tau (sfx's and the paper's values),
# e-bar vs simulated tau and simulated vs recorded tau, for the objects and the tori.
# Nothing was tuned to raise a correlation: the settings are stated, the numbers are what
# the geometry, the estimator and the physics give.

# %% tags=["parameters"]
profile = "quick"
store = "results"
out_dir = "reports/physical"
n_jobs = 2
progress = True
levels_file = None  # None: data/recorded/perturbation_levels.csv
n_boot = None  # bootstrap resamples of Spearman's CI (None: 10000; 2000 at smoke)

# %%
import time
from pathlib import Path

import numpy as np
import pandas as pd

from sfx.bowls import perturbation as pt
from sfx.config import compose
from sfx.reports import write_json, write_table
from sfx.studies import experiment as ex
from sfx.studies import physical as ph
from sfx.studies import quantitative as q

t_start = time.time()
prof = compose([f"profile={profile}"]).profile
out = Path(out_dir)
out.mkdir(parents=True, exist_ok=True)
seeds = list(range(prof.phys_seeds))
n_boot = n_boot or (2000 if profile == "smoke" else 10_000)
bowl_method, bowl_time, bowl_budget = ex.method(prof, "phys")
tori_method, tori_time, tori_budget = ex.method(prof, "tori")
levels = ph.load_perturbation_levels(levels_file or ph.DEFAULT_FILE)
pcfg = pt.load_config(prof.phys_trials)
cap_ii = (f"bowls S/M/L x 4 objects, {bowl_method[0]}, {bowl_budget}, seeds {seeds}; "
          "paper: 8 runs per point; tau: 8 recorded trials each")
cap_iii = f"tori in bowl S, {tori_method[0]}, {tori_budget}, seeds {seeds}"
cap_sim = (f"simulated tau: perturbation profile {pcfg.name}, {pcfg.trials} trials per point, "
           f"levels every {pcfg.tau_step:g} with {pcfg.configs_per_level} configurations, "
           f"time step {pcfg.sim.time_step:.4g} s, friction {pcfg.sim.friction:g}, "
           f"restitution {pcfg.sim.restitution:g}")
print(cap_ii, "|", cap_iii, "|", cap_sim)

# %% [markdown]
# ## References and bounds of every point
#
# `reference_dm`: the ball's exact value m g (z_crest + R - z_start) / (m g); `lower_bound_dm`:
# m g max(z_crest - z_com, 0), where the centre of mass lies in the solid (not for the
# tori: it lies in the hole); `lift_out_dm`: a straight lift over the crest, certified,
# where the blocks above the post do not stop it; `scripted_dm`: the certified scripted
# escape that seeds every run. The start poses' certified signed distance to the exact
# geometry and how they were freed are in the last columns.

# %%
bnd = pd.concat([ex.bounds("bowl"), ex.bounds("tori")], ignore_index=True)
write_table(bnd, out / "bounds", caption="References and bounds (dm, e/(m g)) and the freeing "
            "of the authors' start poses (mm).")
bnd

# %% [markdown]
# ## sfx's escape energies

# %%
bowl, _ = q.run_grid("bowl", range(12), [bowl_method], bowl_time, seeds, store=store,
                     n_jobs=n_jobs, progress=progress)
tori, tori_groups = q.run_grid("tori", range(4), [tori_method], tori_time, seeds,
                               store=store, n_jobs=n_jobs, progress=progress)
bowl.to_csv(out / "bowl_runs.csv", index=False)
tori.to_csv(out / "tori_runs.csv", index=False)
points = ex.per_point(pd.concat([bowl, tori], ignore_index=True))
points["sfx_rel_std_pct"] = 100 * points["sfx_std"] / points["sfx_mean"]
points = points.merge(bnd.drop(columns=["reference_dm"]), on=["object", "tool"], how="left")
points["ball_error_pct"] = 100 * (points["sfx_mean"] / points["reference_dm"] - 1)

# %% [markdown]
# ## Convergence of the tori (fig-phys iii)
#
# For each run, the time (the run's own clock, the seed search included) at which its best
# certified value first came within 2 % of its final value; mean over seeds. sfx's method
# starts from the scripted escape, already within a fraction of a percent of its final
# value, so its time is the seed's certification; plain BIT* (the paper's method, no seed)
# shows how the planner itself converges through the narrow passage of each cut.

# %%
plain_method, plain_time, plain_budget = ex.plain_method(prof)
_, plain_groups = q.run_grid("tori", range(4), [plain_method], plain_time, seeds,
                             store=store, n_jobs=n_jobs, progress=progress)
conv_rows = []
for method_name, groups in ((tori_method[0], tori_groups), (plain_method[0], plain_groups)):
    for results in groups.values():
        t2 = ex.time_to_within(results, 0.02)
        obj, tool = ex.recorded_names(results[0].frame_label)
        finals = [r.escape_energy / r.energy_scale for r in results]
        found = [f for f in finals if np.isfinite(f)]
        conv_rows.append({"method": method_name, "object": obj, "tool": tool,
                          "label": results[0].frame_label, "found": len(found),
                          "runs": len(results),
                          "time_to_2pct_s_mean": float(np.mean([t for t in t2
                                                                if np.isfinite(t)] or [np.nan])),
                          "time_to_2pct_s_max": float(np.max([t for t in t2
                                                              if np.isfinite(t)] or [np.nan])),
                          "final_dm_mean": float(np.mean(found)) if found else np.nan})
conv = pd.DataFrame(conv_rows)
write_table(conv, out / "tori-convergence", caption=f"{cap_iii}; plain BIT*: {plain_budget}. "
            "Time (s) until a run's best certified value is within 2 % of its final value, "
            "mean and max over the runs with a path (found of runs); final_dm_mean over them.")
conv

# %% [markdown]
# ## Simulated perturbation trials
#
# One record per point in the result store (`<store>/perturbation/`), resumable; a trial
# set already stored is read, not run again.

# %%
t_trials = time.time()
trial_res = pt.stored_study(pcfg, store, n_jobs=n_jobs)
trials, sim_points = ex.trial_tables(trial_res)
trials_wall = time.time() - t_trials
write_table(trials, out / "trials", caption=f"{cap_sim}. Per trial: tau (NaN: censored), wall, "
            "CPU and simulated seconds, simulated-to-real time ratio.")
trials.groupby("object", sort=False)[["wall_s", "sim_time_s", "sim_to_real"]].agg(["min", "max"])

# %%
points = points.merge(sim_points, on=["object", "tool"], how="left")
points = ex.merge_recorded(points, levels)
keep = ["object", "tool", "sfx_mean", "sfx_std", "sfx_rel_std_pct", "found", "runs",
        "reference_dm", "ball_error_pct", "lower_bound_dm", "lift_out_dm", "scripted_dm",
        "paper_normalized_escape_energy_dm_mean", "paper_normalized_escape_energy_dm_std",
        "perturbation_level_mean", "perturbation_level_std", "sim_tau_mean", "sim_tau_std",
        "sim_censored"]
write_table(points[keep], out / "fig-phys-points",
            caption=f"{cap_ii}; {cap_iii}; {cap_sim}. sfx_mean/std: e/(m g) in dm over runs "
            "with a certified path (sfx_rel_std_pct: std / mean in %); reference_dm: the "
            "ball's exact value (ball_error_pct: sfx's mean above it); paper_*: the paper's "
            "values; perturbation_level_*: recorded tau; sim_tau_*: simulated tau.")
points[keep]

# %% [markdown]
# ## Why sfx's tori are (nearly) equal, and the paper's are not
#
# Every cut is wider than the plate: the narrowest width the plate meets, the chord between
# the two cut faces at the tube's inner edge, is at least the plate's diagonal, so the
# plate passes the cut in any orientation. The cut is then not the bottleneck of the
# quasi-static escape: the ring can be lifted level until its tube clears the crest and
# slid out over the rim with the plate passing through the cut (`level_lift_dm`: the
# rise that costs, the same tube and the same start height for every cut). sfx's certified
# paths peak there (the ring level, its centre of mass at the crest plus the tube radius),
# and the quick-profile values sit just above it. The paper's values lie above sfx's
# certified upper bounds for every torus, and further above for the narrower cuts: a
# planner that has not found the passage yet (the plain-BIT* rows of the convergence
# table: no path at all for the narrowest cuts) reports a higher value. Escape energy
# measures the height of the barrier, not the width of the passage through it, so on this
# geometry it cannot separate the tori; the recorded levels may well reflect how rarely a
# random shake lines the cut up with the plate, which an energy does not capture.

# %%
passages = ex.tori_passages(points[points["method"] == tori_method[0]])
passages = passages.merge(ex.path_peaks(tori_groups), on="object", how="left")
write_table(passages, out / "tori-passages",
            caption=f"{cap_iii}. Per torus: the cut (deg), mass, centre of mass from the "
            "torus centre; the cut's chord at the tube's inner edge against the plate's "
            "thickness and diagonal (mm); level_lift_dm: the rise of the level ring lifted "
            "until its tube clears the crest (e/(m g), dm; the value of a level slide out "
            "through the cut, not a bound); sfx's mean certified value, the paper's, how "
            "far sfx's is below the paper's (%), the recorded tau; where sfx's paths peak: the "
            "ring's largest tilt (deg) and its centre of mass above the level-lift height "
            "(mm), over the runs.")
passages

# %%
corr = ex.correlations(points, bowl_method[0], n_boot=n_boot)
pairs = ex.pair_correlations(points, n_boot=n_boot)
write_table(pairs, out / "correlation", caption=f"{cap_ii}; {cap_iii}; {cap_sim}. Pearson r "
            "(Fisher-z 95 % CI), Spearman rho (bootstrap 95 % CI) and the fitted line of each "
            "pair, for the objects and the tori.")
pairs[["group", "pair", "points", "pearson_r", "pearson_lo", "pearson_hi", "spearman_rho",
       "spearman_lo", "spearman_hi", "slope", "slope_se"]]

# %% [markdown]
# ## Figure `fig-phys`
#
# The paper's values sit below the exact ones because its collision test accepted up to
# 2.5 mm of penetration (its objects could sink into the bowl and the plate along the
# way); sfx's test is exact, so its certified values are upper bounds of the true escape
# energy on the measured geometry.

# %%
import warnings

import matplotlib.pyplot as plt
from matplotlib.lines import Line2D

from sfx import plots

MARK = plots.TOOL_MARKERS
SHORT = {"ball": "ball", "tape": "tape", "glue": "glue", "banana": "banana"}


def label_points(ax, xs, ys, names):
    """Labels beside the markers, nudged apart vertically where they would overlap."""
    order = np.argsort(ys)
    placed = []
    span = (ax.get_ylim()[1] - ax.get_ylim()[0]) or 1.0
    xspan = (ax.get_xlim()[1] - ax.get_xlim()[0]) or 1.0
    for i in order:
        y = ys[i]
        for px, py in placed:
            if abs(px - xs[i]) < 0.12 * xspan and abs(py - y) < 0.05 * span:
                y = py + 0.05 * span
        placed.append((xs[i], y))
        ax.annotate(names[i], (xs[i], ys[i]), xytext=(xs[i] + 0.015 * xspan, y),
                    fontsize=6, va="center",
                    arrowprops={"arrowstyle": "-", "lw": 0.3, "color": "0.6"})


def scatter(ax, d, xc, xs, yc, ys, color, name, fit=True):
    if xc not in d.columns or yc not in d.columns:
        return d.iloc[:0]
    d = d[np.isfinite(pd.to_numeric(d[xc], errors="coerce"))
          & np.isfinite(pd.to_numeric(d[yc], errors="coerce"))]
    for _, r in d.iterrows():
        ax.errorbar(r[xc], r[yc], xerr=r.get(xs, 0) or 0, yerr=r.get(ys, 0) or 0,
                    fmt=MARK.get(r["tool"], "o"), color=color, ms=5, lw=0.6, capsize=1.5)
    if fit and len(d) >= 5:  # a band of 3-4 points (the tori) says nothing: r and rho do
        plots.fit_band(ax, d[xc].astype(float), d[yc].astype(float), color,
                       f"{name}: fit, 95 % band")
    return d


def finish(ax, xlabel, ylabel, title, d=None, xc=None, yc=None):
    import textwrap

    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title("\n".join(textwrap.wrap(title, 62)), fontsize=8)
    ax.grid(alpha=0.3)
    if d is not None and len(d):
        names = [SHORT.get(o, o.replace("torus_cut_", "cut ")) for o in d["object"]]
        label_points(ax, d[xc].to_numpy(float), d[yc].to_numpy(float), names)


def r_text(group, pair):
    row = pairs[(pairs["group"] == group) & (pairs["pair"] == pair)]
    if not len(row) or not np.isfinite(row["pearson_r"].iloc[0]):
        return "r: n/a"
    r = row.iloc[0]
    return (f"r = {r['pearson_r']:.2f} [{r['pearson_lo']:.2f}, {r['pearson_hi']:.2f}], "
            f"rho = {r['spearman_rho']:.2f}")


objects = points[points["object"].isin(ph.OBJECTS)]
tori_pts = points[points["object"].isin(ph.TORI)]
fig, axes = plt.subplots(2, 3, figsize=(15, 9))
E = r"$\bar e/(mg)$ (dm)"
TAU = r"recorded $\tau$"
for ax, d, tag in ((axes[0, 0], objects, "(ii) objects"), (axes[0, 1], tori_pts, "(iii) tori")):
    group = "objects" if d is objects else "tori"
    scatter(ax, d, "paper_normalized_escape_energy_dm_mean", "paper_normalized_escape_energy_dm_std",
            "perturbation_level_mean", "perturbation_level_std", "0.55", "paper")
    dd = scatter(ax, d, "sfx_mean", "sfx_std", "perturbation_level_mean",
                 "perturbation_level_std", "tab:blue", "sfx")
    finish(ax, E, TAU, f"{tag}: e vs recorded tau; sfx {r_text(group, ex.PAIRS[0][0])}; "
           f"paper {r_text(group, ex.PAIRS[1][0])}", dd, "sfx_mean", "perturbation_level_mean")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=6, loc="lower right")
ax = axes[0, 2]
colours = dict(zip([f"cut{c}" for c in (45, 60, 90, 120)],
                   ["tab:blue", "tab:orange", "tab:green", "tab:red"], strict=True))
for method_name, groups, style in ((tori_method[0], tori_groups, "-"),
                                   (plain_method[0], plain_groups, "--")):
    ct = conv[conv["method"] == method_name].set_index("label")
    for results in groups.values():
        lbl = results[0].frame_label
        t_end = max(r.wall_time_s for r in results)
        grid = np.linspace(0, t_end, 200)
        m = q.trace_matrix(results, grid, results[0].energy_scale)
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN columns: no path yet
            mean = np.nanmean(np.where(np.isfinite(m), m, np.nan), axis=0)
        ax.plot(grid, mean, style, color=colours[lbl],
                label=f"{lbl}, {'sfx' if style == '-' else 'plain BIT*'}")
        t2 = ct.loc[lbl, "time_to_2pct_s_mean"]
        if np.isfinite(t2):
            ax.axvline(t2, color=colours[lbl], lw=0.6, ls=":")
ax.set_xlabel("time (s, the run's clock; the seed search included)")
ax.set_ylabel(r"best certified $e/(mg)$ (dm), mean over runs with a path")
ax.set_title("(iii) tori: convergence, sfx (solid) and plain BIT* (dashed, the paper's "
             "method)\ndotted: mean time to within 2 % of each method's final value",
             fontsize=8)
ax.legend(fontsize=6, ncol=2)
ax.grid(alpha=0.3)
for ax, d, tag, group in ((axes[1, 0], objects, "objects", "objects"),
                          (axes[1, 1], tori_pts, "tori", "tori")):
    dd = scatter(ax, d, "sfx_mean", "sfx_std", "sim_tau_mean", "sim_tau_std", "tab:green", "sfx")
    finish(ax, E, r"simulated $\tau$", f"{tag}: e vs simulated tau; "
           f"{r_text(group, ex.PAIRS[2][0])}", dd, "sfx_mean", "sim_tau_mean")
ax = axes[1, 2]
for d, color, name in ((objects, "tab:purple", "objects"), (tori_pts, "tab:orange", "tori")):
    dd = scatter(ax, d, "sim_tau_mean", "sim_tau_std", "perturbation_level_mean",
                 "perturbation_level_std", color, name)
    finish(ax, r"simulated $\tau$", TAU, "", dd, "sim_tau_mean", "perturbation_level_mean")
ax.set_title(f"simulated vs recorded tau\nobjects {r_text('objects', ex.PAIRS[3][0])}\ntori "
             f"{r_text('tori', ex.PAIRS[3][0])}", fontsize=8)
if ax.get_legend_handles_labels()[0]:
    ax.legend(fontsize=6, loc="lower right")
handles = [Line2D([], [], marker=MARK[t], ls="", color="k", label=f"bowl {t[-1]}")
           for t in ("bowl_S", "bowl_M", "bowl_L")]
fig.legend(handles=handles, loc="upper center", ncol=3, fontsize=8, frameon=False,
           bbox_to_anchor=(0.5, 1.0))
fig.suptitle(f"{cap_ii}\n{cap_iii}; {cap_sim}\nThe paper's values sit below the exact ones: "
             "its collision test accepted up to 2.5 mm of penetration.", fontsize=8, y=1.06)
fig.tight_layout()
fig.savefig(out / "fig-phys.png", dpi=130, bbox_inches="tight")

# %%
pc = corr[corr["source"] == "paper"].set_index("group")
ball = points[points["object"] == "ball"]
summary = {
    "profile": profile, "time_s": bowl_time, "tori_time_s": tori_time, "seeds": seeds,
    "budget_bowls": bowl_budget, "budget_tori": tori_budget,
    "perturbation": pcfg.to_dict(),
    "paper_r_objects": float(pc.loc["objects", "pearson_r"]),
    "paper_r_tori": float(pc.loc["tori", "pearson_r"]),
    "correlation": corr.to_dict(orient="records"),
    "pairs": pairs.to_dict(orient="records"),
    "points": points[keep].to_dict(orient="records"),
    "n_points": len(points),
    "all_certified": bool((points["found"] == points["runs"]).all()),
    "max_rel_std_pct": float(points["sfx_rel_std_pct"].max()),
    "ball_max_error_pct": float(ball["ball_error_pct"].abs().max()),
    "tori_convergence": conv.to_dict(orient="records"),
    "trials_wall_s": trials_wall,
    "trial_wall_s_range": [float(trials["wall_s"].min()), float(trials["wall_s"].max())],
    "trial_sim_to_real_range": [float(trials["sim_to_real"].min()),
                                float(trials["sim_to_real"].max())],
    "notebook_wall_s": time.time() - t_start,
}
write_json(summary, out / "summary.json")
{k: summary[k] for k in ("paper_r_objects", "paper_r_tori", "n_points", "all_certified",
                         "max_rel_std_pct", "ball_max_error_pct", "trials_wall_s")}
