"""The measured facts of the physical experiment load as the doc states them."""

import math

import numpy as np
import pytest

from sfx.bowls import facts
from sfx.errors import InvalidData


def test_facts_load_bowls_objects_tori_and_16_poses():
    f = facts.load()
    assert [f.bowls[b].source for b in facts.BOWLS] == ["printed", "sim", "printed"]
    assert f.bowls["S"].crest == pytest.approx((0.07449, 0.03743))
    assert f.bowls["L"].crest == pytest.approx((0.08496, 0.06894))
    assert f.bowls["M"].crest == pytest.approx((0.08083, 0.05196))
    assert [f.bowls[b].floor_thickness for b in facts.BOWLS] == pytest.approx(
        [0.00337, 0.00411, 0.00659], abs=2e-5)
    assert {k: o.mass for k, o in f.objects.items()} == pytest.approx(
        {"tennis_ball": 0.058, "tape_roll": 0.032, "glue_stick": 0.020, "banana": 0.032})
    assert [f.tori[t].mass for t in facts.TORI] == pytest.approx([0.038, 0.036, 0.033, 0.029])
    assert len(f.poses) == 16
    for t in facts.TORI:  # position + offset toward the gap puts the torus centre on the axis
        tf, pose = f.tori[t], f.poses[(t, "S")]
        az = math.radians(tf.gap_azimuth_deg)
        centre = np.array(pose.xyz[:2]) + tf.origin_offset * np.array([math.cos(az), math.sin(az)])
        assert np.linalg.norm(centre) < 0.6e-3


def test_pitch_only_poses_turn_body_z_as_the_doc_says():
    glue = facts.load().poses[("glue_stick", "S")].pose7()
    qx, qy, qz, qw = glue[3:]
    z_axis = np.array([2 * (qx * qz + qw * qy), 2 * (qy * qz - qw * qx), 1 - 2 * (qx**2 + qy**2)])
    assert z_axis == pytest.approx([0.848, 0.0, 0.529], abs=1e-3)


def test_a_broken_facts_file_names_the_row(tmp_path):
    src = facts.FACTS_FILE.read_text().splitlines()
    bad = [line.replace("0.03142", "abc") if line.startswith("tennis_ball,radius") else line
           for line in src]
    p = tmp_path / "facts.csv"
    p.write_text("\n".join(bad) + "\n")
    with pytest.raises(InvalidData, match="value"):
        facts.load(str(p))
