import os

import pytest

import sfx  # noqa: F401  (first: sfx.floatenv pins numpy's and OpenBLAS's kernels before they load)

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def fixed_problem():
    from sfx.scenarios.ellipses import make_problem

    return make_problem()
