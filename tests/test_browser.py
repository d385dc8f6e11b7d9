"""JupyterLab in a real browser (scripts/browser_check.py): double-clicking
notebooks/gamma.py opens a notebook, and its paths resolve to the repository root.
Skipped where Debian's Chromium or the playwright package is missing
(``pip install -e ".[browser]"``, ``apt-get install chromium``)."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_gamma_py_opens_as_a_notebook_with_root_paths(tmp_path):
    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    if not Path(chromium).exists():
        pytest.skip("no Chromium (apt-get install chromium)")
    if importlib.util.find_spec("playwright") is None:
        pytest.skip("no playwright (pip install -e '.[browser]')")
    spec = importlib.util.spec_from_file_location("browser_check",
                                                  REPO / "scripts" / "browser_check.py")
    browser_check = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(browser_check)
    shot = tmp_path / "lab.png"
    assert browser_check.check(shot, chromium) == []
    assert shot.stat().st_size > 10_000
