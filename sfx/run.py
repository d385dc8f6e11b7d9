"""Command line: one escape-energy run per Hydra job.

    sfx run scenario=ellipses estimator=optimal planner=bitstar budget.time_s=10 seed=0
    sfx run -m estimator.gamma=0,0.01,0.1 seed=0,1,2,3      # joblib sweep
    sfx run scenario=hook frame=B                            # a frame by label
    sfx run scenario=hook frame=all                          # every frame in turn
    eval "$(sfx run --shell-completion install=bash)"        # tab completion (bash)

(``sfx run`` and ``python -m sfx.run`` are one command.) Each run writes ``result.json`` and ``path.csv``
into its Hydra output folder, appends one row to the result store (``store=results``),
and prints one summary line on stdout; the first certified bound and each improvement go
to stderr (one updating line on a terminal, log lines otherwise). A run whose config is
already in the store is skipped (``force=true`` recomputes it).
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
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from sfx.config import Config, conf_dir
from sfx.errors import InvalidConfig, SfxError
from sfx.estimators import Budget, estimate
from sfx.result import EscapeResult
from sfx.scenarios import frames_of, load_scene
from sfx.store import ResultStore, check_writable, config_dict, config_key, write_atomic
from sfx.validate import check_config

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


def run_label(cfg: Config, frame_label: str = "") -> str:
    """What a run is, for messages: ``hook[13 B] optimal/bitstar seed=0``."""
    est = cfg.estimator.name
    planner = (cfg.planner.name if est == "optimal"
               else getattr(cfg.estimator, "planner", None))
    label = f" {frame_label}" if frame_label else ""
    return (f"{cfg.scenario.name}[{cfg.frame}{label}] {est}"
            f"{'/' + planner if planner else ''} seed={cfg.seed}")


def run_frames(cfg: Config, output_dir: str | Path | None = None,
               show_progress: bool = False) -> list[EscapeResult]:
    """Run every frame selected by ``cfg.frame`` (an index, a label or ``all``); the frame
    table is read once. ``show_progress``: report each run's first certified bound and
    its improvements on stderr (:class:`sfx.progress.BoundLine`)."""
    from sfx.progress import BoundLine, reporting

    check_config(cfg)
    _check_writable(cfg, output_dir)
    fs = frames_of(cfg.scenario, cfg.frames_dir)
    indices = list(range(len(fs))) if cfg.frame == "all" else [fs.index_of(cfg.frame)]
    out = []
    for i in indices:
        sub = None if output_dir is None or len(indices) == 1 else Path(output_dir) / f"frame{i}"
        one = replace(cfg, frame=i)
        line = BoundLine(run_label(one, fs[i].label)) if show_progress else None
        try:
            with reporting(line):
                out.append(run(one, sub if sub is not None else output_dir, fs))
        finally:
            if line is not None:
                line.close()
    return out


def run(cfg: Config, output_dir: str | Path | None = None,
        frames: FrameSet | None = None) -> EscapeResult:
    """Run (or fetch from the store) the escape-energy estimate of one config; ``frames``:
    the scenario's frame table if already read (it is read once otherwise)."""
    check_config(cfg)
    _check_writable(cfg, output_dir)
    frames = frames if frames is not None else frames_of(cfg.scenario, cfg.frames_dir)
    cfg = resolve_frame(cfg, frames)
    key = config_key(cfg)
    store = ResultStore(cfg.store) if cfg.store else None
    recompute = False
    if store is not None:
        store.clean()
    if store is not None and not cfg.force:
        hit = store.get(key)
        recompute = hit is not None and budget_starved(hit)
        if recompute:
            log.warning("the stored result of %s found no certified path in %d iterations "
                        "(budget-starved, e.g. by compilation on a cold start): recomputed",
                        key, hit.iterations)
            hit = None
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
    name = run_label(cfg, scene.frame.label)
    if result.lower_bound_kind == "probabilistic":
        log.info("%s: lower bound %.6g J is probabilistic (binary search's e-), not "
                 "certified", name, result.lower_bound)
    if not result.certified and math.isfinite(result.planner_cost):
        log.warning("%s: the planner's path (cost %.6g J) failed certification: %s",
                    name, result.planner_cost, result.certificate_note)
    if cfg.budget.iterations is not None and result.wall_time_s >= cfg.budget.time_s:
        log.warning("%s: the time limit (budget.time_s = %g s) ended the run before its "
                    "iteration budget (%d): its result depends on the machine's speed",
                    name, cfg.budget.time_s, cfg.budget.iterations)
    if result.over_budget:
        log.warning("the run took %.2f s on a %.3g s budget (over by %.2f s)",
                    result.wall_time_s, result.budget_time_s or cfg.budget.time_s,
                    result.budget_overrun_s)
    if budget_starved(result):
        result = replace(result, notes={**result.notes, "budget_starved": True})
        log.warning("no certified path in %d iterations: the budget was starved (stored, "
                    "and recomputed by the next run of this config)", result.iterations)
    _write_outputs(result, output_dir)
    if store is not None:
        store.put(result, replacing=cfg.force or recompute)
    return result


