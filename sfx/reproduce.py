"""Regenerate the reports: ``python -m sfx.reproduce --profile quick`` (``nox -s reproduce``).

Makes the frame sequences that are missing, runs every study notebook with papermill into
``reports/`` (each notebook's runs go through the result store on joblib processes, so a
second run recomputes nothing) and writes ``reports/index.md`` with a section per
notebook: its figures and tables, budget, runs, seeds, wall time and the paper's numbers.
"""

from __future__ import annotations

import argparse
import json
import logging
import time
from pathlib import Path

import pandas as pd

from sfx.reports import REPO, execute_notebook, write_index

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


def _compute(csv: Path) -> str:
    """Total compute of the runs behind a table (they may come from the store)."""
    runs = pd.read_csv(csv)
    return f"{len(runs)} runs, {runs['wall_time_s'].sum():.0f} s of planning in total"


def _gamma_section(reports: Path, wall: float) -> str:
    d = reports / "gamma"
    s = json.loads((d / "summary.json").read_text())
    table = (d / "tab-gamma.md").read_text()
    return "\n".join([
        f"Profile `{s['profile']}`: {s['time_s']} s per run, instances {s['instances']}, "
        f"seeds {s['seeds']} ({s['runs_per_gamma']} runs per gamma); "
        f"{_compute(d / 'gamma_runs.csv')}; notebook wall time this time {wall:.0f} s. Runs with a certified path: {100 * s['certified_fraction']:.0f} % (a run "
        "without one within its budget counts as C-bar = inf and makes its row's mean inf).",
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
    return "\n".join([
        f"Profile `{s['profile']}`: {s['time_s']} s per run, seeds {s['seeds']}; "
        f"{_compute(d / 'runs.csv')}; notebook wall time this time {wall:.0f} s. Exact escape energy 0.85 J. Targets: optimal median "
        "C-bar <= 1.005, conservative/binary <= 1.05, no run below 0.849 J; grid within "
        "0.2 % in < 2 s.", "", (d / "table.md").read_text(),
        "![convergence](fixed_instance/convergence.png)", "",
        "Executed notebook: [fixed_instance.ipynb](fixed_instance.ipynb)",
    ])


def _relative(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(REPO))
    except ValueError:
        return str(path)


def _num(v) -> str:
    return f"{v:.3f}" if isinstance(v, int | float) else str(v)


def _md(path: Path) -> str:
    return path.read_text() if path.exists() else f"(missing: {path.name})\n"


def _figure(name: str, png: str) -> list[str]:
    return [f"### Figure {png}", "", f"![{png}]({name}/{png}.png)", ""]


def _hook_section(reports: Path, wall: float) -> str:
    d = reports / "hook"
    s = json.loads((d / "summary.json").read_text())
    return "\n".join([
        f"Profile `{s['profile']}`: frames curve {s['time_s']} s per run, seeds {s['seeds']}, "
        f"{len(s['frames'])} of {s['n_frames']} frames; frame B (index {s['frame_b']}) "
        f"{s['b_time_s']} s per run, seeds {s['b_seeds']}; {_compute(d / 'frames_runs.csv')}"
        f" + {_compute(d / 'frame_b_runs.csv')}; notebook wall time this time {wall:.0f} s. "
        "The paper: 300 s x 5 runs per frame, 10 minutes at frame B; its curve values are "
        "not printed (figure only), its table `tab` is beside ours.", "",
        "### Table tab (ours beside the paper's)", "", _md(d / "tab.md"),
        *_figure("hook", "fig-quan-ii"), *_figure("hook", "fig-quan-iii"),
        "Per-frame table: [fig-quan-ii.md](hook/fig-quan-ii.md). "
        "Executed notebook: [hook.ipynb](hook.ipynb)",
    ])


def _budget(s: dict) -> str:
    its = s.get("iterations")
    return (f"{its} iterations per run (safety net {s['time_s']} s)" if its
            else f"{s['time_s']} s per run")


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


def _qual_section(reports: Path, wall: float) -> str:
    d = reports / "qualitative"
    s = json.loads((d / "summary.json").read_text())
    lines = [
        f"Profile `{s['profile']}`: {_budget(s)}, seeds {s['seeds']}; "
        f"mask: {_compute(d / 'mask_runs.csv')}; fish: {_compute(d / 'fish_runs.csv')}; "
        f"notebook wall time this time {wall:.0f} s. Key frames: {s['keys']}. The paper: "
        "5-12 runs of 300 s per frame; its curves are figures only.", ""]
    for name in ("mask", "fish"):
        m = s[name]
        err = ", ".join(f"{k} {v:+.1f} %" if v == v else f"{k} (best known 0 J: "
                        f"{m['key_median'][k]:.3g} J)" for k, v in m["key_error_pct"].items())
        cv = ", ".join(f"{k} {v:.1f} %" if v == v else f"{k} -"
                       for k, v in m["key_std_over_mean_pct"].items())
        lines.append(f"{name}: runs with a certified path {m['found']}/{m['runs']} (frames "
                     f"without one: {m['frames_without_path'] or 'none'}); over budget: "
                     f"{m['over_budget']}; key frames' median against the best-known value: "
                     f"{err}; seed spread (std / mean): {cv}.")
    lines += ["", f"Mask: runs at or below the certified removal bound: "
              f"{100 * s['mask']['fraction_at_or_below_removal_bound']:.0f} %.", "",
              *_figure("qualitative", "fig-qual-mask"), *_figure("qualitative", "fig-qual-fish"),
              "Tables: [mask](qualitative/fig-qual-mask.md), [fish](qualitative/fig-qual-fish.md)."
              " Executed notebook: [qualitative.ipynb](qualitative.ipynb)"]
    return "\n".join(lines)


def _phys_section(reports: Path, wall: float) -> str:
    d = reports / "physical"
    s = json.loads((d / "summary.json").read_text())
    return "\n".join([
        f"Profile `{s['profile']}`: bowls {s['time_s']} s per run, tori {s['tori_time_s']} s"
        f" per run, seeds {s['seeds']}; bowls: {_compute(d / 'bowl_runs.csv')}; tori: "
        f"{_compute(d / 'tori_runs.csv')}; notebook wall time this time {wall:.0f} s. The "
        "perturbation levels are the recorded means of 8 trials (data/README.md); the "
        "paper: 8 simulation runs per point. The paper's own values give Pearson r = "
        f"{_num(s['paper_r_objects'])} (objects) and {_num(s['paper_r_tori'])} (tori).", "",
        "### Correlation (sfx's values beside the paper's)", "", _md(d / "correlation.md"),
        "### Points", "", _md(d / "fig-phys-points.md"), *_figure("physical", "fig-phys"),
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


def reproduce(profile: str = "quick", reports: str | Path = "reports", store: str = "results",
              only: list[str] | None = None, n_jobs: int = 2) -> Path:
    # notebooks run with the repository as their working directory: paths inside it are
    # passed relative, so executed notebooks carry no machine paths
    reports = Path(reports).resolve() if Path(reports).is_absolute() else REPO / reports
    store_arg = _relative(Path(store) if Path(store).is_absolute() else REPO / store)
    ensure_frames()
    sections = []
    for name, title in NOTEBOOKS.items():
        if only and name not in only:
            continue
        t0 = time.perf_counter()
        log.info("executing notebooks/%s.py (profile %s)", name, profile)
        execute_notebook(name, {"profile": profile, "store": store_arg,
                                "out_dir": _relative(reports / name), "n_jobs": n_jobs,
                                "progress": False}, reports)
        wall = time.perf_counter() - t0
        log.info("%s done in %.0f s", name, wall)
        sections.append((title, SECTIONS[name](reports, wall)))
    return write_index(reports, sections, profile)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--profile", default="quick", choices=["smoke", "quick", "paper"])
    ap.add_argument("--reports", default="reports")
    ap.add_argument("--store", default="results")
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    path = reproduce(a.profile, a.reports, a.store, a.only, a.jobs)
    log.info("wrote %s", path)


if __name__ == "__main__":
    main()
