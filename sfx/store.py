"""Result store: one JSON file per run, keyed by a hash of its config.

Each run is written to a temporary file in the store and renamed into place
(``os.replace`` is atomic on POSIX), so concurrent writers (joblib processes, cluster
jobs) cannot interleave and a run killed midway leaves no partial row: at most that run
is lost, and a rerun finds everything that was stored and skips it.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import re
import socket
import tempfile
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sfx.result import EscapeResult

if TYPE_CHECKING:
    import pandas as pd

log = logging.getLogger(__name__)

STORE_VERSION = 2
"""Bumped when a change of sfx invalidates stored results."""

_NOT_HASHED = {"store", "force", "profile"}
_HASHED_IF_SET = {("estimator", "iterations_per_search"), ("planner", "strict_queue_ordering"),
                  ("planner", "delay_rewiring"), ("planner", "pruning"),
                  ("planner", "just_in_time_sampling"), ("scenario", "collision")}
"""Settings added after results were stored: left out of the hash while null (their null
is the behaviour before they existed), so adding them kept every stored key valid."""
_KEY = re.compile(r"[0-9a-f]{20}")


def config_dict(cfg: Any) -> dict[str, Any]:
    """A plain dict of a config dataclass (or dict)."""
    d = asdict(cfg) if is_dataclass(cfg) else dict(cfg)
    return json.loads(json.dumps(d, default=str))


def config_key(cfg: Any) -> str:
    """Stable hash of everything in a run's config that can change its result."""
    d = {k: v for k, v in config_dict(cfg).items() if k not in _NOT_HASHED}
    for group, key in _HASHED_IF_SET:
        if isinstance(d.get(group), dict) and d[group].get(key, 0) is None:
            d[group] = {k: v for k, v in d[group].items() if k != key}
    d["_store_version"] = STORE_VERSION
    blob = json.dumps(d, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


_HOST = socket.gethostname()


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and an atomic rename.

    The temporary file is named ``.<name>.<host>.<pid>.<random>.tmp`` so that one left by a
    killed writer can be recognised and removed (:func:`remove_stale_temporaries`).
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.{_HOST}.{os.getpid()}.",
                               suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        Path(tmp).replace(path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_temporaries(folder: Path) -> int:
    """Remove temporary files of writers on this host that no longer run; return how many."""
    removed = 0
    for p in folder.glob("*/.*.tmp") if folder.exists() else []:
        parts = p.name.split(".")
        try:
            host, pid = parts[-4], int(parts[-3])
        except (IndexError, ValueError):
            continue
        if host == _HOST and not _alive(pid):
            p.unlink(missing_ok=True)
            removed += 1
    return removed


_CLEANED: set[str] = set()


class ResultStore:
    """A directory of runs: ``<root>/<scenario>/<config hash>.json``."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    def _path(self, key: str, scenario: str) -> Path:
        return self.root / scenario / f"{key}.json"

    def find(self, key: str) -> Path | None:
        hits = list(self.root.glob(f"*/{key}.json")) if self.root.exists() else []
        return hits[0] if hits else None

    def entries(self) -> list[Path]:
        """The store's run files (other files under the root are not the store's)."""
        if not self.root.exists():
            return []
        return sorted(p for p in self.root.glob("*/*.json") if _KEY.fullmatch(p.stem))

    def get(self, key: str) -> EscapeResult | None:
        p = self.find(key)
        return EscapeResult.from_dict(json.loads(p.read_text())) if p else None

    def clean(self) -> int:
        """Remove what killed writers left behind (never a stored run).

        Once per store and process: temporaries of dead writers predate this process, and
        listing the whole store before every run of a long sweep would cost O(runs^2).
        """
        root = str(self.root.resolve())
        if root in _CLEANED:
            return 0
        _CLEANED.add(root)
        n = remove_stale_temporaries(self.root)
        if n:
            log.info("removed %d temporary file(s) of killed writers from %s", n, self.root)
        return n

    def put(self, result: EscapeResult) -> Path:
        if not result.config_hash:
            raise ValueError("EscapeResult.config_hash is empty: set it before storing")
        p = self._path(result.config_hash, result.scenario or "unnamed")
        write_atomic(p, result.to_json(with_path=True))
        return p

    def results(self) -> list[EscapeResult]:
        return [
            EscapeResult.from_dict(json.loads(p.read_text()))
            for p in self.entries()
        ]

    def load(self) -> pd.DataFrame:
        """One row per stored run; config fields flattened as ``cfg.<path>`` columns."""
        import pandas as pd

        rows = []
        for p in self.entries():
            d = json.loads(p.read_text())
            cfg = d.pop("config", {}) or {}
            d.pop("path", None)
            d.pop("trace", None)
            row = dict(d)
            row.update({f"cfg.{k}": v for k, v in pd.json_normalize(cfg).iloc[0].items()}
                       if cfg else {})
            rows.append(row)
        df = pd.DataFrame(rows)
        for col in ("escape_energy", "planner_cost", "lower_bound"):
            if col in df:
                df[col] = pd.to_numeric(df[col].replace({"inf": float("inf")}), errors="coerce")
        return df


def load(root: str | Path) -> pd.DataFrame:
    """Load a result store as a DataFrame (see :meth:`ResultStore.load`)."""
    return ResultStore(root).load()
