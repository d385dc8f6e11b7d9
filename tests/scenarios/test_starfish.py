"""The starfish scenario: the bowl's tiled shell (no gap, a free inner sphere), the energy
by hand, frames, the scripted lift's certified bound, a frame solved between an analytic
lower bound and that bound, and bad input."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sfx.config import compose
from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.geometry import Box, Capsule
from sfx.planning import PlannerSettings
from sfx.scenarios import SPECS, frames_of, load_scene
from sfx.scenarios.starfish import (
    StarfishScenario,
    bowl_shapes,
    escape_path,
    make_model,
    make_problem,
    poses_at,
    scripted_bound,
    simulate,
)

CFG = StarfishScenario()
R, T = CFG.bowl_radius, CFG.bowl_thickness
RIM = math.radians(CFG.rim_deg)


@pytest.fixture(scope="module")
def frames():
    return frames_of(CFG)


def inside_any_box(points, boxes):
    """Whether each point lies in any box (independent point-in-box test)."""
    out = np.zeros(len(points), bool)
    for b in boxes:
        rot = Rotation.from_quat(b.pose.quat).as_matrix()
        local = (points - np.asarray(b.pose.pos)) @ rot
        out |= np.all(np.abs(local) <= np.asarray(b.half_extents), axis=1)
    return out


def test_bowl_shell_is_closed_and_its_inner_sphere_free():
    shapes = bowl_shapes(CFG)
    boxes = [s for s in shapes if isinstance(s, Box)]
    rims = [s for s in shapes if isinstance(s, Capsule)]
    assert (len(boxes), len(rims)) == (65, 24)
    rng = np.random.default_rng(0)
    centre = np.array([0.0, 0.0, R])
    # the shell's mid-surface, bottom to rim: every point inside a tile (no gap to pass)
    th = np.arccos(rng.uniform(math.cos(RIM), 1.0, 20000))
    ph = rng.uniform(0, 2 * math.pi, th.size)
    n = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), -np.cos(th)], axis=1)
    assert inside_any_box(centre + (R + 0.5 * T) * n, boxes).all()
    # inside the inner sphere no tile reaches (the bowl's inside is at least the sphere)
    u = rng.normal(size=(20000, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    p = centre + R * 0.9999 * rng.uniform(0, 1, (20000, 1)) ** (1 / 3) * u
    assert not inside_any_box(p, boxes).any()
    # the rim's capsules ring the shell's top at (R + t/2) sin(rim), height R - (R + t/2) cos
    ends = np.array([c.endpoints() for c in rims]).reshape(-1, 3)
    np.testing.assert_allclose(np.hypot(ends[:, 0], ends[:, 1]), (R + 0.5 * T) * math.sin(RIM),
                               rtol=1e-9)
    np.testing.assert_allclose(ends[:, 2], R - (R + 0.5 * T) * math.cos(RIM), atol=1e-12)


def energy_by_hand(x):
    s = make_model(CFG)
    v = s.polylines_numpy(x)[0]
    e = 0.05 * v[0, 0, 2]
    for k in range(5):
        e += 0.012 * 0.5 * (v[k, 1, 2] + v[k, 2, 2]) + 0.008 * 0.5 * (v[k, 2, 2] + v[k, 3, 2])
    return 9.81 * e


def test_frames_energy_validity_and_story(frames):
    assert len(frames) == 40
    assert {frames.labels[i] for i in (1, 11, 21, 39)} == set("ABCD")
    for f in frames.frames[::3] + [frames[39]]:
        assert f.params["energy"] == pytest.approx(energy_by_hand(f.object), rel=1e-9)
        assert 0.0 <= f.params["lift"] < 1e-3  # simulation penetrations, removed
        with SPECS["starfish"].build(CFG, f) as scene:  # validates start, bounds and goal
            assert scene.problem.model.n_dof == 16
            assert not scene.problem.collision.in_collision(f.object)[0]
    b = np.array([f.params["scripted_bound"] for f in frames])
    assert np.all(np.isfinite(b))
    assert np.all(np.abs(b[:5]) < 1e-9)  # on the level palm: slides off with no lift
    assert np.all((b[8:] > 0.05) & (b[8:] < 0.12))  # in the bowl: lifted over the rim
    z = np.array([f.object[2] for f in frames])
    assert z[1] > 0.1
    assert z[-1] < 0.03
    e = np.array([f.params["energy"] for f in frames])
    assert np.ptp(e[15:33]) > 0.04  # the wobble lifts and lowers it
    assert poses_at(CFG, 5.4)["bowl"].quat == (0.0, 0.0, 0.0, 1.0)  # level again at the end


@pytest.mark.slow
def test_simulation_regenerates_the_frames(frames):
    """The pybullet run is deterministic; stored states differ from it only by the lift
    that removed the simulation's penetrations (and joints clipped to their limits)."""
    for s, f in zip(simulate(CFG), frames.frames, strict=True):
        assert s["t"] == pytest.approx(f.params["t"])
        np.testing.assert_allclose(s["bowl"], f.obstacles["bowl"], atol=1e-9)
        x = np.array(s["x"])
        x[2] += f.params["lift"]
        x[3:7] /= np.linalg.norm(x[3:7])
        x[7:] = np.clip(x[7:], -0.6, 0.6)
        np.testing.assert_allclose(x, f.object, atol=1e-9)


