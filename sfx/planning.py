"""OMPL glue: state spaces, validity, motion checking, energy objectives, goals, planners.

The energy-biased search (Sec. IV, Eq. 6) is an OMPL optimisation objective whose
cost-to-come is the maximum of ``E - E(x_init)`` seen so far: ``combineCosts`` is ``max``
and an edge's cost is the maximum energy along it. The hybrid cost of the appendix
(Algo. 3), ``c = c_e + gamma c_l`` with ``c_e`` a max and ``c_l`` a sum, cannot be
recovered from one number, so :class:`HybridObjective` keeps the pair behind each cost
value it hands out.

Only the cost methods that must differ from OMPL's C++ defaults are overridden (every
override is a Python crossing, and BIT* calls ``combineCosts`` tens of times per edge).
OMPL objects live inside :func:`plan` only, so nothing leaks at interpreter exit.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from sfx.errors import InvalidConfig, UnknownName
from sfx.problem import EscapeProblem

log = logging.getLogger(__name__)
ou.setLogLevel(ou.LogLevel.LOG_NONE)


# ----------------------------------------------------------------------------- registry


@dataclass(frozen=True)
class PlannerSpec:
    """An OMPL planner the suite can drive."""

    cls: str
    optimizing: bool
    anytime: bool = True


PLANNERS: dict[str, PlannerSpec] = {
    "bitstar": PlannerSpec("BITstar", True),
    "rrtstar": PlannerSpec("RRTstar", True),
    "informed_rrtstar": PlannerSpec("InformedRRTstar", True),
    "sorrtstar": PlannerSpec("SORRTstar", True),
    "rrt": PlannerSpec("RRT", False),
    "rrtconnect": PlannerSpec("RRTConnect", False),
}
"""Planners by config name.

