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
# # The fixed ellipse instance: every estimator against the exact escape energy 0.85
#
# $\overline{C} = C(\hat\sigma)/e^*$ with $e^* = 0.85$ exactly (the top of the third
# ellipse). Escape energies are certified upper bounds; the grid's lower bound is
# certified, binary search's $e_-$ is probabilistic.

# %% tags=["parameters"]
profile = "quick"
time_s = None  # None: the profile's fixed_time_s
n_seeds = None  # None: the profile's fixed_seeds
store = "results"
out_dir = "reports/fixed_instance"
n_jobs = 2
progress = True

# %%
from pathlib import Path

from sfx.config import compose
from sfx.reports import write_json, write_table
from sfx.studies import fixed

prof = compose([f"profile={profile}"]).profile
time_s = time_s or prof.fixed_time_s
seeds = list(range(n_seeds or prof.fixed_seeds))
out = Path(out_dir)
out.mkdir(parents=True, exist_ok=True)
caption = (f"Fixed instance, {time_s:g} s per run, seeds {seeds} ({len(seeds)} runs per "
           "estimator); BIT* 1000 samples/batch, rewire 0.5; RRT searches 1 s each; grid "
           "800^2 cells. C-bar = certified escape energy / 0.85; 'best' of the grid row is "
           "its certified lower bound / 0.85.")
print(caption)

# %%
df, grid, groups = fixed.run_fixed(seeds, time_s, store=store, n_jobs=n_jobs,
                                    progress=progress)
df.to_csv(out / "runs.csv", index=False)
table = fixed.fixed_table(df, grid)
write_table(table, out / "table", caption=caption)
table

# %% [markdown]
# ## Convergence: median certified bound over seeds vs time

# %%
from sfx import plots

ax = plots.convergence(groups, reference=0.85, time_s=time_s, caption=caption.split(";")[0])
ax.figure.savefig(out / "convergence.png", dpi=150, bbox_inches="tight")

# %%
summary = {"profile": profile, "time_s": time_s, "seeds": seeds,
           "table": table.to_dict(orient="records"),
           "grid": {"upper": grid.escape_energy, "lower": grid.lower_bound,
                    "wall_time_s": grid.wall_time_s}}
write_json(summary, out / "summary.json")
summary["grid"]
