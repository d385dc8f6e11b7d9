"""JupyterLab for the notebooks: ``sfx lab`` (``nox -s lab``).

The notebooks are jupytext ``py:percent`` files; jupytext's "Jupytext Notebook" viewer
opens them as notebooks. JupyterLab opens ``.py`` files in its text editor unless
``defaultViewers`` says otherwise, so sfx ships that setting as a settings override
(``jupyter/lab/settings/overrides.d/sfx.json`` in the repository): a wheel installs it
into ``<prefix>/share/jupyter/lab/settings/overrides.d/``; an editable install does not
(setuptools installs no data files in editable mode), which is why ``sfx lab`` puts it in
place (:func:`install_settings`) before it starts JupyterLab at the project root. Users
can still choose another viewer in their own settings (user settings win over
overrides).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from sfx.paths import SOURCE_ROOT, project_root

SETTINGS_NAME = "sfx.json"
SOURCE_SETTINGS = SOURCE_ROOT / "jupyter" / "lab" / "settings" / "overrides.d" / SETTINGS_NAME


def settings_dir(prefix: str | Path | None = None) -> Path:
    """Where JupyterLab of ``prefix`` (default: this environment) reads overrides."""
    return Path(prefix or sys.prefix) / "share" / "jupyter" / "lab" / "settings" / "overrides.d"


def install_settings(prefix: str | Path | None = None) -> Path | None:
    """Put the default-viewer setting into this environment (from the checkout's copy);
    the installed file, or None where there is no checkout copy (a wheel installed it)."""
    if not SOURCE_SETTINGS.exists():
        return None
    target = settings_dir(prefix) / SETTINGS_NAME
    text = SOURCE_SETTINGS.read_text()
    if not target.exists() or target.read_text() != text:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text)
    return target


def main(argv: list[str] | None = None) -> int:
    """Install the setting, then run ``jupyter lab`` at the project root (arguments are
    passed on)."""
    install_settings()
    root = project_root()
    cmd = [sys.executable, "-m", "jupyter", "lab", f"--ServerApp.root_dir={root}",
           *(argv or [])]
    return subprocess.call(cmd, cwd=root)
