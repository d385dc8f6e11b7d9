"""The roadmap section of the benchmark suite (``--only roadmap``): the compiled bottleneck
roadmap (``estimator=roadmap``) against sfx's default and plain BIT* on the same work.

* ``roadmap_throughput``: per scenario, one roadmap run of ``roadmap_samples`` samples
  recording the states it collision-checks; states checked per CPU second through the
  roadmap (all its work: sampling, neighbours, Kruskal, certificates) against the bare
  compiled kernel (``collision.compiled()`` in a compiled loop) on the very same states,
  and the roadmap's samples per second; compile (or cache-load) seconds are reported
  apart, as the estimator excludes them from its clock;
* ``roadmap_time``: time until the certified bound is within 1 % of the exact value (2D
  fixed and random instances: exact, the grid's value; hook frame B: exact per frame)
  or within 5 % of the best-known value (band n_b = 3..9, mask, fish:
  :mod:`sfx.bench.references`), per configuration: the roadmap (with a seed path where
  sfx's default uses one), sfx's default (the tuned optimal estimator) and plain BIT*,
  each with the same time budget; the ratio is the baseline's median time over the
  roadmap's (inf: the baseline never got there);
* ``roadmap_dof``: the band's time to within 5 % against degrees of freedom.

Runs go through the command line's code (:func:`sfx.bench.cases.run_case`), fresh.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

from sfx.bench.cases import PLAIN, case, time_to
from sfx.bench.references import best_known
from sfx.config import compose
from sfx.scenarios import load_scene

CONFIGS = {
    "roadmap": ["estimator=roadmap", "~tuned"],
    "sfx default": [],
    "BIT* plain": list(PLAIN),
}
"""The configurations compared (overrides after the scenario's); ``roadmap`` starts from a
seed path where sfx's default does (every 3D scenario)."""

THROUGHPUT_CASES = (("ellipses", 0), ("hook", "B"), ("band", "n5"), ("band", "n9"),
                    ("mask", 43), ("fish", "D"))


def _problem(name: str, frame):
    if name == "ellipses":
        from sfx.scenarios.ellipses import make_problem

        return None, make_problem()
    scene = load_scene(compose([f"scenario={name}"]).scenario, frame)
    return scene, scene.problem


def _bare_rate(kernel, states: np.ndarray, min_s: float) -> float:
    """States per CPU second of ``kernel`` looping over ``states`` in compiled code."""
    from numba import njit

    @njit
    def loop(hits, xs, arrays, out):
        for i in range(xs.shape[0]):
            out[i] = hits(xs[i], *arrays)

    out = np.empty(len(states), np.bool_)
    loop(kernel.hits, states[:2], kernel.arrays, out[:2])  # compile
    reps, t0 = 0, time.process_time()
    while True:
        loop(kernel.hits, states, kernel.arrays, out)
        reps += 1
        dt = time.process_time() - t0
        if dt >= min_s:
            return reps * len(states) / dt


def throughput(s) -> pd.DataFrame:
    """The ``roadmap_throughput`` table (module docstring)."""
    from sfx.estimators import Budget
    from sfx.estimators.roadmap import RoadmapEstimator
    from sfx.roadmap import core, run_roadmap

    rows = []
    for name, frame in THROUGHPUT_CASES:
        scene, problem = _problem(name, frame)
        cfg = RoadmapEstimator(seed_path=name != "ellipses" and name != "hook")
        run = run_roadmap(problem, cfg, budget=Budget(time_s=600.0,
                                                      iterations=s.roadmap_samples),
                          seed=0, record=s.roadmap_record)
        st, rm = run.stats, run.roadmap
        cpu = st.cpu_s
        rec = np.ascontiguousarray(rm.rec[:int(rm.cnt[core.N_REC])])
        bare = _bare_rate(problem.collision.compiled(), rec, s.throughput_min_s) if len(
            rec) else math.nan
        through = st.states_checked / cpu if cpu > 0 else math.nan
        rows.append({
            "scenario": f"{name} {frame}", "dof": int(problem.model.n_dof),
            "samples": st.samples, "nodes": st.nodes, "states": st.states_checked,
            "states recorded": len(rec), "roadmap cpu s": cpu, "roadmap wall s": st.roadmap_s,
            "certify s": st.certify_s, "compile s": st.compile_s,
            "samples per cpu s": st.samples / cpu if cpu > 0 else math.nan,
            "states per cpu s": through, "bare kernel states per cpu s": bare,
            "ratio": through / bare, "escape J": run.result.escape_energy})
        if scene is not None:
            scene.close()
    return pd.DataFrame(rows)


# ----------------------------------------------------------------------------- time to target


def _instances(s) -> list[tuple[str, list[str], float, float, str]]:
    """(label, scenario overrides, reference J, tolerance, reference source)."""
    from sfx.bench.suite import grid_reference

    out = [("2D fixed", ["scenario=ellipses", "scenario.instance=fixed"], 0.85, 0.01,
            "exact")]
    for i in range(s.roadmap_random_instances):
        ref, _ = grid_reference(i)
        out.append((f"2D random {i}", ["scenario=ellipses", "scenario.instance=random",
                                       f"scenario.instance_seed={i}"], ref, 0.01,
                    "grid (800^2 cells)"))
    hook = load_scene(compose(["scenario=hook"]).scenario, "B")
    out.append(("hook B", ["scenario=hook", "frame=B"], float(hook.reference), 0.01,
                "exact per frame"))
    hook.close()
    frames = [("band", f"n{n}") for n in s.roadmap_band_sizes] + list(s.roadmap_qual_frames)
    for name, frame in frames:
        ref, source = best_known(name, frame)
        if ref is None:
            scene = load_scene(compose([f"scenario={name}"]).scenario, frame)
            ref, source = scene.reference, f"scenario reference ({name})"
            scene.close()
        if ref is None or not math.isfinite(ref):
            continue
        out.append((f"{name} {frame}", [f"scenario={name}", f"frame={frame}"], float(ref),
                    0.05, source))
    return out


def cases(s) -> list[dict]:
    """The runs of ``roadmap_time`` and ``roadmap_dof`` (module docstring)."""
    out = []
    for label, over, ref, tol, source in _instances(s):
        twod = label.startswith("2D")
        budget = s.roadmap_time_2d if twod else (
            s.roadmap_hook_time if label.startswith("hook") else s.roadmap_time)
        for config, extra in CONFIGS.items():
            if config == "roadmap" and not twod:
                extra = [*extra, "estimator.seed_path=true"]
            for seed in range(s.roadmap_seeds):
                out.append(case("roadmap", config, [
                    *over, *extra, f"budget.time_s={budget}", "budget.trace_interval_s=0.01",
                    f"seed={seed}"], instance=label, reference=ref, tolerance=tol,
                    reference_source=source,
                    n_b=int(label.split("n")[-1]) if label.startswith("band") else None))
    return out


def table_time(rows: list[dict]) -> pd.DataFrame:
    """Per instance and configuration: the time to the target, the final certified value,
    iterations (BIT*) or samples (roadmap) per second; the ratio of each baseline's median
    time to the roadmap's."""
    df = pd.DataFrame([r for r in rows if r["section"] == "roadmap"])
    df["t_target"] = [time_to(r, (1 + r["tolerance"]) * r["reference"])
                      for r in df.to_dict("records")]
    df["per_s"] = df["iterations"] / df["run_wall_s"].clip(lower=1e-9)
    df["below_reference"] = df["escape_energy"] < df["reference"] * (1 - 1e-9)
    t = df.groupby(["instance", "name"], sort=False).agg(
        runs=("t_target", "size"), reference_J=("reference", "first"),
        reference_source=("reference_source", "first"),
        tolerance=("tolerance", "first"), t_median_s=("t_target", "median"),
        t_worst_s=("t_target", "max"), reached=("t_target", lambda v: int(np.isfinite(v).sum())),
        median_escape_J=("escape_energy", "median"), per_s_median=("per_s", "median"),
        below_reference=("below_reference", "sum"), budget_s=("budget_s", "first"),
    ).reset_index()
    base = t[t["name"] == "roadmap"].set_index("instance")
    t["time ratio (this / roadmap)"] = [
        _ratio(r["t_median_s"], base["t_median_s"].get(r["instance"], math.nan))
        for _, r in t.iterrows()]
    t["per_s ratio (this / roadmap)"] = [
        r["per_s_median"] / base["per_s_median"].get(r["instance"], math.nan)
        for _, r in t.iterrows()]
    return t


def _ratio(a: float, b: float) -> float:
    if math.isinf(a) and math.isinf(b):
        return math.nan
    if math.isinf(b):
        return 0.0
    return a / b if b > 0 else math.inf


def table_dof(time_table: pd.DataFrame) -> pd.DataFrame:
    """The band's median time to within 5 % per n_b and configuration."""
    t = time_table[time_table["instance"].str.startswith("band")].copy()
    if t.empty:
        return pd.DataFrame()
    t["n_b"] = t["instance"].str.extract(r"n(\d+)").astype(int)[0]
    t["dof"] = 3 * t["n_b"]
    return t.pivot_table(index=["n_b", "dof"], columns="name", values="t_median_s",
                         sort=False).reset_index()


__all__ = ["CONFIGS", "THROUGHPUT_CASES", "cases", "table_dof", "table_time", "throughput"]
