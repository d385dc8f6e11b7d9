"""pybullet's Franka Panda holding a bowl by its handle (the perturbation trials' arm).

* **arm**: ``pybullet_data/franka_panda/panda.urdf`` with its joint limits and efforts
  (:func:`panda_limits`), fixed base at the world origin, no self-collision; fingers held
  open.
* **mount** (:func:`mount_pose`): the gripper holds the handle's top block. The hand's
  frame origin (``panda_hand``, its flange face) sits on the bowl axis at the top of the
  facts' gripper box (``z_top`` = 0.208 / 0.209 / 0.211 m above the bowl's bottom for
  S / M / L), the hand's approach axis ``z`` points down the bowl axis (bowl ``z`` = -hand
  ``z``) and the fingers close along the bowl's ``x`` (bowl ``x`` = hand ``y``, bowl ``y``
  = hand ``x``), so the fingertips (hand z 0.058 .. 0.11) hold the blocks at bowl z
  0.10 .. 0.15. At :data:`BETA_INIT` the hand points straight down and the bowl is level
  (tested: its axis within 1e-5 deg of vertical).
* **the bowl** is a rigid body driven by the hand at every step (:class:`ArmBowl`); the
  gripper box itself is left out of it (the Panda's hand is there).
* **motion** (:func:`trapezoid`, :func:`profile`): a straight line in joint space with a
  synchronised trapezoidal speed profile, every joint within its speed and acceleration
  limits.
* **escape** (:func:`outside`): a point in the bowl frame outside the cylinder of the
  escape radius about the axis, or below the bowl's bottom plane.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial.transform import Rotation

from sfx.bowls import facts as _facts
from sfx.bowls.geometry import handle_boxes
from sfx.bowls.shell import bowl_body
from sfx.bowls.sim import SimWorld, sim_bowl
from sfx.geometry import Pose

if TYPE_CHECKING:
    from sfx.bowls.perturbation import PerturbationConfig

__all__ = ["BETA_INIT", "DRIVE_MASS", "MOUNT_ROTATION", "PANDA_URDF", "RATED_ACCEL", "ArmBowl",
           "mount_pose", "outside", "panda_limits", "profile", "to_bowl_frame", "trapezoid"]


BETA_INIT = (0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4)
"""rad, the arm's initial configuration (paper appendix)."""
RATED_ACCEL = (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)
"""rad/s^2, the Panda's rated joint accelerations (Franka datasheet); the rated speeds
come from the URDF's ``<limit velocity>`` (2.175 rad/s joints 1-4, 2.61 rad/s 5-7)."""
MOUNT_ROTATION = ((0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0))
"""The bowl's axes in the hand frame (matrix whose columns are bowl x, y, z)."""


def _panda_urdf() -> Path:
    import pybullet_data

    return Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"


PANDA_URDF = _panda_urdf()
"""pybullet's Franka Panda (``pybullet_data/franka_panda/panda.urdf``)."""


@cache
def panda_limits() -> dict[str, np.ndarray]:
    """The arm joints' ``lower``, ``upper`` (rad), ``velocity`` (rad/s) and ``effort``
    (N m) limits, read from :data:`PANDA_URDF`."""
    root = ET.parse(PANDA_URDF).getroot()
    rows = []
    for k in range(1, 8):
        lim = root.find(f"joint[@name='panda_joint{k}']/limit")
        rows.append([float(lim.get(a)) for a in ("lower", "upper", "velocity", "effort")])
    a = np.array(rows)
    return {"lower": a[:, 0], "upper": a[:, 1], "velocity": a[:, 2], "effort": a[:, 3]}





def mount_pose(bowl: str) -> Pose:
    """The bowl frame in the ``panda_hand`` frame: the hand's origin on the bowl axis at
    the top of the gripper box (``z_top``), bowl axes :data:`MOUNT_ROTATION`."""
    top = handle_boxes(_facts.load().bowls[bowl])[-1]
    z_top = top.pose.pos[2] + top.half_extents[2]
    rot = Rotation.from_matrix(np.array(MOUNT_ROTATION))
    # hand origin = bowl origin + R (0, 0, z_top)  ->  bowl origin = -R (0, 0, z_top)
    pos = -rot.apply([0.0, 0.0, z_top])
    return Pose(tuple(pos), tuple(rot.as_quat()))



