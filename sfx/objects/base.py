"""The contract every fixtured object model fulfils, and the C-space it lives in.

Planning (:mod:`sfx.planning`), the escape problem (:mod:`sfx.problem`), seed paths,
refinement, rendering and the collision backends read what they need from these members;
none of them asks what kind of model it holds. A new model is one module in
:mod:`sfx.objects` (see the README's *Adding an object model*).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from sfx.geometry import Shape

Array = NDArray[np.float64]

__all__ = [
    "CSpace",
    "CompiledEnergy",
    "DisplacementMetric",
    "ObjectModel",
    "PointChain",
    "RigidParts",
    "lift_paths",
    "se3_perturb",
]

POSE_NAMES = ("x", "y", "z", "qx", "qy", "qz", "qw")


@dataclass(frozen=True)
class CSpace:
    """Layout of a flat configuration vector ``x``.

    ``x = [SE(3) block] + real blocks``: with ``se3`` the first seven entries are a pose
    ``[px, py, pz, qx, qy, qz, qw]`` (m, unit xyzw quaternion), followed by the real
    blocks (joint angles in rad, point coordinates in m) of sizes ``real``. OMPL builds
    one subspace per block (:func:`sfx.planning.make_space`).

    Attributes
    ----------
    real : sizes of the real-vector blocks, in order.
    se3 : whether an SE(3) block leads.
    up : index of the vertical coordinate of the object's anchor (gravity acts along
        ``-up``): ``y`` of a planar point, ``z`` otherwise.
    names : coordinate names, one per entry of ``x``.
    workspace_dim : 2 (planar) or 3.
    """

    real: tuple[int, ...]
    se3: bool
    up: int
    names: tuple[str, ...]
    workspace_dim: int = 3

    def __post_init__(self) -> None:
        if len(self.names) != self.dim:
            raise ValueError(f"CSpace.names has {len(self.names)} entries: expected {self.dim}")
        if not 0 <= self.up < self.dim:
            raise ValueError(f"CSpace.up = {self.up}: an index in 0..{self.dim - 1}")

    @property
    def dim(self) -> int:
        """Length of ``x``."""
        return 7 * self.se3 + sum(self.real)

    @property
    def n_dof(self) -> int:
        """Degrees of freedom (an SE(3) block has six)."""
        return 6 * self.se3 + sum(self.real)

    @property
    def bounded(self) -> tuple[int, ...]:
        """Indices with box bounds: the position of the SE(3) block and every real entry
        (OMPL bounds exactly these; rotations are unbounded)."""
        head = (0, 1, 2) if self.se3 else ()
        return head + tuple(range(7 * self.se3, self.dim))

    @property
    def bounded_indices(self) -> NDArray[np.intp]:
        return np.asarray(self.bounded, dtype=np.intp)

    @property
    def quaternion(self) -> slice | None:
        """Where the unit quaternion sits in ``x`` (``None`` without an SE(3) block)."""
        return slice(3, 7) if self.se3 else None

    @property
    def blocks(self) -> list[tuple[str, int, int]]:
        """``(kind, start, stop)`` of each subspace: ``"se3"`` or ``"real"``."""
        out: list[tuple[str, int, int]] = [("se3", 0, 7)] if self.se3 else []
        i = 7 * self.se3
        for n in self.real:
            out.append(("real", i, i + n))
            i += n
        return out


@dataclass(frozen=True)
class DisplacementMetric:
    """The displacement bound of :meth:`ObjectModel.displacement` as numbers (m) that
    compiled code reads without knowing the model.

    For configurations ``a``, ``b`` of a :class:`CSpace`::

        d(a, b) = max_g |p_g(b) - p_g(a)| + rotation_reach * angle(q(a), q(b))
                  + sum_i weights[i] |b[i] - a[i]|

    * point groups ``p_g``: ``groups`` consecutive groups of ``group_size`` coordinates
      from ``x[0]`` (a point mass: one group of its dimension; a rigid body or a chain: the
      SE(3) block's position; a band: one group of 3 per free point), m;
    * ``rotation_reach`` (m/rad): no point moves further than this times the rotation
      angle of the SE(3) block's quaternion (``x[3:7]``; 0 without an SE(3) block);
    * ``weights`` (m per unit of the coordinate, one per entry of ``x``, or empty for
      none): coordinates counted linearly, e.g. a chain's joint ``j`` with the distance
      from the joint to the chain's far end (m/rad).

    It is a metric (a sum of maxima of norms, the SO(3) angle and weighted absolute
    values), so a step of ``resolution`` in it moves no point of the object further than
    ``resolution`` along the model's interpolation. :meth:`distance` is its numpy form;
    the tests compare it with every model's ``displacement``.
    """

    groups: int
    group_size: int
    rotation_reach: float = 0.0
    weights: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if self.groups < 1 or self.group_size < 1:
            raise ValueError(f"DisplacementMetric groups = {self.groups}, group_size = "
                             f"{self.group_size}: both must be >= 1")
        if not (self.rotation_reach >= 0 and math.isfinite(self.rotation_reach)):
            raise ValueError(f"DisplacementMetric.rotation_reach = {self.rotation_reach}: "
                             "a finite length >= 0 (m/rad)")
        if any(not (w >= 0 and math.isfinite(w)) for w in self.weights):
            raise ValueError(f"DisplacementMetric.weights = {self.weights}: finite, >= 0")

    def weight_vector(self, dim: int) -> Array:
        """``weights`` as a (dim,) array (zeros where empty)."""
        if not self.weights:
            return np.zeros(dim)
        if len(self.weights) != dim:
            raise ValueError(f"DisplacementMetric.weights has {len(self.weights)} entries: "
                             f"expected {dim}")
        return np.asarray(self.weights, dtype=float)

    def distance(self, space: CSpace, a: Array, b: Array) -> float:
        """d(a, b) (m) of two configurations of ``space``."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        n = self.groups * self.group_size
        d = float(np.max(np.linalg.norm((b[:n] - a[:n]).reshape(self.groups, -1), axis=1)))
        q = space.quaternion
        if q is not None and self.rotation_reach > 0:
            dot = min(abs(float(np.dot(a[q], b[q]))), 1.0)
            d += self.rotation_reach * 2.0 * math.acos(dot)
        return d + float(np.dot(self.weight_vector(space.dim), np.abs(b - a)))


@dataclass(frozen=True)
class CompiledEnergy:
    """A model's energy for one flat configuration as a numba function.

    ``energy(x, *arrays) -> float`` is an ``@njit`` function of ``x`` (float64[:]) and the
    arrays in ``arrays`` (its parameters), callable from other compiled code without a
    Python crossing, and from Python (``energy(x, *arrays)``).
    """

    energy: Any
    arrays: tuple[Any, ...]

    def __call__(self, x: Array) -> float:
        return float(self.energy(np.ascontiguousarray(x, dtype=np.float64), *self.arrays))


@dataclass(frozen=True)
class RigidParts:
    """Collision geometry: rigid parts, each a list of shapes in its own frame.

    ``poses(x)`` maps configurations (N, dim) to part poses (N, n_parts, 7). With
    ``pose_is_x`` there is one part posed by ``x[:7]`` itself (rigid bodies: the
    backends read ``x`` directly). ``axes`` (chains of capsules): ``axes(x)`` gives the
    (N, n_parts + 1, 3) vertices of the polyline whose segments are the parts' capsule
    axes, every capsule of radius ``radius`` (m).
    """

    shapes: tuple[tuple[Shape, ...], ...]
    poses: Callable[[Array], Array]
    pose_is_x: bool = False
    axes: Callable[[Array], Array] | None = None
    radius: float = 0.0
    kinematics: tuple[Array, Array] | None = None
    """``(lengths, joint_axis)`` when the axes come from
    :func:`sfx.objects.kernels.chain_kinematics` (compiled backends call it directly)."""
    exact: tuple[tuple[Any, ...], ...] | None = None
    """Per part, an exact description of its solid for the ``sdf`` backend (pieces of
    :mod:`sfx.collision.sdf.shapes`, part frame) where ``shapes`` only approximate it;
    ``None``: the shapes are exact."""


@dataclass(frozen=True)
class PointChain:
    """Collision geometry: a polyline of points (bands, straps, a point in space).

    ``x`` holds the free points, ``x.reshape(-1, 3)``; open chains run from ``ends[0]``
    through the free points to ``ends[1]`` when ``ends`` is given (fixed end points, m);
    ``closed`` joins the last point to the first. ``points(x)`` gives every point in chain
    order (N, m, 3). A configuration collides when a segment (or, for one point, the
    point) touches an obstacle, a segment wholly inside one included.
    """

    points: Callable[[Array], Array]
    closed: bool
    ends: Array | None = None


@runtime_checkable
class ObjectModel(Protocol):
    """A fixtured object: its C-space, its energy and its shapes at a configuration.

    Energies take ``(..., dim)`` arrays and return ``(...)`` (J); lengths are in m.
    """

    @property
    def space(self) -> CSpace:
        """The C-space layout (blocks, bounded indices, up axis, names)."""
        ...

    @property
    def dim(self) -> int: ...

    @property
    def n_dof(self) -> int: ...

    @property
    def coordinate_names(self) -> list[str]: ...

    @property
    def bounded_indices(self) -> NDArray[np.intp]: ...

    edge_max_at_endpoints: bool
    """E is linear or convex along the model's interpolation: an edge's maximum energy is
    at an end point (exact from the two end energies)."""

    @property
    def reach(self) -> float:
        """Radius (m) about the anchor that holds the whole object (0 for points)."""
        ...

    @property
    def linear_energy(self) -> tuple[int, float] | None:
        """``(i, c)`` when E = c x[i] exactly (the planners' fast path), else ``None``."""
        ...

    @property
    def energy_terms(self) -> tuple[bool, bool]:
        """Whether E has a gravity term and an elastic term."""
        ...

    @property
    def deformable(self) -> bool:
        """Whether the object changes shape (joints, springs)."""
        ...

    def energy(self, x: Array) -> Array: ...

    def interpolate(self, a: Array, b: Array, t: Array) -> Array:
        """States along the straight edge a-b at parameters ``t`` (n,): (n, dim)."""
        ...

    def displacement(self, a: Array, b: Array) -> float:
        """Bound (m) on how far any point of the object moves along the edge a-b."""
        ...

    @property
    def metric(self) -> DisplacementMetric:
        """:meth:`displacement` as numbers compiled code reads (the same value)."""
        ...

    def anchors(self, x: Array) -> Array:
        """Points that must lie in the goal box H, shape (..., k, 3) (or 2 in the plane)."""
        ...

    def anchor_box(self, low: Array, high: Array) -> tuple[Array, Array]:
        """The box the anchors can reach within C-space bounds ``low``..``high``."""
        ...

    def goal_residual(self, x: Array) -> Array:
        """0 where the shape condition of the goal holds (joints at rest, band relaxed)."""
        ...

    def sample_goal(self, rng: np.random.Generator, low: Array, high: Array) -> Array: ...

    def goal_energy_sup(self, low: Array, high: Array) -> float:
        """Largest energy (J) of any goal state with anchors in ``low``..``high``."""
        ...

    def perturb(self, x: Array, sigma: float, rng: np.random.Generator) -> Array:
        """A random move of about ``sigma`` (m of the object's points) from ``x``."""
        ...

    def seed_paths(self, x0: Array, goal: Array, low: Array, high: Array) -> Iterator[Array]:
        """Simple escape motions from ``x0`` to the goal state ``goal`` (waypoints),
        within bounds ``low``..``high`` (unchecked; :mod:`sfx.seeds` certifies them)."""
        ...

    def geometry(self) -> RigidParts | PointChain:
        """What the collision backends test (:mod:`sfx.collision`)."""
        ...

    def shapes_at(self, x: Array) -> list[list[Shape]]:
        """The object's shapes at ``x`` in the world frame, grouped by rigid part."""
        ...

    def reference_point(self, x: Array) -> Array:
        """The point (N, 3) a path's trail goes through (pictures)."""
        ...

    def compiled_energy(self) -> CompiledEnergy | None:
        """E of one flat configuration as a numba kernel, or ``None``."""
        ...


# ----------------------------------------------------------------------------- helpers


def lift_paths(x0: Array, goal: Array, up: int, top: float) -> Iterator[Array]:
    """Lift straight up towards ``top`` (50, 80, 98 % of the way), move across above the
    goal, and come down into it."""
    for frac in (0.5, 0.8, 0.98):
        z = x0[up] + frac * (top - x0[up])
        a, b = x0.copy(), goal.copy()
        a[up] = b[up] = max(z, x0[up], goal[up])
        yield np.stack([x0, a, b, goal])


def se3_perturb(x: Array, sigma: float, rng: np.random.Generator, reach: float) -> Array:
    """Move the SE(3) block of ``x``: position by ~``sigma`` (m), rotation by
    ~``sigma / reach`` (rad) about a random axis. Entries after the block are copied."""
    from sfx.objects.quaternion import axis_angle_quat, quat_mul

    y = x.copy()
    y[:3] += sigma * rng.normal(size=3) / math.sqrt(3.0)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    q = quat_mul(y[3:7][None], axis_angle_quat(axis, np.array([rng.normal() * sigma / reach])))
    y[3:7] = q[0] / np.linalg.norm(q[0])
    return y


def pose_names() -> list[str]:
    return list(POSE_NAMES)
