"""Measurements of the roadmap estimator against sfx's default and the bare kernels.

``python -m sfx.roadmap.measure [--only ...] [--out DIR]`` runs, in one process and one
after the other (so that the estimators share the machine's state):

* ``throughput``: collision-checked states per second through the roadmap (its run's
  checks over its wall time) against the bare compiled kernel looping over the very
  states the roadmap checked (recorded), per scenario;
* ``2d``: time until the certified bound is within 1 % of the exact value, per seed, on
  the fixed instance (0.85 J) and random instances (reference: the grid's certified path
  value at 800^2 cells; the grid's certified lower bound is checked too);
* ``hook``: frame B's relative error at ``--hook-time`` s (5 seeds) for the roadmap, sfx's
  default (BIT* from a seed path, half the budget refining) and plain BIT*;
* ``band``, ``qual``: band n_b = 3..9, mask and fish key frames: certified values at a
  fixed budget and the time to within 5 % of the best value any run found, roadmap
  against sfx's default;
* iterations (BIT*) or samples (roadmap) per second, and the cost growth with n_b.

Every timing is of a machine shared with other engineers (the load average is
recorded); counts (samples, states) are exact. Results go to ``DIR/measure.json`` and
``DIR/measure.md``. This is meant to move into :mod:`sfx.bench` once the estimator is
registered there.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import time
from pathlib import Path

import numpy as np

log = logging.getLogger(__name__)

SECTIONS = ("throughput", "2d", "hook", "band", "qual")


def _load():
    return os.getloadavg() if hasattr(os, "getloadavg") else (math.nan,) * 3


def time_to(bound_trace: list, target: float) -> float:
    """When a certified bound first reached ``target`` (inf: never)."""
    for t, c in bound_trace:
        if c <= target:
            return float(t)
    return math.inf


def _scene(name: str, frame):
    from sfx.config import compose
    from sfx.scenarios import load_scene

    return load_scene(compose([f"scenario={name}"]).scenario, frame)


def _default(name: str, frame, seed: int, time_s: float, plain: bool = False) -> dict:
    """sfx's default configuration of the scenario (tuned YAML), as the CLI runs it."""
    from sfx.config import compose
    from sfx.run import run

    over = [f"scenario={name}", f"frame={frame}", f"seed={seed}", f"budget.time_s={time_s}",
            "store=", "estimator=optimal"]
    if plain:
        over += ["~tuned", "~tuned_planner"]
    r = run(compose(over))
    return {"energy": r.escape_energy, "certified": r.certified, "wall_s": r.wall_time_s,
            "iterations": r.iterations, "rate": r.iterations / max(r.wall_time_s, 1e-9),
            "bound_trace": [list(map(float, row)) for row in r.bound_trace]}


def _roadmap(problem, seed: int, time_s: float, samples: int | None = None,
             **kw) -> dict:
    from sfx.estimators import Budget
    from sfx.roadmap import run_roadmap

    r, s, _ = run_roadmap(problem, budget=Budget(time_s=time_s, iterations=samples),
                          seed=seed, **kw)
    return {"energy": r.escape_energy, "certified": r.certified, "wall_s": r.wall_time_s,
            "samples": s.samples, "nodes": s.nodes, "states": s.states_checked,
            "rate": s.samples / max(s.roadmap_s, 1e-9), "compile_s": s.compile_s,
            "failures": s.certificate_failures,
            "bound_trace": [list(map(float, row)) for row in r.bound_trace]}


# ----------------------------------------------------------------------------- sections


