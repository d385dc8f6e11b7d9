"""The cut tori of the physical experiment in bowl S (figure ``fig-phys`` iii): e / (m g)
in dm.

Each torus (:mod:`sfx.bowls.objects`: centre-circle radius 42.1 mm, tube radius 10.5 mm,
flat cut faces, the gap as modelled: 44.7 / 60.4 / 89.65 / 119.3 deg; 38 / 36 / 33 /
29 g) lies in bowl S (:mod:`sfx.scenarios.bowl`: the measured shell with the handle)
*encircling the handle plate*: the authors' start pose has the ring level, its centre on
the bowl axis, the tube on the wall. It can only escape by passing the 10 x 20 mm plate
through its cut, then over the rim; the blocks and the gripper above the plate stop a
straight lift over the post, so
there is no lift-out bound, and its centre of mass lies in the hole, so there is no
centre-of-mass bound either. Its scripted escape (:func:`sfx.bowls.escapes.torus_path`:
turned so that the gap faces the exit's opposite, tilted, slid out) is the certified
bound that seeds the planners.

Every cut is wider than the plate's diagonal (22.4 mm) where the plate meets it (the chord
at the tube's inner edge: 24.1 / 31.8 / 44.6 / 54.6 mm), so the cut does not narrow the
quasi-static escape: the ring can be lifted level until its tube clears the crest and slid
out over the rim through the cut, a rise of z_crest + a - z_start that is nearly the same
for every cut (0.255-0.257 dm; :func:`sfx.studies.experiment.bounds`, ``level_lift_dm``).
sfx's certified paths peak there with the ring level; the lowest value measured (compiled
roadmap, 90 s per run, 2 seeds per cut) lies within 0.1 % of that rise. The paper's values
(0.28-0.33 dm) lie above these certified bounds: the narrower the cut, the longer a planner
without a seed needs to find the passage (``reports/physical/tori-convergence``).

Frames: ``cut45``, ``cut60``, ``cut90``, ``cut120`` (the nominal cuts), from the start or
settled frame set exactly as the bowl scenario's (same fields, same params).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.objects import RigidBody
from sfx.scenarios.base import ScenarioSpec, Scene
from sfx.scenarios.bowl import (
    BowlParams,
    build_point,
    check_params,
    frame_meta,
    freed_frame,
    with_escape,
)

CUTS = (45, 60, 90, 120)
"""The nominal cuts (deg); the objects are ``torus_<cut>``, the labels ``cut<cut>``."""


@dataclass
class ToriScenario(BowlParams):
    """Cut tori in bowl S; see the module docstring.

    Attributes
    ----------
    cuts : a subset of 45, 60, 90, 120 (deg, the nominal cuts).
    """

    name: str = "tori"
    cuts: list[int] = field(default_factory=lambda: list(CUTS))


def check(cfg: ToriScenario) -> None:
    """Validate the config (raises :class:`InvalidConfig` naming the field)."""
    check_params(cfg)
    if (not cfg.cuts or len(set(cfg.cuts)) != len(cfg.cuts)
            or any(c not in CUTS for c in cfg.cuts)):
        raise InvalidConfig("scenario.cuts", cfg.cuts,
                            f"a non-empty list of distinct cuts from {list(CUTS)} (deg)")


def label_of(cut: int) -> str:
    return f"cut{cut}"


def make_frames(cfg: ToriScenario) -> FrameSet:
    """One frame per cut, in the order of ``cuts``."""
    check(cfg)
    freed = [freed_frame(cfg, f"torus_{c}", "S", i, label_of(c))
             for i, c in enumerate(cfg.cuts)]
    frames = [with_escape(cfg, fr, f"torus_{c}", "S")
              for fr, c in zip(freed, cfg.cuts, strict=True)]
    return FrameSet("tori", frames, frame_meta(cfg, "tori"),
                    coords=list(RigidBody.coordinate_names))


def build(cfg: ToriScenario, frame: Frame) -> Scene:
    """The scene of one cut torus (no reference: see the module docstring)."""
    check(cfg)
    cuts = {label_of(c): c for c in cfg.cuts}
    if frame.label not in cuts:
        raise InvalidConfig("frame", frame.label, f"a label of {list(cuts)}")
    scene = build_point(cfg, frame, f"torus_{cuts[frame.label]}", "S")
    scene.reference_note = ("none: the torus must pass the plate through its cut; no lift-out "
                            "(the blocks above the post), no centre-of-mass bound (it lies in "
                            "the hole); info: scripted")
    scene.info["cut_deg"] = float(cuts[frame.label])
    return scene


SPEC = ScenarioSpec(
    name="tori", schema=ToriScenario, make_frames=make_frames, build=build,
    description="tori with a 45/60/90/120 degree cut encircling the handle plate of bowl S "
                "(fig-phys iii); e / (m g) in dm", collision="sdf")
