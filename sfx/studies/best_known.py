"""Best-known escape energies of the deformable frames: the table under ``data/best_known``.

    python -m sfx.studies.best_known calibrate   # iterations per CPU second (idle-equivalent)
    python -m sfx.studies.best_known run         # the searches, phase by phase (resumable)
    python -m sfx.studies.best_known table       # data/best_known/ from what has finished
    nox -s best_known                            # the three, at nice 19

The searches behind the table: the scripted escapes of every plotted frame
(:mod:`sfx.seeds`), then long runs of sfx's recommended configuration on the key frames
(mask and fish A-D, band n3-n9), every estimator and planner configuration sfx offers at
a moderate budget on the key frames, more seeds of the long runs, and the other plotted
frames (every 4th of the mask and the fish). Every run has an *iteration* budget, so that
the machine's load changes how long it takes, not what it does; the budgets are sized to
what a given number of seconds gives on an idle machine (:func:`calibrate`: iterations
per second of process CPU time, one probe per scenario and configuration), with a
wall-clock safety net. Runs go through the result store (one JSON per run): a killed
search resumes where it stopped, and the table is written from whatever has finished.

The table keeps, per frame, the lowest certified value (Eq. 4, the dense certificate),
its path (re-certified by the tests), how it was found (a scripted motion, or which
configuration from which seed path) and the budget spent. :func:`load_table` reads it for
the studies and the figures.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sfx.reports import REPO, write_json

log = logging.getLogger(__name__)

DATA = REPO / "data" / "best_known"
"""Where the table, its paths and its provenance live."""
STORE = "results/best_known"
"""The searches' result store (relative to the repository; not committed)."""
SCENARIOS = ("mask", "fish", "band")
FRAME_STEP = 4
"""The figures plot every 4th frame of the mask and the fish (and the key frames)."""


@dataclass(frozen=True)
class Search:
    """One configuration of the searches: a label, the estimator, its planner (the
    optimal estimator's ``planner`` group, or ``estimator.planner``) and more overrides."""

    label: str
    estimator: str
    planner: str
    extra: tuple[str, ...] = ()


