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
# # The elastic band on the wrist: figure `fig-quan` (iv)
#
# A closed band of n_b = 3..9 points (3 n_b DoF) around a conical frustum. The paper's
# reference 1/2 k n_b (s2 - s1)^2 (the band stretched to the regular n_b-gon around the top
# rim, x*_max) is certified achievable, so it is an **upper bound** and not the escape
# energy: a band tilted by some 20 degrees passes the rim with its high side first and
# needs less stretch (`sfx.scenarios.band.rolloff_paths`, the scripted roll-off among the
# seed paths). The paper's figure shows the error against its reference growing with n_b
# (the curse of dimensionality); its values are not printed in the text.
#
# Drawn as separate series: the paper's method (plain BIT*), sfx's configuration for the
# band, the compiled bottleneck roadmap from the certified seed path
# (`conf/tuned/band_roadmap.yaml`, spelled out in the caption; it replaced BIT* + seed +
# refine, `conf/tuned/band_optimal.yaml`, which at 200 iterations stayed 2.5-28 % above
# the best-known values), the **best-known** value
# per n_b (`data/best_known/`: long searches of every configuration and the scripted
# escapes, the lowest certified value kept) and the paper's reference. Budgets are
# iteration budgets (deterministic), with a wall-clock safety net.

# %% tags=["parameters"]
profile = "quick"
store = "results"
out_dir = "reports/band"
n_jobs = 2
progress = True

# %%
import time
from pathlib import Path

import pandas as pd

from sfx.config import compose
from sfx.reports import write_json, write_table
from sfx.studies import best_known as bk
from sfx.studies import quantitative as q

t0 = time.perf_counter()
prof = compose([f"profile={profile}"]).profile
out = Path(out_dir)
out.mkdir(parents=True, exist_ok=True)
seeds = list(range(prof.band_seeds))
configs = (q.BITSTAR, q.sfx_configuration("band", "roadmap"))
budgets = (prof.band_iterations, prof.band_roadmap_samples)
budget = (f"BIT* {prof.band_iterations} iterations, the roadmap {prof.band_roadmap_samples} "
          f"samples per run (safety net {prof.band_time_s:g} s)"
          if prof.band_iterations and prof.band_roadmap_samples
          else f"{prof.band_time_s:g} s per run")
caption = (f"band, n_b = 3..9, {budget}, seeds {seeds} ({len(seeds)} run(s) per n_b and "
           f"configuration); {configs[1][0]}; paper: BIT*, budget not stated for this figure")
print(caption)

# %%
df = pd.concat([q.run_grid("band", range(7), [c], prof.band_time_s, seeds, store=store,
                           n_jobs=n_jobs, progress=progress, iterations=n)[0]
                for c, n in zip(configs, budgets, strict=True)], ignore_index=True)
df.to_csv(out / "runs.csv", index=False)
best = bk.load_table("band")
table = q.band_table(df, best)
write_table(table, out / "fig-quan-iv", caption=caption + ". Escape energy (J): median and "
            "std over runs with a certified path; best_known: data/best_known (how: "
            "best_known_by); *_vs_best_pct against it, *_vs_reference_pct against the "
            "paper's reference (an upper bound, so negative errors are correct); found = "
            "runs with a certified path.")
table

# %%
from sfx import plots

pf = q.per_frame(df)
b = best.assign(n_b=[int(lbl[1:]) for lbl in best["label"]], value=best["best_known_J"])
ax = plots.band_curve(pf, caption=caption.split(";")[0], best_known=b[["n_b", "value"]])
ax.figure.savefig(out / "fig-quan-iv.png", dpi=150, bbox_inches="tight")

# %%
versus = q.versus_best_known(pf, best)
sfx_rows = versus[versus["method"] == configs[1][0]]
summary = {"profile": profile, "time_s": prof.band_time_s, "iterations": prof.band_iterations,
           "roadmap_samples": prof.band_roadmap_samples, "budget": {"text": budget},
           "seeds": seeds, "configs": [list(c[:3]) + [list(c[3])] for c in configs],
           "table": table.to_dict(orient="records"), "n_rows": len(table),
           "min_escape_energy": float(df["escape_energy"].min()),
           "found": {m: f"{int(d['found'].sum())}/{int(d['runs'].sum())}"
                     for m, d in pf.groupby("method", sort=False)},
           "over_budget": int(pf["over_budget"].sum()),
           "sfx_error_pct": dict(zip(sfx_rows["label"], sfx_rows["error_pct"], strict=True)),
           "sfx_std_over_mean_pct": dict(zip(sfx_rows["label"], sfx_rows["std_over_mean_pct"],
                                             strict=True)),
           "sfx_within_5pct": int(sfx_rows["within_5pct"].sum()),
           "best_below_reference": int((best["best_known_J"] < best["reference_J"]).sum()),
           "wall_time_s": time.perf_counter() - t0}
write_json(summary, out / "summary.json")
table[["n_b", "reference", "best_known", "best_known_by"]]
