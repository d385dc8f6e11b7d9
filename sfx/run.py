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
from typing import TYPE_CHECKING

import hydra
from omegaconf import DictConfig, OmegaConf

from sfx.config import Config
from sfx.errors import InvalidConfig, SfxError
from sfx.estimators import Budget, estimate
from sfx.result import EscapeResult
from sfx.scenarios import frames_of, load_scene
from sfx.store import ResultStore, config_dict, config_key, write_atomic

if TYPE_CHECKING:
    from sfx.frames import FrameSet

log = logging.getLogger(__name__)


def timeout_min(time_s: float) -> int:
    """A cluster job's time limit (min) for one run of ``time_s`` seconds: the budget plus
    25 % (certification, a planner's overrun) plus 5 minutes (imports, making frames)."""
    return math.ceil((1.25 * float(time_s) + 300.0) / 60.0)


OmegaConf.register_new_resolver("sfx.timeout_min", timeout_min, replace=True)


def estimator_kwargs(cfg: Config) -> dict:
    """Keyword arguments of the configured estimator: its config dataclass, the budget, the
    seed and the frame (and the planner group for the optimal estimator)."""
    kw: dict = {"config": cfg.estimator, "budget": Budget(**config_dict(cfg.budget)),
                "seed": cfg.seed, "frame": cfg.frame}
    if cfg.estimator.name == "optimal":
        cfg.planner.validate()
        kw["planner"] = cfg.planner.name
        kw["settings"] = cfg.planner
    return kw


def resolve_frame(cfg: Config, frames: FrameSet | None = None) -> Config:
    """``cfg`` with its frame as an index (a label such as ``B`` is looked up), so that
    ``frame=B`` and ``frame=13`` are the same run in the store. ``frames``: the scenario's
    frame table if already read."""
    if cfg.frame == "all":
        raise InvalidConfig("frame", "all", "one frame here: use run_frames() or the CLI")
    fs = frames if frames is not None else frames_of(cfg.scenario, cfg.frames_dir)
    return replace(cfg, frame=fs.index_of(cfg.frame))


def run_frames(cfg: Config, output_dir: str | Path | None = None) -> list[EscapeResult]:
    """Run every frame selected by ``cfg.frame`` (an index, a label or ``all``); the frame
    table is read once."""
    fs = frames_of(cfg.scenario, cfg.frames_dir)
    indices = list(range(len(fs))) if cfg.frame == "all" else [fs.index_of(cfg.frame)]
    out = []
    for i in indices:
        sub = None if output_dir is None or len(indices) == 1 else Path(output_dir) / f"frame{i}"
        out.append(run(replace(cfg, frame=i), sub if sub is not None else output_dir, fs))
    return out


def run(cfg: Config, output_dir: str | Path | None = None,
        frames: FrameSet | None = None) -> EscapeResult:
    """Run (or fetch from the store) the escape-energy estimate of one config; ``frames``:
    the scenario's frame table if already read (it is read once otherwise)."""
    frames = frames if frames is not None else frames_of(cfg.scenario, cfg.frames_dir)
    cfg = resolve_frame(cfg, frames)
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
    scene = load_scene(cfg.scenario, cfg.frame, cfg.frames_dir, frames=frames)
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


def absolute_store(cfg: Config, cwd: str | Path) -> Config:
    """``cfg`` with a relative store resolved against ``cwd`` (the directory the command
    ran in), so that jobs started elsewhere (cluster nodes) write to the same store."""
    if not cfg.store or Path(cfg.store).is_absolute():
        return cfg
    return replace(cfg, store=str(Path(cwd) / cfg.store))


_OTHER_CONFIG = {"--config-path", "-cp", "--config-name", "-cn", "--config-dir", "-cd"}


