"""Tori with a sector cut away, resting in bowl S (figure ``fig-phys`` iii): e / (m g) in dm.

The bowls, the flange, the simulation and the problem are those of
:mod:`sfx.scenarios.bowl` (shared builder, same config fields); here the object is a solid
torus of centre-circle radius ``torus_radius`` = 4.2 cm and tube radius ``tube_radius`` =
1.05 cm (outer diameter 10.5 cm, 2.1 cm thick) with a sector of ``cut`` degrees (45, 60,
90, 120) cut away, centred on the torus' +x axis. Its mass is proportional to the
remaining arc: ``mass_45`` = 38 g at 45 degrees, 29 g at 120.

Geometry (16 primitives, the most one simulated pybullet body keeps): the cut faces are
flat, as on the printed objects: at each end a cylinder of the tube radius and of length
one tube radius, its axis the torus' tangent at the cut and its outer face in the cut
plane; between them ``n_segments`` = 14 capsules whose end spheres sit on the cylinders'
inner face centres (so no sphere pokes into the cut) and whose inner vertices lie on the
centre circle (chord sag < 0.8 mm). The straight end pieces stand out of the true torus
by at most sqrt((R + r)^2 + r^2) - (R + r) = 1.0 mm at their inner faces. The model's
origin is its centre of mass (on the -x axis, 6-18 mm from the torus centre, computed on
a 1 mm grid and checked against the sector centroid (R + r^2 / (4 R)) sin(a/2) / (a/2) of
a solid torus sector of angle a in the tests).

Frames: one per cut (labels ``cut45``, ``cut60``, ``cut90``, ``cut120``), the torus
dropped flat (tilted by ``drop_tilt_deg``, seeded heading) into bowl ``bowl`` and settled
by simulation, lifted free of the planning geometry. No reference: the escape passes the
rim through the cut, a narrow passage whose width sets how fast planners converge (the
anytime trace of each run records the convergence); the centre of mass lies in the hole,
so there is no simple lower bound either. ``info["pure_lift"]`` is the certified upper
bound of the straight lift over the rim's crest (see :mod:`sfx.scenarios.bowl`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sfx.errors import InvalidConfig
from sfx.frames import Frame, FrameSet
from sfx.geometry import Cylinder, Pose, Shape, capsule_chain, quat_from_z_to
from sfx.objects import RigidBody
from sfx.scenarios.base import ScenarioSpec, Scene
from sfx.scenarios.bowl import (
    IDENTITY7,
    BowlParams,
    Item,
    bowl_index,
    check_params,
    check_positive,
    make_item,
    make_scene,
    pybullet_version,
    settle,
)


@dataclass
class ToriScenario(BowlParams):
    """Cut tori in one bowl; see the module docstring.

    Attributes
    ----------
    bowl : the bowl (one of ``bowls``). cuts_deg : the cut-away sectors, degrees.
    torus_radius, tube_radius : m. mass_45 : kg at a 45 degree cut (mass is proportional
    to the remaining arc). n_segments : capsules along the remaining arc (<= 14).
    """

    name: str = "tori"
    bowl: str = "S"
    cuts_deg: list[float] = field(default_factory=lambda: [45.0, 60.0, 90.0, 120.0])
    torus_radius: float = 0.042
    tube_radius: float = 0.0105
    mass_45: float = 0.038
    n_segments: int = 14


def check(cfg: ToriScenario) -> None:
    """Validate the config (raises :class:`InvalidConfig` naming the field)."""
    check_params(cfg)
    bowl_index(cfg, cfg.bowl, "scenario.bowl")
    check_positive(cfg, "torus_radius", "tube_radius", "mass_45")
    if not cfg.tube_radius < cfg.torus_radius:
        raise InvalidConfig("scenario.tube_radius", cfg.tube_radius,
                            f"< torus_radius = {cfg.torus_radius} m")
    if not (isinstance(cfg.n_segments, int) and 2 <= cfg.n_segments <= 14):
        raise InvalidConfig("scenario.n_segments", cfg.n_segments, "an integer in 2..14")
    if not cfg.cuts_deg or len(set(cfg.cuts_deg)) != len(cfg.cuts_deg):
        raise InvalidConfig("scenario.cuts_deg", cfg.cuts_deg, "a non-empty list of distinct angles")
    for i, c in enumerate(cfg.cuts_deg):
        if not 0.0 < c < 300.0:
            raise InvalidConfig(f"scenario.cuts_deg[{i}]", c, "an angle in (0, 300) degrees")


def torus_mass(cfg: ToriScenario, cut_deg: float) -> float:
    """Mass (kg), proportional to the remaining arc, ``mass_45`` at a 45 degree cut."""
    return cfg.mass_45 * (360.0 - cut_deg) / 315.0


def cut_torus_shapes(radius: float, tube: float, cut_deg: float, n_segments: int) -> list[Shape]:
    """A torus (axis z, centre at the origin) with ``cut_deg`` cut away around +x.

    Flat cut faces: two end cylinders plus a capsule chain (see the module docstring).
    """
    half = 0.5 * math.radians(cut_deg)
    ends = []
    for phi, sign in ((half, 1.0), (2 * math.pi - half, -1.0)):
        p = radius * np.array([math.cos(phi), math.sin(phi), 0.0])
        tangent = sign * np.array([-math.sin(phi), math.cos(phi), 0.0])  # into the body
        ends.append((p, tangent))
    shapes: list[Shape] = [
        Cylinder(tube, tube, pose=Pose(tuple(p + 0.5 * tube * d), quat_from_z_to(d)))
        for p, d in ends
    ]
    delta = math.atan2(tube, radius)
    a = np.linspace(half + delta, 2 * math.pi - half - delta, n_segments + 1)[1:-1]
    inner = np.stack([radius * np.cos(a), radius * np.sin(a), np.zeros_like(a)], 1)
    (p0, d0), (p1, d1) = ends
    pts = np.vstack([p0 + tube * d0, inner, p1 + tube * d1])
    return shapes + capsule_chain(pts, tube)


def torus_item(cfg: ToriScenario, cut_deg: float) -> Item:
    """The cut torus as an :class:`Item` about its centre of mass."""
    shapes = cut_torus_shapes(cfg.torus_radius, cfg.tube_radius, cut_deg, cfg.n_segments)
    return make_item(f"torus_cut_{cut_deg:g}", shapes, torus_mass(cfg, cut_deg))


def label_of(cut_deg: float) -> str:
    return f"cut{cut_deg:g}"


def make_frame(cfg: ToriScenario, cut_deg: float, index: int = 0) -> Frame:
    """The frame of the torus with ``cut_deg`` cut away, settled in bowl ``cfg.bowl``."""
    key = (int(cfg.seed), 100 + bowl_index(cfg, cfg.bowl), int(round(cut_deg * 1000)))
    rng = np.random.default_rng(key)
    pose, params = settle(cfg, cfg.bowl, torus_item(cfg, cut_deg), rng)
    obstacles = {"bowl": IDENTITY7.copy(), "flange": IDENTITY7.copy()}
    return Frame(index, label_of(cut_deg), pose, obstacles, dict(params, cut_deg=cut_deg))


def make_frames(cfg: ToriScenario) -> FrameSet:
    """One frame per cut, in the order of ``cuts_deg``."""
    check(cfg)
    frames = [make_frame(cfg, float(c), i) for i, c in enumerate(cfg.cuts_deg)]
    meta = {"how": f"pybullet forward simulation: each cut torus dropped flat into bowl "
                   f"{cfg.bowl} and settled; lifted free of the planning geometry (param lift)",
            "generator": "sfx.scenarios.tori.make_frames", "seed": cfg.seed,
            "pybullet": pybullet_version()}
    return FrameSet("tori", frames, meta, coords=list(RigidBody.coordinate_names))


def build(cfg: ToriScenario, frame: Frame) -> Scene:
    """The scene of one cut torus (no reference: see the module docstring)."""
    check(cfg)
    cut = frame.params.get("cut_deg")
    if cut is None or label_of(cut) != frame.label:
        raise InvalidConfig("frame", frame.label, f"a label of {[label_of(c) for c in cfg.cuts_deg]}")
    scene = make_scene(cfg, cfg.bowl, torus_item(cfg, float(cut)), frame, "tori")
    scene.reference_note = ("none: the torus escapes through a narrow passage (the rim through "
                            "its cut); its centre of mass lies in the hole (no simple bound)")
    scene.info["cut_deg"] = float(cut)
    return scene


SPEC = ScenarioSpec(
    name="tori", schema=ToriScenario, make_frames=make_frames, build=build,
    description="tori with a 45/60/90/120 degree sector cut away, resting in bowl S "
                "(fig-phys iii); e / (m g) in dm",
)