Left out, as measured with the ompl 2.0.1 wheel: AIT*, ABIT*, EIT* (in libompl, not in
its Python bindings); PRM* (grows its roadmap in a second thread that calls the Python
validity checker while the solving thread holds the GIL: it deadlocks); FMT* and BFMT*
(segfault when the planner is destroyed after solving with a Python objective); AORRTC
(optimises path length whatever objective it is given: it never calls motionCost)."""

OPTIMAL_PLANNERS = sorted(k for k, v in PLANNERS.items() if v.optimizing)
FEASIBLE_PLANNERS = sorted(k for k, v in PLANNERS.items() if not v.optimizing)


def planner_spec(name: str, optimizing: bool | None = None) -> PlannerSpec:
    """Look a planner up by name; an unknown name lists the valid ones."""
    valid = PLANNERS if optimizing is None else {
        k: v for k, v in PLANNERS.items() if v.optimizing == optimizing
    }
    if name not in valid:
        kind = "planner" if optimizing is None else (
            "optimizing planner" if optimizing else "feasibility planner"
        )
        raise UnknownName(kind, name, valid)
    return valid[name]


@dataclass
class PlannerSettings:
    """Typed planner settings; ``None`` keeps OMPL's default.

    Also the schema of ``conf/planner/*.yaml`` (:class:`sfx.config.PlannerConfig` adds
    the planner's name).

    Attributes
    ----------
    samples_per_batch : BIT* samples per batch.
    rewire_factor : BIT*/RRT* rewiring radius factor.
    range : maximum edge length of tree planners (C-space units).
    goal_bias : probability of sampling the goal (RRT, RRT*).
    num_samples : FMT*/BFMT* number of samples.
    use_k_nearest : BIT* k-nearest (True) or r-disc (False) neighbourhoods.
    goal_samples : goal states BIT* draws up front (keep small: 10-100).
    strict_queue_ordering : BIT* re-sorts its edge queue whenever a cost changes (OMPL's
        default True). With the energy objective's zero heuristics every re-sort calls
        ``combineCosts`` in Python hundreds of times per edge.
    delay_rewiring : BIT* delays rewiring until the first solution.
    pruning : BIT* prunes its graph by the informed set on new solutions.
    just_in_time_sampling : BIT* samples only as far as the current cost bound needs.
    """

    samples_per_batch: int | None = None
    rewire_factor: float | None = None
    range: float | None = None
    goal_bias: float | None = None
    num_samples: int | None = None
    use_k_nearest: bool | None = None
    goal_samples: int = 50
    strict_queue_ordering: bool | None = None
    delay_rewiring: bool | None = None
    pruning: bool | None = None
    just_in_time_sampling: bool | None = None

    def validate(self) -> None:
        """Refuse values OMPL would reject obscurely or run with uselessly."""
        checks = {
            "samples_per_batch": (lambda v: isinstance(v, int) and v > 0, "a positive integer"),
            "rewire_factor": (lambda v: v > 0 and math.isfinite(v), "a positive number"),
            "range": (lambda v: v > 0 and math.isfinite(v), "a positive length (C-space units)"),
            "goal_bias": (lambda v: 0.0 <= v <= 1.0, "a probability in [0, 1]"),
            "num_samples": (lambda v: isinstance(v, int) and v > 0, "a positive integer"),
            "goal_samples": (lambda v: isinstance(v, int) and 1 <= v <= 10_000,
                             "an integer in 1..10000 (BIT* draws them up front)"),
        }
        for key, (ok, valid) in checks.items():
            v = getattr(self, key)
            if v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, int | float) or not ok(v):
                raise InvalidConfig(f"planner.{key}", v, valid)

    def apply(self, planner: object, name: str) -> None:
        self.validate()
        for key, setter in _SETTERS.items():
            value = getattr(self, key)
            if value is None:
                continue
            if not hasattr(planner, setter):
                raise InvalidConfig(
                    f"planner.{key}", value, f"not a setting of {name}; leave it null"
                )
            getattr(planner, setter)(value)


_SETTERS = {
    "samples_per_batch": "setSamplesPerBatch",
    "rewire_factor": "setRewireFactor",
    "range": "setRange",
    "goal_bias": "setGoalBias",
    "num_samples": "setNumSamples",
    "use_k_nearest": "setUseKNearest",
    "strict_queue_ordering": "setStrictQueueOrdering",
    "delay_rewiring": "setDelayRewiringUntilInitialSolution",
    "pruning": "setPruning",
    "just_in_time_sampling": "setJustInTimeSampling",
}


# ----------------------------------------------------------------------------- spaces


class StateIO:
    """Read and write OMPL states of a model's space as flat numpy vectors."""

    def __init__(self, kind: str, dim: int) -> None:
        self.kind, self.dim = kind, dim

    def read(self, s: object) -> np.ndarray:
        if self.kind in ("point", "band"):
            return np.array(s[0 : self.dim])
        if self.kind == "rigid":
            r = s.rotation()
            return np.array([s.getX(), s.getY(), s.getZ(), r.x, r.y, r.z, r.w])
        se3, rv = s[0], s[1]
        r = se3.rotation()
        head = [se3.getX(), se3.getY(), se3.getZ(), r.x, r.y, r.z, r.w]
        return np.array(head + list(rv[0 : self.dim - 7]))

    def write(self, s: object, x: np.ndarray) -> None:
        x = np.asarray(x, dtype=float)
        if self.kind in ("point", "band"):
            s[0 : self.dim] = x
            return
        se3 = s if self.kind == "rigid" else s[0]
        se3.setXYZ(float(x[0]), float(x[1]), float(x[2]))
        r = se3.rotation()
        r.x, r.y, r.z, r.w = (float(v) for v in x[3:7])
        if self.kind == "chain":
            s[1][0 : self.dim - 7] = x[7:]


    def energy_fn(self, model) -> Callable[[object], float]:
        """E(state) read straight off the OMPL state where the model allows it.

        Point masses and rigid bodies need one coordinate (E = m g height); other models
        go through numpy. This is the objective's hot path.
        """
        if self.kind == "point":
            mg, up = model.mass * model.g, model.dim - 1
            return lambda s: mg * s[up]
        if self.kind == "rigid":
            mg = model.mass * model.g
            return lambda s: mg * s.getZ()
        return lambda s: float(model.energy(self.read(s)))


def _bounds(low: np.ndarray, high: np.ndarray) -> ob.RealVectorBounds:
    b = ob.RealVectorBounds(len(low))
    for i, (lo, hi) in enumerate(zip(low, high, strict=True)):
        b.setLow(i, float(lo))
        b.setHigh(i, float(hi))
    return b


def make_space(problem: EscapeProblem) -> ob.StateSpace:
    """The OMPL state space of a problem's model, bounded as the problem is."""
    m = problem.model
    if m.kind in ("point", "band"):
        space = ob.RealVectorStateSpace(m.dim)
        space.setBounds(_bounds(problem.low, problem.high))
        return space
    se3 = ob.SE3StateSpace()
    se3.setBounds(_bounds(problem.low[:3], problem.high[:3]))
    if m.kind == "rigid":
        return se3
    joints = ob.RealVectorStateSpace(m.n_joints)
    joints.setBounds(_bounds(problem.low[3:], problem.high[3:]))
    space = ob.CompoundStateSpace()
    space.addSubspace(se3, 1.0)
    space.addSubspace(joints, 1.0)
    return space


