"""Measured facts of the paper's physical experiment, as typed records.

The numbers come from ``data/recorded/physical_experiment_geometry.csv``: measured from the
paper authors' public meshes of the 3D-printed bowls and objects (numbers only; see
``data/README.md``). Conventions of that file, kept here:

- metres, kilograms, radians; the bowl frame has its axis on ``z`` through ``x = y = 0``
  and ``z = 0`` at the bowl's lowest outer point ("above bottom");
- start poses are ``[x, y, z, roll, pitch, yaw]`` of the object's mesh origin (its centre
  of mass), angles as passed to pybullet's ``getQuaternionFromEuler``
  (R = Rz(yaw) Ry(pitch) Rx(roll), fixed axes);
- bowls S and L are known from the printed models (exact surfaces of revolution, level
  rim); bowl M only from the decimated simulation mesh (azimuth-mean profile).

Nothing here builds geometry; :mod:`sfx.bowls.geometry` and :mod:`sfx.bowls.objects` do.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from sfx.errors import InvalidData
from sfx.paths import data_dir

FACTS_FILE = data_dir() / "recorded" / "physical_experiment_geometry.csv"
BOWLS = ("S", "M", "L")
OBJECTS = ("tennis_ball", "tape_roll", "glue_stick", "banana")
TORI = ("torus_45", "torus_60", "torus_90", "torus_120")

# Handle of every bowl, from the simulation meshes (the facts' ``handle_sim`` row; the
# printed S and L differ above the plate: a knob / a separate block, see the CSV note).
PLATE_SIZE = (0.010, 0.020)
"""Handle plate, x and y extent (m); it stands on the inner floor at the bowl's axis."""
PLATE_TOP = {"S": 0.0983, "M": 0.0991, "L": 0.1015}
"""Top of the plate above the bowl's bottom (m)."""
BLOCKS_BASE = {"S": 0.080, "M": 0.081, "L": 0.083}
"""Bottom of the blocks above the plate (m)."""
BLOCKS = ((0.039, 0.020, 0.018), (0.060, 0.020, 0.018), (0.060, 0.020, 0.018),
          (0.200, 0.034, 0.074))
"""Blocks stacked from ``BLOCKS_BASE`` upwards, x, y, z extent (m): three blocks (the
second tapered in the mesh, modelled as its bounding box) and the gripper on top
(top at 0.209 / 0.210 / 0.212 m for S / M / L)."""


@dataclass(frozen=True)
class BowlFacts:
    """One bowl's measured shell.

    Attributes
    ----------
    name : ``S``, ``M`` or ``L``.
    source : ``printed`` (exact surface of revolution) or ``sim`` (mesh azimuth mean).
    inner : (n, 2) inner surface ``(r, z)``, from the axis to the rim crest (m).
    outer : (m, 2) outer surface ``(r, z)``, from the axis to the widest point (m).
    crest : ``(r, z)`` of the rim's highest point (m).
    wall_thickness, floor_thickness : m.
    rim_low, rim_high : lowest and highest crest height over azimuths (m): equal to the
        crest for printed bowls (level rim), the decimated mesh's spread for ``sim``.
    """

    name: str
    source: str
    inner: np.ndarray
    outer: np.ndarray
    crest: tuple[float, float]
    wall_thickness: float
    floor_thickness: float
    rim_low: float
    rim_high: float

    @property
    def floor(self) -> float:
        """Height of the inner floor's lowest point (m)."""
        return float(self.inner[:, 1].min())

    @property
    def widest(self) -> tuple[float, float]:
        """``(r, z)`` of the outer surface's widest point (m)."""
        return float(self.outer[-1, 0]), float(self.outer[-1, 1])


@dataclass(frozen=True)
class ObjectFacts:
    """An object's measured dimensions (m) and mass (kg); ``dims`` by name."""

    name: str
    mass: float
    dims: dict[str, float]


@dataclass(frozen=True)
class TorusFacts:
    """A cut torus: centre-circle and tube radius (m), the modelled gap (deg) and its
    azimuth about the torus centre in the mesh frame (deg), the distance from the mesh
    origin (centroid) to the torus centre, toward the gap (m), and the mass (kg)."""

    name: str
    centre_radius: float
    tube_radius: float
    cut_deg: float
    gap_azimuth_deg: float
    origin_offset: float
    mass: float


@dataclass(frozen=True)
class StartPose:
    """The authors' start pose of an object in a bowl (``main.py`` divided by 10).

    ``xyz`` (m) and ``rpy`` (rad, pybullet Euler) of the object's centre of mass in the
    bowl frame; ``min_distance`` the signed distance the facts report at that pose against
    the simulation mesh (m; negative: penetration).
    """

    obj: str
    bowl: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    min_distance: float

    def pose7(self) -> np.ndarray:
        """``[x, y, z, qx, qy, qz, qw]`` with pybullet's Euler convention."""
        r, p, y = (0.5 * a for a in self.rpy)
        cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                                  math.cos(y), math.sin(y))
        q = (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
             cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)
        return np.array([*self.xyz, *q])


@dataclass(frozen=True)
class Facts:
    """Everything measured: bowls by name, objects, tori and start poses by (object, bowl)."""

    bowls: dict[str, BowlFacts]
    sim_bowls: dict[str, BowlFacts]
    objects: dict[str, ObjectFacts]
    tori: dict[str, TorusFacts]
    poses: dict[tuple[str, str], StartPose]
    path: str


_NUMBER = r"-?\d+(?:\.\d+)?"