SEED = "estimator.seed_path=true"
CONFIGS: tuple[Search, ...] = (
    Search("BIT* + seed + refine", "optimal", "bitstar", (SEED, "estimator.refine=0.5")),
    Search("BIT* + seed + refine 0.9", "optimal", "bitstar", (SEED, "estimator.refine=0.9")),
    Search("BIT*", "optimal", "bitstar"),
    Search("BIT* + seed", "optimal", "bitstar", (SEED,)),
    Search("RRT* + seed + refine", "optimal", "rrtstar", (SEED, "estimator.refine=0.5")),
    Search("Informed RRT* + seed + refine", "optimal", "informed_rrtstar",
           (SEED, "estimator.refine=0.5")),
    Search("SORRT* + seed + refine", "optimal", "sorrtstar", (SEED, "estimator.refine=0.5")),
    Search("conservative (RRT)", "conservative", "rrt"),
    Search("conservative (RRT-Connect)", "conservative", "rrtconnect"),
    Search("binary (RRT)", "binary", "rrt"),
    Search("binary (RRT-Connect)", "binary", "rrtconnect"),
)
"""Every estimator and planner configuration of sfx that applies to these scenarios (the
grid solver is for point masses only); the first is sfx's recommended one."""
ROADMAP: tuple[Search, ...] = (
    Search("roadmap", "roadmap", "-"),
    Search("roadmap + seed + refine", "roadmap", "-", (SEED, "estimator.refine=0.5")),
    Search("roadmap + seed", "roadmap", "-", (SEED,)),
    Search("roadmap + seed + blocks", "roadmap", "-", (SEED, "estimator.block_fraction=1.0")),
    Search("roadmap + seed + half blocks", "roadmap", "-",
           (SEED, "estimator.block_fraction=0.5")),
)
"""The compiled bottleneck roadmap, where this checkout has it (plain; from the best
certified seed path with half the samples lowering its bottleneck; from the seed path,
every sample in the roadmap; the same with every local sample, or half of them, a block
move of a few band or strap points)."""
PROBE_FRAMES = {"mask": 43, "fish": 69, "band": 3}
"""The frame each scenario's calibration probe runs on (mask D, fish D, band n6)."""
PHASES = {
    "long0": ("key", (0,), 300.0, (0,)),
    "sweep": ("key", (0,), 30.0, None),
    "frames": ("other", (0,), 60.0, (0,)),
    "long12": ("key", (1, 2), 300.0, (0,)),
    "roadmap": ("key", (0,), 300.0, "roadmap"),
    "long_second": ("key", (0,), 300.0, (1,)),
    "short_key": ("key", (0, 1, 2), 20.0, (0,)),
    "short_frames": ("other", (0,), 10.0, (0,)),
    "short_roadmap": ("key", (0,), 20.0, "roadmap"),
    "short_roadmap12": ("key", (1, 2), 20.0, ("roadmap + seed",)),
    "short_roadmap_frames": ("other", (0,), 10.0, ("roadmap + seed",)),
    "short_blocks": ("key", (1, 2, 3), 15.0, ("roadmap + seed + blocks",)),
    "short_half_blocks": ("key", (1, 2, 3), 15.0, ("roadmap + seed + half blocks",)),
    "short_half_blocks_frames": ("other", (0,), 10.0, ("roadmap + seed + half blocks",)),
}
"""Phase: (frames, seeds, idle-equivalent seconds per run, configurations: indices into
:data:`CONFIGS`, None for all, ``"roadmap"`` for all of :data:`ROADMAP`, or a tuple of
:data:`ROADMAP` labels). They run in this order after the scripted escapes
(``scripted``). The ``short_*`` phases are a short version for a machine that cannot
spend the long phases' hours: BIT* + seed + refine (the optimal estimator's recommended
configuration), 20 s x 3 seeds on the key frames and 10 s on the other plotted frames;
every roadmap configuration for 20 s on the key frames (seed 0), the seeded roadmap with
seeds 1 and 2 too and for 10 s on the other frames;
the table's provenance says which phases finished."""
SAFETY = 12.0
"""The wall-clock safety net of a run: this many times its idle-equivalent seconds (a
process at nice 19 on a shared machine gets a fraction of a core)."""


def has_roadmap() -> bool:
    """Whether this checkout offers ``estimator=roadmap``."""
    return (REPO / "conf" / "estimator" / "roadmap.yaml").exists()


# ----------------------------------------------------------------------------- frames


def key_frames(scenario: str) -> dict[str, int]:
    """The key frames: mask and fish A-D (:func:`sfx.studies.qualitative.key_frames`),
    band every n_b (labels n3..n9)."""
    if scenario == "band":
        from sfx.config import compose
        from sfx.scenarios import frames_of

        return {f.label: f.index for f in frames_of(compose(["scenario=band"]).scenario)}
    from sfx.studies.qualitative import key_frames as qual_keys

    return qual_keys(scenario)


def plotted_frames(scenario: str) -> list[int]:
    """The frames the figures plot: every 4th, the last and the key frames (every band
    frame)."""
    from sfx.config import compose
    from sfx.scenarios import frames_of
    from sfx.studies.qualitative import frames_to_run

    n = len(frames_of(compose([f"scenario={scenario}"]).scenario))
    keys = key_frames(scenario)
    if scenario == "band":
        return sorted(keys.values())
    return frames_to_run(n, FRAME_STEP, keys)


def configs(which) -> tuple[Search, ...]:
    """The configurations a phase runs (:data:`PHASES`)."""
    if which is None:
        return CONFIGS
    if which == "roadmap":
        which = tuple(s.label for s in ROADMAP)
    if isinstance(which[0], str):  # labels of the roadmap's configurations
        return tuple(s for s in ROADMAP if s.label in which) if has_roadmap() else ()
    return tuple(CONFIGS[i] for i in which)


# ----------------------------------------------------------------------------- budgets


