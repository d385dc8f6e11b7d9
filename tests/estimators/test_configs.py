"""Estimators take their config dataclass; keyword overrides name its fields."""

import pytest

from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.estimators.binary import BinaryEstimator
from sfx.estimators.grid import GridEstimator


def test_config_and_keyword_overrides_agree(fixed_problem):
    a = estimate("grid", fixed_problem, config=GridEstimator(cells=60))
    b = estimate("grid", fixed_problem, cells=60)
    assert a.escape_energy == b.escape_energy
    assert a.lower_bound == b.lower_bound
    assert a.lower_bound <= 0.85 <= a.escape_energy


def test_unknown_setting_names_the_valid_ones(fixed_problem):
    with pytest.raises(TypeError, match=r"unknown setting\(s\) \['cell'\]; valid are \['cells'\]"):
        estimate("grid", fixed_problem, cell=10)


def test_grid_refuses_models_it_cannot_bracket():
    from sfx.scenarios.toys import strap_on_rod

    toy = strap_on_rod()
    with pytest.raises(InvalidConfig, match="point mass of dimension <= 3.*Band"):
        estimate("grid", toy.problem)


def test_binary_reads_its_config(fixed_problem):
    r = estimate("binary", fixed_problem, config=BinaryEstimator(iterations_per_search=200),
                 budget=Budget(time_s=30, iterations=2000), seed=0)
    assert r.certified
    assert r.lower_bound_kind == "probabilistic"
    assert r.lower_bound <= r.escape_energy
    assert r.escape_energy >= 0.85 - 1e-9
