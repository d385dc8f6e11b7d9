"""Sessions: ``nox -s tests`` (fast default), ``tests_slow`` (the slow cases; CI runs both), ``lint``
(ruff, mypy --strict on sfx/objects and sfx/collision), ``frames``, ``reproduce``,
``bench``, ``notebooks``, ``lab`` (JupyterLab), ``browser_check``."""

from __future__ import annotations

import nox

nox.options.sessions = ["tests"]
nox.options.reuse_existing_virtualenvs = True

PYTHON = "3.11"


@nox.session(python=PYTHON)
def tests(session: nox.Session) -> None:
    """The default test run (slow cases excluded); pass pytest arguments after --."""
    session.install("-e", ".[test]")
    session.run("pytest", "-m", "not slow", *session.posargs)


@nox.session(python=PYTHON)
def tests_slow(session: nox.Session) -> None:
    """The slow cases only (marked ``slow``); CI runs them after ``tests``."""
    session.install("-e", ".[test]")
    session.run("pytest", "-m", "slow", *session.posargs)


@nox.session(python=PYTHON)
def lint(session: nox.Session) -> None:
    """ruff on everything; ``mypy --strict`` on the two contracts (sfx/objects,
    sfx/collision; pyproject's [tool.mypy]). mypy reads the sources: numpy and numba are
    the only runtime packages it needs (their types)."""
    session.install("ruff>=0.5", "mypy>=1.10", "numpy>=1.26", "numba>=0.59")
    session.run("ruff", "check", "sfx", "tests", "notebooks", "scripts", "noxfile.py")
    session.run("mypy", "--strict")


@nox.session(python=PYTHON)
def frames(session: nox.Session) -> None:
    """Make missing scenario frames under data/frames (``-- --force`` remakes them,
    ``-- --pictures`` renders docs/scenarios/<name>.png)."""
    session.install("-e", ".")
    session.run("python", "-m", "sfx.scenarios", *session.posargs)


@nox.session(python=PYTHON)
def reproduce(session: nox.Session) -> None:
    """Regenerate reports/ (profile quick; ``nox -s reproduce -- --profile paper``,
    ``-- --verbose`` shows the kernels' output, ``-- --force`` executes unchanged
    notebooks too)."""
    session.install("-e", ".")
    session.run("python", "-m", "sfx.reproduce", *session.posargs)


@nox.session(python=PYTHON)
def lab(session: nox.Session) -> None:
    """JupyterLab at the repository root; the notebooks' .py files open as notebooks on
    double-click (``sfx lab``: jupytext's default-viewer setting is put in place first)."""
    session.install("-e", ".")
    session.run("sfx", "lab", *session.posargs)


@nox.session(python=PYTHON)
def browser_check(session: nox.Session) -> None:
    """Open notebooks/gamma.py in JupyterLab in headless Chromium (Debian's
    ``/usr/bin/chromium``) and check it is a notebook using the root's results/
    (scripts/browser_check.py; screenshot docs/jupyterlab-gamma.png)."""
    session.install("-e", ".[browser]")
    session.run("python", "scripts/browser_check.py", *session.posargs)


@nox.session(python=PYTHON)
def notebooks(session: nox.Session) -> None:
    """Execute every notebook at the smoke profile (what the notebook tests do)."""
    session.install("-e", ".[test]")
    session.run("pytest", "tests/test_notebooks.py", *session.posargs)


@nox.session(python=PYTHON)
def bench(session: nox.Session) -> None:
    """Benchmarks into reports/bench/ (~30 min; ``-- --suite smoke`` checks the code in
    ~1 min, ``-- --only throughput ablation`` runs parts, ``-- --reproduce`` also times
    the quick reproduce from an empty store)."""
    session.install("-e", ".")
    session.run("python", "-m", "sfx.bench", *session.posargs)


@nox.session(python=PYTHON)
def best_known(session: nox.Session) -> None:
    """The deformables' best-known table (data/best_known/): calibrate, run the searches
    (resumable), write the table; at nice 19. ``-- --phases scripted short_key
    short_frames short_roadmap short_roadmap12 short_roadmap_frames`` runs the
    short version."""
    session.install("-e", ".")
    session.run("nice", "-n", "19", "python", "-m", "sfx.studies.best_known", "all",
                *session.posargs, external=True)
