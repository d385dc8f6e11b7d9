"""A study's budget from a profile: the one way studies turn ``conf/profile/*.yaml`` into
run overrides.

Profiles ``smoke`` and ``quick`` give iteration budgets, so that a run's result depends
on the commit, the config and the seed only, not on the machine's speed or load (the
time budget stays as a generous safety net that must not bind); ``paper`` gives the
paper's wall-clock budgets (200-600 s per run). A study reads its budget with
:func:`study_budget` and builds every run's overrides with :meth:`StudyBudget.overrides`.

Convention for the profile's keys (:class:`sfx.config.ProfileConfig`), for a study with
the key prefix ``p`` (:data:`PREFIXES`: ``""`` for the gamma study, ``fixed_``,
``hook_``, ``hook_b_``, ``band_``, ``qual_``, ``phys_``, ``tori_``):

``{p}time_s``
    the wall-clock budget per run (s); with ``{p}iterations`` set, the safety net.
``{p}iterations``
    planner iterations per run, by method: the planner's name for the optimal estimator
    (``bitstar``, ``rrtstar``, ``informed_rrtstar``, ``sorrtstar``) and ``conservative``
    / ``binary`` for the sublevel searches (their total over all RRT searches). Empty
    (the default): wall-clock budgets.
``{p}iterations_per_search``
    iterations of each RRT search of the conservative and binary searches (Algo. 1, 2),
    instead of ``estimator.iteration_time_s``.
``{p}seeds`` and the study's own keys (frame steps, instances) are read by the study.

A study adopts the pattern by adding its keys to ``ProfileConfig`` and the profiles,
registering its prefix in :data:`PREFIXES` and calling
``study_budget(profile, "<study>").overrides(estimator, planner)`` for every run.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from sfx.errors import InvalidConfig, UnknownName

PREFIXES: dict[str, str] = {
    "gamma": "", "fixed": "fixed_", "hook": "hook_", "hook_b": "hook_b_", "band": "band_",
    "qual": "qual_", "phys": "phys_", "tori": "tori_",
}
"""Study name -> prefix of its keys in :class:`sfx.config.ProfileConfig`."""

SUBLEVEL = ("conservative", "binary")
"""Estimators whose searches take ``estimator.iterations_per_search``."""

LABELS = {"bitstar": "BIT*", "rrtstar": "RRT*", "informed_rrtstar": "Informed RRT*",
          "sorrtstar": "SORRT*", "conservative": "conservative", "binary": "binary"}


def method_key(estimator: str, planner: str | None) -> str:
    """The key of a method in ``{p}iterations``: the planner of the optimal estimator,
    else the estimator's name."""
    return str(planner) if estimator == "optimal" else estimator


@dataclass(frozen=True)
class StudyBudget:
    """The budget of one study at one profile.

    Attributes
    ----------
    study, profile : names.
    time_s : wall-clock budget per run (s); the safety net when ``iterations`` is set.
    iterations : planner iterations per run by method key (:func:`method_key`); empty
        for wall-clock budgets.
    iterations_per_search : iterations of each RRT search (conservative, binary).
    """

    study: str
    profile: str
    time_s: float
    iterations: Mapping[str, int] = field(default_factory=dict)
    iterations_per_search: int | None = None

    @property
    def deterministic(self) -> bool:
        """Iteration budgets: the same commit, config and seed give the same result."""
        return bool(self.iterations)

    @property
    def axis(self) -> str:
        """What a convergence plot's x axis is: ``iterations`` (iteration budgets) or
        ``time_s``."""
        return "iterations" if self.deterministic else "time_s"

    def _key(self, name: str) -> str:
        return f"profile.{PREFIXES[self.study]}{name}"

    def run_iterations(self, estimator: str, planner: str | None) -> int | None:
        """The iteration budget of one method (None: wall-clock budget)."""
        if not self.deterministic or estimator == "grid":
            return None
        key = method_key(estimator, planner)
        if key not in self.iterations:
            raise InvalidConfig(self._key("iterations"), dict(self.iterations),
                                f"an iteration budget for {key!r} (profile {self.profile})")
        return int(self.iterations[key])

    def overrides(self, estimator: str, planner: str | None) -> list[str]:
        """The budget overrides of one run of ``estimator`` (with ``planner``)."""
        if estimator == "grid":
            return []
        out = [f"budget.time_s={self.time_s}"]
        it = self.run_iterations(estimator, planner)
        if it is not None:
            out.append(f"budget.iterations={it}")
            if estimator in SUBLEVEL:
                if self.iterations_per_search is None:
                    raise InvalidConfig(self._key("iterations_per_search"), None,
                                        "a positive integer with iteration budgets (the "
                                        "conservative and binary searches' RRT searches)")
                out.append(f"estimator.iterations_per_search={self.iterations_per_search}")
        return out

    def describe(self, methods: Sequence[tuple[str, str | None]] = ()) -> str:
        """The budget in words: ``BIT* 60000 iterations, ... per run (time limit 60 s as
        a safety net)`` or ``10 s per run``."""
        if not self.deterministic:
            return f"{self.time_s:g} s per run"
        keys = [method_key(e, p) for e, p in methods if e != "grid"] or list(self.iterations)
        keys = list(dict.fromkeys(keys))
        parts = [f"{LABELS.get(k, k)} {self.run_iterations(*_split(k))}" for k in keys]
        per = ""
        if any(k in SUBLEVEL for k in keys):
            per = f", {self.iterations_per_search} per RRT search"
        return (f"iteration budgets per run: {', '.join(parts)}{per} (time limit "
                f"{self.time_s:g} s as a safety net)")

    def as_dict(self) -> dict[str, Any]:
        """For a study's ``summary.json``."""
        return {"profile": self.profile, "time_s": self.time_s,
                "iterations": dict(self.iterations),
                "iterations_per_search": self.iterations_per_search,
                "deterministic": self.deterministic}


def _split(key: str) -> tuple[str, str | None]:
    return (key, None) if key in SUBLEVEL else ("optimal", key)


def profile_config(profile: Any) -> Any:
    """A :class:`sfx.config.ProfileConfig` from a name or itself."""
    if isinstance(profile, str):
        from sfx.config import compose

        return compose([f"profile={profile}"]).profile
    return profile


def as_budget(budget: StudyBudget | float, study: str) -> StudyBudget:
    """A :class:`StudyBudget` from itself or from seconds per run (a wall-clock budget)."""
    if isinstance(budget, StudyBudget):
        return budget
    return StudyBudget(study=study, profile="custom", time_s=float(budget))


def study_budget(profile: Any, study: str) -> StudyBudget:
    """The budget of ``study`` at ``profile`` (a name or a ``ProfileConfig``); keys a
    profile does not have yet mean wall-clock budgets (see the module docstring)."""
    if study not in PREFIXES:
        raise UnknownName("study", study, PREFIXES)
    prof = profile_config(profile)
    p = PREFIXES[study]
    iterations = getattr(prof, f"{p}iterations", None) or {}
    if isinstance(iterations, int):  # one integer (band, fig-qual): the optimal estimator's
        iterations = {k: iterations for k in ("bitstar", "rrtstar", "informed_rrtstar",
                                               "sorrtstar")}
    return StudyBudget(study=study, profile=prof.name, time_s=float(getattr(prof, f"{p}time_s")),
                       iterations={str(k): int(v) for k, v in dict(iterations).items()},
                       iterations_per_search=getattr(prof, f"{p}iterations_per_search", None))
