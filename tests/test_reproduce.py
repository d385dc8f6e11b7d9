"""sfx reproduce: quiet, resumable, up to date in seconds, and a failing notebook named by
its cell with nothing left behind in reports/."""

from __future__ import annotations

import io
import json
import time

import pytest

from sfx.reports import NotebookFailed, execute_notebook
from sfx.reproduce import reproduce

BAD = '''# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # A notebook that fails in its third cell

# %% tags=["parameters"]
x = 1

# %%
y = x + 1

# %%
raise ValueError(f"y is {y}")
'''


def test_a_failing_notebook_is_named_by_cell_and_leaves_nothing_in_reports(tmp_path):
    src = tmp_path / "bad.py"
    src.write_text(BAD)
    reports = tmp_path / "reports"
    with pytest.raises(NotebookFailed) as err:
        execute_notebook("bad", {"x": 2}, reports, source=src, keep_failed=tmp_path / "logs",
                         log_file=tmp_path / "logs" / "bad.log")
    e = err.value
    assert e.cell == 4  # the 4th cell of bad.py (papermill's injected cell not counted)
    assert "ValueError: y is 3" in str(e)
    assert "raise ValueError" in str(e)
    assert "notebooks/bad.py failed in cell 4" in str(e)
    assert not list(reports.glob(".*tmp*"))
    assert not (reports / "bad.ipynb").exists()
    assert (tmp_path / "logs" / "bad.failed.ipynb").exists()


def test_second_reproduce_with_nothing_changed_takes_seconds(tmp_path):
    stream = io.StringIO()
    reports, store = tmp_path / "reports", tmp_path / "store"
    index = reproduce("smoke", reports, str(store), ["scenarios_table"], stream=stream)
    first = stream.getvalue()
    assert "scenarios_table  0 runs (0 new)" in first
    assert "papermill" not in first.lower()
    assert "/tmp" not in first.split("->")[0]
    text = index.read_text()
    assert "from commit `" in text
    assert "tree" in text
    info = json.loads((reports / "scenarios_table" / "reproduce.json").read_text())
    assert info["profile"] == "smoke"
    assert info["dirty"] in (True, False)
    stream = io.StringIO()
    t0 = time.perf_counter()
    reproduce("smoke", reports, str(store), ["scenarios_table"], stream=stream)
    assert time.perf_counter() - t0 < 10
    assert "scenarios_table  up to date" in stream.getvalue()
    # an output changed by hand: executed again
    (reports / "scenarios_table" / "tab-scenarios.md").write_text("edited\n")
    stream = io.StringIO()
    reproduce("smoke", reports, str(store), ["scenarios_table"], stream=stream)
    assert "up to date" not in stream.getvalue()
    assert (reports / "scenarios_table" / "tab-scenarios.md").read_text() != "edited\n"


def test_run_many_reports_progress_to_the_channel(tmp_path, monkeypatch):
    from sfx.studies.runner import PROGRESS_ENV, run_many

    channel = tmp_path / "progress"
    monkeypatch.setenv(PROGRESS_ENV, str(channel))
    o = ["estimator=grid", "estimator.cells=60", f"store={tmp_path / 's'}"]
    run_many([o, [*o[:1], "estimator.cells=70", o[2]]], n_jobs=1, progress=False)
    run_many([o], n_jobs=1, progress=False)
    events = [json.loads(line) for line in channel.read_text().splitlines()]
    assert [e["event"] for e in events] == ["batch", "done", "done", "batch"]
    assert events[0]["total"] == 2
    assert events[0]["stored"] == 0
    assert events[3] == {**events[3], "total": 1, "stored": 1}
    assert events[1]["key"] in events[0]["keys"]


def test_every_study_notebook_exists(tmp_path):
    from sfx.paths import project_root
    from sfx.reproduce import NOTEBOOKS, SECTIONS

    for name in NOTEBOOKS:
        assert (project_root() / "notebooks" / f"{name}.py").exists(), name
        assert name in SECTIONS, name
