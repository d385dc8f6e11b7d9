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
# # The hybrid cost and gamma (appendix: `tab-gamma`, `app-gamma`, `app-varying-gammas`)
#
# BIT* minimises the hybrid cost $c_e + \gamma c_l$ on the 2D ellipse benchmark;
# $\overline{C} = (C_e + \gamma C_l)/e^*$ with $e^*$ the grid estimator's certified upper
# bound (800² cells; its certified bracket is printed beside it). Every escape energy
# here is a certified upper bound (the path is re-checked exactly against the ellipses and
# $C(\sigma)$ recomputed). Budgets come from the profile (`conf/profile/`): iteration
# budgets at `smoke` and `quick` (the same tables on any machine), the paper's 10 s at
# `paper`.

# %% tags=["parameters"]
profile = "quick"  # smoke | quick | paper (conf/profile/)
time_s = None  # seconds per run instead of the profile's budget; None: the profile's
n_seeds = None  # seeds per instance; None: the profile's
n_instances = None  # random instances; None: the profile's
store = "results"  # relative paths: to the project root, wherever the kernel starts
out_dir = "reports/gamma"
n_jobs = 2
progress = True

# %%
from sfx.config import compose
from sfx.paths import resolve, shown
from sfx.reports import write_json, write_table
from sfx.studies import gamma
from sfx.studies.budgets import as_budget, study_budget

prof = compose([f"profile={profile}"]).profile
budget = study_budget(prof, "gamma") if time_s is None else as_budget(time_s, "gamma")
seeds = list(range(n_seeds or prof.seeds))
instances = list(range(n_instances or prof.instances))
store = str(resolve(store)) if store else store
out = resolve(out_dir)
out.mkdir(parents=True, exist_ok=True)
caption = (f"BIT* (1000 samples/batch, rewire 0.5), {budget.describe()}; "
           f"{len(instances)} random instances x seeds {seeds} = "
           f"{len(instances) * len(seeds)} runs per gamma; e* from the grid (800^2 cells)")
print(f"result store: {shown(store) if store else '(none)'}; reports: {shown(out)}")
print(caption)

# %%
df = gamma.run_gamma_study(gamma.GAMMAS, instances, seeds, budget=budget, store=store,
                           n_jobs=n_jobs, progress=progress)
df.to_csv(out / "gamma_runs.csv", index=False)
df.head()

# %% [markdown]
# ## Table `tab-gamma`: $\overline{C}$ per $\gamma$, ours beside the paper's

# %%
table = gamma.gamma_table(df)
write_table(table, out / "tab-gamma", caption=caption + ". runs: runs with a certified path "
            "(mean and std over them); no_path: runs without one (C-bar = inf).")
table

# %% [markdown]
# ## Figure `app-gamma`

# %%
from sfx import plots

ax = plots.gamma_curve(table, caption=caption)
ax.figure.savefig(out / "app-gamma.png", dpi=150, bbox_inches="tight")

# %% [markdown]
# ## Figure `app-varying-gammas`: paths on the fixed instance for $\gamma \in \{0, 1, 10\}$
#
# With $\gamma = 0$ every path below the bottleneck costs the same, so the planner's path
# may wander; it is drawn shortened with its escape energy kept (ties in the max cost
# broken by length, `sfx.refine.shorten`). For $\gamma > 0$ the dashed path is the best
# path *below* the middle ellipse (the strategy of the paper's $\gamma = 1$ panel), found
# by the same planner with the gap above the middle ellipse closed: the costs say which
# strategy is cheaper.

# %%
import numpy as np

from sfx.scenarios.ellipses import FIXED_INSTANCE, random_instance

paths = gamma.fixed_instance_paths(gamma.FIGURE_GAMMAS, budget=budget, store=store,
                                   n_jobs=n_jobs, progress=progress)
below = gamma.fixed_instance_paths((1.0, 10.0), budget=budget, store=store, n_jobs=n_jobs,
                                   progress=progress, below_middle=True)


def hybrid(r, g):
    return r.escape_energy + g * (r.path_length if r.path_length is not None else np.inf)