def overrides(scenario: str, frame: int, search: Search, seed: int, iterations: int,
              time_s: float, store: str, per_search: int | None = None) -> list[str]:
    """The Hydra overrides of one search run (iteration budget, safety-net time)."""
    o = [f"scenario={scenario}", f"frame={frame}", f"estimator={search.estimator}",
         f"budget.iterations={int(iterations)}", f"budget.time_s={time_s:g}", f"seed={seed}",
         f"store={store}"]
    if search.estimator == "optimal":
        o.append(f"planner={search.planner}")
    elif search.estimator in ("conservative", "binary"):
        o += [f"estimator.planner={search.planner}",
              f"estimator.iterations_per_search={int(per_search or 1000)}"]
    return o + list(search.extra)


def _cpu_of(over: list[str]) -> tuple[float, int]:
    """Process CPU seconds of one run (not stored) and the iterations it was given."""
    from sfx.config import compose
    from sfx.run import run

    cfg = compose(["~tuned", "~tuned_planner", *over, "store="])
    t0 = time.process_time()
    run(cfg)
    return time.process_time() - t0, int(cfg.budget.iterations)


def calibrate(scenarios: Sequence[str] = SCENARIOS, searches: Sequence[Search] | None = None,
              probe_s: float = 2.0, path: Path | None = None) -> dict:
    """Iterations per second of process CPU time (the idle-equivalent rate: one process on
    an idle core gets its wall time as CPU time), per scenario and configuration.

    Each probe runs on :data:`PROBE_FRAMES` with 200 iterations, doubled until a run takes
    ``probe_s`` CPU seconds more than a run of 20 (the scene and the seed search, which
    can take longer than ``probe_s`` themselves), then with twice as many: the rate is
    the second run's extra iterations over its extra CPU time (the scene, the seed search and compiling are
    paid by both), so that a budget of N seconds gives at least N seconds of search.
    Sublevel searches (conservative, binary) probe with 500 RRT
    iterations per search and then get as many per search as one second gives (the
    estimators' default ``iteration_time_s``)."""
    searches = list(searches or (CONFIGS + (ROADMAP if has_roadmap() else ())))
    out: dict = {"probe_s": probe_s, "frames": PROBE_FRAMES, "rates": {}}
    if path is not None and path.exists():  # resume: keep the probes already made
        out["rates"] = json.loads(path.read_text()).get("rates", {})
    for scenario in scenarios:
        for s in searches:
            if f"{scenario}/{s.label}" in out["rates"]:
                continue
            def probe(n: int, s=s, scenario=scenario) -> float:
                return _cpu_of(overrides(scenario, PROBE_FRAMES[scenario], s, 0, n, 3600.0, "",
                                         per_search=500))[0]

            probe(20)  # compiling (numba) and caches: paid once per process, not measured
            base = probe(20)  # the scene and the seed search: paid by every run
            n = 200
            cpu = probe(n)
            while cpu - base < probe_s and n < 2**22:
                n *= 2
                cpu = probe(n)
            cpu2 = probe(2 * n)  # the marginal rate: scene, seed search and compiling aside
            rate = n / max(cpu2 - cpu, 1e-3 * cpu2)
            out["rates"][f"{scenario}/{s.label}"] = {
                "iterations_per_s": rate, "probe_iterations": [n, 2 * n],
                "probe_cpu_s": [cpu, cpu2]}
            log.info("calibrated %s / %s: %.0f iterations per CPU second", scenario, s.label,
                     rate)
            if path is not None:
                write_json(out, path)
    return out


def rate_of(calibration: dict, scenario: str, search: Search) -> float:
    try:
        return float(calibration["rates"][f"{scenario}/{search.label}"]["iterations_per_s"])
    except KeyError:
        raise KeyError(f"no calibration for {scenario} / {search.label}: run "
                       "`python -m sfx.studies.best_known calibrate`") from None


# ----------------------------------------------------------------------------- runs