STARVED_ITERATIONS = 10
"""A run of a sampling estimator that found no certified path in fewer iterations than
this was starved of its budget (numba compiling on a cold install, a loaded machine): its
stored result is not reused but recomputed."""


def budget_starved(result: EscapeResult) -> bool:
    """No certified path after fewer than :data:`STARVED_ITERATIONS` iterations of a
    sampling estimator (the grid solver is exact and not anytime: never starved; a run
    that used up an iteration budget below the threshold is not starved either)."""
    cap = ((result.config or {}).get("budget") or {}).get("iterations")
    limit = STARVED_ITERATIONS if cap is None else min(STARVED_ITERATIONS, int(cap))
    return (not math.isfinite(result.escape_energy) and result.estimator != "grid"
            and result.iterations < limit)


def _check_writable(cfg: Config, output_dir: str | Path | None) -> None:
    """The store and the output folder must take files before any budget is spent."""
    if cfg.store:
        check_writable(cfg.store, "store")
    if output_dir is not None:
        check_writable(output_dir, "hydra.run.dir")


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


@hydra.main(version_base="1.3", config_path=conf_dir(), config_name="config")
def main(dcfg: DictConfig) -> None:
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    hc = HydraConfig.get()
    cfg: Config = OmegaConf.to_object(dcfg)  # type: ignore[assignment]
    cfg = absolute_store(cfg, hc.runtime.cwd)
    try:
        results = run_frames(cfg, hc.runtime.output_dir,
                             show_progress=hc.mode != RunMode.MULTIRUN)
    except SfxError as err:
        sys.stderr.write(f"error: {err}\n")
        sys.exit(2)
    for result in results:
        sys.stdout.write(result.summary() + "\n")
    sys.stdout.flush()


class SweepSummary(Callback):
    """Hydra callback: after a sweep on a submitit launcher (``slurm``, ``local``), print
    every run's summary line on the submitting console (the tasks print theirs into
    their ``.submitit`` logs only), read from the ``result.json`` each run wrote."""

    def on_multirun_end(self, config: DictConfig, **kwargs: object) -> None:
        import json

        launcher = str(OmegaConf.select(config, "hydra.launcher._target_", default=""))
        if "submitit" not in launcher:
            return  # joblib workers print on this console already
        sweep = Path(str(config.hydra.sweep.dir))
        for p in sorted(sweep.glob("**/result.json")):
            try:
                r = EscapeResult.from_dict(json.loads(p.read_text()))
            except (OSError, ValueError, TypeError) as err:
                sys.stderr.write(f"warning: {p}: unreadable result ({err})\n")
                continue
            sys.stdout.write(r.summary() + "\n")
        sys.stdout.flush()


GROUPS = ("scenario", "estimator", "planner", "profile", "hydra/launcher")
"""The config groups a run is composed from (``conf/config.yaml``'s defaults)."""

_FLAGS_WITH_VALUE = {"--shell-completion", "-sc", "--config-path", "-cp", "--config-name",
                     "-cn", "--config-dir", "-cd", "--cfg", "-c", "--package", "-p",
                     "--info", "-i", "--experimental-rerun"}
"""Hydra's flags that take the next word as their value."""


def help_text(overrides: list[str], prog: str = "sfx run") -> str:
    """``--help``: usage, the config groups a run uses and the composed config (Hydra's own
    app help lists the groups by composing each one, ~1 s, and the schemas with them;
    here they are read off ``conf/``)."""
    from sfx.config import compose_dict, config_groups

    found = config_groups()
    groups = "\n".join(f"  {g}: {', '.join(found[g])}" for g in GROUPS if g in found)
    cfg = OmegaConf.to_yaml(compose_dict(overrides))
    doc = __doc__.strip().replace("    sfx run", f"    {prog}").replace(
        "$(sfx run", f"$({prog}")
    return (f"{doc}\n\n== Configuration groups ==\nCompose your configuration from those "
            f"groups (group=option)\n\n{groups}\n\nconf/tuned/<scenario>_<estimator>.yaml "
            "and conf/tuned_planner/<scenario>_<planner>.yaml are merged when they exist "
            "(`~tuned ~tuned_planner` leaves them out).\n\n== Config ==\nOverride anything "
            f"in the config (foo.bar=value)\n\n{cfg}\n== Flags ==\n  -m, --multirun    "
            "sweep (comma-separated values; joblib on every core)\n  --cfg job         "
            "print the composed config and exit\n  -sc, --shell-completion install=bash  "
            f"tab completion: eval \"$({prog} -sc install=bash)\"\n  --hydra-help      "
            "Hydra's own flags\n")


