"""What every scenario module provides: a schema, a frame generator and a builder.

A scenario module ``sfx/scenarios/<name>.py`` defines ``SPEC = ScenarioSpec(...)``:

* ``schema``: a dataclass whose fields (all with defaults, ``name`` first) are the keys of
  ``conf/scenario/<name>.yaml``; Hydra checks every key and type against it;
* ``make_frames(cfg) -> FrameSet``: the frame sequence, made by code (deterministic for
  the config's seed);
* ``frame_params(cfg) -> dict``: the config fields that ``make_frames`` depends on (frames
  are regenerated when they change);
* ``build(cfg, frame) -> Scene``: the escape problem of one frame, the pybullet world of
  its obstacles (for pictures) and the reference escape energy where one is computable.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sfx.frames import Frame, FrameSet
from sfx.problem import EscapeProblem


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
    frame_params: Callable[[Any], dict[str, Any]]
    description: str = ""
    stored: bool = True
    """Store frames under ``data/frames`` (False: cheap frames made on every load)."""
