"""Band around a frustum: exact collision kernel, frames, reference, planner bound."""

import math

import numpy as np
import pytest

from sfx.config import compose
from sfx.kernels import segment_hits_frustum
from sfx.scenarios import frames_of, load_scene
from sfx.scenarios.band import BandScenario, polygon, reference_energy


@pytest.fixture(scope="module")
def cfg():
    return compose(["scenario=band"]).scenario


def _dense_gap(a, b, r0, slope, h, n=20001):
    t = np.linspace(0.0, 1.0, n)[:, None]
    p = a + t * (b - a)
    inside_z = (p[:, 2] > 0) & (p[:, 2] < h)
    gap = np.hypot(p[:, 0], p[:, 1]) - (r0 + slope * p[:, 2])
    return np.min(np.where(inside_z, gap, np.inf))


def test_frustum_kernel_matches_dense_sampling():
    r0, slope, h = 0.199, (0.2717 - 0.199) / 0.406, 0.406
    rng = np.random.default_rng(7)
    n_hit = mismatches = 0
    for _ in range(3000):
        a = rng.uniform([-0.5, -0.5, -0.1], [0.5, 0.5, 0.5])
        b = rng.uniform([-0.5, -0.5, -0.1], [0.5, 0.5, 0.5])
        hit = segment_hits_frustum(a, b, r0, slope, h)
        gap = _dense_gap(a, b, r0, slope, h)
        n_hit += hit
        if abs(gap) > 1e-4 and hit != (gap < 0):
            mismatches += 1
    assert mismatches == 0
    assert 300 < n_hit < 2700  # both outcomes well represented
    # tangent chords of the top rim just outside / inside, and a vertical segment
    t = np.array([0.0, r0 + slope * 0.3, 0.3])
    assert not segment_hits_frustum(t + [-0.3, 1e-7, 0], t + [0.3, 1e-7, 0], r0, slope, h)
    assert segment_hits_frustum(t + [-0.3, -1e-4, -0.0], t + [0.3, -1e-4, 0.0], r0, slope, h)
    assert segment_hits_frustum(np.array([0.0, 0, -1]), np.array([0.0, 0, 1]), r0, slope, h)
    assert not segment_hits_frustum(np.array([0.3, 0, -1]), np.array([0.3, 0, 1]), r0, slope, h)


def test_pybullet_hull_agrees_with_the_exact_test_away_from_contact(cfg):
    from sfx.collision import collision_for

    scene = load_scene(cfg, "n4")
    try:
        model = scene.problem.model
        exact = scene.problem.collision
        bullet = collision_for(model, scene.world)
        rng = np.random.default_rng(3)
        x = np.concatenate([
            scene.start + rng.normal(0.0, 0.08, size=(400, model.dim)),
            rng.uniform(scene.problem.low, scene.problem.high, size=(400, model.dim)),
        ])
        x = x[scene.problem.in_bounds(x)]  # the floor is the bounds' z >= 0
        # signed radial gap, minimised over dense points of every segment
        pts = model.points(x)
        a, b = pts, np.roll(pts, -1, axis=1)
        t = np.linspace(0, 1, 400)[None, None, :, None]
        p = a[:, :, None, :] + t * (b - a)[:, :, None, :]
        z = p[..., 2]
        gap = np.hypot(p[..., 0], p[..., 1]) - (cfg.base_radius + (cfg.top_radius - cfg.base_radius) * z / cfg.height)
        gap = np.where((z > 0) & (z < cfg.height), gap, np.inf).min(axis=(1, 2))
        clear = np.abs(gap) > 0.003  # the hull circumscribes the frustum by 0.1 % of r
        e, q = exact.in_collision(x), bullet.in_collision(x)
        assert clear.sum() > 300
        assert np.array_equal(e[clear], q[clear])
        assert 50 < e[clear].sum() < clear.sum() - 50
    finally:
        scene.close()


def test_frames_are_the_relaxed_polygons_and_valid(cfg):
    fs = frames_of(cfg)
    assert fs.labels == [f"n{n}" for n in range(3, 10)]
    for f in fs.frames:
        scene = load_scene(cfg, f.index)
        n = int(f.params["n_points"])
        p = scene.problem
        assert p.model.n_points == n
        assert p.e_start == pytest.approx(0.0, abs=1e-20)
        assert p.valid_one(p.start)
        assert not p.collision.in_collision(p.start[None])[0]
        lengths = p.model.spring_lengths(p.start)
        assert np.allclose(lengths, 2 * cfg.rest_radius * math.tan(math.pi / n))
        scene.close()
    assert frames_of(cfg).to_frame().equals(fs.to_frame())  # stored table = fresh generation


