"""Make the frame tables of the scenarios (and a picture of each): ``nox -s frames``.

    python -m sfx.scenarios                 # every scenario whose frames are missing
    python -m sfx.scenarios hook --force    # remake the hook's frames
    python -m sfx.scenarios --pictures      # also docs/scenarios/<name>.png

Frames are deterministic for a scenario's config (its simulation seed and settings);
tables go to ``data/frames/<name>.csv`` with a JSON note of how they were made.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

from sfx.errors import SfxError
from sfx.frames import default_frames_dir
from sfx.scenarios import SPECS, frames_of, load_scene, spec_of

REPO = Path(__file__).resolve().parent.parent.parent


def picture(name: str, frame: int | str | None = None, out: Path | None = None) -> Path:
    """Render ``docs/scenarios/<name>.png``: the scenario at ``frame`` (default: the
    middle frame, or the one labelled B)."""
    from sfx.config import compose
    from sfx.render import render, save_png

    cfg = compose([f"scenario={name}"]).scenario
    fs = frames_of(cfg)
    if frame is None:
        frame = "B" if "B" in fs.labels else len(fs) // 2
    scene = load_scene(cfg, frame)
    try:
        return save_png(render(scene), out or REPO / "docs" / "scenarios" / f"{name}.png")
    finally:
        scene.close()


def main(argv: list[str] | None = None) -> int:
    from sfx.config import compose

    ap = argparse.ArgumentParser(prog="python -m sfx.scenarios", description=__doc__.split("\n")[0])
    ap.add_argument("names", nargs="*", help=f"scenarios (default: all of {sorted(SPECS)})")
    ap.add_argument("--force", action="store_true", help="remake frames that exist")
    ap.add_argument("--pictures", action="store_true", help="render docs/scenarios/<name>.png")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    if not args.names:
        names_all = sorted(SPECS)
        sys.stdout.write(f"scenarios: {', '.join(names_all)}\n")
    try:
        names = args.names or [n for n in SPECS if SPECS[n].stored]
        for name in names:
            spec = spec_of(name)
            cfg = compose([f"scenario={name}"]).scenario
            d = default_frames_dir()
            if args.force:
                for suffix in (".csv", ".json"):
                    (d / f"{name}{suffix}").unlink(missing_ok=True)
            t0 = time.perf_counter()
            fs = frames_of(cfg)
            sys.stdout.write(f"{name}: {len(fs)} frames ({time.perf_counter() - t0:.1f} s)\n")
            if args.pictures and spec.stored:
                sys.stdout.write(f"  picture: {picture(name).relative_to(REPO)}\n")
            sys.stdout.flush()
    except SfxError as err:
        sys.stderr.write(f"error: {err}\n")
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
