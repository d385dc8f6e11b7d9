"""Frame sequences: the object's configuration and the obstacles' poses, frame by frame.

A scenario's frames are made by code (pybullet forward simulation or a scripted
quasi-static motion, see each scenario module) and stored as a tidy table, one value per
row::

    frame, label, body, k, coord, value

``body`` is ``object`` (the model's configuration, ``coord`` its coordinate names), an
obstacle's name (its pose, ``coord`` in x y z qx qy qz qw), ``param`` (per-frame
scalars such as the simulation time) or ``path.<name>`` (a path of the object, row-major:
``k`` = waypoint x dim + coordinate, ``coord`` the coordinate's name). A JSON file beside the table records how the frames
were made (generator, parameters, seed, sfx version). Files are written by atomic rename:
a generator killed midway leaves the previous table, or none.
"""

from __future__ import annotations

import hashlib
import io
import json
import logging
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sfx.errors import InvalidConfig, InvalidData
from sfx.validate import MAGNITUDE_LIMIT

if TYPE_CHECKING:
    import pandas as pd

log = logging.getLogger(__name__)

POSE_COORDS = ("x", "y", "z", "qx", "qy", "qz", "qw")
COLUMNS = ("frame", "label", "body", "k", "coord", "value")


@dataclass(frozen=True)
class Frame:
    """One frame: the object's start configuration and every movable obstacle's pose.

    Attributes
    ----------
    index : position in the sequence (0-based).
    label : "" or a name ("B", "S/tennis_ball") that ``frame=<label>`` selects.
    object : flat configuration x of the scenario's model (its coordinate order).
    obstacles : obstacle name -> 7-vector pose ``[x, y, z, qx, qy, qz, qw]``.
    params : per-frame scalars (simulation time in s, number of band points, ...).
    paths : named paths of the object (n, dim) in its coordinates (e.g. a scripted escape
        made with the frame), stored as body ``path.<name>``.
    """

    index: int
    label: str
    object: np.ndarray
    obstacles: Mapping[str, np.ndarray] = field(default_factory=dict)
    params: Mapping[str, float] = field(default_factory=dict)
    paths: Mapping[str, np.ndarray] = field(default_factory=dict)


