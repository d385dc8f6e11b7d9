"""Regenerate the reports: ``sfx reproduce`` (``python -m sfx.reproduce``, ``nox -s reproduce``).

Makes the frame sequences that are missing, runs every study notebook with papermill into
``reports/`` and writes ``reports/index.md`` (the commit, whether the tree was dirty, and
a section per notebook: its figures and tables, budget, runs, seeds, wall time and the
paper's numbers). Each notebook's runs go through the result store on joblib processes,
so runs that are stored are not redone; a notebook whose inputs (the notebook, its
parameters, the code under ``sfx/``, ``conf/`` and ``data/``), runs and outputs are all
unchanged is not executed again (``--force`` executes it anyway): a second reproduce
takes seconds.

While a notebook runs, a progress bar shows its runs (done / total, elapsed, estimated
time left); then one line sums it up. The kernels' own output (papermill, warnings of
single runs) goes to ``<store>/.reproduce/logs/<notebook>.log``; ``--verbose`` shows it
instead. A notebook that fails leaves no temporary file in ``reports/``: the message names
the notebook and the cell, and the executed copy is kept beside the log.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import logging
import math
import os
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO

import pandas as pd

from sfx.errors import SfxError
from sfx.reports import NotebookFailed, execute_notebook, git_state, write_index, write_json
from sfx.store import write_atomic

log = logging.getLogger(__name__)

NOTEBOOKS = {
    "fixed_instance": "The fixed 2D instance: every estimator against the exact value",
    "gamma": "The hybrid cost and gamma (appendix)",
    "hook": "The ring on the hook: fig-quan (ii, iii) and tab",
    "band": "The band on the wrist: fig-quan (iv)",
    "qualitative": "Mask and fish: fig-qual",
    "physical": "The physical experiment: fig-phys and the correlation study",
    "additional": "Fish on a hook, Rubik cube, snap lock: fig-additional-scenarios (part 1)",
    "additional_deformable": "Radish, starfish, rope: fig-additional-scenarios (deformable part)",
    "scenarios_table": "The scenarios: tab-scenarios",
}

REPRODUCE_FILE = "reproduce.json"
"""``reports/<notebook>/reproduce.json``: how the notebook's reports were made (profile,
commit, wall time, runs); read by the index."""


def _compute(csv: Path) -> str:
    """Total compute of the runs behind a table (they may come from the store)."""
    runs = pd.read_csv(csv)
    return f"{len(runs)} runs, {runs['wall_time_s'].sum():.0f} s of planning in total"


def _budget(s: dict) -> str:
    """A study summary's budget: its own text, else its iterations or seconds per run."""
    b = s.get("budget")
    if isinstance(b, dict) and b.get("text"):
        return b["text"]
    its = s.get("iterations")
    return (f"{its} iterations per run (safety net {s['time_s']} s)" if its
            else f"{s.get('time_s')} s per run")


def _gamma_section(reports: Path, wall: float) -> str:
    d = reports / "gamma"
    s = json.loads((d / "summary.json").read_text())
    table = (d / "tab-gamma.md").read_text()
    return "\n".join([
        f"Profile `{s['profile']}`: {_budget(s)}; instances {s['instances']}, "
        f"seeds {s['seeds']} ({s['runs_per_gamma']} runs per gamma); "
        f"{_compute(d / 'gamma_runs.csv')}; notebook wall time {wall:.0f} s. Runs with a "
        f"certified path: {100 * s['certified_fraction']:.0f} % (a run without one within "
        "its budget is counted in `no_path` and left out of its row's mean and std).",
        "", "### Table tab-gamma (ours beside the paper's)", "", table,
        "### Figure app-gamma", "", "![app-gamma](gamma/app-gamma.png)", "",
        "### Figure app-varying-gammas", "", "![app-varying-gammas](gamma/app-varying-gammas.png)",
        "", "### Figure app-varying-obstacles", "",
        "![app-varying-obstacles](gamma/app-varying-obstacles.png)",
        "", "Executed notebook: [gamma.ipynb](gamma.ipynb)",
    ])


