"""Faults met outside the config's values: resources, files read back, writes (issue 18).

Each case is refused before any work with a message naming the limit or the file, or
recovered (a bad store entry set aside and recomputed), never a traceback."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sfx.config import compose
from sfx.errors import InvalidConfig, InvalidData
from sfx.estimators.base import Budget
from sfx.estimators.grid import available_memory, check_resources, resources
from sfx.export import export_table, to_table
from sfx.run import run
from sfx.store import ResultStore, check_writable, read_entry

GIB = 2**30

# ----------------------------------------------------------------------------- resources


def test_grid_resources_grow_as_cells_to_the_d():
    m1, t1 = resources(2, 799)
    m2, t2 = resources(2, 1599)
    assert m2 / m1 == pytest.approx(4.0)
    assert t2 / t1 == pytest.approx(4.0)
    assert resources(3, 99)[0] / resources(2, 999)[0] > 0.1  # 3D: more bytes per cell
    assert available_memory() > 0


def test_grid_refused_when_it_cannot_fit_in_memory():
    with pytest.raises(InvalidConfig, match=r"estimator.cells = 100000 is invalid: at most "
                       r"\d+ cells per axis here: 100000\^2 cells need ~3.1e\+03 GiB of memory "
                       r"\(limit: 80 % of the 16 GiB available\)"):
        check_resources(2, 100_000, None, memory=16 * GIB)
    check_resources(2, 800, None, memory=16 * GIB)  # the default fits


def test_grid_refused_when_it_would_run_far_past_its_budget():
    with pytest.raises(InvalidConfig, match=r"~200 s \(limit: 11 s, 4 x budget.time_s = 1 s"):
        check_resources(2, 5000, Budget(time_s=1.0), memory=1024 * GIB)
    check_resources(2, 800, Budget(time_s=1.0), memory=1024 * GIB)
    check_resources(2, 5000, Budget(time_s=100.0), memory=1024 * GIB)


def test_grid_run_refused_before_allocating(tmp_path):
    cfg = compose(["estimator=grid", "estimator.cells=5000", "budget.time_s=1",
                   f"store={tmp_path}/s"])
    with pytest.raises(InvalidConfig, match="estimator.cells = 5000"):
        run(cfg)
    assert not (tmp_path / "s").exists()
    # and a grid that fits still runs and is stored
    r = run(replace(cfg, estimator=replace(cfg.estimator, cells=60)))
    assert r.certified
    assert (tmp_path / "s").exists()


# ----------------------------------------------------------------------------- the store


def _grid_cfg(store, cells=60):
    return compose(["estimator=grid", f"estimator.cells={cells}", f"store={store}"])


def test_truncated_store_entry_is_set_aside_and_recomputed(tmp_path, caplog):
    cfg = _grid_cfg(tmp_path / "s")
    first = run(cfg)
    entry = next((tmp_path / "s").glob("*/*.json"))
    text = entry.read_text()
    entry.write_text(text[: len(text) // 2])  # a writer killed without the atomic rename
    again = run(cfg)
    assert again.escape_energy == pytest.approx(first.escape_energy, abs=1e-12)
    assert "set aside a bad store entry" in caplog.text
    kept = list((tmp_path / "s" / ".quarantine").rglob("*.json"))
    assert len(kept) == 1
    assert kept[0].read_text() == text[: len(text) // 2]
    assert read_entry(entry).config_hash == entry.stem  # the new entry is whole


@pytest.mark.parametrize("content", ['{"rows": [1, 2]}', "[]", "", "\x00\x01",
                                     '{"scenario": "ellipses"}'])
def test_entry_of_another_schema_is_set_aside(content, tmp_path):
    cfg = _grid_cfg(tmp_path / "s")
    run(cfg)
    entry = next((tmp_path / "s").glob("*/*.json"))
    entry.write_text(content)
    with pytest.raises(InvalidData, match=str(entry)):
        read_entry(entry)
    assert ResultStore(tmp_path / "s").get(entry.stem) is None
    assert not entry.exists()
    assert run(cfg).certified  # recomputed and stored again
    assert entry.exists()


def _store_with_bad_entries(tmp_path):
    store = tmp_path / "s"
    run(_grid_cfg(store, 60))
    run(_grid_cfg(store, 40))
    entries = sorted(store.glob("*/*.json"))
    entries[0].write_text(entries[0].read_text()[:100])  # truncated
    d = json.loads(entries[1].read_text())
    (entries[1].parent / ("0" * 20 + ".json")).write_text(json.dumps({"version": 1}))
    d["seed"] = 2**64  # a seed that int64 cannot hold
    entries[1].write_text(json.dumps(d))
    run(_grid_cfg(store, 50))
    return store


def test_export_skips_and_counts_bad_entries(tmp_path):
    store = _store_with_bad_entries(tmp_path)
    skipped: list = []
    df = to_table(store, skipped=skipped)
    assert len(df) == 1
    assert len(skipped) == 3
    p = subprocess.run([sys.executable, "-m", "sfx.export", str(store), "--out",
                        str(tmp_path / "runs.csv")], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    assert "skipped 3 bad store entries (not exported)" in p.stderr
    assert "Traceback" not in p.stderr
    assert len(pd.read_csv(tmp_path / "runs.csv")) == 1
    assert len(list(store.rglob("*.json"))) == 4  # the export moves nothing


def test_export_out_naming_a_folder_is_refused_and_leaves_no_temporary(tmp_path):
    store = tmp_path / "s"
    run(_grid_cfg(store))
    (tmp_path / "out.csv").mkdir()
    for out in ("out.csv", "out.log"):
        if out == "out.log":
            (tmp_path / out).mkdir()
        p = subprocess.run([sys.executable, "-m", "sfx.export", str(store), "--out",
                            str(tmp_path / out)], capture_output=True, text=True, timeout=120)
        assert p.returncode == 2, p.stderr
        assert "is invalid: a file name (this is an existing folder)" in p.stderr
        assert "Traceback" not in p.stderr
    assert not list(tmp_path.glob(".*tmp"))
    (tmp_path / "file").write_text("x")
    with pytest.raises(InvalidConfig, match="not one"):
        export_table(store, tmp_path / "file" / "runs.csv")
    with pytest.raises(InvalidConfig, match="a folder holding a result store"):
        export_table(tmp_path / "nowhere", tmp_path / "runs.csv")


# ----------------------------------------------------------------------------- writes


def _slow_cfg(store):
    # a run that would spend 30 s if it were not refused first
    return compose(["budget.time_s=30", f"store={store}"])


@pytest.mark.parametrize("where", ["file", "under_file"])
def test_unwritable_store_is_refused_before_any_planning(where, tmp_path):
    (tmp_path / "file").write_text("not a folder")
    store = tmp_path / "file" if where == "file" else tmp_path / "file" / "deeper" / "s"
    t0 = time.perf_counter()
    with pytest.raises(InvalidConfig, match=r"store = .* is invalid: a folder sfx can write: "
                       r".*file is a regular file"):
        run(_slow_cfg(store))
    assert time.perf_counter() - t0 < 5.0
    p = subprocess.run([sys.executable, "-m", "sfx.run", "budget.time_s=30", f"store={store}",
                        f"hydra.run.dir={tmp_path}/run"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    assert "error: store = " in p.stderr
    assert "Traceback" not in p.stderr


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_store_is_refused_before_any_planning(tmp_path):
    store = tmp_path / "ro"
    store.mkdir()
    store.chmod(0o500)
    try:
        with pytest.raises(InvalidConfig, match="a folder sfx can write"):
            run(_slow_cfg(store))
    finally:
        store.chmod(0o700)


def test_writability_probe_leaves_nothing(tmp_path):
    check_writable(tmp_path / "not" / "yet")
    check_writable(tmp_path)
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------- recorded data


def test_correlation_of_constant_data_is_reported_undefined():
    from sfx.studies.physical import correlation

    x = np.array([0.1, 0.2, 0.3, 0.4])
    c = correlation(x, np.full(4, 0.5), n_boot=50)
    assert math.isnan(c["pearson_r"])
    assert math.isnan(c["spearman_rho"])
    assert c["n"] == 4
    assert "perturbation levels" in c["undefined"]
    c = correlation(np.full(4, 1.0), x, n_boot=50)
    assert "escape energies" in c["undefined"]
    ok = correlation(x, 2 * x + 1, n_boot=50)  # a defined one is unchanged
    assert ok["pearson_r"] == pytest.approx(1.0)
    assert ok["slope"] == pytest.approx(2.0)
    assert "undefined" not in ok


def test_study_correlations_with_all_levels_equal_do_not_fail():
    from sfx.studies.experiment import correlations
    from sfx.studies.physical import OBJECTS

    merged = pd.DataFrame({"method": "m", "object": list(OBJECTS) * 2,
                           "tool": ["bowl_S"] * len(OBJECTS) + ["bowl_M"] * len(OBJECTS),
                           "sfx_mean": np.linspace(0.1, 0.8, 2 * len(OBJECTS)),
                           "paper_normalized_escape_energy_dm_mean": np.linspace(
                               0.2, 0.9, 2 * len(OBJECTS)),
                           "perturbation_level_mean": 0.5})
    table = correlations(merged, "m", n_boot=20)
    objects = table[table.group == "objects"]
    assert objects["pearson_r"].isna().all()
    assert objects["undefined"].str.contains("undefined").all()


# ----------------------------------------------------------------------------- bookkeeping


def test_overwriting_a_stored_key_with_another_value_warns_naming_both(tmp_path, caplog):
    store = ResultStore(tmp_path / "s")
    r = run(_grid_cfg(tmp_path / "s"))
    other = replace(r, escape_energy=r.escape_energy + 0.25, wall_time_s=7.0)
    store.put(other)
    assert f"replacing the stored escape_energy {r.escape_energy:.6g} J" in caplog.text
    assert f"with {other.escape_energy:.6g} J" in caplog.text
    caplog.clear()
    store.put(other)  # the same value again: nothing to say
    assert "replacing" not in caplog.text


def test_sweep_folders_are_unique_per_sweep():
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    from sfx.config import conf_dir

    with initialize_config_dir(version_base="1.3", config_dir=conf_dir()):
        cfg = hydra_compose(config_name="config", return_hydra_config=True)
        first, again = str(cfg.hydra.sweep.dir), str(cfg.hydra.sweep.dir)
        other = str(hydra_compose(config_name="config",
                                  return_hydra_config=True).hydra.sweep.dir)
    assert first == again  # one sweep, one folder (cached like Hydra's now)
    assert re.fullmatch(rf"multirun/\d{{4}}-\d\d-\d\d_\d\d-\d\d-\d\d-{os.getpid()}-[0-9a-f]{{4}}",
                        first)
    assert other != first  # a second sweep in the same second gets its own folder


def test_budget_starved_result_is_recomputed(tmp_path, caplog):
    cfg = compose(["budget.iterations=2000", "budget.time_s=20", f"store={tmp_path}/s"])
    good = run(cfg)
    assert good.certified
    starved = replace(good, escape_energy=math.inf, certified=False, iterations=2,
                      path=None)
    ResultStore(tmp_path / "s").put(starved)  # as a cold start's 2 iterations in 1 s
    again = run(cfg)
    assert "budget-starved" in caplog.text
    assert again.certified
    assert again.escape_energy == pytest.approx(good.escape_energy, rel=1e-9)
    assert ResultStore(tmp_path / "s").get(good.config_hash).certified


def test_budget_starved_is_not_a_cage_nor_a_used_up_iteration_budget():
    from sfx.run import budget_starved

    cfg = {"budget": {"iterations": None}}
    base = dict(scenario="x", frame=0, planner="bitstar", seed=0, escape_energy=math.inf,
                certified=False, e_start=0.0, config=cfg)
    from sfx.result import EscapeResult

    assert budget_starved(EscapeResult(estimator="optimal", iterations=2, **base))
    assert not budget_starved(EscapeResult(estimator="optimal", iterations=5000, **base))
    assert not budget_starved(EscapeResult(estimator="grid", iterations=0, **base))
    capped = dict(base, config={"budget": {"iterations": 3}})
    assert not budget_starved(EscapeResult(estimator="optimal", iterations=3, **capped))


def test_over_budget_run_is_flagged_and_warned(tmp_path, caplog):
    # the grid solver cannot stop early: ~2 s of work (1.1 s at 700 cells) on 0.2 s
    cfg = compose(["estimator=grid", "estimator.cells=1000", "budget.time_s=0.2",
                   f"store={tmp_path}/s"])
    r = run(cfg)
    assert r.over_budget, r.wall_time_s
    assert "on a 0.2 s budget (over by" in caplog.text
    assert "over its 0.2 s budget" in r.summary()


def test_failed_notebook_leaves_no_temporary(tmp_path, monkeypatch):
    import papermill

    from sfx import reports

    def fail(nb, out, **kw):  # papermill writes the notebook as it runs, then raises
        Path(out).write_text("{}")
        raise RuntimeError("cell 3 failed")

    monkeypatch.setattr(papermill, "execute_notebook", fail)
    name = next(p.stem for p in (reports.REPO / "notebooks").glob("*.py"))
    with pytest.raises(RuntimeError, match="cell 3 failed"):
        reports.execute_notebook(name, {}, reports=tmp_path)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("args", "message"), [
    (["--store", "FILE"], "error: --store = '<tmp>/file' is invalid: a folder sfx can write"),
    (["--jobs", "0"], "error: --jobs = 0 is invalid: a positive number of processes"),
    (["--only", "gama"], "error: unknown notebook 'gama'; valid notebooks are: "),
])
def test_reproduce_refuses_before_any_notebook_without_a_traceback(args, message, tmp_path):
    (tmp_path / "file").write_text("x")
    args = [str(tmp_path / "file") if a == "FILE" else a for a in args]
    p = subprocess.run([sys.executable, "-m", "sfx.reproduce", "--reports",
                        str(tmp_path / "reports"), *args], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2, p.stderr
    assert message.replace("<tmp>", str(tmp_path)) in p.stderr
    assert "Traceback" not in p.stderr
    assert not (tmp_path / "reports").exists()


def test_unwritable_frames_dir_is_refused_before_frames_are_made(tmp_path):
    (tmp_path / "file").write_text("x")
    t0 = time.perf_counter()
    with pytest.raises(InvalidConfig, match=r"frames_dir = .* is invalid: a folder sfx can "
                       r"write: .*file is a regular file"):
        run(compose(["scenario=hook", f"frames_dir={tmp_path / 'file' / 'frames'}",
                     f"store={tmp_path / 's'}"]))
    assert time.perf_counter() - t0 < 10.0  # the drop simulation did not run