def to_bowl_frame(bowl_pose7: np.ndarray, point: np.ndarray) -> np.ndarray:
    """A world point (3,) in the frame of the bowl at world pose ``bowl_pose7``."""
    return Rotation.from_quat(bowl_pose7[3:]).inv().apply(np.asarray(point) - bowl_pose7[:3])


def outside(p_bowl: np.ndarray, radius: float) -> bool:
    """Escape test in the bowl frame: the point lies outside the cylinder of ``radius``
    about the axis, or below the bowl's bottom plane ``z = 0``."""
    return bool(math.hypot(p_bowl[0], p_bowl[1]) > radius or p_bowl[2] < 0.0)


# ----------------------------------------------------------------------------- the arm


class ArmBowl(SimWorld):
    """pybullet's Panda with bowl ``bowl`` on its hand, in a private DIRECT client; use as
    a context manager.

    The arm is ``panda.urdf`` as shipped (a multibody, fixed base at the origin, position
    motors). The bowl is a rigid body (maximal coordinates: its contacts with the object
    are solved ~3x faster than those of a multibody link) *driven by the hand*: before
    every step (:meth:`follow`) its pose is set to the hand's pose times
    :func:`mount_pose` and its velocity to the hand's at the bowl's centre of mass (the
    link Jacobian times the joint velocities), so the object's contacts see the bowl's true
    motion. It is given :data:`DRIVE_MASS` and its weight is cancelled, so that within a
    step it moves as commanded whatever the object does; the arm does not carry it (the
    payload, bowl ~0.1-0.2 kg plus object <= 58 g, is far below the Panda's 3 kg). The
    bowl does not collide with the arm.
    """

    def __init__(self, bowl: str, cfg: PerturbationConfig) -> None:
        super().__init__(cfg.sim)
        self.pcfg = cfg
        self.name = bowl
        c = self.client
        self.robot = self.load(PANDA_URDF, maximal=False, useFixedBase=True)
        n = c.getNumJoints(self.robot)
        info = [c.getJointInfo(self.robot, j) for j in range(n)]
        names = {i[1].decode(): j for j, i in enumerate(info)}
        self.arm = [names[f"panda_joint{k}"] for k in range(1, 8)]
        self.fingers = [names["panda_finger_joint1"], names["panda_finger_joint2"]]
        self.movable = [j for j, i in enumerate(info) if i[2] != pb_fixed()]
        self.hand = {i[12].decode(): j for j, i in enumerate(info)}["panda_hand"]
        for link_id in range(-1, n):
            c.changeDynamics(self.robot, link_id, lateralFriction=1.0, rollingFriction=0.0,
                             spinningFriction=0.0, restitution=1.0)
        lim = panda_limits()
        self.lower, self.upper, self.effort = lim["lower"], lim["upper"], lim["effort"]
        self.bowl_model = sim_bowl(bowl, cfg.sim, gripper=False)
        self.bowl_com = self.bowl_model.com
        self.mount = mount_pose(bowl)
        # the bowl's centre of mass in the hand's link frame (the Jacobian's point)
        self._com_hand = self.mount.apply(self.bowl_com)
        self.bowl = bowl_body(c, self.bowl_model, self.dir, mass=DRIVE_MASS)
        c.changeDynamics(self.bowl, -1, linearDamping=0.0, angularDamping=0.0,
                         activationState=pb_no_sleep())
        for link_id in range(-1, n):
            c.setCollisionFilterPair(self.robot, self.bowl, link_id, -1, 0)
        self._bowl_pose = np.zeros(7)
        self.reset(np.asarray(cfg.beta_init, float))

    def reset(self, q: np.ndarray) -> None:
        """Put the arm at ``q`` (rad) at rest, motors holding it, fingers open, and the
        bowl on the hand."""
        c = self.client
        for j, v in zip(self.arm, q, strict=True):
            c.resetJointState(self.robot, j, float(v), 0.0)
        for j in self.fingers:
            c.resetJointState(self.robot, j, self.pcfg.finger_opening, 0.0)
        c.setJointMotorControlArray(self.robot, self.fingers, pb_position(),
                                    targetPositions=[self.pcfg.finger_opening] * 2,
                                    forces=[20.0, 20.0])
        self.command(q, np.zeros(7))
        self.follow()

    def follow(self) -> None:
        """Set the bowl's pose and velocity from the hand's, and cancel its weight for
        the next step."""
        c = self.client
        states = c.getJointStates(self.robot, self.movable)
        q = [s[0] for s in states]
        qd = [s[1] for s in states]
        s = c.getLinkState(self.robot, self.hand, computeForwardKinematics=True)
        p, o = c.multiplyTransforms(s[4], s[5], self.mount.pos, self.mount.quat)
        self._bowl_pose = np.r_[p, o]
        com = np.asarray(s[4]) + Rotation.from_quat(s[5]).apply(self._com_hand)
        jt, jr = c.calculateJacobian(self.robot, self.hand, self._com_hand.tolist(), q, qd,
                                     [0.0] * len(q))
        c.resetBasePositionAndOrientation(self.bowl, com.tolist(), o)
        c.resetBaseVelocity(self.bowl, (np.asarray(jt) @ qd).tolist(), (np.asarray(jr) @ qd).tolist())
        c.applyExternalForce(self.bowl, -1, [0.0, 0.0, DRIVE_MASS * self.cfg.gravity],
                             com.tolist(), pb_world_frame())

    def step(self) -> None:
        """One simulation step, the bowl driven by the hand."""
        self.client.stepSimulation()
        self.steps += 1
        self.follow()

    def command(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Position-motor targets: joint positions (rad) and velocities (rad/s)."""
        cfg = self.pcfg
        self.client.setJointMotorControlArray(
            self.robot, self.arm, pb_position(), targetPositions=q.tolist(),
            targetVelocities=qd.tolist(), positionGains=[cfg.position_gain] * 7,
            velocityGains=[cfg.velocity_gain] * 7, forces=self.effort.tolist())

    def joints(self) -> np.ndarray:
        """The arm's joint positions (rad)."""
        return np.array([s[0] for s in self.client.getJointStates(self.robot, self.arm)])

    def bowl_pose(self) -> np.ndarray:
        """World pose ``[x, y, z, qx, qy, qz, qw]`` of the bowl frame (on the hand, as set
        by the last :meth:`follow`)."""
        return self._bowl_pose.copy()

    def hand_pose(self) -> np.ndarray:
        """World pose of the ``panda_hand`` link frame."""
        s = self.client.getLinkState(self.robot, self.hand, computeForwardKinematics=True)
        return np.r_[s[4], s[5]]


DRIVE_MASS = 1000.0
"""kg, the bowl's mass in the simulation: the object's contacts do not move it within a step."""


def pb_fixed() -> int:
    from sfx.world import pb

    return pb.JOINT_FIXED


def pb_no_sleep() -> int:
    from sfx.world import pb

    return pb.ACTIVATION_STATE_DISABLE_SLEEPING


def pb_world_frame() -> int:
    from sfx.world import pb

    return pb.WORLD_FRAME


def pb_position() -> int:
    from sfx.world import pb

    return pb.POSITION_CONTROL


def trapezoid(delta: np.ndarray, speed: np.ndarray, accel: np.ndarray) -> tuple[float, float, float]:
    """Synchronised straight-line move by ``delta`` (rad): the normalised profile's peak
    rate ``V`` (1/s) and acceleration ``A`` (1/s^2), every joint within its limits
    (``|delta_k| V <= speed_k``, ``|delta_k| A <= accel_k``), and its duration ``T`` (s)."""
    d = np.abs(delta)
    if not np.any(d > 0.0):
        return math.inf, math.inf, 0.0
    v = float(np.min(speed[d > 0] / d[d > 0]))
    a = float(np.min(accel[d > 0] / d[d > 0]))
    if v * v / a >= 1.0:  # triangular: the peak rate is never reached
        v = math.sqrt(a)
        return v, a, 2.0 / v
    return v, a, 1.0 / v + v / a


def profile(t: float, v: float, a: float, duration: float) -> tuple[float, float]:
    """Normalised position ``s`` (0 .. 1) and rate ``ds/dt`` (1/s) at time ``t`` (s)."""
    if t >= duration:
        return 1.0, 0.0
    ta = v / a
    if t < ta:
        return 0.5 * a * t * t, a * t
    if t > duration - ta:
        r = duration - t
        return 1.0 - 0.5 * a * r * r, a * r
    return 0.5 * a * ta * ta + v * (t - ta), v


# ----------------------------------------------------------------------------- trials