def phase_runs(phase: str, calibration: dict, store: str = STORE,
               scenarios: Sequence[str] = SCENARIOS) -> list[tuple[str, int, Search, int, int, list[str]]]:
    """The runs of one phase: (scenario, frame, search, seed, iterations, overrides)."""
    which_frames, seeds, equiv_s, which = PHASES[phase]
    out = []
    for scenario in scenarios:
        keys = set(key_frames(scenario).values())
        frames = (sorted(keys) if which_frames == "key"
                  else [f for f in plotted_frames(scenario) if f not in keys])
        for s in configs(which):
            rate = rate_of(calibration, scenario, s)
            its = max(1, int(math.ceil(rate * equiv_s)))
            per_search = max(1, int(round(rate))) if s.estimator in ("conservative",
                                                                      "binary") else None
            for f in frames:
                for seed in seeds:
                    out.append((scenario, f, s, seed, its,
                                overrides(scenario, f, s, seed, its, SAFETY * equiv_s, store,
                                          per_search)))
    return out


def run_phase(phase: str, calibration: dict, store: str = STORE, n_jobs: int = 2,
              progress: bool = True, scenarios: Sequence[str] = SCENARIOS) -> int:
    """Run one phase's searches (those already in the store are skipped); returns how
    many runs the phase has."""
    from sfx.bench.machine import commit
    from sfx.studies.runner import run_many

    runs = phase_runs(phase, calibration, store, scenarios)
    log.info("phase %s: %d runs", phase, len(runs))
    t0 = time.time()
    run_many([r[-1] for r in runs], n_jobs=n_jobs, progress=progress, desc=phase)
    _log(store, {"phase": phase, "scenarios": list(scenarios), "runs": len(runs),
                 "commit": commit(),
                 "started": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime(t0)),
                 "wall_s": round(time.time() - t0, 1)})
    return len(runs)


def _log(store: str, entry: dict) -> None:
    """One line per finished phase in ``<store>/phases.jsonl`` (the provenance's log)."""
    p = Path(store) / "phases.jsonl"
    p.parent.mkdir(parents=True, exist_ok=True)
    with p.open("a") as f:
        f.write(json.dumps(entry) + "\n")


def run_scripted(store: str = STORE, scenarios: Sequence[str] = SCENARIOS) -> Path:
    """Certify the scripted escapes (every seed candidate) of every plotted frame; one JSON
    per scenario under ``<store>/scripted/`` with each frame's best path."""
    from sfx.config import compose
    from sfx.scenarios import load_scene
    from sfx.seeds import evaluate

    folder = Path(store) / "scripted"
    folder.mkdir(parents=True, exist_ok=True)
    for scenario in scenarios:
        target = folder / f"{scenario}.json"
        if target.exists():
            continue
        cfg = compose([f"scenario={scenario}"]).scenario
        rows = []
        for f in plotted_frames(scenario):
            with load_scene(cfg, f) as scene:
                t0 = time.process_time()
                found = evaluate(scene.problem, seed=0)
                rows.append({"frame": f, "best": found.cost, "name": found.name,
                             "cpu_s": time.process_time() - t0,
                             "path": None if found.path is None else found.path.tolist(),
                             "outcomes": [[o.name, o.cost, o.note] for o in found.outcomes]})
            log.info("scripted %s[%d]: %.6g J (%s)", scenario, f, found.cost, found.name)
        write_json(rows, target)
        from sfx.bench.machine import commit

        _log(store, {"phase": f"scripted {scenario}", "frames": len(rows), "commit": commit(),
                     "cpu_s": round(sum(r["cpu_s"] for r in rows), 1)})
    return folder


# ----------------------------------------------------------------------------- the table


COLUMNS = ("scenario", "frame", "label", "key", "dof", "best_known_J", "found_by", "how",
           "seed", "budget_iterations", "idle_equivalent_s", "wall_time_s", "runs",
           "runs_within_1pct", "scripted_J", "e_start_J", "reference_J", "reference", "path")
"""The table's columns (see data/best_known/README.md)."""


