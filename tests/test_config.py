"""Configuration: every group composes, the YAMLs hold no values of their own, schemas
are declared once beside their code, and composing imports no heavy library."""

from dataclasses import fields
from pathlib import Path

import pytest
import yaml

from sfx.config import ESTIMATOR_CONFIGS, SCENARIOS, compose, conf_dir, config_groups
from sfx.scenarios import SPECS
from sfx.scenarios.base import frame_fields

CONF = Path(conf_dir())


@pytest.mark.parametrize("group", ["scenario", "estimator"])
def test_yamls_name_their_schema_and_hold_nothing_else(group):
    for f in sorted((CONF / group).glob("*.yaml")):
        d = yaml.safe_load(f.read_text())
        assert set(d) == {"defaults", "name"}, f
        assert d["defaults"] == [f"{d['name']}_schema", "_self_"], f


def test_every_group_option_composes():
    groups = config_groups()
    for scenario in groups["scenario"]:
        for estimator in groups["estimator"]:
            cfg = compose([f"scenario={scenario}", f"estimator={estimator}"])
            assert isinstance(cfg.scenario, SCENARIOS[scenario])
            assert isinstance(cfg.estimator, ESTIMATOR_CONFIGS[estimator])
    for planner in groups["planner"]:
        assert compose([f"planner={planner}"]).planner.name == planner


def test_schemas_are_the_registered_ones():
    assert set(SCENARIOS) == set(SPECS) == set(config_groups()["scenario"])
    from sfx.estimators import CONFIGS, load_all

    load_all()
    assert CONFIGS == ESTIMATOR_CONFIGS


def test_problem_fields_are_not_frame_parameters():
    cfg = compose(["scenario=hook"]).scenario
    params = frame_fields(cfg)
    names = {f.name for f in fields(cfg)}
    assert names - set(params) == {"name", "collision", "g", "resolution", "bounds_margin",
                                   "goal_depth", "path_margin"}
    assert params["tube_radius"] == pytest.approx(0.0155)


def test_misspelled_scenario_key_fails_at_load():
    from hydra.errors import ConfigCompositionException

    with pytest.raises(ConfigCompositionException):
        compose(["scenario=hook", "scenario.tube=0.01"])
