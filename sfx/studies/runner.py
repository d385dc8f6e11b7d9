"""Run many configs through the result store, in parallel processes, resumably.

When the environment variable ``SFX_PROGRESS`` names a file, :func:`run_many` appends
one JSON line per batch (``{"event": "batch", "desc", "total", "stored", "keys"}``) and
one per finished run (``{"event": "done", "key", "wall_time_s"}``): ``sfx reproduce``
reads it to show a progress bar per notebook while the notebook runs in its kernel.
"""

from __future__ import annotations

import json
import logging
import os
from collections.abc import Sequence
from pathlib import Path

from joblib import Parallel, delayed
from tqdm.auto import tqdm

from sfx.config import Config, compose
from sfx.result import EscapeResult
from sfx.store import ResultStore, config_key

log = logging.getLogger(__name__)

PROGRESS_ENV = "SFX_PROGRESS"
"""Environment variable: the file :func:`run_many` reports its progress to."""


def _channel(event: dict) -> None:
    path = os.environ.get(PROGRESS_ENV)
    if not path:
        return
    with Path(path).open("a") as f:  # one short line per write: appends stay whole
        f.write(json.dumps(event) + "\n")


def _run_one(cfg: Config) -> EscapeResult:
    from sfx.run import run

    return run(cfg)


def run_many(
    overrides: Sequence[Sequence[str]],
    *,
    n_jobs: int = 2,
    progress: bool = True,
    desc: str = "runs",
    tuned: bool = False,
) -> list[EscapeResult]:
    """Compose and run every override list; runs already in their store are not redone.

    Studies spell out every configuration they compare, so the scenario-tuned defaults
    (``conf/tuned/``, ``conf/tuned_planner/``) are left out unless ``tuned`` (or an override names ``tuned``).

    Results come back in the order of ``overrides``. ``progress=False`` (or the environment
    variable ``TQDM_DISABLE=1``) turns the progress bar off. Processes, not threads: OMPL's
    bindings never release the GIL.
    """
    cfgs = [compose(list(o) if tuned or any("tuned" in x.split("=")[0] for x in o)
                    else ["~tuned", "~tuned_planner", *o]) for o in overrides]
    results: list[EscapeResult | None] = [None] * len(cfgs)
    todo = []
    for i, cfg in enumerate(cfgs):
        hit = ResultStore(cfg.store).get(config_key(cfg)) if cfg.store and not cfg.force else None
        if hit is not None:
            results[i] = hit
        else:
            todo.append(i)
    log.info("%d of %d runs stored already; running %d", len(cfgs) - len(todo), len(cfgs),
             len(todo))
    _channel({"event": "batch", "desc": desc, "total": len(cfgs),
              "stored": len(cfgs) - len(todo),
              "keys": [config_key(c) for c in cfgs if c.store]})
    if todo:
        gen = Parallel(n_jobs=n_jobs, return_as="generator")(
            delayed(_run_one)(cfgs[i]) for i in todo
        )
        off = not progress or os.environ.get("TQDM_DISABLE", "") not in ("", "0")
        for i, res in zip(todo, tqdm(gen, total=len(todo), desc=desc, disable=off),
                          strict=True):
            results[i] = res
            _channel({"event": "done", "key": res.config_hash,
                      "wall_time_s": res.wall_time_s})
    return results  # type: ignore[return-value]
