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
# # The ring on the hook: figure `fig-quan` (ii, iii) and table `tab`
#
# 27 frames of a ring dropped onto a hook and swinging (pybullet). The reference of every
# frame is exact (the hook's tip must pass through the ring's disk; see
# `sfx/scenarios/hook.py`); escape energies are certified upper bounds, so a relative error
# is >= 0 up to the reference path's 2e-5 m margin. The paper ran 300 s x 5 runs per frame
# (tab-scenarios) and a 10-minute convergence study at frame B; the budgets here are the
# profile's (stated in every caption). Context measured while building sfx (not a result
# of this notebook): at frame B with 30 s x 5 seeds, plain BIT* reached a median +5.0 %
# and BIT* with the bottleneck refinement on 30 % of the budget (`estimator.refine=0.3`)
# +0.6 %. `tab` shows plain BIT* and sfx's recommended configuration (certified seed path
# and refinement, `estimator.seed_path=true estimator.refine=0.5`).

# %% tags=["parameters"]
profile = "quick"
store = "results"  # relative paths: to the project root, wherever the kernel starts
out_dir = "reports/hook"
n_jobs = 2
progress = True

# %%
from sfx.config import compose
from sfx.paths import resolve, shown
from sfx.reports import write_json, write_table
from sfx.studies import quantitative as q
from sfx.studies.budgets import study_budget

prof = compose([f"profile={profile}"]).profile
budget, b_budget = study_budget(prof, "hook"), study_budget(prof, "hook_b")
store = str(resolve(store)) if store else store
out = resolve(out_dir)
out.mkdir(parents=True, exist_ok=True)
seeds = list(range(prof.hook_seeds))
b_seeds = list(range(prof.hook_b_seeds))
refs = q.frame_references("hook")
B = int(refs.index[refs["label"] == "B"][0])
frames = q.hook_frames(prof, len(refs), B)
keys = {r.label: int(r.frame) for r in refs.itertuples() if r.label}
methods = [(c[1], c[2]) for c in q.HOOK_ESTIMATORS]
cap_ii = (f"hook, {len(frames)} of {len(refs)} frames, {budget.describe(methods)}; "
          f"seeds {seeds} ({len(seeds)} run(s) per frame and estimator)")
cap_iii = (f"hook frame B, {b_budget.describe([(c[1], c[2]) for c in q.HOOK_B_CONFIGS])}; "
           f"seeds {b_seeds} ({len(b_seeds)} run(s) per planner); paper: 300 s x 5 runs (tab), "
           "10 min (iii)")
print(f"result store: {shown(store) if store else '(none)'}; reports: {shown(out)}")
print(cap_ii, "|", cap_iii)
refs[["frame", "label", "reference"]].T

# %% [markdown]
# ## Figure fig-quan (ii): escape energy over the frames

# %%
df, _ = q.run_grid("hook", frames, q.HOOK_ESTIMATORS, budget, seeds, store=store,
                   n_jobs=n_jobs, progress=progress)
df.to_csv(out / "frames_runs.csv", index=False)
pf = q.per_frame(df)
write_table(pf, out / "fig-quan-ii", caption=cap_ii + ". mean/std over runs with a "
            "certified path (J; found/runs counts them); rel_error_pct of the mean against "
            "the exact reference.")
pf.groupby("method")[["rel_error_pct", "found"]].describe().T

# %%
from sfx import plots

ax = plots.frames_curve(pf, refs, keys, caption=cap_ii)
ax.figure.savefig(out / "fig-quan-ii.png", dpi=150, bbox_inches="tight")

# %% [markdown]
# ## Frame B: convergence (fig-quan iii) and planners (tab)

# %%
dfb, groups = q.run_grid("hook", [B], q.HOOK_B_CONFIGS, b_budget, b_seeds,
                         store=store, n_jobs=n_jobs, progress=progress)
dfb.to_csv(out / "frame_b_runs.csv", index=False)
tab = q.planner_table(dfb)
write_table(tab, out / "tab", caption=cap_iii + ". Deviation from the reference "
            f"({refs.loc[B, 'reference']:.5f} J), mean and std over runs in %; found: runs "
            f"with a certified path; AIT* is {q.NOT_BOUND}: the paper's value only.")
tab

# %%
conv = q.convergence_stats({k.split("@")[0]: v for k, v in groups.items()
                            if k.split("@")[0] in ("BIT*", "binary", "conservative",
                                                    q.BITSTAR_SFX[0])},
                           b_budget.time_s, axis=b_budget.axis)
conv.to_csv(out / "fig-quan-iii.csv", index=False)
ax = plots.convergence_band(conv, refs.loc[B, "reference"],
                            caption=cap_iii.split(";")[0] + " (mean, std; where all runs "
                            "have a path)")
ax.figure.savefig(out / "fig-quan-iii.png", dpi=150, bbox_inches="tight")

# %%
summary = {
    "profile": profile, "time_s": budget.time_s, "seeds": seeds, "frames": frames,
    "budget": {**budget.as_dict(), "text": budget.describe(methods)},
    "b_budget": {**b_budget.as_dict(),
                 "text": b_budget.describe([(c[1], c[2]) for c in q.HOOK_B_CONFIGS])},
    "b_time_s": b_budget.time_s, "b_seeds": b_seeds, "frame_b": B,
    "reference": refs["reference"].tolist(), "n_frames": len(refs),
    "rel_error_pct": pf.groupby("method")["rel_error_pct"].mean().to_dict(),
    "min_rel_error": float(df["rel_error"].min()),
    "found_fraction": float(df["certified"].mean()),
    "planning_s": float(df["wall_time_s"].sum() + dfb["wall_time_s"].sum()),
    "tab": tab.to_dict(orient="records"),
}
write_json(summary, out / "summary.json")
{k: summary[k] for k in ("rel_error_pct", "min_rel_error")}