def _fixed_section(reports: Path, wall: float) -> str:
    d = reports / "fixed_instance"
    s = json.loads((d / "summary.json").read_text())
    g = s.get("grid", {})
    grid = (f" The grid (800^2 cells) brackets the exact value in "
            f"[{g['lower']:.5f}, {g['upper']:.5f}] J in {g['wall_time_s']:.2f} s."
            if g.get("lower") is not None else "")
    return "\n".join([
        f"Profile `{s['profile']}`: {_budget(s)}; seeds {s['seeds']}; "
        f"{_compute(d / 'runs.csv')}; notebook wall time {wall:.0f} s. Exact escape energy "
        "0.85 J. Targets: optimal median C-bar <= 1.005, conservative/binary <= 1.05, no run "
        f"below 0.849 J; grid within 0.2 % in < 2 s.{grid}", "", (d / "table.md").read_text(),
        "![convergence](fixed_instance/convergence.png)", "",
        "Executed notebook: [fixed_instance.ipynb](fixed_instance.ipynb)",
    ])


def _num(v) -> str:
    return f"{v:.3f}" if isinstance(v, int | float) else str(v)


def _md(path: Path) -> str:
    return path.read_text() if path.exists() else f"(missing: {path.name})\n"


def _figure(name: str, png: str) -> list[str]:
    return [f"### Figure {png}", "", f"![{png}]({name}/{png}.png)", ""]


def _hook_section(reports: Path, wall: float) -> str:
    d = reports / "hook"
    s = json.loads((d / "summary.json").read_text())
    curve = s.get("budget", {}).get("text") or f"{s['time_s']} s per run"
    frame_b = s.get("b_budget", {}).get("text") or f"{s['b_time_s']} s per run"
    return "\n".join([
        f"Profile `{s['profile']}`: frames curve: {curve}, seeds {s['seeds']}, "
        f"{len(s['frames'])} of {s['n_frames']} frames; frame B (index {s['frame_b']}): "
        f"{frame_b}, seeds {s['b_seeds']}; {_compute(d / 'frames_runs.csv')}"
        f" + {_compute(d / 'frame_b_runs.csv')}; notebook wall time {wall:.0f} s. "
        "The paper: 300 s x 5 runs per frame, 10 minutes at frame B; its curve values are "
        "not printed (figure only), its table `tab` is beside ours.", "",
        "### Table tab (ours beside the paper's)", "", _md(d / "tab.md"),
        *_figure("hook", "fig-quan-ii"), *_figure("hook", "fig-quan-iii"),
        "Per-frame table: [fig-quan-ii.md](hook/fig-quan-ii.md). "
        "Executed notebook: [hook.ipynb](hook.ipynb)",
    ])


def _band_section(reports: Path, wall: float) -> str:
    d = reports / "band"
    s = json.loads((d / "summary.json").read_text())
    errors = ", ".join(f"{k} {v:+.1f} %" for k, v in s.get("sfx_error_pct", {}).items())
    spread = ", ".join(f"{k} {v:.1f} %" for k, v in s.get("sfx_std_over_mean_pct", {}).items())
    return "\n".join([
        f"Profile `{s['profile']}`: {_budget(s)}, seeds {s['seeds']}; "
        f"{_compute(d / 'runs.csv')}; notebook wall time this time {wall:.0f} s. Runs with "
        f"a certified path: {', '.join(f'{m} {v}' for m, v in s.get('found', {}).items())}; "
        f"runs over their budget: {s.get('over_budget', 0)}. sfx's median against the "
        f"best-known value (data/best_known): {errors}; seed spread (std / mean): {spread}."
        " The paper's reference is an upper bound (the best-known value is below it at "
        f"{s.get('best_below_reference', '-')} of 7 n_b); the paper's errors are in its "
        "figure only.", "",
        "### Figure fig-quan (iv), as a table", "", _md(d / "fig-quan-iv.md"),
        *_figure("band", "fig-quan-iv"), "Executed notebook: [band.ipynb](band.ipynb)",
    ])


