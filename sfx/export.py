"""Export a result store: a table (parquet or CSV) and OMPL benchmark logs.

    python -m sfx.export results --out runs.parquet                 # every run, one row each
    python -m sfx.export results --out hook-B.log --scenario hook --frame B

**The table** (:func:`to_table`, :func:`export_table`) has one row per stored run and
these columns, in this order (units in brackets; NaN where a value does not exist):

==================  ========  ====================================================
column              dtype     meaning
==================  ========  ====================================================
config_hash         str       the run's store key (hash of its config)
scenario            str       scenario name (``hook``, ``ellipses``, ...)
frame               int64     frame index
frame_label         str       frame label (``B``, ``S/tennis_ball``; "" if none)
estimator           str       ``optimal``, ``conservative``, ``binary``, ``grid``
planner             str       OMPL planner (``bitstar``, ``rrt``, ...; "" for grid)
seed                int64     the run's seed
escape_energy       float64   certified upper bound [J]; inf: no certified path
certified           bool      the returned path passed the dense re-check
normalised          float64   escape_energy / energy_scale [unit]
unit                str       reporting unit of ``normalised`` (``J``, ``dm``)
energy_scale        float64   divisor of ``normalised`` [J per unit]
reference           float64   the scenario's reference escape energy [J]
e_start             float64   energy of the start [J]
lower_bound         float64   lower bound where the method has one [J]
lower_bound_kind    str       ``certified`` (grid), ``probabilistic`` (binary), ""
planner_cost        float64   the planner's own best cost, uncertified [J]
gamma               float64   hybrid-cost weight of the path length [J per unit]
path_length         float64   C-space length of the certified path
hybrid_cost         float64   escape_energy + gamma path_length [J]
first_solution_s    float64   time of the first finite cost in the trace [s]
wall_time_s         float64   wall time of the run [s]
iterations          int64     planner iterations
n_validity_checks   int64     state validity checks (certificate included)
n_motion_checks     int64     motion (edge) checks
n_edges             int64     edge energies computed
budget_time_s       float64   the run's wall-time budget [s]
budget_iterations   Int64     the run's iteration budget (<NA>: none)
planner_overrun     bool      the planner overran its deadline and was stopped
certificate_note    str       why a path failed certification ("" if it passed)
config              str       the run's whole config as JSON
==================  ========  ====================================================

CSV files hold the same columns; ``inf`` is written as ``inf``, missing values as empty
fields (``pd.read_csv`` reads both back as floats).

**OMPL benchmark logs** (:func:`export_ompl_log`) are the text format that OMPL's
``Benchmark::saveResultsToStream`` writes and ``ompl_benchmark_statistics.py`` reads into
the SQLite database that Planner Arena opens. One log file is one experiment: runs are
grouped by (scenario, frame, scenario config) into experiments and by (estimator, planner,
settings) into "planners" (the settings are the planner's common properties). Properties per run:
``best cost REAL`` (= escape_energy, J; ``inf`` when no certified path, read as NULL),
``certified BOOLEAN``, ``iterations INTEGER``, ``lower bound REAL``, ``motion checks
INTEGER``, ``planner cost REAL``, ``seed INTEGER``, ``solved BOOLEAN``, ``status ENUM``
(OMPL's planner status: exact solution or timeout), ``time REAL`` (wall time, s),
``validity checks INTEGER`` (states checked: the validity checker's calls, the end state
of every motion check, which OMPL's motion validators check too, and the certificate's
checks; RRT-type planners check new states through motions only); and the anytime
progress (``best cost REAL``: the best certified bound so far, J; ``iterations INTEGER``:
the planner iterations last recorded; ``time REAL``, s), sampled every
``budget.trace_interval_s`` (OMPL's benchmarks sample every 0.05 s) from the first
certified bound to the end of the run, so that no sample is NULL (Planner Arena's
progress view fails on NULL values); a run without a certified path has no progress
rows. The experiment's header records the
largest time budget, the number of runs of the largest planner, the total wall time, and
the smallest seed (each run's own seed is a property); sfx records no host name and no
memory limit (``UNKNOWN``, 0 MB), and the date is the export's.
"""

from __future__ import annotations

import argparse
import datetime as dt
import hashlib
import json
import math
import os
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from sfx.errors import InvalidConfig, SfxError
from sfx.result import EscapeResult
from sfx.store import ResultStore

