"""Offscreen pictures of a scene: obstacles, the object, and an escape path.

    from sfx.scenarios import load_scene
    from sfx.render import render, save_png
    scene = load_scene(cfg.scenario, "B")
    save_png(render(scene, path=result.path), "hook-B.png")

The object is drawn into the scene's pybullet world as visual-only bodies (no collision
shape, so collision queries never see them) and removed afterwards. A path is drawn as a
trail of small spheres through the object's reference point (rigid body or chain base:
its position; band: the centroid of its points) and as ghosts of the object at its start,
at the path's highest-energy state (the bottleneck, red) and at its end.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from sfx.collision.bodies import make_body, pb
from sfx.collision.world import CollisionWorld
from sfx.geometry import Pose, Shape, Sphere
from sfx.objects.base import ObjectModel
from sfx.scenarios.base import Camera, Scene

OBJECT_RGBA = (0.15, 0.35, 0.85, 1.0)
BOTTLENECK_RGBA = (0.85, 0.15, 0.1, 1.0)
END_RGBA = (0.3, 0.7, 0.3, 1.0)
TRAIL_RGBA = (0.95, 0.55, 0.1, 1.0)


def object_shapes(model: ObjectModel, x: np.ndarray) -> list[list[Shape]]:
    """The object's shapes at configuration ``x``, grouped by rigid part, in world frame
    (:meth:`sfx.objects.ObjectModel.shapes_at`)."""
    return model.shapes_at(np.asarray(x, dtype=float))


def reference_point(model: ObjectModel, x: np.ndarray) -> np.ndarray:
    """The point a path's trail goes through (N, 3)."""
    return model.reference_point(x)


def _add_visual(world: CollisionWorld, shapes: Sequence[Shape], rgba) -> list[int]:
    return [make_body(world.client_id, list(shapes), collide=False, color=rgba)]


def render(
    scene: Scene,
    x: np.ndarray | None = None,
    path: np.ndarray | None = None,
    camera: Camera | None = None,
    width: int = 640,
    height: int = 480,
    trail: int = 60,
) -> np.ndarray:
    """An RGB picture (H, W, 3) of ``scene`` with the object at ``x`` (default: the start)
    and, if given, an escape ``path`` (n, dim)."""
    world = scene.world
    if not isinstance(world, CollisionWorld):
        raise ValueError(
            f"scene {scene.problem.name!r} has no pybullet world to draw in "
            "(2D scenarios are drawn with sfx.plots)"
        )
    model = scene.problem.model
    x = scene.problem.start if x is None else np.asarray(x, float)
    bodies: list[int] = []
    kw = {"physicsClientId": world.client_id}
    # the checkers' query bodies sit at their last queried pose: park them out of view
    # (every query sets their pose first)
    for i in range(pb.getNumBodies(**kw)):
        b = pb.getBodyUniqueId(i, **kw)
        if b not in world.obstacles and b not in world.visuals:
            pb.resetBasePositionAndOrientation(b, (1e6, 1e6, 1e6 + 10.0 * i), (0, 0, 0, 1), **kw)
    try:
        for part in object_shapes(model, x):
            bodies += _add_visual(world, part, OBJECT_RGBA)
        if path is not None and len(path) > 1:
            path = np.asarray(path, float)
            dense = _resample(model, path, trail)
            pts = reference_point(model, dense)
            size = 0.004 * (camera or scene.camera).distance
            bodies += _add_visual(world, [Sphere(size, pose=Pose(tuple(p))) for p in pts],
                                  TRAIL_RGBA)
            e = np.asarray(model.energy(path))
            top = int(np.argmax(e))
            for state, rgba in ((path[top], BOTTLENECK_RGBA), (path[-1], END_RGBA)):
                for part in object_shapes(model, state):
                    bodies += _add_visual(world, part, rgba)
        cam = camera or scene.camera
        return world.render(cam.target, cam.distance, cam.yaw, cam.pitch, width, height)
    finally:
        for b in bodies:
            pb.removeBody(b, **kw)


def _resample(model: ObjectModel, path: np.ndarray, n: int) -> np.ndarray:
    """About ``n`` states spread along ``path`` by arc length of the reference point."""
    seg = np.linalg.norm(np.diff(reference_point(model, path), axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if cum[-1] <= 0:
        return path[:1]
    s = np.linspace(0.0, cum[-1], n)
    i = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(path) - 2)
    t = np.where(seg[i] > 0, (s - cum[i]) / np.where(seg[i] > 0, seg[i], 1.0), 0.0)
    return np.stack([model.interpolate(path[k], path[k + 1], np.array([tk]))[0]
                     for k, tk in zip(i, t, strict=True)])


def save_png(image: np.ndarray, file: str | Path) -> Path:
    """Write an RGB array as PNG (matplotlib's writer; no extra dependency)."""
    import matplotlib.image as mpimg

    out = Path(file)
    out.parent.mkdir(parents=True, exist_ok=True)
    mpimg.imsave(out, image)
    return out
