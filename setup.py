"""Build hook: a wheel carries copies of the repository's top-level ``conf/`` and ``data/``
(as ``sfx/_resources/conf`` and ``sfx/_resources/data``) so that an installed sfx finds its
configs and recorded data (:mod:`sfx.paths`); the JupyterLab setting that opens the
notebooks' ``.py`` files as notebooks goes to ``share/jupyter/lab/settings/overrides.d/sfx.json``. Everything
else is declared in ``pyproject.toml``."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
RESOURCES = ("conf", "data")


class BuildWithResources(build_py):
    """``build_py`` plus the resource folders (not in editable installs: there sfx reads
    the checkout's folders)."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        for name in RESOURCES:
            src, dst = ROOT / name, Path(self.build_lib) / "sfx" / "_resources" / name
            if dst.exists():
                shutil.rmtree(dst)
            shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__", ".*"))


setup(
    cmdclass={"build_py": BuildWithResources},
    data_files=[("share/jupyter/lab/settings/overrides.d",
                 ["jupyter/lab/settings/overrides.d/sfx.json"])],
)
