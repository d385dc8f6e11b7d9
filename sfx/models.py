"""Compatibility module: the object models live in :mod:`sfx.objects`.

``from sfx.models import Band, Chain, PointMass, RigidBody, G, quat_rotate, slerp, ...``
keeps working; new code imports from :mod:`sfx.objects` (and
:mod:`sfx.objects.quaternion`).
"""

from __future__ import annotations

from sfx.objects import G, ObjectModel
from sfx.objects.band import Band
from sfx.objects.chain import Chain
from sfx.objects.point import PointMass
from sfx.objects.quaternion import (
    axis_angle_quat,
    quat_angle,
    quat_mul,
    quat_rotate,
    random_quaternions,
    slerp,
)
from sfx.objects.rigid import RigidBody

__all__ = [
    "G",
    "Band",
    "Chain",
    "ObjectModel",
    "PointMass",
    "RigidBody",
    "axis_angle_quat",
    "quat_angle",
    "quat_mul",
    "quat_rotate",
    "random_quaternions",
    "slerp",
]
