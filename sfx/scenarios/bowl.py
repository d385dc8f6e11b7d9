"""The paper's physical experiment (figure ``fig-phys`` ii): four objects in the printed
bowls S, M, L with their handle; e / (m g) in dm.

Geometry (:mod:`sfx.bowls`, from the measured facts ``data/recorded/
physical_experiment_geometry.csv``; m, kg): each bowl is its measured shell of
revolution (S and L from the printed models, M from the simulation mesh) with the handle:
a 10 x 20 mm plate standing on the floor at the axis, the blocks and the gripper box above
it (:mod:`sfx.bowls.geometry`). The objects (:mod:`sfx.bowls.objects`): the tennis ball
(r 31.42 mm, 58 g), the tape roll as the solid disc that was simulated (r 26.85 mm, 20 mm,
32 g), the glue stick (r 12.93 mm, 106.1 mm, 20 g) and the banana (134.5 mm tip to tip,
32 g). The collision test is exact (backend ``sdf``, :mod:`sfx.collision.sdf`); the
pybullet world (the shell as a revolved mesh) serves pictures and
``scenario.collision=pybullet``.

Frames (labels ``S/tennis_ball`` ... ``L/banana``), set by ``frame_set``:

* ``start`` (default): the authors' start pose of each object in each bowl (their
  ``main.py``), freed by the least lift that clears the exact geometry by ``clearance``
  or, where no lift can (the banana reaches 1.7-2.1 mm into the plate's side), by the
  shortest translation (:func:`sfx.bowls.geometry.free_pose`): frame params
  ``free_lift`` (m; NaN where a translation was needed), ``free_by_translation`` (0/1),
  ``free_shift_x/y/z`` (m), ``start_distance`` (m, the certified signed distance of the
  authors' pose; negative: penetration) and ``sim_distance`` (the facts' value against
  the simulation mesh);
* ``settled``: that start pose released in pybullet (:func:`sfx.bowls.settle.settle`,
  the default physics of :class:`sfx.bowls.sim.SimConfig`) until it rests, then freed in
  the exact geometry the same way (``settle_time_s``, ``settle_moved``, ``settled``).

Every frame also carries its scripted escape (:mod:`sfx.bowls.escapes`, designed when
the frames are made: ``escape_*`` params, its certified cost ``escape_J``), which the
problem offers as its first seed path (``estimator.seed_path=true``), so that no point is ever
without a certified bound.

Problem (:func:`sfx.bowls.geometry.problem_bounds`): the goal lies below the bowl, any
orientation. References and bounds (J, in ``Scene.reference`` and ``Scene.info``):

* the ball: exact, e = m g (z_crest + R - z_start): its centre must pass over the level
  crest (the route round the post to 90 deg azimuth, under the blocks, certifies it);
* ``lower_bound``: m g max(z_crest - z_com, 0) where the centre of mass lies in the
  solid (it cannot pass through the shell, so it must cross the crest's plane inside
  the crest circle);
* ``lift_out``: lift in the start orientation until the lowest point clears the crest,
  move out radially, drop: certified, or absent where the blocks above the post stop
  it;
* ``scripted``: the certified scripted escape.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sfx.errors import InvalidConfig, StartInCollision
from sfx.frames import Frame, FrameSet
from sfx.objects import RigidBody
from sfx.scenarios.base import Camera, ScenarioConfig, ScenarioSpec, Scene, problem_field

log = logging.getLogger(__name__)

OBJECTS = ("tennis_ball", "tape_roll", "glue_stick", "banana")
BOWLS = ("S", "M", "L")
FRAME_SETS = ("start", "settled")


@dataclass
class BowlParams(ScenarioConfig):
    """Settings shared by ``bowl`` and ``tori``.

    Attributes
    ----------
    frame_set : ``start`` (the authors' start poses, freed) or ``settled`` (settled by
        pybullet from them, then freed).
    clearance : m, the gap a freed start pose keeps to the exact geometry.
    max_lift : m, the largest lift (or translation) that may free a start pose; a pose
        that needs more is refused.
    g : m/s^2.
    bounds_margin : m, the C-space bounds' margin beyond the bowl and the object.
    resolution : m, the motion-checking step (null: a quarter of the thinnest feature).
    collision : the backend (null: ``sdf``, the exact test).
    """

    name: str = "bowl"
    frame_set: str = "start"
    clearance: float = 1e-5
    max_lift: float = 0.01
    g: float = 9.81
    bounds_margin: float = problem_field(0.02)
    resolution: float | None = problem_field(None)


@dataclass
class BowlScenario(BowlParams):
    """Four objects in three bowls; see the module docstring.

    Attributes
    ----------
    bowls : a subset of ``S``, ``M``, ``L``.
    objects : a subset of ``tennis_ball``, ``tape_roll``, ``glue_stick``, ``banana``.
    """

    bowls: list[str] = field(default_factory=lambda: list(BOWLS))
    objects: list[str] = field(default_factory=lambda: list(OBJECTS))


# ----------------------------------------------------------------------------- checks


def _positive(cfg: Any, *names: str) -> None:
    for n in names:
        v = getattr(cfg, n)
        if isinstance(v, bool) or not (isinstance(v, int | float) and math.isfinite(v)
                                       and v > 0):
            raise InvalidConfig(f"scenario.{n}", v, "a positive number (m, m/s^2)")


def check_params(cfg: BowlParams) -> None:
    """Validate the shared fields (raises :class:`InvalidConfig` naming the field)."""
    if cfg.frame_set not in FRAME_SETS:
        raise InvalidConfig("scenario.frame_set", cfg.frame_set, f"one of {list(FRAME_SETS)}")
    _positive(cfg, "clearance", "max_lift", "g", "bounds_margin")
    if cfg.resolution is not None:
        _positive(cfg, "resolution")


def _subset(field_name: str, values: list[str], valid: tuple[str, ...]) -> None:
    if not values or len(set(values)) != len(values) or any(v not in valid for v in values):
        raise InvalidConfig(f"scenario.{field_name}", values,
                            f"a non-empty list of distinct names from {list(valid)}")


def check(cfg: BowlScenario) -> None:
    """Validate the config (raises :class:`InvalidConfig` naming the field)."""
    check_params(cfg)
    _subset("bowls", cfg.bowls, BOWLS)
    _subset("objects", cfg.objects, OBJECTS)


# ----------------------------------------------------------------------------- frames


def freed_frame(cfg: BowlParams, obj: str, bowl: str, index: int, label: str) -> Frame:
    """The frame of ``obj`` in ``bowl`` without its escape: its start pose (set by
    ``cfg.frame_set``) freed in the exact geometry, the freeing (and the settling) as
    params (see the module docstring). A pose that no lift or translation up to
    ``cfg.max_lift`` frees raises :class:`InvalidConfig` naming ``scenario.max_lift``."""
    from sfx.bowls import facts as bowl_facts
    from sfx.bowls.geometry import bowl_collision, free_pose
    from sfx.bowls.objects import make_object

    f = bowl_facts.load()
    item = make_object(obj, f)
    test = bowl_collision(f.bowls[bowl], item)
    start = f.poses[(obj, bowl)].pose7()
    params: dict[str, float] = {"sim_distance": f.poses[(obj, bowl)].min_distance}
    if cfg.frame_set == "settled":
        from sfx.bowls.settle import settle
        from sfx.bowls.sim import SimConfig

        start, rec = settle(obj, bowl, None, SimConfig(gravity=float(cfg.g)))
        params.update(settle_time_s=rec.time_s, settle_moved=rec.moved,
                      settle_turned=rec.turned, settled=float(rec.settled))
    where = f"the {cfg.frame_set} pose of {obj} in bowl {bowl}"
    try:
        freed, lift, shift = free_pose(test, start, cfg.clearance, cfg.max_lift)
    except InvalidConfig:
        raise InvalidConfig("scenario.max_lift", cfg.max_lift,
                            f"a lift or translation that frees {where} (none up to "
                            f"{cfg.max_lift} m does)") from None
    lo, _ = test.clearance(start[None])[0]
    params.update(free_lift=lift if math.isfinite(lift) else math.nan,
                  free_by_translation=float(not math.isfinite(lift)),
                  free_shift_x=float(shift[0]), free_shift_y=float(shift[1]),
                  free_shift_z=float(shift[2]), start_distance=float(lo))
    if test.in_collision(freed[None])[0]:  # cannot happen: free_pose clears it
        raise StartInCollision(freed.tolist(), f"{where} after freeing (scenario.clearance)")
    return Frame(index, label, freed, {}, params)


def with_escape(cfg: BowlParams, frame: Frame, obj: str, bowl: str) -> Frame:
    """``frame`` with its scripted escape designed (:func:`sfx.bowls.escapes.design`):
    params ``escape_*`` and the path ``escape``."""
    scene = build_point(cfg, frame, obj, bowl, design=True)
    try:
        params = {**frame.params, **scene.info["escape_params"]}
        path = scene.info["escape_path"]
    finally:
        scene.close()
    return Frame(frame.index, frame.label, frame.object, {}, params,
                 {} if path is None else {"escape": path})


def point_frame(cfg: BowlParams, obj: str, bowl: str, index: int, label: str) -> Frame:
    """The frame of ``obj`` in ``bowl``: :func:`freed_frame` with :func:`with_escape`."""
    return with_escape(cfg, freed_frame(cfg, obj, bowl, index, label), obj, bowl)


def make_frames(cfg: BowlScenario) -> FrameSet:
    """Every bowl x object, bowls outer (see the module docstring); every pose is freed
    (and refused if it cannot be) before any escape is designed."""
    check(cfg)
    points = [(b, o) for b in cfg.bowls for o in cfg.objects]
    freed = [freed_frame(cfg, o, b, i, f"{b}/{o}") for i, (b, o) in enumerate(points)]
    frames = [with_escape(cfg, fr, o, b) for fr, (b, o) in zip(freed, points, strict=True)]
    return FrameSet("bowl", frames, frame_meta(cfg, "bowl"),
                    coords=list(RigidBody.coordinate_names))


def frame_meta(cfg: BowlParams, name: str) -> dict[str, Any]:
    how = {"start": "the authors' start poses (main.py / 10), freed by the least lift (or "
                    "the shortest translation: param free_by_translation) that clears the "
                    "exact geometry by scenario.clearance",
           "settled": "the authors' start poses settled by pybullet (sfx.bowls.settle, "
                      "SimConfig defaults), then freed like the start poses"}[cfg.frame_set]
    from sfx.collision.bodies import pb

    return {"how": how, "generator": f"sfx.scenarios.{name}.make_frames",
            "escapes": "scripted escapes designed by sfx.bowls.escapes.design (params "
                       "escape_*; escape_J: certified cost, J)",
            "pybullet": int(pb.getAPIVersion())}


# ----------------------------------------------------------------------------- scenes


def build_point(cfg: BowlParams, frame: Frame, obj: str, bowl: str,
                design: bool = False) -> Scene:
    """The scene of ``obj`` at the frame's pose in ``bowl`` (see the module docstring);
    the problem offers the frame's scripted escape (path ``escape``) as its first seed
    path (``EscapeProblem.seed_paths``, :mod:`sfx.seeds`).

    ``design``: design the scripted escape (:func:`sfx.bowls.escapes.design`; its params
    and path go to ``info["escape_params"]``, ``info["escape_path"]``) instead."""
    from sfx.bowls import escapes as esc
    from sfx.bowls import facts as bowl_facts
    from sfx.bowls.geometry import bowl_world, problem_bounds
    from sfx.bowls.objects import make_object
    from sfx.collision.sdf import contains_points, piece_rows
    from sfx.problem import EscapeProblem, default_resolution
    from sfx.scenarios.base import collision_of

    f = bowl_facts.load()
    b = f.bowls[bowl]
    item = make_object(obj, f)
    world = bowl_world(b)
    model = item.model(cfg.g)
    collision = collision_of(cfg, model, world, "sdf")
    low, high, goal = problem_bounds(b, model.reach, cfg.bounds_margin)
    res = cfg.resolution or default_resolution(collision.min_feature)

    def problem_of(seeds: tuple[np.ndarray, ...]) -> EscapeProblem:
        return EscapeProblem(model=model, collision=collision, low=low, high=high,
                             start=np.asarray(frame.object, float), goal=goal, resolution=res,
                             name=f"{bowl}/{obj}", require_goal_below=0.0, seed_paths=seeds)

    problem = problem_of(())
    mg = item.mass * cfg.g
    z0 = float(frame.object[2])
    info: dict[str, Any] = {"bowl": bowl, "object": obj, "mass": item.mass,
                            "crest": b.crest[1], "z_start": z0}
    gap = item.dims.get("gap_azimuth_deg") if obj.startswith("torus") else None
    if design:
        d = esc.design(problem, b, torus_gap_deg=gap)
        path = d.path
        info["escape_params"] = {**d.params, "escape_J": d.cost,
                                 "escape_tried": float(d.tried),
                                 "escape_certified": float(d.certified)}
        info["escape_path"] = path
        if gap is None:
            info["escape_params"]["lift_out_J"] = esc.lift_out(problem, b, item.pieces)[0]
    else:
        path = frame.paths.get("escape")
    info["scripted"] = float(frame.params.get("escape_J", math.inf)) if not design else d.cost
    if path is not None:
        problem = problem_of((np.asarray(path, float),))
    if contains_points(np.zeros((1, 3)), piece_rows(item.pieces))[0]:
        info["lower_bound"] = mg * max(b.crest[1] - z0, 0.0)
    if gap is None:
        info["lift_out"] = float((info.get("escape_params") or frame.params).get(
            "lift_out_J", math.inf))
    scene = Scene(problem=problem, world=world, frame=frame, energy_scale=mg / 10.0,
                  unit="dm", info=info,
                  camera=Camera(target=(0.0, 0.0, 0.09), distance=0.36, yaw=35.0,
                                pitch=-28.0))  # the bowl and the handle above it
    if obj == "tennis_ball":
        scene.reference = mg * (b.crest[1] + item.dims["radius"] - z0)
        scene.reference_note = ("exact: the ball's centre must pass over the level crest: "
                                "m g (z_crest + R - z_start)")
    else:
        scene.reference_note = "none; info: lower_bound (if any), lift_out, scripted"
    return scene


def label_point(label: str, cfg: BowlScenario) -> tuple[str, str]:
    """``(object, bowl)`` of a frame label ``<bowl>/<object>``."""
    size, _, obj = label.partition("/")
    if size not in cfg.bowls or obj not in cfg.objects:
        raise InvalidConfig("frame", label, f"<bowl>/<object>, bowl in {cfg.bowls}, "
                                            f"object in {cfg.objects}")
    return obj, size


def build(cfg: BowlScenario, frame: Frame) -> Scene:
    """The scene of one frame (label ``<bowl>/<object>``)."""
    check(cfg)
    obj, size = label_point(frame.label, cfg)
    return build_point(cfg, frame, obj, size)


SPEC = ScenarioSpec(
    name="bowl", schema=BowlScenario, make_frames=make_frames, build=build,
    description="tennis ball, tape roll, glue stick, banana in the printed bowls S/M/L "
                "with the handle (fig-phys ii); e / (m g) in dm", collision="sdf")
