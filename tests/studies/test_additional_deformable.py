"""The radish, starfish and rope study (fig-additional-scenarios, deformable part): its
budgets and configurations, its summary, the tab-scenarios rows, and the notebook at the
smoke profile (slow)."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from sfx.errors import InvalidConfig, UnknownName
from sfx.studies import additional_deformable as ad
from sfx.studies.scenario_table import scenario_table


def test_budgets_are_iteration_budgets_except_the_papers():
    for profile in ("smoke", "quick"):
        for s in ad.SCENARIOS:
            b = ad.budget(profile, s)
            assert b.iterations is not None
            assert b.iterations > 0
            assert b.time_s > 0
    paper = {s: ad.budget("paper", s) for s in ad.SCENARIOS}
    assert paper["radish"].time_s == 300
    assert paper["starfish"].time_s == 200
    assert (paper["starfish"].seeds, paper["rope"].seeds) == (6, 16)  # tab-scenarios runs
    assert paper["radish"].samples_per_batch == 1000
    assert paper["starfish"].samples_per_batch == 2000
    with pytest.raises(UnknownName, match="profile"):
        ad.budget("huge", "radish")
    with pytest.raises(InvalidConfig, match="scenario"):
        ad.budget("quick", "hook")


def test_configuration_names_the_papers_planner_and_the_budget():
    label, est, planner, extra = ad.configuration("rope", ad.budget("quick", "rope"))
    assert (est, planner) == ("optimal", "rrtstar")
    assert "budget.iterations=200" in extra
    assert "estimator.seed_path=true" in extra
    assert not any(e.startswith("planner.samples_per_batch") for e in extra)
    _, _, planner, extra = ad.configuration("starfish", ad.budget("paper", "starfish"))
    assert planner == "bitstar"
    assert "planner.samples_per_batch=2000" in extra
    assert not any(e.startswith("budget.iterations") for e in extra)


def test_frames_to_run_keep_the_key_frames():
    keys = {"A": 1, "B": 11, "C": 21, "D": 39}
    f = ad.frames_to_run(40, 5, keys)
    assert set(keys.values()) <= set(f)
    assert f == sorted(set(f))
    assert f[-1] == 39


def test_summary_of_runs():
    runs = pd.DataFrame({
        "method": "m", "frame": [0, 0, 1, 1], "label": ["A", "A", "D", "D"],
        "seed": [0, 1, 0, 1], "escape_energy": [0.2, 0.3, 0.05, math.inf],
        "certified": [True, True, True, False], "e_start": 0.0, "reference": np.nan,
        "scripted_bound": [0.4, 0.4, 0.1, 0.1], "wall_time_s": [1.0, 2.0, 3.0, 4.0]})
    what = {"scenario": "x", "profile": "quick", "n_frames": 2, "frames": [0, 1],
            "keys": {"A": 0, "D": 1}, "seeds": [0, 1], "method": "m", "planner": "bitstar",
            "overrides": [], "time_s": 30.0, "iterations": 300}
    s = ad.summary(runs, what, 18)
    assert s["certified_fraction"] == 0.75
    assert s["escape_energy_min"] == pytest.approx(0.05)
    assert s["escape_energy_max"] == pytest.approx(0.25)
    assert s["key_frames"]["A"]["gap"] == pytest.approx(0.15)
    assert s["seed_spread_max"] == pytest.approx(np.std([0.2, 0.3], ddof=1))
    assert s["compute_s"] == 10.0
    assert not s["at_or_below_scripted_bound"]  # the inf run is above every bound


def test_table_rows_beside_the_papers():
    t = scenario_table("quick", ad.SCENARIOS).set_index("scenario")
    assert list(t.index) == list(ad.SCENARIOS)
    assert t.loc["radish", "dof"] == "18"
    assert t.loc["radish", "paper_dof"] == 18
    assert t.loc["starfish", "dof"] == "16"
    assert t.loc["starfish", "paper_dof"] == 16
    assert t.loc["rope", "dof"] == "18"
    assert t.loc["rope", "paper_dof"] == 18
    assert t.loc["rope", "planner"] == "RRT*"
    assert t.loc["rope", "paper_planner"] == "RRT*"
    assert bool(t.loc["radish", "E_e"])
    assert not bool(t.loc["radish", "E_g"])
    assert bool(t.loc["starfish", "E_g"])
    assert not bool(t.loc["starfish", "E_e"])
    assert bool(t.loc["rope", "E_g"])
    assert not bool(t.loc["rope", "E_e"])
    assert t.loc["rope", "iterations"] == 200
    assert not any(bool(t.loc[s, "rigid"]) for s in ad.SCENARIOS)


@pytest.mark.slow
def test_notebook_at_the_smoke_profile(tmp_path):
    from sfx.reports import execute_notebook

    out = tmp_path / "reports"
    execute_notebook("additional_deformable", {
        "profile": "smoke", "store": str(tmp_path / "store"),
        "out_dir": str(out / "additional_deformable"), "progress": False}, out)
    d = out / "additional_deformable"
    s = json.loads((d / "summary.json").read_text())
    assert s["profile"] == "smoke"
    for name, dof in (("radish", 18), ("starfish", 16), ("rope", 18)):
        v = s["scenarios"][name]
        assert v["dof"] == dof
        assert v["certified_fraction"] == 1.0  # the scripted escapes certify every frame
        assert v["at_or_below_scripted_bound"]
        assert set(v["key_frames"]) == set("ABCD")
        assert (d / f"fig-additional-{name}.png").stat().st_size > 0
        for k in "ABCD":
            assert (d / f"{name}-{k}.png").stat().st_size > 0
    # the band's escape energy falls towards the tips, the rope's rises as the hand closes
    r, p = s["scenarios"]["radish"]["key_frames"], s["scenarios"]["rope"]["key_frames"]
    assert r["A"]["mean"] > r["D"]["mean"]
    assert p["A"]["mean"] < p["D"]["mean"]
    assert len(s["table"]) == 3
