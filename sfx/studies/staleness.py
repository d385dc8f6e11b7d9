"""Are the committed reports what the code produces? One representative run per study,
re-run and compared with the committed tables.

Each study declares a :class:`Check`: which committed table (a CSV under ``reports/``),
which row of it, the store key the row's run must have (``config_hash``: a changed
default, profile or scenario makes it differ, without running anything) and how to
recompute the row's numbers (one run at the committed profile's budget, or a table
computed from the configs). :func:`compare` reports every cell that differs at the
precision the table printed it with; ``tests/studies/test_staleness.py`` runs every check
(the key check in the fast suite, the re-run in the slow one), so reports that the code
no longer produces fail CI.

With iteration budgets (profiles ``smoke`` and ``quick``) a run is bit-identical on any
machine of this kind and under any load, so equality at the printed precision is the
right test. A study on wall-clock budgets cannot be checked this way.

How a study adds its check: write a factory ``(profile) -> Check`` beside the study (the
run's overrides from the same function the study's notebook uses, so that they cannot
drift apart), and register it in :data:`CHECKS` under the notebook's name::

    def _band_check(profile: str) -> Check:
        from sfx.studies import quantitative as q
        from sfx.studies.budgets import study_budget

        o = q.grid_overrides("band", [6], [q.BITSTAR_SFX], study_budget(profile, "band"),
                             [0], store="")[0]
        return run_check("band", "band/runs.csv", {"method": q.BITSTAR_SFX[0],
                         "frame": 6, "seed": 0}, o, RUN_COLUMNS)

    CHECKS["band"] = _band_check
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from sfx.result import EscapeResult


@dataclass(frozen=True)
class Check:
    """One committed row and how to recompute it.

    Attributes
    ----------
    study : the notebook's name (its reports are under ``reports/<study>/``).
    table : the committed CSV, relative to ``reports/``.
    row : column -> value selecting exactly one row of the table.
    fresh : recomputes the checked columns of the row (column -> value).
    key : the store key the row's ``config_hash`` must equal (None: no run behind it).
    slow : ``fresh`` runs a planner (seconds to a minute).
    """

    study: str
    table: str
    row: Mapping[str, Any]
    fresh: Callable[[], Mapping[str, Any]]
    key: Callable[[], str] | None = None
    slow: bool = True
    note: str = field(default="")


def run_check(study: str, table: str, row: Mapping[str, Any], overrides: Sequence[str],
              columns: Mapping[str, str | Callable[[EscapeResult], Any]],
              note: str = "") -> Check:
    """A check whose row is one run: ``overrides`` (the study's own, the store left out)
    are composed and run; ``columns`` maps each checked column to an attribute of the
    :class:`~sfx.result.EscapeResult` or a function of it."""
    o = [x for x in overrides if not x.startswith("store=")]

    def fresh() -> dict[str, Any]:
        from sfx.config import compose
        from sfx.run import run

        r = run(compose(["~tuned", "~tuned_planner", *o, "store="]))
        return {c: (f(r) if callable(f) else getattr(r, f)) for c, f in columns.items()}

    def key() -> str:
        from sfx.config import compose
        from sfx.run import resolve_frame
        from sfx.store import config_key

        return config_key(resolve_frame(compose(["~tuned", "~tuned_planner", *o])))

    return Check(study, table, dict(row), fresh, key, True, note)


RUN_COLUMNS: dict[str, str | Callable[[EscapeResult], Any]] = {
    "escape_energy": "escape_energy", "certified": "certified", "iterations": "iterations",
    "validity_checks": "n_validity_checks",
}
"""The columns of a run row that the studies' ``*_runs.csv`` tables share."""


def committed_profile(reports: str | Path, study: str) -> str:
    """The profile the committed reports of ``study`` were made with (its summary.json)."""
    return json.loads((Path(reports) / study / "summary.json").read_text())["profile"]


def committed_row(reports: str | Path, check: Check) -> dict[str, str]:
    """The row of the committed table as printed (strings)."""
    df = pd.read_csv(Path(reports) / check.table, dtype=str, keep_default_na=False)
    sel = df
    for k, v in check.row.items():
        if sel.empty:  # (an empty object-dtype mask would select columns, not rows)
            break
        sel = sel[sel[k].map(lambda s, v=v: same(s, v)).astype(bool)]
    if len(sel) != 1:
        raise LookupError(f"{check.table}: {len(sel)} rows match {dict(check.row)} "
                          "(exactly one must)")
    return dict(sel.iloc[0])


def same(printed: str, value: Any) -> bool:
    """Whether ``value`` prints as ``printed`` at ``printed``'s precision (decimals, or
    significant digits in exponent notation); booleans, integers, strings exactly."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return printed in ("", "nan", "NaN", "None")
    if isinstance(value, bool):
        return printed == str(value)
    if isinstance(value, int) and not isinstance(value, bool):
        try:
            return float(printed) == value
        except ValueError:
            return False
    if isinstance(value, float):
        try:
            p = float(printed)
        except ValueError:
            return False
        if math.isinf(value) or math.isinf(p):
            return p == value
        text = printed.strip().lower()
        if "e" in text:
            mant = text.split("e")[0].lstrip("+-")
            digits = len(mant.replace(".", "").lstrip("0")) or 1
            return float(f"{value:.{digits - 1}e}") == p
        decimals = len(text.split(".")[1]) if "." in text else 0
        return f"{value:.{decimals}f}" == f"{p:.{decimals}f}"
    return printed == str(value)


def compare(check: Check, reports: str | Path, run_fresh: bool = True) -> list[str]:
    """Every difference between the committed row and what the code gives now (empty:
    the committed reports are current). ``run_fresh=False`` checks the store key only."""
    row = committed_row(reports, check)
    out = []
    if check.key is not None:
        key = check.key()
        if row.get("config_hash") != key:
            out.append(f"{check.table} {dict(check.row)}: config_hash {row.get('config_hash')}"
                       f" committed, {key} now (the run's config changed)")
    if run_fresh:
        for col, value in check.fresh().items():
            if col not in row:
                out.append(f"{check.table}: no column {col!r}")
            elif not same(row[col], value):
                out.append(f"{check.table} {dict(check.row)}: {col} = {row[col]} committed, "
                           f"{value!r} now")
    return out


# ----------------------------------------------------------------------------- the checks


def _gamma(profile: str) -> Check:
    from sfx.studies import gamma
    from sfx.studies.budgets import study_budget

    o = gamma.run_overrides(0, 0.0, 0, study_budget(profile, "gamma"), store="")
    return run_check("gamma", "gamma/gamma_runs.csv", {"gamma": 0.0, "instance": 0, "seed": 0},
                     o, {"C_e": "escape_energy", "C_l": "path_length",
                         "certified": "certified", "iterations": "iterations"})


def _fixed(profile: str) -> Check:
    from sfx.studies import fixed
    from sfx.studies.budgets import study_budget

    o = fixed.run_overrides("binary", "rrt", 0, study_budget(profile, "fixed"), store="")
    cols = {**RUN_COLUMNS,
            "lower_bound": "lower_bound",
            "iterations_to_2pct": lambda r: fixed.reach(r, 1.02 * 0.85, "iterations")}
    return run_check("fixed_instance", "fixed_instance/runs.csv",
                     {"estimator": "binary", "planner": "rrt", "seed": 0}, o, cols)


def _hook(profile: str) -> Check:
    from sfx.studies import quantitative as q
    from sfx.studies.budgets import study_budget

    o = q.grid_overrides("hook", [13], [q.BITSTAR_SFX], study_budget(profile, "hook_b"), [0],
                         store="")[0]
    return run_check("hook", "hook/frame_b_runs.csv",
                     {"method": q.BITSTAR_SFX[0], "frame": 13, "seed": 0}, o, RUN_COLUMNS,
                     note="frame B, sfx's recommended configuration (seed path and refinement)")


def _band(profile: str) -> Check:
    """Band n_b = 5, plain BIT* (the study's first series), at the profile's iterations.

    Not sfx's series (the compiled roadmap from the seed path): its runs were bit-identical
    on one CPU model under any load, but not across models. Measured: the committed
    n_b = 5 row made on an Intel Xeon (0.0756593 J, 469 385 checks) came out 0.0862466 J
    (617 176 checks) on an AMD EPYC at the same commit, config and 1 000 000 samples, while
    every BIT* row was equal bit for bit: over a million samples a last-bit difference
    changes which edges the roadmap keeps. :mod:`sfx.floatenv` now pins the kernels numpy
    and OpenBLAS choose by CPU (the likely cause; numba's code is IEEE-exact on any
    instruction set), but that has only been checked on one CPU model, so this check stays
    on the BIT* row."""
    from sfx.studies import quantitative as q
    from sfx.studies.budgets import profile_config

    prof = profile_config(profile)
    o = q.grid_overrides("band", [2], [q.BITSTAR], prof.band_time_s, [0], store="",
                         iterations=prof.band_iterations)[0]
    return run_check("band", "band/runs.csv", {"method": q.BITSTAR[0], "frame": 2, "seed": 0},
                     o, RUN_COLUMNS, note="n_b = 5, plain BIT* (the roadmap's runs are not "
                     "bit-identical across CPU models)")


def _scenarios_table(profile: str) -> Check:
    from sfx.studies import scenario_table as st

    def fresh() -> dict[str, Any]:
        r = st.scenario_row("hook", profile)
        return {k: r[k] for k in ("dof", "runtime_s", "iterations", "runs", "spb", "frames")}

    return Check("scenarios_table", "scenarios_table/tab-scenarios.csv", {"scenario": "hook"},
                 fresh, None, slow=False)


def _physical(profile: str) -> Check:
    from sfx.config import compose
    from sfx.studies import experiment as ex
    from sfx.studies.scenarios import overrides

    method, time_s, _ = ex.method(compose([f"profile={profile}"]).profile, "phys")
    o = overrides("bowl", 0, method[1], method[2], time_s, 0, "", method[3])
    return run_check("physical", "physical/bowl_runs.csv",
                     {"method": method[0], "frame": 0, "seed": 0}, o, RUN_COLUMNS,
                     note="the tennis ball in bowl S, from its scripted escape")


CHECKS: dict[str, Callable[[str], Check]] = {
    "gamma": _gamma, "fixed_instance": _fixed, "hook": _hook, "band": _band,
    "scenarios_table": _scenarios_table, "physical": _physical,
}
"""Notebook name -> factory of its check at a profile (see the module docstring)."""
