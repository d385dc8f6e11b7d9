"""The result store's keys: unchanged by the refactoring (computed at commit 09c356e, before
it), and ``scenario.collision`` hashed only when set."""

import pytest

from sfx.config import compose
from sfx.store import STORE_VERSION, config_key

KEYS_BEFORE = {  # config_key at commit 09c356e
    "scenario=hook estimator=optimal": "b0a5c1687ed33e659849",
    "scenario=band estimator=binary": "f11b3baf7dbe9e04507f",
    "scenario=ellipses estimator=grid": "68ac7da9e0cb557a16ee",
    "scenario=mask estimator=conservative": "7c6c2e225e3cfaca379b",
    "scenario=fish estimator=optimal": "f45f3005d3ed1deef4ef",
    # bowl and tori: new keys on purpose (issue 11: the measured geometry replaced the
    # guessed one and its config fields; results on the old geometry must not be reused)
    "scenario=bowl estimator=optimal": "d1b8c68bfbde2d161bc4",
    "scenario=tori estimator=optimal": "3720ee8e2276400aa89c",
    "scenario=hook frame=3 seed=2 budget.time_s=5": "c7bfee8ebc9d74a7a745",
    "scenario=ellipses scenario.instance=random scenario.instance_seed=3": "f86f07efca2e1cf963c1",
}


def test_store_version_is_unchanged():
    assert STORE_VERSION == 2


@pytest.mark.parametrize(("overrides", "key"), KEYS_BEFORE.items())
def test_stored_keys_stay_valid(overrides, key):
    assert config_key(compose(overrides.split())) == key


def test_collision_backend_is_hashed_only_when_set():
    base = compose(["scenario=hook"])
    assert base.scenario.collision is None
    explicit = compose(["scenario=hook", "scenario.collision=pybullet"])
    auto = compose(["scenario=hook", "scenario.collision=auto"])
    assert len({config_key(base), config_key(explicit), config_key(auto)}) == 3
