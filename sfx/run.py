"""Command line: one escape-energy run per Hydra job.

    python -m sfx.run scenario=ellipses estimator=optimal planner=bitstar budget.time_s=10 seed=0
    python -m sfx.run -m estimator.gamma=0,0.01,0.1 seed=0,1,2,3      # joblib sweep
    python -m sfx.run scenario=hook frame=B                            # a frame by label
    python -m sfx.run scenario=hook frame=all                          # every frame in turn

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
from sfx.errors import InvalidConfig, SfxError
from sfx.estimators import Budget, estimate
from sfx.result import EscapeResult
from sfx.scenarios import frame_indices, frames_of, load_scene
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


def resolve_frame(cfg: Config) -> Config:
    """``cfg`` with its frame as an index (a label such as ``B`` is looked up), so that
    ``frame=B`` and ``frame=13`` are the same run in the store."""
    if cfg.frame == "all":
        raise InvalidConfig("frame", "all", "one frame here: use run_frames() or the CLI")
    fs = frames_of(cfg.scenario, cfg.frames_dir)
    return replace(cfg, frame=fs.index_of(cfg.frame))


def run_frames(cfg: Config, output_dir: str | Path | None = None) -> list[EscapeResult]:
    """Run every frame selected by ``cfg.frame`` (an index, a label or ``all``)."""
    indices = frame_indices(cfg.scenario, cfg.frame, cfg.frames_dir)
    out = []
    for i in indices:
        sub = None if output_dir is None or len(indices) == 1 else Path(output_dir) / f"frame{i}"
        out.append(run(replace(cfg, frame=i), sub if sub is not None else output_dir))
    return out


def run(cfg: Config, output_dir: str | Path | None = None) -> EscapeResult:
    """Run (or fetch from the store) the escape-energy estimate of one config."""
    cfg = resolve_frame(cfg)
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
    scene = load_scene(cfg.scenario, cfg.frame, cfg.frames_dir)
    try:
        result = estimate(cfg.estimator.name, scene.problem, **kwargs)
    finally:
        scene.close()
    result = replace(result, scenario=cfg.scenario.name, config=config_dict(cfg), config_hash=key,
                     frame_label=scene.frame.label, reference=scene.reference,
                     energy_scale=scene.energy_scale, unit=scene.unit)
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
        results = run_frames(cfg, HydraConfig.get().runtime.output_dir)
    except SfxError as err:
        sys.stderr.write(f"error: {err}\n")
        sys.exit(2)
    for result in results:
        sys.stdout.write(result.summary() + "\n")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
