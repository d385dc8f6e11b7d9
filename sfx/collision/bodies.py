"""pybullet, imported quietly, and the one builder of pybullet bodies from shapes.

:func:`make_body` serves the collision world (:mod:`sfx.collision.world`), the
scenarios' forward simulations (hook, fish, bowls) and the renderer (visual-only
bodies): shapes in chunks of at most :data:`MAX_COMPOUND` primitives (pybullet silently
keeps only the first 16 children of a compound), a base plus fixed links, every mesh a
part of its own.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib
import os
import sys
from collections.abc import Iterator, Sequence
from types import ModuleType
from typing import Any

from sfx.geometry import Box, Capsule, Cylinder, Frustum, Mesh, Pose, Shape, Sphere

__all__ = ["MAX_COMPOUND", "BulletClient", "chunks", "client_id", "collision_shape", "make_body",
           "make_chain_body", "pb",
           "primitive_args", "quiet_fds", "visual_shape"]

MAX_COMPOUND = 16
"""pybullet's ``MAX_COMPOUND_COLLISION_SHAPES``: children kept per compound shape."""


@contextlib.contextmanager
def quiet_fds() -> Iterator[None]:
    """Silence C-level stdout and stderr (pybullet's banner, ``argv[0]=``, URDF chatter).

    Redirects file descriptors 1 and 2 to ``/dev/null`` and flushes C stdio before
    restoring them, so buffered C output does not leak out afterwards.
    """
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # no real descriptors (embedded interpreters): nothing to silence
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        with contextlib.suppress(Exception):
            ctypes.CDLL(None).fflush(None)
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def _import_pybullet() -> tuple[ModuleType, Any]:
    with quiet_fds():
        pbm = importlib.import_module("pybullet")
        bc = importlib.import_module("pybullet_utils.bullet_client")
    return pbm, bc.BulletClient


pb, BulletClient = _import_pybullet()


def client_id(client: Any) -> int:
    """The ``physicsClientId`` of a ``BulletClient`` (what :func:`make_body` takes)."""
    return int(client._client)


def primitive_args(s: Shape) -> tuple[int, float, tuple[float, ...], float]:
    """pybullet's ``(shapeType, radius, halfExtents, length)`` of a primitive shape."""
    if isinstance(s, Sphere):
        return pb.GEOM_SPHERE, s.radius, (0.0, 0.0, 0.0), 0.0
    if isinstance(s, Capsule):
        return pb.GEOM_CAPSULE, s.radius, (0.0, 0.0, 0.0), s.length
    if isinstance(s, Cylinder):
        return pb.GEOM_CYLINDER, s.radius, (0.0, 0.0, 0.0), s.length
    if isinstance(s, Box):
        return pb.GEOM_BOX, 0.0, s.half_extents, 0.0
    raise ValueError(f"{s!r}: not a primitive shape (Sphere, Capsule, Cylinder, Box)")


def _as_mesh(s: Shape) -> Mesh | None:
    if isinstance(s, Mesh):
        return s
    if isinstance(s, Frustum):
        return s.hull()
    return None


def chunks(shapes: Sequence[Shape], size: int = MAX_COMPOUND) -> list[list[Shape]]:
    """Primitives in groups of <= ``size`` (one compound each), every mesh on its own."""
    prims = [s for s in shapes if _as_mesh(s) is None]
    meshes: list[list[Shape]] = [[s] for s in shapes if _as_mesh(s) is not None]
    groups = [prims[i : i + size] for i in range(0, len(prims), size)]
    return groups + meshes


def collision_shape(cid: int, chunk: list[Shape]) -> int:
    """One pybullet collision shape of a chunk (a compound of primitives, or one mesh;
    concave meshes use ``GEOM_FORCE_CONCAVE_TRIMESH``)."""
    m = _as_mesh(chunk[0])
    if m is not None:
        args: dict[str, Any] = {
            "vertices": m.vertices.tolist(),
            "collisionFramePosition": m.pose.pos,
            "collisionFrameOrientation": m.pose.quat,
        }
        if m.concave:
            args["indices"] = m.faces.reshape(-1).tolist()
            args["flags"] = pb.GEOM_FORCE_CONCAVE_TRIMESH
        return int(pb.createCollisionShape(pb.GEOM_MESH, **args, physicsClientId=cid))
    types, radii, halves, lengths = [], [], [], []
    for s in chunk:
        t, r, h, length = primitive_args(s)
        types.append(t)
        radii.append(r)
        halves.append(h)
        lengths.append(length)
    return int(pb.createCollisionShapeArray(
        shapeTypes=types,
        radii=radii,
        halfExtents=halves,
        lengths=lengths,
        collisionFramePositions=[s.pose.pos for s in chunk],
        collisionFrameOrientations=[s.pose.quat for s in chunk],
        physicsClientId=cid,
    ))


def visual_shape(cid: int, chunk: list[Shape], color: Sequence[float]) -> int:
    """One pybullet visual shape of a chunk, coloured RGBA ``color``."""
    m = _as_mesh(chunk[0])
    if m is not None:
        return int(pb.createVisualShape(
            pb.GEOM_MESH,
            vertices=m.vertices.tolist(),
            indices=m.faces.reshape(-1).tolist(),
            rgbaColor=list(color),
            visualFramePosition=m.pose.pos,
            visualFrameOrientation=m.pose.quat,
            physicsClientId=cid,
        ))
    types, radii, halves, lengths = zip(*(primitive_args(s) for s in chunk), strict=True)
    return int(pb.createVisualShapeArray(
        shapeTypes=list(types),
        radii=list(radii),
        halfExtents=list(halves),
        lengths=list(lengths),
        visualFramePositions=[s.pose.pos for s in chunk],
        visualFrameOrientations=[s.pose.quat for s in chunk],
        physicsClientId=cid,
    ))


