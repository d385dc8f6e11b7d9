"""The qualitative studies of figure ``fig-qual``: the mask strap (44 frames) and the fish
scooped by a shovel (70 frames), escape energy over frames with four key frames A-D.

The fish frames carry the labels A-D (:mod:`sfx.scenarios.fish`). The mask frames have no
labels; its key frames follow the paper's story: A the first frame (the strap slack, not
yet on the ear), B the last frame carried by the fingers (behind the ear), C a quarter of
the way through the released frames (the strap contracting) and D the last (at rest,
snug behind the ear).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd


def key_frames(scenario: str) -> dict[str, int]:
    """Key frames A-D of ``scenario`` (label -> frame index)."""
    from sfx.config import compose
    from sfx.scenarios import frames_of

    fs = frames_of(compose([f"scenario={scenario}"]).scenario)
    named = {f.label: f.index for f in fs if f.label in ("A", "B", "C", "D")}
    if len(named) == 4:
        return named
    released = [f.index for f in fs if f.params.get("released", 0.0) > 0.5]
    carried = [f.index for f in fs if f.params.get("released", 0.0) <= 0.5]
    if not released or not carried:
        n = len(fs)
        return dict(zip("ABCD", [0, n // 3, 2 * n // 3, n - 1], strict=True))
    return {"A": 0, "B": carried[-1], "C": released[len(released) // 4],
            "D": fs[len(fs) - 1].index}


def frames_to_run(n_frames: int, step: int, keys: dict[str, int]) -> list[int]:
    """Every ``step``-th frame, the last one, and the key frames."""
    return sorted(set(range(0, n_frames, max(1, step))) | {n_frames - 1} | set(keys.values()))


def frame_info(scenario: str) -> pd.DataFrame:
    """Per frame: label and params (the mask's start energy and removal bound, ...)."""
    from sfx.config import compose
    from sfx.scenarios import frames_of

    fs = frames_of(compose([f"scenario={scenario}"]).scenario)
    return pd.DataFrame([{"frame": f.index, "label": f.label, **dict(f.params)} for f in fs])


def render_key_frames(scenario: str, keys: dict[str, int], out_dir: str | Path,
                      width: int = 360, height: int = 270) -> dict[str, Path]:
    """A picture of each key frame's start configuration: ``<out_dir>/<scenario>-<K>.png``."""
    from sfx.config import compose
    from sfx.render import render, save_png
    from sfx.scenarios import load_scene

    cfg = compose([f"scenario={scenario}"]).scenario
    out = {}
    for label, index in keys.items():
        scene = load_scene(cfg, index)
        try:
            img = render(scene, width=width, height=height)
        finally:
            scene.close()
        out[label] = save_png(np.asarray(img), Path(out_dir) / f"{scenario}-{label}.png")
    return out
