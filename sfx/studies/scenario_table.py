"""Table ``tab-scenarios``: the technical details of every scenario, generated from the
configs (the model of frame 0 gives the DoF and energies; the profile gives the budgets)."""

from __future__ import annotations

import pandas as pd

from sfx.config import compose
from sfx.scenarios import frames_of, load_scene

# The paper's tab-scenarios columns (300 s etc. per iteration per run; s.p.b. of BIT*).
PAPER = {
    "radish": dict(ws_dim=3, dof=18, rigid=False, E_g=False, E_e=True, planner="BIT*",
                   runtime_s=300, runs="-", spb=1000),
    "mask": dict(ws_dim=3, dof=18, rigid=False, E_g=False, E_e=True, planner="BIT*",
                 runtime_s=300, runs=12, spb=1000),
    "hook": dict(ws_dim=3, dof=6, rigid=True, E_g=True, E_e=False, planner="BIT*",
                 runtime_s=300, runs=5, spb=2000),
    "starfish": dict(ws_dim=3, dof=16, rigid=False, E_g=True, E_e=False, planner="BIT*",
                     runtime_s=200, runs=6, spb=2000),
    "shovel": dict(ws_dim=3, dof=15, rigid=False, E_g=True, E_e=True, planner="BIT*",
                   runtime_s=300, runs=12, spb=5000),
    "rope": dict(ws_dim=3, dof=18, rigid=False, E_g=True, E_e=False, planner="RRT*",
                 runtime_s=200, runs=16, spb="-"),
    "cube": dict(ws_dim=3, dof=6, rigid=True, E_g=True, E_e=False, planner="BIT*",
                 runtime_s=200, runs=10, spb=5000),
    "lock": dict(ws_dim=2, dof=4, rigid=False, E_g=False, E_e=True, planner="BIT*",
                 runtime_s=200, runs="-", spb=1000),
}
# our scenario -> (the paper's column, the study whose budget it shows
# (sfx.studies.budgets), the profile field of its runs)
SCENARIOS = {
    "hook": ("hook", "hook", "hook_seeds"),
    "band": ("-", "band", "band_seeds"),
    "mask": ("mask", "qual", "qual_seeds"),
    "fish": ("shovel", "qual", "qual_seeds"),
    "bowl": ("-", "phys", "phys_seeds"),
    "tori": ("-", "tori", "phys_seeds"),
    "ellipses": ("-", "gamma", "seeds"),
}


def _energies(model) -> tuple[bool, bool]:
    """(gravity, elastic) terms of a model's energy."""
    return model.energy_terms


def scenario_row(name: str, profile: str) -> dict:
    """One column of ``tab-scenarios`` for sfx scenario ``name`` at ``profile``."""
    from sfx.studies.budgets import study_budget

    cfg = compose([f"scenario={name}", f"profile={profile}"])
    paper_name, study, n_field = SCENARIOS[name]
    budget = study_budget(cfg.profile, study)
    scene = load_scene(cfg.scenario, 0)
    try:
        model = scene.problem.model
        e_g, e_e = _energies(model)
        ws = model.space.workspace_dim
        dofs = {model.n_dof}
        n_frames = len(frames_of(cfg.scenario))
        if name == "band":  # one frame per n_b: 3 n_b DoF
            dofs = {3 * int(f.params["n_points"]) for f in frames_of(cfg.scenario)}
    finally:
        scene.close()
    return {
        "scenario": name, "paper": paper_name, "ws_dim": ws,
        "dof": "-".join(str(d) for d in sorted({min(dofs), max(dofs)})),
        "rigid": not model.deformable, "E_g": e_g, "E_e": e_e,
        "planner": "BIT*",
        "runtime_s": "-" if budget.deterministic else float(budget.time_s),
        "iterations": (budget.run_iterations("optimal", "bitstar") if budget.deterministic
                       else "-"),
        "runs": int(getattr(cfg.profile, n_field)), "spb": int(cfg.planner.samples_per_batch),
        "frames": n_frames, "unit": scene.unit,
    }


def scenario_table(profile: str) -> pd.DataFrame:
    """Our scenarios, each beside the paper's column where the paper has the scenario."""
    rows = []
    for name in SCENARIOS:
        r = scenario_row(name, profile)
        p = PAPER.get(r["paper"], {})
        for k in ("dof", "rigid", "E_g", "E_e", "planner", "runtime_s", "runs", "spb"):
            r[f"paper_{k}"] = p.get(k, "-")
        rows.append(r)
    return pd.DataFrame(rows)


def paper_table() -> pd.DataFrame:
    """The paper's ``tab-scenarios`` as printed (one row per scenario)."""
    return pd.DataFrame([{"scenario": k, **v} for k, v in PAPER.items()])
