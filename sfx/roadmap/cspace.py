"""The compiled C-space layer of the roadmap: bounds, metric, interpolation and sampling.

A flat configuration is described by a few arrays that compiled code reads without
knowing the model, built by :func:`compiled_space` from the model's contract alone
(:class:`~sfx.objects.CSpace`, :class:`~sfx.objects.DisplacementMetric`,
``linear_energy``) and the problem's bounds:

* ``ci = [dim, quat, groups, group_size, up, w_lo, w_hi]``: the quaternion block
  ``x[quat:quat + 4] = [qx, qy, qz, qw]`` (``-1``: none), ``groups`` point groups of
  ``group_size`` coordinates at the front of ``x`` (the metric's), ``up``, the
  coordinate the energy is linear in (``-1``: none), and ``w_lo:w_hi``, the range of the
  coordinates with a metric weight (``w_lo = w_hi``: none);
* ``cf = [R, lin]``: the rotation's reach ``R`` (m/rad, the metric's ``rotation_reach``)
  and ``lin`` (J/m: ``E = lin * x[up]`` exactly when > 0, point masses and rigid bodies);
* ``lo``, ``hi``: bounds of the bounded coordinates (m, rad; ``bounded`` says which),
  ``jw``: the metric weight of each coordinate (m per unit; 0 for most).

The metric is the models' displacement bound (``model.displacement``, m):
``max_g |dp_g| + R * angle(q_a, q_b) + sum_j jw_j |da_j|``, so a step of the problem's
resolution in this metric moves no point of the object further than the resolution. The
interpolation is linear in every coordinate but the quaternion, which is slerped on the
shorter arc (as :func:`sfx.objects.quaternion.slerp`, OMPL's SO(3) space); orientations
are sampled uniformly on SO(3) (Shoemake). Random numbers come from a splitmix64
generator whose state is one ``uint64`` array: a run is reproducible from its seed
whatever else runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

# ----------------------------------------------------------------------------- random numbers

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_TWO53 = 1.0 / 9007199254740992.0


def rng_state(seed: int) -> np.ndarray:
    """A generator state for ``seed`` (any integer)."""
    return np.array([np.uint64(int(seed) % 2**64) ^ np.uint64(0x5DEECE66D)], dtype=np.uint64)


@njit(cache=True)
def rng_next(st) -> np.uint64:
    """splitmix64 (Steele, Lea, Flood 2014): the next 64 random bits."""
    st[0] += _GOLDEN
    z = st[0]
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@njit(cache=True)
def rng_uniform(st) -> float:
    """Uniform in [0, 1)."""
    return float(rng_next(st) >> _S11) * _TWO53


@njit(cache=True)
def rng_normal(st) -> float:
    """Standard normal (Box-Muller; one of the pair)."""
    u = 1.0 - rng_uniform(st)  # (0, 1]
    v = rng_uniform(st)
    return math.sqrt(-2.0 * math.log(u)) * math.cos(2.0 * math.pi * v)


# ----------------------------------------------------------------------------- metric


@njit(cache=True)
def quat_angle(a, b, qi) -> float:
    """Rotation angle (rad) between the quaternions at ``a[qi:qi+4]`` and ``b[qi:qi+4]``."""
    d = abs(a[qi] * b[qi] + a[qi + 1] * b[qi + 1] + a[qi + 2] * b[qi + 2] + a[qi + 3] * b[qi + 3])
    return 2.0 * math.acos(min(d, 1.0))


@njit(cache=True)
def _acos01(x) -> float:
    """acos(x) for x in [0, 1] within 2.2e-8 rad (Abramowitz and Stegun 4.4.46): libm's
    acos costs ~100 ns on spread inputs, this ~5 ns."""
    p = -0.0012624911
    p = p * x + 0.0066700901
    p = p * x - 0.0170881256
    p = p * x + 0.0308918810
    p = p * x - 0.0501743046
    p = p * x + 0.0889789874
    p = p * x - 0.2145988016
    p = p * x + 1.5707963050
    return math.sqrt(1.0 - x) * p


@njit(cache=True, inline="always")
def metric_of(ci, cf):
    """The metric's scalars ``(groups, group_size, quat, R, w_lo, w_hi)`` of a layout: read
    them once, outside a loop over states (array reads inside the loop cost 10x the
    arithmetic of a rigid body's distance)."""
    return ci[2], ci[3], ci[1], cf[0], ci[5], ci[6]


@njit(cache=True, inline="always")
def metric_distance(a, b, bound, ng, gs, qi, R, wlo, whi, jw, fast) -> float:
    """The metric from its scalars (:func:`metric_of`) and the weights ``jw``; ``bound``:
    return ``bound`` as soon as the distance is known to reach it (the point groups, then
    the rotation angle's lower bound acos(d) >= sqrt(2 (1 - d))); ``fast``: the angle by
    :func:`_acos01`."""
    b2 = bound * bound
    m2 = 0.0
    for k in range(ng):  # the largest move of one point group
        s = 0.0
        for r in range(k * gs, k * gs + gs):
            d = b[r] - a[r]
            s += d * d
        if s > m2:
            if s >= b2:
                return bound
            m2 = s
    m = math.sqrt(m2)
    if qi >= 0:
        d = min(abs(a[qi] * b[qi] + a[qi + 1] * b[qi + 1] + a[qi + 2] * b[qi + 2]
                    + a[qi + 3] * b[qi + 3]), 1.0)
        r2 = 2.0 * R
        if m + r2 * math.sqrt(2.0 * (1.0 - d)) >= bound:
            return bound
        m += r2 * (_acos01(d) if fast else math.acos(d))
    for j in range(wlo, whi):
        m += jw[j] * abs(b[j] - a[j])
    return m


@njit(cache=True, inline="always")
def bounded_distance(a, b, bound, ci, cf, jw, fast) -> float:
    """:func:`metric_distance` of a layout's arrays (one call; loops over states read
    :func:`metric_of` once instead)."""
    ng, gs, qi, R, wlo, whi = metric_of(ci, cf)
    return metric_distance(a, b, bound, ng, gs, qi, R, wlo, whi, jw, fast)


@njit(cache=True)
def distance(a, b, ci, cf, jw) -> float:
    """The displacement bound (m) of the edge a-b (module docstring)."""
    return bounded_distance(a, b, math.inf, ci, cf, jw, False)


@njit(cache=True)
def near_distance(a, b, bound, ci, cf, jw) -> float:
    """:func:`distance` within 5e-8 R m (the angle within 4.4e-8 rad) if it is below
    ``bound``, else some value >= ``bound`` (the orientation and joints are skipped
    once the positions alone reach it): the neighbour search's distance."""
    return bounded_distance(a, b, bound, ci, cf, jw, True)


@njit(cache=True)
def interpolate(a, b, t, ci, out) -> None:
    """The state at parameter t of the edge a-b into ``out`` (slerp on the quaternion)."""
    qi = ci[1]
    for k in range(ci[0]):
        out[k] = a[k] + t * (b[k] - a[k])
    if qi < 0:
        return
    d = a[qi] * b[qi] + a[qi + 1] * b[qi + 1] + a[qi + 2] * b[qi + 2] + a[qi + 3] * b[qi + 3]
    sgn = 1.0
    if d < 0.0:
        sgn, d = -1.0, -d
    if d > 1.0 - 1e-12:
        n = 0.0
        for k in range(4):
            v = (1.0 - t) * a[qi + k] + t * sgn * b[qi + k]
            out[qi + k] = v
            n += v * v
        n = math.sqrt(n)
        for k in range(4):
            out[qi + k] /= n
        return
    theta = math.acos(d)
    s = math.sin(theta)
    wa, wb = math.sin((1.0 - t) * theta), math.sin(t * theta)
    for k in range(4):
        out[qi + k] = (wa * a[qi + k] + wb * sgn * b[qi + k]) / s


# ----------------------------------------------------------------------------- sampling


@njit(cache=True)
def sample_uniform(out, st, ci, lo, hi, bounded, up_hi) -> None:
    """A state uniform in the bounds (coordinate ``up`` below ``up_hi``), uniform on SO(3)."""
    qi, up = ci[1], ci[4]
    for k in range(ci[0]):
        if bounded[k]:
            h = min(hi[k], up_hi) if k == up else hi[k]
            out[k] = lo[k] + rng_uniform(st) * (h - lo[k])
    if qi >= 0:
        u1, u2, u3 = rng_uniform(st), rng_uniform(st), rng_uniform(st)
        a, b = math.sqrt(1.0 - u1), math.sqrt(u1)
        out[qi] = a * math.sin(2.0 * math.pi * u2)
        out[qi + 1] = a * math.cos(2.0 * math.pi * u2)
        out[qi + 2] = b * math.sin(2.0 * math.pi * u3)
        out[qi + 3] = b * math.cos(2.0 * math.pi * u3)


@njit(cache=True)
def perturb(out, base, sigma, coherent, st, ci, cf, jw, lo, hi, bounded, g0=0, gn=-1) -> bool:
    """``base`` moved by about ``sigma`` (m, largest point move) into ``out``.

    Positions move by normal steps of ``sigma / sqrt(group_size)`` per coordinate, each
    group by ``coherent`` times one common step plus its own; the orientation turns
    about a random axis by a normal angle of ``sigma / R``; joints by ``sigma / max jw``.
    With ``gn >= 0`` only the ``gn`` point groups from ``g0`` on (cyclically) move, the
    rest of the state held (a block move). Returns False when the state leaves the bounds.
    """
    dim, qi, groups, gs = ci[0], ci[1], ci[2], ci[3]
    for k in range(dim):
        out[k] = base[k]
    step = sigma / math.sqrt(gs)
    common = np.empty(gs)
    for k in range(gs):
        common[k] = rng_normal(st) * step
    own = 1.0 - coherent
    block = gn >= 0
    for i in range(gn if block else groups):
        g = (g0 + i) % groups
        for k in range(gs):
            out[g * gs + k] += coherent * common[k] + own * rng_normal(st) * step
    if qi >= 0 and not block:
        ax, ay, az = rng_normal(st), rng_normal(st), rng_normal(st)
        n = math.sqrt(ax * ax + ay * ay + az * az)
        ang = rng_normal(st) * sigma / max(cf[0], 1e-9)
        s, c = math.sin(0.5 * ang) / max(n, 1e-300), math.cos(0.5 * ang)
        bx, by, bz, bw = s * ax, s * ay, s * az, c
        qx, qy, qz, qw = base[qi], base[qi + 1], base[qi + 2], base[qi + 3]
        rx = qw * bx + qx * bw + qy * bz - qz * by
        ry = qw * by - qx * bz + qy * bw + qz * bx
        rz = qw * bz + qx * by - qy * bx + qz * bw
        rw = qw * bw - qx * bx - qy * by - qz * bz
        rn = math.sqrt(rx * rx + ry * ry + rz * rz + rw * rw)
        out[qi], out[qi + 1], out[qi + 2], out[qi + 3] = rx / rn, ry / rn, rz / rn, rw / rn
    wmax = 0.0
    for j in range(dim):
        wmax = max(wmax, jw[j])
    if wmax > 0.0 and not block:
        for j in range(dim):
            if jw[j] > 0.0:
                out[j] += rng_normal(st) * sigma / wmax
    for k in range(dim):
        if bounded[k] and not lo[k] <= out[k] <= hi[k]:
            return False
    return True


# ----------------------------------------------------------------------------- from a model


@dataclass(frozen=True)
class CompiledSpace:
    """The arrays the compiled roadmap reads (module docstring); :func:`compiled_space`.

    Attributes
    ----------
    ci : int64 ``[dim, quat, groups, group_size, up, w_lo, w_hi]``.
    cf : float64 ``[R (m/rad), lin (J/m)]``.
    lo, hi : bounds of every coordinate (m, rad; only ``bounded`` ones are read).
    bounded : uint8 mask of the bounded coordinates.
    jw : metric weight of each coordinate (m per unit; 0 for most).
    n_dof : degrees of freedom (the quaternion counts 3).
    """

    ci: np.ndarray
    cf: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    bounded: np.ndarray
    jw: np.ndarray
    n_dof: int

    @property
    def dim(self) -> int:
        return int(self.ci[0])

    @property
    def up(self) -> int:
        return int(self.ci[4])

    @property
    def lin(self) -> float:
        return float(self.cf[1])

    @property
    def positions(self) -> np.ndarray:
        """Indices of the metric's point-group coordinates."""
        return np.arange(int(self.ci[2]) * int(self.ci[3]))


def compiled_space(model, low: np.ndarray, high: np.ndarray) -> CompiledSpace:
    """The compiled description of ``model``'s C-space within the problem's bounds
    ``low``/``high`` (of ``model.bounded_indices``), from its contract: ``space``
    (layout, quaternion, bounded coordinates), ``metric`` (the displacement bound) and
    ``linear_energy``."""
    space, metric = model.space, model.metric
    dim = int(space.dim)
    lo, hi = np.full(dim, -np.inf), np.full(dim, np.inf)
    idx = np.asarray(space.bounded_indices, dtype=np.int64)
    lo[idx], hi[idx] = np.asarray(low, float), np.asarray(high, float)
    bounded = np.zeros(dim, np.uint8)
    bounded[idx] = 1
    if metric.groups * metric.group_size > dim:
        raise ValueError(f"{type(model).__name__}.metric: {metric.groups} groups of "
                         f"{metric.group_size} coordinates exceed dim = {dim}")
    jw = np.ascontiguousarray(metric.weight_vector(dim))
    nz = np.flatnonzero(jw)
    w_lo, w_hi = (int(nz[0]), int(nz[-1]) + 1) if len(nz) else (dim, dim)
    q = space.quaternion
    qi = -1 if q is None else int(q.start)
    lin = model.linear_energy
    up, c = (int(lin[0]), float(lin[1])) if lin is not None else (-1, 0.0)
    ci = [dim, qi, metric.groups, metric.group_size, up, w_lo, w_hi]
    cf = [float(metric.rotation_reach) if qi >= 0 else 0.0, c]
    return CompiledSpace(np.asarray(ci, np.int64), np.asarray(cf, float), lo, hi, bounded, jw,
                         int(space.n_dof))
