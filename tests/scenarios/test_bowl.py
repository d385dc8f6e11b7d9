"""The bowl and tori scenarios: exact geometry, stored frames, references, short BIT* runs."""

import math

import numpy as np
import pytest

from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.geometry import Capsule, Cylinder, Pose, Sphere, aabb
from sfx.scenarios import frames_of, load_scene
from sfx.scenarios.bowl import (
    BowlScenario,
    bowl_profile,
    bowl_shapes,
    check,
    flange_shapes,
    make_frame,
    mass_properties,
)
from sfx.scenarios.tori import ToriScenario, cut_torus_shapes, torus_mass
from sfx.world import CollisionWorld

BOWL = BowlScenario()
TORI = ToriScenario()
PROBE = 0.001  # radius of the probe sphere, m


# ----------------------------------------------------------------------------- exact numpy


def _seg_dist(p, a, b):
    """Distances (N, M) of points p (N, 3) to segments a-b (M, 3)."""
    d = b - a
    t = np.einsum("nmk,mk->nm", p[:, None] - a, d) / np.einsum("mk,mk->m", d, d)
    c = a + np.clip(t, 0, 1)[..., None] * d
    return np.linalg.norm(p[:, None] - c, axis=2)


def _cyl_dist(p, cyl):
    """Signed distance of points p to a z-aligned solid cylinder (these all are)."""
    assert np.allclose(cyl.pose.quat, (0, 0, 0, 1))
    q = p - np.asarray(cyl.pose.pos)
    dr = np.hypot(q[:, 0], q[:, 1]) - cyl.radius
    dz = np.abs(q[:, 2]) - 0.5 * cyl.length
    out = np.hypot(np.maximum(dr, 0), np.maximum(dz, 0))
    return np.where((dr < 0) & (dz < 0), np.maximum(dr, dz), out)


class Exact:
    """Exact distances of points to primitive shapes (capsules, z-aligned cylinders)."""

    def __init__(self, shapes):
        self.shapes = shapes
        self.caps = [k for k, s in enumerate(shapes) if isinstance(s, Capsule)]
        self.cyls = [k for k, s in enumerate(shapes) if isinstance(s, Cylinder)]
        assert len(self.caps) + len(self.cyls) == len(shapes)
        ends = np.array([shapes[k].endpoints() for k in self.caps]).reshape(-1, 2, 3)
        self.a, self.b = ends[:, 0], ends[:, 1]
        self.r = np.array([shapes[k].radius for k in self.caps])
        self.lo = np.minimum(self.a, self.b) - self.r[:, None]
        self.hi = np.maximum(self.a, self.b) + self.r[:, None]

    def __call__(self, p, block=500, near=0.01):
        """Distance (N, S) of points to each shape's surface (negative inside); capsules
        farther than ``near`` from a block of points get +inf."""
        if len(p) > block:
            return np.vstack([self(p[i:i + block]) for i in range(0, len(p), block)])
        out = np.full((len(p), len(self.shapes)), np.inf)
        if self.caps:
            sel = np.all((self.lo < p.max(0) + near) & (self.hi > p.min(0) - near), axis=1)
            idx = np.asarray(self.caps)[sel]
            out[:, idx] = _seg_dist(p, self.a[sel], self.b[sel]) - self.r[sel]
        for k in self.cyls:
            out[:, k] = _cyl_dist(p, self.shapes[k])
        return out


def _candidates(s):
    """Probe centres just inside PROBE of shape s, around it."""
    if isinstance(s, Capsule):
        a, b = s.endpoints()
        axis = (b - a) / np.linalg.norm(b - a)
        u = np.cross(axis, (0.0, 0.0, 1.0) if abs(axis[2]) < 0.9 else (1.0, 0.0, 0.0))
        u /= np.linalg.norm(u)
        v = np.cross(axis, u)
        g = np.linspace(0, 2 * np.pi, 37)[:-1, None]
        return 0.5 * (a + b) + (s.radius + PROBE - 3e-4) * (np.cos(g) * u + np.sin(g) * v)
    c, h, r = np.asarray(s.pose.pos), 0.5 * s.length, s.radius
    faces = [((0, 0, h), (0, 0, 1)), ((0, 0, -h), (0, 0, -1)), ((r, 0, 0), (1, 0, 0)),
             ((-r, 0, 0), (-1, 0, 0)), ((0.5 * r, 0, h), (0, 0, 1)), ((0.5 * r, 0, -h), (0, 0, -1))]
    return np.array([c + np.asarray(q) + (PROBE - 3e-4) * np.asarray(d, float) for q, d in faces])


