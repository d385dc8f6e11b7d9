"""Regenerate the reports: ``python -m sfx.reproduce --profile quick`` (``nox -s reproduce``).

Runs every study notebook with papermill into ``reports/`` (runs already in the result
store are reused, so a second run recomputes nothing) and writes ``reports/index.md``.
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


SECTIONS = {"gamma": _gamma_section, "fixed_instance": _fixed_section}


def reproduce(profile: str = "quick", reports: str | Path = "reports", store: str = "results",
              only: list[str] | None = None, n_jobs: int = 2) -> Path:
    # notebooks run with the repository as their working directory: paths inside it are
    # passed relative, so executed notebooks carry no machine paths
    reports = Path(reports).resolve() if Path(reports).is_absolute() else REPO / reports
    store_arg = _relative(Path(store) if Path(store).is_absolute() else REPO / store)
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