def throughput(samples: int = 20000) -> list[dict]:
    """States checked per second through the roadmap and by the bare kernel on them."""
    from sfx.estimators import Budget
    from sfx.roadmap import core, run_roadmap

    rows = []
    cases = [("ellipses", 0), ("hook", "B"), ("band", "n5"), ("band", "n9"), ("mask", 43),
             ("fish", "D")]
    for name, frame in cases:
        if name == "ellipses":
            from sfx.scenarios.ellipses import make_problem

            scene, problem = None, make_problem()
        else:
            scene = _scene(name, frame)
            problem = scene.problem
        r, s, rm = run_roadmap(problem, budget=Budget(time_s=120.0, iterations=samples),
                               seed=0, seed_path=name in ("band", "mask", "fish"),
                               record=400_000)
        rec = rm.rec[:int(rm.cnt[core.N_REC])]
        k = rm.kernels
        out = np.empty(len(rec), np.bool_)
        cnt = np.zeros(len(core.COUNTERS), np.int64)
        core.batch_hits(k.hits, k.hargs, rec[:10], 10, out, cnt, rec[:0])  # warm
        reps, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < 1.0:
            core.batch_hits(k.hits, k.hargs, rec, len(rec), out, cnt, rec[:0])
            reps += 1
        bare = reps * len(rec) / (time.perf_counter() - t0)
        through = s.states_checked / s.roadmap_s
        rows.append({"scenario": f"{name} {frame}", "samples": s.samples, "nodes": s.nodes,
                     "states": s.states_checked, "recorded": len(rec),
                     "roadmap_s": s.roadmap_s, "states_per_s": through,
                     "bare_states_per_s": bare, "ratio": through / bare,
                     "load": _load()[0]})
        log.info("throughput %s: %.0f states/s through the roadmap, %.0f bare (%.2f)",
                 name, through, bare, through / bare)
        if scene is not None:
            scene.close()
    return rows


def two_d(seeds: int = 5, samples: int = 20000, instances: int = 3) -> list[dict]:
    from sfx.estimators import estimate
    from sfx.estimators.grid import lower_bound
    from sfx.scenarios.ellipses import (
        FIXED_INSTANCE,
        FIXED_INSTANCE_ESCAPE_ENERGY,
        make_problem,
        random_instance,
    )

    rows = []
    insts = [("fixed", FIXED_INSTANCE, FIXED_INSTANCE_ESCAPE_ENERGY)]
    for i in range(instances):
        e = random_instance(i)
        p = make_problem(e)
        g = estimate("grid", p, cells=800)
        insts.append((f"random {i}", e, g.escape_energy))
    for label, ell, ref in insts:
        p = make_problem(ell)
        lb = lower_bound(p, 800)
        for seed in range(seeds):
            r = _roadmap(p, seed, 10.0, samples)
            rows.append({"instance": label, "seed": seed, "reference": ref,
                         "grid_lower_bound": lb, "energy": r["energy"],
                         "cbar": r["energy"] / ref, "below_lower_bound": r["energy"] < lb - 1e-12,
                         "t1_s": time_to(r["bound_trace"], 1.01 * ref),
                         "samples": r["samples"], "samples_per_s": r["rate"],
                         "load": _load()[0]})
    return rows


def hook(seeds: int = 5, time_s: float = 10.0) -> list[dict]:
    rows = []
    scene = _scene("hook", "B")
    ref = scene.reference
    for seed in range(seeds):
        runs = {"roadmap": _roadmap(scene.problem, seed, time_s),
                "roadmap + seed + refine 0.2": _roadmap(scene.problem, seed, time_s,
                                                        seed_path=True, refine=0.2),
                "sfx default (BIT* + seed + refine 0.5)": _default("hook", "B", seed, time_s),
                "BIT* plain": _default("hook", "B", seed, time_s, plain=True)}
        for name, r in runs.items():
            rows.append({"config": name, "seed": seed, "time_s": time_s, "energy": r["energy"],
                         "rel_error": (r["energy"] - ref) / ref, "reference": ref,
                         "t1_s": time_to(r["bound_trace"], 1.01 * ref),
                         "t03_s": time_to(r["bound_trace"], 1.003 * ref),
                         "per_s": r["rate"], "load": _load()[0]})
    scene.close()
    return rows


def _compare(name: str, frame, seeds: int, time_s: float, roadmap_kw: dict) -> list[dict]:
    scene = _scene(name, frame)
    rows = []
    for seed in range(seeds):
        for config, r in (("roadmap + seed", _roadmap(scene.problem, seed, time_s, **roadmap_kw)),
                          ("sfx default", _default(name, frame, seed, time_s))):
            rows.append({"scenario": name, "frame": str(frame), "config": config, "seed": seed,
                         "time_s": time_s, "energy": r["energy"], "certified": r["certified"],
                         "reference": scene.reference, "per_s": r["rate"],
                         "bound_trace": r["bound_trace"], "load": _load()[0],
                         "dof": int(scene.problem.model.n_dof)})
    scene.close()
    return rows


