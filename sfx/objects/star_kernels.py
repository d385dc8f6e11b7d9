"""Compiled kinematics and energy of :class:`sfx.objects.star.Star` (numba).

Imported on first use (a star's construction asks for nothing; its ``energy`` and
``polylines`` do), never when configurations are composed. The numpy twin is
:meth:`sfx.objects.star.Star.polylines_numpy`; the tests compare them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

__all__ = ["star_energy_one", "star_polylines"]


@njit(cache=True)
def _rotation(qx: float, qy: float, qz: float, qw: float, out: Any) -> None:
    n = np.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx, qy, qz, qw = qx / n, qy / n, qz / n, qw / n
    out[0, 0] = 1 - 2 * (qy * qy + qz * qz)
    out[0, 1] = 2 * (qx * qy - qz * qw)
    out[0, 2] = 2 * (qx * qz + qy * qw)
    out[1, 0] = 2 * (qx * qy + qz * qw)
    out[1, 1] = 1 - 2 * (qx * qx + qz * qz)
    out[1, 2] = 2 * (qy * qz - qx * qw)
    out[2, 0] = 2 * (qx * qz - qy * qw)
    out[2, 1] = 2 * (qy * qz + qx * qw)
    out[2, 2] = 1 - 2 * (qx * qx + qy * qy)


@njit(cache=True)
def _one(x: Any, phis: Any, spoke: float, lengths: Any, verts: Any, rot: Any) -> None:
    """Vertices (n_arms, n_links + 2, 3) of one flat configuration into ``verts``."""
    _rotation(x[3], x[4], x[5], x[6], rot)
    n_arms, n_links = phis.shape[0], lengths.shape[0]
    for k in range(n_arms):
        c, s = np.cos(phis[k]), np.sin(phis[k])
        # the arm's x and z axes in the world: R Rz(phi) e_x, R e_z
        ax0 = rot[0, 0] * c + rot[0, 1] * s
        ax1 = rot[1, 0] * c + rot[1, 1] * s
        ax2 = rot[2, 0] * c + rot[2, 1] * s
        az0, az1, az2 = rot[0, 2], rot[1, 2], rot[2, 2]
        verts[k, 0, 0], verts[k, 0, 1], verts[k, 0, 2] = x[0], x[1], x[2]
        px, py, pz = x[0] + spoke * ax0, x[1] + spoke * ax1, x[2] + spoke * ax2
        verts[k, 1, 0], verts[k, 1, 1], verts[k, 1, 2] = px, py, pz
        beta = 0.0
        for j in range(n_links):
            beta += x[7 + k * n_links + j]
            cb, sb = np.cos(beta), np.sin(beta)  # local direction (cos b, 0, -sin b)
            lj = lengths[j]
            px += lj * (cb * ax0 - sb * az0)
            py += lj * (cb * ax1 - sb * az1)
            pz += lj * (cb * ax2 - sb * az2)
            verts[k, j + 2, 0], verts[k, j + 2, 1], verts[k, j + 2, 2] = px, py, pz


@njit(cache=True)
def star_polylines(x: Any, phis: Any, spoke: float, lengths: Any) -> Any:
    """Arm polylines of configurations ``x`` (N, dim): (N, n_arms, n_links + 2, 3), each
    arm from the centre through its root and joints to its tip (m)."""
    n = x.shape[0]
    out = np.empty((n, phis.shape[0], lengths.shape[0] + 2, 3))
    rot = np.empty((3, 3))
    for i in range(n):
        _one(x[i], phis, spoke, lengths, out[i], rot)
    return out


@njit(cache=True)
def star_energy_one(x: Any, phis: Any, spoke: float, lengths: Any, m_body: float,
                    m_links: Any, g: float) -> float:
    """E = g (m_body z_centre + sum m_j z_mid(link j)) of one flat configuration (J)."""
    verts = np.empty((phis.shape[0], lengths.shape[0] + 2, 3))
    rot = np.empty((3, 3))
    _one(x, phis, spoke, lengths, verts, rot)
    e = m_body * x[2]
    for k in range(phis.shape[0]):
        for j in range(lengths.shape[0]):
            e += m_links[j] * 0.5 * (verts[k, j + 1, 2] + verts[k, j + 2, 2])
    out: float = g * e
    return out
