"""OMPL glue, part 1: state spaces, validity, motion checking, energy objectives, goals,
and :class:`OmplSetup`, which wires them for one run.

The energy-biased search (Sec. IV, Eq. 6) is an OMPL optimisation objective whose
cost-to-come is the maximum of ``E - E(x_init)`` seen so far: ``combineCosts`` is ``max``
and an edge's cost is the maximum energy along it. The hybrid cost of the appendix
(Algo. 3), ``c = c_e + gamma c_l`` with ``c_e`` a max and ``c_l`` a sum, cannot be
recovered from one number, so :class:`HybridObjective` keeps the pair behind each cost
value it hands out.

Only the cost methods that must differ from OMPL's C++ defaults are overridden (every
override is a Python crossing, and BIT* calls ``combineCosts`` tens of times per edge).
The state layout comes from the model's :class:`sfx.objects.CSpace`: one OMPL subspace
per block (SE(3), real vectors).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from sfx.errors import InvalidConfig
from sfx.objects.base import CSpace, ObjectModel
from sfx.planning.registry import Counters, PlannerSettings, PlannerSpec, path_cost
from sfx.problem import EscapeProblem

__all__ = ["EnergyObjective", "FullPythonObjective", "Goal", "HybridObjective",
           "MotionValidator", "OmplSetup", "PlanImpl", "PlannerOverrun", "StateIO",
           "ValidityChecker", "make_space"]

log = logging.getLogger(__name__)
ou.setLogLevel(ou.LogLevel.LOG_NONE)


# ----------------------------------------------------------------------------- spaces


class StateIO:
    """Read and write OMPL states of a C-space (:class:`sfx.objects.CSpace`) as flat
    numpy vectors. ``read`` and ``write`` are bound once to the layout's fast path."""

    def __init__(self, space: CSpace) -> None:
        self.space, self.dim = space, space.dim
        blocks = space.blocks
        self._blocks = blocks
        if not space.se3 and len(blocks) == 1:
            self.read, self.write = self._read_real, self._write_real
        elif space.se3 and len(blocks) == 1:
            self.read, self.write = self._read_se3, self._write_se3
        elif space.se3 and len(blocks) == 2:
            self.read, self.write = self._read_se3_real, self._write_se3_real
        else:
            self.read, self.write = self._read_any, self._write_any

    def _read_real(self, s: Any) -> np.ndarray:
        return np.array(s[0 : self.dim])

    def _write_real(self, s: Any, x: np.ndarray) -> None:
        s[0 : self.dim] = np.asarray(x, dtype=float)

    @staticmethod
    def _se3_head(se3: Any) -> list[float]:
        r = se3.rotation()
        return [se3.getX(), se3.getY(), se3.getZ(), r.x, r.y, r.z, r.w]

    @staticmethod
    def _set_se3(se3: Any, x: np.ndarray) -> None:
        se3.setXYZ(float(x[0]), float(x[1]), float(x[2]))
        r = se3.rotation()
        r.x, r.y, r.z, r.w = (float(v) for v in x[3:7])

    def _read_se3(self, s: Any) -> np.ndarray:
        r = s.rotation()
        return np.array([s.getX(), s.getY(), s.getZ(), r.x, r.y, r.z, r.w])

    def _write_se3(self, s: Any, x: np.ndarray) -> None:
        self._set_se3(s, np.asarray(x, dtype=float))

    def _read_se3_real(self, s: Any) -> np.ndarray:
        return np.array(self._se3_head(s[0]) + list(s[1][0 : self.dim - 7]))

    def _write_se3_real(self, s: Any, x: np.ndarray) -> None:
        x = np.asarray(x, dtype=float)
        self._set_se3(s[0], x)
        s[1][0 : self.dim - 7] = x[7:]

    def _read_any(self, s: Any) -> np.ndarray:
        out: list[float] = []
        for k, (kind, a, b) in enumerate(self._blocks):
            out += self._se3_head(s[k]) if kind == "se3" else list(s[k][0 : b - a])
        return np.array(out)

    def _write_any(self, s: Any, x: np.ndarray) -> None:
        x = np.asarray(x, dtype=float)
        for k, (kind, a, b) in enumerate(self._blocks):
            if kind == "se3":
                self._set_se3(s[k], x[a:b])
            else:
                s[k][0 : b - a] = x[a:b]

    def energy_fn(self, model: ObjectModel) -> Callable[[Any], float]:
        """E(state) read straight off the OMPL state where the model allows it.

        Models whose energy is one coordinate times a constant (point masses, rigid
        bodies: E = m g height) read that coordinate; others go through numpy. This is
        the objective's hot path.
        """
        lin = model.linear_energy
        if lin is not None:
            i, c = lin
            if not self.space.se3 and len(self._blocks) == 1:
                return lambda s: c * s[i]
            if self.space.se3 and len(self._blocks) == 1 and i == 2:
                return lambda s: c * s.getZ()
        return lambda s: float(model.energy(self.read(s)))


