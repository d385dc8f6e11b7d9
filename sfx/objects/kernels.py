"""Compiled (numba) energies and kinematics of the object models.

Imported on first use (a model's construction or its ``compiled_energy()``), never at
configuration time. Each kernel has a numpy twin in the model's module and the tests
compare them (``tests/objects/``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

__all__ = ["band_energy", "band_energy_flat", "chain_energy_one", "chain_kinematics",
           "chain_one", "linear_energy"]


@njit(cache=True, fastmath=False)
def band_energy(pts: np.ndarray, closed: bool, k: np.ndarray, rest: np.ndarray) -> float:
    """Eq. 2 for one band: ``pts`` (m, 3) in chain order, fixed ends included."""
    m = pts.shape[0]
    n = m if closed else m - 1
    e = 0.0
    for i in range(n):
        j = (i + 1) % m
        dx = pts[j, 0] - pts[i, 0]
        dy = pts[j, 1] - pts[i, 1]
        dz = pts[j, 2] - pts[i, 2]
        s = np.sqrt(dx * dx + dy * dy + dz * dz) - rest[(i + 1) % n if closed else i]
        if s > 0.0:
            e += 0.5 * k[(i + 1) % n if closed else i] * s * s
    return e


@njit(cache=True)
def band_energy_flat(x: Any, closed: Any, ends: Any, k: Any, rest: Any) -> float:
    """Eq. 2 of one flat band configuration ``x`` (3 n,): free points, with the fixed end
    points ``ends`` (2, 3) before and after them when the band is open."""
    n = x.shape[0] // 3
    if closed:
        return band_energy(x.reshape(n, 3), True, k, rest)
    pts = np.empty((n + 2, 3))
    pts[0] = ends[0]
    pts[n + 1] = ends[1]
    for i in range(3 * n):
        pts[1 + i // 3, i % 3] = x[i]
    return band_energy(pts, False, k, rest)


@njit(cache=True)
def linear_energy(x: Any, params: Any) -> float:
    """E = c x[i] with ``params = [i, c]`` (point masses, rigid bodies: c = m g)."""
    e: float = params[1] * x[int(params[0])]
    return e


@njit(cache=True)
def chain_one(x: Any, lengths: Any, axis: Any, pos: Any, quat: Any, verts: Any,
              frames: Any) -> None:
    """Forward kinematics of ONE flat chain configuration ``x`` into ``verts``
    (n + 1, 3), the links' axis polyline, and with ``frames`` the link origins ``pos``
    (n, 3) and orientations ``quat`` (n, 4): scalar arithmetic, no allocation (the
    compiled collision and energy kernels' hot path; :func:`chain_kinematics` loops it).

    Link 0 is centred at the base pose and spans [-l_0/2, l_0/2] along its x axis; joint
    j turns link j about ``axis`` (in link j-1's frame) at link j-1's distal end.
    """
    m = lengths.shape[0]
    q0, q1, q2, q3 = x[3], x[4], x[5], x[6]
    px, py, pz = x[0], x[1], x[2]
    for j in range(m):
        if j > 0:
            h = 0.5 * x[6 + j]
            s, c = np.sin(h), np.cos(h)
            b0, b1, b2, b3 = s * axis[0], s * axis[1], s * axis[2], c
            q0, q1, q2, q3 = (q3 * b0 + q0 * b3 + q1 * b2 - q2 * b1,
                              q3 * b1 - q0 * b2 + q1 * b3 + q2 * b0,
                              q3 * b2 + q0 * b1 - q1 * b0 + q2 * b3,
                              q3 * b3 - q0 * b0 - q1 * b1 - q2 * b2)
        ex = 1.0 - 2.0 * (q1 * q1 + q2 * q2)
        ey = 2.0 * (q0 * q1 + q2 * q3)
        ez = 2.0 * (q0 * q2 - q1 * q3)
        if frames:
            pos[j, 0], pos[j, 1], pos[j, 2] = px, py, pz
            quat[j, 0], quat[j, 1], quat[j, 2], quat[j, 3] = q0, q1, q2, q3
        step = 0.5 * lengths[0] if j == 0 else lengths[j]
        if j == 0:
            verts[0, 0], verts[0, 1], verts[0, 2] = px - step * ex, py - step * ey, pz - step * ez
        px, py, pz = px + step * ex, py + step * ey, pz + step * ez
        verts[j + 1, 0], verts[j + 1, 1], verts[j + 1, 2] = px, py, pz


@njit(cache=True)
def chain_kinematics(x: np.ndarray, lengths: np.ndarray, axis: np.ndarray) -> Any:
    """Link origins (N, n, 3), orientations (N, n, 4) and the links' axis polyline
    (N, n + 1, 3) of chain configurations ``x`` (N, 7 + n - 1) (:func:`chain_one`)."""
    n, m = x.shape[0], lengths.shape[0]
    pos, quat, verts = np.empty((n, m, 3)), np.empty((n, m, 4)), np.empty((n, m + 1, 3))
    for i in range(n):
        chain_one(x[i], lengths, axis, pos[i], quat[i], verts[i], True)
    return pos, quat, verts


@njit(cache=True)
def chain_energy_one(x: Any, lengths: Any, axis: Any, masses: Any, stiffness: Any, g: Any) -> float:
    """Eq. 1 of one flat chain configuration: sum m_i g z_i + sum 1/2 k_j a_j^2."""
    m = lengths.shape[0]
    verts = np.empty((m + 1, 3))
    chain_one(x, lengths, axis, verts, verts, verts, False)
    e = 0.0
    for j in range(masses.shape[0]):
        e += g[0] * masses[j] * 0.5 * (verts[j, 2] + verts[j + 1, 2])
    for j in range(stiffness.shape[0]):
        a = x[7 + j]
        e += 0.5 * stiffness[j] * a * a
    return e