def test_reference_values_and_a_certified_path_through_it():
    cfg = BandScenario()
    # 1/2 k n (s2 - s1)^2 with k = n, s = 2 r tan(pi/n)
    expect = {3: 4.5 * (2 * math.tan(math.pi / 3) * (0.2717 - 0.21)) ** 2,
              9: 40.5 * (2 * math.tan(math.pi / 9) * (0.2717 - 0.21)) ** 2}
    for n, e in expect.items():
        assert reference_energy(cfg, n) == pytest.approx(e, rel=1e-12)
    # the band slid up the frustum, tight against it, then off the top: a feasible path
    # whose certified cost is the reference (up to the clearance), so e* <= reference
    scene = load_scene(compose(["scenario=band"]).scenario, "n4")
    p = scene.problem
    eps = 1e-5
    zs = np.linspace(cfg.start_height, cfg.height, 60)
    path = [polygon(4, max(cfg.rest_radius, cfg.base_radius + (cfg.top_radius - cfg.base_radius)
                           * z / cfg.height + eps), z).reshape(-1) for z in zs]
    top = cfg.height + cfg.goal_gap + 0.05
    path += [polygon(4, cfg.top_radius + eps, top).reshape(-1)]
    path += [polygon(4, 0.05, top).reshape(-1)]
    cert = p.certify(np.array(path))
    assert cert.valid, cert.failure
    assert cert.cost == pytest.approx(reference_energy(cfg, 4), rel=1e-3)
    assert p.goal.distance(p.model, np.array(path[-1])) == 0.0
    scene.close()


def test_bitstar_certifies_a_finite_bound(cfg):
    from sfx.estimators import Budget, estimate

    scene = load_scene(cfg, "n3")
    r = estimate("optimal", scene.problem, budget=Budget(time_s=4.0), seed=0)
    scene.close()
    assert r.certified
    assert math.isfinite(r.escape_energy)
    # the reference is an upper bound (a tilted band escapes lower): no lower bound here
    # but the start's, and a plausible scale
    assert 0.0 < r.escape_energy < 10 * scene.reference


def test_refinement_lowers_a_poor_path_and_stays_certified():
    from sfx.refine import refine_bottleneck

    cfg = BandScenario()
    scene = load_scene(compose(["scenario=band"]).scenario, "n4")
    p = scene.problem
    # a poor path: the band slid up 3 cm looser than needed, then off the top
    zs = np.linspace(cfg.start_height, cfg.height, 20)
    r = [max(cfg.rest_radius, cfg.base_radius + (cfg.top_radius - cfg.base_radius) * z
             / cfg.height) + 0.03 for z in zs]
    path = [p.start] + [polygon(4, ri, z).reshape(-1) for ri, z in zip(r, zs, strict=True)]
    top = cfg.height + cfg.goal_gap + 0.05
    path += [polygon(4, cfg.top_radius + 0.03, top).reshape(-1), polygon(4, 0.05, top).reshape(-1)]
    before = p.certify(np.array(path))
    assert before.valid
    assert before.cost > 1.5 * scene.reference
    out = refine_bottleneck(p, np.array(path), time_s=60.0, seed=0, iterations=1500)
    after = p.certify(out.path)
    scene.close()
    assert after.valid, after.failure
    assert 0.5 * scene.reference < after.cost < 0.5 * (before.cost + scene.reference)
    assert out.accepted > 0
    assert np.allclose(out.path[0], p.start)
    again = refine_bottleneck(p, np.array(path), time_s=60.0, seed=0, iterations=1500)
    assert np.array_equal(again.path, out.path)  # an iteration budget is deterministic


def test_seed_path_gives_a_certified_start_bound_where_bitstar_finds_nothing_fast(cfg):
    from sfx.estimators import Budget, estimate
    from sfx.seeds import best_seed

    scene = load_scene(cfg, "n9")
    p = scene.problem
    path = best_seed(p, seed=0)
    assert path is not None
    cert = p.certify(path)
    assert cert.valid
    assert 0.5 * scene.reference < cert.cost < 5 * scene.reference
    r = estimate("optimal", p, budget=Budget(time_s=1.0), seed=0, seed_path=True)
    scene.close()
    assert r.certified
    assert 0.5 * scene.reference < r.escape_energy <= cert.cost + 1e-12


def test_frames_command_lists_the_stored_frames(capsys):
    from sfx.scenarios.__main__ import main

    assert main(["band"]) == 0
    assert "band: 7 frames" in capsys.readouterr().out
    assert main(["bands"]) == 2
    assert "unknown scenario 'bands'" in capsys.readouterr().err
