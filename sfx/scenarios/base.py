"""What every scenario module provides: a schema, a frame generator and a builder.

A scenario module ``sfx/scenarios/<name>.py`` defines ``SPEC = ScenarioSpec(...)`` and is
found by :mod:`sfx.scenarios` without a registry line:

* ``schema``: a dataclass deriving from :class:`ScenarioConfig` whose fields (all with
  defaults, units in their docs) are the keys of ``conf/scenario/<name>.yaml``; the YAML
  names the schema and the scenario and nothing else, and Hydra checks every key and
  type against it. Fields that only shape the escape problem (bounds, goal, resolution)
  are declared with :func:`problem_field`; every other field is a frame parameter;
* ``make_frames(cfg) -> FrameSet``: the frame sequence, made by code (deterministic for
  the config's seed);
* ``frame_params(cfg) -> dict``: the config fields that ``make_frames`` depends on (frames
  are regenerated when they change); by default every field but ``name``,
  ``collision`` and the problem fields (:func:`frame_fields`);
* ``build(cfg, frame) -> Scene``: the escape problem of one frame, the pybullet world of
  its obstacles (for pictures) and the reference escape energy where one is computable;
  its collision test comes from :func:`sfx.collision.make_collision` with the backend
  ``cfg.collision`` (null: the spec's ``collision`` default).

A scenario module is imported when configurations are composed: it imports numba,
pybullet and OMPL inside its functions, never at the top.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from sfx.collision.base import Collision
    from sfx.frames import Frame, FrameSet
    from sfx.objects.base import ObjectModel
    from sfx.problem import EscapeProblem

__all__ = ["Camera", "ScenarioConfig", "ScenarioSpec", "Scene", "collision_of", "frame_fields",
           "problem_field"]

_NOT_FRAMES = ("name", "collision")


@dataclass
class ScenarioConfig:
    """Fields every scenario has.

    Attributes
    ----------
    name : the scenario's name (its module and YAML).
    collision : collision backend (:data:`sfx.collision.BACKENDS`, or ``auto``); null: the
        scenario's default. Left out of the result store's hash while null.
    """

    name: str = ""
    collision: str | None = None


def problem_field(default: Any = None, *, default_factory: Callable[[], Any] | None = None,
                  ) -> Any:
    """A schema field that shapes the escape problem only (bounds, goal, resolution): not
    a frame parameter, so changing it reuses the stored frames."""
    if default_factory is not None:
        return field(default_factory=default_factory, metadata={"frames": False})
    return field(default=default, metadata={"frames": False})


def frame_fields(cfg: Any) -> dict[str, Any]:
    """The frame parameters of a scenario config: every field but ``name``,
    ``collision`` and the :func:`problem_field` ones."""
    return {f.name: getattr(cfg, f.name) for f in fields(cfg)
            if f.name not in _NOT_FRAMES and f.metadata.get("frames", True)}


def collision_of(cfg: Any, model: ObjectModel, world: object, default: str = "auto",
                 ) -> Collision:
    """The collision test of ``model`` among ``world``'s obstacles with the configured
    backend (``cfg.collision``, null: ``default``)."""
    from sfx.collision import make_collision

    backend = getattr(cfg, "collision", None) or default
    return make_collision(model, world, backend)


@dataclass(frozen=True)
class Camera:
    """An offscreen camera: look at ``target`` from ``distance`` m, yaw/pitch in degrees."""

    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    distance: float = 1.0
    yaw: float = 30.0
    pitch: float = -25.0


@dataclass
class Scene:
    """One frame of a scenario, ready to estimate and to draw.

    Attributes
    ----------
    problem : the escape problem (start = the frame's object configuration).
    world : the pybullet world holding this frame's obstacles (``None`` for analytic-only
        scenarios); :func:`sfx.render.render` draws into it.
    frame : the frame it was built from.
    reference : reference escape energy in J, or ``None`` where none is computable.
    reference_note : how the reference was obtained (and whether it is exact, an upper
        bound or an estimate).
    energy_scale : divide energies by this to get the scenario's reporting unit
        (``unit``); the bowl study reports e / (m g) in dm: ``energy_scale = m g / 10``.
    camera : default view of pictures.
    """

    problem: EscapeProblem
    world: Any
    frame: Frame
    reference: float | None = None
    reference_note: str = ""
    energy_scale: float = 1.0
    unit: str = "J"
    camera: Camera = field(default_factory=Camera)
    info: dict[str, Any] = field(default_factory=dict)

    def close(self) -> None:
        close = getattr(self.world, "close", None)
        if close is not None:
            close()
        close = getattr(self.problem.collision, "close", None)
        if close is not None and self.problem.collision is not self.world:
            close()

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def start(self) -> np.ndarray:
        return self.problem.start


@dataclass(frozen=True)
class ScenarioSpec:
    """The registry entry of one scenario (see the module docstring)."""

    name: str
    schema: type
    make_frames: Callable[[Any], FrameSet]
    build: Callable[[Any, Frame], Scene]
    frame_params: Callable[[Any], dict[str, Any]] = frame_fields
    description: str = ""
    stored: bool = True
    """Store frames under ``data/frames`` (False: cheap frames made on every load)."""
    collision: str = "auto"
    """The default collision backend (``scenario.collision: null``)."""
