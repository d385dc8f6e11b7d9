"""sfx.bowls.dynamics: the movable bowl's convex pieces, the objects, settling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from sfx.bowls import dynamics as D
from sfx.bowls import facts
from sfx.bowls.geometry import shell_polygon
from sfx.errors import InvalidConfig, StartInCollision, UnknownName
from sfx.geometry import Sphere

FAST = D.SimConfig(n_azimuth=32, profile_tol=1e-4)


def _area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _convex_ccw(p: np.ndarray) -> bool:
    e = np.roll(p, -1, axis=0) - p
    cross = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
    return bool(np.all(cross > -1e-15))


@pytest.mark.parametrize("bowl", ["S", "M", "L"])
def test_sections_tile_the_shell(bowl):
    poly = shell_polygon(facts.load().bowls[bowl])
    secs = D.shell_sections(bowl, 0.0)
    assert all(_convex_ccw(s) and _area(s) > 0 for s in secs)
    total = sum(_area(s) for s in secs)
    # S and L: exact; M's measured outer profile has a concave kink below the lip, which
    # the hull of the lip's section fills (outside the shell, <= 0.6 mm thick)
    tol = 1e-12 if bowl != "M" else 2e-6
    assert total == pytest.approx(_area(poly), abs=tol)
    assert total >= _area(poly) - 1e-12


@pytest.mark.parametrize("bowl", ["S", "M", "L"])
def test_merged_sections_stay_within_tolerance(bowl):
    """Every inner-profile point lies in the merged sections' union, within profile_tol
    of its boundary, and merging really reduces the count."""
    tol = 1e-4
    secs = D.shell_sections(bowl, tol)
    assert len(secs) < len(D.shell_sections(bowl, 0.0))
    b = facts.load().bowls[bowl]
    hulls = [ConvexHull(s) for s in secs]
    for r, z in b.inner:
        depth = max(float(np.min(-(h.equations[:, :2] @ (r, z) + h.equations[:, 2])))
                    for h in hulls)
        assert -1e-12 <= depth <= tol + 1e-12


def test_mass_properties_exact_for_tiled_boxes():
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 2) for z in (0, 3)], float) + 5
    left, right = cube.copy(), cube.copy()
    left[left[:, 0] > 5, 0] = 5.25
    right[right[:, 0] < 6, 0] = 5.25
    vol, com, second = D.mass_properties([left, right])
    assert vol == pytest.approx(6.0)
    np.testing.assert_allclose(com, [5.5, 6.0, 6.5])
    np.testing.assert_allclose(second, np.diag([1, 4, 9]) * 6.0 / 12.0, atol=1e-12)


@pytest.mark.parametrize("name", facts.TORI)
def test_cut_torus_mass_matches_tiling_and_facts(name):
    t = facts.load().tori[name]
    args = (t.centre_radius, t.tube_radius, t.cut_deg, t.gap_azimuth_deg)
    vol, com, second = D.cut_torus_mass(*args)
    v2, c2, s2 = D.mass_properties(D.torus_pieces(*args, n_pieces=96, n_ring=48))
    assert v2 == pytest.approx(vol, rel=5e-3)  # inscribed polygons lose 0.34 %
    np.testing.assert_allclose(c2, com, atol=5e-6)
    np.testing.assert_allclose(s2, second, atol=6e-3 * np.abs(second).max())
    # the centroid lies on the side away from the gap, as far as the facts measured
    assert np.linalg.norm(com) == pytest.approx(t.origin_offset, abs=3e-4)
    gap = math.radians(t.gap_azimuth_deg)
    assert np.dot(com[:2], [math.cos(gap), math.sin(gap)]) < -0.99 * np.linalg.norm(com)


def test_object_models():
    f = facts.load()
    for name in (*facts.OBJECTS, *facts.TORI):
        m = D.object_model(name)
        mass = f.tori[name].mass if name in f.tori else f.objects[name].mass
        assert m.mass == mass
        assert len(m.shapes) <= 16
        assert np.all(np.linalg.eigvalsh(m.inertia) > 0)
        moments, rot = m.principal()
        np.testing.assert_allclose(rot.as_matrix() @ np.diag(moments) @ rot.as_matrix().T,
                                   m.inertia, atol=1e-12)
    r = f.objects["tennis_ball"].dims["radius"]
    np.testing.assert_allclose(D.object_model("tennis_ball").inertia, 0.4 * 0.058 * r * r * np.eye(3))
    banana = D.object_model("banana")
    pts = np.vstack([s.vertices for s in banana.shapes])
    ext = pts.max(0) - pts.min(0)
    # tip to tip along body y; the pieces are eroded by the 1 mm hull margin
    assert ext[1] + 2 * D.HULL_MARGIN == pytest.approx(f.objects["banana"].dims["length"], abs=1e-3)
    assert ext[2] + 2 * D.HULL_MARGIN == pytest.approx(f.objects["banana"].dims["thickness"], abs=1e-4)
    # centre of curvature on body +x: the middle of the arc bulges toward -x
    mid = pts[np.abs(pts[:, 1]) < 0.005]
    assert mid[:, 0].min() < pts[np.abs(pts[:, 1]) > 0.05][:, 0].min()
    with pytest.raises(UnknownName, match="valid objects"):
        D.object_model("teapot")


def test_hull_margin_is_pybullets():
    """pybullet inflates OBJ hulls by HULL_MARGIN: the reason the pieces are eroded."""
    cube = np.array([[x, y, z] for x in (-0.05, 0.05) for y in (-0.05, 0.05) for z in (-0.01, 0.0)])
    with D.StaticBowl("S", FAST) as w:
        path = D.write_obj([cube], w.dir / "cube.obj")
        col = w.client.createCollisionShape(D.pb.GEOM_MESH, fileName=str(path))
        body = w.client.createMultiBody(0, col, basePosition=[1.0, 0.0, 0.0])
        w.add_object(D.ObjectModel("probe", (Sphere(0.01),), 0.01, 1e-6 * np.eye(3)),
                     np.array([1.0, 0.0, 0.02, 0, 0, 0, 1.0]))
        assert w.min_distance(body) == pytest.approx(0.01 - D.HULL_MARGIN, abs=1e-9)


@pytest.fixture(scope="module")
def bowl_s():
    with D.StaticBowl("S", FAST) as w:
        w.add_object(D.ObjectModel("probe", (Sphere(1e-4),), 1e-4, 1e-12 * np.eye(3)),
                     np.array([0.0, 0.0, 0.3, 0, 0, 0, 1.0]))
        yield w


def test_every_piece_counts_and_surface_is_exact(bowl_s):
    """A tiny sphere at the middle of each piece's inner face (and at its seam) touches
    the bowl, within the stated deviation: every one of the pieces is there, and the
    eroded hulls with their margin put the surface where the profile is."""
    w = bowl_s
    n = FAST.n_azimuth
    dev = D.shell_deviation("S", n, FAST.profile_tol)
    inner = facts.load().bowls["S"].inner
    worst = 0.0
    count = 0
    for sec in D.shell_sections("S", FAST.profile_tol):
        # the inner profile points of this section, away from the axis and the plate
        eq = ConvexHull(sec).equations
        rz = [p for p in inner if p[0] > 0.012 and np.max(eq[:, :2] @ p + eq[:, 2]) < 1e-9]
        for r, z in rz[:2]:
            for j in range(n):
                for phi in ((j + 0.5) * 2 * math.pi / n, j * 2 * math.pi / n):
                    w.set_object_pose(np.array([r * math.cos(phi), r * math.sin(phi), z,
                                                0, 0, 0, 1.0]))
                    d = w.min_distance(w.bowl) + 1e-4
                    worst = max(worst, abs(d))
                    count += 1
    assert count > 10 * n
    assert worst <= dev + 2e-5
    assert dev < 3.5e-4
    # the crest is rounded off by the margin's radius
    cr, cz = facts.load().bowls["S"].crest
    w.set_object_pose(np.array([cr, 0.0, cz, 0, 0, 0, 1.0]))
    assert 0.0 < w.min_distance(w.bowl) + 1e-4 < 0.35e-3


def test_ball_rests_on_the_floor_at_its_radius():
    floor = facts.load().bowls["S"].inner[0, 1]
    probe = D.ObjectModel("small", (Sphere(0.005),), 0.005, 5e-8 * np.eye(3))
    with D.StaticBowl("S", FAST) as w:
        w.add_object(probe, np.array([0.0, 0.017, floor + 0.01, 0, 0, 0, 1.0]))
        _, rested = w.step_until_rest()
        assert rested
        assert w.object_pose()[2] == pytest.approx(floor + 0.005, abs=5e-5)


def test_dropped_objects_stay_in_the_bowl():
    """Balls dropped at 16 places onto the floor and the wall of bowl S all come to
    rest inside it (no piece is missing), and at the bottom of the bowl."""
    probe = D.ObjectModel("small", (Sphere(0.01),), 0.02, 0.4 * 0.02 * 1e-4 * np.eye(3))
    crest = facts.load().bowls["S"].crest
    with D.StaticBowl("S", FAST) as w:
        w.add_object(probe, np.array([0.0, 0.03, 0.05, 0, 0, 0, 1.0]))
        for k in range(16):
            phi, r = 2 * math.pi * k / 16 + 0.1, (0.022, 0.055)[k % 2]
            w.set_object_pose(np.array([r * math.cos(phi), r * math.sin(phi), 0.045, 0, 0, 0, 1.0]))
            _, rested = w.step_until_rest()
            p = w.object_pose()[:3]
            assert rested
            assert math.hypot(p[0], p[1]) < crest[0] - 0.01
            assert 0.0 < p[2] < 0.02


def test_ball_at_the_rim_falls_out_when_tilted():
    """Gravity tilted by 80 degrees toward +x (the bowl tilted the other way): the tennis
    ball resting against the post rolls over the rim and leaves the bowl; at 10 degrees
    it stays."""
    crest = facts.load().bowls["S"].crest
    rest, _ = D.settle("tennis_ball", "S", None, FAST)
    for tilt, leaves in ((10.0, False), (80.0, True)):
        with D.StaticBowl("S", FAST) as w:
            a = math.radians(tilt)
            w.client.setGravity(9.81 * math.sin(a), 0.0, -9.81 * math.cos(a))
            w.add_object(D.object_model("tennis_ball"), rest)
            for _ in range(int(1.5 / FAST.time_step)):
                w.client.stepSimulation()
            p = w.object_pose()[:3]
            assert (math.hypot(p[0], p[1]) > crest[0]) == leaves


def test_settle_ball_touches_post_and_wall():
    rest, rec = D.settle("tennis_ball", "S", None, FAST)
    assert rec.settled
    assert rec.time_s < 2.0
    r = facts.load().objects["tennis_ball"].dims["radius"]
    # against the post's x face (x = 0.005) and lower than the floating start pose
    assert rest[0] == pytest.approx(0.005 + r, abs=2e-4)
    assert rest[2] < facts.load().poses[("tennis_ball", "S")].xyz[2] - 0.003
    with D.StaticBowl("S", FAST) as w:
        w.add_object(D.object_model("tennis_ball"), rest)
        pts = w.client.getClosestPoints(w.object, w.bowl, 2e-4)
        on_b = np.array([p[6] for p in pts])
        assert np.any(np.abs(on_b[:, 0] - 0.005) < 2e-4)  # the post's face
        assert np.any(np.hypot(on_b[:, 0], on_b[:, 1]) > 0.05)  # the wall
    assert rec.moved == pytest.approx(np.linalg.norm(rest[:3] - rec.start[:3]))


def test_free_lifts_penetrating_start_and_refuses_deep_ones():
    model = D.object_model("tennis_ball")
    floor = facts.load().bowls["S"].inner[0, 1]
    r = facts.load().objects["tennis_ball"].dims["radius"]
    with D.StaticBowl("S", FAST) as w:
        sunk = np.array([0.005 + r + 1e-3, 0.0, 0.0, 0, 0, 0, 1.0])
        w.add_object(model, sunk)
        # on the wall, 1 mm too low: freed by a lift of about the penetration
        sunk[2] = 0.0444 - 0.001
        move = w.free(w.bowl, sunk, np.array([0.0, 0.0, 1.0]), "the probe")
        assert 0.0 < move[2] < 0.004
        assert w.min_distance(w.bowl) >= 0.0
        deep = np.array([0.0, 0.0, floor + r, 0, 0, 0, 1.0])  # through the post
        with pytest.raises(StartInCollision, match="the probe"):
            w.free(w.bowl, deep, np.array([0.0, 0.0, 1.0]), "the probe")


@pytest.mark.parametrize(("field", "value"), [
    ("time_step", -0.01), ("time_step", 0.5), ("friction", -0.1), ("restitution", 1.5),
    ("n_azimuth", 4), ("solver_iterations", 0), ("settle_max_s", 0.0), ("profile_tol", -1.0)])
def test_sim_config_names_bad_fields(field, value):
    with pytest.raises(InvalidConfig, match=f"sim.{field}"):
        D.SimConfig(**{field: value})


def test_unknown_names():
    with pytest.raises(UnknownName, match="valid bowls are: L, M, S"):
        D.settle("tennis_ball", "XL", None, FAST)
    with pytest.raises(UnknownName, match="valid objects"):
        D.settle("teapot", "S", None, FAST)
    with pytest.raises(UnknownName, match="torus_45"):
        D.settle("torus_45", "L", None, FAST)  # the tori were only in bowl S


@pytest.mark.slow
def test_settled_frames_of_all_points():
    """Every start pose settles within the time cap, near where it started."""
    frames = D.settle_all(FAST)
    assert set(frames) == D.NAMES
    for (obj, bowl), (rest, rec) in frames.items():
        assert rec.settled, (obj, bowl)
        assert rec.moved < 0.005, (obj, bowl)
        assert np.linalg.norm(rest[3:]) == pytest.approx(1.0)
        if obj.startswith("torus"):  # the plate stays through the hole
            t = facts.load().tori[obj]
            centre = rest[:3] + Rotation.from_quat(rest[3:]).apply(
                -D.cut_torus_mass(t.centre_radius, t.tube_radius, t.cut_deg,
                                  t.gap_azimuth_deg)[1])
            assert math.hypot(centre[0], centre[1]) < 0.002