def make_body(
    cid: int,
    shapes: Sequence[Shape],
    pose: Pose | Sequence[float] | None = None,
    *,
    mass: float = 0.0,
    inertia: Sequence[float] | None = None,
    chunk: int = MAX_COMPOUND,
    collide: bool = True,
    color: Sequence[float] | None = None,
    margin: float | None = None,
) -> int:
    """One pybullet body of ``shapes`` at ``pose``: a base plus fixed links of <= ``chunk``
    shapes each, every mesh a part of its own.

    Parameters
    ----------
    cid : the pybullet client id.
    pose : a :class:`Pose`, or 7 numbers ``[x, y, z, qx, qy, qz, qw]`` passed as they are.
    mass : kg, shared equally by the parts (0: static); ``inertia`` (kg m^2, principal
        moments about the body origin) likewise.
    collide : False builds a visual-only body (no collision shape; needs ``color``).
    color : RGBA of the visual shapes (None: none).
    margin : collision margin (m) of every part (None: Bullet's default).
    """
    if pose is None:
        pose = Pose()
    if isinstance(pose, Pose):
        position, orientation = list(pose.pos), list(pose.quat)
    else:
        position, orientation = [float(v) for v in pose[:3]], [float(v) for v in pose[3:7]]
    parts = chunks(shapes, chunk)
    if not parts:
        raise ValueError("make_body: shapes is empty: need at least one shape")
    if collide:
        cols = [collision_shape(cid, c) for c in parts]
        if min(cols) < 0:
            raise RuntimeError(f"pybullet could not create collision shapes for {parts}")
    else:
        if color is None:
            raise ValueError("make_body: a visual-only body (collide=False) needs a color")
        cols = [-1] * len(parts)
    vis = [visual_shape(cid, c, color) if color is not None else -1 for c in parts]
    n, share = len(parts) - 1, mass / len(parts)
    body = int(pb.createMultiBody(
        baseMass=share,
        baseCollisionShapeIndex=cols[0],
        baseVisualShapeIndex=vis[0],
        basePosition=position,
        baseOrientation=orientation,
        linkMasses=[share] * n,
        linkCollisionShapeIndices=cols[1:],
        linkVisualShapeIndices=vis[1:],
        linkPositions=[(0.0, 0.0, 0.0)] * n,
        linkOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
        linkInertialFramePositions=[(0.0, 0.0, 0.0)] * n,
        linkInertialFrameOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
        linkParentIndices=[0] * n,
        linkJointTypes=[pb.JOINT_FIXED] * n,
        linkJointAxis=[(0.0, 0.0, 1.0)] * n,
        physicsClientId=cid,
    ))
    for link in range(-1, n):
        if mass > 0 and inertia is not None:
            pb.changeDynamics(body, link, localInertiaDiagonal=[i / len(parts) for i in inertia],
                              physicsClientId=cid)
        if margin is not None:
            pb.changeDynamics(body, link, collisionMargin=margin, physicsClientId=cid)
        if color is not None:
            pb.changeVisualShape(body, link, rgbaColor=list(color), physicsClientId=cid)
    return body


def make_chain_body(cid: int, chain: Any, pose: Sequence[float],
                    margin: float | None = None) -> int:
    """A simulated articulated body of a :class:`sfx.objects.Chain`: its link capsules,
    its masses (kg, at the links' midpoints), revolute joints about ``joint_axis`` with the
    chain's limits (rad); ``pose`` the base pose (7 numbers), ``margin`` as
    :func:`make_body`. One setting per ``changeDynamics`` call: a call with a rejected
    one drops all."""
    cols = [pb.createCollisionShape(pb.GEOM_CAPSULE, radius=c.radius, height=c.length,
                                    collisionFramePosition=c.pose.pos,
                                    collisionFrameOrientation=c.pose.quat, physicsClientId=cid)
            for (c,) in chain.link_shapes()]
    n, ln = chain.n_joints, chain.lengths
    body = int(pb.createMultiBody(
        chain.masses[0], cols[0], -1, list(pose[:3]), list(pose[3:7]),
        linkMasses=list(chain.masses[1:]), linkCollisionShapeIndices=cols[1:],
        linkVisualShapeIndices=[-1] * n,
        linkPositions=[(0.5 * ln[0], 0, 0)] + [(ln[j], 0, 0) for j in range(1, n)],
        linkOrientations=[(0, 0, 0, 1)] * n,
        linkInertialFramePositions=[(0.5 * ln[j + 1], 0, 0) for j in range(n)],
        linkInertialFrameOrientations=[(0, 0, 0, 1)] * n, linkParentIndices=list(range(n)),
        linkJointTypes=[pb.JOINT_REVOLUTE] * n, linkJointAxis=[chain.joint_axis] * n,
        physicsClientId=cid))
    for j in range(-1, n):
        if j >= 0:
            pb.changeDynamics(body, j, jointLowerLimit=-chain.limits[j],
                              jointUpperLimit=chain.limits[j], physicsClientId=cid)
        pb.changeDynamics(body, j, lateralFriction=1.0, physicsClientId=cid)
        if margin is not None:
            pb.changeDynamics(body, j, collisionMargin=margin, physicsClientId=cid)
    return body
