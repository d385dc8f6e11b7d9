"""Benchmarks of the radish, starfish and rope scenarios (section ``deformable`` of
``nox -s bench``): the tuned default against the paper's plain planner at the key frames,
and the validity-check throughput of their collision tests.

The tuned default (``conf/tuned/<name>_optimal.yaml``, ``conf/tuned_planner/``) is the
paper's planner of the scenario (BIT*, BIT*, RRT*) from the certified seed paths (the
scripted escape among them) with half of a deterministic iteration budget refining the
bottleneck, the budget of the quick profile (:data:`sfx.studies.additional_deformable.BUDGETS`);
the baseline is the same planner plain (``~tuned ~tuned_planner``: no seed, no refinement,
the library's batch size) for a wall-clock budget. Rows are compared with the frame's
scripted bound (an upper bound every seeded run meets).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from sfx.bench.cases import PLAIN, case
from sfx.config import compose
from sfx.scenarios import frames_of, load_scene

SCENARIOS = ("radish", "starfish", "rope")


def _paper_planner(name: str) -> str:
    from sfx.studies.additional_deformable import PLANNERS

    return PLANNERS[name]


def cases(suite_name: str) -> list[dict]:
    """Per scenario, key frame and seed: the tuned default and the plain planner."""
    from sfx.studies.additional_deformable import budget

    smoke = suite_name == "smoke"
    seeds = (0,) if smoke else (0, 1)
    labels = ("A", "D") if smoke else ("A", "B", "C", "D")
    plain_s = 1.0 if smoke else 10.0
    out = []
    for name in SCENARIOS:
        b = budget("smoke" if smoke else "quick", name)
        planner = _paper_planner(name)
        fs = frames_of(compose([f"scenario={name}"]).scenario)
        for label in labels:
            bound = float(fs[fs.index_of(label)].params["scripted_bound"])
            for seed in seeds:
                common = [f"scenario={name}", f"frame={label}", f"planner={planner}",
                          f"seed={seed}"]
                out.append(case("deformable", "tuned default", [
                    *common, f"budget.iterations={b.iterations}", f"budget.time_s={b.time_s}"],
                    bench_scenario=name, label=label, scripted_bound=bound))
                out.append(case("deformable", f"plain, {plain_s:g} s", [
                    *PLAIN, *common, f"budget.time_s={plain_s}"],
                    bench_scenario=name, label=label, scripted_bound=bound))
    return out


def table(rows: list[dict]) -> pd.DataFrame:
    """Per scenario, configuration and key frame: found/runs, median certified escape
    energy, the scripted bound, how many runs are at or below it, median wall time."""
    df = pd.DataFrame([r for r in rows if r["section"] == "deformable"])
    if df.empty:
        return df
    df["finite"] = np.isfinite(df["escape_energy"].astype(float))
    df["below"] = df["escape_energy"].astype(float) <= df["scripted_bound"].astype(float) + 1e-9
    g = df.groupby(["bench_scenario", "name", "label"], sort=False)
    t = g.agg(runs=("seed", "size"), found=("finite", "sum"),
              median_escape_J=("escape_energy", "median"),
              scripted_bound_J=("scripted_bound", "first"),
              at_or_below_bound=("below", "sum"),
              median_wall_s=("process_wall_s", "median")).reset_index()
    return t.rename(columns={"bench_scenario": "scenario", "name": "configuration"})


def throughput_rows(states: int, min_s: float) -> list[dict]:
    """Validity checks per second of each scenario's default test and of pybullet (the
    rope's with its inextensibility constraint in both)."""
    from sfx.bench.throughput import measure, sample_states, with_collision
    from sfx.collision import make_collision
    from sfx.collision.constrained import ConstrainedCollision, with_constraint

    rows = []
    for name, frame in (("radish", "A"), ("starfish", "D"), ("rope", "D")):
        scene = load_scene(compose([f"scenario={name}"]).scenario, frame)
        p = scene.problem
        label = f"{name} ({p.model.n_dof} DoF)"
        xs, ys = sample_states(p, states)
        base = measure(p, xs, ys, min_s)
        rows.append({"scenario": label, "collision test": "sfx default", **base, "ratio": 1.0})
        col = make_collision(p.model, scene.world, "pybullet")
        if isinstance(p.collision, ConstrainedCollision):
            col = with_constraint(col, p.collision.violated)
        m = measure(with_collision(p, col), xs, ys, min_s)
        rows.append({"scenario": label, "collision test": "pybullet", **m,
                     "ratio": m["isvalid_per_s"] / base["isvalid_per_s"]})
        scene.close()
    return rows


CAPTION = ("Key frames A-D of the radish (BIT*), starfish (BIT*) and rope (RRT*): the tuned "
           "default (seed paths + refinement, the quick profile's iteration budget) against "
           "the same planner plain for a wall-clock budget; scripted_bound_J: the frame's "
           "scripted escape, certified (an upper bound). Runs with no certified path count as "
           "not found (their escape energy is inf).")
