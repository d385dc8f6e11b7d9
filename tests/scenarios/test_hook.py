"""The hook scenario: ring and hook geometry, the 27 swing frames, the reference, BIT*."""

import math

import numpy as np
import pytest

from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.models import random_quaternions
from sfx.planning import PlannerSettings
from sfx.scenarios import frames_of, load_scene
from sfx.scenarios import hook as H

CFG = H.HookScenario()
R, RT, RW = 0.112 - 0.0155, 0.0155, 0.006


# ----------------------------------------------------------------- independent exact geometry


def rotation_matrices(q: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotation matrices of xyzw quaternions (N, 4)."""
    x, y, z, w = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], 1)


def ring_polygon(poses: np.ndarray) -> np.ndarray:
    """Vertices (N, 25, 3) of the documented ring: a 24-gon of radius R about local z."""
    a = 2 * np.pi * np.arange(25) / 24
    local = np.stack([R * np.cos(a), R * np.sin(a), 0 * a], 1)
    return np.einsum("nij,kj->nki", rotation_matrices(poses[:, 3:]), local) + poses[:, None, :3]


def hook_polyline() -> np.ndarray:
    """The documented wire: shank x = 0 from the plate's mid-plane (z = 0.195) down to
    z = 0.04, a half circle (16 chords) about (0.04, 0, 0.04), the tip up to (0.08, 0, 0.1)."""
    th = np.pi + np.pi * np.arange(17) / 16
    bend = np.stack([0.04 + 0.04 * np.cos(th), 0 * th, 0.04 + 0.04 * np.sin(th)], 1)
    return np.vstack([[0, 0, 0.195], bend, [0.08, 0, 0.10]])


def point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    t = np.clip(np.sum((p - a) * d, -1) / np.sum(d * d, -1), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * d), axis=-1)


def segment_segment(p0, p1, q0, q1) -> np.ndarray:
    """Exact distance of segments: the convex quadratic's minimum over the unit square is
    its interior stationary point (if inside) or on an edge (a point-segment distance)."""
    p0, p1, q0, q1 = np.broadcast_arrays(p0, p1, q0, q1)
    u, v, w = p1 - p0, q1 - q0, p0 - q0
    a, b, c = np.sum(u * u, -1), np.sum(u * v, -1), np.sum(v * v, -1)
    d, e = np.sum(u * w, -1), np.sum(v * w, -1)
    den = a * c - b * b
    ok = den > 1e-14 * a * c
    s = np.where(ok, (b * e - c * d) / np.where(ok, den, 1.0), -1.0)
    t = np.where(ok, (a * e - b * d) / np.where(ok, den, 1.0), -1.0)
    inside = ok & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
    diff = p0 + s[..., None] * u - q0 - t[..., None] * v
    interior = np.where(inside, np.linalg.norm(diff, axis=-1), np.inf)
    return np.minimum.reduce([interior, point_segment(p0, q0, q1), point_segment(p1, q0, q1),
                              point_segment(q0, p0, p1), point_segment(q1, p0, p1)])


def pair_gaps(poses: np.ndarray) -> np.ndarray:
    """Gap (N, 24 ring capsules, 18 hook capsules): distance minus the two radii."""
    v, h = ring_polygon(poses), hook_polyline()
    d = segment_segment(v[:, :-1, None], v[:, 1:, None], h[None, None, :-1], h[None, None, 1:])
    return d - RT - RW


# ----------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def frames():
    return frames_of(CFG)


@pytest.fixture(scope="module")
def scene_b(frames):
    scene = H.build(CFG, frames[frames.index_of("B")])
    yield scene
    scene.close()


# ----------------------------------------------------------------- geometry


def test_documented_geometry():
    np.testing.assert_allclose(H.hook_curve(CFG), hook_polyline(), atol=1e-15)
    assert len(H.hook_shapes(CFG)) == 19
    assert len(H.ring_shapes(CFG)) == 24
    np.testing.assert_allclose(H.plate_box(CFG).pose.pos, (0.04, 0, 0.195))


def test_collisions_match_exact_capsule_distances(scene_b):
    """pybullet (the planning model) against exact numpy distances on 3000 random poses;
    every one of the 24 + 18 capsules takes part in some collision."""
    rng = np.random.default_rng(7)
    n = 3000
    poses = np.c_[rng.uniform([-0.1, -0.12, -0.15], [0.2, 0.12, 0.06], (n, 3)),
                  random_quaternions(rng, n)]
    gaps = pair_gaps(poses)
    exact = gaps.min(axis=(1, 2)) < 0
    clear = np.abs(gaps.min(axis=(1, 2))) > 1e-7
    got = scene_b.problem.collision.in_collision(poses)
    assert 0.2 < exact.mean() < 0.8
    np.testing.assert_array_equal(got[clear], exact[clear])
    hit = gaps < 0
    assert hit.any(axis=(0, 2)).all()
    assert hit.any(axis=(0, 1)).all()
    np.testing.assert_allclose(H.clearance(CFG, poses), gaps.min(axis=(1, 2)), atol=1e-12)


def test_plate_collisions(scene_b):
    """A horizontal ring around the shank meets the plate (z 0.19..0.2) iff its tube
    overlaps it in z: 0.1745 < z < 0.2155."""
    z = np.linspace(0.16, 0.23, 71) + 1e-4
    poses = np.c_[np.full(71, 0.04), np.zeros(71), z, np.tile([0, 0, 0, 1.0], (71, 1))]
    assert np.all(pair_gaps(poses).min(axis=(1, 2)) > 0.03)
    got = scene_b.problem.collision.in_collision(poses)
    np.testing.assert_array_equal(got, (z > 0.19 - RT) & (z < 0.20 + RT))


# ----------------------------------------------------------------- frames


@pytest.mark.slow
def test_frames_load_valid_and_labelled(frames):
    assert len(frames) == 27
    assert frames.index_of("B") == 13
    assert frames.index_of("A") < 13 < frames.index_of("C")
    assert sum(bool(lab) for lab in frames.labels) == 3
    x = np.array([f.object for f in frames])
    assert np.all(H.clearance(CFG, x) >= CFG.clearance - 1e-9)
    refs = []
    for f in frames:
        with H.build(CFG, f) as scene:  # EscapeProblem refuses starts in collision/out of bounds
            p = scene.problem
            assert not p.collision.in_collision(p.start[None])[0]
            assert p.in_bounds(p.start)
            assert scene.info["reference_exact"], scene.reference_note
            refs.append(scene.reference)
        assert f.params["time_s"] == pytest.approx(0.05 * f.index)
    refs = np.array(refs)
    assert np.all(np.isfinite(refs))
    assert np.all(refs > 0)
    hanging = refs[3:]  # frames 0-1 fall freely, the ring lands at ~0.08 s
    assert 0.085 < hanging.min() < hanging.max() < 0.1
    assert refs[13] == pytest.approx(hanging.max(), abs=2e-4)  # B: the bottom of the swing


def test_frames_regenerate_deterministically(frames):
    again = H.make_frames(CFG)
    np.testing.assert_allclose([f.object for f in again], [f.object for f in frames],
                               rtol=0, atol=1e-9)
    assert again.labels == frames.labels


def test_compose_and_load_scene():
    from sfx.config import compose

    cfg = compose(["scenario=hook", "frame=B"])
    assert cfg.scenario == CFG
    with load_scene(cfg.scenario, cfg.frame) as scene:
        assert scene.frame.label == "B"
        assert scene.reference > 0


def test_invalid_config_names_the_field():
    with pytest.raises(InvalidConfig, match="scenario.bend_radius"):
        H.check(H.HookScenario(bend_radius=0.02))
    with pytest.raises(InvalidConfig, match="scenario.tube_radius"):
        H.check(H.HookScenario(tube_radius=-1.0))
    with pytest.raises(InvalidConfig, match="scenario.tip_height"):
        H.check(H.HookScenario(tip_height=0.2))


# ----------------------------------------------------------------- reference


def test_critical_pose_is_exact():
    """x*_max by bisection equals the closed form; 10 um lower it collides in pybullet,
    10 um higher it is free (pybullet and the exact test agree on the critical pose)."""
    z = H.critical_height(CFG)
    assert z == pytest.approx(0.10 - R + (RT + RW) / math.cos(math.pi / 24), abs=1e-12)
    assert z == pytest.approx(H.critical_height_closed_form(CFG), abs=1e-12)
    with H.build(CFG, frames_of(CFG)[13]) as scene:
        col = scene.problem.collision
        pose = np.r_[0.08, 0.0, z, H.Q_UPRIGHT]
        assert col.in_collision((pose - np.r_[0, 0, 1e-5, 0, 0, 0, 0])[None])[0]
        assert not col.in_collision((pose + np.r_[0, 0, 1e-5, 0, 0, 0, 0])[None])[0]


def test_reference_certified_and_below_pure_lift(frames, scene_b):
    ref = scene_b.reference
    assert ref == pytest.approx(H.critical_height(CFG) - frames[13].object[2], abs=1e-12)
    assert scene_b.info["reference_path_cost"] == pytest.approx(ref + CFG.path_margin,
                                                                abs=1e-9)
    assert scene_b.info["pure_lift"] >= ref  # the frame's own orientation needs more
    with H.build(CFG, frames[frames.index_of("A")]) as swung:  # swung far: much more
        assert swung.info["pure_lift"] > 1.05 * swung.reference


def test_bitstar_frame_b_certifies_an_upper_bound(scene_b):
    """BIT*, seed 0, 1000 iterations (about 3 s): 0.1181 J = 1.19 x the reference."""
    r = estimate("optimal", scene_b.problem, planner="bitstar", seed=0,
                 budget=Budget(time_s=60.0, iterations=1000),
                 settings=PlannerSettings(samples_per_batch=200, rewire_factor=0.5))
    assert r.certified
    assert math.isfinite(r.escape_energy)
    assert scene_b.reference * (1 - 1e-6) <= r.escape_energy <= 1.3 * scene_b.reference
