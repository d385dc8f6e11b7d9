"""Quaternions, in one place: ``[qx, qy, qz, qw]`` (scalar last, pybullet's order; also the
default of ``scipy.spatial.transform.Rotation.from_quat``), unit norm, Hamilton product.

Every function broadcasts over leading axes unless it says otherwise. Plain numpy: the
compiled kernels (:mod:`sfx.objects.kernels`, :mod:`sfx.collision.primitives`) spell the
same formulas out in scalar arithmetic and are tested against these.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "axis_angle_quat",
    "quat_angle",
    "quat_from_z_to",
    "quat_mul",
    "quat_multiply",
    "quat_rotate",
    "random_quaternions",
    "rotation_matrix",
    "slerp",
]

Array = NDArray[np.float64]


def quat_mul(a: ArrayLike, b: ArrayLike) -> Array:
    """Hamilton product ``a * b`` of xyzw quaternions (apply ``b`` first, then ``a``)."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quat_multiply(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    """:func:`quat_mul` of two single quaternions as a tuple of floats (poses of shapes)."""
    ax, ay, az, aw = (float(v) for v in a)
    bx, by, bz, bw = (float(v) for v in b)
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_rotate(q: ArrayLike, v: ArrayLike) -> Array:
    """Rotate vectors ``v`` (..., 3) by unit quaternions ``q`` (..., 4) (or one ``q``)."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    u = q[..., :3]
    w = q[..., 3:4]
    t = 2.0 * np.cross(u, v)
    out: Array = v + w * t + np.cross(u, t)
    return out


def quat_angle(a: ArrayLike, b: ArrayLike) -> Array:
    """Rotation angle (rad) between unit quaternions ``a`` and ``b``."""
    d = np.abs(np.sum(np.asarray(a) * np.asarray(b), axis=-1))
    out: Array = 2.0 * np.arccos(np.clip(d, 0.0, 1.0))
    return out


def slerp(a: Array, b: Array, t: ArrayLike) -> Array:
    """Spherical linear interpolation on the shorter arc, as OMPL's SO(3) space does.

    Parameters
    ----------
    a, b : unit quaternions, shape (4,).
    t : interpolation parameters in [0, 1], shape (n,).

    Returns
    -------
    np.ndarray, shape (n, 4)
    """
    tt = np.asarray(t, dtype=float)[:, None]
    d = float(np.dot(a, b))
    if d < 0.0:
        b, d = -b, -d
    if d > 1.0 - 1e-12:
        q = (1.0 - tt) * a + tt * b
        out: Array = q / np.linalg.norm(q, axis=1, keepdims=True)
        return out
    theta = math.acos(d)
    s = math.sin(theta)
    res: Array = (np.sin((1.0 - tt) * theta) * a + np.sin(tt * theta) * b) / s
    return res


def axis_angle_quat(axis: ArrayLike, angle: ArrayLike) -> Array:
    """Quaternions of rotations by ``angle`` (..., rad) about a fixed unit ``axis`` (3,)."""
    half = 0.5 * np.asarray(angle, dtype=float)
    s = np.sin(half)[..., None]
    return np.concatenate([s * np.asarray(axis, dtype=float), np.cos(half)[..., None]], axis=-1)


def random_quaternions(rng: np.random.Generator, n: int) -> Array:
    """Uniformly distributed unit quaternions (Shoemake), shape (n, 4)."""
    u1, u2, u3 = rng.random((3, n))
    a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
    return np.stack(
        [
            a * np.sin(2 * np.pi * u2),
            a * np.cos(2 * np.pi * u2),
            b * np.sin(2 * np.pi * u3),
            b * np.cos(2 * np.pi * u3),
        ],
        axis=1,
    )


def quat_from_z_to(direction: Sequence[float] | Array) -> tuple[float, float, float, float]:
    """Shortest-arc xyzw quaternion rotating the unit ``z`` axis onto ``direction``."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    dot = float(d[2])
    if dot < -1.0 + 1e-12:
        return (1.0, 0.0, 0.0, 0.0)  # 180 degrees about x
    axis = np.cross((0.0, 0.0, 1.0), d)
    q = np.array([axis[0], axis[1], axis[2], 1.0 + dot])
    q /= np.linalg.norm(q)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def rotation_matrix(q: ArrayLike) -> Array:
    """The 3x3 rotation matrix of one quaternion (normalised here)."""
    qa = np.asarray(q, dtype=float)
    x, y, z, w = qa / np.linalg.norm(qa)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
