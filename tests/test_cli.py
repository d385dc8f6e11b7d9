"""Hydra configs, the CLI and the result store end to end."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hydra.errors import ConfigCompositionException
from omegaconf.errors import ConfigKeyError

from sfx.config import compose, conf_dir
from sfx.run import run
from sfx.store import ResultStore, config_key, load

REPO = Path(__file__).resolve().parent.parent


def test_every_config_group_composes_and_builds():
    from sfx.scenarios import build_problem

    groups = {p.name: sorted(q.stem for q in p.glob("*.yaml"))
              for p in Path(conf_dir()).iterdir() if p.is_dir()}
    assert {"scenario", "estimator", "planner", "profile"} <= set(groups)
    for group, names in groups.items():
        if group not in ("scenario", "estimator", "planner", "profile"):
            continue  # tuned defaults and launchers: tested below and in test_scaleout
        for name in names:
            cfg = compose([f"{group}={name}"])
            assert getattr(cfg, group).name == name
    assert build_problem(compose([]).scenario).e_start == 0.0


def test_tuned_defaults_apply_to_their_scenario_only_and_switch_off():
    """Each conf/tuned*/<scenario>_<choice>.yaml sets its values on that scenario's default
    config, '~tuned ~tuned_planner' gives the plain values back."""
    import yaml

    plain_hook = compose(["scenario=hook", "~tuned", "~tuned_planner"])
    assert compose(["scenario=ellipses"]).estimator == plain_hook.estimator  # no ellipses_optimal
    for group, other in (("tuned", "estimator"), ("tuned_planner", "planner")):
        for f in sorted((Path(conf_dir()) / group).glob("*.yaml")):
            scenario, choice = f.stem.rsplit("_", 1)
            cfg = compose([f"scenario={scenario}", f"{other}={choice}"])
            plain = compose([f"scenario={scenario}", f"{other}={choice}", "~tuned",
                             "~tuned_planner"])
            for sec, values in yaml.safe_load(f.read_text()).items():
                for key, value in values.items():
                    assert getattr(getattr(cfg, sec), key) == value, (f.name, sec, key)
                    assert getattr(getattr(plain, sec), key) != value, (f.name, sec, key)
    assert compose(["scenario=hook"]).estimator.refine == 0.5
    assert compose(["scenario=hook", "estimator.refine=0"]).estimator.refine == 0.0


def test_misspelled_key_fails_at_load_with_its_name():
    with pytest.raises(ConfigCompositionException) as err:
        compose(["scenario.elipses=[[0.5,0.5,0.1,0.1]]"])
    assert "elipses" in str(err.value.__cause__ or err.value)
    with pytest.raises((ConfigCompositionException, ConfigKeyError)):
        compose(["budget.time=3"])


def test_unknown_scenario_lists_the_available_ones():
    with pytest.raises(ConfigCompositionException, match="Could not find 'scenario/hooks'"):
        compose(["scenario=hooks"])


def test_run_stores_once_and_skips_on_rerun(tmp_path):
    cfg = compose(["estimator=grid", "estimator.cells=100", f"store={tmp_path}"])
    r1 = run(cfg, tmp_path / "out")
    assert (tmp_path / "out" / "result.json").exists()
    assert (tmp_path / "out" / "path.csv").exists()
    data = json.loads((tmp_path / "out" / "result.json").read_text())
    for key in ("scenario", "frame", "estimator", "planner", "seed", "escape_energy",
                "lower_bound", "certified", "wall_time_s", "n_validity_checks", "trace"):
        assert key in data
    r2 = run(cfg)
    assert r2.wall_time_s == r1.wall_time_s  # read back, not recomputed
    df = load(tmp_path)
    assert len(df) == 1
    assert df.loc[0, "config_hash"] == config_key(cfg)
    assert df.loc[0, "escape_energy"] == pytest.approx(0.85, rel=1e-2)
    assert ResultStore(tmp_path).get(config_key(cfg)).path is not None


def test_store_key_ignores_where_results_go():
    a = compose(["store=a"])
    b = compose(["store=b", "force=true", "profile=smoke"])
    assert config_key(a) == config_key(b)
    assert config_key(a) != config_key(compose(["seed=1"]))


def cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "sfx.run", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def test_cli_prints_one_summary_line_and_is_quiet(tmp_path):
    p = cli("estimator=optimal", "planner=rrtstar", "budget.time_s=0.5", f"store={tmp_path}/s",
            f"hydra.run.dir={tmp_path}/run", cwd=REPO)
    assert p.returncode == 0, p.stderr
    lines = [ln for ln in p.stdout.splitlines() if ln.strip()]
    assert len(lines) == 1
    assert "escape_energy=" in lines[0]
    assert "certified" in lines[0]
    assert "leaked" not in p.stderr
    assert "pybullet build time" not in p.stderr
    assert (tmp_path / "run" / "result.json").exists()


def test_cli_bad_input_exits_nonzero_and_stores_nothing(tmp_path):
    p = cli("budget.time_s=-2", f"store={tmp_path}/s", f"hydra.run.dir={tmp_path}/run",
            cwd=REPO)
    assert p.returncode != 0
    assert "budget.time_s = -2.0 is invalid" in p.stderr
    assert not (tmp_path / "s").exists()
    p = cli("scenario.ellipses=[[0.5,0.5,-1,0.2]]", f"store={tmp_path}/s",
            f"hydra.run.dir={tmp_path}/run", cwd=REPO)
    assert p.returncode != 0
    assert "scenario.ellipses[0]" in p.stderr
    assert not (tmp_path / "s").exists()


@pytest.mark.slow
def test_multirun_with_joblib(tmp_path):
    p = cli("-m", "estimator=grid", "estimator.cells=60,80", f"store={tmp_path}/s",
            f"hydra.sweep.dir={tmp_path}/sweep", cwd=REPO)
    assert p.returncode == 0, p.stderr
    assert len(load(tmp_path / "s")) == 2
    assert len(list((tmp_path / "sweep").glob("*/result.json"))) == 2


@pytest.mark.slow
def test_sweep_killed_midway_resumes_with_every_run_stored_once(tmp_path):
    """SIGKILL a real joblib sweep, rerun it: each run stored exactly once, no debris."""
    import os
    import signal
    import time

    store = tmp_path / "s"
    args = [sys.executable, "-m", "sfx.run", "-m", "estimator=optimal", "planner=rrtstar",
            "budget.time_s=1.0", "seed=0,1,2,3,4,5", f"store={store}",
            f"hydra.sweep.dir={tmp_path}/sweep"]
    proc = subprocess.Popen(args, cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 90
    while time.time() < deadline and len(ResultStore(store).entries()) < 2:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = len(ResultStore(store).entries())
    assert 2 <= first < 6  # killed midway
    for p in store.rglob("*.json"):
        json.loads(p.read_text())  # nothing half-written among the runs
    p = subprocess.run(args, cwd=REPO, capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stderr
    df = load(store)
    assert len(df) == 6
    assert df["config_hash"].is_unique
    assert sorted(df["seed"]) == [0, 1, 2, 3, 4, 5]
    assert not list(store.rglob("*.tmp"))  # temporaries of the killed writers removed


def test_stale_temporaries_of_dead_writers_are_removed(tmp_path):
    import socket

    from sfx.store import remove_stale_temporaries

    (tmp_path / "ellipses").mkdir()
    host = socket.gethostname()
    dead = tmp_path / "ellipses" / f".abc.json.{host}.999999999.x1.tmp"
    alive = tmp_path / "ellipses" / f".abd.json.{host}.{__import__('os').getpid()}.x2.tmp"
    dead.write_text("{")
    alive.write_text("{")
    assert remove_stale_temporaries(tmp_path) == 1
    assert not dead.exists()
    assert alive.exists()


def test_every_scenario_module_imports_and_has_a_config():
    from sfx.scenarios import BROKEN, SCENARIO_MODULES, SPECS

    assert BROKEN == {}
    assert set(SPECS) == set(SCENARIO_MODULES)
    names = {p.stem for p in (Path(conf_dir()) / "scenario").glob("*.yaml")}
    assert set(SPECS) <= names


def test_one_run_reads_the_frame_table_once(tmp_path, monkeypatch):
    from sfx.frames import FrameSet
    from sfx.run import run_frames

    calls = []
    real = FrameSet.load.__func__

    def counting(cls, directory, scenario):
        calls.append(scenario)
        return real(cls, directory, scenario)

    monkeypatch.setattr(FrameSet, "load", classmethod(counting))
    cfg = compose(["scenario=hook", "frame=B", "budget.time_s=1", "budget.iterations=20",
                   f"store={tmp_path}"])
    (r,) = run_frames(cfg)
    assert r.frame_label == "B"
    assert calls == ["hook"]


def test_help_is_fast_and_lists_the_groups():
    import subprocess
    import sys
    import time

    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "sfx.run", "--help"], capture_output=True,
                         text=True, timeout=60, check=True)
    elapsed = time.perf_counter() - t
    scenarios = sorted(p.stem for p in (REPO / "conf" / "scenario").glob("*.yaml"))
    estimators = sorted(p.stem for p in (REPO / "conf" / "estimator").glob("*.yaml"))
    assert "scenario: " + ", ".join(scenarios) in out.stdout
    assert "estimator: " + ", ".join(estimators) in out.stdout
    assert "collision: null" in out.stdout
    assert elapsed < 10.0  # < 1 s warm on an idle machine; generous for loaded CI
