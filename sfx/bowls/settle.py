"""Settling: an object released at rest in the static bowl, simulated until it rests.

:func:`settle` frees a start pose that penetrates the bowl (the least lift along the
bowl's axis, or pushes along the contact normals), steps until the object's speed and
spin stay under thresholds for a while (or a time cap) and returns the resting pose
and a :class:`SettleRecord`; :func:`settle_all` settles the 16 points' start poses (the
``settled`` frame set of the ``bowl`` and ``tori`` scenarios).
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from sfx.bowls import facts as _facts
from sfx.bowls.sim import SimConfig, StaticBowl, check_point, object_model

__all__ = ["SettleRecord", "settle", "settle_all"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SettleRecord:
    """How an object came to rest (:func:`settle`).

    Attributes
    ----------
    obj, bowl : names.
    time_s : simulated time to rest or to the cap (s); ``steps`` the steps taken.
    settled : whether speed and spin stayed under the thresholds for ``settle_hold_s``.
    lift : m, length of the translation that freed the start pose (0 if it was free;
        see :meth:`SimWorld.free`).
    moved : m, distance of the resting centre of mass from the start pose's.
    turned : rad, rotation angle from the start orientation to the resting one.
    start, rest : the start and resting poses ``[x, y, z, qx, qy, qz, qw]`` (bowl frame).
    wall_s : s, wall time of the simulation.
    """

    obj: str
    bowl: str
    time_s: float
    steps: int
    settled: bool
    lift: float
    moved: float
    turned: float
    start: list[float]
    rest: list[float]
    wall_s: float
    config: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return asdict(self)


def settle(obj: str, bowl: str, pose7: np.ndarray | None, cfg: SimConfig) -> tuple[np.ndarray, SettleRecord]:
    """Release object ``obj`` at rest from ``pose7`` (bowl frame; None: the authors'
    start pose) in the static bowl ``bowl`` and simulate until it rests.

    A start pose that penetrates the bowl is first lifted along the bowl axis by the
    least amount that frees it (at most ``cfg.lift_max``). Returns the resting pose
    ``[x, y, z, qx, qy, qz, qw]`` and a :class:`SettleRecord`.
    """
    check_point(obj, bowl)
    start = (_facts.load().poses[(obj, bowl)].pose7() if pose7 is None
             else np.asarray(pose7, float).copy())
    t0 = time.perf_counter()
    with StaticBowl(bowl, cfg) as w:
        w.add_object(object_model(obj), start)
        lift = float(np.linalg.norm(w.free(w.bowl, start, np.array([0.0, 0.0, 1.0]),
                                           f"the start pose of {obj} in bowl {bowl}")))
        steps, ok = w.step_until_rest()
        rest = w.object_pose()
    turned = (Rotation.from_quat(rest[3:]) * Rotation.from_quat(start[3:]).inv()).magnitude()
    rec = SettleRecord(obj, bowl, steps * cfg.time_step, steps, ok, lift,
                       float(np.linalg.norm(rest[:3] - start[:3])), float(turned),
                       start.tolist(), rest.tolist(), time.perf_counter() - t0, asdict(cfg))
    log.info("settled %s in %s: %s after %.2f s, moved %.4f m, turned %.3f rad", obj, bowl,
             "at rest" if ok else "NOT at rest", rec.time_s, rec.moved, rec.turned)
    return rest, rec


def settle_all(cfg: SimConfig) -> dict[tuple[str, str], tuple[np.ndarray, SettleRecord]]:
    """The ``settled`` frame set: every one of the 16 points' start poses settled
    (:func:`settle`), objects in S, M, L, then the tori in S."""
    points = [(o, b) for o in _facts.OBJECTS for b in _facts.BOWLS] + [(t, "S") for t in _facts.TORI]
    return {(o, b): settle(o, b, None, cfg) for o, b in points}