def test_scripted_bound_is_the_lift(frames):
    f = frames[39]
    p = make_problem(CFG, f)
    path = escape_path(p, p.start)
    assert path is not None
    lift = path[1, 2] - path[0, 2]
    np.testing.assert_allclose(path[1, [0, 1, *range(3, 17)]], path[0, [0, 1, *range(3, 17)]])
    assert scripted_bound(p) == pytest.approx(f.params["scripted_bound"], abs=1e-9)
    # a rigid translation: C(sigma) = m g (the lift), nothing higher along the path
    assert f.params["scripted_bound"] == pytest.approx(0.15 * 9.81 * lift, rel=1e-9)


def lower_bound(e_start):
    """The body's centre must leave the bowl's cavity through the disc closing the shell
    at the rim (the shell is gap-free, the centre lies inside the body); there every link
    midpoint is at most its distance from the centre lower (m), so
    E >= g (m z_d - sum m_j d_j) with z_d = R - (R + t/2) cos(rim)."""
    z_d = R - (R + 0.5 * T) * math.cos(RIM)
    drop = 5 * (0.012 * (0.02 + 0.015) + 0.008 * (0.02 + 0.03 + 0.015))
    return 9.81 * (0.15 * z_d - drop) - e_start


def test_a_frame_solved_between_its_bounds(frames):
    """Frame D (at rest in the level bowl): BIT* from the certified seeds with a fixed
    iteration budget, half refining: certified, above the analytic lower bound and
    within the scripted lift's bound."""
    with load_scene(CFG, "D") as scene:
        r = estimate("optimal", scene.problem, planner="bitstar", seed=0,
                     budget=Budget(time_s=60.0, iterations=200), seed_path=True, refine=0.5,
                     settings=PlannerSettings(samples_per_batch=100))
        lb = lower_bound(scene.problem.e_start)
        ub = scene.frame.params["scripted_bound"]
    assert r.certified
    assert 0.01 < lb <= r.escape_energy <= ub + 1e-9


def test_config_composes_and_bad_values_name_the_field():
    cfg = compose(["scenario=starfish", "frame=B"])
    assert isinstance(cfg.scenario, StarfishScenario)
    for field, value in (("rim_deg", 5.0), ("limits", [0.6]), ("radii", [0.01, 0.01]),
                         ("link_lengths", [0.08, 0.08]), ("wobble_deg", 90.0),
                         ("bowl_radius", -0.1), ("n_frames", 1)):
        with pytest.raises(InvalidConfig, match=f"scenario.{field}"):
            SPECS["starfish"].make_frames(StarfishScenario(**{field: value}))
