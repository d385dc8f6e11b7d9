"""The physical experiment's objects and start poses: mass properties against closed forms,
the banana's extents, the authors' poses, freed starts and the ball's exact escape."""

import dataclasses
import math

import numpy as np
import pytest

from sfx.bowls import facts
from sfx.bowls.geometry import escape_problem, free_start
from sfx.bowls.objects import (
    OBJECT_NAMES,
    banana_pieces,
    integrate,
    make_object,
    torus_sector_properties,
)
from sfx.collision.sdf import Ball, SolidCylinder, TorusSector, least_lift
from sfx.errors import InvalidConfig, UnknownName
from sfx.estimators import Budget, estimate
from sfx.geometry import aabb

STEP = 0.4e-3  # integration grid (m)


def _box_of(pieces):
    """Exact box of the tapered segments' union (the banana's pieces)."""
    lo = np.min([np.minimum(np.subtract(p.a, p.ra), np.subtract(p.b, p.rb)) for p in pieces], 0)
    hi = np.max([np.maximum(np.add(p.a, p.ra), np.add(p.b, p.rb)) for p in pieces], 0)
    return lo, hi


def test_names_and_bad_inputs_name_the_field():
    with pytest.raises(UnknownName, match="torus_120"):
        make_object("pear")
    f = facts.load()
    ball = dataclasses.replace(f.objects["tennis_ball"], dims={"radius": math.inf})
    broken = dataclasses.replace(f, objects={**f.objects, "tennis_ball": ball})
    with pytest.raises(InvalidConfig, match="tennis_ball.radius"):
        make_object("tennis_ball", broken)
    torus = dataclasses.replace(f.tori["torus_45"], cut_deg=float("nan"))
    broken = dataclasses.replace(f, tori={**f.tori, "torus_45": torus})
    with pytest.raises(InvalidConfig, match="torus_45.cut_deg"):
        make_object("torus_45", broken)
    glue = dataclasses.replace(f.objects["glue_stick"], mass=-0.02)
    broken = dataclasses.replace(f, objects={**f.objects, "glue_stick": glue})
    with pytest.raises(InvalidConfig, match="glue_stick.mass"):
        make_object("glue_stick", broken)


@pytest.mark.parametrize("name", OBJECT_NAMES)
def test_objects_carry_the_facts_and_their_centre_of_mass_is_the_origin(name):
    f = facts.load()
    obj = make_object(name)
    mass = f.tori[name].mass if name in f.tori else f.objects[name].mass
    assert obj.mass == mass
    vol, com, second = integrate(obj.pieces, STEP)
    # the grid's own errors: flat faces fall between its planes (up to STEP / 2 of a face)
    assert vol == pytest.approx(obj.volume, rel=1e-2)
    assert np.abs(com).max() < 6e-5  # < 0.06 mm (the cut faces fall between planes)
    # the inertia tensor about the origin from the grid, scaled to the mass
    s = second * obj.mass / vol
    inertia = np.trace(s) * np.eye(3) - s
    assert inertia == pytest.approx(obj.inertia, rel=1e-2, abs=1e-9)
    assert np.all(obj.inertia_diagonal > 0)
    assert 1 <= len(obj.sim_shapes) <= 16
    # the dynamics primitives fill about the same box as the exact pieces
    lo, hi = aabb(list(obj.sim_shapes))
    verts, faces = obj.mesh()
    assert faces.max() < len(verts)
    assert np.linalg.norm(verts, axis=1).max() <= obj.radius + 1e-9
    assert lo == pytest.approx(verts.min(0), abs=2.5e-3)
    assert hi == pytest.approx(verts.max(0), abs=2.5e-3)


