"""Every notebook runs at the smoke profile; the tests assert on the numbers it records."""

import json

from sfx.reports import execute_notebook


def test_gamma_notebook(tmp_path):
    out = tmp_path / "reports"
    nb = execute_notebook("gamma", {"profile": "smoke", "store": str(tmp_path / "store"),
                                    "out_dir": str(out / "gamma"), "progress": False}, out)
    assert nb.exists()
    s = json.loads((out / "gamma" / "summary.json").read_text())
    assert s["profile"] == "smoke"
    assert s["runs_per_gamma"] == 2
    # "no path within the budget" is a result, but at gamma = 0 the smoke budget suffices
    assert s["gamma0_all_certified"]
    assert s["certified_fraction"] >= 0.8
    assert s["bounds_consistent"]
    # the fixed instance's exact escape energy is 0.85: certified bound above, and close
    assert 0.85 - 1e-9 <= s["fixed_gamma0_escape_energy"] <= 0.85 * 1.05
    rows = {r["gamma"]: r for r in s["table"]}
    assert 0.995 <= rows[0.0]["sfx_mean"] <= 1.05
    assert rows[1.0]["sfx_mean"] > rows[0.0]["sfx_mean"]  # length cost adds up
    for name in ("app-gamma.png", "app-varying-gammas.png", "app-varying-obstacles.png",
                 "tab-gamma.md", "tab-gamma.csv"):
        assert (out / "gamma" / name).stat().st_size > 0


def test_fixed_instance_notebook(tmp_path):
    out = tmp_path / "reports"
    execute_notebook("fixed_instance", {"profile": "smoke", "store": str(tmp_path / "store"),
                                        "out_dir": str(out / "fixed_instance"),
                                        "progress": False}, out)
    s = json.loads((out / "fixed_instance" / "summary.json").read_text())
    assert s["grid"]["lower"] <= 0.85 <= s["grid"]["upper"] <= 0.85 * 1.002
    rows = {(r["estimator"], r["planner"]): r for r in s["table"]}
    assert rows[("optimal", "bitstar")]["all_certified"]
    for r in s["table"]:
        if r["estimator"] != "grid":
            # certified upper bounds: never below the exact value
            assert r["best"] >= 1.0 - 1e-9, r
    assert (out / "fixed_instance" / "convergence.png").stat().st_size > 0