def _finite(v: Any) -> bool:
    """A number from a summary.json (JSON has no NaN: sfx writes it as "nan")."""
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _qual_section(reports: Path, wall: float) -> str:
    d = reports / "qualitative"
    s = json.loads((d / "summary.json").read_text())
    lines = [
        f"Profile `{s['profile']}`: {_budget(s)}, seeds {s['seeds']}; "
        f"mask: {_compute(d / 'mask_runs.csv')}; fish: {_compute(d / 'fish_runs.csv')}; "
        f"notebook wall time this time {wall:.0f} s. Key frames: {s['keys']}. The paper: "
        "5-12 runs of 300 s per frame; its curves are figures only.", ""]
    for name in ("mask", "fish"):
        for method, m in s[name]["by_method"].items():
            err = ", ".join(f"{k} {float(v):+.1f} %" if _finite(v) else f"{k} (best known 0 "
                            f"J: {float(m['key_median'][k]):.3g} J)"
                            for k, v in m["key_error_pct"].items())
            cv = ", ".join(f"{k} {float(v):.1f} %" if _finite(v) else f"{k} -"
                           for k, v in m["key_std_over_mean_pct"].items())
            lines.append(f"{name}, {method}: runs with a certified path {m['found']}/"
                         f"{m['runs']} (frames without one: {m['frames_without_path'] or 'none'}"
                         f"); over budget: {m['over_budget']}; key frames' median against the "
                         f"best-known value: {err}; seed spread (std / mean): {cv}.")
    lines += ["", f"Mask, {s['primary']['mask']}: runs at or below the "
              "certified removal bound: "
              f"{100 * s['mask']['fraction_at_or_below_removal_bound']:.0f} %.", "",
              *_figure("qualitative", "fig-qual-mask"), *_figure("qualitative", "fig-qual-fish"),
              "Tables: [mask](qualitative/fig-qual-mask.md), [fish](qualitative/fig-qual-fish.md)."
              " Executed notebook: [qualitative.ipynb](qualitative.ipynb)"]
    return "\n".join(lines)


def _phys_section(reports: Path, wall: float) -> str:
    d = reports / "physical"
    s = json.loads((d / "summary.json").read_text())
    pert = s.get("perturbation", {})
    lo, hi = s.get("trial_wall_s_range", [math.nan, math.nan])
    rlo, rhi = s.get("trial_sim_to_real_range", [math.nan, math.nan])
    return "\n".join([
        f"Profile `{s['profile']}`: bowls {s.get('budget_bowls', s['time_s'])}, tori "
        f"{s.get('budget_tori', s['tori_time_s'])}, seeds {s['seeds']}; bowls: "
        f"{_compute(d / 'bowl_runs.csv')}; tori: {_compute(d / 'tori_runs.csv')}; "
        f"notebook wall time this time {wall:.0f} s. Every point certified: "
        f"{s.get('all_certified')}; largest seed std {_num(s.get('max_rel_std_pct'))} % of "
        f"the mean; the ball {_num(s.get('ball_max_error_pct'))} % above its exact value at "
        "most. Simulated perturbation trials: profile "
        f"`{pert.get('name')}` ({pert.get('trials')} trials per point, levels every "
        f"{pert.get('tau_step')} with {pert.get('configs_per_level')} configurations), "
        f"{_num(s.get('trials_wall_s'))} s wall this time (0 when stored); per trial "
        f"{_num(lo)}-{_num(hi)} s wall, simulated-to-real {_num(rlo)}-{_num(rhi)}. The "
        "recorded levels are the means of 8 trials (data/README.md); the paper: 8 "
        "simulation runs per point. The paper's own values give Pearson r = "
        f"{_num(s['paper_r_objects'])} (objects) and {_num(s['paper_r_tori'])} (tori); its "
        "values sit below the exact ones because its collision test accepted up to 2.5 mm "
        "of penetration.", "",
        "### Correlations", "", _md(d / "correlation.md"),
        "### Points", "", _md(d / "fig-phys-points.md"),
        "### References and bounds", "", _md(d / "bounds.md"),
        "### Tori: time to within 2 % of the final value", "", _md(d / "tori-convergence.md"),
        *_figure("physical", "fig-phys"),
        "Per-trial table: [trials](physical/trials.md). "
        "Executed notebook: [physical.ipynb](physical.ipynb)",
    ])