COLUMNS: dict[str, str] = {
    "config_hash": "str", "scenario": "str", "frame": "int64", "frame_label": "str",
    "estimator": "str", "planner": "str", "seed": "int64", "escape_energy": "float64",
    "certified": "bool", "normalised": "float64", "unit": "str", "energy_scale": "float64",
    "reference": "float64", "e_start": "float64", "lower_bound": "float64",
    "lower_bound_kind": "str", "planner_cost": "float64", "gamma": "float64",
    "path_length": "float64", "hybrid_cost": "float64", "first_solution_s": "float64",
    "wall_time_s": "float64", "iterations": "int64", "n_validity_checks": "int64",
    "n_motion_checks": "int64", "n_edges": "int64", "budget_time_s": "float64",
    "budget_iterations": "Int64", "planner_overrun": "bool", "certificate_note": "str",
    "config": "str",
}
"""The table's columns and their pandas dtypes (see the module docstring)."""

TABLE_SUFFIXES = (".parquet", ".csv")
LOG_SUFFIX = ".log"

OMPL_STATUS = ("Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type",
               "Timeout", "Approximate solution", "Exact solution", "Crash", "Abort",
               "Infeasible")
"""OMPL's ``PlannerStatus`` names, in the order of its enum (the log's ``status`` type)."""
_EXACT, _TIMEOUT = OMPL_STATUS.index("Exact solution"), OMPL_STATUS.index("Timeout")

_NOT_SETTINGS = {"scenario", "frame", "seed", "store", "force", "profile", "frames_dir"}
"""Config entries that are not a planner's settings (they vary within an experiment or do
not change results)."""


# ----------------------------------------------------------------------------- the table


def _nan(v: float | None) -> float:
    return math.nan if v is None else float(v)


def _first_solution_s(r: EscapeResult) -> float:
    return next((float(t) for t, _, c in r.trace if math.isfinite(c)), math.nan)


def row(r: EscapeResult) -> dict:
    """The table row of one result (the columns of :data:`COLUMNS`)."""
    budget = r.config.get("budget", {}) if r.config else {}
    return {
        "config_hash": r.config_hash, "scenario": r.scenario, "frame": int(r.frame),
        "frame_label": r.frame_label, "estimator": r.estimator, "planner": r.planner or "",
        "seed": int(r.seed), "escape_energy": float(r.escape_energy),
        "certified": bool(r.certified), "normalised": float(r.escape_energy) / r.energy_scale,
        "unit": r.unit, "energy_scale": float(r.energy_scale), "reference": _nan(r.reference),
        "e_start": float(r.e_start), "lower_bound": _nan(r.lower_bound),
        "lower_bound_kind": r.lower_bound_kind or "", "planner_cost": float(r.planner_cost),
        "gamma": float(r.gamma), "path_length": _nan(r.path_length),
        "hybrid_cost": _nan(r.hybrid_cost), "first_solution_s": _first_solution_s(r),
        "wall_time_s": float(r.wall_time_s), "iterations": int(r.iterations),
        "n_validity_checks": int(r.n_validity_checks),
        "n_motion_checks": int(r.n_motion_checks), "n_edges": int(r.n_edges),
        "budget_time_s": _nan(budget.get("time_s")),
        "budget_iterations": budget.get("iterations"),
        "planner_overrun": bool(r.planner_overrun), "certificate_note": r.certificate_note,
        "config": json.dumps(r.config, sort_keys=True, default=str),
    }


def _fits(r: dict) -> bool:
    """A row whose integer columns fit int64 (a seed of 20 digits does not)."""
    return all(v is None or -2**63 <= int(v) < 2**63 for k, v in r.items()
               if COLUMNS[k] in ("int64", "Int64"))


