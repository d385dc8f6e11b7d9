"""The collision-backend registry: a backend name -> a factory ``(model, world) -> Collision``.

Factories are named ``"module:function"`` and imported on first use, so choosing a
backend (``scenario.collision``) costs nothing until a scene is built. A new backend is
one module with a factory and one line here (or a :func:`register_backend` call); the
factory raises :class:`~sfx.collision.base.UnsupportedBackend` when it cannot test the
model among the world's obstacles, and ``auto`` moves on to the next candidate.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import TYPE_CHECKING

from sfx.collision.base import UnsupportedBackend
from sfx.errors import InvalidConfig, UnknownName

if TYPE_CHECKING:
    from sfx.collision.base import Collision
    from sfx.objects.base import ObjectModel

__all__ = ["AUTO", "BACKENDS", "Factory", "backend_names", "make_collision",
           "register_backend"]

Factory = Callable[["ObjectModel", object], "Collision"]

BACKENDS: dict[str, str | Factory] = {
    "pybullet": "sfx.collision.pybullet:pybullet_collision",
    "primitives": "sfx.collision.factories:primitives",
    "capsules": "sfx.collision.factories:capsules",
    "frustum": "sfx.collision.factories:frustum",
    "ellipses": "sfx.collision.factories:ellipses",
    "sdf": "sfx.collision.sdf:sdf_collision",
    "planar": "sfx.collision.planar:planar_collision",
    "polylines": "sfx.collision.polylines:polylines_collision",
}
"""Backends by config name (``scenario.collision``): an import path or a factory.

* ``pybullet``: any model in a :class:`~sfx.collision.world.CollisionWorld`;
* ``primitives``: exact compiled capsule/sphere/box tests of rigid capsule objects and
  capsule chains (:mod:`sfx.collision.primitives`);
* ``capsules``: exact compiled tests of polylines (bands, straps) among capsules and
  spheres (:mod:`sfx.collision.capsules`);
* ``frustum``: exact tests of polylines against one vertical
  :class:`~sfx.geometry.Frustum` (:mod:`sfx.collision.frustum`);
* ``ellipses``: planar points among ellipses (:mod:`sfx.collision.ellipses`);
* ``sdf``: exact compiled tests of a rigid union of balls, tapered segments, solid
  cylinders and cut tori among solids of revolution and boxes (:mod:`sfx.collision.sdf`;
  the bowls' default);
* ``planar``: exact 2D tests of planar models' polygons among prism and box obstacles
  (:mod:`sfx.collision.planar`);
* ``polylines``: exact compiled tests of objects made of capsule polylines (a star of
  arms) among capsules/spheres/boxes (:mod:`sfx.collision.polylines`)."""

AUTO = ("primitives_rigid", "pybullet", "ellipses")
"""What ``auto`` tries, in order: the compiled kernels for rigid capsule objects (4-8x
faster than pybullet on the hook), then pybullet, then an analytic world passed in."""


def register_backend(name: str, factory: str | Factory) -> None:
    """Add (or replace) backend ``name``: ``"module:function"`` or a callable."""
    if name == "auto":
        raise ValueError("register_backend: 'auto' is reserved")
    BACKENDS[name] = factory


def backend_names() -> list[str]:
    """Valid values of ``scenario.collision`` (besides null: the scenario's default)."""
    return ["auto", *sorted(BACKENDS)]


def _factory(name: str) -> Factory:
    if name == "primitives_rigid":
        from sfx.collision.factories import primitives_rigid

        return primitives_rigid
    entry = BACKENDS[name]
    if callable(entry):
        return entry
    module, _, attr = entry.partition(":")
    fn: Factory = getattr(importlib.import_module(module), attr)
    return fn


def make_collision(model: ObjectModel, world: object, backend: str | None = "auto",
                   field: str = "scenario.collision") -> Collision:
    """The collision test of ``model`` among the obstacles of ``world`` with ``backend``.

    ``world`` is what the backend reads the obstacles from: a
    :class:`~sfx.collision.world.CollisionWorld` (every 3D scenario), or an analytic world
    such as :class:`~sfx.collision.ellipses.EllipseWorld`. An unknown name fails with the
    valid names; a backend that cannot test this model here fails naming why.
    """
    name = "auto" if backend is None else backend
    if name != "auto" and name not in BACKENDS:
        raise UnknownName("collision backend", name, backend_names())
    reasons = []
    for candidate in AUTO if name == "auto" else (name,):
        try:
            return _factory(candidate)(model, world)
        except UnsupportedBackend as err:
            reasons.append(f"{candidate}: {err}")
    raise InvalidConfig(field, name, "a backend that can test this object among these "
                        f"obstacles ({'; '.join(reasons)}); valid names: "
                        f"{', '.join(backend_names())}")
