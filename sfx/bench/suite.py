"""The benchmark suite behind ``nox -s bench``: what is measured, and the summary.

Sections (``--only``): ``throughput`` (validity checks per second through OMPL),
``ablation`` (what each speed lever gives, as ratios against a baseline measured in the
same run), ``2d`` (time to 2 % and C-bar on the ellipse benchmark), ``hook`` (frame B at
10/30/60 s), ``band`` (n_b = 3..9 at 60 s), ``dof`` (time to a fixed error against
degrees of freedom), ``roadmap`` (the compiled bottleneck roadmap against sfx's
default and plain BIT*: :mod:`sfx.bench.roadmap`), ``converge`` (the deformable key
frames: time to within 5 % of the best-known value, per configuration; the measurement
behind their tuned defaults) and ``additional`` (the tuned defaults of the fish on a hook,
the cube and the snap lock against plain BIT*, :mod:`sfx.bench.additional`). Every run is
fresh: nothing is read from a result store.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sfx.bench.cases import PLAIN, Partial, bound_at, case, run_cases, time_to
from sfx.config import compose
from sfx.scenarios import load_scene

SECTIONS = ("throughput", "ablation", "2d", "hook", "band", "dof", "roadmap", "converge",
            "additional", "deformable")


@dataclass(frozen=True)
class Suite:
    """Sizes of a benchmark run (``full`` is the issue's; ``smoke`` checks the code)."""

    name: str = "full"
    seeds_2d: int = 8
    time_2d: float = 10.0
    random_instances: int = 3
    hook_seeds: int = 5
    hook_budgets: tuple[float, ...] = (10.0, 30.0, 60.0)
    band_seeds: int = 2
    band_time: float = 60.0
    band_sizes: tuple[int, ...] = (3, 4, 5, 6, 7, 8, 9)
    dof_budgets: tuple[float, ...] = (5.0, 10.0, 20.0)
    throughput_states: int = 4000
    throughput_min_s: float = 1.0
    ablation_iterations: int = 4000
    parallel_runs: int = 4
    dof_error: float = 0.20
    roadmap_samples: int = 20000
    roadmap_record: int = 400_000
    roadmap_seeds: int = 5
    roadmap_time_2d: float = 10.0
    roadmap_hook_time: float = 10.0
    roadmap_time: float = 20.0
    roadmap_random_instances: int = 3
    roadmap_band_sizes: tuple[int, ...] = (3, 4, 5, 6, 7, 8, 9)
    roadmap_qual_frames: tuple[tuple[str, str | int], ...] = (("mask", 43), ("fish", "D"))
    converge_seeds: int = 3
    converge_time: float = 20.0
    converge_frames: tuple[tuple[str, tuple[str, ...]], ...] = (
        ("mask", ("A", "B", "C", "D")), ("fish", ("A", "B", "C", "D")),
        ("band", ("n3", "n4", "n5", "n6", "n7", "n8", "n9")))
    converge_tolerance: float = 0.05
    additional_seeds: int = 3
    additional_budgets: dict[str, tuple[int, ...]] | None = None
    """Iterations per run of sfx.bench.additional (None: its BUDGETS)."""


SUITES = {
    "full": Suite(),
    "smoke": Suite(name="smoke", seeds_2d=2, time_2d=1.0, random_instances=1, hook_seeds=1,
                   hook_budgets=(2.0,), band_seeds=1, band_time=3.0, band_sizes=(3, 4),
                   dof_budgets=(1.0,), throughput_states=300, throughput_min_s=0.1,
                   ablation_iterations=300, parallel_runs=2, roadmap_samples=2000,
                   roadmap_record=20_000, roadmap_seeds=1, roadmap_time_2d=1.0,
                   roadmap_hook_time=2.0, roadmap_time=2.0, roadmap_random_instances=1,
                   roadmap_band_sizes=(3,), converge_seeds=1,
                   converge_time=2.0, converge_frames=(("mask", ("D",)), ("fish", ("B",)),
                                                       ("band", ("n3",))),
                   additional_seeds=1,
                   additional_budgets={"hookfish": (50,), "cube": (50,), "snaplock": (100,)}),
}

TARGETS = {
    "2d_time_to_2pct_median_s": 0.3,
    "2d_cbar_10s": 1.005,
    "2d_cbar_min": 0.999,
    "hook_rel_error_30s": 0.01,
    "hook_isvalid_per_s": 100_000,
    "band_rel_error": 0.20,
    "reproduce_quick_min": 30.0,
    "roadmap_kernel_ratio": 0.5,
}


# ----------------------------------------------------------------------------- throughput


def _throughput_scenes(s: Suite):
    """(label, scene overrides, frame, baselines: list of (label, how))."""
    yield "hook (6 DoF)", "hook", "B", [("pybullet primitives", "pybullet"),
                                       ("pybullet concave mesh", "mesh")]
    for n in (4, 5, 6, 7, 8, 9):
        yield f"band n_b={n} ({3 * n} DoF)", "band", f"n{n}", [("pybullet ray tests", "pybullet")]
    yield "mask (18 DoF)", "mask", 43, [("generic capsule kernel", "capsules")]
    yield "fish (15 DoF)", "fish", "D", [("pybullet + bounding-box broad phase", "fishcoll"),
                                         ("pybullet, no broad phase", "pybullet")]


def _baseline_problem(scene, how: str):
    from sfx.bench.throughput import with_backend, with_collision

    if how == "pybullet":
        return with_backend(scene.problem, scene.world, "pybullet"), None
    if how == "mesh":
        from sfx.bench.meshes import mesh_world

        world = mesh_world(scene.world)
        return with_backend(scene.problem, world, "pybullet"), world
    if how == "fishcoll":
        from sfx.collision.pybullet import BroadphaseChainCollision

        return with_collision(scene.problem, BroadphaseChainCollision(
            scene.world, scene.problem.model)), None
    if how == "capsules":
        from sfx.collision.capsules import CapsuleWorld

        col = scene.problem.collision
        return with_collision(scene.problem, CapsuleWorld(
            list(zip(col.p0, col.p1, col.r, strict=True)), scene.problem.model)), None
    raise ValueError(how)


def throughput(s: Suite) -> pd.DataFrame:
    from sfx.bench.throughput import measure, sample_states

    rows = []
    for label, name, frame, baselines in _throughput_scenes(s):
        scene = load_scene(compose([f"scenario={name}"]).scenario, frame)
        xs, ys = sample_states(scene.problem, s.throughput_states)
        base = measure(scene.problem, xs, ys, s.throughput_min_s)
        rows.append({"scenario": label, "collision test": "sfx default", **base, "ratio": 1.0})
        for blabel, how in baselines:
            p, world = _baseline_problem(scene, how)
            m = measure(p, xs, ys, s.throughput_min_s)
            rows.append({"scenario": label, "collision test": blabel, **m,
                         "ratio": m["isvalid_per_s"] / base["isvalid_per_s"]})
            if world is not None:
                world.close()
        scene.close()
    from sfx.bench.deformable import throughput_rows

    rows += throughput_rows(s.throughput_states, s.throughput_min_s)
    return pd.DataFrame(rows)


# ----------------------------------------------------------------------------- ablation


def ablation_planner(s: Suite) -> pd.DataFrame:
    """BIT* on hook frame B for a fixed iteration budget, levers added one at a time."""
    from sfx.bench.throughput import with_backend
    from sfx.planning import PlanImpl, plan

    cfg = compose(["scenario=hook", "~tuned"])
    scene = load_scene(cfg.scenario, "B")
    steps = [
        ("baseline: Python objective overriding every cost method, OMPL's discrete motion "
         "validator, pybullet", "full", "discrete", "pybullet"),
        ("+ objective overriding only stateCost/motionCost/combineCosts", "lean", "discrete",
         "pybullet"),
        ("+ whole-edge motion validator", "lean", "edge", "pybullet"),
        ("+ compiled primitive kernels (sfx default)", "lean", "edge", "auto"),
    ]
    rows = []
    for label, objective, mv, backend in steps:
        p = with_backend(scene.problem, scene.world, backend)
        out = plan(p, "bitstar", cfg.planner, 1e6, iterations=s.ablation_iterations, seed=0,
                   impl=PlanImpl(objective=objective, motion_validator=mv))
        rows.append({"lever": label, "iterations": out.iterations, "wall_s": out.wall_time_s,
                     "iterations_per_s": out.iterations / out.wall_time_s,
                     "best_cost_J": out.planner_cost})
    scene.close()
    df = pd.DataFrame(rows)
    df["speed ratio"] = df["iterations_per_s"] / df["iterations_per_s"].iloc[0]
    return df


def _parallel_job(k: int, iterations: int) -> float:
    from sfx.planning import plan

    cfg = compose(["scenario=hook", "~tuned"])
    scene = load_scene(cfg.scenario, "B")
    out = plan(scene.problem, "bitstar", cfg.planner, 1e6, iterations=iterations, seed=k)
    scene.close()
    return out.wall_time_s


def ablation_parallel(s: Suite) -> pd.DataFrame:
    """The same runs in one process after another, and in one process per core."""
    from joblib import Parallel, delayed

    rows = []
    Parallel(n_jobs=2)(delayed(_parallel_job)(k, 10) for k in range(2))  # start the workers
    for n_jobs in (1, 2):
        t0 = time.perf_counter()
        Parallel(n_jobs=n_jobs)(delayed(_parallel_job)(k, s.ablation_iterations)
                                for k in range(s.parallel_runs))
        rows.append({"processes": n_jobs, "runs": s.parallel_runs,
                     "wall_s": time.perf_counter() - t0})
    df = pd.DataFrame(rows)
    df["runs_per_hour"] = 3600 * df["runs"] / df["wall_s"]
    df["speed ratio"] = df["runs_per_hour"] / df["runs_per_hour"].iloc[0]
    return df


# ----------------------------------------------------------------------------- accuracy


def grid_reference(instance_seed: int) -> tuple[float, float]:
    """The grid's certified bracket (upper: a certified path's value, lower: no continuous
    path escapes below it) of a random instance; 800^2 cells."""
    from sfx.run import run

    r = run(compose(["scenario=ellipses", "scenario.instance=random",
                     f"scenario.instance_seed={instance_seed}", "estimator=grid", "store="]))
    return float(r.escape_energy), float(r.lower_bound)


CONFIGS_2D = [
    ("BIT* (sfx default: 100 samples/batch)", ["planner=bitstar"]),
    ("BIT* plain (1000 samples/batch)", [*PLAIN, "planner=bitstar"]),
    ("RRT*", ["planner=rrtstar"]),
    ("Informed RRT*", ["planner=informed_rrtstar"]),
    ("SORRT*", ["planner=sorrtstar"]),
    ("conservative (RRT, 1 s per search)", ["estimator=conservative"]),
    ("binary (RRT, 1 s per search)", ["estimator=binary"]),
]


def cases_2d(s: Suite) -> list[dict]:
    out = []
    fixed = ["scenario=ellipses", "scenario.instance=fixed"]
    for name, o in CONFIGS_2D:
        for seed in range(s.seeds_2d):
            out.append(case("2d", name, [*fixed, *o, f"budget.time_s={s.time_2d}",
                                         "budget.trace_interval_s=0.01", f"seed={seed}"],
                            instance="fixed", reference=0.85, reference_lower=0.85))
    for i in range(s.random_instances):
        ref, lower = grid_reference(i)
        for seed in range(s.seeds_2d):
            out.append(case("2d", CONFIGS_2D[0][0], [
                "scenario=ellipses", "scenario.instance=random", f"scenario.instance_seed={i}",
                "planner=bitstar", f"budget.time_s={s.time_2d}", "budget.trace_interval_s=0.01",
                f"seed={seed}"], instance=f"random {i}", reference=ref, reference_lower=lower))
    return out


def cases_hook(s: Suite) -> list[dict]:
    out = []
    for seed in range(s.hook_seeds):
        for t in s.hook_budgets:
            out.append(case("hook", "sfx default (BIT* + seed + refine 0.5)",
                            ["scenario=hook", "frame=B", f"budget.time_s={t}", f"seed={seed}"]))
            if t == 30.0 or len(s.hook_budgets) == 1:
                out.append(case("hook", "BIT* + refine 0.3",
                                ["scenario=hook", "frame=B", "estimator.seed_path=false",
                                 "estimator.refine=0.3", f"budget.time_s={t}", f"seed={seed}"]))
        out.append(case("hook", "BIT* plain (anytime)",
                        ["scenario=hook", *PLAIN, "frame=B", f"budget.time_s={max(s.hook_budgets)}",
                         f"seed={seed}"]))
    return out


def cases_band(s: Suite) -> list[dict]:
    out = []
    for n in s.band_sizes:
        for seed in range(s.band_seeds):
            out.append(case("band", "sfx default (BIT* + seed + refine 0.5)",
                            ["scenario=band", f"frame=n{n}", f"budget.time_s={s.band_time}",
                             f"seed={seed}"], n_b=n))
        out.append(case("band", "BIT* plain (anytime)",
                        ["scenario=band", *PLAIN, f"frame=n{n}", f"budget.time_s={s.band_time}",
                         "seed=0"], n_b=n))
        for t in s.dof_budgets:
            out.append(case("dof", "sfx default (BIT* + seed + refine 0.5)",
                            ["scenario=band", f"frame=n{n}", f"budget.time_s={t}", "seed=0"],
                            n_b=n))
    return out


SEED_REFINE = ("estimator.seed_path=true",)
CONVERGE_CONFIGS = (
    ("BIT* + seed + refine 0.5", ["estimator=optimal", "planner=bitstar", *SEED_REFINE,
                                  "estimator.refine=0.5"]),
    ("BIT* + seed + refine 0.9", ["estimator=optimal", "planner=bitstar", *SEED_REFINE,
                                  "estimator.refine=0.9"]),
    ("BIT* (100/batch) + seed + refine 0.9", ["estimator=optimal", "planner=bitstar",
                                              "planner.samples_per_batch=100", *SEED_REFINE,
                                              "estimator.refine=0.9"]),
    ("RRT* + seed + refine 0.9", ["estimator=optimal", "planner=rrtstar", *SEED_REFINE,
                                  "estimator.refine=0.9"]),
    ("binary (RRT-Connect)", ["estimator=binary", "estimator.planner=rrtconnect"]),
    ("BIT* plain", ["estimator=optimal", "planner=bitstar"]),
)
"""The configurations the ``converge`` section compares (plain settings otherwise: the
scenario-tuned defaults are left out so that each row is what it says)."""


def converge_configs() -> tuple[tuple[str, list[str]], ...]:
    """:data:`CONVERGE_CONFIGS` and, where this checkout has it, the compiled roadmap."""
    from sfx.config import conf_dir

    extra = ()
    if (Path(conf_dir()) / "estimator" / "roadmap.yaml").exists():
        extra = (("roadmap", ["estimator=roadmap", "~tuned"]),
                 ("roadmap + seed + refine 0.5", ["estimator=roadmap", *SEED_REFINE,
                                                  "estimator.refine=0.5"]))
    return CONVERGE_CONFIGS + extra


def cases_converge(s: Suite) -> list[dict]:
    """Every configuration on the key frames of the mask, the fish and the band, against
    the frame's best-known value (``data/best_known``)."""
    from sfx.studies.best_known import load_table

    best = load_table()
    out = []
    for scenario, labels in s.converge_frames:
        rows = best[best["scenario"] == scenario].set_index("label")
        for label in labels:
            ref = float(rows.loc[label, "best_known_J"])
            dof = int(rows.loc[label, "dof"])
            for name, o in converge_configs():
                for seed in range(s.converge_seeds):
                    out.append(case("converge", name, [
                        *PLAIN, f"scenario={scenario}", f"frame={label}", *o,
                        f"budget.time_s={s.converge_time}", "budget.trace_interval_s=0.02",
                        f"seed={seed}"], reference=ref, dof=dof, key_frame=label))
    return out


def table_converge(rows: list[dict], s: Suite) -> pd.DataFrame:
    """Time until the certified bound is within ``converge_tolerance`` of the best-known
    value (or within 1 mJ of a best of 0 J), median and worst over seeds, per scenario,
    key frame and configuration; inf: not within the run's budget."""
    df = pd.DataFrame([r for r in rows if r["section"] == "converge"])
    df["target"] = np.maximum((1 + s.converge_tolerance) * df["reference"],
                              df["reference"] + 1e-3 * (df["reference"] <= 0))
    df["t_within"] = [time_to(r, r["target"]) for r in df.to_dict("records")]
    df["ratio"] = df["escape_energy"] / df["reference"].where(df["reference"] > 0)
    g = df.groupby(["scenario", "key_frame", "name"], sort=False)
    t = g.agg(dof=("dof", "first"), best_known_J=("reference", "first"),
              runs=("t_within", "size"), t_median_s=("t_within", "median"),
              t_worst_s=("t_within", "max"), final_median_J=("escape_energy", "median"),
              final_over_best=("ratio", "median"),
              certified=("certified", "all")).reset_index()
    return t


def converge_summary(t: pd.DataFrame) -> pd.DataFrame:
    """Per scenario and configuration: over the key frames, the median of the frames'
    median times and the worst time (inf if some frame was never reached), and how many
    key frames every seed reached; the fastest configuration first."""
    g = t.groupby(["scenario", "name"], sort=False)
    out = g.agg(key_frames=("key_frame", "size"), dof=("dof", "max"),
                reached=("t_worst_s", lambda v: int(np.isfinite(v).sum())),
                t_median_s=("t_median_s", "median"), t_worst_s=("t_worst_s", "max"),
                final_over_best=("final_over_best", "median")).reset_index()
    out = out.sort_values(["scenario", "reached", "t_worst_s", "t_median_s"],
                          ascending=[True, False, True, True])
    return out.reset_index(drop=True)


# ----------------------------------------------------------------------------- tables


def table_2d(rows: list[dict]) -> pd.DataFrame:
    df = pd.DataFrame([r for r in rows if r["section"] == "2d"])
    df["cbar"] = df["escape_energy"] / df["reference"]
    df["t2"] = [time_to(r, 1.02 * r["reference"]) for r in df.to_dict("records")]
    df["group"] = np.where(df["instance"] == "fixed", "fixed", "random")
    lower = df["reference_lower"] if "reference_lower" in df else df["reference"]
    df["below_lower"] = df["escape_energy"] < lower.astype(float) - 1e-12
    g = df.groupby(["group", "name"], sort=False)
    t = g.agg(runs=("cbar", "size"), instances=("instance", "nunique"),
              t2_median_s=("t2", "median"), t2_worst_s=("t2", "max"),
              cbar_mean=("cbar", "mean"), cbar_worst=("cbar", "max"), cbar_min=("cbar", "min"),
              certified=("certified", "all"),
              below_certified_lower_bound=("below_lower", "sum")).reset_index()
    t["meets t2 <= 0.3 s"] = t["t2_median_s"] <= TARGETS["2d_time_to_2pct_median_s"]
    t["meets C-bar"] = (t["cbar_mean"] <= TARGETS["2d_cbar_10s"]) & (
        t["cbar_min"] >= TARGETS["2d_cbar_min"])
    return t


def table_hook(rows: list[dict], s: Suite) -> pd.DataFrame:
    out = []
    for r in rows:
        if r["section"] != "hook":
            continue
        ref = r["reference"]
        if r["name"].startswith("BIT* plain"):
            for t in s.hook_budgets:
                out.append({"config": r["name"], "time_s": t, "seed": r["seed"],
                            "rel_error": bound_at(r, t) / ref - 1})
        else:
            out.append({"config": r["name"], "time_s": r["budget_s"], "seed": r["seed"],
                        "rel_error": r["escape_energy"] / ref - 1})
    df = pd.DataFrame(out)
    return df.groupby(["config", "time_s"], sort=False).agg(
        runs=("rel_error", "size"), mean_rel_error=("rel_error", "mean"),
        median_rel_error=("rel_error", "median"), worst_rel_error=("rel_error", "max"),
    ).reset_index()


def table_band(rows: list[dict]) -> pd.DataFrame:
    df = pd.DataFrame([r for r in rows if r["section"] == "band"])
    df["rel_error"] = df["escape_energy"] / df["reference"] - 1
    t = df.groupby(["name", "n_b"], sort=False).agg(
        runs=("rel_error", "size"), median_rel_error=("rel_error", "median"),
        worst_rel_error=("rel_error", "max"), reference_J=("reference", "first"),
        median_escape_J=("escape_energy", "median"), certified=("certified", "all"),
    ).reset_index()
    t["meets <= +20 %"] = t["worst_rel_error"] <= TARGETS["band_rel_error"]
    return t


def table_dof(rows: list[dict], s: Suite) -> pd.DataFrame:
    """Time to a certified bound within ``dof_error`` of the reference, per n_b."""
    out = []
    by_n: dict[int, list[dict]] = {}
    for r in rows:
        if r["section"] in ("band", "dof"):
            by_n.setdefault(r["n_b"], []).append(r)
    for n, rs in sorted(by_n.items()):
        ref = rs[0]["reference"]
        target = (1 + s.dof_error) * ref
        plain = [r for r in rs if r["name"].startswith("BIT* plain")]
        t_plain = time_to(plain[0], target) if plain else math.nan
        runs = sorted((r for r in rs if not r["name"].startswith("BIT* plain")
                       and r["seed"] == 0), key=lambda r: r["budget_s"])
        # smallest budget whose run reached the target, and when within that run
        t_def = next((min(r["budget_s"], time_to(r, target) if math.isfinite(
            time_to(r, target)) else r["budget_s"]) for r in runs
            if r["escape_energy"] <= target), math.inf)
        out.append({"n_b": n, "dof": 3 * n, "reference_J": ref,
                    "sfx default: time to target s": t_def,
                    "BIT* plain: time to target s": t_plain})
    return pd.DataFrame(out)


def plot_dof(df: pd.DataFrame, s: Suite, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.6), dpi=130)
    cap = s.band_time
    for col, mk in (("sfx default: time to target s", "o-"), ("BIT* plain: time to target s",
                                                               "s--")):
        y = df[col].to_numpy(float)
        ax.plot(df["dof"], np.where(np.isfinite(y), y, np.nan), mk, label=col.split(":")[0])
        miss = ~np.isfinite(y)
        if miss.any():
            ax.plot(df["dof"][miss], np.full(miss.sum(), cap * 1.15), "x", color="k")
    ax.set_yscale("log")
    ax.axhline(cap, color="0.6", lw=0.8)
    ax.set_xlabel("degrees of freedom (band, 3 n_b)")
    ax.set_ylabel(f"time to <= +{s.dof_error:.0%} of the reference (s)")
    ax.set_title(f"Band: cost growth with DoF (x: not reached in {cap:g} s; seed 0)",
                 fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def reproduce_record(root: Path) -> dict:
    """The last measured wall time of ``sfx.reproduce --profile quick`` from an empty store
    (reports/bench/reproduce.json, written by ``--reproduce``)."""
    p = root / "reports" / "bench" / "reproduce.json"
    return json.loads(p.read_text()) if p.exists() else {}


def measure_reproduce(root: Path) -> dict:
    """Time ``python -m sfx.reproduce --profile quick`` from an empty result store."""
    import subprocess
    import sys
    import tempfile

    from sfx.bench.machine import commit

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "sfx.reproduce", "--profile", "quick",
                        "--store", str(Path(tmp) / "store"), "--reports", str(Path(tmp) / "rep")],
                       cwd=root, check=True)
        wall = time.perf_counter() - t0
    rec = {"wall_min": wall / 60, "commit": commit(),
           "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
    (root / "reports" / "bench").mkdir(parents=True, exist_ok=True)
    (root / "reports" / "bench" / "reproduce.json").write_text(json.dumps(rec, indent=1))
    return rec


__all__ = ["SECTIONS", "SUITES", "TARGETS", "Partial", "Suite", "run_cases"]
