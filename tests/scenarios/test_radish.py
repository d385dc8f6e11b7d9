"""The radish scenario: the bunch's geometry, the band's energy (Eq. 2) by hand, frames,
the scripted escape's certified bound, a solved frame and bad input."""

import math

import numpy as np
import pytest

from sfx.config import compose
from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.planning import PlannerSettings
from sfx.scenarios import SPECS, frames_of, load_scene
from sfx.scenarios.radish import (
    RadishScenario,
    escape_path,
    lowest_point,
    make_model,
    make_problem,
    make_world,
    radish_capsules,
    scripted_bound,
    simulate,
)

CFG = RadishScenario()


@pytest.fixture(scope="module")
def frames():
    return frames_of(CFG)


def test_bunch_geometry():
    caps = radish_capsules(CFG)
    per = 1 + CFG.tail_segments
    assert len(caps) == 3 * per
    bulbs = [caps[k * per] for k in range(3)]
    for p0, p1, r in bulbs:  # spheres of 25 mm, centres on a circle at z = 0
        assert r == 0.025
        assert np.array_equal(p0, p1)
        assert p0[2] == 0.0
    d = [np.linalg.norm(bulbs[i][0] - bulbs[(i + 1) % 3][0]) for i in range(3)]
    np.testing.assert_allclose(d, 2 * 0.025, rtol=1e-12)  # neighbouring bulbs touch
    for k in range(3):
        tail = caps[k * per + 1:(k + 1) * per]
        radii = [r for _, _, r in tail]
        assert radii[0] == pytest.approx(0.006)
        assert radii[-1] == pytest.approx(0.0015)
        assert all(a > b for a, b in zip(radii, radii[1:], strict=False))  # tapering
        axis = tail[-1][1] - tail[0][0]
        assert np.linalg.norm(axis) == pytest.approx(0.075)
        tilt = math.degrees(math.acos(-axis[2] / np.linalg.norm(axis)))
        assert tilt == pytest.approx(15.0)  # splayed from the bunch axis
        for (_a, b, _), (c, _, _) in zip(tail[:-1], tail[1:], strict=True):
            np.testing.assert_allclose(b, c)  # a continuous axis
    tip = caps[per - 1][1]
    assert np.hypot(tip[0], tip[1]) == pytest.approx(0.025 / math.sin(math.pi / 3)
                                                     + 0.075 * math.sin(math.radians(15)))
    assert lowest_point(caps) == pytest.approx(-0.075 * math.cos(math.radians(15)) - 0.0015)


def band_energy_by_hand(x, n=6, k=240.0, rest=0.07 / 6):
    p = np.asarray(x).reshape(n, 3)
    e = 0.0
    for i in range(n):
        length = math.dist(p[i], p[i - 1])
        e += 0.5 * k * max(length - rest, 0.0) ** 2
    return e


def test_frames_energy_and_validity(frames):
    assert len(frames) == 12
    assert frames.labels[0] == "A"
    assert frames.labels[-1] == "D"
    model = make_model(CFG)
    assert model.n_dof == 18
    assert model.k[0] == pytest.approx(240.0)
    for f in frames:
        assert f.params["energy"] == pytest.approx(band_energy_by_hand(f.object), rel=1e-12)
        with SPECS["radish"].build(CFG, f) as scene:  # validates the start and the goal
            assert scene.problem.e_start == pytest.approx(f.params["energy"], rel=1e-12)
            assert not scene.problem.collision.in_collision(f.object)[0]
    # the band is stretched around the bunch (0.07 m relaxed): more as it nears the tips
    e = np.array([f.params["energy"] for f in frames])
    assert np.all(np.diff(e) > 0)
    assert 0.3 < e[0] < e[-1] < 1.5
    # frames after the first are held in horizontal planes, evenly down to the tips
    z = np.array([f.params["height"] for f in frames])
    for f in frames.frames[1:]:
        assert np.ptp(f.object.reshape(6, 3)[:, 2]) == 0.0
    assert z[-1] == pytest.approx(lowest_point(radish_capsules(CFG)) + CFG.tip_clearance)


def test_frames_regenerate_and_the_pybullet_world_agrees(frames):
    again = simulate(CFG)
    for (_, q), f in zip(again, frames.frames, strict=True):
        np.testing.assert_allclose(q.reshape(-1), f.object, atol=1e-9)
    world = make_world(CFG)
    try:
        p = make_problem(RadishScenario(collision="pybullet"), frames[4].object, world=world)
        rng = np.random.default_rng(0)
        near = frames[4].object + rng.normal(0, 0.004, (300, 18))
        exact = make_problem(CFG, frames[4].object).collision
        a, b = exact.in_collision(near), p.collision.in_collision(near)
        assert 0.1 < a.mean() < 0.9
        assert np.mean(a != b) < 0.02  # pybullet's rays and capsules: contact within ~1 mm
    finally:
        world.close()


def test_scripted_bound_falls_towards_the_tips(frames):
    b = np.array([f.params["scripted_bound"] for f in frames])
    assert np.all(np.isfinite(b))
    assert np.all(np.diff(b) < 0)  # the escape energy falls as the band nears the tips
    assert 0.25 < b[0] < 0.35
    assert b[-1] < 0.01
    # the bound is the band's energy past the tips' widest plane minus its start energy
    for i in (0, 7):
        p = make_problem(CFG, frames[i].object)
        assert scripted_bound(CFG, p) == pytest.approx(frames[i].params["scripted_bound"],
                                                       abs=1e-9)
        path = escape_path(CFG, p.start)
        assert p.model.energy(path[-1]) == 0.0
        top = max(band_energy_by_hand(x) for x in path)
        assert frames[i].params["scripted_bound"] == pytest.approx(top - p.e_start, abs=1e-9)


def test_a_frame_solved_below_its_scripted_bound(frames):
    """Frame B: BIT* from the certified seeds, half of a fixed iteration budget refining
    the bottleneck; the result is certified, below the scripted bound (an independent
    upper bound, made by the flow) and positive (the band must stretch)."""
    with load_scene(CFG, "B") as scene:
        r = estimate("optimal", scene.problem, planner="bitstar", seed=0,
                     budget=Budget(time_s=60.0, iterations=300), seed_path=True, refine=0.5,
                     settings=PlannerSettings(samples_per_batch=100))
        bound = scene.frame.params["scripted_bound"]
    assert r.certified
    assert 0.02 < r.escape_energy <= bound + 1e-9


def test_config_composes_and_bad_values_name_the_field():
    cfg = compose(["scenario=radish", "frame=A"])
    assert isinstance(cfg.scenario, RadishScenario)
    for field, value in (("splay_deg", 70.0), ("n_points", 2), ("tail_radius", 0.03),
                         ("band_stiffness", -1.0), ("circumference", 0.0),
                         ("tail_length", 0.01), ("n_frames", 1)):
        with pytest.raises(InvalidConfig, match=f"scenario.{field}"):
            SPECS["radish"].make_frames(RadishScenario(**{field: value}))
