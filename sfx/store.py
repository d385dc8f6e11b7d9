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
import time
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sfx.errors import InvalidData
from sfx.result import EscapeResult

if TYPE_CHECKING:
    import pandas as pd

log = logging.getLogger(__name__)

STORE_VERSION = 2
"""Bumped when a change of sfx invalidates stored results."""

_NOT_HASHED = {"store", "force", "profile"}
_HASHED_IF_SET: dict[tuple[str, str], object] = {
    ("estimator", "iterations_per_search"): None, ("planner", "strict_queue_ordering"): None,
    ("planner", "delay_rewiring"): None, ("planner", "pruning"): None,
    ("planner", "just_in_time_sampling"): None, ("scenario", "collision"): None,
    ("estimator", "block_fraction"): 0.0}
"""Settings added after results were stored, with the value that is the behaviour before
they existed: left out of the hash while they have it, so adding them kept every stored
key valid."""
_KEY = re.compile(r"[0-9a-f]{20}")


def config_dict(cfg: Any) -> dict[str, Any]:
    """A plain dict of a config dataclass (or dict)."""
    d = asdict(cfg) if is_dataclass(cfg) else dict(cfg)
    return json.loads(json.dumps(d, default=str))


def config_key(cfg: Any) -> str:
    """Stable hash of everything in a run's config that can change its result."""
    d = {k: v for k, v in config_dict(cfg).items() if k not in _NOT_HASHED}
    for (group, key), before in _HASHED_IF_SET.items():
        if isinstance(d.get(group), dict) and key in d[group] and d[group][key] == before:
            d[group] = {k: v for k, v in d[group].items() if k != key}
    d["_store_version"] = STORE_VERSION
    blob = json.dumps(d, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


_HOST = socket.gethostname()
_HOST_TAG = _HOST.replace(".", "_")
"""The host in temporary names, without dots (``node01.cluster.local`` has three)."""


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()
"""The mode of a file opened normally (``mkstemp`` makes 0600: a store shared by a group
could not be read by the others)."""


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and an atomic rename.

    The temporary file is named ``.<name>.<host>.<pid>.<random>.tmp`` so that one left by a
    killed writer can be recognised and removed (:func:`remove_stale_temporaries`).
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent,
                               prefix=f".{path.name}.{_HOST_TAG}.{os.getpid()}.", suffix=".tmp")
    try:
        os.fchmod(fd, _FILE_MODE)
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
    mine = (re.compile(rf"\.{re.escape(_HOST_TAG)}\.(\d+)\.[^.]+\.tmp$"),
            re.compile(rf"\.{re.escape(_HOST)}\.(\d+)\.[^.]+\.tmp$"))  # older, dotted names
    for p in folder.glob("*/.*.tmp") if folder.exists() else []:
        m = mine[0].search(p.name) or mine[1].search(p.name)
        if m is not None and not _alive(int(m.group(1))):
            p.unlink(missing_ok=True)
            removed += 1
    return removed


_CLEANED: set[str] = set()

QUARANTINE = ".quarantine"
"""Folder (under the store's root) where unreadable entries are set aside."""

_INT64_MAX = 2**63 - 1


def _number(v: Any) -> bool:
    if isinstance(v, str):
        return v in ("inf", "-inf", "nan")
    return isinstance(v, int | float) and not isinstance(v, bool)


def read_entry(path: Path) -> EscapeResult:
    """The stored run in ``path``, checked: a JSON object of this store's schema whose
    ``config_hash`` is its file name, else :class:`~sfx.errors.InvalidData` naming the
    file and the field."""
    try:
        d = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise InvalidData(str(path), "*", "entry", type(err).__name__ + ": " + str(err)[:60],
                          "a complete JSON object (truncated or not JSON)") from err
    if not isinstance(d, dict):
        raise InvalidData(str(path), "*", "entry", str(d)[:40], "a JSON object")
    checks: tuple[tuple[str, Any, str], ...] = (
        ("scenario", lambda v: isinstance(v, str) and v != "", "a scenario name"),
        ("estimator", lambda v: isinstance(v, str) and v != "", "an estimator name"),
        ("frame", lambda v: isinstance(v, int) and not isinstance(v, bool) and v >= 0,
         "a frame index"),
        ("seed", lambda v: isinstance(v, int) and not isinstance(v, bool)
         and 0 <= v <= _INT64_MAX, "a seed in [0, 2**63 - 1]"),
        ("escape_energy", _number, "a number or 'inf'"),
        ("e_start", _number, "a number"),
        ("certified", lambda v: isinstance(v, bool), "true or false"),
        ("config", lambda v: isinstance(v, dict), "the run's config (an object)"),
        ("config_hash", lambda v: v == path.stem, f"the file's key {path.stem!r}"),
        ("trace", lambda v: isinstance(v, list) and all(
            isinstance(r, list) and len(r) == 3 and all(map(_number, r)) for r in v),
         "a list of [time_s, iterations, cost] rows"),
    )
    for key, ok, valid in checks:
        if key not in d:
            raise InvalidData(str(path), key, "entry", "missing", valid + " (another schema?)")
        if not ok(d[key]):
            raise InvalidData(str(path), key, "entry", d[key], valid)
    try:
        return EscapeResult.from_dict(d)
    except (TypeError, ValueError) as err:
        raise InvalidData(str(path), "*", "entry", str(err)[:60],
                          "the fields of an EscapeResult") from err