def _bounds(low: np.ndarray, high: np.ndarray) -> Any:
    b = ob.RealVectorBounds(len(low))
    for i, (lo, hi) in enumerate(zip(low, high, strict=True)):
        b.setLow(i, float(lo))
        b.setHigh(i, float(hi))
    return b


def make_space(problem: EscapeProblem) -> Any:
    """The OMPL state space of a problem's model, bounded as the problem is.

    One subspace per block of the model's :class:`~sfx.objects.CSpace` (``SE3StateSpace``
    with the position bounds, ``RealVectorStateSpace`` with its coordinates' bounds); a
    single block is the space itself, several a ``CompoundStateSpace``. ``problem.low``
    and ``high`` run over the bounded coordinates in order.
    """
    spaces, k = [], 0
    for kind, a, b in problem.model.space.blocks:
        if kind == "se3":
            sp = ob.SE3StateSpace()
            sp.setBounds(_bounds(problem.low[k : k + 3], problem.high[k : k + 3]))
            k += 3
        else:
            sp = ob.RealVectorStateSpace(b - a)
            sp.setBounds(_bounds(problem.low[k : k + b - a], problem.high[k : k + b - a]))
            k += b - a
        spaces.append(sp)
    if len(spaces) == 1:
        return spaces[0]
    space = ob.CompoundStateSpace()
    for sp in spaces:
        space.addSubspace(sp, 1.0)
    return space


# ----------------------------------------------------------------------------- callbacks


class ValidityChecker(ob.StateValidityChecker):
    """In bounds, collision-free and (sublevel search) E <= E(x_init) + energy_limit."""

    def __init__(self, si, problem: EscapeProblem, io: StateIO, counters: Counters,
                 energy_limit: float = math.inf) -> None:
        super().__init__(si)
        self.problem, self.io, self.counters = problem, io, counters
        self.energy_limit = energy_limit

    def isValid(self, s) -> bool:  # noqa: N802 (OMPL's name)
        self.counters.validity_checks += 1
        return self.problem.valid_one(self.io.read(s), self.energy_limit)


class MotionValidator(ob.MotionValidator):
    """Checks a whole edge in one call, at the problem's resolution or exactly."""

    def __init__(self, si, problem: EscapeProblem, io: StateIO, counters: Counters,
                 energy_limit: float = math.inf) -> None:
        super().__init__(si)
        self.problem, self.io, self.counters = problem, io, counters
        self.energy_limit = energy_limit

    def checkMotion(self, s1, s2, *rest) -> bool:  # noqa: N802
        self.counters.motion_checks += 1
        ok, _ = self.problem.edge(self.io.read(s1), self.io.read(s2), self.energy_limit)
        return ok


class EnergyObjective(ob.OptimizationObjective):
    """Max-energy cost-to-come, Eq. 6: c(ch) = max(c(pa), E(ch) - E(x_init)).

    An edge costs the maximum of ``E - E(x_init)`` along it. ``identityCost`` (0) and
    ``infiniteCost`` keep OMPL's C++ defaults, which are right for a max.
    """

    def __init__(self, si, problem: EscapeProblem, io: StateIO, counters: Counters) -> None:
        super().__init__(si)
        self.problem, self.io, self.counters = problem, io, counters
        self.e0 = problem.e_start
        self._exact = problem.model.edge_max_at_endpoints
        self._energy = io.energy_fn(problem.model)
        self.setCostThreshold(ob.Cost(-math.inf))  # never "satisfied": run the full budget
        self._calls = 0
        self.hard_deadline = math.inf
        self.calls_at_tick = 0
        """``_calls`` at the last termination check (set by the run's tick)."""
        self.stall_calls: int | None = None
        """With an iteration budget: cost combinations allowed between two termination
        checks before the planner counts as stuck (a deterministic hard deadline)."""
        self.max_gap = 0
        """The most cost combinations seen between two termination checks."""

    def stateCost(self, s):  # noqa: N802
        return ob.Cost(self._energy(s) - self.e0)

    def motionCost(self, s1, s2):  # noqa: N802
        self.counters.motion_costs += 1
        if self._exact:  # E convex or linear along the edge: the max is at an end point
            e1, e2 = self._energy(s1), self._energy(s2)
            return ob.Cost((e1 if e1 >= e2 else e2) - self.e0)
        return ob.Cost(self._edge_energy(self.io.read(s1), self.io.read(s2)) - self.e0)

    def combineCosts(self, c1, c2):  # noqa: N802
        self._calls += 1
        if not self._calls & 0x3FFF:
            self._check_overrun()
        a, b = c1.value(), c2.value()
        return c1 if a >= b else c2

    def _check_overrun(self) -> None:
        gap = self._calls - self.calls_at_tick
        self.max_gap = max(self.max_gap, gap)
        if self.stall_calls is not None and gap > self.stall_calls:
            raise PlannerOverrun(
                f"planner made {gap} cost combinations without a termination check "
                f"(limit {self.stall_calls})"
            )
        if time.perf_counter() > self.hard_deadline:
            raise PlannerOverrun(
                f"planner still running {time.perf_counter() - self.hard_deadline:.1f} s "
                "past its hard deadline"
            )

    def _edge_energy(self, a: np.ndarray, b: np.ndarray) -> float:
        p = self.problem
        if self._exact:
            return float(max(p.energy(a), p.energy(b)))
        return float(np.max(p.energy(p.edge_states(a, b, p.resolution))))