def results_table(results: Iterable[EscapeResult],
                  skipped: list[tuple[str, str]] | None = None) -> pd.DataFrame:
    """The table of ``results`` (columns and dtypes of :data:`COLUMNS`), sorted by
    scenario, frame, estimator, planner, seed and store key. A result whose row cannot be
    made (a value of the wrong type, an integer beyond int64) is left out and listed in
    ``skipped`` as (store key, reason)."""
    rows = []
    for r in results:
        try:
            values = row(r)
            if not _fits(values):
                raise OverflowError("an integer column beyond int64")
        except (TypeError, ValueError, OverflowError, AttributeError) as err:
            if skipped is None:
                raise
            skipped.append((r.config_hash, f"{type(err).__name__}: {err}"))
            continue
        rows.append(values)
    df = pd.DataFrame(rows, columns=list(COLUMNS))
    df = df.astype(COLUMNS)
    keys = ["scenario", "frame", "estimator", "planner", "seed", "config_hash"]
    return df.sort_values(keys, kind="stable").reset_index(drop=True)


def select(results: Iterable[EscapeResult], scenario: str | None = None,
           frame: int | str | None = None) -> list[EscapeResult]:
    """The results of ``scenario`` (any if None) at ``frame`` (an index or a label)."""
    out = [r for r in results if scenario is None or r.scenario == scenario]
    if frame is not None:
        f = str(frame)
        out = [r for r in out if str(r.frame) == f or r.frame_label == f]
    return out


def load_results(store_dir: str | Path, scenario: str | None = None,
                 frame: int | str | None = None,
                 bad: list[tuple[Path, str]] | None = None) -> list[EscapeResult]:
    """The stored results of ``store_dir`` (filtered as :func:`select`); none is an error.
    Unreadable entries are skipped and listed in ``bad`` as (path, reason)."""
    store = ResultStore(store_dir)
    if not store.root.is_dir():
        raise InvalidConfig("store", str(store_dir), "a folder holding a result store")
    out = select(store.results(bad), scenario, frame)
    if not out:
        what = "" if scenario is None and frame is None else (
            f" of scenario {scenario or 'any'} at frame {'any' if frame is None else frame}")
        raise InvalidConfig("store", str(store_dir), f"a result store holding runs{what}; "
                            f"it holds {len(store.entries())} run(s)")
    return out


def to_table(store_dir: str | Path, scenario: str | None = None,
             frame: int | str | None = None,
             skipped: list[tuple[str, str]] | None = None) -> pd.DataFrame:
    """One row per run of the store (columns of :data:`COLUMNS`, see the module docstring).
    Bad entries (unreadable files, rows that cannot be made) are left out and listed in
    ``skipped`` as (path or key, reason)."""
    bad: list[tuple[Path, str]] = []
    results = load_results(store_dir, scenario, frame, bad)
    rows: list[tuple[str, str]] = []
    df = results_table(results, rows)
    if skipped is not None:
        skipped += [(str(p), why) for p, why in bad] + rows
    return df


def check_output(path: Path, suffixes: tuple[str, ...]) -> None:
    """Refuse an output path that is a folder, has the wrong suffix or cannot be written
    (before any work)."""
    if path.is_dir():
        raise InvalidConfig("--out", str(path), "a file name (this is an existing folder): "
                            f"e.g. {path / ('runs' + suffixes[0])}")
    if path.suffix not in suffixes:
        raise InvalidConfig("--out", str(path), f"a file ending in {' or '.join(suffixes)}")
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise InvalidConfig("--out", str(path), f"a path in a writable folder ({parent} is "
                            "not one)")


def export_table(store_dir: str | Path, path: str | Path, scenario: str | None = None,
                 frame: int | str | None = None,
                 skipped: list[tuple[str, str]] | None = None) -> Path:
    """Write :func:`to_table` to ``path``: parquet or CSV by its suffix."""
    path = Path(path)
    check_output(path, TABLE_SUFFIXES)
    return write_table(to_table(store_dir, scenario, frame, skipped), path)


