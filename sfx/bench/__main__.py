"""``python -m sfx.bench [--suite full|smoke] [--only SECTION ...] [--reproduce]``.

Writes ``reports/bench/summary.md`` (the targets table first), ``results.json`` (every
table and the machine), ``runs.csv`` (one row per planner run) and ``dof.png``. Runs
are kept in ``reports/bench/.partial.jsonl`` while the benchmark is unfinished, so a
killed benchmark resumes at the same commit; it is removed when the summary is written.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
import time
from pathlib import Path

import pandas as pd

from sfx.bench import deformable as D
from sfx.bench import roadmap as RM
from sfx.bench import suite as S
from sfx.bench.machine import describe
from sfx.store import write_atomic

ROOT = Path(__file__).resolve().parents[2]


def _say(text: str) -> None:
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def _md(df: pd.DataFrame, floatfmt: str = ".4g") -> str:
    return df.to_markdown(index=False, floatfmt=floatfmt)


def _pct(x: float) -> str:
    return "no path" if not math.isfinite(x) else f"{100 * x:+.2f} %"


def _targets(tabs: dict, s: S.Suite, reproduce: dict) -> pd.DataFrame:
    T = S.TARGETS
    rows = []
    if "2d" in tabs:
        t = tabs["2d"]
        for group in ("fixed", "random"):
            d = t[(t["group"] == group) & (t["name"] == S.CONFIGS_2D[0][0])]
            if len(d):
                d = d.iloc[0]
                rows.append((f"2D {group} instance(s): time to 2 % of exact, median (worst) over "
                             f"{d['runs']} runs, sfx default BIT*", "<= 0.3 s",
                             f"{d['t2_median_s']:.3f} s ({d['t2_worst_s']:.3f} s)",
                             d["t2_median_s"] <= T["2d_time_to_2pct_median_s"]))
                rows.append((f"2D {group}: C-bar after {s.time_2d:g} s, mean (min, worst)",
                             "<= 1.005, never < 0.999",
                             f"{d['cbar_mean']:.4f} ({d['cbar_min']:.4f}, {d['cbar_worst']:.4f})",
                             bool(d["meets C-bar"])))
    if "hook" in tabs:
        h = tabs["hook"]
        d = h[h["config"].str.startswith("sfx default") & (h["time_s"] == 30.0)]
        for t_ in sorted(h["time_s"].unique()):
            dd = h[h["config"].str.startswith("sfx default") & (h["time_s"] == t_)]
            if len(dd):
                dd = dd.iloc[0]
                rows.append((f"hook frame B: mean relative error at {t_:g} s ({dd['runs']} seeds)",
                             "<= 1 % at 30 s" if t_ == 30.0 else "-", _pct(dd["mean_rel_error"]),
                             dd["mean_rel_error"] <= T["hook_rel_error_30s"] if t_ == 30.0
                             else None))
        del d
    if "throughput" in tabs:
        tp = tabs["throughput"]
        for _, r in tp[tp["collision test"] == "sfx default"].iterrows():
            hook = r["scenario"].startswith("hook")
            rows.append((f"validity checks/s through OMPL, {r['scenario']} (edge states/s)",
                         ">= 100 000/s" if hook else "-",
                         f"{r['isvalid_per_s']:,.0f} ({r['edge_states_per_s']:,.0f})",
                         r["isvalid_per_s"] >= T["hook_isvalid_per_s"] if hook else None))
    if "band" in tabs:
        b = tabs["band"]
        d = b[b["name"].str.startswith("sfx default")]
        worst = d["worst_rel_error"].max()
        rows.append((f"band: relative error at {s.band_time:g} s, n_b = "
                     f"{d['n_b'].min()}..{d['n_b'].max()}, worst n_b and seed "
                     f"(reference is an upper bound: negative is lower)", "<= +20 % every n_b",
                     ", ".join(f"{n}: {_pct(e)}" for n, e in zip(d["n_b"], d["worst_rel_error"],
                                                                 strict=True)),
                     bool(worst <= T["band_rel_error"])))
    if "dof" in tabs:
        rows.append(("cost growth with DoF (band): time to <= +20 %", "plotted", "dof.png", None))
    if "roadmap_throughput" in tabs:
        for _, r in tabs["roadmap_throughput"].iterrows():
            rows.append((f"roadmap: states checked/s against the bare kernel, {r['scenario']}",
                         ">= 50 %", f"{100 * r['ratio']:.0f} % ({r['states per cpu s']:,.0f}/s "
                         f"of {r['bare kernel states per cpu s']:,.0f}/s)",
                         bool(r["ratio"] >= T["roadmap_kernel_ratio"])))
    if "roadmap_time" in tabs:
        t = tabs["roadmap_time"]
        for inst, d in t.groupby("instance", sort=False):
            cells = ", ".join(f"{r['name']}: {r['t_median_s']:.3g} s" for _, r in d.iterrows())
            rows.append((f"roadmap: time to within {100 * d['tolerance'].iloc[0]:g} % of the "
                         f"reference, {inst} (median)", "-", cells, None))
    if reproduce:
        rows.append(("`sfx.reproduce --profile quick` from an empty store", "<= 30 min",
                     f"{reproduce['wall_min']:.1f} min (commit {reproduce['commit']}, "
                     f"{reproduce['date']})", reproduce["wall_min"] <= T["reproduce_quick_min"]))
    df = pd.DataFrame(rows, columns=["measure", "target", "result", "met"])
    df["met"] = df["met"].map({True: "yes", False: "**no**", None: "-"})
    return df


def _merge_previous(out: Path, s: S.Suite, tabs: dict, rows: list[dict],
                    measured: dict) -> tuple[dict, list[dict], dict]:
    """Sections not measured now, taken from the last results.json/runs.csv of the suite."""
    res, runs = out / "results.json", out / "runs.csv"
    if not res.exists():
        return tabs, rows, measured
    old = json.loads(res.read_text())
    if old.get("suite") != s.name:
        return tabs, rows, measured
    when = old.get("measured", {})
    for key, table in old.get("tables", {}).items():
        if key not in tabs:
            tabs[key] = pd.DataFrame(table)
            measured[key] = when.get(key, {"commit": old["machine"]["commit"],
                                           "date": old["machine"]["date"]})
    if runs.exists():
        sections = {r["section"] for r in rows}
        kept = pd.read_csv(runs, keep_default_na=False)
        rows = [*kept[~kept["section"].isin(sections)].to_dict("records"), *rows]
    return tabs, rows, measured


def write_summary(out: Path, s: S.Suite, machine: dict, tabs: dict, rows: list[dict],
                  reproduce: dict, wall_min: float, measured: dict | None = None) -> None:
    parts = [
        "# sfx benchmarks\n",
        f"Suite `{s.name}`, {machine['date']}, commit `{machine['commit']}`, "
        f"{wall_min:.1f} min in all. Machine: {machine['cpu']}, {machine['cores']} cores, "
        f"{machine['memory_gib']} GiB, {machine['os']}, Python {machine['python']}; "
        + ", ".join(f"{k} {v}" for k, v in machine["packages"].items())
        + f". Load average at start: {machine['load_average_at_start']}. Runs go two at a "
        "time (one process per core) except the throughput and ablation measures, which run "
        "alone. Speed figures are ratios against a baseline measured in this run. Escape "
        "energies are certified upper bounds; relative errors are against each instance's "
        "reference (2D: exact grid value; hook: exact per-frame value; band: the paper's "
        "value, an upper bound).\n",
        "## Targets\n", _md(_targets(tabs, s, reproduce)), "",
    ]
    stale = sorted({f"{k}: `{v['commit']}` ({v['date']})" for k, v in measured.items()
                    if v.get("commit") != machine["commit"]}) if measured else []
    if stale:
        parts.insert(2, "Sections kept from an earlier run of this suite: " + "; ".join(stale)
                     + ".\n")
    if "ablation" in tabs:
        parts += ["## Ablation: what each lever gives\n",
                  f"BIT* on hook frame B for {s.ablation_iterations} iterations (seed 0, "
                  "1000 samples/batch), levers added one at a time; the ratio is iterations/s "
                  "against the first row (the discrete validator checks different states, so "
                  "the rows' paths differ).\n", _md(tabs["ablation"]), "",
                  f"Parallel processes: {s.parallel_runs} runs of the same work "
                  "(OMPL's bindings hold the GIL: processes, not threads).\n",
                  _md(tabs["parallel"]), ""]
        acc = []
        if "hook" in tabs:
            h = tabs["hook"]
            for _, r in h[h["time_s"] == 30.0].iterrows():
                acc.append(("hook B, 30 s", r["config"], _pct(r["mean_rel_error"]), r["runs"]))
        if "band" in tabs:
            b = tabs["band"]
            for name, d in b.groupby("name", sort=False):
                acc.append((f"band n_b={d['n_b'].min()}..{d['n_b'].max()}, {s.band_time:g} s",
                            name, "worst n_b: " + _pct(d["worst_rel_error"].max()),
                            int(d["runs"].sum())))
        if acc:
            parts += ["Accuracy levers (the same budget; mean relative error):\n",
                      _md(pd.DataFrame(acc, columns=["instance", "configuration",
                                                     "error", "runs"])), ""]
    titles = {
        "throughput": ("Validity checks through OMPL", "`SpaceInformation.isValid` on "
                       f"{s.throughput_states} states from OMPL's uniform sampler and "
                       "`checkMotion` on edges of 10x the motion resolution (states checked "
                       "per second); ratio = checks/s against sfx's default on the same states."),
        "2d": ("2D ellipse benchmark", f"{s.time_2d:g} s per run, seeds 0..{s.seeds_2d - 1}; "
               "the fixed instance (exact 0.85 J) for every configuration and "
               f"{s.random_instances} random instances for sfx's default. Their reference is "
               "the grid's certified path value (800^2 cells), exact to about a cell (0.1 %); "
               "the grid's certified lower bound is the correctness check (a bound below it "
               "would be wrong: column below_certified_lower_bound). t2 = time until the "
               "certified bound is within 2 % (inf: never), C-bar = certified escape energy "
               "/ reference."),
        "hook": ("Hook frame B", f"seeds 0..{s.hook_seeds - 1}; configured runs of each "
                 "budget, and plain BIT*'s certified bound read off its anytime trace."),
        "band": ("Band", f"{s.band_time:g} s per run; sfx default seeds 0..{s.band_seeds - 1}, "
                 "plain BIT* seed 0."),
        "roadmap_throughput": (
            "Roadmap: states checked per second against the bare kernel",
            f"One `estimator=roadmap` run of {s.roadmap_samples} samples per scenario (seed "
            "0; a seed path on the band, mask and fish), recording the states it checks; "
            "states per CPU second through the roadmap (sampling, neighbours, Kruskal, "
            "certificates: all its work) against `collision.compiled()` looping over the "
            "same states in compiled code (ratio). Compile s: compiling or loading numba's "
            "cached code before the run's clock starts (not charged to its budget)."),
        "roadmap_time": (
            "Roadmap against sfx's default and plain BIT*: time to the target",
            f"Seeds 0..{s.roadmap_seeds - 1}, the same time budget per configuration "
            f"(2D {s.roadmap_time_2d:g} s, hook {s.roadmap_hook_time:g} s, others "
            f"{s.roadmap_time:g} s); target: within `tolerance` of `reference_J` (2D, hook: "
            "exact values, 1 %; band, mask, fish: the best-known value of "
            "`reference_source`, 5 %); t = when the certified bound first reached it (inf: "
            "never). per_s: iterations (BIT*) or samples (roadmap) per second; the ratios are "
            "against the roadmap's row of the same instance, measured in this run. "
            "below_reference: runs that found a lower certified value than the reference."),
        "roadmap_dof": (
            "Roadmap: cost growth with degrees of freedom (band)",
            "Median time (s) to within 5 % of the best-known value, per n_b (3 n_b DoF)."),
        "additional": ("Fish on a hook, Rubik cube, snap lock: tuned defaults", "One key "
                       "frame each (hook-fish D: exact reference; cube frame 3: none; snap "
                       "lock B: the withdrawal sweep's upper bound), iteration budgets with a "
                       "120 s safety net, seeds 0..n-1; sfx's tuned default (conf/tuned: "
                       "seed path + refinement) against plain BIT* (~tuned ~tuned_planner). "
                       "certified: runs with a certified path."),
        "dof": ("Cost growth with degrees of freedom", "Time to a certified bound within "
                f"+{s.dof_error:.0%} of the band's reference: sfx's default is the smallest "
                f"budget of {list(s.dof_budgets) + [s.band_time]} s that reached it (seed 0); "
                "plain BIT* from its anytime trace. ![dof](dof.png)"),
        "converge_summary": ("Deformable frames: time to within 5 % of the best-known value",
                             f"{s.converge_time:g} s per run, seeds 0..{s.converge_seeds - 1}, "
                             "plain settings (no tuned defaults), on the key frames of the "
                             "mask, the fish and the band; the reference is each frame's "
                             "best-known value (`data/best_known/`; within 1 mJ where it is "
                             "0 J). Per scenario and configuration: key frames every seed "
                             "reached, the median over key frames of the median time, the "
                             "worst time of any seed and frame (inf: some run never got "
                             "there) and the median final value over the best-known one. The "
                             "fastest configuration per scenario (most frames reached, then "
                             "the lowest worst time) is its tuned default (`conf/tuned/`)."),
        "converge": ("Deformable key frames, per frame", "The rows behind the table above "
                     "(median and worst over seeds of the time to within 5 %)."),
        "deformable": ("Radish, starfish, rope", D.CAPTION),
    }
    measured = measured or {}
    for key, (title, cap) in titles.items():
        if key in tabs:
            when = measured.get(key, {})
            if when and when.get("commit") != machine["commit"]:
                cap += f" Measured at commit `{when['commit']}`, {when['date']}."
            parts += [f"## {title}\n", cap + "\n", _md(tabs[key]), ""]
    if not reproduce:
        parts += ["`sfx.reproduce --profile quick` was not timed (`python -m sfx.bench "
                  "--reproduce` times it from an empty store).\n"]
    write_atomic(out / "summary.md", "\n".join(parts) + "\n")
    write_atomic(out / "results.json", json.dumps(
        {"suite": s.name, "machine": machine, "targets": S.TARGETS, "reproduce": reproduce,
         "measured": measured, "tables": {k: v.to_dict("records") for k, v in tabs.items()}},
        indent=1, default=str))
    if rows:
        write_atomic(out / "runs.csv", pd.DataFrame(rows).to_csv(index=False))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m sfx.bench", description=__doc__.split("\n")[0])
    ap.add_argument("--suite", default="full", choices=sorted(S.SUITES))
    ap.add_argument("--only", nargs="*", choices=S.SECTIONS, help="sections (default: all)")
    ap.add_argument("--out", default=str(ROOT / "reports" / "bench"))
    ap.add_argument("--jobs", type=int, default=2, help="processes for the accuracy runs")
    ap.add_argument("--reproduce", action="store_true",
                    help="also time sfx.reproduce --profile quick from an empty store")
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    s = S.SUITES[a.suite]
    only = set(a.only or S.SECTIONS)
    out = Path(a.out)
    machine = describe()
    partial = S.Partial(out / f".partial-{s.name}.jsonl", machine["commit"])
    t0 = time.perf_counter()
    tabs: dict[str, pd.DataFrame] = {}
    if "throughput" in only:
        _say("bench: throughput")
        tabs["throughput"] = S.throughput(s)
    if "roadmap" in only:
        _say("bench: roadmap throughput")
        tabs["roadmap_throughput"] = RM.throughput(s)
    if "ablation" in only:
        _say("bench: ablation")
        tabs["ablation"] = S.ablation_planner(s)
        tabs["parallel"] = S.ablation_parallel(s)
    cases = []
    if "2d" in only:
        cases += S.cases_2d(s)
    if "hook" in only:
        cases += S.cases_hook(s)
    if only & {"band", "dof"}:
        cases += S.cases_band(s)
    if "roadmap" in only:
        cases += RM.cases(s)
    if "converge" in only:
        cases += S.cases_converge(s)
    if "additional" in only:
        from sfx.bench import additional as A

        cases += A.cases(s.additional_seeds, s.additional_budgets)
    if "deformable" in only:
        cases += D.cases(s.name)
    rows = []
    if cases:
        done = len(set(partial.rows) & {c["key"] for c in cases})
        _say(f"bench: {len(cases)} runs ({len(cases) - done} to do)")
        rows = S.run_cases(cases, partial, n_jobs=a.jobs, progress=not a.no_progress)
    if "2d" in only:
        tabs["2d"] = S.table_2d(rows)
    if "hook" in only:
        tabs["hook"] = S.table_hook(rows, s)
    if "band" in only:
        tabs["band"] = S.table_band(rows)
    if "dof" in only:
        tabs["dof"] = S.table_dof(rows, s)
        S.plot_dof(tabs["dof"], s, out / "dof.png")
    if "roadmap" in only:
        tabs["roadmap_time"] = RM.table_time(rows)
        tabs["roadmap_dof"] = RM.table_dof(tabs["roadmap_time"])
    if "converge" in only:
        tabs["converge"] = S.table_converge(rows, s)
        tabs["converge_summary"] = S.converge_summary(tabs["converge"])
    if "additional" in only:
        from sfx.bench import additional as A

        tabs["additional"] = A.table(rows)
    if "deformable" in only:
        tabs["deformable"] = D.table(rows)
    reproduce = S.measure_reproduce(ROOT) if a.reproduce else S.reproduce_record(ROOT)
    measured = {k: {"commit": machine["commit"], "date": machine["date"]} for k in tabs}
    if a.only:  # keep the other sections of the last benchmark of this suite
        tabs, rows, measured = _merge_previous(out, s, tabs, rows, measured)
    write_summary(out, s, machine, tabs, rows, reproduce, (time.perf_counter() - t0) / 60,
                  measured)
    partial.clear()
    _say(f"bench: wrote {out / 'summary.md'}")


if __name__ == "__main__":
    main()
