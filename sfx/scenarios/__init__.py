"""Scenarios: a scenario config and a frame in, a :class:`Scene` (escape problem) out.

Each scenario lives in ``sfx/scenarios/<name>.py`` and defines a
:class:`~sfx.scenarios.base.ScenarioSpec` as ``SPEC``; its Hydra config is
``conf/scenario/<name>.yaml``. Scenario modules are found on disk (every module of this
package but ``base``, ``toys`` and ``__main__``): adding one is a module and a YAML. Frames are stored under ``data/frames`` (made on first use
if missing, or by ``nox -s frames``).
"""

from __future__ import annotations

import importlib
import logging
import pkgutil
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sfx.errors import InvalidConfig, UnknownName
from sfx.scenarios.base import Camera, ScenarioConfig, ScenarioSpec, Scene, problem_field

if TYPE_CHECKING:
    from sfx.frames import FrameSet
    from sfx.problem import EscapeProblem

__all__ = [
    "SCHEMAS",
    "SPECS",
    "Camera",
    "ScenarioConfig",
    "ScenarioSpec",
    "Scene",
    "build_problem",
    "frame_indices",
    "frames_of",
    "load_scene",
    "problem_field",
    "spec_of",
]

log = logging.getLogger(__name__)

NOT_SCENARIOS = frozenset({"base", "toys", "__main__"})
"""Modules of this package that are not scenarios (a scenario module defines ``SPEC``)."""

BROKEN: dict[str, str] = {}
"""Scenario modules that failed to import, with the error (the tests require none)."""


def _scenario_modules() -> tuple[str, ...]:
    return tuple(sorted(m.name for m in pkgutil.iter_modules(__path__)
                        if not m.ispkg and m.name not in NOT_SCENARIOS
                        and not m.name.startswith("_")))


SCENARIO_MODULES = _scenario_modules()
"""Every scenario module, found on disk: adding one is a module plus its YAML."""


def _discover() -> dict[str, ScenarioSpec]:
    specs = {}
    for name in SCENARIO_MODULES:
        try:
            module = importlib.import_module(f"sfx.scenarios.{name}")
        except Exception as err:  # noqa: BLE001 - one broken scenario must not hide the rest
            BROKEN[name] = f"{type(err).__name__}: {err}"
            log.error("scenario %s failed to import: %s", name, BROKEN[name])
            continue
        spec = getattr(module, "SPEC", None)
        if not isinstance(spec, ScenarioSpec):
            BROKEN[name] = "no SPEC = ScenarioSpec(...) in the module"
            continue
        specs[spec.name] = spec
    return specs


SPECS: dict[str, ScenarioSpec] = _discover()
SCHEMAS: dict[str, type] = {name: spec.schema for name, spec in SPECS.items()}


def spec_of(cfg: Any) -> ScenarioSpec:
    name = cfg if isinstance(cfg, str) else getattr(cfg, "name", None)
    if name in BROKEN:
        raise InvalidConfig("scenario", name, f"a scenario that imports: {BROKEN[name]}")
    if name not in SPECS:
        raise UnknownName("scenario", name, SPECS)
    return SPECS[name]


def frames_of(cfg: Any, frames_dir: str | Path | None = None) -> FrameSet:
    """The frame sequence of the scenario config ``cfg`` (made and stored if missing)."""
    from sfx.frames import load_or_make
    from sfx.validate import check_schema

    spec = spec_of(cfg)
    check_schema(cfg, "scenario")
    if not spec.stored:
        return spec.make_frames(cfg)
    return load_or_make(spec.name, spec.frame_params(cfg), lambda: spec.make_frames(cfg),
                        frames_dir)


def frame_indices(cfg: Any, frame: int | str = "all",
                  frames_dir: str | Path | None = None) -> list[int]:
    """Indices selected by ``frame``: an index, a label, or ``all``."""
    fs = frames_of(cfg, frames_dir)
    if frame == "all":
        return list(range(len(fs)))
    return [fs.index_of(frame)]


def load_scene(cfg: Any, frame: int | str = 0, frames_dir: str | Path | None = None,
               frames: FrameSet | None = None) -> Scene:
    """The :class:`Scene` of ``cfg`` at ``frame`` (index or label); ``frames``: the
    scenario's frame table if already read."""
    from sfx.validate import check_schema

    spec = spec_of(cfg)
    check_schema(cfg, "scenario")
    fs = frames if frames is not None else frames_of(cfg, frames_dir)
    return spec.build(cfg, fs[fs.index_of(frame)])


def build_problem(cfg: Any, frame: int | str = 0,
                  frames_dir: str | Path | None = None) -> EscapeProblem:
    """The escape problem of ``cfg`` (a scenario dataclass) at ``frame``."""
    return load_scene(cfg, frame, frames_dir).problem
