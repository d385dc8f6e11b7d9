"""The recorded perturbation data: loading, validation and the paper's correlations."""

import pandas as pd
import pytest

from sfx.errors import InvalidData
from sfx.studies.physical import (
    DEFAULT_FILE,
    correlation,
    load_perturbation_levels,
    paper_correlations,
)


def test_recorded_file_loads():
    df = load_perturbation_levels()
    assert len(df) == 16
    assert set(df["n_trials"]) == {8}


def test_paper_values_correlate_as_the_paper_says():
    c = paper_correlations().set_index("group")
    assert c.loc["objects", "pearson_r"] == pytest.approx(0.84, abs=0.005)
    assert c.loc["tori", "pearson_r"] == pytest.approx(0.97, abs=0.01)
    assert c.loc["objects", "pearson_lo"] < 0.84 < c.loc["objects", "pearson_hi"]
    assert c.loc["tori", "spearman_rho"] == pytest.approx(1.0)
    assert c.loc["objects", "slope"] > 0


def test_per_trial_file_is_summarised(tmp_path):
    rows = [{"object": "ball", "tool": "bowl_S", "trial": i, "perturbation_level": v}
            for i, v in enumerate([0.3, 0.4, 0.5])]
    rows += [{"object": "tape", "tool": "bowl_L", "trial": 0, "perturbation_level": 0.8}]
    f = tmp_path / "trials.csv"
    pd.DataFrame(rows).to_csv(f, index=False)
    df = load_perturbation_levels(f).set_index(["object", "tool"])
    assert df.loc[("ball", "bowl_S"), "perturbation_level_mean"] == pytest.approx(0.4)
    assert df.loc[("ball", "bowl_S"), "n_trials"] == 3


@pytest.mark.parametrize(
    ("edit", "message"),
    [(lambda d: d.drop(columns=["tool"]), "column 'tool', row -: 'missing'"),
     (lambda d: d.assign(perturbation_level_mean=["x"] + [0.5] * 15),
      "column 'perturbation_level_mean', row 2: 'x' is invalid: expected a finite number"),
     (lambda d: d.assign(object=["spoon"] + list(d["object"][1:])),
      "column 'object', row 2: 'spoon' is invalid: expected one of ball")],
)
def test_malformed_files_are_refused(tmp_path, edit, message):
    f = tmp_path / "bad.csv"
    edit(pd.read_csv(DEFAULT_FILE)).to_csv(f, index=False)
    with pytest.raises(InvalidData, match=message.replace("(", r"\(")):
        load_perturbation_levels(f)


def test_correlation_needs_pairs():
    with pytest.raises(ValueError, match=">= 3 paired values"):
        correlation([1, 2], [1, 2])


def test_time_to_within_and_pair_correlations():
    from types import SimpleNamespace

    import numpy as np

    from sfx.studies import experiment as ex

    # a run whose bound falls 1.0 -> 0.5 -> 0.505 (final 0.5): within 2 % from t = 2 s
    run = SimpleNamespace(escape_energy=0.5, wall_time_s=4.0,
                          trace=[(1.0, 0, 1.0), (2.0, 0, 0.505), (3.0, 0, 0.5)])
    none = SimpleNamespace(escape_energy=float("inf"), wall_time_s=4.0, trace=[])
    assert ex.time_to_within([run, none], 0.02) == [2.0, float("inf")]
    assert ex.time_to_within([run], 0.0) == [3.0]
    # pairs: y linear in x for the objects (r = 1), a missing column gives no number
    levels = load_perturbation_levels()
    d = levels.assign(sfx_mean=np.arange(len(levels), dtype=float))
    d["sim_tau_mean"] = 2.0 * d["sfx_mean"] + 1.0
    c = ex.pair_correlations(d, n_boot=200).set_index(["group", "pair"])
    assert c.loc[("objects", "sfx e/(mg) vs simulated tau"), "pearson_r"] == pytest.approx(1.0)
    assert c.loc[("objects", "sfx e/(mg) vs simulated tau"), "slope"] == pytest.approx(2.0)
    assert c.loc[("tori", "paper e/(mg) vs recorded tau"), "pearson_r"] == pytest.approx(
        0.97, abs=0.01)
    assert c.loc[("objects", "sfx e/(mg) vs recorded tau"), "points"] == "12/12"


def test_tori_cuts_are_wider_than_the_plate_and_the_level_lift_is_the_scripted_value():
    """Each cut's chord at the tube's inner edge, 2 (R - a) sin(cut / 2), against the plate
    (10 x 20 mm: diagonal 22.36 mm), and the level lift over bowl S's crest beside the
    certified scripted escape (a level slide out through the cut, so it costs the lift
    plus its clearance: at most 1.5 % more, never less)."""
    import numpy as np

    from sfx.studies import experiment as ex

    levels = load_perturbation_levels()
    tori = levels[levels["object"].str.startswith("torus")].assign(
        sfx_mean=0.26, level_lift_dm=np.nan)
    p = ex.tori_passages(tori).set_index("object")
    # R - a = 42.12 - 10.49 = 31.63 mm at the 44.71 deg cut; 31.61 mm at 119.29 deg
    assert p.loc["torus_cut_45", "gap_chord_inner_mm"] == pytest.approx(24.06, abs=0.02)
    assert p.loc["torus_cut_120", "gap_chord_inner_mm"] == pytest.approx(54.55, abs=0.02)
    assert p["plate_diagonal_mm"].iloc[0] == pytest.approx(22.36, abs=0.01)
    assert (p["gap_chord_inner_mm"] > p["plate_diagonal_mm"]).all()
    assert p.loc["torus_cut_45", "sfx_below_paper_pct"] == pytest.approx(
        100 * (1 - 0.26 / 0.3304189876), abs=1e-6)
    b = ex.bounds("tori").set_index("label")
    # crest of printed S (37.45 mm) + tube radius (10.49-10.50 mm) - start height (22.2 mm,
    # cut45 freed by a 0.22 mm lift) in dm
    assert b["level_lift_dm"].between(0.254, 0.258).all()
    over = b["scripted_dm"] / b["level_lift_dm"] - 1
    assert (over > 0).all()
    assert (over < 0.015).all()
