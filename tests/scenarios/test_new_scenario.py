"""Worked example: a new scenario is a module and a YAML, discovered without a registry line.

The test writes both into a copy of the package (the repository is not touched), then in a
fresh interpreter composes ``scenario=cup``, builds a frame and certifies an escape.
"""

import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

MODULE = '''
"""A ball resting on the floor of an open box (the toy cage, as a scenario)."""

from dataclasses import dataclass

import numpy as np

from sfx.frames import Frame, FrameSet
from sfx.geometry import Box, Pose, Sphere
from sfx.objects import RigidBody
from sfx.problem import EscapeProblem, GoalRegion, default_resolution
from sfx.scenarios.base import ScenarioConfig, ScenarioSpec, Scene, collision_of, problem_field


@dataclass
class CupScenario(ScenarioConfig):
    """radius, wall (height), half_width, thickness: m; mass: kg; g: m/s^2."""

    name: str = "cup"
    radius: float = 0.03
    wall: float = 0.1
    half_width: float = 0.15
    thickness: float = 0.02
    mass: float = 1.0
    g: float = problem_field(1.0)


def frames(cfg):
    z0 = cfg.radius + 1e-3
    return FrameSet("cup", [Frame(0, "rest", np.array([0, 0, z0, 0, 0, 0, 1.0]))])


def build(cfg, frame):
    from sfx.collision.world import CollisionWorld

    t, w = 0.5 * cfg.thickness, cfg.half_width
    shapes = [Box((w + t, w + t, t), pose=Pose((0, 0, -t)))]
    for sx, sy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        he = (t, w + t, 0.5 * cfg.wall) if sx else (w + t, t, 0.5 * cfg.wall)
        shapes.append(Box(he, pose=Pose((sx * w, sy * w, 0.5 * cfg.wall))))
    world = CollisionWorld()
    world.add_obstacle(shapes, name="cup")
    model = RigidBody(shapes=(Sphere(cfg.radius),), mass=cfg.mass, g=cfg.g)
    problem = EscapeProblem(
        model=model, collision=collision_of(cfg, model, world),
        low=np.array([-0.4, -0.4, -0.5]), high=np.array([0.4, 0.4, 0.4]), start=frame.object,
        goal=GoalRegion(low=(-0.1, -0.1, -0.48), high=(0.1, 0.1, -0.38)),
        resolution=default_resolution(min(cfg.thickness, 2 * cfg.radius)), name="cup")
    e = cfg.mass * cfg.g * (cfg.wall + cfg.radius - frame.object[2])
    return Scene(problem, world, frame, reference=e, reference_note="exact: over the wall")


SPEC = ScenarioSpec(name="cup", schema=CupScenario, make_frames=frames, build=build,
                    stored=False, description="a ball in an open box")
'''

YAML = """\
# A ball in an open box: sfx/scenarios/cup.py
defaults:
  - cup_schema
  - _self_
name: cup
"""

SCRIPT = """
import sys
from sfx.config import compose
from sfx.estimators import Budget, estimate
from sfx.scenarios import SPECS, load_scene
assert "cup" in SPECS, sorted(SPECS)
cfg = compose(["scenario=cup", "scenario.wall=0.12"])
with load_scene(cfg.scenario, "rest") as scene:
    r = estimate("optimal", scene.problem, budget=Budget(time_s=30, iterations=1500), seed=0)
    print(type(scene.problem.collision).__name__, scene.reference, r.escape_energy, r.certified)
"""


def test_a_scenario_is_a_module_and_a_yaml(tmp_path):
    shutil.copytree(ROOT / "sfx", tmp_path / "sfx", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "conf", tmp_path / "conf")
    shutil.copytree(ROOT / "data", tmp_path / "data", dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("*.csv", "*.json", "*.parquet"))
    (tmp_path / "sfx" / "scenarios" / "cup.py").write_text(textwrap.dedent(MODULE))
    (tmp_path / "conf" / "scenario" / "cup.yaml").write_text(YAML)
    out = subprocess.run([sys.executable, "-c", SCRIPT], cwd=tmp_path, capture_output=True,
                         text=True, timeout=300, env={"PYTHONPATH": str(tmp_path),
                                                      "PATH": "/usr/bin:/bin"})
    assert out.returncode == 0, out.stderr[-3000:]
    backend, ref, energy, certified = out.stdout.split()[-4:]
    assert backend == "PrimitiveRigidCollision"  # auto: exact kernels for a sphere in boxes
    assert certified == "True"
    assert float(ref) == __import__("pytest").approx(0.12 + 0.03 - 0.031)
    assert float(ref) - 1e-9 <= float(energy) <= 1.05 * float(ref)
