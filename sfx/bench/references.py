"""Best-known escape energies of frames without an exact reference (band, mask, fish).

The benchmark measures the time until a certified bound is within 5 % of the best value
known for a frame. That value is a certified upper bound found by some earlier run:

* :data:`TABLE` (``data/references/best_known.csv``), the table of best-known values
  (issue 17), is read when it exists: columns ``scenario``, ``frame`` (a label such as
  ``n5``, or an index) and ``escape_energy_J``;
* until then :data:`PROVISIONAL` (``data/references/provisional_best_known.csv``): the
  lowest certified value any run of ``reports/roadmap/measure.json`` found per frame (the
  roadmap and sfx's default, 2 seeds of 20 s each, commit ``b29b1c1``), written from that
  file by :func:`write_provisional`. It is provisional: fewer, shorter runs than the
  table will have, so a run may go below it (the bench says so).

Where neither has the frame, the bench falls back to the scenario's own reference
(:attr:`sfx.scenarios.Scene.reference`: the band's paper value, the mask's scripted
removal bound) and names that source.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TABLE = ROOT / "data" / "references" / "best_known.csv"
"""The table of best-known values (issue 17), read when present."""
PROVISIONAL = ROOT / "data" / "references" / "provisional_best_known.csv"
"""The provisional values (module docstring), read while :data:`TABLE` is missing."""
MEASURE = ROOT / "reports" / "roadmap" / "measure.json"

__all__ = ["PROVISIONAL", "TABLE", "best_known", "write_provisional"]


def _read(path: Path) -> dict[tuple[str, str], float]:
    out: dict[tuple[str, str], float] = {}
    with path.open(newline="") as f:
        for row in csv.DictReader(f):
            value = row.get("escape_energy_J") or row.get("escape_energy")
            if value is None:
                raise ValueError(f"{path}: no column escape_energy_J (columns: "
                                 f"{sorted(row)})")
            key = (row["scenario"].strip(), str(row["frame"]).strip())
            out[key] = min(out.get(key, math.inf), float(value))
    return out


def best_known(scenario: str, frame: str | int) -> tuple[float | None, str]:
    """The best-known escape energy (J) of a frame (its label or index) and where it comes
    from (a file name), or ``(None, "")`` if no source has it."""
    for path in (TABLE, PROVISIONAL):
        if path.exists():
            values = _read(path)
            v = values.get((scenario, str(frame)))
            if v is not None:
                return v, str(path.relative_to(ROOT))
    return None, ""


def write_provisional(measure: Path = MEASURE, out: Path = PROVISIONAL) -> Path:
    """Write :data:`PROVISIONAL` from a roadmap measurement file (``measure.json``): per
    frame of its ``band`` and ``qual`` sections, the lowest certified escape energy any of
    its runs found."""
    res = json.loads(measure.read_text())
    best: dict[tuple[str, str], float] = {}
    for section in ("band", "qual"):
        for r in res.get(section, []):
            if r.get("certified") and math.isfinite(r["energy"]):
                key = (r["scenario"], str(r["frame"]))
                best[key] = min(best.get(key, math.inf), float(r["energy"]))
    out.parent.mkdir(parents=True, exist_ok=True)
    source = (f"lowest certified value of {measure.relative_to(ROOT)} "
              f"(commit {res.get('commit', '?')}, {res.get('date', '?')})")
    with out.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scenario", "frame", "escape_energy_J", "source"])
        for (scenario, frame), v in sorted(best.items()):
            w.writerow([scenario, frame, repr(v), source])
    return out