def test_closed_forms_of_ball_cylinder_and_torus_sector():
    r = 0.03
    vol, com, second = integrate([Ball((0.0, 0.0, 0.0), r)], STEP)
    assert vol == pytest.approx(4 / 3 * math.pi * r**3, rel=2e-3)
    assert np.diag(second) == pytest.approx([4 / 15 * math.pi * r**5] * 3, rel=3e-3)
    for radius, length in ((0.02685, 0.01996), (0.01293, 0.10614)):  # tape, glue
        vol, com, second = integrate([SolidCylinder(radius, length)], STEP)
        # flat faces fall between the grid's planes: ~STEP / 2 per face
        assert vol == pytest.approx(math.pi * radius**2 * length, rel=1e-2)
        assert second[0, 0] == pytest.approx(vol * radius**2 / 4, rel=1e-2)  # int x^2 dV
        assert second[2, 2] == pytest.approx(vol * length**2 / 12, rel=1e-2)  # int z^2 dV
    f = facts.load()
    for t in f.tori.values():
        big, a = t.centre_radius, t.tube_radius
        alpha = math.radians(360.0 - t.cut_deg)
        gap = math.radians(t.gap_azimuth_deg)
        phi0 = gap + 0.5 * math.radians(t.cut_deg)
        vol, com, second = torus_sector_properties(big, a, phi0, phi0 + alpha)
        # the centroid lies (R + a^2 / 4R) sin(alpha/2) / (alpha/2) from the centre,
        # opposite the gap, as the meshes' origins do (facts' origin_offset)
        d = (big + a * a / (4 * big)) * math.sin(alpha / 2) / (alpha / 2)
        assert np.linalg.norm(com) == pytest.approx(d, rel=1e-12)
        assert com[:2] / np.linalg.norm(com) == pytest.approx(
            [-math.cos(gap), -math.sin(gap)], abs=1e-12)
        assert d == pytest.approx(t.origin_offset, abs=2e-4)
        assert make_object(t.name).dims["centroid_offset"] == pytest.approx(d, rel=1e-12)
        if t.name != "torus_45":  # the grid once (each object's own test integrates it)
            continue
        g_vol, g_com, g_second = integrate([TorusSector(big, a, phi0, phi0 + alpha)], STEP)
        assert g_vol == pytest.approx(vol, rel=3e-3)
        assert g_com == pytest.approx(com, abs=5e-5)
        assert g_second == pytest.approx(second, rel=5e-3, abs=2e-10)


def test_banana_reproduces_length_section_and_bend():
    d = facts.load().objects["banana"].dims
    pieces, info = banana_pieces(d["length"], d["bend_radius"], d["width"], d["thickness"])
    lo, hi = _box_of(pieces)
    size = hi - lo
    assert size[1] == pytest.approx(d["length"], abs=1e-12)  # tip to tip along body y
    assert size[2] == pytest.approx(d["thickness"], abs=1e-12)
    assert size[0] == pytest.approx(0.0470, abs=5e-4)  # facts: 0.054 (see the module)
    mid = len(info["s"]) // 2  # the middle station: width x thickness
    assert 2 * (info["d"][mid] + info["rho"][mid]) == pytest.approx(d["width"])
    assert 2 * info["rho"][mid] == pytest.approx(d["thickness"])
    assert 2 * math.degrees(info["half_angle"]) == pytest.approx(97.9, abs=0.1)
    obj = make_object("banana")
    # centre of curvature on body +x, 80 mm from the centre of mass
    assert obj.dims["centre_of_curvature_x"] == pytest.approx(0.0803, abs=3e-4)
    assert obj.volume == pytest.approx(64.4e-6, rel=2e-3)


def test_start_poses_place_the_objects_as_the_authors_did():
    f = facts.load()
    for t in facts.TORI:  # the torus centre on the bowl axis, the ring level
        obj, pose = make_object(t), f.poses[(t, "S")]
        from scipy.spatial.transform import Rotation

        x = pose.pose7()
        az = math.radians(f.tori[t].gap_azimuth_deg)
        centre = Rotation.from_quat(x[3:]).apply(
            obj.dims["centroid_offset"] * np.array([math.cos(az), math.sin(az), 0.0])) + x[:3]
        assert np.hypot(*centre[:2]) < 6e-4
    banana = make_object("banana")
    for bowl in ("S", "M"):  # the doc: curvature centre at about (-0.029, -0.004, 0.090)
        x = f.poses[("banana", bowl)].pose7()
        from scipy.spatial.transform import Rotation

        c = Rotation.from_quat(x[3:]).apply([banana.dims["centre_of_curvature_x"], 0, 0]) + x[:3]
        assert c[[0, 2]] == pytest.approx([-0.029, 0.090 + (0.001 if bowl == "M" else 0.0)],
                                          abs=1.5e-3)


