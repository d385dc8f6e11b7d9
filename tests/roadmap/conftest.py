"""The roadmap tests' shared problems (:mod:`roadmap_cases`), built once per session."""

import pytest
from roadmap_cases import make_problems


@pytest.fixture(scope="session")
def problems():
    out, close = make_problems()
    yield out
    close()
