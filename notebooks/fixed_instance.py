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
# certified, binary search's $e_-$ is probabilistic. Budgets come from the profile:
# iteration budgets at `smoke` and `quick` (speed is then measured in planner iterations),
# the paper's 10 s at `paper`.

# %% tags=["parameters"]
profile = "quick"
time_s = None  # seconds per run instead of the profile's budget; None: the profile's
n_seeds = None  # None: the profile's fixed_seeds
store = "results"  # relative paths: to the project root, wherever the kernel starts
out_dir = "reports/fixed_instance"
n_jobs = 2
progress = True

# %%
from sfx.config import compose
from sfx.paths import resolve, shown
from sfx.reports import write_json, write_table
from sfx.studies import fixed
from sfx.studies.budgets import as_budget, study_budget

prof = compose([f"profile={profile}"]).profile
budget = study_budget(prof, "fixed") if time_s is None else as_budget(time_s, "fixed")
seeds = list(range(n_seeds or prof.fixed_seeds))
store = str(resolve(store)) if store else store
out = resolve(out_dir)
out.mkdir(parents=True, exist_ok=True)
caption = (f"Fixed instance, {budget.describe(fixed.ESTIMATORS)}; seeds {seeds} "
           f"({len(seeds)} runs per estimator); BIT* 1000 samples/batch, rewire 0.5; grid "
           "800^2 cells. C-bar = certified escape energy / 0.85; 'best' of the grid row is "
           "its certified lower bound / 0.85; no_path: runs without a certified path.")
print(f"result store: {shown(store) if store else '(none)'}; reports: {shown(out)}")
print(caption)

# %%
df, grid, groups = fixed.run_fixed(seeds, budget, store=store, n_jobs=n_jobs,
                                    progress=progress)
df.to_csv(out / "runs.csv", index=False)
table = fixed.fixed_table(df, grid, axis=budget.axis)
write_table(table, out / "table", caption=caption)
table

# %% [markdown]
# ## Convergence: median certified bound over seeds, and the grid's certified bracket

# %%
from sfx import plots

ax = plots.convergence(groups, reference=0.85, time_s=budget.time_s, axis=budget.axis,
                       grid_bracket=(grid.lower_bound / 0.85, grid.escape_energy / 0.85),
                       grid_label="grid, 800² cells (certified bracket; no anytime trace)",
                       caption=f"Fixed instance (exact escape energy 0.85 J), seeds {seeds}: "
                       "median (line) and range (band) over seeds")
ax.figure.savefig(out / "convergence.png", dpi=150, bbox_inches="tight")

# %%
summary = {"profile": profile, "time_s": budget.time_s, "seeds": seeds,
           "budget": {**budget.as_dict(), "text": budget.describe(fixed.ESTIMATORS)},
           "planning_s": float(df["wall_time_s"].sum()),
           "table": table.to_dict(orient="records"),
           "grid": {"upper": grid.escape_energy, "lower": grid.lower_bound,
                    "wall_time_s": grid.wall_time_s}}
write_json(summary, out / "summary.json")
summary["grid"]