class HybridObjective(EnergyObjective):
    """Hybrid cost of the appendix (Algo. 3): c = c_e + gamma * c_l.

    ``c_e`` combines by max, ``c_l`` (path length) by sum. OMPL passes one number per
    cost, so each cost value handed out is remembered with its ``(c_e, c_l)`` pair.
    """

    def __init__(self, si, problem, io, counters, gamma: float) -> None:
        super().__init__(si, problem, io, counters)
        self.gamma = gamma
        self._pairs: dict[float, tuple[float, float]] = {0.0: (0.0, 0.0)}

    def _cost(self, e: float, length: float):
        v = e + self.gamma * length
        self._pairs[v] = (e, length)
        return ob.Cost(v)

    def stateCost(self, s):  # noqa: N802
        return self._cost(float(self.problem.energy(self.io.read(s))) - self.e0, 0.0)

    def motionCost(self, s1, s2):  # noqa: N802
        self.counters.motion_costs += 1
        a, b = self.io.read(s1), self.io.read(s2)
        return self._cost(self._edge_energy(a, b) - self.e0, float(np.linalg.norm(b - a)))

    def clear(self) -> None:
        """Forget the remembered pairs (end of a run)."""
        self._pairs.clear()

    def combineCosts(self, c1, c2):  # noqa: N802
        self._calls += 1
        if not self._calls & 0x3FFF:
            self._check_overrun()
        a, b = c1.value(), c2.value()
        if b == 0.0:  # the identity (0, 0): BIT* adds it for its zero heuristics
            return c1
        if a == 0.0:
            return c2
        if a == math.inf or b == math.inf:
            return c1 if a == math.inf else c2
        ea, la = self._pairs.get(a, (a, 0.0))
        eb, lb = self._pairs.get(b, (b, 0.0))
        return self._cost(max(ea, eb), la + lb)


class FullPythonObjective(EnergyObjective):
    """:class:`EnergyObjective` with every cost method a Python override, as a first
    binding of an objective would have it (the benchmarks' baseline). The answers are
    the same: the extra overrides return what OMPL's C++ defaults return."""

    def identityCost(self):  # noqa: N802
        return ob.Cost(0.0)

    def infiniteCost(self):  # noqa: N802
        return ob.Cost(math.inf)

    def isCostBetterThan(self, c1, c2):  # noqa: N802
        return c1.value() < c2.value()

    def motionCostHeuristic(self, s1, s2):  # noqa: N802
        return ob.Cost(0.0)

    def costToGo(self, s, goal):  # noqa: N802
        return ob.Cost(0.0)


@dataclass(frozen=True)
class PlanImpl:
    """How :func:`plan` talks to OMPL; the defaults are the fast ones.

    ``objective``: ``"lean"`` overrides only ``stateCost``, ``motionCost`` and
    ``combineCosts``; ``"full"`` every cost method (:class:`FullPythonObjective`).
    ``motion_validator``: ``"edge"`` checks a whole edge in one Python call
    (:class:`MotionValidator`); ``"discrete"`` is OMPL's ``DiscreteMotionValidator``,
    one Python validity call per interpolated state at the problem's resolution.
    """

    objective: str = "lean"
    motion_validator: str = "edge"

    def __post_init__(self) -> None:
        if self.objective not in ("lean", "full"):
            raise InvalidConfig("impl.objective", self.objective, "'lean' or 'full'")
        if self.motion_validator not in ("edge", "discrete"):
            raise InvalidConfig("impl.motion_validator", self.motion_validator,
                                "'edge' or 'discrete'")


class PlannerOverrun(RuntimeError):
    """Raised from a cost callback when a planner ignores its termination condition.

    BIT*'s informed rejection sampler loops until a sample's heuristic cost reaches a
    cost shell; with the zero heuristics of the energy objectives that can never happen
    (seen with the hybrid cost). The sampler calls ``combineCosts``, which checks a hard
    deadline and raises this; :func:`plan` catches it and keeps what it had certified.
    With an iteration budget the limit is a count of cost combinations since the last
    termination check (``stall_calls``) instead, so the run stops at the same point on
    any machine.
    """