@dataclass
class FrameSet:
    """The frames of one scenario and the record of how they were made."""

    scenario: str
    frames: list[Frame]
    meta: dict[str, Any] = field(default_factory=dict)
    coords: list[str] | None = None
    """The object's coordinate names (default, or if frames differ in size: ``q0, q1, ...``)."""

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, i: int) -> Frame:
        return self.frames[i]

    @property
    def labels(self) -> list[str]:
        return [f.label for f in self.frames]

    def index_of(self, frame: int | str) -> int:
        """The index of ``frame``: an index (``-1`` is the last) or a label."""
        n = len(self.frames)
        if isinstance(frame, str) and not _is_int(frame):
            for f in self.frames:
                if f.label == frame:
                    return f.index
            named = [f.label for f in self.frames if f.label]
            raise InvalidConfig(
                "frame", frame,
                f"an index 0..{n - 1}, 'all', or a label of scenario {self.scenario}: "
                f"{', '.join(named[:20]) or 'none'}",
            )
        if isinstance(frame, bool) or not isinstance(frame, int | str | np.integer):
            if not (isinstance(frame, float) and frame.is_integer()):
                raise InvalidConfig("frame", frame, f"an index 0..{n - 1}, 'all', or a label "
                                    f"of scenario {self.scenario} (one frame, an integer)")
        i = int(frame)
        j = i + n if i < 0 else i
        if not 0 <= j < n:
            raise InvalidConfig(
                "frame", frame, f"an index 0..{n - 1} (or -{n}..-1) of scenario {self.scenario}"
            )
        return j

    # ------------------------------------------------------------------ table
    def to_frame(self) -> pd.DataFrame:
        import pandas as pd

        rows: list[tuple] = []
        for f in self.frames:
            names = self.coords if self.coords and len(self.coords) == len(f.object) else [
                f"q{k}" for k in range(len(f.object))]
            for k, (c, v) in enumerate(zip(names, np.asarray(f.object, float), strict=True)):
                rows.append((f.index, f.label, "object", k, c, float(v)))
            for body, pose in f.obstacles.items():
                if body in ("object", "param"):
                    raise ValueError(f"obstacle name {body!r} is reserved")
                for k, (c, v) in enumerate(zip(POSE_COORDS, np.asarray(pose, float), strict=True)):
                    rows.append((f.index, f.label, body, k, c, float(v)))
            for k, (c, v) in enumerate(f.params.items()):
                rows.append((f.index, f.label, "param", k, c, float(v)))
            for pname, path in f.paths.items():
                a = np.asarray(path, float)
                if a.ndim != 2 or a.shape[1] != len(names):
                    raise ValueError(f"path {pname!r} of frame {f.index}: shape {a.shape}, "
                                     f"expected (n, {len(names)})")
                for k, v in enumerate(a.ravel()):
                    rows.append((f.index, f.label, f"path.{pname}", k, names[k % len(names)],
                                 float(v)))
        return pd.DataFrame(rows, columns=list(COLUMNS))

    def save(self, directory: str | Path) -> Path:
        """Write ``<directory>/<scenario>.csv`` and ``.json`` (atomic); returns the CSV path."""
        from sfx.store import write_atomic

        d = Path(directory)
        buf = io.StringIO()
        self.to_frame().to_csv(buf, index=False, float_format="%.17g")
        meta = dict(self.meta, scenario=self.scenario, n_frames=len(self.frames))
        write_atomic(d / f"{self.scenario}.json", json.dumps(meta, indent=2, default=str) + "\n")
        write_atomic(d / f"{self.scenario}.csv", buf.getvalue())
        return d / f"{self.scenario}.csv"

    @classmethod
    def load(cls, directory: str | Path, scenario: str) -> FrameSet:
        import pandas as pd

        d = Path(directory)
        path = d / f"{scenario}.csv"
        if not path.is_file():  # missing, or under a path that is not a folder
            raise FileNotFoundError(str(path))
        try:
            table = pd.read_csv(path, keep_default_na=False)
        except FileNotFoundError:
            raise
        except Exception as err:  # noqa: BLE001 - any parse failure is bad data
            raise InvalidData(str(path), "*", "*", str(err), f"a CSV table with columns {list(COLUMNS)}") from err
        missing = [c for c in COLUMNS if c not in table.columns]
        if missing:
            raise InvalidData(str(path), ",".join(missing), "header", "missing", f"columns {list(COLUMNS)}")
        values = pd.to_numeric(table["value"], errors="coerce")
        # an empty value is a per-frame scalar that does not apply (NaN), never a
        # coordinate of the object, an obstacle's pose or a stored path
        empty_param = (table["body"].astype(str) == "param") & (
            table["value"].astype(str).str.strip() == "")
        bad = values.isna() & ~empty_param & ~table["value"].astype(str).str.strip().isin(
            ["nan", "NaN"])
        if bad.any():  # a non-numeric or an emptied value
            i = int(np.flatnonzero(bad)[0])
            raise InvalidData(str(path), "value", i + 2, table["value"].iloc[i], "a number")
        v = values.to_numpy(float)
        is_param = (table["body"].astype(str) == "param").to_numpy()
        # configurations and poses are finite; a per-frame scalar may be inf (none found)
        bad = ~is_param & (~np.isfinite(v) | (np.abs(v) > MAGNITUDE_LIMIT))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InvalidData(str(path), "value", i + 2, table["value"].iloc[i],
                              f"a finite number of magnitude <= {MAGNITUDE_LIMIT:g} (m, or the "
                              "unit of its coord)")
        table["value"] = values
        for col in ("frame", "k"):
            ints = pd.to_numeric(table[col], errors="coerce")
            bad = ints.isna() | (ints != ints.round()) | (ints < 0)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise InvalidData(str(path), col, i + 2, table[col].iloc[i],
                                  "a non-negative integer")
            table[col] = ints.astype(int)
        dup = table.duplicated(["frame", "body", "k"], keep=False)
        if dup.any():
            rows = (np.flatnonzero(dup)[:4] + 2).tolist()
            first = table[dup].iloc[0]
            raise InvalidData(str(path), "frame, body, k", rows,
                              f"({first['frame']}, {first['body']!r}, {first['k']})",
                              "one row per frame, body and k (duplicated rows)")
        meta_path = d / f"{scenario}.json"
        meta = _read_note(meta_path) if meta_path.exists() else {}
        frames: list[Frame] = []
        coords: list[str] | None = None
        for idx, g in table.groupby("frame", sort=True):
            label = str(g["label"].iloc[0])
            parts = {b: gb.sort_values("k") for b, gb in g.groupby("body", sort=False)}
            if "object" not in parts:
                raise InvalidData(str(path), "body", f"frame {idx}", "no object rows", "rows with body=object")
            obj = parts.pop("object")
            for body, part in parts.items():
                if body.startswith("path."):
                    if len(part) % len(obj):
                        raise InvalidData(str(path), "body", f"frame {idx}", body,
                                          f"a path of whole configurations ({len(obj)} rows "
                                          f"each); it has {len(part)} rows")
                elif body != "param" and len(part) != len(POSE_COORDS):
                    raise InvalidData(str(path), "body", f"frame {idx}", body,
                                      f"an obstacle pose of {len(POSE_COORDS)} rows "
                                      f"({' '.join(POSE_COORDS)}); it has {len(part)}")
            coords = obj["coord"].astype(str).tolist()
            params = parts.pop("param", None)
            dim = len(obj)
            paths = {b[5:]: p["value"].to_numpy(float).reshape(-1, dim)
                     for b, p in list(parts.items()) if b.startswith("path.")}
            for b in [b for b in parts if b.startswith("path.")]:
                parts.pop(b)
            frames.append(Frame(
                index=int(idx),
                label=label,
                object=obj["value"].to_numpy(float),
                obstacles={b: p["value"].to_numpy(float) for b, p in parts.items()},
                params={} if params is None else dict(
                    zip(params["coord"].astype(str), params["value"].astype(float), strict=True)),
                paths=paths,
            ))
        if [f.index for f in frames] != list(range(len(frames))):
            raise InvalidData(str(path), "frame", "*", [f.index for f in frames][:10], "indices 0..n-1 without gaps")
        return cls(scenario=scenario, frames=frames, meta=meta, coords=coords)


