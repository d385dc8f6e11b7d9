"""Table ``tab-scenarios``: the technical details of every scenario, generated from the
configs (the model of frame 0 gives the DoF and energies; the profile gives the budgets)."""

from __future__ import annotations

from collections.abc import Sequence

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
# our scenario -> (the paper's column, the key prefix of its study's budget in the profile
# (None: the study's own table), the profile field of its runs)
SCENARIOS = {
    "hook": ("hook", "hook_", "hook_seeds"),
    "band": ("-", "band_", "band_seeds"),
    "mask": ("mask", "qual_", "qual_seeds"),
    "fish": ("shovel", "qual_", "qual_seeds"),
    "bowl": ("-", "phys_", "phys_seeds"),
    "tori": ("-", "tori_", "phys_seeds"),
    "hookfish": ("hook", "hookfish_", "hookfish_seeds"),
    "cube": ("cube", "cube_", "cube_seeds"),
    "snaplock": ("lock", "snaplock_", "snaplock_seeds"),
    "ellipses": ("-", "", "seeds"),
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


def profile_budget(profile, prefix: str) -> tuple[float, int | None]:
    """(time per run in s, BIT* iterations per run or None) of a study's keys in a
    profile: ``{prefix}time_s`` and ``{prefix}iterations``, the latter one integer or
    iterations by method (:mod:`sfx.studies.budgets`; BIT*'s entry)."""
    time_s = float(getattr(profile, f"{prefix}time_s"))
    it = getattr(profile, f"{prefix}iterations", None)
    if it is None or isinstance(it, int):
        return time_s, it
    it = dict(it)
    return time_s, (int(it["bitstar"]) if "bitstar" in it else None)


def scenario_row(name: str, profile: str) -> dict:
    """One column of ``tab-scenarios`` for sfx scenario ``name`` at ``profile``."""
    cfg = compose([f"scenario={name}", f"profile={profile}"])
    paper_name, prefix, n_field = SCENARIOS[name]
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
    planner, spb = "BIT*", int(cfg.planner.samples_per_batch)
    if prefix is None:
        from sfx.studies.additional_deformable import PLANNERS, budget

        b = budget(profile, name)
        planner = {"bitstar": "BIT*", "rrtstar": "RRT*"}[PLANNERS[name]]
        runtime, runs = float(b.time_s), int(b.seeds)
        spb = b.samples_per_batch if planner == "BIT*" else "-"
        iterations = b.iterations
    else:
        runtime, iterations = profile_budget(cfg.profile, prefix)
        runs = int(getattr(cfg.profile, n_field))
    return {
        "scenario": name, "paper": paper_name, "ws_dim": ws,
        "dof": "-".join(str(d) for d in sorted({min(dofs), max(dofs)})),
        "rigid": not model.deformable, "E_g": e_g, "E_e": e_e,
        "planner": planner, "runtime_s": runtime if iterations is None else "-",
        "iterations": "-" if iterations is None else int(iterations),
        "runs": runs, "spb": spb, "frames": n_frames, "unit": scene.unit,
    }


def scenario_table(profile: str, names: Sequence[str] | None = None) -> pd.DataFrame:
    """Our scenarios (``names``, default every one), each beside the paper's column where
    the paper has the scenario."""
    rows = []
    for name in SCENARIOS if names is None else names:
        r = scenario_row(name, profile)
        p = PAPER.get(r["paper"], {})
        for k in ("dof", "rigid", "E_g", "E_e", "planner", "runtime_s", "runs", "spb"):
            r[f"paper_{k}"] = p.get(k, "-")
        rows.append(r)
    return pd.DataFrame(rows)


def paper_table() -> pd.DataFrame:
    """The paper's ``tab-scenarios`` as printed (one row per scenario)."""
    return pd.DataFrame([{"scenario": k, **v} for k, v in PAPER.items()])
