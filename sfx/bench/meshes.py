"""Triangle-mesh copies of primitive worlds: the geometry baseline of the benchmarks.

The paper's scenes were Blender meshes, checked by pybullet as concave triangle meshes.
:func:`mesh_world` rebuilds a world's obstacles that way (each capsule tessellated,
boxes as 12 triangles, everything of one obstacle in one concave mesh) so that the cost
of mesh geometry is measured on the same scene.
"""

from __future__ import annotations

import numpy as np

from sfx.geometry import Box, Capsule, Mesh, Sphere
from sfx.objects.quaternion import rotation_matrix
from sfx.world import CollisionWorld


def _capsule_mesh(radius: float, half: float, n: int = 16, rings: int = 4):
    """A closed capsule surface along z: two hemispheres of ``rings`` rings, n sides."""
    verts, faces = [], []
    lat = [(-half, -0.5 * np.pi + 0.5 * np.pi * k / rings) for k in range(rings + 1)]
    lat += [(half, 0.5 * np.pi * k / rings) for k in range(rings + 1)]
    for z0, phi in lat:
        for j in range(n):
            a = 2 * np.pi * j / n
            verts.append((radius * np.cos(phi) * np.cos(a), radius * np.cos(phi) * np.sin(a),
                          z0 + radius * np.sin(phi)))
    m = len(lat)
    for i in range(m - 1):
        for j in range(n):
            a, b = i * n + j, i * n + (j + 1) % n
            c, d = a + n, b + n
            faces += [(a, b, d), (a, d, c)]
    return np.array(verts), np.array(faces)


def _box_mesh(he):
    s = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    f = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
         (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return s * np.asarray(he), np.array(f)


def mesh_world(world: CollisionWorld) -> CollisionWorld:
    """A new world with every obstacle of ``world`` as one concave triangle mesh."""
    out = CollisionWorld()
    for o in world.obstacles.values():
        vs, fs, n = [], [], 0
        for s in o.shapes:
            if isinstance(s, Capsule | Sphere):
                v, f = _capsule_mesh(s.radius, 0.5 * s.length if isinstance(s, Capsule) else 0.0)
            elif isinstance(s, Box):
                v, f = _box_mesh(s.half_extents)
            else:
                raise TypeError(f"mesh_world: no tessellation of {type(s).__name__}")
            v = v @ rotation_matrix(np.asarray(s.pose.quat)).T + np.asarray(s.pose.pos)
            vs.append(v)
            fs.append(f + n)
            n += len(v)
        out.add_obstacle([Mesh(np.concatenate(vs), np.concatenate(fs), concave=True)],
                         pose=o.pose, name=o.name)
    return out