def _rows(path: Path) -> list[dict[str, str]]:
    try:
        with path.open(newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as err:
        raise InvalidData(str(path), "-", "-", str(err), "a readable CSV file") from None
    want = {"part", "quantity", "r_m", "z_m", "value", "unit", "note"}
    if not rows or not want <= set(rows[0]):
        raise InvalidData(str(path), "header", 1, list(rows[0]) if rows else "empty",
                          f"columns {', '.join(sorted(want))}")
    return rows


def _float(path: Path, i: int, row: dict[str, str], col: str) -> float:
    try:
        v = float(row[col])
    except (TypeError, ValueError):
        raise InvalidData(str(path), col, i + 2, row[col], "a number") from None
    if not math.isfinite(v):
        raise InvalidData(str(path), col, i + 2, row[col], "a finite number")
    return v


@cache
def load(path: str | None = None) -> Facts:
    """Read the facts file (default: the repository's recorded copy)."""
    p = Path(path) if path is not None else FACTS_FILE
    rows = _rows(p)
    by: dict[tuple[str, str], list[tuple[int, dict[str, str]]]] = {}
    for i, row in enumerate(rows):
        by.setdefault((row["part"], row["quantity"]), []).append((i, row))

    def one(part: str, quantity: str, col: str = "value") -> float:
        hits = by.get((part, quantity))
        if not hits:
            raise InvalidData(str(p), "part/quantity", "-", f"{part}/{quantity}", "present")
        i, row = hits[0]
        return _float(p, i, row, col)

    def profile(part: str, quantity: str) -> np.ndarray:
        hits = by.get((part, quantity), [])
        if len(hits) < 3:
            raise InvalidData(str(p), "part/quantity", "-", f"{part}/{quantity}",
                              ">= 3 profile rows")
        prof = np.array([(_float(p, i, r, "r_m"), _float(p, i, r, "z_m")) for i, r in hits])
        if np.any(np.diff(prof[:, 0]) <= 0):
            raise InvalidData(str(p), "r_m", hits[0][0] + 2, prof[:, 0].tolist(),
                              f"radii increasing along {part}/{quantity}")
        return prof

    def bowl(name: str, source: str) -> BowlFacts:
        part = f"bowl_{name}"
        inner = profile(part, f"inner_profile_{source}")
        crest = (one(part, f"rim_crest_{source}", "r_m"), one(part, f"rim_crest_{source}", "z_m"))
        low = high = crest[1]
        if source == "sim":
            low = one(part, "rim_crest_lowest_sim", "z_m")
            high = one(part, "rim_crest_highest_sim", "z_m")
        return BowlFacts(name=name, source=source, inner=inner,
                         outer=profile(part, f"outer_profile_{source}"), crest=crest,
                         wall_thickness=one(part, f"wall_thickness_{source}"),
                         floor_thickness=float(inner[0, 1] - profile(
                             part, f"outer_profile_{source}")[0, 1]),
                         rim_low=low, rim_high=high)

    bowls = {b: bowl(b, "printed" if (f"bowl_{b}", "inner_profile_printed") in by else "sim")
             for b in BOWLS}
    sim_bowls = {b: bowl(b, "sim") for b in BOWLS}
    objects = {
        "tennis_ball": ObjectFacts("tennis_ball", one("tennis_ball", "mass"),
                                   {"radius": one("tennis_ball", "radius")}),
        "tape_roll": ObjectFacts("tape_roll", one("tape_roll", "mass"),
                                 {"radius": one("tape_roll", "outer_radius"),
                                  "width": one("tape_roll", "width")}),
        "glue_stick": ObjectFacts("glue_stick", one("glue_stick", "mass"),
                                  {"radius": one("glue_stick", "radius"),
                                   "length": one("glue_stick", "length")}),
    }
    i, row = by[("banana", "cross_section")][0]
    sec = re.findall(_NUMBER, row["value"])
    if len(sec) != 2:
        raise InvalidData(str(p), "value", i + 2, row["value"], "'<width> x <thickness>'")
    objects["banana"] = ObjectFacts("banana", one("banana", "mass"), {
        "length": one("banana", "length_tip_to_tip"),
        "bend_radius": one("banana", "centreline_radius_of_curvature"),
        "width": float(sec[0]), "thickness": float(sec[1])})
    tori = {}
    for t in TORI:
        i, row = by[(t, "cut_angle_modelled")][0]
        az = re.search(r"azimuth (" + _NUMBER + r") deg", row["note"])
        if az is None:
            raise InvalidData(str(p), "note", i + 2, row["note"], "'... azimuth <deg> deg ...'")
        tori[t] = TorusFacts(t, one(t, "centre_circle_radius"), one(t, "tube_radius"),
                             one(t, "cut_angle_modelled"), float(az.group(1)),
                             one(t, "mesh_origin_offset"), one(t, "mass"))
    poses = {}
    for (part, quantity), hits in by.items():
        if not quantity.startswith("start_pose_"):
            continue
        i, row = hits[0]
        nums = {k: float(v) for k, v in re.findall(r"\b([xyz])=(" + _NUMBER + ")", row["value"])}
        ang = re.search(r"= (" + _NUMBER + ")," + "(" + _NUMBER + ")," + "(" + _NUMBER + ") rad",
                        row["value"])
        dist = re.search(r"min signed distance (" + _NUMBER + ") m", row["note"])
        if len(nums) != 3 or ang is None or dist is None:
            raise InvalidData(str(p), "value", i + 2, row["value"],
                              "'x=.. y=.. z=.. m; roll,pitch,yaw = r,p,y rad' and a min "
                              "signed distance in the note")
        bowl_name = quantity.removeprefix("start_pose_")
        poses[(part, bowl_name)] = StartPose(part, bowl_name, (nums["x"], nums["y"], nums["z"]),
                                             tuple(float(a) for a in ang.groups()),
                                             float(dist.group(1)))
    return Facts(bowls, sim_bowls, objects, tori, poses, str(p))
