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
# elastic), with four key frames A-D. Two configurations run, each sfx's tuned default
# for its estimator (`conf/tuned/`, spelled out in the captions), both from the best
# certified seed path (the scenario's scripted escapes among them: the strap pulled off
# the ear, the fish lifted by the least height that clears its way and slid off, the
# fish's shape frozen and moved as a rigid body by the compiled roadmap in SE(3)):
# **sfx's configuration**, the compiled bottleneck roadmap (`estimator=roadmap`, every
# sample in the roadmap), and the optimal estimator's, BIT* with half the budget lowering
# the path's bottleneck (the paper's planner). Budgets are iteration and sample budgets
# (deterministic: the same commit gives the same numbers under any load), with a
# wall-clock safety net.
#
# Beside the two curves, as separate series: the **best-known** value of every plotted frame
# (`data/best_known/`: long searches of every configuration and the scripted escapes,
# the lowest certified value kept with its path) and, for the mask, the frames' scripted
# **removal bound** (certified). Every value is a certified upper bound (Eq. 4). The
# paper ran 5-12 runs of 5 minutes of BIT* per frame; its curves are figures only.
#
# The fish's first frames (0-12) escape at 0 J: lying on the table across the shovel's
# mouth, nothing stops the fish sliding along its spine off the table's edge (there is no
# friction in the quasi-static model), and the scripted slide certifies C = 0. From B
# (frame 16) to frame 28 the fish lies in the shovel's mouth with the hand in front of it,
# but the hand is a narrow fist in a 36 cm mouth: the frozen fish backs into the mouth,
# turns round the fist and slides off the table's side for a few mJ (B: about 1 mJ), so B
# is not the cage of the paper's figure in this geometry.

# %% tags=["parameters"]
profile = "quick"
store = "results"
out_dir = "reports/qualitative"
n_jobs = 2
progress = True

# %%
import time
from pathlib import Path

import pandas as pd

from sfx.config import compose
from sfx.reports import write_json, write_table
from sfx.studies import best_known as bk
from sfx.studies import qualitative as ql
from sfx.studies import quantitative as q

t0 = time.perf_counter()
prof = compose([f"profile={profile}"]).profile
out = Path(out_dir)
out.mkdir(parents=True, exist_ok=True)
seeds = list(range(prof.qual_seeds))
info = {s: ql.frame_info(s) for s in ("mask", "fish")}
keys = {s: ql.key_frames(s) for s in info}
frames = {s: ql.frames_to_run(len(info[s]), prof.qual_frame_step, keys[s]) for s in info}
def _bitstar(c):  # the optimal estimator's tuned default, its planner named in the label
    return (c[0].replace("sfx (", "sfx BIT* (", 1) if c[0] != "sfx" else "sfx BIT*", *c[1:])


# per scenario: (configuration, its budget per run: iterations, samples or None), sfx's first
configs = {s: ((q.sfx_configuration(s, "roadmap"), prof.qual_roadmap_samples.get(s)),
               (_bitstar(q.sfx_configuration(s)), prof.qual_iterations)) for s in info}
primary = {s: configs[s][0][0][0] for s in info}


def _budget(c, n) -> str:
    unit = "samples" if c[1] == "roadmap" else "iterations"
    return f"{n} {unit} per run" if n else f"{prof.qual_time_s:g} s per run"


captions = {s: (f"{s}, {len(frames[s])} of {len(info[s])} frames (every "
                f"{prof.qual_frame_step}th and A-D), seeds {seeds} ({len(seeds)} run(s) per "
                "frame and configuration): "
                + "; ".join(f"{c[0]}, {_budget(c, n)}" for c, n in configs[s])
                + f" (safety net {prof.qual_time_s:g} s)") for s in info}
print(captions, keys)

# %%
runs = {}
for s in info:
    runs[s] = pd.concat([q.run_grid(s, frames[s], [c], prof.qual_time_s, seeds, store=store,
                                    n_jobs=n_jobs, progress=progress, iterations=n)[0]
                         for c, n in configs[s]], ignore_index=True)
    runs[s].to_csv(out / f"{s}_runs.csv", index=False)
