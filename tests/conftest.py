import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def fixed_problem():
    from sfx.scenarios.ellipses import make_problem

    return make_problem()