def check_writable(folder: str | Path, field: str = "store") -> None:
    """Refuse a folder that cannot take files, before any work: a regular file, a path
    under a regular file, or a folder this process cannot write (probed with a temporary
    file, removed at once). A folder that does not exist yet is judged by its nearest
    existing parent, and not created."""
    from sfx.errors import InvalidConfig

    d = Path(folder)
    probe = d
    while not probe.exists():
        if probe == probe.parent:
            break
        probe = probe.parent
    if not probe.is_dir():
        raise InvalidConfig(field, str(folder), f"a folder sfx can write: {probe} is a "
                            "regular file, not a folder")
    try:
        fd, tmp = tempfile.mkstemp(dir=probe, prefix=f".sfx-probe.{_HOST}.{os.getpid()}.",
                                   suffix=".tmp")
    except OSError as err:
        raise InvalidConfig(field, str(folder), f"a folder sfx can write: {probe}: "
                            f"{err.strerror}") from err
    os.close(fd)
    Path(tmp).unlink(missing_ok=True)


class ResultStore:
    """A directory of runs: ``<root>/<scenario>/<config hash>.json``."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    def check_writable(self) -> None:
        """Refuse a store that cannot be written (:func:`check_writable`)."""
        check_writable(self.root, "store")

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
        """The stored run of ``key``, or None; an unreadable entry is set aside
        (:meth:`quarantine`) and None returned, so that the run is recomputed."""
        p = self.find(key)
        if p is None:
            return None
        try:
            return read_entry(p)
        except InvalidData as err:
            self.quarantine(p, str(err))
            return None

    def quarantine(self, path: Path, reason: str) -> Path | None:
        """Move the bad entry ``path`` to ``<root>/.quarantine/<scenario>/`` (a warning
        names both); None if another process moved it first."""
        dest = (self.root / QUARANTINE / path.parent.name
                / f"{path.stem}.{time.strftime('%Y%m%dT%H%M%S')}.{os.getpid()}.json")
        dest.parent.mkdir(parents=True, exist_ok=True)
        try:
            path.replace(dest)
        except FileNotFoundError:
            return None
        log.warning("set aside a bad store entry (%s): %s -> %s; it will be recomputed",
                    reason, path, dest)
        return dest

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

    def put(self, result: EscapeResult, replacing: bool = False) -> Path:
        """Store ``result`` (atomic rename). A stored entry of the same key with another
        value is reported by a warning naming both (two runs of one config raced), or at
        info level when ``replacing`` says the caller recomputes it on purpose
        (``force=true``, a budget-starved entry)."""
        if not result.config_hash:
            raise ValueError("EscapeResult.config_hash is empty: set it before storing")
        p = self._path(result.config_hash, result.scenario or "unnamed")
        if p.exists():
            try:
                old = read_entry(p)
            except InvalidData:
                old = None
            if old is not None and (old.escape_energy, old.certified) != (
                    result.escape_energy, result.certified):
                log.log(
                    logging.INFO if replacing else logging.WARNING,
                    "store key %s (%s): replacing the stored escape_energy %.6g J "
                    "(%s, wall %.2f s) with %.6g J (%s, wall %.2f s)%s", result.config_hash,
                    p, old.escape_energy,
                    "certified" if old.certified else "no certified path", old.wall_time_s,
                    result.escape_energy,
                    "certified" if result.certified else "no certified path",
                    result.wall_time_s,
                    "" if replacing else "; another run of the same config wrote it first")
        write_atomic(p, result.to_json(with_path=True))
        return p

    def results(self, bad: list[tuple[Path, str]] | None = None) -> list[EscapeResult]:
        """Every readable stored run; unreadable entries are skipped with a warning and
        listed in ``bad`` as (path, reason) (the store is not changed: readers such as
        the export do not move files)."""
        out = []
        for p in self.entries():
            try:
                out.append(read_entry(p))
            except InvalidData as err:
                log.warning("skipped a bad store entry: %s", err)
                if bad is not None:
                    bad.append((p, str(err)))
        return out

    def load(self) -> pd.DataFrame:
        """One row per stored run; config fields flattened as ``cfg.<path>`` columns."""
        import pandas as pd

        rows = []
        for p in self.entries():
            try:
                read_entry(p)
            except InvalidData as err:
                log.warning("skipped a bad store entry: %s", err)
                continue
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
