"""Determinism, launchers and the shared store: the same runs give the same results
in-process, on joblib processes and as submitit jobs, and concurrent writers of one store
leave every run stored once and whole."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml

from sfx.config import compose
from sfx.run import absolute_store, run, timeout_min
from sfx.store import ResultStore, config_dict, config_key

REPO = Path(__file__).resolve().parent.parent
LAUNCHERS = REPO / "conf" / "hydra" / "launcher"

BITSTAR = ("estimator=optimal", "planner=bitstar", "budget.iterations=30000",
           "budget.time_s=120")
"""BIT* on an iteration budget: about 1 s on an idle core; the time budget never binds."""
SUBLEVEL = ("estimator.iterations_per_search=1500", "budget.iterations=6000",
            "budget.time_s=120")
"""Conservative and binary search bounded by iterations per RRT search and in all."""
SWEEPS = {
    "bitstar": ((*BITSTAR, "seed=0,1"), [[*BITSTAR, f"seed={s}"] for s in (0, 1)]),
    "sublevel": (("estimator=conservative,binary",
                  *(f"{o.split('=')[0]}=choice({o.split('=')[1]})" for o in SUBLEVEL), "seed=2"),
                 [[f"estimator={e}", *SUBLEVEL, "seed=2"] for e in ("conservative", "binary")]),
}
"""Per sweep: the command line's overrides and the same runs one by one (keys of one
estimator only, such as ``estimator.iterations_per_search``, go in as one-value sweeps:
Hydra sets plain overrides on the default estimator before sweeping)."""


def comparable(d: dict) -> dict:
    """A stored run without what depends on the machine's speed or where it was stored:
    wall time, the time column of the traces, the store's path."""
    d = dict(d)
    d.pop("wall_time_s")
    d["trace"] = [row[1:] for row in d["trace"]]
    d["bound_trace"] = [row[1:] for row in d.get("bound_trace", [])]
    d["config"] = {k: v for k, v in d["config"].items() if k != "store"}
    return d


def stored(store: Path) -> dict[str, dict]:
    """Every run of a store as JSON, by store key."""
    return {p.stem: json.loads(p.read_text()) for p in ResultStore(store).entries()}