def _frame_info(scenario: str) -> dict[int, dict]:
    from sfx.config import compose
    from sfx.scenarios import frames_of, load_scene

    cfg = compose([f"scenario={scenario}"]).scenario
    out = {}
    for f in frames_of(cfg):
        if f.index not in plotted_frames(scenario):
            continue
        with load_scene(cfg, f.index) as scene:
            ref, note = scene.reference, ""
            if scenario == "band":
                note = "the paper's 1/2 k n_b (s2 - s1)^2 (an upper bound)"
            elif scenario == "mask":
                ref, note = f.params.get("removal_bound"), "the frames' scripted removal bound"
            out[f.index] = {"label": f.label, "dof": scene.problem.model.n_dof,
                            "e_start": scene.problem.e_start,
                            "reference": math.nan if ref is None else float(ref), "note": note}
    return out


def build_table(store: str = STORE, calibration: dict | None = None,
                out_dir: str | Path = DATA) -> pd.DataFrame:
    """Write the table, its paths and its provenance from whatever is in ``store``."""
    from sfx.store import ResultStore

    out_dir = Path(out_dir)
    (out_dir / "paths").mkdir(parents=True, exist_ok=True)
    calibration = calibration or json.loads((out_dir / "calibration.json").read_text())
    results = [r for r in ResultStore(store).results() if r.scenario in SCENARIOS]
    labels = {s.label: s for s in CONFIGS + ROADMAP}
    previous = _previous_rows(out_dir)  # read before any path file is rewritten
    carried: list[dict] = []
    rows = []
    for scenario in SCENARIOS:
        info = _frame_info(scenario)
        keys = set(key_frames(scenario).values())
        scripted_file = Path(store) / "scripted" / f"{scenario}.json"
        scripted = ({r["frame"]: r for r in json.loads(scripted_file.read_text())}
                    if scripted_file.exists() else {})
        for f, meta in info.items():
            cands = []
            sc = scripted.get(f)
            if sc is not None and sc["path"] is not None and math.isfinite(float(sc["best"])):
                cands.append({"value": float(sc["best"]), "found_by": "scripted",
                              "how": f"scripted escape: {sc['name']}", "seed": 0,
                              "its": 0, "equiv": sc["cpu_s"], "wall": sc["cpu_s"],
                              "path": np.asarray(sc["path"])})
            for r in results:
                if r.frame != f or r.scenario != scenario:
                    continue
                label = _label_of(r, labels)
                if label is None:
                    continue
                its = int(r.config.get("budget", {}).get("iterations") or 0)
                rate = float(calibration["rates"].get(f"{scenario}/{label}", {}).get(
                    "iterations_per_s", math.nan))
                how = f"{label}, seed {r.seed}"
                if r.seed_path:
                    improved = r.found and not r.seed_path.endswith(f"{r.escape_energy:.6g} J")
                    how += (f", from the seed path '{r.seed_path}'" if improved
                            else f" (its seed path '{r.seed_path}', not improved)")
                cands.append({"value": r.escape_energy if r.found else math.inf,
                              "found_by": label, "how": how, "seed": r.seed, "its": its,
                              "equiv": its / rate if rate > 0 else math.nan,
                              "wall": r.wall_time_s, "path": r.path})
            finite = [c for c in cands if math.isfinite(c["value"]) and c["path"] is not None]
            best = min(finite, key=lambda c: c["value"]) if finite else None
            runs = len(cands)
            old = previous.get((scenario, f))
            if old is not None and (best is None or  # lower beyond rounding
                                    old["value"] < best["value"] * (1 - 1e-9) - 1e-15):
                kept = _recertified(scenario, f, old)
                if kept is not None:
                    finite.append(kept)
                    best = kept
                    carried.append({"scenario": scenario, "frame": f, "value": kept["value"],
                                    "found_by": kept["found_by"]})
            row = {"scenario": scenario, "frame": f, "label": meta["label"], "key": f in keys,
                   "dof": meta["dof"], "runs": runs,
                   "scripted_J": float(sc["best"]) if sc is not None else math.nan,
                   "e_start_J": meta["e_start"], "reference_J": meta["reference"],
                   "reference": meta["note"]}
            if best is None:
                row.update(best_known_J=math.inf, found_by="-", how="no certified path",
                           seed=-1, budget_iterations=0, idle_equivalent_s=0.0,
                           wall_time_s=0.0, runs_within_1pct=0, path="")
            else:
                name = f"paths/{scenario}_{f}.csv"
                _write_path(out_dir / name, best["path"])
                tol = 0.01 * best["value"] + 1e-9
                row.update(best_known_J=best["value"], found_by=best["found_by"],
                           how=best["how"], seed=best["seed"], budget_iterations=best["its"],
                           idle_equivalent_s=best["equiv"], wall_time_s=best["wall"],
                           runs_within_1pct=sum(c["value"] <= best["value"] + tol
                                                for c in finite), path=name)
            rows.append(row)
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    from sfx.store import write_atomic

    write_atomic(out_dir / "best_known.csv", table.to_csv(index=False))
    write_json({**_provenance(store, calibration, results), "carried": carried},
               out_dir / "provenance.json")
    return table


