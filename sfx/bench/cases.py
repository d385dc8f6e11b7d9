"""Benchmark cases: one configured run each, run fresh (never read from a result store).

A case is a plain dict (picklable for worker processes): ``section``, ``name`` (the
configuration's label), ``overrides`` (as on the command line), and the instance's
``reference`` when it is known before the run. :func:`run_case` returns one tidy row
with the certified escape energy, its anytime bound trace and the run's cost.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

from joblib import Parallel, delayed

from sfx.config import compose

PLAIN = ("~tuned", "~tuned_planner")
"""The paper's method with sfx's library defaults: no scenario-tuned settings."""


def case(section: str, name: str, overrides: Sequence[str], **extra) -> dict:
    key = json.dumps([section, name, list(overrides)], sort_keys=True)
    return {"section": section, "name": name, "overrides": list(overrides), "key": key,
            **extra}


def run_case(c: dict) -> dict:
    """Run one case and return its row (the run's config through :func:`sfx.run.run`)."""
    from sfx.run import run

    cfg = compose([*c["overrides"], "store="])
    t0 = time.perf_counter()
    r = run(cfg)
    wall = time.perf_counter() - t0
    row = {k: v for k, v in c.items() if k != "overrides"}
    row.update(
        overrides=" ".join(c["overrides"]), scenario=r.scenario, frame=r.frame,
        frame_label=r.frame_label, estimator=r.estimator, planner=r.planner or "-",
        seed=r.seed, budget_s=cfg.budget.time_s, escape_energy=r.escape_energy,
        certified=r.certified, reference=c.get("reference", r.reference),
        run_wall_s=r.wall_time_s, process_wall_s=wall, iterations=r.iterations,
        validity_checks=r.n_validity_checks,
        bound_trace=json.dumps([[round(t, 4), c_] for t, c_ in r.bound_trace]),
        lower_bound=r.lower_bound, lower_bound_kind=r.lower_bound_kind,
    )
    return row


def bound_at(row: dict, t: float) -> float:
    """The certified bound a run had at time ``t`` (its bound trace; inf before the first)."""
    best = math.inf
    for tt, c in json.loads(row["bound_trace"]):
        if tt <= t:
            best = min(best, c)
    return best


def time_to(row: dict, target: float) -> float:
    """When the certified bound first reached ``target`` (inf: never within the run)."""
    for tt, c in json.loads(row["bound_trace"]):
        if c <= target:
            return float(tt)
    return math.inf


class Partial:
    """Rows of an unfinished benchmark, one JSON line each, so a killed run resumes.

    Kept only for the commit it was made at: a changed sfx measures anew.
    """

    def __init__(self, path: Path, commit: str) -> None:
        self.path = path
        self.commit = commit
        self.rows: dict[str, dict] = {}
        if path.exists() and not commit.endswith("+dirty"):
            for line in path.read_text().splitlines():
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue  # a line cut by a kill
                if row.get("commit") == commit:
                    self.rows[row["key"]] = row

    def add(self, row: dict) -> None:
        row = {**row, "commit": self.commit}
        self.rows[row["key"]] = row
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("a") as f:
            f.write(json.dumps(row, default=str) + "\n")
            f.flush()

    def clear(self) -> None:
        self.path.unlink(missing_ok=True)


def run_cases(cases: Iterable[dict], partial: Partial, n_jobs: int = 2,
              progress: bool = True) -> list[dict]:
    """Run the cases not done yet (``n_jobs`` processes, one per core) and return all rows
    in the order of ``cases``."""
    from tqdm.auto import tqdm

    cases = list(cases)
    todo = [c for c in cases if c["key"] not in partial.rows]
    if todo:
        gen = Parallel(n_jobs=n_jobs, return_as="generator_unordered")(
            delayed(run_case)(c) for c in todo)
        for row in tqdm(gen, total=len(todo), disable=not progress, desc="bench runs"):
            partial.add(row)
    return [partial.rows[c["key"]] for c in cases]
