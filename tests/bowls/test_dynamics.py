"""The simulation of the experiment: the movable bowl's convex pieces (sfx.bowls.shell,
sfx.bowls.hulls), the objects for dynamics (sfx.bowls.sim), settling (sfx.bowls.settle)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from sfx.bowls import facts
from sfx.bowls import hulls as H
from sfx.bowls import settle as T
from sfx.bowls import shell as B
from sfx.bowls import sim as D
from sfx.bowls.geometry import shell_polygon
from sfx.bowls.objects import make_object
from sfx.collision.sdf import contains_points, piece_rows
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
    secs = B.shell_sections(bowl, 0.0)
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
    secs = B.shell_sections(bowl, tol)
    assert len(secs) < len(B.shell_sections(bowl, 0.0))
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
    vol, com, second = H.mass_properties([left, right])
    assert vol == pytest.approx(6.0)
    np.testing.assert_allclose(com, [5.5, 6.0, 6.5])
    np.testing.assert_allclose(second, np.diag([1, 4, 9]) * 6.0 / 12.0, atol=1e-12)


def _inside_sim(shapes, pts):
    """Membership of points in the union of sim shapes (capsules, cylinders, spheres and
    convex meshes), numpy."""
    from sfx.geometry import Capsule, Cylinder, Mesh, Sphere, quat_rotate

    hit = np.zeros(len(pts), bool)
    for s in shapes:
        q = s.pose.quat
        p = quat_rotate((-q[0], -q[1], -q[2], q[3]), pts - np.asarray(s.pose.pos))
        if isinstance(s, Sphere):
            hit |= np.einsum("ij,ij->i", p, p) <= s.radius ** 2
        elif isinstance(s, Capsule):
            c = p.copy()
            c[:, 2] -= np.clip(p[:, 2], -0.5 * s.length, 0.5 * s.length)
            hit |= np.einsum("ij,ij->i", c, c) <= s.radius ** 2
        elif isinstance(s, Cylinder):
            hit |= (np.abs(p[:, 2]) <= 0.5 * s.length) & (p[:, 0] ** 2 + p[:, 1] ** 2 <= s.radius ** 2)
        elif isinstance(s, Mesh):
            eq = ConvexHull(s.vertices).equations
            hit |= np.all(p @ eq[:, :3].T + eq[:, 3] <= 0.0, axis=1)
    return hit


@pytest.mark.parametrize(("name", "band"), [("banana", 0.3e-3), ("torus_45", 1.4e-3),
                                            ("torus_120", 1.4e-3)])
def test_sim_shapes_stay_near_the_exact_solid(name, band):
    """The dynamics' shapes (one object definition: make_object's sim_shapes) differ from
    the planning model's exact pieces only within ``band`` (m) of the exact surface: every
    point where they disagree has exact points of both kinds within ``band`` (probed along
    64 directions; measured 0.2 mm for the banana, 0.9-1.2 mm for the tori, whose capsule
    chain joins the cut-face cylinders 1.3 mm outside the centre circle)."""
    o = make_object(name)
    rows = piece_rows(o.pieces)
    rng = np.random.default_rng(1)
    pts = rng.uniform(-o.radius, o.radius, size=(60_000, 3))
    exact = contains_points(pts, rows)
    sim = _inside_sim(o.sim_shapes, pts)
    assert exact.sum() > 1000
    bad = pts[exact != sim]
    assert len(bad) < 0.05 * exact.sum()
    k = np.arange(64) + 0.5
    z = 1.0 - 2.0 * k / 64
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    dirs = np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z], 1)
    for p in bad:
        probe = p + band * dirs
        near = contains_points(np.ascontiguousarray(probe), rows)
        assert near.any(), p
        assert not near.all(), p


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
    # tip to tip along body y (hull corners straddle the tip balls by <= 1.4 % of 2 mm)
    assert ext[1] == pytest.approx(f.objects["banana"].dims["length"], abs=1e-4)
    assert ext[2] == pytest.approx(f.objects["banana"].dims["thickness"], rel=0.015)
    # centre of curvature on body +x: the middle of the arc bulges toward -x
    mid = pts[np.abs(pts[:, 1]) < 0.005]
    assert mid[:, 0].min() < pts[np.abs(pts[:, 1]) > 0.05][:, 0].min()
    with pytest.raises(UnknownName, match="valid objects"):
        D.object_model("teapot")


def test_hull_margin_is_pybullets():
    """pybullet inflates OBJ hulls by HULL_MARGIN: the reason the pieces are eroded."""
    cube = np.array([[x, y, z] for x in (-0.05, 0.05) for y in (-0.05, 0.05) for z in (-0.01, 0.0)])
    with D.StaticBowl("S", FAST) as w:
        path = H.write_obj([cube], w.dir / "cube.obj")
        col = w.client.createCollisionShape(D.pb.GEOM_MESH, fileName=str(path))
        body = w.client.createMultiBody(0, col, basePosition=[1.0, 0.0, 0.0])
        w.add_object(D.SimObject("probe", (Sphere(0.01),), 0.01, 1e-6 * np.eye(3)),
                     np.array([1.0, 0.0, 0.02, 0, 0, 0, 1.0]))
        assert w.min_distance(body) == pytest.approx(0.01 - H.HULL_MARGIN, abs=1e-9)


@pytest.fixture(scope="module")
def bowl_s():
    with D.StaticBowl("S", FAST) as w:
        w.add_object(D.SimObject("probe", (Sphere(1e-4),), 1e-4, 1e-12 * np.eye(3)),
                     np.array([0.0, 0.0, 0.3, 0, 0, 0, 1.0]))
        yield w


def test_every_piece_counts_and_surface_is_exact(bowl_s):
    """A tiny sphere at the middle of each piece's inner face (and at its seam) touches
    the bowl, within the stated deviation: every one of the pieces is there, and the
    eroded hulls with their margin put the surface where the profile is."""
    w = bowl_s
    n = FAST.n_azimuth
    dev = B.shell_deviation("S", n, FAST.profile_tol)
    inner = facts.load().bowls["S"].inner
    worst = 0.0
    count = 0
    for sec in B.shell_sections("S", FAST.profile_tol):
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
    probe = D.SimObject("small", (Sphere(0.005),), 0.005, 5e-8 * np.eye(3))
    with D.StaticBowl("S", FAST) as w:
        w.add_object(probe, np.array([0.0, 0.017, floor + 0.01, 0, 0, 0, 1.0]))
        _, rested = w.step_until_rest()
        assert rested
        assert w.object_pose()[2] == pytest.approx(floor + 0.005, abs=5e-5)


def test_dropped_objects_stay_in_the_bowl():
    """Balls dropped at 16 places onto the floor and the wall of bowl S all come to
    rest inside it (no piece is missing), and at the bottom of the bowl."""
    probe = D.SimObject("small", (Sphere(0.01),), 0.02, 0.4 * 0.02 * 1e-4 * np.eye(3))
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
    rest, _ = T.settle("tennis_ball", "S", None, FAST)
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
    rest, rec = T.settle("tennis_ball", "S", None, FAST)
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
        T.settle("tennis_ball", "XL", None, FAST)
    with pytest.raises(UnknownName, match="valid objects"):
        T.settle("teapot", "S", None, FAST)
    with pytest.raises(UnknownName, match="torus_45"):
        T.settle("torus_45", "L", None, FAST)  # the tori were only in bowl S


@pytest.mark.slow
def test_settled_frames_of_all_points():
    """Every start pose settles within the time cap, near where it started."""
    frames = T.settle_all(FAST)
    assert set(frames) == D.NAMES
    for (obj, bowl), (rest, rec) in frames.items():
        assert rec.settled, (obj, bowl)
        assert rec.moved < 0.005, (obj, bowl)
        assert np.linalg.norm(rest[3:]) == pytest.approx(1.0)
        if obj.startswith("torus"):  # the plate stays through the hole
            o = make_object(obj)
            az = math.radians(o.dims["gap_azimuth_deg"])
            offset = o.dims["centroid_offset"] * np.array([math.cos(az), math.sin(az), 0.0])
            centre = rest[:3] + Rotation.from_quat(rest[3:]).apply(offset)
            assert math.hypot(centre[0], centre[1]) < 0.002
