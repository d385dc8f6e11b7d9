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
# # Figure `fig-additional-scenarios`, part 1: fish on a hook, Rubik cube, snap lock
#
# Escape energy over the frames of three of the paper's remaining scenarios, mean and
# std over runs, with four key frames A-D rendered beside each curve (like `fig-qual`):
# a rigid frozen fish hooked through its gill and lifted off a table (6 DoF, gravity), a
# Rubik cube held in one gripper, covered by a second, both turned horizontal, the cover
# opened (6 DoF, gravity; a cage in the middle), and a 2D snap lock whose key is inserted,
# latched, released by a pin and withdrawn (4 DoF, elastic only; energies in mJ). The
# paper plots these as figures only (no values in its text). Each run is BIT* from the
# best certified seed path (the model's own motions and the scenario's scripted escapes)
# with part of the budget refining the bottleneck; the budget is the profile's
# (captions). A frame where no run certified a path is labelled "suspected cage (no
# certified path within budget)", never given a number; the cube's frames that its
# inscribed-ball flood fill proves caged are shaded red. References: the fish's exact
# value where the path through x*_max certifies (hanging frames) and its analytic lower
# bound; the snap lock's certified withdrawal sweep (an upper bound) and analytic lower
# bound. The deformable scenarios of the figure (starfish, rope) are a separate notebook.

# %% tags=["parameters"]
profile = "quick"
store = "results"
out_dir = "reports/additional"
n_jobs = 2
progress = True

# %%
from pathlib import Path

from sfx.config import compose
from sfx.reports import write_json, write_table
from sfx.studies import additional as ad

prof = compose([f"profile={profile}"]).profile
out = Path(out_dir)
out.mkdir(parents=True, exist_ok=True)
info = {s: ad.frame_info(s) for s in ad.SCENARIOS}
keys = {s: ad.key_frames(info[s]) for s in info}
frames = {s: ad.frames_to_run(info[s], prof.additional_frame_step) for s in info}
captions = {}
for s in info:
    b = ad.budget(prof, s)
    spent = (f"{b['iterations']} planner iterations per run (safety net {b['time_s']:g} s)"
             if b["iterations"] is not None else f"{b['time_s']:g} s per run")
    captions[s] = (f"{s}: {len(frames[s])} of {len(info[s])} frames, BIT* + seed + refine "
                   f"{ad.REFINE[s]} (sfx), {spent}, seeds 0..{b['seeds'] - 1} "
                   f"({b['seeds']} run(s) per frame)")
print(captions, keys)

# %%
runs, per = {}, {}
for s in info:
    runs[s] = ad.run(s, prof, frames[s], store=store, n_jobs=n_jobs, progress=progress)
    runs[s].to_csv(out / f"{s}_runs.csv", index=False)
    per[s] = ad.per_frame(runs[s], info[s])
    write_table(ad.shown_table(per[s]), out / f"fig-additional-{s}",
                caption=captions[s] + ". Mean +- std over runs with a certified path, in the "
                "scenario's unit; found/runs; reference and lower bound where the scenario "
                "has them.")
per["snaplock"].head()

# %%
pictures = {s: ad.render_key_frames(s, keys[s], out) for s in info}
pictures

# %%
for s in info:
    fig = ad.figure(per[s], keys[s], pictures[s], caption=captions[s])
    fig.savefig(out / f"fig-additional-{s}.png", dpi=130, bbox_inches="tight")

# %%
summary = {"profile": profile, "scenarios": {s: ad.summary(s, runs[s], per[s], info[s], prof)
                                             for s in info}, "keys": keys, "frames": frames}
write_json(summary, out / "summary.json")
{s: {k: v for k, v in summary["scenarios"][s].items() if k != "key_mean_J"} for s in info}
