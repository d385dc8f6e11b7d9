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


def _kernel_manager_class():
    """A kernel manager on IPC transport: no 'TCP without encryption' warning per run."""
    from jupyter_client.manager import KernelManager

    class IPCKernelManager(KernelManager):
        def __init__(self, **kw: Any) -> None:
            kw.setdefault("transport", "ipc")
            super().__init__(**kw)

    return IPCKernelManager


def execute_notebook(
    name: str, parameters: dict[str, Any], reports: str | Path = "reports",
    log_output: bool = False,
) -> Path:
    """Execute ``notebooks/<name>.py`` (jupytext) with papermill into ``reports/``."""
    import jupytext
    import papermill

    nb = jupytext.read(REPO / "notebooks" / f"{name}.py")
    out = Path(reports) / f"{name}.ipynb"
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.tmp.ipynb")
    papermill.execute_notebook(
        nb, str(tmp), parameters=parameters, kernel_name="python3", cwd=str(REPO),
        progress_bar=False, log_output=log_output,
        kernel_manager_class=_kernel_manager_class(),
    )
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
    try:
        return subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def write_index(reports: str | Path, sections: Sequence[tuple[str, str]], profile: str) -> Path:
    """``reports/index.md``: every figure and table, when and with which commit."""
    reports = Path(reports)
    now = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "# sfx reports", "",
        f"Generated {now} from commit `{git_commit()}` with profile `{profile}` "
        "(`nox -s reproduce`). Escape energies are certified upper bounds; lower bounds are "
        "labelled certified (grid) or probabilistic (binary search).", "",
    ]
    for title, body in sections:
        lines += [f"## {title}", "", body, ""]
    path = reports / "index.md"
    write_atomic(path, "\n".join(lines))
    return path
