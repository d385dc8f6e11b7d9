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
