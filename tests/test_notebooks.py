"""Every notebook runs at the smoke profile; the tests assert on the numbers it records."""

import json

import pytest

from sfx.reports import execute_notebook


@pytest.mark.slow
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


@pytest.mark.slow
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


def _run(name, tmp_path):
    out = tmp_path / "reports"
    execute_notebook(name, {"profile": "smoke", "store": str(tmp_path / "store"),
                            "out_dir": str(out / name), "progress": False}, out)
    return out / name, json.loads((out / name / "summary.json").read_text())


@pytest.mark.slow
def test_hook_notebook(tmp_path):
    d, s = _run("hook", tmp_path)
    assert s["n_frames"] == 27
    assert len(s["reference"]) == 27
    assert all(0.05 < r < 0.12 for r in s["reference"])  # z_crit - z_start, m g = 1 (J)
    assert s["frame_b"] == 13
    assert 13 in s["frames"]
    # certified upper bounds of an exact reference: never below it (2e-5 m margin)
    assert s["min_rel_error"] >= -1e-3
    tab = {r["planner"]: r for r in s["tab"]}
    assert abs(tab["BIT*"]["paper_mean_pct"] - 4.02) < 1e-9
    assert abs(tab["RRT*"]["paper_std_pct"] - 1.97) < 1e-9
    assert "not available" in tab["AIT*"]["note"]
    for name in ("Informed RRT*", "SORRT*", "binary", "conservative", "BIT* + seed + refine (sfx)"):
        assert name in tab
    for f in ("fig-quan-ii.png", "fig-quan-iii.png", "tab.md", "fig-quan-ii.csv"):
        assert (d / f).stat().st_size > 0


@pytest.mark.slow
def test_band_notebook(tmp_path):
    d, s = _run("band", tmp_path)
    assert s["n_rows"] == 7
    rows = s["table"]
    assert [r["n_b"] for r in rows] == list(range(3, 10))
    # every n_b has a best-known value (data/best_known), below the paper's upper bound
    # except where sfx's searches found none lower (n9)
    assert all(r["best_known"] > 0 for r in rows)
    # the paper's reference 1/2 k n_b (s2 - s1)^2: 0.2056 J at n_b = 3, decreasing
    assert abs(rows[0]["reference"] - 0.2056) < 1e-3
    assert all(a["reference"] > b["reference"] for a, b in zip(rows, rows[1:], strict=False))
    # the seeded configuration certifies a path for every n_b, and none is absurdly low
    assert all(r["sfx_found"].startswith("1") for r in rows)
    assert all(-30 < r["sfx_vs_reference_pct"] < 100 for r in rows)
    assert all(r["sfx_vs_best_pct"] > -30 for r in rows)
    assert s["min_escape_energy"] > 0.05
    assert (d / "fig-quan-iv.png").stat().st_size > 0


@pytest.mark.slow
def test_qualitative_notebook(tmp_path):
    d, s = _run("qualitative", tmp_path)
    assert s["keys"]["fish"] == {"A": 2, "B": 16, "C": 47, "D": 69}
    assert set(s["keys"]["mask"]) == set("ABCD")
    assert s["mask"]["n_frames"] == 44
    assert s["fish"]["n_frames"] == 70
    # two series per scenario: sfx's (the roadmap from the seed path) first, then BIT*'s
    for name in ("mask", "fish"):
        methods = list(s[name]["by_method"])
        assert len(methods) == 2
        assert methods[0] == s["primary"][name]
        assert methods[1].startswith("sfx BIT* (seed_path=true")
        assert methods[0].startswith("sfx (roadmap, seed_path=true")
        assert s[name]["by_method"][methods[0]]["key_median"] == s[name]["key_median"]
    # seconds-scale budgets: the mask mostly, the fish where the seed exists (C, D)
    assert s["mask"]["found_fraction"] > 0.5
    assert s["fish"]["found_fraction"] > 0.25
    # J: at C the fish slides off the shovel's open side (best known 0 J); at D it must be
    # lifted over the lip (best known 0.726 J, the scripted lift-and-slide 0.907 J)
    assert abs(s["fish"]["key_median"]["C"]) < 1e-6
    assert 0.7 < s["fish"]["key_median"]["D"] < 1.0
    for name in ("mask", "fish"):
        assert (d / f"fig-qual-{name}.png").stat().st_size > 0
        for k in "ABCD":
            assert (d / f"{name}-{k}.png").stat().st_size > 0
    # frame A of the mask: the strap is slack, a mere contraction escapes
    assert abs(s["mask"]["key_median"]["A"]) < 1e-6