scenes, crossover = [], None
for g, r in paths.items():
    if g == 0.0:
        tidy, length = gamma.tidy_path(r)
        title = (f"γ = 0: C_e = {r.escape_energy:.3f} J, C_l = {r.path_length or np.inf:.2f}"
                 f"\n(drawn shortened at equal C_e: C_l = {length:.2f})" if tidy is not None
                 else "γ = 0: no certified path")
        scenes.append((np.asarray(FIXED_INSTANCE), tidy, title))
        continue
    b = below[g]
    title = (f"γ = {g:g}: C_e = {r.escape_energy:.3f} J, C_l = {r.path_length or np.inf:.2f}"
             f"\nC_e + γ C_l = {hybrid(r, g):.3f} (sfx); below the middle: {hybrid(b, g):.3f}")
    scenes.append((np.asarray(FIXED_INSTANCE), r.path, title,
                   [(b.path, "best path below the middle ellipse")] if b.path is not None
                   else []))
    if b.found and r.found and b.path_length and r.path_length > 0:
        dl = b.path_length - r.path_length
        if dl > 0 and r.escape_energy > b.escape_energy:
            crossover = (r.escape_energy - b.escape_energy) / dl
note = ("Green: sfx's certified path; orange: obstacles; black dot: start (0, 0); blue bar: "
        "the goal region. ")
if crossover is not None:
    note += (f"Going over the middle ellipse costs more energy but is shorter: it is the "
             f"cheaper strategy for every gamma above {crossover:.2f} (from the costs drawn "
             "here), so gamma = 1 and gamma = 10 give the same path. The paper's gamma = 1 "
             "panel shows a different path ('a compromise'); the best path below the middle "
             "ellipse (dashed, found with the gap above it closed) costs more under the same "
             "hybrid cost.")
fig = plots.scene_grid(scenes, note=note)
fig.savefig(out / "app-varying-gammas.png", dpi=150, bbox_inches="tight")

# %% [markdown]
# ## Figure `app-varying-obstacles`: the random instances with their $\gamma = 0$ paths

# %%
from sfx.studies.runner import run_many

res0 = run_many([gamma.run_overrides(i, 0.0, seeds[0], budget, store=store) for i in instances],
                n_jobs=n_jobs, progress=progress)
refs = df.drop_duplicates("instance").set_index("instance")
scenes = []
for i, r in zip(instances, res0, strict=True):
    e_star, lo = refs.loc[i, "e_star"], refs.loc[i, "e_star_lower"]
    tidy, _ = gamma.tidy_path(r, gamma.instance_overrides(i))
    head = (f"instance {i}: C̄ = {r.escape_energy / e_star:.4f}" if r.found
            else f"instance {i}: no certified path")
    scenes.append((random_instance(i), tidy,
                   f"{head}\ne* = {e_star:.4f} J, grid bracket [{lo:.4f}, {e_star:.4f}]"))
fig = plots.scene_grid(scenes, ncols=min(4, len(scenes)), note=(
    "gamma = 0, seed " + str(seeds[0]) + "; paths drawn shortened at equal C_e. "
    "C-bar = C_e / e*, with e* the grid's certified upper bound (800^2 cells); the grid "
    "brackets the exact escape energy in [lower, e*], so a C-bar within (lower / e*, 1) "
    "is an upper bound finer than the grid's own, not an error."))
fig.savefig(out / "app-varying-obstacles.png", dpi=150, bbox_inches="tight")

# %%
summary = {
    "profile": profile, "time_s": budget.time_s, "seeds": seeds, "instances": instances,
    "budget": {**budget.as_dict(), "text": budget.describe()},
    "runs_per_gamma": len(seeds) * len(instances),
    "gamma0_C_bar_mean": float(table.loc[table.gamma == 0.0, "sfx_mean"].iloc[0]),
    "gamma0_C_bar_min": float(df.loc[df.gamma == 0.0, "C_bar"].min()),
    "all_certified": bool(df["certified"].all()),
    "certified_fraction": float(df["certified"].mean()),
    "gamma0_all_certified": bool(df.loc[df.gamma == 0.0, "certified"].all()),
    # no certified upper bound may fall below the grid's certified lower bound
    "bounds_consistent": bool((df["C_e"] >= df["e_star_lower"] - 1e-9).all()),
    "fixed_gamma0_escape_energy": paths[0.0].escape_energy,
    "hybrid_over_vs_below": {str(g): [hybrid(paths[g], g), hybrid(below[g], g)]
                             for g in below},
    "crossover_gamma": crossover,
    "planning_s": float(df["wall_time_s"].sum()),
    "table": table.to_dict(orient="records"),
}
write_json(summary, out / "summary.json")
{k: summary[k] for k in ("gamma0_C_bar_mean", "certified_fraction", "crossover_gamma")}