def unique_probes(shapes):
    """For every shape, a probe centre within PROBE of it and farther from all others."""
    centres, exact = [], Exact(shapes)
    for k, s in enumerate(shapes):
        cand = _candidates(s)
        dist = exact(cand)
        others = np.delete(dist, k, axis=1).min(1)
        ok = np.flatnonzero((dist[:, k] < PROBE - 1e-4) & (others > PROBE + 1e-4))
        assert len(ok), f"no probe isolates shape {k} ({s})"
        centres.append(cand[ok[0]])
    return np.array(centres)


@pytest.mark.parametrize("size", ["S", "L"])
def test_bowl_collision_matches_exact_sphere_distance(size):
    shapes = bowl_shapes(BOWL, size)
    flange = flange_shapes(BOWL)
    assert len(shapes) > 16  # chunked compounds: every chunk must count
    rng = np.random.default_rng(1)
    with CollisionWorld() as bowl_only, CollisionWorld() as flange_only:
        bowl_only.add_obstacle(shapes, name="bowl")
        flange_only.add_obstacle(flange, name="flange")
        for world, group in ((bowl_only, shapes), (flange_only, flange)):
            probe = world.rigid_checker([Sphere(PROBE)])
            # one probe per shape that only that shape explains: a dropped shape fails here
            centres = unique_probes(group)
            poses = np.c_[centres, np.tile([0, 0, 0, 1.0], (len(centres), 1))]
            assert probe.in_collision(poses).all()
        # random probes anywhere around the bowl and flange agree with the exact test
        probe = bowl_only.rigid_checker([Sphere(PROBE)])
        hi = BOWL.rim_radii[BOWL.bowls.index(size)] + 0.01
        p = np.c_[rng.uniform(-hi, hi, (4000, 2)), rng.uniform(-0.01, 0.08, 4000)]
        d = Exact(shapes)(p).min(1)
        keep = np.abs(d - PROBE) > 1e-6
        got = probe.in_collision(np.c_[p, np.tile([0, 0, 0, 1.0], (len(p), 1))])
        assert 0.1 < np.mean(d < PROBE) < 0.9
        assert np.array_equal(got[keep], (d < PROBE)[keep])


@pytest.mark.parametrize("size", ["S", "M", "L"])
def test_bowl_wall_is_closed(size):
    # every point of the ideal surface (elliptic profile x all angles, and the floor) lies
    # at least 1.2 mm deep inside the union of the tubes and the floor disc: no gaps
    cfg = BOWL
    i = cfg.bowls.index(size)
    t, rb = cfg.wall_radius, cfg.floor_radius
    z0, z1, rr = cfg.floor_thickness - t, cfg.rim_heights[i] - t, cfg.rim_radii[i]
    th = np.linspace(0, 0.5 * np.pi, 300)
    prof = np.c_[rb + (rr - rb) * np.sin(th), z1 - (z1 - z0) * np.cos(th)]
    prof = np.r_[np.c_[np.linspace(0, rb, 50), np.full(50, z0)], prof]
    ang = np.linspace(0, 2 * np.pi, 241)[:-1]
    r, z, c = prof[:, 0, None], prof[:, 1, None], ang[None]
    pts = np.stack(np.broadcast_arrays(r * np.cos(c), r * np.sin(c), z), -1).reshape(-1, 3)
    d = Exact(bowl_shapes(cfg, size))(pts).min(1)
    assert d.max() < -1.2e-3
    # the profile: rim ring's crest at rim_height on the rim radius, spacing < 2 t
    ring = bowl_profile(cfg, size)
    assert ring[-1] + (0, t) == pytest.approx((rr, cfg.rim_heights[i]))
    assert np.linalg.norm(np.diff(ring, axis=0), axis=1).max() < cfg.ring_spacing


def test_cut_torus_centre_of_mass_and_mass():
    r, a = TORI.torus_radius, TORI.tube_radius
    for cut in TORI.cuts_deg:
        com, _ = mass_properties(cut_torus_shapes(r, a, cut, TORI.n_segments), 1.0)
        phi = 2 * math.pi - math.radians(cut)
        sector = (r + a * a / (4 * r)) * math.sin(phi / 2) / (phi / 2)
        assert com[1:] == pytest.approx((0, 0), abs=2e-4)
        assert com[0] == pytest.approx(-sector, abs=5e-4)
    assert torus_mass(TORI, 45) == pytest.approx(0.038)
    assert torus_mass(TORI, 120) == pytest.approx(0.029, abs=1e-4)


