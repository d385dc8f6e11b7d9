"""pybullet simulation of the physical experiment: physics settings, objects, worlds.

Everything is in metres, kilograms, seconds and radians, in the bowl frame of
:mod:`sfx.bowls.facts` (axis ``z``, ``z = 0`` at the bowl's lowest outer point) unless a
docstring says otherwise.

* :class:`SimConfig`: the physics (time step, solver, contact coefficients, settling
  thresholds, the shell's decomposition), validated, with units;
* :func:`object_model`: an object for the simulation, from the one object definition
  :func:`sfx.bowls.objects.make_object` (its ``sim_shapes``, mass and inertia: the same
  objects as planning and pictures); written as a URDF whose link frame is its principal
  frame (:func:`object_urdf`); objects are rigid bodies in maximal coordinates that
  never sleep;
* :class:`SimWorld`: a private pybullet client (DIRECT) with a temporary folder, an
  object, and the least translation that frees a penetrating start pose
  (:meth:`SimWorld.free`); :class:`StaticBowl`: a static bowl (:mod:`sfx.bowls.shell`)
  at the origin.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from sfx.bowls import facts as _facts
from sfx.bowls.hulls import HULL_MARGIN, erode_pieces, write_obj
from sfx.bowls.shell import BOWL_MARGIN, BowlModel, bowl_body, bowl_model
from sfx.collision.bodies import BulletClient, pb, quiet_fds
from sfx.errors import InvalidConfig, StartInCollision, UnknownName
from sfx.geometry import Box, Capsule, Cylinder, Mesh, Pose, Shape, Sphere

__all__ = ["NAMES", "URDF_FLAGS", "SimConfig", "SimObject", "SimWorld", "StaticBowl",
           "check_number", "check_point", "object_model", "object_urdf", "sim_bowl"]

NAMES = {(o, b) for o in _facts.OBJECTS for b in _facts.BOWLS} | {(t, "S") for t in _facts.TORI}
"""The 16 (object, bowl) points of the experiment: 4 objects x 3 bowls and 4 tori in S."""




@dataclass
class SimConfig:
    """Physics of the simulations (pybullet), validated at construction (the schema of
    the ``sim`` block of ``conf/perturbation/*.yaml``).

    Contact coefficients are the object's; the bowl and the arm carry friction 1,
    rolling and spinning friction 0 and restitution 1, so that pybullet's combination
    rules (products for friction and restitution, ``mu_r,a mu_b + mu_r,b mu_a`` for
    rolling) give exactly these values at every contact.
    """

    time_step: float = 1.0 / 240.0
    """s, fixed simulation step."""
    solver_iterations: int = 50
    """-, pybullet's constraint-solver iterations per step."""
    gravity: float = 9.81
    """m/s^2, along the world's -z."""
    friction: float = 0.5
    """-, Coulomb coefficient of the object's contacts."""
    rolling_friction: float = 5e-4
    """m, rolling resistance arm of the object's contacts (pybullet ``rollingFriction``)."""
    spinning_friction: float = 5e-4
    """m, spinning resistance arm of the object's contacts."""
    restitution: float = 0.0
    """-, coefficient of restitution of the object's contacts."""
    cone_friction: bool = True
    """Coulomb friction cone (pybullet's default); false: the cheaper pyramid."""
    linear_damping: float = 0.0
    """1/s, pybullet's linear velocity damping of the object."""
    angular_damping: float = 0.0
    """1/s, pybullet's angular velocity damping of the object."""
    n_azimuth: int = 48
    """-, azimuth sectors of the shell's convex decomposition (chord error
    +-r (1 - cos(pi/n)) / (1 + cos(pi/n)): 0.09 mm at the rim of bowl L for 48)."""
    bowl_margin: float = BOWL_MARGIN
    """m, collision margin of the bowl's hulls (eroded from the pieces; the lip's bead
    must be at least twice as thick to keep its shape)."""
    profile_tol: float = 5e-5
    """m, largest fill of the inner profile's concave chords when consecutive profile
    segments are merged into one convex section (0: one segment per section)."""
    bowl_density: float = 1240.0
    """kg/m^3, of the printed bowl (PLA), for its mass and inertia on the arm."""
    settle_speed: float = 1e-3
    """m/s, the object rests when its speed stays below this ..."""
    settle_spin: float = 0.02
    """rad/s, ... and its angular speed below this ..."""
    settle_hold_s: float = 0.5
    """s, ... for this long."""
    settle_max_s: float = 10.0
    """s, settling stops here even if the object is still moving."""
    lift_max: float = 0.005
    """m, a start pose that penetrates the bowl is lifted along the bowl axis by the least
    amount that frees it, at most this much (else :class:`StartInCollision`)."""
    clearance: float = 1e-5
    """m, gap added to that least lift."""

    def __post_init__(self) -> None:
        positive = ("time_step", "gravity", "settle_speed", "settle_spin", "settle_hold_s",
                    "settle_max_s", "bowl_density", "bowl_margin")
        nonneg = ("friction", "rolling_friction", "spinning_friction", "linear_damping",
                  "angular_damping", "lift_max", "clearance", "profile_tol")
        for name in positive:
            check_number(f"sim.{name}", getattr(self, name), "a finite number > 0", low=0.0,
                          strict=True)
        for name in nonneg:
            check_number(f"sim.{name}", getattr(self, name), "a finite number >= 0", low=0.0)
        check_number("sim.restitution", self.restitution, "a number in [0, 1]", low=0.0, high=1.0)
        if self.time_step > 0.02:
            raise InvalidConfig("sim.time_step", self.time_step, "a step in (0, 0.02] s")
        for name, low in (("solver_iterations", 1), ("n_azimuth", 8)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise InvalidConfig(f"sim.{name}", v, f"an integer >= {low}")
        if self.settle_hold_s > self.settle_max_s:
            raise InvalidConfig("sim.settle_hold_s", self.settle_hold_s,
                                f"at most sim.settle_max_s = {self.settle_max_s} s")


def check_number(name: str, value: object, valid: str, low: float | None = None,
                  high: float | None = None, strict: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InvalidConfig(name, value, valid)
    x = float(value)
    bad = not math.isfinite(x)
    bad |= low is not None and (x <= low if strict else x < low)
    bad |= high is not None and x > high
    if bad:
        raise InvalidConfig(name, value, valid)
    return x


def check_point(obj: str, bowl: str) -> None:
    """Raise :class:`UnknownName` unless ``(obj, bowl)`` is one of the 16 points."""
    if bowl not in _facts.BOWLS:
        raise UnknownName("bowl", bowl, _facts.BOWLS)
    known = (*_facts.OBJECTS, *_facts.TORI)
    if obj not in known:
        raise UnknownName("object", obj, known)
    if (obj, bowl) not in NAMES:
        raise UnknownName("object", f"{obj} (in bowl {bowl})",
                          sorted(o for o, b in NAMES if b == bowl))


# ----------------------------------------------------------------------------- objects


@dataclass(frozen=True, eq=False)
class SimObject:
    """A rigid object for the simulation, in its body frame (origin at its centre of
    mass, the authors' mesh axes).

    Attributes
    ----------
    name : object name (``tennis_ball``, ..., ``torus_120``).
    shapes : its collision shapes (:mod:`sfx.geometry` primitives and convex meshes).
    mass : kg.
    inertia : (3, 3) inertia tensor about the centre of mass in body axes (kg m^2).
    eroded : whether the convex meshes are already eroded by :data:`HULL_MARGIN`;
        if not, they are eroded piece by piece when written (:func:`object_urdf`).
    """

    name: str
    shapes: tuple[Shape, ...]
    mass: float
    inertia: np.ndarray
    eroded: bool = False

    def principal(self) -> tuple[np.ndarray, Rotation]:
        """Principal moments (3,) and the rotation from the principal to the body frame."""
        i = np.asarray(self.inertia, float)
        if np.max(np.abs(i - np.diag(np.diag(i)))) <= 1e-12 * np.trace(i):
            return np.diag(i).copy(), Rotation.identity()
        w, v = np.linalg.eigh(i)
        order = []  # the eigenvector closest to each body axis, so the frame turns least
        for k in range(3):
            free = [j for j in range(3) if j not in order]
            order.append(max(free, key=lambda j: abs(v[k, j])))
        w, v = w[order], v[:, order]
        v *= np.sign(np.diag(v))[None, :] + (np.diag(v) == 0)
        if np.linalg.det(v) < 0:
            v[:, 2] *= -1
        return w, Rotation.from_matrix(v)


def object_model(name: str) -> SimObject:
    """The simulation model of object ``name``: the one object definition,
    :func:`sfx.bowls.objects.make_object` (its ``sim_shapes``, mass and inertia about the
    centre of mass, mesh axes). Its convex meshes (the banana's) are eroded by
    :data:`~sfx.bowls.hulls.HULL_MARGIN` when written (:func:`object_urdf`)."""
    from sfx.bowls.objects import OBJECT_NAMES, make_object

    if name not in OBJECT_NAMES:
        raise UnknownName("object", name, OBJECT_NAMES)
    o = make_object(name)
    return SimObject(name, tuple(o.sim_shapes), float(o.mass), np.asarray(o.inertia, float))


def sim_bowl(bowl: str, cfg: SimConfig, gripper: bool = True) -> BowlModel:
    """The bowl ``bowl`` at the decomposition, margin and density of ``cfg``
    (:func:`sfx.bowls.shell.bowl_model`, cached)."""
    return bowl_model(bowl, cfg.n_azimuth, cfg.profile_tol, cfg.bowl_margin,
                      cfg.bowl_density, gripper)


# ----------------------------------------------------------------------------- URDF


def _origin(pose: Pose, rot: Rotation | None = None) -> str:
    r = Rotation.from_quat(pose.quat)
    pos = np.asarray(pose.pos)
    if rot is not None:
        pos, r = rot.apply(pos), rot * r
    rpy = r.as_euler("xyz")
    return (f'<origin xyz="{pos[0]:.10f} {pos[1]:.10f} {pos[2]:.10f}" '
            f'rpy="{rpy[0]:.12f} {rpy[1]:.12f} {rpy[2]:.12f}"/>')


def _inertial_xml(mass: float, com: np.ndarray, inertia: np.ndarray) -> str:
    i = inertia
    return (f'<inertial><origin xyz="{com[0]:.10f} {com[1]:.10f} {com[2]:.10f}"/>'
            f'<mass value="{mass:.10g}"/><inertia ixx="{i[0, 0]:.10g}" ixy="{i[0, 1]:.10g}" '
            f'ixz="{i[0, 2]:.10g}" iyy="{i[1, 1]:.10g}" iyz="{i[1, 2]:.10g}" '
            f'izz="{i[2, 2]:.10g}"/></inertial>')


def _shape_xml(s: Shape, rot: Rotation | None, mesh_file: str | None = None) -> str:
    o = _origin(s.pose, rot)
    if isinstance(s, Sphere):
        g = f'<sphere radius="{s.radius:.10g}"/>'
    elif isinstance(s, Capsule):
        g = f'<capsule radius="{s.radius:.10g}" length="{s.length:.10g}"/>'
    elif isinstance(s, Cylinder):
        g = f'<cylinder radius="{s.radius:.10g}" length="{s.length:.10g}"/>'
    elif isinstance(s, Box):
        h = s.half_extents
        g = f'<box size="{2 * h[0]:.10g} {2 * h[1]:.10g} {2 * h[2]:.10g}"/>'
    else:
        g = f'<mesh filename="{mesh_file}"/>'
    return f"<collision>{o}<geometry>{g}</geometry></collision>"



def object_urdf(model: SimObject, directory: Path) -> tuple[Path, Rotation]:
    """A URDF of the object whose link frame is its principal frame (origin at the centre
    of mass): the file and the rotation ``R`` from that frame to the body frame (a body
    pose ``(p, q)`` is the link pose ``(p, q R)``)."""
    moments, rot = model.principal()
    inv = rot.inv()
    directory = Path(directory)
    meshes = [s for s in model.shapes if isinstance(s, Mesh)]
    prims = [s for s in model.shapes if not isinstance(s, Mesh)]
    cols = [_shape_xml(s, inv) for s in prims]
    if meshes:
        pts = [s.pose.apply(s.vertices) for s in meshes]
        if not model.eroded:
            pts = [erode_pieces([p], HULL_MARGIN)[0] for p in pts]
        pts = [inv.apply(p) for p in pts]
        obj = write_obj(pts, directory / f"{model.name}.obj")
        cols.append(f'<collision><geometry><mesh filename="{obj}"/></geometry></collision>')
    xml = (f'<?xml version="1.0"?><robot name="{model.name}"><link name="body">'
           + _inertial_xml(model.mass, np.zeros(3), np.diag(moments)) + "".join(cols)
           + "</link></robot>")
    path = directory / f"{model.name}.urdf"
    path.write_text(xml, encoding="ascii")
    return path, rot


# ----------------------------------------------------------------------------- worlds


URDF_FLAGS = pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_USE_IMPLICIT_CYLINDER
"""Inertias as written (not pybullet's box estimates); cylinders exact, not tessellated."""


class SimWorld:
    """A private pybullet client (DIRECT) with a temporary folder for generated files."""

    def __init__(self, cfg: SimConfig) -> None:
        self.cfg = cfg
        with quiet_fds():
            self.client = BulletClient(connection_mode=pb.DIRECT)
        self._tmp = tempfile.TemporaryDirectory(prefix="sfx-dyn-")
        self.dir = Path(self._tmp.name)
        c = self.client
        c.setGravity(0.0, 0.0, -cfg.gravity)
        c.setPhysicsEngineParameter(fixedTimeStep=cfg.time_step,
                                    numSolverIterations=cfg.solver_iterations,
                                    enableConeFriction=int(cfg.cone_friction),
                                    deterministicOverlappingPairs=1)
        self.object: int | None = None
        self.model: SimObject | None = None
        self._rot = Rotation.identity()
        self.steps = 0

    def close(self) -> None:
        if self._tmp is not None:
            with quiet_fds():
                self.client.disconnect()
            self._tmp.cleanup()
            self._tmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def load(self, urdf: Path, maximal: bool = True, **kw: Any) -> int:
        """Load a URDF; ``maximal``: as a rigid body in maximal coordinates (contacts
        between rigid bodies are solved several times faster than with multibody links)."""
        with quiet_fds():
            return self.client.loadURDF(str(urdf), flags=URDF_FLAGS,
                                        useMaximalCoordinates=maximal, **kw)

    def frame_pose(self, body: int, com: np.ndarray) -> np.ndarray:
        """World pose of a rigid body's URDF link frame, its centre of mass at ``com``
        (link frame, inertial axes parallel to the link's): pybullet reports the pose of
        the centre of mass (and getDynamicsInfo's inertial frame of maximal-coordinate
        bodies is unreliable, so the offset is passed in)."""
        p, q = self.client.getBasePositionAndOrientation(body)
        return np.r_[np.asarray(p) - Rotation.from_quat(q).apply(com), q]

    def add_object(self, model: SimObject, pose7: np.ndarray) -> int:
        """The dynamic object at world pose ``pose7`` (body frame)."""
        path, self._rot = object_urdf(model, self.dir)
        p, q = self._link_pose(pose7)
        body = self.load(path, basePosition=p, baseOrientation=q)
        cfg = self.cfg
        self.client.changeDynamics(body, -1, lateralFriction=cfg.friction,
                                   rollingFriction=cfg.rolling_friction,
                                   spinningFriction=cfg.spinning_friction,
                                   restitution=cfg.restitution, linearDamping=cfg.linear_damping,
                                   angularDamping=cfg.angular_damping,
                                   activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING)
        self.object, self.model = body, model
        return body

    def _link_pose(self, pose7: np.ndarray) -> tuple[list[float], list[float]]:
        q = Rotation.from_quat(pose7[3:]) * self._rot
        return list(map(float, pose7[:3])), q.as_quat().tolist()

    def object_pose(self) -> np.ndarray:
        """World pose ``[x, y, z, qx, qy, qz, qw]`` of the object's body frame."""
        p, q = self.client.getBasePositionAndOrientation(self.object)
        q = (Rotation.from_quat(q) * self._rot.inv()).as_quat()
        return np.r_[p, q]

    def set_object_pose(self, pose7: np.ndarray) -> None:
        p, q = self._link_pose(pose7)
        self.client.resetBasePositionAndOrientation(self.object, p, q)
        self.client.resetBaseVelocity(self.object, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])

    def min_distance(self, other: int, reach: float = 0.01) -> float:
        """Signed closest distance (m) of the object to body ``other`` (``reach`` if
        farther): negative is penetration."""
        pts = self.client.getClosestPoints(self.object, other, reach)
        return min((p[8] for p in pts), default=reach)

    def free(self, other: int, pose7: np.ndarray, axis: np.ndarray, field: str) -> np.ndarray:
        """Put the object at ``pose7`` moved by the least translation found that frees it
        of body ``other``, plus the clearance, and return that translation (m, world).

        First a lift along ``axis`` (bisection to 1e-7 m); if no lift up to
        ``sim.lift_max`` frees it (a penetration of a vertical face), pushes along the
        deepest contact's normal, repeated, from the original pose. Either must stay within
        ``sim.lift_max``, else :class:`StartInCollision` names ``field``.
        """
        cfg = self.cfg
        axis = np.asarray(axis, float)

        def dist(move: np.ndarray) -> float:
            self.set_object_pose(np.r_[pose7[:3] + move, pose7[3:]])
            return self.min_distance(other)

        if dist(np.zeros(3)) >= 0.0:
            return np.zeros(3)
        if dist(cfg.lift_max * axis) >= 0.0:
            lo, hi = 0.0, cfg.lift_max
            while hi - lo > 1e-7:
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if dist(mid * axis) < 0.0 else (lo, mid)
            move = (hi + cfg.clearance) * axis
            dist(move)
            return move
        move = np.zeros(3)
        for _ in range(100):
            self.set_object_pose(np.r_[pose7[:3] + move, pose7[3:]])
            pts = [p for p in self.client.getClosestPoints(self.object, other, 0.0) if p[8] < 0.0]
            if not pts:
                break
            deep = min(pts, key=lambda p: p[8])
            move = move + (cfg.clearance - deep[8]) * np.asarray(deep[7])  # normal: other -> object
            if np.linalg.norm(move) > cfg.lift_max:
                break
        if np.linalg.norm(move) > cfg.lift_max or dist(move) < 0.0:
            raise StartInCollision(
                pose7.round(6).tolist(),
                f"{field} still penetrates the bowl after a lift of sim.lift_max = "
                f"{cfg.lift_max} m along the bowl axis, and pushes along the contact normals "
                f"do not free it within that distance")
        return move


class StaticBowl(SimWorld):
    """A static bowl at the world origin (identity pose) and, once added, an object."""

    def __init__(self, bowl: str, cfg: SimConfig, gripper: bool = True) -> None:
        super().__init__(cfg)
        if bowl not in _facts.BOWLS:
            raise UnknownName("bowl", bowl, _facts.BOWLS)
        self.name = bowl
        self.bowl_model = sim_bowl(bowl, cfg, gripper)
        self.bowl_com = self.bowl_model.com
        self.bowl = bowl_body(self.client, self.bowl_model, self.dir)

    def step_until_rest(self) -> tuple[int, bool]:
        """Step until the object rests (see :class:`SimConfig`) or the time cap: the
        steps taken and whether it rested."""
        cfg, c = self.cfg, self.client
        need = max(1, math.ceil(cfg.settle_hold_s / cfg.time_step))
        n_max = math.ceil(cfg.settle_max_s / cfg.time_step)
        calm = steps = 0
        while steps < n_max and calm < need:
            c.stepSimulation()
            steps += 1
            v, w = c.getBaseVelocity(self.object)
            ok = math.hypot(*v) < cfg.settle_speed and math.hypot(*w) < cfg.settle_spin
            calm = calm + 1 if ok else 0
        self.steps += steps
        return steps, calm >= need