def _replace_atomic(path: Path, write) -> None:
    """``write(tmp)`` then rename ``tmp`` onto ``path``; the temporary is removed if
    either fails."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_table(df: pd.DataFrame, path: Path) -> Path:
    """Write ``df`` atomically (a temporary file renamed into place) as parquet or CSV."""
    if path.suffix == ".parquet":
        _replace_atomic(path, lambda tmp: df.to_parquet(tmp, index=False))
    else:
        _replace_atomic(path, lambda tmp: df.to_csv(tmp, index=False, float_format="%.17g"))
    return path


# ----------------------------------------------------------------------------- OMPL logs


RUN_PROPERTIES: tuple[tuple[str, str], ...] = (
    ("best cost", "REAL"), ("certified", "BOOLEAN"), ("iterations", "INTEGER"),
    ("lower bound", "REAL"), ("motion checks", "INTEGER"), ("planner cost", "REAL"),
    ("seed", "INTEGER"), ("solved", "BOOLEAN"), ("status", "ENUM"), ("time", "REAL"),
    ("validity checks", "INTEGER"),
)
"""Per-run properties of the log, sorted by name as OMPL writes them."""

PROGRESS_PROPERTIES: tuple[tuple[str, str], ...] = (
    ("best cost", "REAL"), ("iterations", "INTEGER"), ("time", "REAL"))
"""Progress properties (the anytime trace), sorted by name as OMPL writes them."""


def _num(v: float | int | bool | None) -> str:
    """A value as OMPL writes it: booleans 0/1, ``inf``/``nan`` spelled out, none empty."""
    if v is None:
        return ""
    if isinstance(v, bool | np.bool_):
        return str(int(v))
    if isinstance(v, int | np.integer):
        return str(int(v))
    v = float(v)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def _run_values(r: EscapeResult) -> dict[str, float | int | bool | None]:
    return {
        "best cost": r.escape_energy, "certified": r.certified, "iterations": r.iterations,
        "lower bound": r.lower_bound, "motion checks": r.n_motion_checks,
        "planner cost": r.planner_cost, "seed": r.seed, "solved": r.found,
        "status": _EXACT if r.found else _TIMEOUT, "time": r.wall_time_s,
        "validity checks": validity_checks(r),
    }


def validity_checks(r: EscapeResult) -> int:
    """States checked in a run, as OMPL counts them: the validity checker's calls plus the
    end state of every motion check (RRT, RRT* and their kin validate new states through
    ``checkMotion`` only, so the checker alone saw just the goal samples)."""
    return int(r.n_validity_checks) + int(r.n_motion_checks)


def progress_samples(r: EscapeResult, interval_s: float | None = None
                     ) -> list[tuple[float, float, int]]:
    """Rows ``(time_s, best certified bound, iterations)`` every ``interval_s`` (default:
    the run's ``budget.trace_interval_s``) from the first certified bound to the end of
    the run (one row at the end for a run shorter than that); none without a bound.

    The bound is the certified one (``bound_trace``, closed by ``escape_energy``); the
    iterations are the planner's last recorded count at that time (the anytime trace).
    """
    if interval_s is None:
        interval_s = float((r.config or {}).get("budget", {}).get("trace_interval_s", 0.05))
    bounds = [(float(t), float(c)) for t, c in r.bound_trace if math.isfinite(c)]
    if not bounds:
        bounds = [(float(t), float(c)) for t, _, c in r.trace if math.isfinite(c)]
    end = float(r.wall_time_s)
    if math.isfinite(r.escape_energy):
        bounds.append((max(end, bounds[-1][0] if bounds else end), float(r.escape_energy)))
    if not bounds:
        return []
    bounds.sort()
    end = max(end, bounds[-1][0])
    t_b = np.array([b[0] for b in bounds])
    c_b = np.minimum.accumulate(np.array([b[1] for b in bounds]))
    t_i = np.array([float(t) for t, _, _ in r.trace] + [end])
    n_i = np.array([int(it) for _, it, _ in r.trace] + [int(r.iterations)])
    order = np.argsort(t_i, kind="stable")
    t_i, n_i = t_i[order], np.maximum.accumulate(n_i[order])
    k0, k1 = math.ceil(t_b[0] / interval_s - 1e-9), math.floor(end / interval_s + 1e-9)
    times = [round(k * interval_s, 9) for k in range(k0, k1 + 1)] or [end]
    rows = []
    for t in times:
        cb = c_b[max(0, int(np.searchsorted(t_b, t + 1e-12, side="right")) - 1)]
        j = int(np.searchsorted(t_i, t + 1e-12, side="right")) - 1
        rows.append((float(t), float(cb), int(n_i[j]) if j >= 0 else 0))
    return rows


def settings_of(r: EscapeResult) -> list[str]:
    """The planner's common properties: every config entry but scenario, frame and seed
    (and the ``planner`` group, which only the optimal estimator uses), flattened to
    ``key = value`` lines, sorted."""
    skip = _NOT_SETTINGS | ({"planner"} if r.estimator != "optimal" else set())
    cfg = {k: v for k, v in (r.config or {}).items() if k not in skip}
    return sorted(f"{k} = {json.dumps(v, default=str)}" for k, v in _flatten(cfg).items())


def _flatten(d: dict, prefix: str = "") -> dict[str, object]:
    out: dict[str, object] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def planner_name(r: EscapeResult) -> str:
    """``<estimator>_<planner>`` (just the estimator where it has no planner)."""
    return f"{r.estimator}_{r.planner}" if r.planner else r.estimator


def experiment_name(scenario: str, frame: int, label: str) -> str:
    """A name without spaces (the log's reader keeps the last word of its line)."""
    name = f"{scenario}_frame{frame}" + (f"_{label}" if label else "")
    return name.replace(" ", "_")


def group_planners(results: Sequence[EscapeResult]) -> dict[str, list[EscapeResult]]:
    """Runs by planner configuration; a name with several settings gets a settings hash."""
    by: dict[tuple[str, tuple[str, ...]], list[EscapeResult]] = {}
    for r in results:
        by.setdefault((planner_name(r), tuple(settings_of(r))), []).append(r)
    names = [n for n, _ in by]
    out: dict[str, list[EscapeResult]] = {}
    for (name, settings), runs in by.items():
        if names.count(name) > 1:
            name += "_" + hashlib.sha256("\n".join(settings).encode()).hexdigest()[:6]
        out[name] = sorted(runs, key=lambda r: (r.seed, r.config_hash))
    return dict(sorted(out.items()))


def _progress_line(r: EscapeResult) -> str:
    samples = []
    for t, c, it in progress_samples(r):  # unique times: the table's key is (run, time)
        values = {"best cost": c, "iterations": it, "time": t}
        samples.append("".join(_num(values[n]) + "," for n, _ in PROGRESS_PROPERTIES) + ";")
    return "".join(samples)


def _planner_block(name: str, runs: Sequence[EscapeResult]) -> list[str]:
    settings = settings_of(runs[0])
    lines = [name, f"{len(settings)} common properties", *settings,
             f"{len(RUN_PROPERTIES)} properties for each run",
             *(f"{n} {t}" for n, t in RUN_PROPERTIES), f"{len(runs)} runs"]
    for r in runs:
        v = _run_values(r)
        lines.append("".join(_num(v[n]) + "; " for n, _ in RUN_PROPERTIES))
    lines += [f"{len(PROGRESS_PROPERTIES)} progress properties for each run",
              *(f"{n} {t}" for n, t in PROGRESS_PROPERTIES), f"{len(runs)} runs"]
    lines += [_progress_line(r) for r in runs]
    return [*lines, "."]


def _setup_text(r: EscapeResult) -> list[str]:
    scenario = (r.config or {}).get("scenario", {})
    lines = [f"sfx escape-energy runs: scenario {r.scenario}, frame {r.frame}"
             + (f" ({r.frame_label})" if r.frame_label else ""),
             f"reference escape energy: {r.reference} J" if r.reference is not None
             else "reference escape energy: none",
             f"scenario config: {json.dumps(scenario, sort_keys=True, default=str)}"]
    return lines


def experiment_key(r: EscapeResult) -> tuple[str, int, str]:
    """What makes one experiment (one problem): scenario, frame and the scenario's config."""
    scenario = (r.config or {}).get("scenario", {})
    return r.scenario, int(r.frame), json.dumps(scenario, sort_keys=True, default=str)


def experiments(results: Iterable[EscapeResult]) -> dict[str, list[EscapeResult]]:
    """Runs by experiment name; a (scenario, frame) run with several scenario configs
    gets a hash of the config in each experiment's name."""
    by: dict[tuple[str, int, str], list[EscapeResult]] = {}
    for r in results:
        by.setdefault(experiment_key(r), []).append(r)
    pairs = [(s, f) for s, f, _ in by]
    out = {}
    for (scenario, frame, cfg), runs in sorted(by.items()):
        name = experiment_name(scenario, frame, runs[0].frame_label)
        if pairs.count((scenario, frame)) > 1:
            name += "_" + hashlib.sha256(cfg.encode()).hexdigest()[:6]
        out[name] = runs
    return out


def ompl_log(results: Sequence[EscapeResult], experiment: str | None = None,
             date: dt.datetime | None = None) -> str:
    """The OMPL benchmark log of ``results``: runs of one experiment (scenario, frame and
    scenario config), named ``experiment`` (default: see :func:`experiment_name`)."""
    groups = experiments(results)
    if len(groups) != 1:
        raise InvalidConfig("results", sorted(groups), "runs of one experiment (scenario, "
                            "frame, scenario config): export_ompl_log writes one log each")
    name, first = next(iter(groups)), results[0]
    planners = group_planners(results)
    budgets = [float((r.config or {}).get("budget", {}).get("time_s", r.wall_time_s))
               for r in results]
    date = date or dt.datetime.now(dt.UTC).replace(tzinfo=None)
    lines = [f"sfx version {_version()}", f"Experiment {experiment or name}",
             "Running on UNKNOWN", f"Starting at {date.isoformat()}",
             "<<<|", *_setup_text(first), "|>>>",
             f"{min(r.seed for r in results)} is the random seed",
             f"{_num(max(budgets))} seconds per run", "0 MB per run",
             f"{max(len(v) for v in planners.values())} runs per planner",
             f"{_num(sum(r.wall_time_s for r in results))} seconds spent to collect the data",
             "1 enum type", "status|" + "|".join(OMPL_STATUS),
             f"{len(planners)} planners"]
    for planner, runs in planners.items():
        lines += _planner_block(planner, runs)
    return "\n".join(lines) + "\n"


def _version() -> str:
    from sfx import __version__

    return __version__


def export_ompl_log(results: Sequence[EscapeResult], path: str | Path,
                    experiment: str | None = None) -> list[Path]:
    """Write OMPL benchmark logs of ``results``; returns the files written.

    Runs of one experiment (see :func:`experiments`) go to ``path``; runs of several to
    one file per experiment, ``<stem>.<experiment>.log`` beside ``path`` (``experiment``,
    if given, names the single experiment or prefixes each experiment's name).
    """
    path = Path(path)
    groups = experiments(results)
    if not groups:
        raise InvalidConfig("results", [], "at least one run")
    written = []
    for name, runs in groups.items():
        if len(groups) == 1:
            target, exp = path, experiment or name
        else:
            exp = f"{experiment}_{name}" if experiment else name
            target = path.with_name(f"{path.stem}.{exp.replace('/', '-')}{path.suffix}")
        if target.is_dir():
            raise InvalidConfig("--out", str(target), "a file name (this is an existing "
                                "folder)")
        text = ompl_log(runs, exp)
        _replace_atomic(target, lambda tmp, text=text: tmp.write_text(text))
        written.append(target)
    return written


# ----------------------------------------------------------------------------- CLI


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sfx.export",
                                 description="Export a result store as a table or OMPL logs.")
    ap.add_argument("store", help="the result store's folder")
    ap.add_argument("--out", required=True,
                    help="output file: .parquet or .csv (table), .log (OMPL benchmark log)")
    ap.add_argument("--scenario", default=None, help="only runs of this scenario")
    ap.add_argument("--frame", default=None, help="only runs at this frame (index or label)")
    ap.add_argument("--experiment", default=None, help="experiment name of the OMPL log")
    a = ap.parse_args(argv)
    out = Path(a.out)
    skipped: list[tuple[str, str]] = []
    try:
        if out.suffix == LOG_SUFFIX:
            check_output(out, (LOG_SUFFIX,))
            bad: list[tuple[Path, str]] = []
            paths = export_ompl_log(load_results(a.store, a.scenario, a.frame, bad), out,
                                    a.experiment)
            skipped = [(str(p), why) for p, why in bad]
        else:
            paths = [export_table(a.store, out, a.scenario, a.frame, skipped)]
    except SfxError as err:
        sys.stderr.write(f"error: {err}\n")
        return 2
    except OSError as err:
        sys.stderr.write(f"error: --out = {str(out)!r} could not be written: {err}\n")
        return 2
    for where, why in skipped:
        sys.stderr.write(f"skipped {where}: {why}\n")
    if skipped:
        sys.stderr.write(f"skipped {len(skipped)} bad store entr"
                         f"{'y' if len(skipped) == 1 else 'ies'} (not exported)\n")
    for p in paths:
        sys.stdout.write(f"wrote {p}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