@pytest.mark.parametrize(("cfg", "n"), [(BOWL, 12), (TORI, 4)])
def test_every_frame_loads_with_a_valid_start(cfg, n):
    fs = frames_of(cfg)
    assert len(fs) == n
    for f in fs.frames:
        assert f.params["settled"] == 1.0
        assert 0 <= f.params["lift"] < 2e-3
        with load_scene(cfg, f.label) as scene:
            p = scene.problem
            assert p.valid(p.start[None])[0]
            assert scene.unit == "dm"
            assert scene.energy_scale == pytest.approx(p.model.mass * cfg.g / 10)
            # resting near the floor, below the rim
            assert cfg.floor_thickness < p.start[2] < scene.info["rim_height"] + 0.01
    if cfg is BOWL:
        assert fs.labels[0] == "S/tennis_ball"
        assert fs.labels[-1] == "L/banana"
    else:
        assert fs.labels == ["cut45", "cut60", "cut90", "cut120"]


def test_frames_regenerate_deterministically():
    fs = frames_of(BOWL)
    i = fs.index_of("M/banana")
    again = make_frame(BOWL, "M", "banana", i)
    np.testing.assert_allclose(again.object, fs[i].object, rtol=0, atol=1e-9)
    assert again.params["lift"] == pytest.approx(fs[i].params["lift"], abs=1e-9)


def test_ball_reference_and_bitstar():
    with load_scene(BOWL, "S/tennis_ball") as scene:
        p = scene.problem
        mg = p.model.mass * BOWL.g
        # the ball rests on the floor; the reference lifts it over the rim's crest
        assert p.start[2] == pytest.approx(BOWL.floor_thickness + BOWL.ball_radius, abs=1e-4)
        assert scene.reference == pytest.approx(mg * (0.038 + 0.031 - p.start[2]))
        # the certified straight lift over the crest (0.1 mm above it) attains it
        assert scene.info["pure_lift"] == pytest.approx(scene.reference + mg * 1e-4, abs=mg * 1e-6)
        # BIT*, seed 0, a deterministic 1000 iterations (about 5 s; 10 s at most)
        budget = Budget(time_s=10.0, iterations=1000)
        r = estimate("optimal", p, planner="bitstar", budget=budget, seed=0)
        assert r.certified
        assert r.escape_energy >= scene.reference - mg * 1e-4
        assert r.escape_energy <= 1.10 * scene.reference  # 1.07 at 1000 iterations


def test_torus_bitstar_finite_certified():
    with load_scene(TORI, "cut120") as scene:
        p = scene.problem
        mg = p.model.mass * TORI.g
        budget = Budget(time_s=10.0, iterations=250)
        r = estimate("optimal", p, planner="bitstar", budget=budget, seed=0)
        assert r.certified
        assert math.isfinite(r.escape_energy)
        assert 0.0 < r.escape_energy < mg * (p.high[2] - p.start[2])
        # the certified pure lift: the lowest point 0.1 mm over the rim's crest
        low = aabb(list(p.model.shapes), Pose.from_array(p.start))[0][2]
        assert scene.info["pure_lift"] == pytest.approx(mg * (0.038 + 1e-4 - low), rel=1e-6)


def test_invalid_config_names_the_field():
    with pytest.raises(InvalidConfig, match="scenario.ring_spacing"):
        frames_of(BowlScenario(ring_spacing=0.02), frames_dir="/nonexistent/never-written")
    with pytest.raises(InvalidConfig, match="scenario.bowl "):
        load_scene(ToriScenario(bowl="XL"), "cut45")
    with pytest.raises(InvalidConfig, match="scenario.objects"):
        check(BowlScenario(objects=["pear"]))


def test_hydra_composes_both():
    from sfx.config import compose

    cfg = compose(["scenario=bowl", "frame=S/tennis_ball"])
    assert isinstance(cfg.scenario, BowlScenario)
    assert cfg.scenario.rim_heights[0] == 0.038
    cfg = compose(["scenario=tori", "scenario.cuts_deg=[45,90]"])
    assert isinstance(cfg.scenario, ToriScenario)
    assert cfg.scenario.cuts_deg == [45.0, 90.0]
