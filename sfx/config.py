"""Typed configuration: the schema of every YAML file under ``conf/``.

Each dataclass is registered in Hydra's ConfigStore as the schema of its YAML, so a
misspelled key fails at load with the key's name, and an unknown scenario, estimator or
planner fails with Hydra's list of available options. Library code receives these
objects (``OmegaConf.to_object``), never a ``DictConfig``.

Each schema is declared once, beside the code that reads it: scenarios in
``sfx/scenarios/<name>.py``, estimators in ``sfx/estimators/<name>.py``, planner settings
in :mod:`sfx.planning.registry`; the YAML files name a schema and hold no values of
their own (the schema's defaults are the config's). Importing this module imports
neither OMPL nor pybullet nor numba.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from sfx.estimators.binary import BinaryEstimator
from sfx.estimators.conservative import ConservativeEstimator
from sfx.estimators.grid import GridEstimator
from sfx.estimators.optimal import OptimalEstimator
from sfx.estimators.roadmap import RoadmapEstimator
from sfx.planning.registry import PlannerSettings
from sfx.scenarios import SCHEMAS as SCENARIOS
from sfx.scenarios.ellipses import EllipsesScenario

__all__ = ["ESTIMATOR_CONFIGS", "SCENARIOS", "BinaryEstimator", "Config",
           "ConservativeEstimator", "EllipsesScenario", "GridEstimator", "OptimalEstimator",
           "RoadmapEstimator",
           "compose", "compose_dict", "conf_dir", "config_groups"]

# ----------------------------------------------------------------------------- scenarios


# The scenario schemas live beside their builders (sfx/scenarios/<name>.py).

# ----------------------------------------------------------------------------- estimators


# The estimator schemas live beside their estimators (sfx/estimators/<name>.py).


# ----------------------------------------------------------------------------- the rest


@dataclass
class PlannerConfig(PlannerSettings):
    """OMPL planner by name and its typed settings (null keeps OMPL's default)."""

    name: str = "bitstar"


@dataclass
class BudgetConfig:
    """Per-run budget: wall time (s), optional iteration cap, trace spacing (s)."""

    time_s: float = 10.0
    iterations: int | None = None
    trace_interval_s: float = 0.05


@dataclass
class ProfileConfig:
    """Budget profile of the studies: runs per point and their seeds, budget per run.

    ``time_s``/``seeds``/``instances``: the gamma study; ``fixed_*``: the fixed-instance
    estimator table; ``hook_*`` (``hook_b_*``: frame B), ``band_*``, ``qual_*``,
    ``phys_*``/``tori_*``: the hook, band, mask and fish, and physical-experiment
    notebooks (``*_seeds``: runs per point, seeds 0..n-1; ``*_frame_step``: every n-th
    frame). Budgets follow one convention (:mod:`sfx.studies.budgets`): ``<p>time_s`` is
    the wall-clock budget per run (s), or the safety net when ``<p>iterations`` (planner
    iterations per run, by planner name or ``conservative``/``binary``) is set;
    ``<p>iterations_per_search``: iterations of each RRT search of Algo. 1 and 2.
    ``hookfish_*``, ``cube_*``, ``snaplock_*``: fig-additional-scenarios; their, the
    band's and fig-qual's ``*_iterations`` are one integer (planner iterations plus
    refinement proposals per run).
    """

    name: str = "quick"
    time_s: float = 10.0
    seeds: int = 8
    instances: int = 4
    iterations: dict[str, int] = field(default_factory=dict)
    """Gamma study: BIT* iterations per run (``bitstar``); empty: ``time_s`` per run."""
    iterations_per_search: int | None = None
    fixed_time_s: float = 10.0
    fixed_seeds: int = 8
    fixed_iterations: dict[str, int] = field(default_factory=dict)
    """Fixed instance: iterations per run by planner / sublevel estimator."""
    fixed_iterations_per_search: int | None = None
    hook_time_s: float = 5.0
    """Hook frames curve (fig-quan ii): s per run, every ``hook_frame_step``-th frame."""
    hook_seeds: int = 1
    hook_frame_step: int = 1
    hook_iterations: dict[str, int] = field(default_factory=dict)
    hook_iterations_per_search: int | None = None
    hook_b_time_s: float = 20.0
    """Hook frame B (fig-quan iii, tab): s per run and runs per planner."""
    hook_b_seeds: int = 3
    hook_b_iterations: dict[str, int] = field(default_factory=dict)
    hook_b_iterations_per_search: int | None = None
    band_time_s: float = 20.0
    """Band (fig-quan iv): s per run and runs per n_b."""
    band_seeds: int = 1
    band_iterations: int | None = None
    """Band: iteration budget per run (planner iterations plus refinement proposals,
    ``budget.iterations``); null: ``band_time_s`` alone. With it, ``band_time_s`` (s) is
    the wall-clock safety net and the runs are deterministic."""
    band_roadmap_samples: int | None = None
    """Band: samples per run of sfx's configuration there, the compiled roadmap from the
    seed path (``budget.iterations`` of ``estimator=roadmap``); null:
    ``band_time_s`` alone."""
    qual_time_s: float = 3.0
    """Mask and fish (fig-qual): s per run, runs per frame, every ``qual_frame_step``-th frame."""
    qual_seeds: int = 2
    qual_frame_step: int = 2
    qual_iterations: int | None = None
    """Mask and fish: iteration budget per run of the optimal estimator (as
    ``band_iterations``); null: ``qual_time_s`` alone, else ``qual_time_s`` (s) is the
    safety net."""
    qual_roadmap_samples: dict[str, int] = field(default_factory=dict)
    """Mask and fish: samples per run of sfx's configuration there, the compiled roadmap
    from the seed path (``budget.iterations`` of ``estimator=roadmap``), by scenario; a
    scenario left out: ``qual_time_s`` alone."""
    phys_time_s: float = 5.0
    """Bowls (fig-phys ii): s per run (the safety net with ``phys_iterations``) and runs
    per object and bowl."""
    phys_seeds: int = 3
    phys_iterations: dict[str, int] = field(default_factory=dict)
    """Bowls: planner iterations per run by planner name (``bitstar``); empty: wall-clock
    budgets of ``phys_time_s``."""
    tori_time_s: float = 15.0
    """Tori (fig-phys iii): s per run (``phys_seeds`` runs per torus)."""
    tori_iterations: dict[str, int] = field(default_factory=dict)
    """Tori: planner iterations per run by planner name; empty: ``tori_time_s``."""
    tori_plain_iterations: int | None = None
    """Tori, fig-phys iii's convergence panel: plain BIT* (the paper's method, no seed
    path) iterations per run (null: ``tori_time_s`` of wall clock)."""
    phys_trials: str = "quick"
    """The simulated trials' profile (``conf/perturbation/<name>.yaml``)."""
    additional_frame_step: int = 1
    """fig-additional-scenarios: every n-th frame (and the key frames A-D)."""
    hookfish_time_s: float = 60.0
    """Hook-fish: s per run (a wall-clock safety net when ``hookfish_iterations`` is set)."""
    hookfish_iterations: int | None = None
    """Hook-fish: planner iterations per run (deterministic; null: the time budget)."""
    hookfish_seeds: int = 2
    cube_time_s: float = 60.0
    """Rubik cube: s per run (a safety net when ``cube_iterations`` is set)."""
    cube_iterations: int | None = None
    cube_seeds: int = 2
    snaplock_time_s: float = 60.0
    """Snap lock: s per run (a safety net when ``snaplock_iterations`` is set)."""
    snaplock_iterations: int | None = None
    snaplock_seeds: int = 2


@dataclass
class Config:
    """One run: scenario x frame x estimator x planner x budget x seed."""

    scenario: Any = MISSING
    estimator: Any = MISSING
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    budget: BudgetConfig = field(default_factory=BudgetConfig)
    profile: ProfileConfig = field(default_factory=ProfileConfig)
    seed: int = 0
    frame: Any = 0
    """Frame index, label (``B``) or ``all`` (every frame, one run each)."""
    frames_dir: str | None = None
    """Folder of the frame tables (null: the repository's ``data/frames``)."""
    store: str = "results"
    force: bool = False


ESTIMATOR_CONFIGS: dict[str, type] = {
    "optimal": OptimalEstimator,
    "conservative": ConservativeEstimator,
    "binary": BinaryEstimator,
    "grid": GridEstimator,
    "roadmap": RoadmapEstimator,
}


def register_configs() -> None:
    """Register every schema in Hydra's ConfigStore (idempotent)."""
    cs = ConfigStore.instance()
    cs.store(name="config_schema", node=Config)
    for name, node in SCENARIOS.items():
        cs.store(group="scenario", name=f"{name}_schema", node=node)
    for name, node in ESTIMATOR_CONFIGS.items():
        cs.store(group="estimator", name=f"{name}_schema", node=node)
    cs.store(group="planner", name="planner_schema", node=PlannerConfig)
    cs.store(group="profile", name="profile_schema", node=ProfileConfig)


register_configs()


def _unique_id() -> str:
    """A per-process id (pid and 4 random hex digits): Hydra's sweep folder carries it, so
    that two sweeps started in the same second do not share ``multirun/<time>/``. Cached
    per config (as Hydra's ``now``): every job of one sweep sees the same value."""
    import os
    import secrets

    return f"{os.getpid()}-{secrets.token_hex(2)}"


def _register_resolvers() -> None:
    from omegaconf import OmegaConf

    if not OmegaConf.has_resolver("sfx.unique"):
        OmegaConf.register_new_resolver("sfx.unique", _unique_id, use_cache=True)


_register_resolvers()


def conf_dir() -> str:
    """Absolute path of the ``conf/`` folder (the checkout's, or the installed package's
    copy: :func:`sfx.paths.conf_dir`)."""
    from sfx.paths import conf_dir as _conf_dir

    return str(_conf_dir())


def compose(overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """Compose ``conf/config.yaml`` with command-line style overrides into a typed Config.

    The same overrides give the same config (and the same store key) as
    ``python -m sfx.run <overrides>``.
    """
    from omegaconf import OmegaConf

    return OmegaConf.to_object(compose_dict(overrides))  # type: ignore[return-value]


def compose_dict(overrides: list[str] | tuple[str, ...] = ()) -> Any:
    """:func:`compose` as Hydra's ``DictConfig`` (for printing; library code takes
    :class:`Config`)."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    with initialize_config_dir(version_base="1.3", config_dir=conf_dir()):
        return hydra_compose(config_name="config", overrides=list(overrides))


def config_groups() -> dict[str, list[str]]:
    """The config groups of ``conf/`` and their options (file names, no Hydra)."""
    from pathlib import Path

    root = Path(conf_dir())
    return {str(d.relative_to(root)): sorted(p.stem for p in d.glob("*.yaml"))
            for d in sorted(root.rglob("*")) if d.is_dir() and any(d.glob("*.yaml"))}