def _additional_section(reports: Path, wall: float) -> str:
    d = reports / "additional"
    s = json.loads((d / "summary.json").read_text())
    lines = [f"Profile `{s['profile']}`; notebook wall time this time {wall:.0f} s. BIT* from "
             "the best certified seed path (the model's motions and the scenario's scripted "
             "escapes), part of each budget refining the bottleneck. Frames without a "
             "certified path are labelled a suspected cage, never a number; the paper's "
             "curves are figures only.", ""]
    for name, r in s["scenarios"].items():
        b = r["budget"]
        spent = (f"{b['iterations']} iterations" if b["iterations"] not in (None, "None")
                 else f"{b['time_s']} s")
        lines += [f"- `{name}` (paper: {r['paper_column']}; {r['dof']} DoF, {r['n_frames']} "
                  f"frames, {r['frames_run']} run): {spent} x {b['seeds']} seed(s) per frame, "
                  f"{r['runs']} runs, {r['compute_s']:.0f} s of planning; certified "
                  f"{r['certified']}/{r['runs']} runs ({100 * r['certified_fraction']:.0f} %; "
                  f"outside proved cages {100 * float(r['certified_fraction_open_frames']):.0f} %)"
                  f", {r['proved_cages']} frames proved caged; escape energy "
                  f"{_num(r['energy_min_J'])}..{_num(r['energy_max_J'])} J; largest seed "
                  f"spread {_num(r['seed_spread_max_J'])} J."]
    lines.append("")
    for name in s["scenarios"]:
        lines += _figure("additional", f"fig-additional-{name}")
        lines += [f"Table: [fig-additional-{name}](additional/fig-additional-{name}.md)", ""]
    lines.append("Executed notebook: [additional.ipynb](additional.ipynb)")
    return "\n".join(lines)


def _additional_deformable_section(reports: Path, wall: float) -> str:
    d = reports / "additional_deformable"
    s = json.loads((d / "summary.json").read_text())
    lines = [f"Profile `{s['profile']}`; notebook wall time this time {wall:.0f} s; "
             f"{s['compute_s']:.0f} s of planning in all. Each run starts from the certified "
             "seed paths (the scenario's scripted escape among them) and spends half of its "
             "iteration budget lowering the bottleneck; the dashed line is the scripted "
             "escape's certified bound. The paper's curves are figures only.", ""]
    for name, v in s["scenarios"].items():
        keys = ", ".join(f"{k} {e['mean']:.3f} (bound {e['scripted_bound']:.3f})"
                         for k, e in v["key_frames"].items())
        lines += [f"- **{name}** ({v['dof']} DoF, {v['planner']}, "
                  f"{v['iterations'] or v['time_s']} {'iterations' if v['iterations'] else 's'}"
                  f" per run, seeds {v['seeds']}): {len(v['frames'])} of {v['n_frames']} "
                  f"frames, {v['runs']} runs, {100 * v['certified_fraction']:.0f} % certified, "
                  f"escape energy {v['escape_energy_min']:.3f}-{v['escape_energy_max']:.3f} J, "
                  f"largest spread over seeds {v['seed_spread_max']:.3f} J, "
                  f"{v['compute_s']:.0f} s of planning; key frames (J): {keys}."]
    lines += ["", "### tab-scenarios rows", "", _md(d / "tab-scenarios-deformable.md")]
    for name in s["scenarios"]:
        lines += _figure("additional_deformable", f"fig-additional-{name}")
    lines += ["Executed notebook: [additional_deformable.ipynb](additional_deformable.ipynb)"]
    return "\n".join(lines)


def _table_section(reports: Path, wall: float) -> str:
    d = reports / "scenarios_table"
    return "\n".join([
        f"Generated from the configs (notebook wall time {wall:.0f} s).", "",
        _md(d / "tab-scenarios.md"), "### The paper's tab-scenarios", "",
        _md(d / "tab-scenarios-paper.md"),
        "Executed notebook: [scenarios_table.ipynb](scenarios_table.ipynb)",
    ])


SECTIONS = {"gamma": _gamma_section, "fixed_instance": _fixed_section, "hook": _hook_section,
            "band": _band_section, "qualitative": _qual_section, "physical": _phys_section,
            "additional": _additional_section,
            "additional_deformable": _additional_deformable_section,
            "scenarios_table": _table_section}


def _table_value(path: Path, where: dict, col: str) -> Any:
    df = pd.read_csv(path)
    for k, v in where.items():
        df = df[df[k] == v]
    return df[col].iloc[0] if len(df) else math.nan


def _gamma_headline(d: Path) -> str:
    s = json.loads((d / "summary.json").read_text())
    row = next(r for r in s["table"] if r["gamma"] == 0.0)
    return (f"C-bar(gamma=0) = {row['sfx_mean']:.4f} +- {row['sfx_std']:.4f}; "
            f"{100 * s['certified_fraction']:.0f} % of runs certified")


