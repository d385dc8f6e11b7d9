"""The committed reports are what the code produces: each study's representative run,
re-run at the committed profile's budget, equals the committed table at its printed
precision (sfx.studies.staleness). The store-key half runs in the fast suite, the
re-runs in the slow one (CI runs both): stale reports fail CI."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

from sfx.studies.staleness import CHECKS, Check, committed_profile, compare, same

REPORTS = Path(__file__).resolve().parents[2] / "reports"


def _check(study: str) -> Check:
    assert (REPORTS / study / "summary.json").exists(), f"reports/{study} is not committed"
    return CHECKS[study](committed_profile(REPORTS, study))


@pytest.mark.parametrize("study", sorted(CHECKS))
def test_committed_reports_come_from_the_current_configs(study):
    """The committed row's run has the store key its overrides have now (a changed
    default, profile or scenario config makes them differ); tables computed from the
    configs alone are recomputed."""
    check = _check(study)
    assert compare(check, REPORTS, run_fresh=not check.slow) == []


@pytest.mark.slow
@pytest.mark.parametrize("study", sorted(s for s in CHECKS if s != "scenarios_table"))
def test_committed_reports_are_what_the_code_produces(study):
    check = _check(study)
    assert compare(check, REPORTS) == []


def test_printed_precision():
    assert same("0.8578", 0.857764)
    assert not same("0.8578", 0.85785)
    assert same("0.8577640482450641", 0.8577640482450641)
    assert not same("0.8577640482450641", 0.8577640482450642)
    assert same("1e-05", 1.2e-5)  # one significant digit printed
    assert not same("1e-05", 1.6e-5)
    assert same("1.2e-05", 1.2e-5)
    assert same("inf", math.inf)
    assert not same("inf", 1.0)
    assert same("60000", 60000)
    assert same("True", True)
    assert not same("True", False)
    assert same("", None)
    assert same("BIT*", "BIT*")


def test_a_changed_committed_number_is_reported(tmp_path):
    """A check against a copy of a committed table with one number changed (no planner:
    the fresh values are the committed ones)."""
    src = REPORTS / "gamma" / "gamma_runs.csv"
    if not src.exists():
        pytest.skip("reports/gamma not committed")
    (tmp_path / "gamma").mkdir()
    shutil.copy(src, tmp_path / "gamma" / "gamma_runs.csv")
    import pandas as pd

    df = pd.read_csv(src)
    row = df[(df.gamma == 0.0) & (df.instance == 0) & (df.seed == 0)].iloc[0]
    check = Check("gamma", "gamma/gamma_runs.csv", {"gamma": 0.0, "instance": 0, "seed": 0},
                  lambda: {"C_e": float(row["C_e"]), "iterations": int(row["iterations"])})
    assert compare(check, tmp_path) == []
    df.loc[row.name, "C_e"] = row["C_e"] + 1e-9
    df.to_csv(tmp_path / "gamma" / "gamma_runs.csv", index=False)
    (diff,) = compare(check, tmp_path)
    assert "C_e" in diff
    assert "committed" in diff