per = {s: q.per_frame(runs[s]) for s in info}
best = {s: bk.load_table(s) for s in info}
versus = {s: q.versus_best_known(per[s], best[s]) for s in info}
for s in info:
    write_table(versus[s][["method", "frame", "label", "median", "mean", "std", "found", "runs",
                           "over_budget", "best_known", "error_pct", "std_over_mean_pct",
                           "within_5pct", "e_start"]], out / f"fig-qual-{s}",
                caption=captions[s] + ". Median, mean and std over runs with a certified "
                "path (J); best_known: data/best_known; error_pct = 100 (median - best "
                "known) / best known (none where the best known is 0 J: within_5pct then "
                "means within 1 mJ); over_budget: runs past their safety net.")
versus["mask"].head()

# %%
pictures = {s: ql.render_key_frames(s, keys[s], out) for s in info}
pictures

# %%
from sfx import plots

series = {}
for s in info:
    b = best[s].rename(columns={"best_known_J": "value"})
    series[s] = {"best known (data/best_known)": b[["frame", "value"]]}
removal = info["mask"][["frame", "removal_bound"]].rename(columns={"removal_bound": "value"})
series["mask"]["scripted removal bound (certified)"] = removal[
    removal["frame"].isin(frames["mask"])]
for s in info:
    fig = plots.key_frames_figure(
        lambda ax, s=s: plots.deformable_curve(per[s], series[s], keys[s], ax=ax),
        pictures[s], title=captions[s])
    fig.savefig(out / f"fig-qual-{s}.png", dpi=130, bbox_inches="tight")

# %%
summary = {"profile": profile, "time_s": prof.qual_time_s, "iterations": prof.qual_iterations,
           "roadmap_samples": dict(prof.qual_roadmap_samples),
           "budget": {"text": "; ".join(f"{s}: " + ", ".join(f"{c[0]} {_budget(c, n)}"
                                                             for c, n in configs[s])
                                        for s in info) + f" (safety net {prof.qual_time_s:g} s)"},
           "seeds": seeds, "frames": frames, "keys": keys, "primary": primary,
           "configs": {s: [list(c[:3]) + [list(c[3]), n] for c, n in configs[s]]
                       for s in info}}


def _key_stats(v, s) -> dict:
    k = v.loc[list(keys[s].values())]
    return {
        "n_frames": len(info[s]), "runs": int(v["runs"].sum()),
        "found": int(v["found"].sum()), "found_fraction": float(v["found"].sum() / v["runs"].sum()),
        "frames_without_path": [int(f) for f in v.index[v["found"] == 0]],
        "over_budget": int(v["over_budget"].sum()),
        "key_median": {lbl: float(v.loc[i, "median"]) for lbl, i in keys[s].items()},
        "key_best_known": {lbl: float(v.loc[i, "best_known"]) for lbl, i in keys[s].items()},
        "key_error_pct": {lbl: float(v.loc[i, "error_pct"]) for lbl, i in keys[s].items()},
        "key_std_over_mean_pct": {lbl: float(v.loc[i, "std_over_mean_pct"])
                                  for lbl, i in keys[s].items()},
        "key_within_5pct": int(k["within_5pct"].sum()),
    }


for s in info:
    by = {m: d.set_index("frame") for m, d in versus[s].groupby("method", sort=False)}
    v = by[primary[s]]
    summary[s] = {**_key_stats(v, s),
                  "by_method": {m: _key_stats(d, s) for m, d in by.items()}}
m = runs["mask"][runs["mask"]["method"] == primary["mask"]].merge(
    info["mask"][["frame", "removal_bound"]], on="frame")
summary["mask"]["fraction_at_or_below_removal_bound"] = float(
    (m["escape_energy"] <= m["removal_bound"] + 1e-9).mean())
summary["wall_time_s"] = time.perf_counter() - t0
write_json(summary, out / "summary.json")
{s: summary[s] for s in info}
