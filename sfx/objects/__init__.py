"""Fixtured object models (Sec. III): one module per model, one contract for all.

* :class:`ObjectModel` (``base.py``): the Protocol every model fulfils -- its C-space
  (:class:`CSpace`: real blocks, an optional SE(3) block, bounded indices, up axis), its
  energy (Eq. 1, 2) and how it moves (its displacement bound also as numbers:
  :class:`DisplacementMetric`), its goal condition, its collision geometry
  (:class:`RigidParts` or :class:`PointChain`), its shapes at a configuration, and an
  optional compiled energy (:class:`CompiledEnergy`).
* ``point.py`` :class:`PointMass`, ``rigid.py`` :class:`RigidBody` (and
  :class:`ExactBody`: exact pieces and scripted escapes), ``chain.py`` :class:`Chain`
  (with compiled kinematics), ``band.py`` :class:`Band`, ``planar.py``
  :class:`PlanarBody` (a rigid body in the plane with elastic arms, Eq. 1 in 2D).
* ``quaternion.py``: the one quaternion module (xyzw, Hamilton product).

Conventions, in one place: SI units (m, kg, J, s; N/m for springs, N m/rad for torsion
springs); gravity acts along ``-up`` (``y`` in 2D, ``z`` in 3D); quaternions are
``[qx, qy, qz, qw]``, unit norm; a configuration is a flat float vector and every energy
takes ``(..., dim)`` and returns ``(...)``.
"""

from __future__ import annotations

from sfx.objects.band import Band
from sfx.objects.base import (
    CompiledEnergy,
    CSpace,
    DisplacementMetric,
    ObjectModel,
    PointChain,
    RigidParts,
)
from sfx.objects.chain import Chain
from sfx.objects.planar import PlanarArm, PlanarBody
from sfx.objects.point import PointMass
from sfx.objects.rigid import ExactBody, RigidBody

G = 9.81
"""Standard gravity used by the 3D scenarios, m/s^2."""

MODELS: tuple[type, ...] = (PointMass, RigidBody, Chain, Band, PlanarBody)
"""The models sfx ships (each satisfies :class:`ObjectModel`)."""

__all__ = [
    "G",
    "MODELS",
    "Band",
    "CSpace",
    "Chain",
    "CompiledEnergy",
    "DisplacementMetric",
    "ObjectModel",
    "PlanarArm",
    "PlanarBody",
    "PointChain",
    "PointMass",
    "ExactBody",
    "RigidBody",
    "RigidParts",
]
