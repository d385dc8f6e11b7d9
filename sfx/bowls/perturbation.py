"""Simulated perturbation trials of the physical experiment (appendix, "Details of Real
World Experiments"), on pybullet's Franka Panda.

The protocol (paper appendix): a 7-joint arm holds the bowl at
``beta_init = [0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4]`` (rad). At perturbation level ``tau``
it moves through ``configs_per_level`` = 10 consecutive configurations whose joints 2, 3,
5, 6, 7 are drawn uniformly in ``[beta_init - pi tau / 4, beta_init + pi tau / 4]``
(joints 1 and 4 stay at ``beta_init``); ``tau`` starts at 0 and rises by ``tau_step`` =
0.03 until the object leaves the bowl. ``tau_sim`` of a trial is the level at which it
left; a trial that is still in the bowl after level ``tau_max`` is *censored* (reported
as such, not as a number).

The simulation (one fresh pybullet client per trial, DIRECT mode, so that a trial depends
only on the config and its index):

* **arm**: ``pybullet_data/franka_panda/panda.urdf`` with its joint limits and efforts,
  fixed base at the world origin, no self-collision; fingers held open to
  ``finger_opening`` (the handle's top blocks are 60 mm wide). The drawn configurations
  are clipped to the URDF's joint limits (first reached for joint 2 above tau = 1.33).
* **motion**: each configuration is reached along a straight line in joint space with a
  synchronised trapezoidal speed profile, every joint within ``joint_speed_limit`` (rad/s)
  and ``joint_accel_limit`` (rad/s^2); the reference position and velocity are sent every
  step to pybullet's position motors (gains ``position_gain``, ``velocity_gain``, torques
  up to the URDF efforts); then the arm dwells ``dwell_s`` at the configuration.
* **mount** (:func:`mount_pose`): the gripper holds the handle's top block. The hand's
  frame origin (``panda_hand``, its flange face) sits on the bowl axis at the top of the
  facts' gripper box (``z_top`` = 0.208 / 0.209 / 0.211 m above the bowl's bottom for
  S / M / L), the hand's approach axis ``z`` points down the bowl axis (bowl ``z`` = -hand
  ``z``) and the fingers close along the bowl's ``x`` (bowl ``x`` = hand ``y``, bowl ``y``
  = hand ``x``), so the fingertips (hand z 0.058 .. 0.11) hold the blocks at bowl z
  0.10 .. 0.15. At ``beta_init`` the hand points straight down and the bowl is level
  (tested: its axis within 1e-5 deg of vertical). The bowl is a rigid body driven by the
  hand at every step (:class:`ArmBowl`); the gripper box itself is left out of it (the
  Panda's hand is there).
* **object**: placed at the authors' start pose (bowl frame, mapped to the world through
  the bowl's pose at ``beta_init``), freed by the least lift along the bowl axis if it
  penetrates (or pushes along the contact normals; at most ``sim.lift_max``), left to settle for ``settle_s`` with the arm holding still,
  then the protocol.
* **escape** (:func:`outside`): the object's centre of mass, in the bowl frame, lies
  outside the cylinder ``r <= escape_radius`` (default: the shell's widest outer radius,
  0.0750 / 0.0813 / 0.0864 m) or below the bowl's bottom plane ``z < 0``. It is checked
  after every simulation step.
* **seeds**: trial ``k`` draws its configurations from
  ``numpy.random.default_rng([seed, k])``: trial ``k`` is the same in any trial set with
  the same seed, whatever the object (common random numbers across the 16 points).

:class:`PerturbationResult` holds one trial set (one object in one bowl): per-trial
``tau`` and censoring, their mean and standard deviation, wall and simulated time, steps
and the config, as self-contained JSON keyed by the config (:meth:`PerturbationConfig.key`).
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from sfx.bowls import facts as _facts
from sfx.bowls.arm import (
    BETA_INIT,
    RATED_ACCEL,
    ArmBowl,
    outside,
    panda_limits,
    profile,
    to_bowl_frame,
    trapezoid,
)
from sfx.bowls.sim import SimConfig, check_number, check_point, object_model
from sfx.errors import InvalidConfig, InvalidData

__all__ = [
    "PerturbationConfig",
    "PerturbationResult",
    "TrialResult",
    "escape_radius",
    "load_config",
    "run_study",
    "run_trial",
    "run_trials",
    "study_points",
]

log = logging.getLogger(__name__)


def _scaled(values: tuple[float, ...] | np.ndarray, f: float) -> list[float]:
    return [round(f * float(v), 6) for v in values]


# ----------------------------------------------------------------------------- config


@dataclass
class PerturbationConfig:
    """One trial set's protocol and physics (schema of ``conf/perturbation/*.yaml``).

    Validated at construction: a bad value raises :class:`sfx.errors.InvalidConfig`
    naming the field, the value and what is valid.
    """

    name: str = "default"
    """Profile name (not part of :meth:`key`)."""
    trials: int = 8
    """-, trials per object and bowl (not part of :meth:`key`: trial k is the same in
    any trial set, so a longer set extends a shorter one)."""
    seed: int = 0
    """-, trial k draws from ``numpy.random.default_rng([seed, k])``."""
    beta_init: list[float] = field(default_factory=lambda: list(BETA_INIT))
    """rad, the arm's initial configuration (the bowl is level there)."""
    perturbed_joints: list[int] = field(default_factory=lambda: [2, 3, 5, 6, 7])
    """Joints (1-based) drawn at each configuration; the others stay at ``beta_init``."""
    configs_per_level: int = 10
    """-, configurations reached one after the other at each level."""
    tau_step: float = 0.03
    """-, level increment (the levels are 0, tau_step, 2 tau_step, ...)."""
    tau_max: float = 1.5
    """-, last level; a trial still in the bowl after it is censored."""
    joint_speed_limit: list[float] = field(
        default_factory=lambda: _scaled(panda_limits()["velocity"], 0.3))
    """rad/s per joint, the speed limit of the motions (default 0.3 x the rated speeds)."""
    joint_accel_limit: list[float] = field(default_factory=lambda: _scaled(RATED_ACCEL, 0.3))
    """rad/s^2 per joint, the acceleration limit (default 0.3 x the rated values)."""
    dwell_s: float = 0.3
    """s, the arm holds each configuration this long after reaching it."""
    settle_s: float = 1.0
    """s, the object settles at ``beta_init`` before the first level."""
    position_gain: float = 0.2
    """-, pybullet position-motor gain (fraction of the position error closed per step)."""
    velocity_gain: float = 1.0
    """-, pybullet position-motor velocity gain."""
    finger_opening: float = 0.03
    """m, each finger's opening (joint position), 0 .. 0.04."""

    escape_radius: float | None = None
    """m, escape when the centre of mass is farther from the bowl axis (null: the
    shell's widest outer radius)."""
    sim: SimConfig = field(default_factory=SimConfig)
    """Physics (time step, contact coefficients, settling thresholds, shell pieces)."""

    def __post_init__(self) -> None:
        if isinstance(self.sim, dict):
            self.sim = SimConfig(**self.sim)
        lim = panda_limits()
        for name, low in (("trials", 1), ("seed", 0), ("configs_per_level", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise InvalidConfig(name, v, f"an integer >= {low}")
        beta = self._vector("beta_init", self.beta_init, "a configuration (rad)")
        for k in range(7):
            if not lim["lower"][k] <= beta[k] <= lim["upper"][k]:
                raise InvalidConfig(f"beta_init[{k}]", float(beta[k]),
                                    f"within joint {k + 1}'s limits [{lim['lower'][k]}, "
                                    f"{lim['upper'][k]}] rad")
        pj = list(self.perturbed_joints)
        if (not pj or len(set(pj)) != len(pj)
                or any(isinstance(j, bool) or not isinstance(j, int) or not 1 <= j <= 7 for j in pj)):
            raise InvalidConfig("perturbed_joints", self.perturbed_joints,
                                "distinct joint numbers in 1..7")
        check_number("tau_step", self.tau_step, "a finite number > 0", low=0.0, strict=True)
        check_number("tau_max", self.tau_max, f"a finite number >= tau_step = {self.tau_step}",
                      low=self.tau_step)
        rated = lim["velocity"]
        speed = self._vector("joint_speed_limit", self.joint_speed_limit, "speeds (rad/s)")
        accel = self._vector("joint_accel_limit", self.joint_accel_limit,
                             "accelerations (rad/s^2)")
        for k in range(7):
            if not 0.0 < speed[k] <= rated[k]:
                raise InvalidConfig(f"joint_speed_limit[{k}]", float(speed[k]),
                                    f"a speed in (0, {rated[k]}] rad/s (joint {k + 1}'s rated "
                                    "speed)")
            if not 0.0 < accel[k] <= RATED_ACCEL[k]:
                raise InvalidConfig(f"joint_accel_limit[{k}]", float(accel[k]),
                                    f"an acceleration in (0, {RATED_ACCEL[k]}] rad/s^2 "
                                    f"(joint {k + 1}'s rated acceleration)")
        for name in ("dwell_s", "settle_s"):
            check_number(name, getattr(self, name), "a finite number >= 0 (s)", low=0.0)
        check_number("position_gain", self.position_gain, "a number in (0, 1]", low=0.0,
                      high=1.0, strict=True)
        check_number("velocity_gain", self.velocity_gain, "a number in [0, 2]", low=0.0,
                      high=2.0)
        check_number("finger_opening", self.finger_opening, "an opening in [0, 0.04] m",
                      low=0.0, high=0.04)
        if self.escape_radius is not None:
            check_number("escape_radius", self.escape_radius, "null or a radius > 0 (m)",
                          low=0.0, strict=True)

    @staticmethod
    def _vector(name: str, value: Any, what: str) -> np.ndarray:
        try:
            a = np.asarray(list(value), float)
        except (TypeError, ValueError):
            raise InvalidConfig(name, value, f"7 {what}, one per joint") from None
        if a.shape != (7,) or not np.all(np.isfinite(a)):
            raise InvalidConfig(name, value, f"7 finite {what}, one per joint")
        return a

    def to_dict(self) -> dict:
        return asdict(self)

    def key(self, obj: str, bowl: str) -> str:
        """Store key of a trial set: a hash of the object, the bowl and every field but
        ``name`` and ``trials``."""
        d = self.to_dict()
        d.pop("name")
        d.pop("trials")
        text = json.dumps({"obj": obj, "bowl": bowl, "config": d}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _register() -> None:
    from hydra.core.config_store import ConfigStore

    ConfigStore.instance().store(group="perturbation", name="perturbation_schema",
                                 node=PerturbationConfig)


_register()


def load_config(name: str = "default", overrides: list[str] | tuple[str, ...] = (),
                conf_dir: str | Path | None = None) -> PerturbationConfig:
    """Compose ``conf/perturbation/<name>.yaml`` with Hydra overrides (``trials=2``,
    ``sim.time_step=0.005``) into a validated :class:`PerturbationConfig`."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from sfx.paths import conf_dir as default_conf

    root = Path(conf_dir) if conf_dir is not None else default_conf()
    names = sorted(p.stem for p in (root / "perturbation").glob("*.yaml"))
    if name not in names:
        from sfx.errors import UnknownName

        raise UnknownName("perturbation profile", name, names)
    with initialize_config_dir(version_base="1.3", config_dir=str(root)):
        dcfg = compose(config_name=f"perturbation/{name}",
                       overrides=[f"perturbation.{o}" for o in overrides])
    return OmegaConf.to_object(dcfg.perturbation)  # type: ignore[return-value]


# ----------------------------------------------------------------------------- geometry

def escape_radius(bowl: str, cfg: PerturbationConfig) -> float:
    """m, the escape cylinder's radius for ``bowl``."""
    return cfg.escape_radius if cfg.escape_radius is not None else _facts.load().bowls[bowl].widest[0]




@dataclass
class TrialResult:
    """One trial.

    Attributes
    ----------
    trial : index k; ``seed`` the generator's entropy ``[config seed, k]``.
    tau : the level at which the object escaped (None: censored, still in after
        ``tau_max``); ``censored`` says which.
    level, config : the level index and the configuration (0-based; config -1: while
        settling) during which it escaped, or the last ones reached if censored.
    escape_time_s : simulated time from the protocol's start to the escape (s).
    sim_time_s, steps : simulated time (s) and steps of the whole trial (settling included).
    wall_s, cpu_s : wall and CPU time (s) of the trial; ``sim_to_real`` =
        sim_time_s / wall_s.
    clipped : drawn joint values clipped to the Panda's limits.
    settle_moved : m, how far the object's centre of mass moved in the bowl frame while
        settling at ``beta_init``; ``lift`` (m) the length of the translation that freed
        its start pose.
    max_tracking_error : rad, the largest joint deviation from the reference (sampled
        every 24 steps during the motions).
    end_com : the object's centre of mass in the bowl frame when the trial ended (m).
    """

    trial: int
    seed: list[int]
    tau: float | None
    censored: bool
    level: int
    config: int
    escape_time_s: float | None
    sim_time_s: float
    steps: int
    wall_s: float
    cpu_s: float
    clipped: int
    settle_moved: float | None
    lift: float
    max_tracking_error: float
    end_com: list[float]

    @property
    def sim_to_real(self) -> float:
        return self.sim_time_s / self.wall_s if self.wall_s > 0 else math.inf


def run_trial(obj: str, bowl: str, cfg: PerturbationConfig, k: int) -> TrialResult:
    """Trial ``k`` of object ``obj`` in bowl ``bowl`` (see the module docstring)."""
    check_point(obj, bowl)
    t0, c0 = time.perf_counter(), time.process_time()
    rng = np.random.default_rng([cfg.seed, k])
    dt = cfg.sim.time_step
    beta = np.asarray(cfg.beta_init, float)
    idx = np.asarray(cfg.perturbed_joints, int) - 1
    speed = np.asarray(cfg.joint_speed_limit, float)
    accel = np.asarray(cfg.joint_accel_limit, float)
    radius = escape_radius(bowl, cfg)
    start = _facts.load().poses[(obj, bowl)].pose7()
    with ArmBowl(bowl, cfg) as w:
        w.reset(beta)
        bp = w.bowl_pose()
        rb = Rotation.from_quat(bp[3:])
        world = np.r_[bp[:3] + rb.apply(start[:3]), (rb * Rotation.from_quat(start[3:])).as_quat()]
        w.add_object(object_model(obj), world)
        lift = float(np.linalg.norm(w.free(w.bowl, world, rb.apply([0.0, 0.0, 1.0]),
                                           f"the start pose of {obj} in bowl {bowl}")))
        c = w.client
        state: dict[str, Any] = {"steps": 0, "err": 0.0}

        def step() -> bool:
            """One step; True when the object has escaped."""
            w.step()
            state["steps"] += 1
            p = np.asarray(c.getBasePositionAndOrientation(w.object)[0])
            if not np.all(np.isfinite(p)):
                raise RuntimeError(f"pybullet diverged in trial {k} of {obj} in bowl {bowl} "
                                   f"after {state['steps']} steps")
            return outside(to_bowl_frame(w.bowl_pose(), p), radius)

        def result(tau: float | None, level: int, conf: int, t_esc: float | None,
                   clipped: int, moved: float | None) -> TrialResult:
            end = to_bowl_frame(w.bowl_pose(), w.object_pose()[:3])
            return TrialResult(k, [cfg.seed, k], tau, tau is None, level, conf, t_esc,
                               state["steps"] * dt, state["steps"], time.perf_counter() - t0,
                               time.process_time() - c0, clipped, moved, lift, state["err"],
                               end.tolist())

        p0 = to_bowl_frame(w.bowl_pose(), w.object_pose()[:3])
        for _ in range(round(cfg.settle_s / dt)):
            if step():
                return result(0.0, 0, -1, 0.0, 0, None)
        moved = float(np.linalg.norm(to_bowl_frame(w.bowl_pose(), w.object_pose()[:3]) - p0))
        t_protocol = state["steps"]
        q = beta.copy()
        clipped = 0
        n_levels = int(math.floor(cfg.tau_max / cfg.tau_step + 1e-9)) + 1
        for level in range(n_levels):
            tau = round(level * cfg.tau_step, 12)
            amp = math.pi * tau / 4.0
            draws = rng.uniform(-1.0, 1.0, size=(cfg.configs_per_level, len(idx))) * amp
            for conf in range(cfg.configs_per_level):
                target = beta.copy()
                target[idx] += draws[conf]
                clipped += int(np.sum(target < w.lower) + np.sum(target > w.upper))
                target = np.minimum(np.maximum(target, w.lower), w.upper)
                delta = target - q
                v, a, duration = trapezoid(delta, speed, accel)
                n_move = math.ceil(duration / dt - 1e-9)
                for i in range(1, n_move + round(cfg.dwell_s / dt) + 1):
                    if i <= n_move + 1:
                        s, sd = profile(i * dt, v, a, duration)
                        w.command(q + s * delta, sd * delta)
                    if step():
                        t_esc = (state["steps"] - t_protocol) * dt
                        return result(tau, level, conf, t_esc, clipped, moved)
                    if i % 24 == 0:
                        s, _ = profile(i * dt, v, a, duration)
                        state["err"] = max(state["err"], float(np.max(np.abs(
                            w.joints() - (q + s * delta)))))

                q = target
        return result(None, n_levels - 1, cfg.configs_per_level - 1, None, clipped, moved)


def _stats(taus: list[float]) -> tuple[float | None, float | None]:
    if not taus:
        return None, None
    a = np.asarray(taus)
    return float(a.mean()), (float(a.std(ddof=1)) if len(a) > 1 else None)


@dataclass
class PerturbationResult:
    """A trial set: one object in one bowl (see the module docstring).

    ``mean`` and ``std`` (sample, ddof = 1) are over the uncensored trials; ``n_censored``
    counts the others. ``wall_s``, ``sim_time_s``, ``steps`` sum over the trials.
    """

    obj: str
    bowl: str
    config: PerturbationConfig
    trials: list[TrialResult]

    @property
    def taus(self) -> list[float | None]:
        return [t.tau for t in self.trials]

    @property
    def mean(self) -> float | None:
        return _stats([t.tau for t in self.trials if t.tau is not None])[0]

    @property
    def std(self) -> float | None:
        return _stats([t.tau for t in self.trials if t.tau is not None])[1]

    @property
    def n_censored(self) -> int:
        return sum(t.censored for t in self.trials)

    @property
    def wall_s(self) -> float:
        return float(sum(t.wall_s for t in self.trials))

    @property
    def sim_time_s(self) -> float:
        return float(sum(t.sim_time_s for t in self.trials))

    @property
    def steps(self) -> int:
        return int(sum(t.steps for t in self.trials))

    @property
    def key(self) -> str:
        return self.config.key(self.obj, self.bowl)

    def summary(self) -> dict:
        """The numbers of a report row."""
        return {"obj": self.obj, "bowl": self.bowl, "n_trials": len(self.trials),
                "tau_mean": self.mean, "tau_std": self.std, "n_censored": self.n_censored,
                "wall_s": self.wall_s, "cpu_s": float(sum(t.cpu_s for t in self.trials)),
                "sim_time_s": self.sim_time_s, "steps": self.steps,
                "sim_to_real": self.sim_time_s / self.wall_s if self.wall_s > 0 else None}

    def to_json(self) -> str:
        d = {"kind": "sfx.perturbation", "version": 1, "key": self.key, "obj": self.obj,
             "bowl": self.bowl, "config": self.config.to_dict(),
             "trials": [asdict(t) for t in self.trials], "summary": self.summary()}
        return json.dumps(d, indent=1, allow_nan=False, default=_jsonable)

    @classmethod
    def from_json(cls, text: str) -> PerturbationResult:
        try:
            d = json.loads(text)
            if d.get("kind") != "sfx.perturbation":
                raise KeyError("kind")
            res = cls(d["obj"], d["bowl"], PerturbationConfig(**d["config"]),
                      [TrialResult(**t) for t in d["trials"]])
        except (KeyError, TypeError, json.JSONDecodeError) as err:
            raise InvalidData("<perturbation json>", str(err), "-", text[:80],
                              "the JSON of PerturbationResult.to_json") from None
        if res.key != d["key"]:
            raise InvalidData("<perturbation json>", "key", "-", d["key"],
                              f"the config's key {res.key}")
        return res


def _jsonable(x: object) -> object:
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"not JSON serialisable: {x!r}")


def run_trials(obj: str, bowl: str, cfg: PerturbationConfig,
               previous: PerturbationResult | None = None, n_jobs: int = 1) -> PerturbationResult:
    """Trials ``0 .. cfg.trials - 1`` of object ``obj`` in bowl ``bowl``.

    ``previous`` (a result with the same :meth:`PerturbationConfig.key`) resumes: its
    trials are kept and only the missing ones run. ``n_jobs`` > 1 runs trials in parallel
    processes (joblib); the results do not depend on it.
    """
    check_point(obj, bowl)
    done: dict[int, TrialResult] = {}
    if previous is not None:
        if previous.key != cfg.key(obj, bowl):
            raise InvalidConfig("previous", previous.key,
                                f"a result of the same config (key {cfg.key(obj, bowl)})")
        done = {t.trial: t for t in previous.trials if t.trial < cfg.trials}
    todo = [k for k in range(cfg.trials) if k not in done]
    for t in _map([(obj, bowl, cfg, k) for k in todo], n_jobs):
        done[t.trial] = t
    res = PerturbationResult(obj, bowl, cfg, [done[k] for k in range(cfg.trials)])
    log.info("%s in %s: tau %s (censored %d) in %.1f s wall", obj, bowl, res.taus,
             res.n_censored, res.wall_s)
    return res


def _one(args: tuple) -> TrialResult:
    return run_trial(*args)


def _map(jobs: list[tuple], n_jobs: int) -> list[TrialResult]:
    if n_jobs == 1 or len(jobs) <= 1:
        return [_one(j) for j in jobs]
    from joblib import Parallel, delayed

    return list(Parallel(n_jobs=n_jobs)(delayed(_one)(j) for j in jobs))


def study_points() -> list[tuple[str, str]]:
    """The 16 (object, bowl) points: the objects in S, M, L, then the tori in S."""
    return [(o, b) for o in _facts.OBJECTS for b in _facts.BOWLS] + [(t, "S") for t in _facts.TORI]


def run_study(cfg: PerturbationConfig, points: list[tuple[str, str]] | None = None,
              n_jobs: int = 1) -> dict[tuple[str, str], PerturbationResult]:
    """Every trial of every point (default :func:`study_points`), trials spread over
    ``n_jobs`` processes."""
    points = study_points() if points is None else points
    for o, b in points:
        check_point(o, b)
    jobs = [(o, b, cfg, k) for o, b in points for k in range(cfg.trials)]
    out = _map(jobs, n_jobs)
    res = {}
    for i, (o, b) in enumerate(points):
        res[(o, b)] = PerturbationResult(o, b, cfg, out[i * cfg.trials:(i + 1) * cfg.trials])
    return res


# ----------------------------------------------------------------------------- result store

STORE_FOLDER = "perturbation"
"""Trial sets live in ``<store>/perturbation/<key>.json`` (16 hex digits of
:meth:`PerturbationConfig.key`), beside the escape runs' ``<store>/<scenario>/<20 hex
digits>.json``: :class:`sfx.store.ResultStore` does not list them, and its keys are
unchanged."""


def stored_path(store: str | Path, obj: str, bowl: str, cfg: PerturbationConfig) -> Path:
    """Where the trial set of ``obj`` in ``bowl`` under ``cfg`` is stored."""
    return Path(store) / STORE_FOLDER / f"{cfg.key(obj, bowl)}.json"


def run_stored(obj: str, bowl: str, cfg: PerturbationConfig, store: str | Path = "results",
               n_jobs: int = 1, force: bool = False) -> PerturbationResult:
    """One trial set through the result store: the stored record of the same key
    (:meth:`PerturbationConfig.key`: every field but ``name`` and ``trials``) is read and
    only its missing trials run, ``n_jobs`` at a time, the record rewritten (atomically)
    after each batch, so that a killed run resumes where it stopped; ``force`` runs
    every trial again. A record with more trials than ``cfg.trials`` answers with its
    first ``cfg.trials`` and is left as it is."""
    from sfx.store import write_atomic

    check_point(obj, bowl)
    path = stored_path(store, obj, bowl, cfg)
    previous = None
    if path.exists() and not force:
        previous = PerturbationResult.from_json(path.read_text())
    have = {t.trial for t in previous.trials} if previous is not None else set()
    todo = [k for k in range(cfg.trials) if k not in have]
    if not todo and previous is not None:
        keep = [t for t in previous.trials if t.trial < cfg.trials]
        return PerturbationResult(obj, bowl, cfg, sorted(keep, key=lambda t: t.trial))
    step = max(int(n_jobs), 1)
    for i in range(0, len(todo), step):
        batch = todo[i:i + step]
        new = _map([(obj, bowl, cfg, k) for k in batch], n_jobs)
        old = [] if previous is None else list(previous.trials)
        trials = sorted(old + new, key=lambda t: t.trial)
        previous = PerturbationResult(obj, bowl, cfg, trials)
        write_atomic(path, previous.to_json())
    assert previous is not None
    return PerturbationResult(obj, bowl, cfg,
                              [t for t in previous.trials if t.trial < cfg.trials])


def stored_study(cfg: PerturbationConfig, store: str | Path = "results",
                 points: list[tuple[str, str]] | None = None, n_jobs: int = 1,
                 ) -> dict[tuple[str, str], PerturbationResult]:
    """:func:`run_stored` for every point (default :func:`study_points`), one point after
    the other (its missing trials ``n_jobs`` at a time), each record written as its
    trials finish: a killed study resumes at the trial where it stopped."""
    points = study_points() if points is None else points
    for o, b in points:
        check_point(o, b)
    return {(o, b): run_stored(o, b, cfg, store, n_jobs) for o, b in points}


def main(argv: list[str] | None = None) -> int:
    """``python -m sfx.bowls.perturbation [--profile quick] [--point S/tennis_ball ...]
    [--store results] [--jobs 2] [overrides ...]``: the trial sets of the given points
    (default all 16; a point is ``<bowl>/<object>`` or ``<torus>``, e.g. ``S/torus_45``)
    through the result store; prints one JSON summary line per point."""
    import argparse
    import sys

    from sfx.errors import SfxError

    ap = argparse.ArgumentParser(prog="python -m sfx.bowls.perturbation",
                                 description=main.__doc__)
    ap.add_argument("--profile", default="quick", help="conf/perturbation/<profile>.yaml")
    ap.add_argument("--point", action="append", default=None,
                    help="<bowl>/<object>, e.g. S/tennis_ball (repeatable; default: all 16)")
    ap.add_argument("--store", default="results")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("overrides", nargs="*", help="config overrides, e.g. trials=4 tau_step=0.06")
    a = ap.parse_args(argv)
    try:
        cfg = load_config(a.profile, a.overrides)
        points = None
        if a.point:
            points = []
            for p in a.point:
                bowl, _, obj = p.partition("/")
                check_point(obj, bowl)
                points.append((obj, bowl))
        res = stored_study(cfg, a.store, points, a.jobs)
    except SfxError as err:
        sys.stderr.write(f"error: {err}\n")
        return 2
    for r in res.values():
        sys.stdout.write(json.dumps(r.summary(), default=_jsonable) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
