"""Collision tests: one Protocol, one registry, one module per backend.

* ``base.py``: the :class:`Collision` Protocol (``in_collision``, ``n_queries``,
  ``min_feature``, ``motion_free``, ``compiled``, ``close``), :class:`CompiledKernel`,
  the optional :class:`ExactGrid` capability and :class:`CollisionBase` defaults;
* ``registry.py``: :func:`make_collision` ``(model, world, backend)`` and
  :data:`BACKENDS` (``scenario.collision`` selects one; null is the scenario's default);
* ``bodies.py``: pybullet (imported quietly) and the one body builder shared by the
  world, the simulations and the renderer; ``world.py``: :class:`CollisionWorld`
  (owns its client); ``checkers.py``: its rigid, chain and band query objects;
* backends: ``pybullet.py``, ``primitives.py`` (compiled capsule/sphere/box kernels),
  ``capsules.py`` (polylines among capsules), ``frustum.py``, ``ellipses.py``,
  ``planar.py`` (convex polygons in a 2D workspace);
  ``kernels.py``: the compiled segment kernels they share.

Importing this package is cheap: the backends (numba, pybullet) load on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sfx.collision.base import (
    Collision,
    CollisionBase,
    CompiledKernel,
    ExactGrid,
    UnsupportedBackend,
)
from sfx.collision.registry import BACKENDS, backend_names, make_collision, register_backend

if TYPE_CHECKING:
    from sfx.collision.world import CollisionWorld, Obstacle

__all__ = [
    "BACKENDS",
    "Collision",
    "CollisionBase",
    "CollisionWorld",
    "CompiledKernel",
    "ExactGrid",
    "Obstacle",
    "UnsupportedBackend",
    "backend_names",
    "collision_for",
    "make_collision",
    "register_backend",
]

_LAZY = {
    "CollisionWorld": "sfx.collision.world",
    "Obstacle": "sfx.collision.world",
    "RigidCollision": "sfx.collision.pybullet",
    "ChainCollision": "sfx.collision.pybullet",
    "BandCollision": "sfx.collision.pybullet",
}


def collision_for(model: Any, world: Any, backend: str = "auto") -> Collision:
    """:func:`make_collision` (the name kept for existing code)."""
    return make_collision(model, world, backend)


def chain_link_shapes(chain: Any) -> list[list[Any]]:
    """One capsule per link (kept for existing code: :meth:`sfx.objects.Chain.link_shapes`)."""
    shapes: list[list[Any]] = chain.link_shapes()
    return shapes


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'sfx.collision' has no attribute {name!r}")
