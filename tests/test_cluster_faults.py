"""The SLURM items of issue 18 that need no cluster: file modes of a shared store, the
time limit of a swept budget, host names with dots, arrays above SLURM's limit, a wrong
partition (checked against ``sinfo``)."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import sfx.store as store_mod
from sfx.run import ARRAY_LIMIT, check_partition, cluster_overrides, timeout_min
from sfx.store import remove_stale_temporaries, write_atomic


def test_store_files_are_readable_by_the_group_and_others(tmp_path):
    mask = os.umask(0o022)
    os.umask(mask)
    p = tmp_path / "ellipses" / ("a" * 20 + ".json")
    write_atomic(p, "{}")
    assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask
    assert stat.S_IMODE(p.stat().st_mode) & 0o044  # not mkstemp's 0600


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_temporaries_of_dotted_host_names_are_removed(tmp_path, monkeypatch):
    monkeypatch.setattr(store_mod, "_HOST", "node01.cluster.local")
    monkeypatch.setattr(store_mod, "_HOST_TAG", "node01_cluster_local")
    d = tmp_path / "hook"
    d.mkdir()
    dead = _dead_pid()
    name = "b" * 20 + ".json"
    stale_new = d / f".{name}.node01_cluster_local.{dead}.x1y2z3.tmp"
    stale_old = d / f".{name}.node01.cluster.local.{dead}.q9w8e7.tmp"  # before the fix
    alive = d / f".{name}.node01_cluster_local.{os.getpid()}.r5t6y7.tmp"
    other_host = d / f".{name}.node02_cluster_local.{dead}.u1i2o3.tmp"
    for p in (stale_new, stale_old, alive, other_host):
        p.write_text("partial")
    assert remove_stale_temporaries(tmp_path) == 2
    assert not stale_new.exists()
    assert not stale_old.exists()
    assert alive.exists()
    assert other_host.exists()
    # and what write_atomic names now carries no dot in the host part
    write_atomic(d / name, "{}")
    assert (d / name).read_text() == "{}"


def test_swept_budget_sets_the_time_limit_of_the_largest():
    args = ["-m", "hydra/launcher=slurm", "budget.time_s=400,900", "seed=0,1"]
    assert f"hydra.launcher.timeout_min={timeout_min(900)}" in cluster_overrides(args)
    assert timeout_min(900) == 24
    local = ["-m", "hydra/launcher=local", "budget.time_s=range(100,1000,100)"]
    assert cluster_overrides(local) == [f"hydra.launcher.timeout_min={timeout_min(900)}"]
    # the user's own limit stands; no launcher of submitit, nothing to add; no sweep neither
    given = [*args, "hydra.launcher.timeout_min=60"]
    assert not any(o.startswith("hydra.launcher.timeout_min") for o in cluster_overrides(given))
    assert cluster_overrides(["-m", "budget.time_s=400,900"]) == []
    assert cluster_overrides(["hydra/launcher=slurm", "budget.time_s=400"]) == []


def test_big_sweeps_are_submitted_as_arrays_within_slurms_limit(monkeypatch):
    args = ["-m", "hydra/launcher=slurm", "frame=range(44)", "seed=range(30)"]
    assert f"hydra.sweeper.max_batch_size={ARRAY_LIMIT}" in cluster_overrides(args)
    monkeypatch.setenv("SFX_ARRAY_LIMIT", "500")
    assert "hydra.sweeper.max_batch_size=500" in cluster_overrides(args)
    assert ARRAY_LIMIT == 1000


def test_local_launcher_sweep_gets_the_largest_budgets_limit(tmp_path):
    p = subprocess.run([sys.executable, "-m", "sfx.run", "-m", "hydra/launcher=local",
                        "estimator=grid", "estimator.cells=20", "budget.time_s=1,400",
                        f"store={tmp_path}/s", f"hydra.sweep.dir={tmp_path}/mr"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    hydra_yaml = next((tmp_path / "mr").glob("budget.time_s=1,*/.hydra/hydra.yaml"))
    assert f"timeout_min: {timeout_min(400)}" in hydra_yaml.read_text()
    # the tasks' summary lines reach the submitting console (not only .submitit logs)
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("ellipses[0] grid seed=0:")]
    assert len(lines) == 2, p.stdout


@pytest.fixture
def fake_sinfo(tmp_path, monkeypatch):
    """A ``sinfo`` that lists two partitions, as SLURM's ``sinfo -h -o %R`` prints them."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    sinfo = bin_dir / "sinfo"
    sinfo.write_text("#!/bin/sh\nprintf 'cpu\\ngpu\\n'\n")
    sinfo.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    return bin_dir


def test_wrong_partition_is_a_clean_error(fake_sinfo, tmp_path, monkeypatch):
    monkeypatch.setenv("SFX_PARTITION", "cpus")
    err = check_partition(["-m", "hydra/launcher=slurm"])
    assert str(err) == "SFX_PARTITION = 'cpus' is invalid: a partition of this cluster: cpu, gpu"
    assert check_partition(["-m", "hydra/launcher=slurm", "hydra.launcher.partition=gpu"]) is None
    monkeypatch.setenv("SFX_PARTITION", "cpu")
    assert check_partition(["-m", "hydra/launcher=slurm"]) is None
    env = dict(os.environ, SFX_PARTITION="debug")
    p = subprocess.run([sys.executable, "-m", "sfx.run", "-m", "hydra/launcher=slurm",
                        "seed=0,1", f"store={tmp_path}/s"], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert p.stderr.strip() == ("error: SFX_PARTITION = 'debug' is invalid: a partition of "
                                "this cluster: cpu, gpu")
    assert not Path(tmp_path / "s").exists()
