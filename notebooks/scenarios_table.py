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
# # Table `tab-scenarios`: the scenarios, generated from the configs
#
# One row per sfx scenario: workspace dimension, DoF (from the model of frame 0; the band
# has one frame per n_b), rigid or not, the energies (E_g gravity, E_e elastic), planner,
# budget per run (runtime_s for wall-clock budgets; iterations: BIT*'s iteration budget
# where the profile uses iteration budgets) and runs per frame of the given profile, BIT*'s
# samples per batch
# (`conf/planner/bitstar.yaml`), number of frames; the paper's column beside it where the
# paper has the scenario (its `shovel` is our `fish`, its `hook` our `hookfish`, its `lock`
# our `snaplock`). The paper's full table follows.

# %% tags=["parameters"]
profile = "quick"
store = "results"  # relative paths: to the project root, wherever the kernel starts
out_dir = "reports/scenarios_table"
n_jobs = 2
progress = True

# %%
from sfx.paths import resolve
from sfx.reports import write_json, write_table
from sfx.studies import scenario_table as st

out = resolve(out_dir)
out.mkdir(parents=True, exist_ok=True)
table = st.scenario_table(profile)
write_table(table, out / "tab-scenarios", caption=f"sfx scenarios at profile `{profile}` "
            "(runtime_s: s per run for wall-clock budgets; iterations: BIT* iterations "
            "per run for iteration budgets, with a wall-clock safety net; runs: runs per "
            "frame), the paper's values as paper_*. The "
            "paper's hook column is its fish on a fishing hook (our hookfish); our ring on "
            "a hook (hook) has the same settings.")
table

# %%
paper = st.paper_table()
write_table(paper, out / "tab-scenarios-paper", caption="The paper's tab-scenarios (runtime "
            "per iteration per run, runs per iteration, samples per batch of BIT*).")
write_json({"profile": profile, "table": table.to_dict(orient="records"),
            "paper": paper.to_dict(orient="records")}, out / "summary.json")
paper