def _time_to_best(rows: list[dict], frac: float = 0.05) -> None:
    """Each row's time to within ``frac`` of the best value any row of its frame found."""
    best: dict = {}
    for r in rows:
        key = (r["scenario"], r["frame"])
        best[key] = min(best.get(key, math.inf), r["energy"])
    for r in rows:
        b = best[(r["scenario"], r["frame"])]
        r["best_known"] = b
        r["t5_s"] = time_to(r["bound_trace"], b * (1 + frac)) if math.isfinite(b) else math.inf


def band(seeds: int = 2, time_s: float = 20.0, sizes=(3, 4, 5, 6, 7, 8, 9)) -> list[dict]:
    rows = []
    for n in sizes:
        rows += _compare("band", f"n{n}", seeds, time_s, {"seed_path": True})
    _time_to_best(rows)
    return rows


def qual(seeds: int = 2, time_s: float = 20.0) -> list[dict]:
    rows = _compare("mask", 43, seeds, time_s, {"seed_path": True})
    rows += _compare("fish", "D", seeds, time_s, {"seed_path": True})
    _time_to_best(rows)
    return rows


# ----------------------------------------------------------------------------- report


def _median(v):
    v = [x for x in v if x is not None]
    return float(np.median(v)) if v else math.nan


def summary(res: dict) -> str:
    import pandas as pd

    out = ["# Roadmap estimator measurements\n",
           f"{res['date']}, commit `{res['commit']}`; machine shared with other engineers "
           f"(load average at start {res['load_start']}, at end {res['load_end']}): "
           "seconds are indicative, counts exact.\n"]
    if "throughput" in res:
        out += ["## Throughput\n", pd.DataFrame(res["throughput"]).to_markdown(index=False), ""]
    if "2d" in res:
        d = pd.DataFrame(res["2d"])
        g = d.groupby("instance").agg(runs=("seed", "size"), t1_median_s=("t1_s", "median"),
                                      t1_worst_s=("t1_s", "max"), cbar_max=("cbar", "max"),
                                      below_lower_bound=("below_lower_bound", "sum"),
                                      samples_per_s=("samples_per_s", "median"))
        out += ["## 2D: time to within 1 %\n", g.to_markdown(), ""]
    if "hook" in res:
        d = pd.DataFrame(res["hook"])
        g = d.groupby("config", sort=False).agg(
            runs=("seed", "size"), mean_rel_error=("rel_error", "mean"),
            worst_rel_error=("rel_error", "max"), t1_median_s=("t1_s", "median"),
            t03_median_s=("t03_s", "median"), per_s=("per_s", "median"))
        out += [f"## Hook frame B at {d['time_s'].iloc[0]:g} s\n", g.to_markdown(), ""]
    for key in ("band", "qual"):
        if key in res:
            d = pd.DataFrame(res[key]).drop(columns=["bound_trace"])
            g = d.groupby(["scenario", "frame", "dof", "config"], sort=False).agg(
                runs=("seed", "size"), median_energy=("energy", "median"),
                best_known=("best_known", "first"), t5_median_s=("t5_s", "median"),
                t5_worst_s=("t5_s", "max"), per_s=("per_s", "median"))
            out += [f"## {key}: time to within 5 % of the best known value\n",
                    g.to_markdown(), ""]
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", nargs="*", choices=SECTIONS, default=list(SECTIONS))
    ap.add_argument("--out", default="reports/roadmap")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--hook-time", type=float, default=10.0)
    ap.add_argument("--band-time", type=float, default=20.0)
    ap.add_argument("--band-seeds", type=int, default=2)
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    from sfx.bench.machine import commit

    res: dict = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                 "commit": commit(), "load_start": [round(x, 2) for x in _load()]}
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    work = {"throughput": lambda: throughput(),
            "2d": lambda: two_d(a.seeds),
            "hook": lambda: hook(a.seeds, a.hook_time),
            "band": lambda: band(a.band_seeds, a.band_time),
            "qual": lambda: qual(a.band_seeds, a.band_time)}
    for key in a.only:
        t0 = time.perf_counter()
        res[key] = work[key]()
        log.info("%s done in %.0f s", key, time.perf_counter() - t0)
        res["load_end"] = [round(x, 2) for x in _load()]
        (out / "measure.json").write_text(json.dumps(res, indent=1, default=float))
        (out / "measure.md").write_text(summary(res))


if __name__ == "__main__":
    main()