class Goal(ob.GoalSampleableRegion):
    """The goal box H as a sampleable region (BIT* needs samples, RRT* a distance)."""

    def __init__(self, si, problem: EscapeProblem, io: StateIO, rng: np.random.Generator,
                 n_samples: int) -> None:
        super().__init__(si)
        self.problem, self.io, self.rng, self.n = problem, io, rng, n_samples
        self.lo = np.asarray(problem.goal.low, float)
        self.hi = np.asarray(problem.goal.high, float)
        self.setThreshold(1e-9)

    def distanceGoal(self, s) -> float:  # noqa: N802
        return self.problem.goal.distance(self.problem.model, self.io.read(s))

    def sampleGoal(self, s) -> None:  # noqa: N802
        for _ in range(100):
            x = self.problem.model.sample_goal(self.rng, self.lo, self.hi)
            if self.problem.valid(x)[0]:
                break
        self.io.write(s, x)

    def maxSampleCount(self) -> int:  # noqa: N802
        return self.n


# ----------------------------------------------------------------------------- one run's OMPL objects


class OmplSetup:
    """The OMPL objects of one run, wired as :func:`sfx.planning.plan` needs them.

    Space and space information with the validity checker (bounds, collisions, the
    sublevel set ``E <= E(x_init) + energy_limit`` of Eq. 3) and the edge validator; the
    problem definition with the start and the goal region H; the objective (Eq. 6, or the
    hybrid cost of Algo. 3 when ``gamma > 0``; none for a feasibility search); the
    planner with its settings. Everything lives as long as this object: keep it in
    function scope (nanobind reports OMPL objects that outlive ``main``).
    """

    def __init__(self, problem: EscapeProblem, spec: PlannerSpec, settings: PlannerSettings,
                 *, objective: str, gamma: float, energy_limit: float, seed: int,
                 counters: Counters, impl: PlanImpl) -> None:
        ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)
        self.problem, self.spec, self.gamma = problem, spec, gamma
        self.io = StateIO(problem.model.space)
        self.space = make_space(problem)
        self.si = ob.SpaceInformation(self.space)
        self.validity = ValidityChecker(self.si, problem, self.io, counters, energy_limit)
        self.motion = MotionValidator(self.si, problem, self.io, counters, energy_limit)
        self.si.setStateValidityChecker(self.validity)
        if impl.motion_validator == "edge":
            self.si.setMotionValidator(self.motion)
        else:
            self.si.setStateValidityCheckingResolution(
                min(1.0, problem.resolution / self.space.getMaximumExtent()))
        self.si.setup()
        self.pdef = ob.ProblemDefinition(self.si)
        start = self.si.allocState()
        self.io.write(start, problem.start)
        self.pdef.addStartState(start)
        self.goal = Goal(self.si, problem, self.io, np.random.default_rng(seed),
                         settings.goal_samples)
        self.pdef.setGoal(self.goal)
        self.objective: EnergyObjective | None = None
        if objective == "energy":
            if gamma > 0:
                self.objective = HybridObjective(self.si, problem, self.io, counters, gamma)
            else:
                cls = FullPythonObjective if impl.objective == "full" else EnergyObjective
                self.objective = cls(self.si, problem, self.io, counters)
            self.pdef.setOptimizationObjective(self.objective)
        elif objective != "feasible":
            raise InvalidConfig("objective", objective, "'energy' or 'feasible'")
        self.planner = getattr(og, spec.cls)(self.si)
        settings.apply(self.planner, spec.cls)
        self.planner.setProblemDefinition(self.pdef)
        self.planner.setup()

    def set_energy_limit(self, limit: float) -> None:
        """The sublevel threshold of validity and edges (sublevel pruning lowers it)."""
        self.validity.energy_limit = self.motion.energy_limit = limit

    def best_cost(self) -> float:
        """The planner's best cost so far (inf before a solution)."""
        if hasattr(self.planner, "bestCost") and self.objective is not None:
            return float(self.planner.bestCost().value())
        if self.pdef.hasExactSolution():
            return path_cost(self.problem, self.solution(), self.gamma)
        return math.inf

    def solution(self) -> np.ndarray:
        """The planner's current solution path as waypoints (n, dim)."""
        p = self.pdef.getSolutionPath()
        return np.array([self.io.read(p.getState(i)) for i in range(p.getStateCount())])

    def solve(self, ptc: Callable[[], bool]) -> None:
        """Run the planner until ``ptc`` returns True (or it has nothing left to do)."""
        self.planner.solve(ob.PlannerTerminationCondition(ptc))

    def release(self) -> None:
        """Drop the hybrid objective's remembered cost pairs."""
        if isinstance(self.objective, HybridObjective):
            self.objective.clear()