def _fixed_headline(d: Path) -> str:
    s = json.loads((d / "summary.json").read_text())
    rows = [r for r in s["table"] if r["estimator"] != "grid"]
    met = sum(bool(r["meets_target"]) for r in rows)
    worst = max(float(r["worst"]) for r in rows)
    return f"{met}/{len(rows)} estimators meet their target; worst C-bar {worst:.4f}"


def _hook_headline(d: Path) -> str:
    s = json.loads((d / "summary.json").read_text())
    tab = {r["planner"]: r for r in s["tab"]}
    parts = [f"{k} {tab[k]['sfx_mean_pct']:+.1f} %" for k in ("BIT*", "BIT* + seed + refine (sfx)")
             if k in tab and isinstance(tab[k]["sfx_mean_pct"], float)]
    return "frame B: " + ", ".join(parts) if parts else ""


HEADLINES: dict[str, Callable[[Path], str]] = {
    "gamma": _gamma_headline, "fixed_instance": _fixed_headline, "hook": _hook_headline,
}
"""One-line results for the summary line of a notebook (optional per notebook)."""


def _planned(name: str, profile: str) -> int | None:
    """How many runs a notebook asks for at a profile, where its study declares it."""
    from sfx.studies import fixed, gamma, quantitative

    plans: dict[str, Callable[[str], int]] = {
        "gamma": gamma.planned_runs, "fixed_instance": fixed.planned_runs,
        "hook": quantitative.planned_hook_runs,
    }
    try:
        return plans[name](profile) if name in plans else None
    except Exception:  # noqa: BLE001 - a count for the bar only
        return None


FRAME_SCENARIOS = ("hook", "band", "mask", "fish", "bowl", "tori", "hookfish", "cube",
                   "snaplock", "radish", "starfish", "rope")


def ensure_frames() -> None:
    """Make the frame sequences that are missing under ``data/frames`` (stored ones load)."""
    from sfx.config import compose
    from sfx.scenarios import frames_of

    for name in FRAME_SCENARIOS:
        t0 = time.perf_counter()
        n = len(frames_of(compose([f"scenario={name}"]).scenario))
        log.info("frames of %s: %d (%.1f s)", name, n, time.perf_counter() - t0)


# ----------------------------------------------------------------------------- up to date


def _digest(paths: list[Path], root: Path) -> str:
    h = hashlib.sha256()
    for p in sorted(paths):
        h.update(str(p.relative_to(root)).encode())
        h.update(b"\0")
        h.update(p.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:20]


def code_digest() -> str:
    """Hash of everything a notebook's results can depend on: the package's sources,
    ``conf/`` and ``data/``."""
    from sfx.paths import PACKAGE, conf_dir, data_dir

    files = [p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts]
    files += [p for p in conf_dir().rglob("*") if p.is_file()]
    files += [p for p in data_dir().rglob("*") if p.is_file()]
    return _digest(files, PACKAGE.parent if (PACKAGE.parent / "conf").is_dir() else PACKAGE)


def _outputs(reports: Path, name: str) -> list[Path]:
    d = reports / name
    files = [p for p in d.rglob("*") if p.is_file()] if d.is_dir() else []
    nb = reports / f"{name}.ipynb"
    return files + ([nb] if nb.exists() else [])


def _stamp_path(store: Path, name: str) -> Path:
    return store / ".reproduce" / f"{name}.json"


def _up_to_date(stamp: dict, inputs: str, reports: Path, name: str, store: Path) -> bool:
    from sfx.store import ResultStore

    files = _outputs(reports, name)
    if not files or stamp.get("inputs") != inputs:
        return False
    if stamp.get("outputs") != _digest(files, reports):
        return False
    have = {p.stem for p in ResultStore(store).entries()}
    return all(k in have for k in stamp.get("keys", []))


# ----------------------------------------------------------------------------- progress


