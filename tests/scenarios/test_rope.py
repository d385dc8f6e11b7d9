"""The rope scenario: the gripper's geometry, the loop's energy by hand, frames on the
constraint, the scripted escapes' certified bounds, a solved frame and bad input."""

import math

import numpy as np
import pytest

from sfx.config import compose
from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.scenarios import SPECS, frames_of, load_scene
from sfx.scenarios.rope import (
    CLOSE_ANGLES,
    PHALANGES,
    RopeScenario,
    escape_path,
    finger_axes,
    goal_box,
    gripper_capsules,
    gripper_pose,
    make_problem,
    scripted_bounds,
    simulate,
)

CFG = RopeScenario()
MASSES = np.array([0.01, 0.01, 0.46, 0.46, 0.01, 0.01])


@pytest.fixture(scope="module")
def frames():
    return frames_of(CFG)


def test_gripper_geometry_and_motion():
    for t in (0.0, 0.4, 1.0):
        rot, c = gripper_pose(CFG, t)
        np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-12)
        assert np.linalg.det(rot) == pytest.approx(1.0)
        caps = gripper_capsules(CFG, t)
        assert len(caps) == 3 + 9
        for name, axis in finger_axes(c).items():
            seg = np.linalg.norm(np.diff(axis, axis=0), axis=1)
            np.testing.assert_allclose(seg, PHALANGES, rtol=1e-12)
            d = np.diff(axis, axis=0)
            turn = [math.acos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))
                    for a, b in zip(d[:-1], d[1:], strict=True)]
            np.testing.assert_allclose(turn, c * np.asarray(CLOSE_ANGLES[1:]), atol=1e-9)
            assert name in "ABC"
    # palm sideways and fingers horizontal (+x) at first; palm up, fingers up at the end
    rot0, c0 = gripper_pose(CFG, 0.0)
    rot1, c1 = gripper_pose(CFG, 1.0)
    np.testing.assert_allclose(rot0[:, 2], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(rot1[:, 2], [0, 0, 1], atol=1e-12)
    assert (c0, c1) == (0.0, 1.0)


def test_frames_are_valid_loops_with_their_energy(frames):
    assert len(frames) == 16
    assert [frames.labels[i] for i in (0, 5, 10, 15)] == ["A", "B", "C", "D"]
    for f in frames:
        p = f.object.reshape(6, 3)
        sides = np.linalg.norm(np.roll(p, 1, axis=0) - p, axis=1)
        assert np.all(sides <= 0.1 * (1 + 1e-9))  # inextensible segments
        assert f.params["energy"] == pytest.approx(9.81 * MASSES @ p[:, 2], rel=1e-12)
        with SPECS["rope"].build(CFG, f) as scene:  # validates start, bounds and goal
            assert scene.problem.e_start == pytest.approx(f.params["energy"], rel=1e-12)
            assert scene.problem.model.n_dof == 18
    # the bags hang below the hand; the palm's turn lifts them towards it
    z_bags = [f.object.reshape(6, 3)[[2, 3], 2].mean() for f in frames]
    assert max(z_bags) < 0.0
    assert z_bags[-1] > z_bags[0]


def test_frames_regenerate_deterministically(frames):
    for (t, q), f in zip(simulate(CFG), frames.frames, strict=True):
        assert t == pytest.approx(f.params["t"])
        np.testing.assert_allclose(q.reshape(-1), f.object, atol=1e-9)


def test_scripted_escapes_certify_every_frame(frames):
    b = np.array([f.params["scripted_bound"] for f in frames])
    assert np.all(np.isfinite(b))
    assert b[0] < 0.01  # hung over open horizontal fingers: slides off the tips
    assert b[-1] > 1.0  # palm up, fingers closed over the loop: lifted out
    i = 4
    f = frames[i]
    with load_scene(CFG, i) as scene:
        again = scripted_bounds(CFG, f.params["t"], scene.problem)
        assert again["slide"] == pytest.approx(f.params["slide_bound"], abs=1e-9)
        path = escape_path(CFG, f.params["t"], scene.problem.start, "slide")
        # C(sigma) of the script: the highest waypoint energy (E is linear along edges)
        top = max(9.81 * MASSES @ x.reshape(6, 3)[:, 2] for x in path)
        assert f.params["slide_bound"] == pytest.approx(top - scene.problem.e_start, abs=1e-9)
        lo, hi = goal_box(CFG)
        assert scene.problem.goal.low == tuple(lo)


def test_the_constraint_is_part_of_the_collision_test(frames):
    f = frames[0]
    p = make_problem(CFG, f.params["t"], f.object)
    stretched = f.object.reshape(6, 3) * 1.0
    stretched[3] += np.array([0.0, 0.0, -0.05])  # a bag pulled 5 cm down: two sides > L
    assert p.collision.inner.in_collision(stretched.reshape(1, -1))[0] == np.False_
    assert p.collision.in_collision(stretched.reshape(1, -1))[0]
    assert not p.valid(stretched.reshape(-1))[0]


def test_a_frame_solved_below_its_scripted_bound(frames):
    """Frame B with RRT* (the paper's planner for the rope) from the certified seeds, half
    of a fixed iteration budget refining the bottleneck: certified, within the scripted
    bound (an upper bound from the flow), above zero (the bags must rise)."""
    with load_scene(CFG, "B") as scene:
        r = estimate("optimal", scene.problem, planner="rrtstar", seed=0,
                     budget=Budget(time_s=60.0, iterations=300), seed_path=True, refine=0.5)
        bound = scene.frame.params["scripted_bound"]
    assert r.certified
    assert 0.05 < r.escape_energy <= bound + 1e-9


def test_config_composes_and_bad_values_name_the_field():
    cfg = compose(["scenario=rope", "frame=D"])
    assert isinstance(cfg.scenario, RopeScenario)
    for field, value in (("closing", 1.5), ("bag_points", [2, 9]), ("bag_mass", -0.1),
                         ("n_points", 2), ("turn_deg", 200.0), ("hook_x", 0.5),
                         ("loop_length", 0.0), ("close_from", 1.0)):
        with pytest.raises(InvalidConfig, match=f"scenario.{field}"):
            SPECS["rope"].make_frames(RopeScenario(**{field: value}))
