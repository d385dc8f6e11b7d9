"""Scenario builders: a scenario config (and a frame index) in, an EscapeProblem out."""

from __future__ import annotations

from collections.abc import Callable

from sfx.config import EllipsesScenario
from sfx.errors import InvalidConfig, UnknownName
from sfx.problem import EscapeProblem
from sfx.scenarios import ellipses


def _build_ellipses(cfg: EllipsesScenario, frame: int) -> EscapeProblem:
    if frame != 0:
        raise InvalidConfig("frame", frame, "the ellipses scenario has one frame: 0")
    if cfg.ellipses is not None:
        inst = ellipses.check_ellipses(cfg.ellipses)
    elif cfg.instance == "fixed":
        inst = ellipses.FIXED_INSTANCE
    elif cfg.instance == "random":
        inst = ellipses.random_instance(cfg.instance_seed)
    elif cfg.instance == "given":
        raise InvalidConfig("scenario.ellipses", None, "instance=given needs a list of ellipses")
    else:
        raise InvalidConfig("scenario.instance", cfg.instance, "one of fixed, random, given")
    for name in ("mass", "g"):
        v = getattr(cfg, name)
        if not v > 0:
            raise InvalidConfig(f"scenario.{name}", v, "a positive number")
    return ellipses.make_problem(inst, mass=cfg.mass, g=cfg.g, resolution=cfg.resolution)


BUILDERS: dict[str, Callable[..., EscapeProblem]] = {"ellipses": _build_ellipses}


def build_problem(cfg: object, frame: int = 0) -> EscapeProblem:
    """The escape problem of ``cfg`` (a scenario dataclass) at ``frame``."""
    name = getattr(cfg, "name", None)
    if name not in BUILDERS:
        raise UnknownName("scenario", name, BUILDERS)
    return BUILDERS[name](cfg, frame)