class _Progress:
    """A tqdm bar fed by the progress file the notebook's :func:`run_many` appends to."""

    def __init__(self, name: str, path: Path, planned: int | None, stream: TextIO,
                 enabled: bool) -> None:
        from tqdm.auto import tqdm

        self.path, self.planned = path, planned
        self.total = self.stored = self.done = 0
        self.keys: list[str] = []
        self.wall = 0.0
        tty = bool(getattr(stream, "isatty", lambda: False)())
        self.bar = tqdm(total=planned, desc=f"{name:<16}", unit="run", file=stream,
                        leave=False, disable=not enabled, dynamic_ncols=True,
                        mininterval=0.2 if tty else 30.0,
                        bar_format="{desc} {bar} {n_fmt}/{total_fmt} runs "
                                   "[{elapsed} elapsed, {remaining} left]")
        self._pos = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        while not self._stop.wait(0.25):
            self.poll()

    def poll(self) -> None:
        if not self.path.exists():
            return
        with self.path.open() as f:
            f.seek(self._pos)
            chunk = f.read()
        end = chunk.rfind("\n") + 1
        self._pos += len(chunk[:end].encode())
        for line in chunk[:end].splitlines():
            ev = json.loads(line)
            if ev["event"] == "batch":
                self.total += ev["total"]
                self.stored += ev["stored"]
                self.keys += ev.get("keys", [])
                if self.bar.total is None or self.total > self.bar.total:
                    self.bar.total = self.total
                # stored runs count as done without touching the rate estimate
                self.bar.n += ev["stored"]
                self.bar.last_print_n += ev["stored"]
                self.bar.refresh()
            elif ev["event"] == "done":
                self.done += 1
                self.wall += float(ev.get("wall_time_s", 0.0))
                self.bar.update(1)

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        self.poll()
        self.bar.close()


# ----------------------------------------------------------------------------- driver


def _fmt_wall(s: float) -> str:
    return f"{s:.0f} s" if s < 90 else f"{int(s // 60)} min {s % 60:02.0f} s"


def _relative(path: Path, root: Path) -> str:
    try:
        return str(path.resolve().relative_to(root))
    except ValueError:
        return str(path)


def reproduce(profile: str = "quick", reports: str | Path = "reports", store: str = "results",
              only: list[str] | None = None, n_jobs: int = 2, *, force: bool = False,
              verbose: bool = False, stream: TextIO | None = None) -> Path:
    """Execute the notebooks (``only``: these) at ``profile`` into ``reports``, with runs
    in ``store``; then write ``reports/index.md``. Returns the index's path.

    Raises :class:`~sfx.reports.NotebookFailed` when a notebook fails (the reports it
    had before stay as they were).
    """
    from sfx.paths import project_root, resolve

    stream = stream if stream is not None else sys.stderr
    root = project_root()
    reports_dir = resolve(reports, root)
    store_dir = resolve(store, root)
    unknown = sorted(set(only or []) - set(NOTEBOOKS))
    if unknown:
        from sfx.errors import UnknownName

        raise UnknownName("notebook", unknown[0], NOTEBOOKS)
    t0 = time.perf_counter()
    ensure_frames()
    log.info("frames ready (%.1f s)", time.perf_counter() - t0)
    code = code_digest()
    logs = store_dir / ".reproduce" / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    commit, dirty = git_state()
    for name in NOTEBOOKS:
        if only and name not in only:
            continue
        # notebooks run with the project root as their working directory: paths inside it
        # are passed relative, so executed notebooks carry no machine paths
        params = {"profile": profile, "store": _relative(store_dir, root),
                  "out_dir": _relative(reports_dir / name, root)}
        nb_file = root / "notebooks" / f"{name}.py"
        inputs = hashlib.sha256(json.dumps(
            [code, nb_file.read_text(), params], sort_keys=True).encode()).hexdigest()[:20]
        stamp_file = _stamp_path(store_dir, name)
        stamp = json.loads(stamp_file.read_text()) if stamp_file.exists() else {}
        if not force and _up_to_date(stamp, inputs, reports_dir, name, store_dir):
            stream.write(f"{name:<16} up to date: {stamp.get('runs', 0)} runs stored, "
                         f"last executed in {_fmt_wall(stamp.get('wall_s', 0.0))}"
                         f"{_headline(name, reports_dir)}\n")
            stream.flush()
            continue
        channel = logs / f"{name}.progress"
        channel.unlink(missing_ok=True)
        log_file = logs / f"{name}.log"
        log_file.unlink(missing_ok=True)
        bar = _Progress(name, channel, _planned(name, profile), stream, enabled=True)
        old = os.environ.get("SFX_PROGRESS")
        os.environ["SFX_PROGRESS"] = str(channel)
        t1 = time.perf_counter()
        try:
            execute_notebook(name, {**params, "n_jobs": n_jobs, "progress": False},
                             reports_dir, log_output=verbose,
                             log_file=None if verbose else log_file, keep_failed=logs)
        finally:
            if old is None:
                os.environ.pop("SFX_PROGRESS", None)
            else:
                os.environ["SFX_PROGRESS"] = old
            bar.close()
        wall = time.perf_counter() - t1
        info = {"profile": profile, "commit": commit, "dirty": dirty, "wall_s": wall,
                "runs": bar.total, "new_runs": bar.done, "planning_s": bar.wall,
                "planned_runs": bar.planned}
        if (reports_dir / name).is_dir():
            write_json(info, reports_dir / name / REPRODUCE_FILE)
        if bar.planned is not None and bar.planned != bar.total:
            log.warning("%s asked for %d runs, its study declares %d (planned_runs)", name,
                        bar.total, bar.planned)
        write_atomic(stamp_file, json.dumps({
            **info, "inputs": inputs, "keys": sorted(set(bar.keys)),
            "outputs": _digest(_outputs(reports_dir, name), reports_dir)}, indent=1))
        stream.write(f"{name:<16} {bar.total} runs ({bar.done} new), {_fmt_wall(wall)}"
                     f"{_headline(name, reports_dir)} -> {_relative(reports_dir / name, root)}/\n")
        stream.flush()
    return write_index(reports_dir, _sections(reports_dir), profile)


