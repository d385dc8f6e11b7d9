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
# rim, x*_max) is certified achievable, so it is an **upper bound**: a tilted band passes
# the rim with less stretch, and certified escape energies below it are correct (relative
# errors can be negative; see `sfx/scenarios/band.py`). The paper's figure shows the error
# growing with n_b (the curse of dimensionality); its values are not printed in the text
# ("figure only" below). Context measured while building sfx (not a result of this
# notebook): in 60 s plain BIT* found no path for n_b = 6..9, while sfx's recommended
# configuration (certified stretch-and-lift seed + bottleneck refinement,
# `estimator.seed_path=true estimator.refine=0.5`) reached 0.02-5 % of the reference.
# Both are run here, side by side.

# %% tags=["parameters"]
profile = "quick"
store = "results"
out_dir = "reports/band"
n_jobs = 2
progress = True

# %%
from pathlib import Path

from sfx.config import compose
from sfx.reports import write_json, write_table
from sfx.studies import quantitative as q

prof = compose([f"profile={profile}"]).profile
out = Path(out_dir)
out.mkdir(parents=True, exist_ok=True)
seeds = list(range(prof.band_seeds))
caption = (f"band, n_b = 3..9, {prof.band_time_s:g} s per run, seeds {seeds} "
           f"({len(seeds)} run(s) per n_b and configuration); paper: BIT*, budget not "
           "stated for this figure (300 s in the paper profile)")
print(caption)

# %%
df, _ = q.run_grid("band", range(7), q.BAND_CONFIGS, prof.band_time_s, seeds, store=store,
                   n_jobs=n_jobs, progress=progress)
df.to_csv(out / "runs.csv", index=False)
table = q.band_table(df)
write_table(table, out / "fig-quan-iv", caption=caption + ". Escape energy (J): mean over "
            "runs with a certified path; error against the paper's reference (an upper "
            "bound); found = runs with a certified path.")
table

# %%
from sfx import plots

ax = plots.band_curve(q.per_frame(df), caption=caption.split(";")[0])
ax.figure.savefig(out / "fig-quan-iv.png", dpi=150, bbox_inches="tight")

# %%
summary = {"profile": profile, "time_s": prof.band_time_s, "seeds": seeds,
           "table": table.to_dict(orient="records"), "n_rows": len(table),
           "min_escape_energy": float(df["escape_energy"].min())}
write_json(summary, out / "summary.json")
table[["n_b", "reference", "bitstar_error_pct", "sfx_error_pct"]]
