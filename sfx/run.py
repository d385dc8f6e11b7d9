"""Command line: one escape-energy run per Hydra job.

    python -m sfx.run scenario=ellipses estimator=optimal planner=bitstar budget.time_s=10 seed=0
    python -m sfx.run -m estimator.gamma=0,0.01,0.1 seed=0,1,2,3      # joblib sweep

Each run writes ``result.json`` and ``path.csv`` into its Hydra output folder, appends
one row to the result store (``store=results``), and prints one summary line. A run
whose config is already in the store is skipped (``force=true`` recomputes it).
"""

from __future__ import annotations

import csv
import io
import logging
import math
import sys
from dataclasses import replace
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from sfx.config import Config
from sfx.errors import SfxError
from sfx.estimators import Budget, estimate
from sfx.result import EscapeResult
from sfx.scenarios import build_problem
from sfx.store import ResultStore, config_dict, config_key, write_atomic

log = logging.getLogger(__name__)


def estimator_kwargs(cfg: Config) -> dict:
    """Keyword arguments of the configured estimator."""
    est = config_dict(cfg.estimator)
    name = est.pop("name")
    kw: dict = {"budget": Budget(**config_dict(cfg.budget)), "seed": cfg.seed, "frame": cfg.frame}
    if name == "optimal":
        kw["planner"] = cfg.planner.name
        kw["settings"] = cfg.planner
    kw.update(est)
    return kw


def run(cfg: Config, output_dir: str | Path | None = None) -> EscapeResult:
    """Run (or fetch from the store) the escape-energy estimate of one config."""
    key = config_key(cfg)
    store = ResultStore(cfg.store) if cfg.store else None
    if store is not None:
        store.clean()
    if store is not None and not cfg.force:
        hit = store.get(key)
        if hit is not None:
            log.info("stored already (%s): skipped", key)
            _write_outputs(hit, output_dir)
            return hit
    kwargs = estimator_kwargs(cfg)  # validates budget and planner before any work
    problem = build_problem(cfg.scenario, cfg.frame)
    result = estimate(cfg.estimator.name, problem, **kwargs)
    result = replace(result, scenario=cfg.scenario.name, config=config_dict(cfg), config_hash=key)
    if result.lower_bound_kind == "probabilistic":
        log.warning("lower bound %.6g is probabilistic (binary search's e-), not certified",
                    result.lower_bound)
    if not result.certified and math.isfinite(result.planner_cost):
        log.warning("the planner's path (cost %.6g) failed certification: %s",
                    result.planner_cost, result.certificate_note)
    _write_outputs(result, output_dir)
    if store is not None:
        store.put(result)
    return result


def _write_outputs(result: EscapeResult, output_dir: str | Path | None) -> None:
    if output_dir is None:
        return
    out = Path(output_dir)
    write_atomic(out / "result.json", result.to_json(with_path=False))
    if result.path is not None:
        buf = io.StringIO()
        w = csv.writer(buf)
        w.writerow([f"x{i}" for i in range(result.path.shape[1])])
        w.writerows(result.path.tolist())
        write_atomic(out / "path.csv", buf.getvalue())


@hydra.main(version_base="1.3", config_path="../conf", config_name="config")
def main(dcfg: DictConfig) -> None:
    from hydra.core.hydra_config import HydraConfig

    cfg: Config = OmegaConf.to_object(dcfg)  # type: ignore[assignment]
    try:
        result = run(cfg, HydraConfig.get().runtime.output_dir)
    except SfxError as err:
        sys.stderr.write(f"error: {err}\n")
        sys.exit(2)
    sys.stdout.write(result.summary() + "\n")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