def _headline(name: str, reports: Path) -> str:
    fn = HEADLINES.get(name)
    if fn is None:
        return ""
    try:
        text = fn(reports / name)
    except Exception:  # noqa: BLE001 - a summary line must not fail the reproduction
        return ""
    return f"; {text}" if text else ""


def _sections(reports: Path) -> list[tuple[str, str]]:
    """The index's sections: every notebook whose reports exist."""
    out = []
    commit, _ = git_state()
    for name, title in NOTEBOOKS.items():
        d = reports / name
        if not (d / "summary.json").exists() and not d.is_dir():
            continue
        info = {}
        if (d / REPRODUCE_FILE).exists():
            info = json.loads((d / REPRODUCE_FILE).read_text())
        try:
            body = SECTIONS[name](reports, float(info.get("wall_s", math.nan)))
        except (OSError, KeyError, ValueError) as err:
            log.warning("index: no section for %s (%s)", name, err)
            continue
        if info.get("commit") and info["commit"] != commit:
            body = (f"(Made at commit `{info['commit']}`"
                    f"{', dirty tree' if info.get('dirty') else ''}.) ") + body
        out.append((title, body))
    return out


def _check_arguments(a: argparse.Namespace) -> None:
    """Refuse --jobs < 1 and a --store or --reports that cannot be written, before any
    notebook spends its budgets (InvalidConfig; an unknown --only is refused by
    :func:`reproduce`)."""
    from sfx.errors import InvalidConfig
    from sfx.paths import resolve
    from sfx.store import check_writable

    if a.jobs < 1:
        raise InvalidConfig("--jobs", a.jobs, "a positive number of processes")
    check_writable(resolve(a.store), "--store")
    check_writable(resolve(a.reports), "--reports")


def main(argv: list[str] | None = None, prog: str = "python -m sfx.reproduce") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    ap.add_argument("--profile", default="quick", choices=["smoke", "quick", "paper"])
    ap.add_argument("--reports", default="reports", help="output folder (relative: to the "
                    "project root)")
    ap.add_argument("--store", default="results", help="result store (relative: to the "
                    "project root)")
    ap.add_argument("--only", nargs="*", help=f"notebooks to run (of {', '.join(NOTEBOOKS)})")
    ap.add_argument("--jobs", type=int, default=2, help="processes per notebook")
    ap.add_argument("--force", action="store_true",
                    help="execute notebooks even when nothing changed")
    ap.add_argument("-v", "--verbose", action="store_true",
                    help="show the kernels' output (papermill, single runs' warnings)")
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO if a.verbose else logging.WARNING,
                        format="%(asctime)s %(message)s")
    t0 = time.perf_counter()
    try:
        _check_arguments(a)
        path = reproduce(a.profile, a.reports, a.store, a.only, a.jobs, force=a.force,
                         verbose=a.verbose)
    except NotebookFailed as err:
        sys.stderr.write(f"error: {err}\n")
        return 1
    except SfxError as err:  # an input refused before any notebook ran
        sys.stderr.write(f"error: {err}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("interrupted: stored runs are kept; rerun to resume\n")
        return 130
    sys.stderr.write(f"wrote {path} ({_fmt_wall(time.perf_counter() - t0)})\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
