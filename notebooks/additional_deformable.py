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
# # Radish, starfish, rope: figure `fig-additional-scenarios` (deformable part)
#
# Escape energy over the frames of three deformable or articulated scenarios of the
# paper's `tab-scenarios`: a rubber band of 6 points (18 DoF, elastic energy) pushed down a
# bunch of radishes towards their tips; a five-armed starfish (16 DoF, gravity) dropped
# from a tilting palm into a bowl that a hand wobbles; a rope loop of two blood bags
# (18 DoF, gravity of the bags) grasped by a three-fingered gripper that turns its palm up
# and closes. Mean and std over runs, the scripted escape's certified bound dashed (an
# upper bound: every run starts from it), four key frames A-D below each curve. The runs
# use the paper's planner per scenario (BIT*, BIT*, RRT*) from the certified seed paths,
# half of a deterministic iteration budget lowering the bottleneck
# (`sfx.studies.additional_deformable.BUDGETS`). The paper's curves are figures only.

# %% tags=["parameters"]
profile = "quick"
store = "results"
out_dir = "reports/additional_deformable"
n_jobs = 2
progress = True

# %%
from pathlib import Path

from sfx.reports import write_json, write_table
from sfx.studies import additional_deformable as ad
from sfx.studies.scenario_table import scenario_table

out = Path(out_dir)
out.mkdir(parents=True, exist_ok=True)
budgets = {s: ad.budget(profile, s) for s in ad.SCENARIOS}
budgets

# %%
runs, what = {}, {}
for s in ad.SCENARIOS:
    runs[s], what[s] = ad.run(s, profile, store=store, n_jobs=n_jobs, progress=progress)
    runs[s].to_csv(out / f"{s}_runs.csv", index=False)
{s: len(r) for s, r in runs.items()}

# %%
captions = {s: (f"{s}: {len(w['frames'])} of {w['n_frames']} frames (one in "
                f"{budgets[s].frame_step} and A-D), {w['method']} ({w['planner']}), "
                + (f"{w['iterations']} iterations" if w["iterations"] else f"{w['time_s']:g} s")
                + f" per run, seeds {w['seeds']}") for s, w in what.items()}
per = {s: ad.per_frame(runs[s]) for s in ad.SCENARIOS}
for s in ad.SCENARIOS:
    write_table(per[s], out / f"fig-additional-{s}", caption=captions[s] + ". Mean and std "
                "over runs with a certified path, the scripted escape's certified bound and "
                "the gap below it (J).")
per["radish"].head()

# %%
pictures = {s: ad.render_key_frames(s, what[s]["keys"], out) for s in ad.SCENARIOS}
pictures

# %%
for s in ad.SCENARIOS:
    fig = ad.figure(per[s], what[s]["keys"], pictures[s], captions[s])
    fig.savefig(out / f"fig-additional-{s}.png", dpi=130, bbox_inches="tight")

# %%
table = scenario_table(profile, ad.SCENARIOS)
write_table(table, out / "tab-scenarios-deformable", caption="tab-scenarios: the radish, "
            "starfish and rope rows, sfx's beside the paper's (runtime: s per run; "
            "iterations: sfx's deterministic budget where it has one).")
table

# %%
summary = {"profile": profile, "scenarios": {}}
for s in ad.SCENARIOS:
    dof = int(table.set_index("scenario").loc[s, "dof"])
    summary["scenarios"][s] = ad.summary(runs[s], what[s], dof)
summary["compute_s"] = sum(v["compute_s"] for v in summary["scenarios"].values())
summary["table"] = table.to_dict("records")
write_json(summary, out / "summary.json")
{s: {k: v[k] for k in ("dof", "runs", "certified_fraction", "escape_energy_min",
                       "escape_energy_max", "seed_spread_max", "compute_s")}
 for s, v in summary["scenarios"].items()}