# ----------------------------------------------------------------------------- callbacks


@dataclass
class Counters:
    validity_checks: int = 0
    motion_checks: int = 0
    motion_costs: int = 0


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


# ----------------------------------------------------------------------------- planning


@dataclass
class PlanOutcome:
    """What one planner run found (uncertified: the estimator certifies it)."""

    path: np.ndarray | None
    planner_cost: float
    trace: list[tuple[float, int, float]] = field(default_factory=list)
    iterations: int = 0
    wall_time_s: float = 0.0
    counters: Counters = field(default_factory=Counters)
    overrun: bool = False
    bound_trace: list[tuple[float, float]] = field(default_factory=list)
    """Rows ``(time_s, C(sigma))`` each time a better path passed the certificate."""


def plan(
    problem: EscapeProblem,
    planner: str,
    settings: PlannerSettings,
    time_s: float,
    *,
    iterations: int | None = None,
    objective: str = "energy",
    gamma: float = 0.0,
    energy_limit: float = math.inf,
    seed: int = 0,
    trace_interval_s: float = 0.05,
    counters: Counters | None = None,
    stop: Callable[[float], bool] | None = None,
    prune_sublevel: bool = False,
    initial_path: np.ndarray | None = None,
    impl: PlanImpl | None = None,
) -> PlanOutcome:
    """Run one OMPL planner on a problem.

    Parameters
    ----------
    objective : ``"energy"`` (Eq. 6 with gamma = 0, or the hybrid cost for gamma > 0)
        or ``"feasible"`` (no objective: any path, as RRT in Algo. 1 and 2).
    energy_limit : sublevel-set threshold e of Eq. 3 for validity (inf: none).
    iterations : stop after this many planner iterations (deterministic budget).
    stop : optional early-stop predicate on the best cost so far.
    prune_sublevel : once a path of cost c is known, treat states and edges above
        E(x_init) + c as invalid. No such state lies on a better path (every cost is at
        least the energy cost), so optimality is kept while samples concentrate in the
        sublevel set X_c(x_init) of Eq. 3 (an informed sampler for the max-energy cost).
    initial_path : a path known before planning (e.g. :func:`sfx.seeds.best_seed`); if it
        passes the certificate it is the bound to beat from the start.
    impl : how OMPL is driven (:class:`PlanImpl`; the benchmarks' baselines).

    The seed is set through ``ompl.util.RNG.setSeed`` before any OMPL sampler exists.
    """
    spec = planner_spec(planner)
    if not (time_s > 0 and math.isfinite(time_s)):
        raise InvalidConfig("budget.time_s", time_s, "a positive, finite number of seconds")
    ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)
    counters = counters or Counters()
    io = StateIO(problem.model.kind, problem.model.dim)
    space = make_space(problem)
    si = ob.SpaceInformation(space)
    impl = impl or PlanImpl()
    vc = ValidityChecker(si, problem, io, counters, energy_limit)
    mv = MotionValidator(si, problem, io, counters, energy_limit)
    si.setStateValidityChecker(vc)
    if impl.motion_validator == "edge":
        si.setMotionValidator(mv)
    else:
        si.setStateValidityCheckingResolution(
            min(1.0, problem.resolution / space.getMaximumExtent()))
    si.setup()
    pdef = ob.ProblemDefinition(si)
    start = si.allocState()
    io.write(start, problem.start)
    pdef.addStartState(start)
    rng = np.random.default_rng(seed)
    goal = Goal(si, problem, io, rng, settings.goal_samples)
    pdef.setGoal(goal)
    obj = None
    if objective == "energy":
        obj = (
            HybridObjective(si, problem, io, counters, gamma)
            if gamma > 0
            else (FullPythonObjective if impl.objective == "full" else EnergyObjective)(
                si, problem, io, counters)
        )
        pdef.setOptimizationObjective(obj)
    elif objective != "feasible":
        raise InvalidConfig("objective", objective, "'energy' or 'feasible'")
    pl = getattr(og, spec.cls)(si)
    settings.apply(pl, spec.cls)
    pl.setProblemDefinition(pdef)
    pl.setup()

    trace: list[tuple[float, int, float]] = []
    has_best = hasattr(pl, "bestCost") and obj is not None
    state = {"n": 0, "next": 0.0, "best": math.inf}
    kept: dict[str, object] = {"path": None, "cost": math.inf}
    bound_trace: list[tuple[float, float]] = []
    if initial_path is not None:
        # a certified path known before planning (a seed): the bound to beat, and with
        # sublevel pruning the planner samples below it from the start
        cert = problem.certify(initial_path)
        if cert.valid:
            c = cert.cost + gamma * path_length(initial_path)
            kept["path"], kept["cost"] = np.asarray(initial_path), c
            state["best"] = c
            trace.append((0.0, 0, c))
            bound_trace.append((0.0, c))
            if prune_sublevel:
                vc.energy_limit = mv.energy_limit = min(energy_limit, c)
    t0 = time.perf_counter()
    deadline = t0 + time_s
    # with an iteration budget, sample the trace by iterations so runs are deterministic
    every = None if iterations is None else max(1, iterations // 200)

    def best_now() -> float:
        if has_best:
            return float(pl.bestCost().value())
        if pdef.hasExactSolution():
            return _path_cost(problem, _read_path(pdef, io), gamma)
        return math.inf

    def keep_certified() -> None:
        """Keep the best path that passes the dense certificate (a later, better path
        that grazes an obstacle between checked states must not lose it)."""
        path = _read_path(pdef, io)
        cert = problem.certify(path)
        if cert.valid:
            cost = cert.cost + gamma * path_length(path)
            if cost < kept["cost"]:
                kept["path"], kept["cost"] = path, cost
                bound_trace.append((time.perf_counter() - t0, cost))

    def record(now: float) -> bool:
        """Trace the best cost; True when it improved."""
        b = best_now()
        if b < state["best"] or not trace:
            improved = b < state["best"]
            state["best"] = b
            trace.append((now - t0, state["n"], b))
            if improved and prune_sublevel:
                vc.energy_limit = mv.energy_limit = min(energy_limit, b)
            return improved
        return False

    def ptc_fn() -> bool:
        state["n"] += 1
        now = time.perf_counter()
        if (iterations is not None and state["n"] >= iterations) or now >= deadline:
            state["done"] = True
            return True
        if objective == "feasible":
            return False
        due = now >= state["next"] if every is None else state["n"] % every == 0
        if due:
            state["next"] = now + trace_interval_s
            if record(now):
                # hand back to the loop below, which certifies the new path
                if stop is not None and stop(state["best"]):
                    state["done"] = True
                return True
        return False

    if obj is not None:
        obj.hard_deadline = deadline + max(1.0, 0.2 * time_s)
    state["done"] = False
    overrun = False
    while not state["done"]:
        n_before = state["n"]
        try:
            pl.solve(ob.PlannerTerminationCondition(ptc_fn))
        except PlannerOverrun as err:
            log.warning("%s stopped: %s; keeping the best certified path", spec.cls, err)
            overrun = True
            break
        if objective == "feasible":
            break
        if pdef.hasExactSolution():
            keep_certified()
        # a planner may return without consulting the termination condition (nothing
        # left to do): the budget is enforced here too, and a call that did no work ends
        if state["n"] == n_before or time.perf_counter() >= deadline:
            break
    now = time.perf_counter()
    if not overrun:
        record(now)
        if objective == "energy" and pdef.hasExactSolution():
            keep_certified()
    path = kept["path"]
    if path is None and not overrun and pdef.hasExactSolution():
        # feasible search, or nothing certified yet: hand the path over to be certified
        path = _read_path(pdef, io)
    cost = state["best"] if path is not None else math.inf
    if path is not None and not math.isfinite(cost):
        cost = _path_cost(problem, path, gamma)
    out = PlanOutcome(path, cost, trace, state["n"], now - t0, counters, overrun, bound_trace)
    if isinstance(obj, HybridObjective):
        obj._pairs.clear()
    return out


def _read_path(pdef, io: StateIO) -> np.ndarray:
    p = pdef.getSolutionPath()
    return np.array([io.read(p.getState(i)) for i in range(p.getStateCount())])


def _path_cost(problem: EscapeProblem, path: np.ndarray, gamma: float = 0.0) -> float:
    """Energy (+ gamma length) cost of a path from its waypoints and edges."""
    e = max(problem.edge(path[i], path[i + 1])[1] for i in range(len(path) - 1)) if len(
        path
    ) > 1 else float(problem.energy(path[0]))
    return e - problem.e_start + gamma * path_length(path)


def path_length(path: np.ndarray) -> float:
    """C_l of the appendix: total variation of a piecewise-linear path."""
    if len(path) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
