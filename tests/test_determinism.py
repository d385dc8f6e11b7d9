"""Iteration budgets make runs independent of the machine's load: one run of each
estimator family, on an idle and on a loaded machine (a busy loop on every core), is
bit-identical but for wall times."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from sfx.config import compose
from sfx.run import run

FAMILIES = {
    "bitstar": ("estimator=optimal", "planner=bitstar", "budget.iterations=30000"),
    "rrtstar": ("estimator=optimal", "planner=rrtstar", "budget.iterations=2000"),
    "conservative": ("estimator=conservative", "estimator.iterations_per_search=2000",
                     "budget.iterations=10000"),
    "binary": ("estimator=binary", "estimator.iterations_per_search=2000",
               "budget.iterations=10000"),
    "grid": ("estimator=grid", "estimator.cells=300"),
    "hook_seed_refine": ("scenario=hook", "frame=13", "estimator=optimal", "planner=bitstar",
                         "estimator.seed_path=true", "estimator.refine=0.5",
                         "budget.iterations=1000"),
}
"""A representative run per estimator family (the hook's with the certified seed path and
the bottleneck refinement); the time limit is a safety net that must not bind."""

SAFETY_S = 120.0


def comparable(d: dict) -> dict:
    d = dict(d)
    d.pop("wall_time_s")
    d["trace"] = [row[1:] for row in d["trace"]]
    d["bound_trace"] = [row[1:] for row in d.get("bound_trace", [])]
    d["config"] = {k: v for k, v in d["config"].items() if k != "store"}
    return d


def _once(overrides) -> dict:
    cfg = compose(["~tuned", "~tuned_planner", *overrides, f"budget.time_s={SAFETY_S}",
                   "store="])
    return json.loads(run(cfg).to_json(with_path=True))


def busy_loops(seconds: float) -> list[subprocess.Popen]:
    """One busy loop per core for ``seconds`` (they end by themselves)."""
    code = f"import time\nt = time.time() + {seconds}\nwhile time.time() < t:\n    pass\n"
    return [subprocess.Popen([sys.executable, "-c", code]) for _ in range(os.cpu_count() or 2)]


@pytest.mark.slow
@pytest.mark.parametrize("family", list(FAMILIES))
def test_iteration_budget_runs_are_identical_idle_and_loaded(family):
    idle = _once(FAMILIES[family])
    loops = busy_loops(90.0)
    try:
        time.sleep(0.5)
        loaded = _once(FAMILIES[family])
    finally:
        for p in loops:
            p.kill()
            p.wait()
    assert idle["certified"]
    assert loaded["wall_time_s"] < SAFETY_S  # the iteration budget ended both runs
    assert comparable(idle) == comparable(loaded), (
        f"idle {idle['wall_time_s']:.2f} s, loaded {loaded['wall_time_s']:.2f} s")
