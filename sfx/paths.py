"""Where sfx finds its configs and data, and where a notebook's relative paths point.

In a source checkout (an editable install included) ``conf/`` and ``data/`` are the
repository's top-level folders. A wheel carries copies of both inside the package
(``sfx/_resources/conf``, ``sfx/_resources/data``: ``setup.py`` copies them at build
time), so an installed ``sfx`` runs every scenario from anywhere. The checkout wins when
both exist.

Relative paths in notebooks (``store="results"``, ``out_dir="reports/gamma"``) are
resolved against the project root (:func:`project_root`): the nearest folder at or above
the working directory that holds ``notebooks/`` and ``conf/``, so a kernel started in
``notebooks/`` (JupyterLab's default) and papermill (started at the root) use the same
``results/`` and ``reports/``.
"""

from __future__ import annotations

from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
SOURCE_ROOT = PACKAGE.parent
"""The folder above the package: the repository root in a source checkout."""
RESOURCES = PACKAGE / "_resources"
"""Where a wheel keeps its copies of ``conf/`` and ``data/``."""


def _resource(name: str) -> Path:
    src = SOURCE_ROOT / name
    if src.is_dir():
        return src
    return RESOURCES / name


def conf_dir() -> Path:
    """The Hydra config folder (``conf/``)."""
    return _resource("conf")


def data_dir() -> Path:
    """The data folder (``data/``: ``recorded/`` inputs and ``frames/`` tables)."""
    return _resource("data")


def is_checkout() -> bool:
    """Whether sfx runs from a source checkout (the repository's ``conf/`` beside it)."""
    return (SOURCE_ROOT / "conf").is_dir() and (SOURCE_ROOT / "notebooks").is_dir()


def project_root(start: str | Path | None = None) -> Path:
    """The nearest folder at or above ``start`` (default: the working directory) that
    holds ``notebooks/`` and ``conf/``; the source checkout if none does and sfx runs
    from one; else ``start`` itself."""
    here = Path(start or Path.cwd()).resolve()
    for d in (here, *here.parents):
        if (d / "notebooks").is_dir() and (d / "conf").is_dir():
            return d
    return SOURCE_ROOT if is_checkout() else here


def resolve(path: str | Path, root: str | Path | None = None) -> Path:
    """``path`` if absolute, else ``path`` under ``root`` (default :func:`project_root`)."""
    p = Path(path).expanduser()
    if p.is_absolute():
        return p
    return Path(root).resolve() / p if root is not None else project_root() / p


def shown(path: str | Path) -> str:
    """``path`` as a notebook shows it: relative to the working directory when inside it
    or its parent (``results``, ``../results``), else absolute."""
    import os

    p = Path(path).resolve()
    rel = os.path.relpath(p, Path.cwd())
    return rel if not rel.startswith(f"..{os.sep}..") else str(p)