@pytest.mark.parametrize(("obj", "bowl", "lift"), [
    ("tennis_ball", "S", 0.0), ("tennis_ball", "M", 0.0956e-3), ("tennis_ball", "L", 0.0),
    ("glue_stick", "S", 0.0), ("tape_roll", "L", 0.754e-3), ("torus_45", "S", 0.216e-3)])
def test_free_start_lifts_by_the_least_amount(obj, bowl, lift):
    """The least lift clearing the exact geometry by 10 um (the ball's is exact: a sphere
    against a cone; the others within the test's 1 um tolerance)."""
    s = free_start(obj, bowl)
    assert s.lift == pytest.approx(lift, abs=2e-7 if obj == "tennis_ball" else 3e-6)
    assert s.freed_distance[0] >= (9e-6 if lift > 0 else 0.0)
    if lift > 0:  # least: 1 um lower, the pose would not clear the geometry by 10 um
        assert s.distance[1] < 0
        test = escape_problem(obj, bowl).collision.with_margin(1e-5)
        y = s.pose.copy()
        y[2] -= 1e-6
        assert test.in_collision(y)[0]


@pytest.mark.slow
def test_all_sixteen_start_poses_are_freed():
    f = facts.load()
    for obj, bowl in f.poses:
        s = free_start(obj, bowl)
        assert s.freed_distance[0] > 0, (obj, bowl)
        assert np.linalg.norm(s.shift) < 5e-3, (obj, bowl)
        if s.distance[0] > 1e-5:
            assert s.lift == 0.0


def _scripted_escape(problem, crest, eps=1e-5):
    """The ball around the post to azimuth 90 deg (r 48 mm), up the wall by the least
    lifts (clearance 2 eps), over the crest at crest + radius + eps, out and down."""
    r_c, z_c = crest
    x0 = problem.start
    z0, r0 = x0[2], x0[0]
    radius = problem.model.radius
    wps = [x0.copy()]
    spiral = [(r0 + (0.048 - r0) * k / 60, 0.5 * math.pi * k / 60) for k in range(1, 61)]
    climb = [(0.048 + (r_c - 0.048) * k / 60, 0.5 * math.pi) for k in range(1, 61)]
    for r, th in spiral + climb:
        x = x0.copy()
        x[0], x[1] = r * math.cos(th), r * math.sin(th)
        x[2] = min(z0 + least_lift(problem.collision, x, clearance=2 * eps), z_c + radius + eps)
        wps.append(x)
    top = wps[-1].copy()
    top[2] = z_c + radius + eps
    out = top.copy()
    out[1] = problem.high[1] - 1e-3
    down = out.copy()
    down[2] = problem.low[2] + 1e-3
    return np.array([*wps, top, out, down])


@pytest.mark.parametrize(("bowl", "dm"), [("S", 0.2025), ("M", 0.3668), ("L", 0.4956)])
def test_ball_escapes_exactly_over_the_crest(bowl, dm):
    """The ball's centre must pass over the level crest at crest + radius: e = m g (z_crest
    + R - z_start). A scripted path certifies it (+ 10 um)."""
    f = facts.load()
    p = escape_problem("tennis_ball", bowl)
    mg = p.model.mass * p.model.g
    exact = mg * (f.bowls[bowl].crest[1] + p.model.radius - p.start[2])
    assert exact / mg * 10 == pytest.approx(dm, abs=1e-4)  # e / (m g) in dm
    cert = p.certify(_scripted_escape(p, f.bowls[bowl].crest))
    assert cert.valid, cert.failure
    assert cert.cost == pytest.approx(exact + mg * 1e-5, abs=mg * 2e-7)


@pytest.mark.parametrize("bowl", ["S", pytest.param("M", marks=pytest.mark.slow)])
def test_bitstar_certifies_the_ball_within_one_percent(bowl):
    """BIT* from the seed paths, half of a deterministic iteration budget refining the
    bottleneck (S: 3000 iterations, ~8 s; M: 8000, ~30 s)."""
    f = facts.load()
    p = escape_problem("tennis_ball", bowl)
    mg = p.model.mass * p.model.g
    exact = mg * (f.bowls[bowl].crest[1] + p.model.radius - p.start[2])
    its = {"S": 3000, "M": 8000}[bowl]
    r = estimate("optimal", p, planner="bitstar", budget=Budget(time_s=600, iterations=its),
                 seed=0, seed_path=True, refine=0.5)
    assert r.certified
    assert exact <= r.escape_energy <= 1.01 * exact