@pytest.mark.slow
def test_physical_notebook(tmp_path):
    d, s = _run("physical", tmp_path)
    # the paper's own simulated values against the recorded levels
    assert abs(s["paper_r_objects"] - 0.844) < 0.005
    assert abs(s["paper_r_tori"] - 0.965) < 0.005
    assert s["n_points"] == 16
    corr = {(r["group"], r["source"]): r for r in s["correlation"]}
    assert corr[("objects", "sfx")]["n"] == 12  # every run certified a value
    paper = corr[("objects", "paper")]
    assert paper["pearson_lo"] < 0.844 < paper["pearson_hi"]
    ball = [p for p in s["points"] if p["object"] == "ball"]
    # certified upper bounds of the ball's exact reference, within the lift seed's factor
    assert all(p["reference_dm"] - 1e-6 <= p["sfx_mean"] <= 1.5 * p["reference_dm"] for p in ball)
    # every point certified from its scripted escape, never above it
    assert s["all_certified"]
    assert all(p["sfx_mean"] <= p["scripted_dm"] + 1e-9 for p in s["points"])
    # the trials ran through the store, one record per point, and the four pairs exist
    assert len(list((tmp_path / "store" / "perturbation").glob("*.json"))) == 16
    assert {r["pair"] for r in s["pairs"]} >= {"sfx e/(mg) vs simulated tau",
                                               "simulated tau vs recorded tau"}
    for name in ("fig-phys.png", "bounds.md", "trials.md", "tori-convergence.md"):
        assert (d / name).stat().st_size > 0


def test_scenarios_table_notebook(tmp_path):
    d, s = _run("scenarios_table", tmp_path)
    rows = {r["scenario"]: r for r in s["table"]}
    assert rows["hook"]["dof"] == "6"
    assert rows["hook"]["rigid"]
    assert rows["hook"]["paper_runs"] == 5
    assert rows["band"]["dof"] == "9-27"
    assert rows["band"]["E_e"]
    assert not rows["band"]["E_g"]
    assert rows["mask"]["dof"] == "18"
    assert rows["fish"]["dof"] == "15"
    assert rows["fish"]["E_g"]
    assert rows["fish"]["E_e"]
    assert rows["fish"]["paper"] == "shovel"
    # the smoke profile's hook budget: BIT* iterations (a deterministic budget)
    assert rows["hook"]["iterations"] == 1000  # conf/profile/smoke.yaml hook_iterations
    assert rows["hook"]["runtime_s"] == "-"
    assert (rows["band"]["iterations"], rows["band"]["runtime_s"]) == (15, "-")  # smoke.yaml
    assert len(s["paper"]) == 8
    lock, cube, fish = rows["snaplock"], rows["cube"], rows["hookfish"]
    assert (lock["paper"], lock["ws_dim"], lock["dof"], lock["paper_dof"]) == ("lock", 2, "4", 4)
    assert lock["E_e"]
    assert not lock["E_g"]
    assert not lock["rigid"]
    assert lock["paper_E_e"]
    assert (cube["paper"], cube["dof"], cube["paper_runs"], cube["paper_spb"]) == (
        "cube", "6", 10, 5000)
    assert cube["rigid"]
    assert cube["E_g"]
    assert not cube["E_e"]
    assert fish["paper"] == "hook"
    assert fish["rigid"]
    assert fish["dof"] == "6"
    assert fish["iterations"] == 40  # the smoke profile's iteration budget


@pytest.mark.slow
def test_additional_notebook(tmp_path):
    d, s = _run("additional", tmp_path)
    sc = s["scenarios"]
    assert set(sc) == {"hookfish", "cube", "snaplock"}
    assert (sc["hookfish"]["dof"], sc["cube"]["dof"], sc["snaplock"]["dof"]) == (6, 6, 4)
    assert (sc["hookfish"]["n_frames"], sc["cube"]["n_frames"], sc["snaplock"]["n_frames"]) == (
        16, 18, 28)
    # seeded by the scenes' scripted escapes, every open frame certifies even at smoke
    for name in sc:
        assert sc[name]["certified_fraction_open_frames"] == 1.0
    # the cube's proved cages are the only frames without a path, and never a number
    assert sc["cube"]["proved_cages"] == 12
    assert set(sc["cube"]["frames_without_path"]) <= set(range(4, 16))
    assert sc["cube"]["key_mean_J"]["B"] == "suspected cage"
    assert sc["cube"]["key_mean_J"]["A"] == 0.0  # slides off the open palm
    table = (d / "fig-additional-cube.md").read_text()
    assert "suspected cage (no certified path within budget); caged (proved" in table
    assert "inf" not in table
    # the fish hangs off the hook at its exact value (J, ~0.08), the snap lock latches
    assert 0.07 < sc["hookfish"]["key_mean_J"]["D"] < 0.09
    assert 0.75e-3 < sc["snaplock"]["key_mean_J"]["B"] < 2.5e-3  # J: the sweep is 0.756 mJ
    assert sc["snaplock"]["key_mean_J"]["A"] == 0.0
    assert sc["snaplock"]["unit"] == "mJ"
    for name in sc:
        assert (d / f"fig-additional-{name}.png").stat().st_size > 0
        for k in "ABCD":
            assert (d / f"{name}-{k}.png").stat().st_size > 0
