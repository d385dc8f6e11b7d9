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
# # Mask and fish: figure `fig-qual`
#
# Escape energy over the frames of the mask strap hooked behind an ear (44 frames, 18 DoF,
# elastic energy) and of a fish scooped by a shovel (70 frames, 15 DoF, gravity and
# elastic), mean and std over runs, with four key frames A-D. The paper ran 5-12 runs of
# 5 minutes of BIT* per frame; the budget here is the profile's (captions). Neither
# scenario has an exact reference: the mask's frames carry a certified scripted-removal
# upper bound (`removal_bound`, J), drawn as the dashed line; the fish has none. The
# paper's curves are figures only (no values in its text). The runs use sfx's recommended
# configuration (BIT* from the certified seed path, half the budget refining the
# bottleneck: `estimator.seed_path=true estimator.refine=0.5`): at seconds-scale budgets
# plain BIT* (the paper's method) often finds no path on the last fish frames. The fish
# runs use the seed without the refinement (`sfx.refine` does not handle chains yet).

# %% tags=["parameters"]
profile = "quick"
store = "results"
out_dir = "reports/qualitative"
n_jobs = 2
progress = True

# %%
from pathlib import Path

from sfx.config import compose
from sfx.reports import write_json, write_table
from sfx.studies import qualitative as ql
from sfx.studies import quantitative as q

prof = compose([f"profile={profile}"]).profile
out = Path(out_dir)
out.mkdir(parents=True, exist_ok=True)
seeds = list(range(prof.qual_seeds))
info = {s: ql.frame_info(s) for s in ("mask", "fish")}
keys = {s: ql.key_frames(s) for s in info}
frames = {s: ql.frames_to_run(len(info[s]), prof.qual_frame_step, keys[s]) for s in info}
configs = {"mask": q.BITSTAR_SFX, "fish": q.BITSTAR_SFX}
captions = {s: (f"{s}, {len(frames[s])} of {len(info[s])} frames (every "
                f"{prof.qual_frame_step}th and A-D), {configs[s][0]}, "
                f"{prof.qual_time_s:g} s per run, "
                f"seeds {seeds} ({len(seeds)} run(s) per frame)") for s in info}
print(captions, keys)

# %%
runs = {}
for s in info:
    runs[s], _ = q.run_grid(s, frames[s], [configs[s]], prof.qual_time_s, seeds,
                            store=store, n_jobs=n_jobs, progress=progress)
    runs[s].to_csv(out / f"{s}_runs.csv", index=False)
per = {s: q.per_frame(runs[s]) for s in info}
for s in info:
    write_table(per[s], out / f"fig-qual-{s}", caption=captions[s] + ". Mean and std over "
                "runs with a certified path (J).")
per["mask"].head()

# %%
pictures = {s: ql.render_key_frames(s, keys[s], out) for s in info}
pictures

# %%
from sfx import plots

mask_ref = info["mask"].rename(columns={"removal_bound": "reference"})
for s, refs, lbl in (("mask", mask_ref, "removal upper bound"), ("fish", None, "")):
    fig = plots.key_frames_figure(
        lambda ax, s=s, refs=refs, lbl=lbl: plots.frames_curve(
            per[s], refs, keys[s], ax=ax, ref_label=lbl), pictures[s], title=captions[s])
    fig.savefig(out / f"fig-qual-{s}.png", dpi=130, bbox_inches="tight")

# %%
summary = {"profile": profile, "time_s": prof.qual_time_s, "seeds": seeds,
           "frames": frames, "keys": keys}
for s in info:
    p = per[s].set_index("frame")
    summary[s] = {"n_frames": len(info[s]), "runs": len(runs[s]),
                  "found_fraction": float((p["found"] / p["runs"]).mean()),
                  "key_mean": {k: float(p.loc[i, "mean"]) for k, i in keys[s].items()}}
m = runs["mask"].merge(info["mask"][["frame", "removal_bound"]], on="frame")
summary["mask"]["fraction_at_or_below_removal_bound"] = float(
    (m["escape_energy"] <= m["removal_bound"] + 1e-9).mean())
write_json(summary, out / "summary.json")
{s: summary[s] for s in info}