def _first_values(args: list[str]) -> list[str] | None:
    """The config overrides of a command line, each sweep reduced to its first value
    (``hydra.*`` overrides left out); None if they do not parse (Hydra reports that) or
    name another config (``--config-path``, ``--config-name``, ...)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    if any(a.split("=")[0] in _OTHER_CONFIG for a in args):
        return None
    try:
        parsed = OverridesParser.create().parse_overrides(
            [a for a in args if not a.startswith("-")])
    except Exception:  # noqa: BLE001 - Hydra itself reports what does not parse
        return None
    out = []
    for o in parsed:
        if o.key_or_group.startswith("hydra"):
            continue
        if o.is_sweep_override():
            out.append(f"{o.get_key_element()}={next(iter(o.sweep_string_iterator()))}")
        else:
            out.append(o.input_line)
    return out


def unknown_key(args: list[str]) -> InvalidConfig | None:
    """The first misspelled key of a command line, as an error listing the valid keys.

    Hydra names a key it does not know but not the keys it does; this composes the
    command line's config (sweeps at their first value) to say which keys are valid.
    """
    from hydra.errors import ConfigCompositionException
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError

    from sfx.config import compose

    overrides = _first_values(args)
    if overrides is None:
        return None
    try:
        compose(overrides)
    except ConfigCompositionException as err:
        cause = err.__cause__
        if not isinstance(cause, ConfigAttributeError | ConfigKeyError):
            return None
        key = str(getattr(cause, "full_key", "") or "")
        given = next((o for o in overrides if o.lstrip("+").split("=", 1)[0] == key), None)
        if not key or given is None:
            return None
        parent, _, name = key.rpartition(".")
        try:
            node = compose([o for o in overrides if o is not given])
            for part in parent.split(".") if parent else []:
                node = getattr(node, part)
            keys = sorted(config_dict(node))
        except Exception:  # noqa: BLE001 - the keys are a courtesy; Hydra's error stands
            return None
        return InvalidConfig(key, given.split("=", 1)[1],
                             f"{name!r} is not a key of {parent or 'the config'}; its keys "
                             f"are: {', '.join(keys)}")
    except Exception:  # noqa: BLE001 - other errors are reported by Hydra or by run()
        return None
    return None


@hydra.main(version_base="1.3", config_path="../conf", config_name="config")
def main(dcfg: DictConfig) -> None:
    from hydra.core.hydra_config import HydraConfig

    cfg: Config = OmegaConf.to_object(dcfg)  # type: ignore[assignment]
    cfg = absolute_store(cfg, HydraConfig.get().runtime.cwd)
    try:
        results = run_frames(cfg, HydraConfig.get().runtime.output_dir)
    except SfxError as err:
        sys.stderr.write(f"error: {err}\n")
        sys.exit(2)
    for result in results:
        sys.stdout.write(result.summary() + "\n")
    sys.stdout.flush()


def help_text(overrides: list[str]) -> str:
    """``--help``: usage, the config groups and the composed config (Hydra's own app help
    lists the groups by composing each one, ~1 s; here they are read off ``conf/``)."""
    from sfx.config import compose_dict, config_groups

    groups = "\n".join(f"{g}: {', '.join(opts)}" for g, opts in config_groups().items()
                       if not g.startswith("hydra"))
    cfg = OmegaConf.to_yaml(compose_dict(overrides))
    return (f"{__doc__.strip()}\n\n== Configuration groups ==\nCompose your configuration "
            f"from those groups (group=option)\n\n{groups}\n\n== Config ==\nOverride "
            f"anything in the config (foo.bar=value)\n\n{cfg}\nHydra's flags and groups: "
            "python -m sfx.run --hydra-help\n")


def cli() -> None:
    """``python -m sfx.run``: a misspelled key fails with the valid keys, then Hydra runs."""
    args = sys.argv[1:]
    if "--help" in args or "-h" in args:
        sys.stdout.write(help_text([a for a in args if not a.startswith("-")]))
        return
    err = unknown_key(args)
    if err is not None:
        sys.stderr.write(f"error: {err}\n")
        sys.exit(2)
    main()


if __name__ == "__main__":
    cli()
