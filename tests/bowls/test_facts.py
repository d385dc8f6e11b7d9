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


def test_shell_polygon_and_mesh_volume_agree_by_pappus():
    from sfx.bowls import geometry

    for bowl in facts.load().bowls.values():
        poly = geometry.shell_polygon(bowl)
        r, z = poly[:, 0], poly[:, 1]
        cross = r * np.roll(z, -1) - np.roll(r, -1) * z
        area = 0.5 * cross.sum()
        assert area > 0  # counter-clockwise
        centroid_r = ((r + np.roll(r, -1)) * cross).sum() / (6 * area)
        verts, faces = geometry.revolve(poly, 192)
        tri = verts[faces]
        volume = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6
        # outward faces; chords of 192 azimuths lose (1 - sin(x)/x) ~ 4.5e-5 of the volume
        assert volume == pytest.approx(2 * math.pi * centroid_r * area, rel=2e-4)
        top = max(b.pose.pos[2] + b.half_extents[2] for b in geometry.handle_boxes(bowl))
        assert top == pytest.approx({"S": 0.209, "M": 0.210, "L": 0.212}[bowl.name], abs=1.5e-3)