def _previous_rows(out_dir: Path) -> dict[tuple[str, int], dict]:
    """The table already in ``out_dir`` (finite rows with a path), keyed by (scenario,
    frame): each row's value, how it was found and its path (read now, before the new
    table rewrites the path files)."""
    table = out_dir / "best_known.csv"
    if not table.exists():
        return {}
    out = {}
    for r in pd.read_csv(table).to_dict("records"):
        path = out_dir / str(r["path"])
        if not (math.isfinite(float(r["best_known_J"])) and isinstance(r["path"], str)
                and path.exists()):
            continue
        out[(r["scenario"], int(r["frame"]))] = {
            "value": float(r["best_known_J"]), "found_by": r["found_by"], "how": r["how"],
            "seed": int(r["seed"]), "its": int(r["budget_iterations"]),
            "equiv": float(r["idle_equivalent_s"]), "wall": float(r["wall_time_s"]),
            "path": pd.read_csv(path).to_numpy(dtype=float)}
    return out


def _recertified(scenario: str, frame: int, old: dict) -> dict | None:
    """A row of the previous table as a candidate, if its path still certifies in this
    code's scene (in bounds, dense certificate), at the cost certified now; else None
    (logged). So a rerun never loses a lower value an earlier run found (a wall-clock
    safety net that binds earlier on a slower machine, a phase not rerun), and a value
    whose path the current geometry rejects is dropped."""
    from sfx.config import compose
    from sfx.scenarios import load_scene

    cfg = compose([f"scenario={scenario}"]).scenario
    with load_scene(cfg, frame) as scene:
        p = scene.problem
        cert = p.certify(old["path"]) if p.in_bounds(old["path"]).all() else None
    if cert is None or not cert.valid:
        log.info("%s[%d]: the previous table's %.6g J no longer certifies (%s): dropped",
                 scenario, frame, old["value"], "out of bounds" if cert is None else cert.failure)
        return None
    log.info("%s[%d]: kept the previous table's %.6g J (re-certified: %.6g J)", scenario,
             frame, old["value"], cert.cost)
    how = old["how"]
    if "carried over" not in how:
        how += " (carried over from an earlier table, re-certified)"
    return {**old, "value": float(cert.cost), "how": how}


def _label_of(r, labels: dict) -> str | None:
    """The configuration label of a stored run (None if it is none of :data:`CONFIGS`)."""
    cfg = r.config
    est = cfg.get("estimator", {})
    for label, s in labels.items():
        if est.get("name") != s.estimator:
            continue
        if s.estimator == "optimal" and cfg.get("planner", {}).get("name") != s.planner:
            continue
        if s.estimator in ("conservative", "binary") and est.get("planner") != s.planner:
            continue
        if bool(est.get("seed_path", False)) != (SEED in s.extra):
            continue
        if any(abs(float(est.get(k, 0.0) or 0.0) - _fraction(s, k)) > 1e-12
               for k in ("refine", "block_fraction")):
            continue
        return label
    return None


def _fraction(search: Search, key: str) -> float:
    """The value a search sets ``estimator.<key>`` to (0 where it leaves it unset)."""
    return next((float(e.split("=")[1]) for e in search.extra
                 if e.startswith(f"estimator.{key}=")), 0.0)