def _read_note(path: Path) -> dict[str, Any]:
    """The JSON note of a frame table: an object, else InvalidData naming the file."""
    text = path.read_text()
    try:
        meta = json.loads(text)
    except json.JSONDecodeError as err:
        raise InvalidData(str(path), "*", f"line {err.lineno}", text[:40],
                          "a JSON object (the note of how the frames were made; delete the "
                          "note and its table to make them again)") from err
    if not isinstance(meta, dict) or not isinstance(meta.get("params", {}), dict):
        raise InvalidData(str(path), "params", "note", str(meta)[:40],
                          "a JSON object whose 'params' is an object")
    return meta


def _is_int(s: str) -> bool:
    try:
        int(s)
    except ValueError:
        return False
    return True


def default_frames_dir() -> Path:
    """The ``data/frames`` folder (the checkout's, or the installed package's copy)."""
    from sfx.paths import data_dir

    return data_dir() / "frames"


def params_hash(params: Mapping[str, Any]) -> str:
    blob = json.dumps(params, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def load_or_make(
    scenario: str,
    params: Mapping[str, Any],
    make: Callable[[], FrameSet],
    directory: str | Path | None = None,
) -> FrameSet:
    """The stored frames of ``scenario`` made with ``params``, made (and stored) if missing.

    The stored table is used only if its recorded ``params`` equal ``params`` (the
    scenario's frame-generation settings); otherwise the frames are made again under a
    name that carries the settings' hash, so that a changed setting never reuses frames
    made with another, and the committed default table is never overwritten by a sweep.
    """
    d = Path(directory) if directory is not None else default_frames_dir()
    want = json.loads(json.dumps(dict(params), default=str))
    for name in (scenario, f"{scenario}-{params_hash(want)}"):
        try:
            fs = FrameSet.load(d, name)
        except FileNotFoundError:
            continue
        if fs.meta.get("params") == want:
            fs.scenario = scenario
            return fs
    from sfx.store import check_writable

    check_writable(d, "frames_dir")  # before the frames are made, not after
    log.info("making the frames of %s (%s)", scenario, want)
    fs = make()
    fs.meta = dict(fs.meta, params=want)
    default_exists = (d / f"{scenario}.csv").exists()
    name = f"{scenario}-{params_hash(want)}" if default_exists else scenario
    FrameSet(name, fs.frames, fs.meta, fs.coords).save(d)
    return fs


KEY_LABELS = ("A", "B", "C", "D")
"""Labels of a frame sequence's key frames (the paper's A-D)."""


def key_frame_indices(n_frames: int) -> dict[str, int]:
    """Key frames of ``n_frames`` evenly spread frames: the first (A), a third and two
    thirds of the way (B, C) and the last (D)."""
    return dict(zip(KEY_LABELS, (0, round((n_frames - 1) / 3), round(2 * (n_frames - 1) / 3),
                                 n_frames - 1), strict=True))