ARRAY_LIMIT = 1000
"""Runs per SLURM array (SLURM's default ``MaxArraySize`` is 1001): a bigger sweep is
submitted as consecutive arrays of at most this many (``SFX_ARRAY_LIMIT`` overrides)."""


def _launcher(args: list[str]) -> str | None:
    for a in args:
        if a.startswith("hydra/launcher="):
            return a.split("=", 1)[1]
    return None


def _swept_values(args: list[str], key: str) -> list[str]:
    """Every value ``key`` takes in a command line's sweep (one if not swept)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    try:
        parsed = OverridesParser.create().parse_overrides(
            [a for a in args if not a.startswith("-")])
    except Exception:  # noqa: BLE001 - Hydra reports what does not parse
        return []
    for o in parsed:
        if o.key_or_group == key:
            return (list(o.sweep_string_iterator()) if o.is_sweep_override()
                    else [str(o.value())])
    return []


def cluster_overrides(args: list[str]) -> list[str]:
    """Overrides the submitit launchers need from the whole sweep, which Hydra composes
    the launcher without: the time limit of the largest swept ``budget.time_s``, and
    arrays of at most :data:`ARRAY_LIMIT` runs (SLURM)."""
    import os

    launcher = _launcher(args)
    if launcher not in ("slurm", "local") or not {"-m", "--multirun"} & set(args):
        return []
    out = []
    given = {a.split("=", 1)[0].lstrip("+") for a in args}
    times = _swept_values(args, "budget.time_s")
    if len(times) > 1 and "hydra.launcher.timeout_min" not in given:
        try:
            out.append(f"hydra.launcher.timeout_min={max(timeout_min(float(t)) for t in times)}")
        except ValueError:
            pass  # a value that is not a number: the run's own checks name it
    if launcher == "slurm" and "hydra.sweeper.max_batch_size" not in given:
        out.append(f"hydra.sweeper.max_batch_size="
                   f"{int(os.environ.get('SFX_ARRAY_LIMIT', ARRAY_LIMIT))}")
    return out


def check_partition(args: list[str]) -> InvalidConfig | None:
    """A SLURM partition that ``sinfo`` does not list, as an error naming the valid ones
    (None if it is listed, none is set, or there is no ``sinfo`` to ask)."""
    import os
    import shutil
    import subprocess

    if _launcher(args) != "slurm":
        return None
    given = [a.split("=", 1)[1] for a in args if a.startswith("hydra.launcher.partition=")]
    partition = given[-1] if given else os.environ.get("SFX_PARTITION")
    sinfo = shutil.which("sinfo")
    if not partition or partition == "null" or sinfo is None:
        return None
    try:
        out = subprocess.run([sinfo, "-h", "-o", "%R"], capture_output=True, text=True,
                             timeout=30, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    valid = sorted({line.strip().rstrip("*") for line in out.splitlines() if line.strip()})
    if valid and partition not in valid:
        field = "hydra.launcher.partition" if given else "SFX_PARTITION"
        return InvalidConfig(field, partition, f"a partition of this cluster: {', '.join(valid)}")
    return None


def overrides_of(args: list[str]) -> list[str]:
    """The config overrides of a command line: Hydra's flags and their values left out."""
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
            continue
        if a in _FLAGS_WITH_VALUE:
            skip = True
            continue
        if a.startswith("-"):
            continue
        out.append(a)
    return out


def cli(argv: list[str] | None = None, prog: str = "sfx run") -> None:
    """``sfx run`` / ``python -m sfx.run``: a misspelled key fails with the valid keys,
    then Hydra runs (tab completion and Hydra's flags go to Hydra unchecked)."""
    args = sys.argv[1:] if argv is None else list(argv)
    if "--help" in args or "-h" in args:
        sys.stdout.write(help_text(overrides_of(args), prog))
        return
    if not any(a.split("=")[0] in (*_OTHER_CONFIG, "-sc", "--shell-completion",
                                   "--hydra-help", "--info", "-i") for a in args):
        err = unknown_key(overrides_of(args)) or check_partition(args)
        if err is not None:
            sys.stderr.write(f"error: {err}\n")
            sys.exit(2)
    extra = cluster_overrides(args)
    if extra:
        log.info("for the cluster launcher: %s", " ".join(extra))
        # beside the other overrides: argparse takes the positionals as one group
        i = next((k for k, a in enumerate(args) if "=" in a and not a.startswith("-")),
                 len(args))
        args = [*args[:i], *extra, *args[i:]]
    sys.argv = [sys.argv[0], *args]
    main()


if __name__ == "__main__":
    cli(prog="python -m sfx.run")
