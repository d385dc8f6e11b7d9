"""Compatibility module: the compiled kernels live in :mod:`sfx.collision.kernels`
(segments, capsules, frustum) and :mod:`sfx.objects.kernels` (energies, kinematics)."""

from __future__ import annotations

from sfx.collision.kernels import (
    batch_band_hits_frustum,
    batch_segments_hit_capsules,
    closest_on_segments,
    seg_seg_dist2,
    segment_box_disjoint,
    segment_hits_frustum,
    segments_hit_capsules,
)
from sfx.objects.kernels import band_energy

__all__ = ["band_energy", "batch_band_hits_frustum", "batch_segments_hit_capsules",
           "closest_on_segments", "seg_seg_dist2", "segment_box_disjoint",
           "segment_hits_frustum", "segments_hit_capsules"]
