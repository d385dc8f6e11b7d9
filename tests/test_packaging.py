"""The wheel: built from the repository, installed in a fresh virtual environment outside
it, it carries its configs and data and runs scenarios; the console script and its
completion work."""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                    "-q", "-w", str(out), str(REPO)], check=True, capture_output=True,
                   timeout=300)
    (whl,) = out.glob("sfx-*.whl")
    return whl


@pytest.mark.slow
def test_wheel_carries_configs_data_and_the_lab_setting(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for rel in ("conf/config.yaml", "conf/profile/quick.yaml", "conf/scenario/hook.yaml",
                "data/frames/hook.csv", "data/frames/hook.json",
                "data/recorded/perturbation_levels.csv",
                "data/recorded/physical_experiment_geometry.csv"):
        assert f"sfx/_resources/{rel}" in names, rel
    for p in (REPO / "conf").rglob("*.yaml"):  # every config, not a selection
        assert f"sfx/_resources/conf/{p.relative_to(REPO / 'conf')}" in names, p
    assert any(n.endswith("share/jupyter/lab/settings/overrides.d/sfx.json") for n in names)
    assert any(n.endswith("entry_points.txt") for n in names)


@pytest.mark.slow
def test_wheel_installed_outside_the_repository_runs_scenarios(wheel, tmp_path):
    """A fresh venv outside the repository. By default it borrows this environment's
    third-party packages (a .pth line; the wheel's sfx, installed without dependencies,
    is the only sfx it sees); ``SFX_WHEEL_FULL=1`` installs the wheel with its
    dependencies from the package index instead (~1 GB, ~90 s)."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    py = venv / "bin" / "python"
    full = os.environ.get("SFX_WHEEL_FULL") == "1"
    if not full:
        site = Path(subprocess.run([str(py), "-c", "import sysconfig; print("
                                    "sysconfig.get_paths()['purelib'])"], check=True,
                                   capture_output=True, text=True).stdout.strip())
        (site / "borrowed.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([str(py), "-m", "pip", "install", "-q", *([] if full else ["--no-deps"]),
                    str(wheel)], check=True, capture_output=True, timeout=900)
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    sfx = str(venv / "bin" / "sfx")

    def call(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sfx, *args], cwd=work, env=env, capture_output=True,
                              text=True, timeout=300)

    where = subprocess.run([str(py), "-c", "import sfx, sfx.paths as p; print(sfx.__file__);"
                            " print(p.conf_dir()); print(p.data_dir())"], cwd=work, env=env,
                           capture_output=True, text=True, check=True).stdout.split()
    assert all(str(venv) in w for w in where), where  # the installed copy, not the repo's
    p = call("run", "scenario=hook", "frame=B", "budget.iterations=2000", "budget.time_s=60",
             "store=store")
    assert p.returncode == 0, p.stderr
    line = p.stdout.strip().splitlines()[-1]
    assert line.startswith("hook[13 B] optimal/bitstar seed=0: escape_energy=")
    assert "(certified)" in line
    assert "reference=0.0994" in line
    assert list((work / "store" / "hook").glob("*.json"))
    p = call("run", "estimator=grid", "estimator.cells=200", "store=")
    assert p.returncode == 0, p.stderr
    assert "escape_energy=0.85" in p.stdout
    p = call("run", "--help")
    assert p.returncode == 0
    assert "scenario: band" in p.stdout
    assert "_schema" not in p.stdout
    assert (venv / "share" / "jupyter" / "lab" / "settings" / "overrides.d" / "sfx.json").exists()


def _sfx(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sfx.cli", *args], capture_output=True,
                          text=True, timeout=120, env={**os.environ, **(env or {})},
                          cwd=REPO)


def test_console_script_lists_its_commands_and_refuses_unknown_ones():
    p = _sfx("--help")
    assert p.returncode == 0
    for cmd in ("run", "reproduce", "export", "frames", "lab"):
        assert f"  {cmd} " in p.stdout
    p = _sfx("plan")
    assert p.returncode == 2
    assert "unknown command 'plan'" in p.stderr


def test_run_help_lists_real_options_only():
    p = _sfx("run", "--help")
    assert p.returncode == 0, p.stderr
    assert "_schema" not in p.stdout
    assert "perturbation" not in p.stdout  # a group of the bowls' trials, not of a run
    for group in ("scenario: ", "estimator: ", "planner: ", "profile: ", "hydra/launcher: "):
        assert group in p.stdout
    assert "sfx run -m estimator.gamma" in p.stdout


def test_shell_completion_installs_and_completes():
    p = _sfx("run", "--shell-completion", "install=bash")
    assert p.returncode == 0, p.stderr
    assert "hydra_bash_completion" in p.stdout
    assert p.stdout.rstrip().endswith("complete -o nospace -o default -F hydra_bash_completion sfx")
    p = subprocess.run([sys.executable, "-m", "sfx.run", "--shell-completion",
                        "install=bash"], capture_output=True, text=True, timeout=60, cwd=REPO)
    assert p.returncode == 0, p.stderr  # used to exit 2: the key check read install=bash
    # what the installed script asks: `sfx -sc query=bash` with the line in COMP_LINE
    sub = _sfx("-sc", "query=bash", env={"COMP_LINE": "sfx r", "COMP_POINT": "5"})
    assert sub.stdout.split() == ["run", "reproduce", "export", "frames", "lab"]
    top = _sfx("-sc", "query=bash", env={"COMP_LINE": "sfx run ", "COMP_POINT": "8"})
    assert {"scenario=", "estimator=", "budget.", "seed="} <= set(top.stdout.split())
    opts = _sfx("-sc", "query=bash", env={"COMP_LINE": "sfx run scenario=", "COMP_POINT": "17"})
    assert {"scenario=hook", "scenario=ellipses", "scenario=band"} <= set(opts.stdout.split())
    nested = _sfx("-sc", "query=bash", env={"COMP_LINE": "sfx run budget.",
                                            "COMP_POINT": "15"})
    assert {"budget.time_s=", "budget.iterations="} <= set(nested.stdout.split())
