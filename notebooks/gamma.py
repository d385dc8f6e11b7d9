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
# $\overline{C} = (C_e + \gamma C_l)/e^*$ with $e^*$ from the grid estimator's certified
# bracket. Every escape energy here is a certified upper bound (the path is re-checked
# exactly against the ellipses and $C(\sigma)$ recomputed).

# %% tags=["parameters"]
profile = "quick"  # smoke | quick | paper (conf/profile/)
time_s = None  # seconds per run; None: the profile's
n_seeds = None  # seeds per instance; None: the profile's
n_instances = None  # random instances; None: the profile's
store = "results"
out_dir = "reports/gamma"
n_jobs = 2
progress = True

# %%
from pathlib import Path

from sfx.config import compose
from sfx.reports import write_json, write_table
from sfx.studies import gamma

prof = compose([f"profile={profile}"]).profile
time_s = time_s or prof.time_s
seeds = list(range(n_seeds or prof.seeds))
instances = list(range(n_instances or prof.instances))
out = Path(out_dir)
out.mkdir(parents=True, exist_ok=True)
caption = (f"BIT* (1000 samples/batch, rewire 0.5), {time_s:g} s per run, "
           f"{len(instances)} random instances x seeds {seeds} = "
           f"{len(instances) * len(seeds)} runs per gamma; e* from the grid (800^2 cells)")
print(caption)

# %%
df = gamma.run_gamma_study(gamma.GAMMAS, instances, seeds, time_s=time_s, store=store,
                           n_jobs=n_jobs, progress=progress)
df.to_csv(out / "gamma_runs.csv", index=False)
df.head()

# %% [markdown]
# ## Table `tab-gamma`: $\overline{C}$ per $\gamma$, ours beside the paper's

# %%
table = gamma.gamma_table(df)
write_table(table, out / "tab-gamma", caption=caption)
table

# %% [markdown]
# ## Figure `app-gamma`

# %%
from sfx import plots

ax = plots.gamma_curve(table, caption=caption)
ax.figure.savefig(out / "app-gamma.png", dpi=150, bbox_inches="tight")

# %% [markdown]
# ## Figure `app-varying-gammas`: paths on the fixed instance for $\gamma \in \{0, 1, 10\}$

# %%
import numpy as np

from sfx.scenarios.ellipses import FIXED_INSTANCE, random_instance

paths = gamma.fixed_instance_paths((0.0, 1.0, 10.0), time_s=time_s, store=store,
                                   n_jobs=n_jobs, progress=progress)
fig = plots.scene_grid([
    (np.asarray(FIXED_INSTANCE), r.path,
     f"γ={g:g}: C_e={r.escape_energy:.3f}, C_l={r.path_length or np.inf:.2f}")
    for g, r in paths.items()
])
fig.savefig(out / "app-varying-gammas.png", dpi=150, bbox_inches="tight")

# %% [markdown]
# ## Figure `app-varying-obstacles`: the random instances with their $\gamma = 0$ paths

# %%
from sfx.studies.runner import run_many

res0 = run_many([[*gamma.instance_overrides(i), "estimator=optimal", "estimator.gamma=0.0",
                  f"budget.time_s={time_s}", f"seed={seeds[0]}", f"store={store}"]
                 for i in instances], n_jobs=n_jobs, progress=progress)
e_star = df.drop_duplicates("instance").set_index("instance")["e_star"]
fig = plots.scene_grid([
    (random_instance(i), r.path, f"instance {i}: C̄={r.escape_energy / e_star[i]:.4f}")
    for i, r in zip(instances, res0, strict=True)
], ncols=4)
fig.savefig(out / "app-varying-obstacles.png", dpi=150, bbox_inches="tight")

# %%
summary = {
    "profile": profile, "time_s": time_s, "seeds": seeds, "instances": instances,
    "runs_per_gamma": len(seeds) * len(instances),
    "gamma0_C_bar_mean": float(table.loc[table.gamma == 0.0, "sfx_mean"].iloc[0]),
    "gamma0_C_bar_min": float(df.loc[df.gamma == 0.0, "C_bar"].min()),
    "all_certified": bool(df["certified"].all()),
    "certified_fraction": float(df["certified"].mean()),
    "gamma0_all_certified": bool(df.loc[df.gamma == 0.0, "certified"].all()),
    # no certified upper bound may fall below the grid's certified lower bound
    "bounds_consistent": bool((df["C_e"] >= df["e_star_lower"] - 1e-9).all()),
    "fixed_gamma0_escape_energy": paths[0.0].escape_energy,
    "table": table.to_dict(orient="records"),
}
write_json(summary, out / "summary.json")
summary