def cli(*args: str, cwd: Path = REPO, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sfx.run", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300, **kw)


def launcher_ready(name: str) -> bool:
    """Whether ``hydra/launcher=<name>`` composes with conf/config.yaml (it does not while
    config.yaml sets ``hydra.launcher.n_jobs``, a key of the joblib launcher only)."""
    cfg = yaml.safe_load((REPO / "conf" / "config.yaml").read_text())
    return name in ("joblib", "cores") or "n_jobs" not in cfg.get("hydra", {}).get(
        "launcher", {})


# ----------------------------------------------------------------------------- determinism


@pytest.mark.parametrize("sweep", list(SWEEPS))
def test_iteration_budget_gives_bit_identical_runs(sweep):
    for overrides in SWEEPS[sweep][1]:
        a, b = (json.loads(run(compose([*overrides, "store="])).to_json(with_path=True))
                for _ in range(2))
        assert comparable(a) == comparable(b)
        assert a["certified"]
        assert a["path"] is not None
        assert a["iterations"] == a["config"]["budget"]["iterations"]
        assert len(a["trace"]) >= 2


def test_null_iterations_per_search_keeps_the_stored_keys():
    cfg = compose(["estimator=conservative"])
    assert cfg.estimator.iterations_per_search is None
    d = config_dict(cfg)
    del d["estimator"]["iterations_per_search"]  # the config before the setting existed
    assert config_key(cfg) == config_key(d)
    set_ = compose(["estimator=conservative", "estimator.iterations_per_search=100"])
    assert config_key(set_) != config_key(cfg)


def test_no_block_moves_keeps_the_stored_keys():
    """``estimator.block_fraction`` 0 is the roadmap before the setting existed."""
    cfg = compose(["estimator=roadmap"])
    assert cfg.estimator.block_fraction == 0.0
    d = config_dict(cfg)
    del d["estimator"]["block_fraction"]
    assert config_key(cfg) == config_key(d)
    assert config_key(compose(["estimator=roadmap", "estimator.block_fraction=0.5"])) != \
        config_key(cfg)


@pytest.fixture(scope="module")
def in_process(tmp_path_factory) -> dict[str, dict]:
    """The runs of every sweep made one by one in this process, by store key."""
    store = tmp_path_factory.mktemp("inproc")
    for _, runs in SWEEPS.values():
        for overrides in runs:
            run(compose([*overrides, f"store={store}"]))
    return {k: comparable(v) for k, v in stored(store).items()}


@pytest.mark.slow
@pytest.mark.parametrize("launcher", ["joblib", "local"])
def test_same_results_in_process_and_on_a_launcher(launcher, in_process, tmp_path):
    """The sweeps on a launcher, into their own store: each run bit-identical to the
    in-process one (but for wall times). ``local`` is submitit's local executor."""
    if not launcher_ready(launcher):
        pytest.skip("conf/config.yaml sets hydra.launcher.n_jobs (joblib's key): the "
                    "submitit launchers do not compose until it moves to the launcher")
    assert len(in_process) == 4
    store = tmp_path / "s"
    for i, (sweep, _) in enumerate(SWEEPS.values()):
        p = cli("-m", f"hydra/launcher={launcher}", *sweep, f"store={store}",
                f"hydra.sweep.dir={tmp_path}/sweep{i}")
        assert p.returncode == 0, p.stderr
    got = {k: comparable(v) for k, v in stored(store).items()}
    assert got.keys() == in_process.keys()
    for key, expected in in_process.items():
        assert got[key] == expected, f"run {key} differs"


# ----------------------------------------------------------------------------- launchers


def test_submitit_launcher_configs_resolve(tmp_path, monkeypatch):
    """slurm.yaml and local.yaml compose on the plugin's configs and resolve: timeout from
    the run's budget, partition from the environment, jobs' folder under the sweep."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from omegaconf import OmegaConf

    conf = tmp_path / "conf"
    (conf / "hydra" / "launcher").mkdir(parents=True)
    for name in ("slurm", "local"):
        (conf / "hydra" / "launcher" / f"{name}.yaml").write_text(
            (LAUNCHERS / f"{name}.yaml").read_text())
    (conf / "config.yaml").write_text("defaults:\n  - _self_\nbudget:\n  time_s: 300.0\n")
    monkeypatch.setenv("SFX_PARTITION", "cpu")
    monkeypatch.setenv("SFX_ARRAY_PARALLELISM", "32")
    with initialize_config_dir(version_base="1.3", config_dir=str(conf)):
        for name, target in (("slurm", "SlurmLauncher"), ("local", "LocalLauncher")):
            c = hydra_compose("config", [f"hydra/launcher={name}",
                                         "hydra.sweep.dir=/shared/sweep"],
                              return_hydra_config=True)
            launcher = OmegaConf.to_container(c.hydra.launcher, resolve=True)
            assert launcher["_target_"].endswith(target)
            assert launcher["timeout_min"] == timeout_min(300.0) == 12
            assert launcher["cpus_per_task"] == 1
            assert launcher["submitit_folder"] == "/shared/sweep/.submitit/%j"
    assert launcher_ready("joblib")
    c = OmegaConf.load(LAUNCHERS / "slurm.yaml")
    assert c.defaults == ["submitit_slurm", "_self_"]
    with initialize_config_dir(version_base="1.3", config_dir=str(conf)):
        c = hydra_compose("config", ["hydra/launcher=slurm"], return_hydra_config=True)
        slurm = OmegaConf.to_container(c.hydra.launcher, resolve=True)
    assert slurm["partition"] == "cpu"
    assert slurm["array_parallelism"] == 32
    assert slurm["account"] is None


def test_relative_store_is_resolved_against_the_launch_directory(tmp_path):
    cfg = compose(["store=results"])
    assert absolute_store(cfg, tmp_path).store == str(tmp_path / "results")
    assert absolute_store(compose(["store=/shared/s"]), tmp_path).store == "/shared/s"
    assert absolute_store(compose(["store="]), tmp_path).store == ""
    assert config_key(absolute_store(cfg, tmp_path)) == config_key(cfg)  # same runs


def test_cluster_timeout_grows_with_the_budget():
    assert timeout_min(10.0) == 6
    assert timeout_min(300.0) == 12
    assert timeout_min(600.0) == 18


# ----------------------------------------------------------------------------- the store


@pytest.mark.slow
def test_concurrent_sweeps_on_one_store_store_each_run_once(tmp_path):
    """Two sweep processes (joblib, 2 workers each) on one store, the same four runs
    started at once: each run stored exactly once, every file whole, no temporaries."""
    store = tmp_path / "s"
    args = ["-m", *BITSTAR[:-2], "budget.iterations=10000", "budget.time_s=120",
            "seed=0,1,2,3", f"store={store}"]
    procs = [subprocess.Popen([sys.executable, "-m", "sfx.run", *args,
                               f"hydra.sweep.dir={tmp_path}/sweep{i}"], cwd=REPO,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for i in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (_, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0, err
    runs = stored(store)
    assert len(runs) == 4
    assert sorted(r["seed"] for r in runs.values()) == [0, 1, 2, 3]
    assert all(r["config_hash"] == k for k, r in runs.items())
    assert not list(store.rglob("*.tmp"))
    for i in range(2):  # both sweeps have all four results, computed or read back
        assert len(list((tmp_path / f"sweep{i}").glob("*/result.json"))) == 4


WRITER = textwrap.dedent("""
    import sys
    import numpy as np
    from sfx.result import EscapeResult
    from sfx.store import ResultStore
    store, who = ResultStore(sys.argv[1]), int(sys.argv[2])
    path = np.full((3000, 6), float(who))
    for i in range(60):
        store.put(EscapeResult(scenario="ellipses", frame=0, estimator="grid", planner=None,
                               seed=who, escape_energy=float(i), certified=True, e_start=0.0,
                               path=path, config_hash="0123456789abcdef0123"))
""")


def test_writers_of_one_key_never_leave_a_partial_file(tmp_path):
    """Two processes rewrite one run (a 3000-point path) 60 times each while this one
    reads it: every read is a whole JSON of one writer, never a mix or a fragment."""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    writers = [subprocess.Popen([sys.executable, "-c", WRITER, str(tmp_path), str(w)],
                                env=env, stderr=subprocess.PIPE, text=True) for w in (1, 2)]
    store, reads = ResultStore(tmp_path), 0
    while any(w.poll() is None for w in writers):
        r = store.get("0123456789abcdef0123")
        if r is not None:
            reads += 1
            assert r.path.shape == (3000, 6)
            assert set(r.path.ravel()) == {float(r.seed)}  # one writer's whole file
        time.sleep(0.001)
    for w in writers:
        _, err = w.communicate()
        assert w.returncode == 0, err
    assert reads > 10
    assert len(store.entries()) == 1
    assert not list(tmp_path.rglob("*.tmp"))


# ----------------------------------------------------------------------------- output


@pytest.mark.slow
def test_cli_on_a_3d_scenario_prints_one_line_and_no_banner(tmp_path):
    p = cli("scenario=hook", "frame=B", "budget.iterations=3000", "budget.time_s=60",
            f"store={tmp_path}/s", f"hydra.run.dir={tmp_path}/run")
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("hook[13 B] optimal/bitstar seed=0: escape_energy=")
    assert "pybullet build time" not in p.stderr
    assert "leaked" not in p.stderr
    # stderr: warnings, errors and the live certified bounds (sfx.progress), nothing else
    assert all("WARNING" in ln or "ERROR" in ln or "[sfx.progress]" in ln
               for ln in p.stderr.splitlines()), p.stderr
    assert "first certified bound" in p.stderr
