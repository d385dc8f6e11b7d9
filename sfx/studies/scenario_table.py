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
# our scenario -> (the paper's column, profile fields of its runtime and runs)
SCENARIOS = {
    "hook": ("hook", "hook_time_s", "hook_seeds"),
    "band": ("-", "band_time_s", "band_seeds"),
    "mask": ("mask", "qual_time_s", "qual_seeds"),
    "fish": ("shovel", "qual_time_s", "qual_seeds"),
    "bowl": ("-", "phys_time_s", "phys_seeds"),
    "tori": ("-", "tori_time_s", "phys_seeds"),
    "hookfish": ("hook", "hookfish_time_s", "hookfish_seeds"),
    "cube": ("cube", "cube_time_s", "cube_seeds"),
    "snaplock": ("lock", "snaplock_time_s", "snaplock_seeds"),
    "ellipses": ("-", "time_s", "seeds"),
    "radish": ("radish", None, None),
    "starfish": ("starfish", None, None),
    "rope": ("rope", None, None),
}
"""The paper's "hook" column is scenario (3) of its first figure, the fish on a fishing
hook (``hookfish``); its quantitative ring on a hook (``hook``) has the same settings.
(None, None): the budget is the study's (:data:`sfx.studies.additional_deformable.BUDGETS`,
deterministic iteration budgets with a time safety net)."""


def _energies(model) -> tuple[bool, bool]:
    """(gravity, elastic) terms of a model's energy."""
    return model.energy_terms


def scenario_row(name: str, profile: str) -> dict:
    """One column of ``tab-scenarios`` for sfx scenario ``name`` at ``profile``."""
    cfg = compose([f"scenario={name}", f"profile={profile}"])
    paper_name, t_field, n_field = SCENARIOS[name]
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
    planner, runtime = "BIT*", float(getattr(cfg.profile, t_field)) if t_field else 0.0
    runs = int(getattr(cfg.profile, n_field)) if n_field else 0
    spb, iterations = int(cfg.planner.samples_per_batch), "-"
    if t_field is not None and t_field.endswith("_time_s"):
        it = getattr(cfg.profile, t_field[:-len("time_s")] + "iterations", None)
        iterations = "-" if it is None else it
    if t_field is None:
        from sfx.studies.additional_deformable import PLANNERS, budget

        b = budget(profile, name)
        planner = {"bitstar": "BIT*", "rrtstar": "RRT*"}[PLANNERS[name]]
        runtime, runs = float(b.time_s), int(b.seeds)
        spb = b.samples_per_batch if planner == "BIT*" else "-"
        iterations = b.iterations if b.iterations is not None else "-"
    return {
        "scenario": name, "paper": paper_name, "ws_dim": ws,
        "dof": "-".join(str(d) for d in sorted({min(dofs), max(dofs)})),
        "rigid": not model.deformable, "E_g": e_g, "E_e": e_e,
        "planner": planner, "runtime_s": runtime, "iterations": iterations,
        "runs": runs, "spb": spb, "frames": n_frames, "unit": scene.unit,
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
