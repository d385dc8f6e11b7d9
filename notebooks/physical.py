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
# Four objects in three bowls on a robot flange (ii) and four tori with a cut in bowl S
# (iii). sfx computes the normalised escape energy e / (m g) (dm) of each settled frame
# (mean, std over runs); the perturbation levels tau at which the real objects escaped
# are the recorded means and stds of 8 trials each, read from the paper's figure
# (`data/recorded/perturbation_levels.csv`; a per-trial file `object, tool, trial,
# perturbation_level` can be passed as `levels_file` instead, see `data/README.md`).
# The correlation (Pearson r with a Fisher-z 95 % CI, Spearman rho with a bootstrap CI, a
# least-squares line with standard errors) is computed for sfx's values and for the
# paper's simulated values that the data file carries. The ball's reference (exact) and
# the pure-lift upper bounds of the scenarios bound what a run can certify. The runs use
# sfx's recommended configuration (BIT* from the certified lift seed, half the budget
# refining the bottleneck): every run then certifies a value, also at seconds-scale
# budgets where plain BIT* (the paper's method) may find no path in a narrow passage.

# %% tags=["parameters"]
profile = "quick"
store = "results"
out_dir = "reports/physical"
n_jobs = 2
progress = True
levels_file = None  # None: data/recorded/perturbation_levels.csv
n_boot = None  # bootstrap resamples of Spearman's CI (None: 10000; 2000 at smoke)

# %%
from pathlib import Path

from sfx.config import compose
from sfx.reports import write_json, write_table
from sfx.studies import experiment as ex
from sfx.studies import physical as ph
from sfx.studies import quantitative as q

prof = compose([f"profile={profile}"]).profile
out = Path(out_dir)
out.mkdir(parents=True, exist_ok=True)
seeds = list(range(prof.phys_seeds))
n_boot = n_boot or (2000 if profile == "smoke" else 10_000)
method = q.BITSTAR_SFX
levels = ph.load_perturbation_levels(levels_file or ph.DEFAULT_FILE)
cap_ii = (f"bowls S/M/L x 4 objects, {method[0]}, {prof.phys_time_s:g} s per run, seeds {seeds} "
          f"({len(seeds)} runs per point); paper: 8 runs per point; tau: 8 trials each")
cap_iii = (f"tori in bowl S, {method[0]}, {prof.tori_time_s:g} s per run, seeds {seeds} "
           f"({len(seeds)} runs per torus); paper: 8 runs per point")
print(cap_ii, "|", cap_iii)

# %% [markdown]
# ## sfx's escape energies

# %%
bowl, _ = q.run_grid("bowl", range(12), [method], prof.phys_time_s, seeds, store=store,
                     n_jobs=n_jobs, progress=progress)
tori, tori_groups = q.run_grid("tori", range(4), [method], prof.tori_time_s, seeds,
                               store=store, n_jobs=n_jobs, progress=progress)
bowl.to_csv(out / "bowl_runs.csv", index=False)
tori.to_csv(out / "tori_runs.csv", index=False)
import pandas as pd

points = ex.merge_recorded(ex.per_point(pd.concat([bowl, tori], ignore_index=True)), levels)
write_table(points, out / "fig-phys-points", caption=f"{cap_ii}; {cap_iii}. sfx_mean/std: "
            "e/(m g) in dm over runs with a certified path; paper_*: the paper's values; "
            "reference_dm: the ball's exact value.")
points.filter(["object", "tool", "sfx_mean", "sfx_std", "found",
               "paper_normalized_escape_energy_dm_mean", "perturbation_level_mean"])

# %%
corr = ex.correlations(points, method[0], n_boot=n_boot)
write_table(corr, out / "correlation", caption=f"{cap_ii}; {cap_iii}. Correlation of e/(m g)"
            " with the recorded perturbation level, for sfx's values and the paper's.")
corr[["group", "source", "points", "pearson_r", "pearson_lo", "pearson_hi", "spearman_rho",
      "spearman_lo", "spearman_hi", "slope", "slope_se"]]

# %%
import matplotlib.pyplot as plt
import numpy as np

from sfx import plots

fig, axes = plt.subplots(1, 3, figsize=(14, 4))
objects = points[points["object"].isin(ph.OBJECTS)]
tori_pts = points[points["object"].isin(ph.TORI)]
plots.phys_scatter(objects, axes[0], caption="(ii) " + cap_ii.split(";")[0])
plots.phys_scatter(tori_pts, axes[1], caption="(iii) " + cap_iii.split(";")[0])
grid = np.linspace(0, prof.tori_time_s, 100)
conv = {}
for results in tori_groups.values():
    m = q.trace_matrix(results, grid, results[0].energy_scale)
    with np.errstate(invalid="ignore"):
        conv[results[0].frame_label] = np.where(np.isfinite(m).all(0), m.mean(0), np.nan)
    axes[2].plot(grid, conv[results[0].frame_label], label=results[0].frame_label)
axes[2].set_xlabel("time (s)")
axes[2].set_ylabel("best e/(m g) (dm), mean over runs")
axes[2].set_title("(iii) tori: convergence (mean where every run has a path)", fontsize=8)
axes[2].legend(fontsize=7)
axes[2].grid(alpha=0.3)
fig.tight_layout()
fig.savefig(out / "fig-phys.png", dpi=140, bbox_inches="tight")

# %%
pc = corr[corr["source"] == "paper"].set_index("group")
summary = {
    "profile": profile, "time_s": prof.phys_time_s, "tori_time_s": prof.tori_time_s,
    "seeds": seeds,
    "paper_r_objects": float(pc.loc["objects", "pearson_r"]),
    "paper_r_tori": float(pc.loc["tori", "pearson_r"]),
    "correlation": corr.to_dict(orient="records"),
    "points": points.to_dict(orient="records"),
    "n_points": len(points),
}
write_json(summary, out / "summary.json")
{k: summary[k] for k in ("paper_r_objects", "paper_r_tori", "n_points")}
