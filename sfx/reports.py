"""Writing reports: tables, JSON summaries, executed notebooks and the index."""

from __future__ import annotations

import datetime as dt
import json
import logging
import math
import subprocess
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from sfx.errors import SfxError
from sfx.store import write_atomic

log = logging.getLogger(__name__)

REPO = Path(__file__).resolve().parent.parent


def _clean(obj: Any) -> Any:
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    if isinstance(obj, Mapping):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if hasattr(obj, "item"):
        return _clean(obj.item())
    return obj


def write_json(obj: Any, path: str | Path) -> None:
    write_atomic(Path(path), json.dumps(_clean(obj), indent=1, sort_keys=True) + "\n")


def write_table(df: pd.DataFrame, stem: str | Path, caption: str = "") -> None:
    """A table as CSV and as Markdown (with its caption: budget, runs, seeds)."""
    stem = Path(stem)
    write_atomic(stem.with_suffix(".csv"), df.to_csv(index=False))
    shown = df.copy()
    for col in shown.columns:
        if pd.api.types.is_float_dtype(shown[col]):
            shown[col] = [("-" if pd.isna(v) else f"{v:.4f}") for v in shown[col]]
        else:
            shown[col] = shown[col].astype(str)
    md = (f"{caption}\n\n" if caption else "") + shown.to_markdown(index=False,
                                                                     disable_numparse=True)
    write_atomic(stem.with_suffix(".md"), md + "\n")


def _kernel_manager_class(log_file: Any = None):
    """A kernel manager on IPC transport (no 'TCP without encryption' warning per run);
    with ``log_file`` (an open file) the kernel's stdout and stderr, and so those of its
    joblib workers, go there instead of this process's terminal."""
    from jupyter_client.manager import KernelManager

    class IPCKernelManager(KernelManager):
        def __init__(self, **kw: Any) -> None:
            kw.setdefault("transport", "ipc")
            super().__init__(**kw)

        async def _async_launch_kernel(self, kernel_cmd: list[str], **kw: Any) -> None:
            if log_file is not None:
                kw.setdefault("stdout", log_file)
                kw.setdefault("stderr", log_file)
            await super()._async_launch_kernel(kernel_cmd, **kw)

    return IPCKernelManager


class NotebookFailed(SfxError, RuntimeError):
    """A notebook raised: which notebook, which cell, the error, and where to look."""

    def __init__(self, name: str, cell: int | None, source: str, error: str,
                 kept: Path | None = None, log_file: Path | None = None) -> None:
        self.name, self.cell, self.source, self.error = name, cell, source, error
        self.kept, self.log_file = kept, log_file
        first = next((ln for ln in source.splitlines() if ln.strip()), "")
        where = f"cell {cell} (`{first[:70]}`)" if cell is not None else "its kernel"
        more = "".join([f"; executed copy: {kept}" if kept else "",
                        f"; kernel log: {log_file}" if log_file else ""])
        super().__init__(f"notebooks/{name}.py failed in {where}: {error}{more}")


def execute_notebook(
    name: str, parameters: dict[str, Any], reports: str | Path = "reports",
    log_output: bool = False, log_file: str | Path | None = None,
    keep_failed: str | Path | None = None, source: str | Path | None = None,
) -> Path:
    """Execute ``notebooks/<name>.py`` (jupytext) with papermill into ``reports/``.

    The notebook is executed into a hidden temporary file beside the output and renamed
    into place when it succeeded; when a cell raises, the temporary file is removed (or
    moved to ``keep_failed``, a folder) and :class:`NotebookFailed` names the cell.
    ``log_file``: where the kernel's own output goes (None: this process's terminal);
    ``source``: the jupytext file (default ``notebooks/<name>.py`` of the project root).
    """
    import jupytext
    import papermill
    from papermill.exceptions import PapermillExecutionError

    from sfx.paths import project_root

    root = project_root()
    nb = jupytext.read(Path(source) if source else root / "notebooks" / f"{name}.py")
    out = Path(reports) / f"{name}.ipynb"
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.tmp.ipynb")
    fh = None
    if log_file is not None:
        Path(log_file).parent.mkdir(parents=True, exist_ok=True)
        fh = Path(log_file).open("a")
    try:
        papermill.execute_notebook(
            nb, str(tmp), parameters=parameters, kernel_name="python3", cwd=str(root),
            progress_bar=False, log_output=log_output,
            kernel_manager_class=_kernel_manager_class(fh),
        )
    except BaseException as err:
        kept = None
        if tmp.exists() and keep_failed is not None:
            kept = Path(keep_failed) / f"{name}.failed.ipynb"
            kept.parent.mkdir(parents=True, exist_ok=True)
            tmp.replace(kept)
        tmp.unlink(missing_ok=True)
        if isinstance(err, PapermillExecutionError):
            # papermill injects its parameters cell after the tagged one: count the
            # cells of notebooks/<name>.py (1-based)
            params = next((i for i, c in enumerate(nb.cells)
                           if "parameters" in c.get("metadata", {}).get("tags", [])), None)
            cell = err.cell_index - (params is not None and err.cell_index > params)
            raise NotebookFailed(name, cell + 1, err.source,
                                 f"{err.ename}: {err.evalue}", kept,
                                 Path(log_file) if log_file else None) from None
        if isinstance(err, Exception):
            raise NotebookFailed(name, None, "", f"{type(err).__name__}: {err}", kept,
                                 Path(log_file) if log_file else None) from err
        raise
    finally:
        if fh is not None:
            fh.close()
    _strip_machine_paths(tmp, f"notebooks/{name}.py", out.name)
    tmp.replace(out)
    return out


def _strip_machine_paths(path: Path, input_name: str, output_name: str) -> None:
    """papermill records where it read and wrote: keep names, not this machine's paths."""
    import nbformat

    nb = nbformat.read(path, as_version=4)
    meta = nb.metadata.get("papermill", {})
    meta["input_path"] = input_name
    meta["output_path"] = output_name
    nbformat.write(nb, path)


def git_commit() -> str:
    """The short commit of the checkout sfx runs from ("unknown" outside git)."""
    return git_state()[0]


def git_state() -> tuple[str, bool | None]:
    """(short commit, whether tracked files differ from it) of the project's checkout;
    ("unknown", None) outside a git checkout. Untracked files (a result store, outputs)
    and ``reports/`` itself (what a reproduce writes) do not count as dirty."""
    from sfx.paths import project_root

    root = project_root()
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root,
                                capture_output=True, text=True, check=True).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no",
                                 "--", ".", ":(exclude)reports"],
                                cwd=root, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "unknown", None
    return commit, bool(status.strip())


def write_index(reports: str | Path, sections: Sequence[tuple[str, str]], profile: str,
                note: str = "") -> Path:
    """``reports/index.md``: every figure and table, when, from which commit (and whether
    the tree had uncommitted changes) and with which profile."""
    reports = Path(reports)
    now = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    commit, dirty = git_state()
    state = {True: " with uncommitted changes (dirty tree)", False: " (clean tree)",
             None: ""}[dirty]
    lines = [
        "# sfx reports", "",
        f"Generated {now} from commit `{commit}`{state} with profile `{profile}` "
        "(`nox -s reproduce`). Escape energies are certified upper bounds; lower bounds are "
        "labelled certified (grid) or probabilistic (binary search).", "",
    ]
    if note:
        lines += [note, ""]
    for title, body in sections:
        lines += [f"## {title}", "", body, ""]
    path = reports / "index.md"
    write_atomic(path, "\n".join(lines))
    return path