def _write_path(path: Path, x: np.ndarray) -> None:
    from sfx.store import write_atomic

    x = np.asarray(x, float)
    header = ",".join(f"x{i}" for i in range(x.shape[1]))
    body = "\n".join(",".join(repr(float(v)) for v in row) for row in x)
    write_atomic(path, header + "\n" + body + "\n")


def _provenance(store: str, calibration: dict, results: list) -> dict:
    from sfx.bench.machine import describe

    phases = {}
    for phase in PHASES:
        try:
            runs = phase_runs(phase, calibration, store)
        except KeyError:
            continue
        keys = {_key(o) for *_, o in runs}
        done = sum(1 for r in results if r.config_hash in keys)
        phases[phase] = {"runs": len(runs), "finished": done,
                         "idle_equivalent_s_per_run": PHASES[phase][2]}
    spent = {}
    for r in results:
        spent.setdefault(r.scenario, 0.0)
        spent[r.scenario] += r.wall_time_s
    logfile = Path(store) / "phases.jsonl"
    history = ([json.loads(line) for line in logfile.read_text().splitlines() if line.strip()]
               if logfile.exists() else [])
    return {"machine": describe(), "phases": phases, "stored_runs": len(results),
            "wall_time_s_by_scenario": spent, "log": history,
            "calibration": calibration, "safety_factor": SAFETY}


def _key(over: list[str]) -> str:
    from sfx.config import compose
    from sfx.store import config_key

    return config_key(compose(["~tuned", "~tuned_planner", *over]))


def load_table(scenario: str | None = None, path: str | Path | None = None) -> pd.DataFrame:
    """The best-known table (one row per plotted frame), or one scenario's rows."""
    table = pd.read_csv(Path(path) if path else DATA / "best_known.csv")
    return table if scenario is None else table[table["scenario"] == scenario].reset_index(
        drop=True)


def best_known_path(scenario: str, frame: int, root: str | Path | None = None) -> np.ndarray:
    """The certified path behind a frame's best-known value (n, dim)."""
    root = Path(root) if root else DATA
    table = load_table(path=root / "best_known.csv")
    row = table[(table["scenario"] == scenario) & (table["frame"] == frame)]
    if row.empty or not isinstance(row["path"].iloc[0], str):
        raise KeyError(f"no best-known path for {scenario}[{frame}]")
    return np.loadtxt(root / row["path"].iloc[0], delimiter=",", skiprows=1, ndmin=2)


# ----------------------------------------------------------------------------- CLI


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m sfx.studies.best_known",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("command", choices=["calibrate", "run", "table", "all"])
    ap.add_argument("--phases", nargs="*",
                    default=["scripted", *(p for p in PHASES if not p.startswith("short"))],
                    help="phases to run, in order (default: scripted and the long ones; "
                         "short: scripted and every short_* phase)")
    ap.add_argument("--scenarios", nargs="*", default=list(SCENARIOS), choices=SCENARIOS,
                    help="the scenarios the phases run (default: all; the table keeps "
                         "every stored run)")
    ap.add_argument("--store", default=str(REPO / STORE))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                "NUMBA_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # one core per process: CPU time = idle wall time
    cal_file = DATA / "calibration.json"
    if a.command in ("calibrate", "all"):  # the configurations the phases run; resumes
        needed = {s.label: s for p in a.phases if p in PHASES for s in configs(PHASES[p][3])}
        write_json(calibrate(a.scenarios, list(needed.values()) or None, path=cal_file),
                   cal_file)
    if a.command in ("run", "all"):
        calibration = json.loads(cal_file.read_text())
        for phase in a.phases:
            if phase == "scripted":
                run_scripted(a.store, a.scenarios)
            else:
                run_phase(phase, calibration, a.store, a.jobs, not a.no_progress, a.scenarios)
            log.info("phase %s done", phase)
    if a.command in ("table", "all"):
        table = build_table(a.store)
        with pd.option_context("display.width", 200, "display.max_rows", 200):
            sys.stdout.write(table.drop(columns=["how", "path", "reference"]).to_string(
                index=False) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
