"""sfx.bowls.perturbation: the simulated perturbation trials on pybullet's Panda."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sfx.bowls import arm as A
from sfx.bowls import facts
from sfx.bowls import perturbation as P
from sfx.bowls import sim as D
from sfx.errors import InvalidConfig, InvalidData, UnknownName


@pytest.fixture(scope="module")
def smoke() -> P.PerturbationConfig:
    return P.load_config("smoke")


def test_profiles_compose(smoke):
    assert P.load_config("default") == P.PerturbationConfig()
    quick, paper = P.load_config("quick"), P.load_config("paper")
    assert (quick.trials, paper.trials, smoke.trials) == (2, 8, 1)
    # the protocol's joints and start in every profile; paper keeps its levels, quick is
    # coarser (0.06 and 3 configurations per level: the reproduce budget)
    for c in (quick, paper, smoke):
        assert c.beta_init == pytest.approx(list(A.BETA_INIT))
        assert c.perturbed_joints == [2, 3, 5, 6, 7]
    assert (paper.tau_step, paper.configs_per_level, paper.trials) == (0.03, 10, 8)
    assert (quick.tau_step, quick.configs_per_level) == (0.06, 3)
    assert P.load_config("quick", ["trials=3", "sim.friction=0.4"]).sim.friction == 0.4
    with pytest.raises(UnknownName, match="perturbation profile"):
        P.load_config("fastest")


@pytest.mark.parametrize(("override", "field"), [
    ("joint_speed_limit=[-1.0,1,1,1,1,1,1]", "joint_speed_limit[0]"),
    ("joint_speed_limit=[1,1,1,1,1,1,3.0]", "joint_speed_limit[6]"),
    ("joint_accel_limit=[1,1,1,1,0,1,1]", "joint_accel_limit[4]"),
    ("tau_step=0", "tau_step"),
    ("tau_step=-0.03", "tau_step"),
    ("tau_max=0.01", "tau_max"),
    ("trials=0", "trials"),
    ("perturbed_joints=[2,2]", "perturbed_joints"),
    ("beta_init=[0,0,0,0.5,0,0,0]", "beta_init[3]"),
    ("dwell_s=-1", "dwell_s"),
    ("sim.time_step=-0.001", "sim.time_step"),
])
def test_bad_inputs_name_the_field(override, field):
    with pytest.raises(InvalidConfig, match=field.replace("[", r"\[").replace("]", r"\]")):
        P.load_config("quick", [override])


def test_unknown_object_or_bowl(smoke):
    with pytest.raises(UnknownName, match="valid bowls"):
        P.run_trials("tennis_ball", "XL", smoke)
    with pytest.raises(UnknownName, match="valid objects"):
        P.run_trials("teapot", "S", smoke)
    with pytest.raises(UnknownName, match=r"torus_90 \(in bowl M\)'; valid objects are: banana"):
        P.run_trial("torus_90", "M", smoke, 0)


def test_study_points():
    pts = P.study_points()
    assert len(pts) == 16 == len(set(pts)) == len(D.NAMES)
    assert set(pts) == D.NAMES


def test_mount_level_at_beta_init_and_follows_the_hand(smoke):
    with A.ArmBowl("M", smoke) as w:
        bp = w.bowl_pose()
        axis = Rotation.from_quat(bp[3:]).apply([0.0, 0.0, 1.0])
        assert math.degrees(math.acos(min(1.0, axis[2]))) < 0.5
        assert math.degrees(math.acos(min(1.0, axis[2]))) < 1e-5
        # the mount: the hand's origin on the bowl axis at the gripper box's top
        hand = w.hand_pose()
        top = A.mount_pose("M")
        z_top = -Rotation.from_quat(top.quat).inv().apply(top.pos)[2]
        np.testing.assert_allclose(hand[:3], bp[:3] + z_top * axis, atol=1e-9)
        # drive joint 6 and 2: the bowl (a pybullet body) goes with the hand
        q = np.asarray(smoke.beta_init)
        q[[1, 5]] += (0.3, -0.4)
        w.command(q, np.zeros(7))
        for _ in range(int(2.0 / smoke.sim.time_step)):
            w.step()
        assert np.max(np.abs(w.joints() - q)) < 1e-3
        expect = Rotation.from_quat(w.hand_pose()[3:]) * Rotation.from_quat(A.mount_pose("M").quat)
        body = w.frame_pose(w.bowl, w.bowl_com)
        assert (Rotation.from_quat(body[3:]) * expect.inv()).magnitude() < 1e-6
        assert np.linalg.norm(body[:3] - w.bowl_pose()[:3]) < 1e-6
        tilt = math.degrees(math.acos(Rotation.from_quat(body[3:]).apply([0, 0, 1.0])[2]))
        assert tilt > 5.0


def test_escape_test_in_the_bowl_frame(smoke):
    r = P.escape_radius("S", smoke)
    assert r == facts.load().bowls["S"].widest[0]
    assert not A.outside(np.array([0.03, 0.02, 0.02]), r)
    assert not A.outside(np.array([0.0, 0.0, 0.5]), r)  # above the bowl: not yet out
    assert A.outside(np.array([r + 1e-4, 0.0, 0.03]), r)
    assert A.outside(np.array([0.01, 0.0, -1e-4]), r)
    with A.ArmBowl("S", smoke) as w:
        bp = w.bowl_pose()
        rb = Rotation.from_quat(bp[3:])
        for p_bowl, out in (((0.04, 0.0, 0.045), False), ((0.12, 0.0, 0.03), True),
                            ((0.0, 0.04, 0.045), False), ((0.0, 0.0, -0.05), True)):
            world = bp[:3] + rb.apply(p_bowl)
            back = A.to_bowl_frame(bp, world)
            np.testing.assert_allclose(back, p_bowl, atol=1e-12)
            assert A.outside(back, r) == out


def test_trapezoid_respects_the_limits():
    speed = np.array([0.5] * 4 + [0.8] * 3)
    accel = np.array([2.0] * 7)
    rng = np.random.default_rng(3)
    for _ in range(50):
        delta = rng.uniform(-1.0, 1.0, 7) * rng.uniform(0.001, 1.0)
        v, a, T = A.trapezoid(delta, speed, accel)
        ts = np.linspace(0.0, T, 2001)
        s = np.array([A.profile(t, v, a, T) for t in ts])
        assert s[0, 0] == pytest.approx(0.0)
        assert s[-1, 0] == pytest.approx(1.0)
        assert np.all(np.diff(s[:, 0]) >= -1e-12)
        assert np.all(np.abs(delta)[None, :] * s[:, 1:2] <= speed + 1e-9)
        acc = np.abs(np.diff(s[:, 1])) / np.diff(ts)
        assert np.all(np.abs(delta)[None, :] * acc[:, None] <= accel + 1e-6)
        # time-optimal for the limiting joint
        k = np.argmax(np.abs(delta) / np.minimum(speed, np.sqrt(accel * np.abs(delta))))
        assert T <= 2 * np.abs(delta[k]) / min(speed[k], math.sqrt(accel[k] * abs(delta[k]))) + 1e-9
    assert A.trapezoid(np.zeros(7), speed, accel)[2] == 0.0


def _strip(t: P.TrialResult) -> dict:
    d = dataclasses.asdict(t)
    d.pop("wall_s")
    d.pop("cpu_s")
    return d


def test_trials_are_deterministic_and_seeded(smoke):
    a = P.run_trial("tape_roll", "S", smoke, 0)
    b = P.run_trial("tape_roll", "S", smoke, 0)
    c = P.run_trial("tape_roll", "S", smoke, 1)
    assert _strip(a) == _strip(b)
    assert a.censored
    assert a.tau is None
    assert a.steps == b.steps > 0
    assert a.seed == [0, 0]
    assert c.seed == [0, 1]
    assert a.end_com != c.end_com  # another seed, another motion
    assert a.max_tracking_error < 0.02
    assert a.sim_time_s == pytest.approx(a.steps * smoke.sim.time_step)


def test_result_json_and_resume(smoke):
    cfg = dataclasses.replace(smoke, trials=1)
    first = P.run_trials("glue_stick", "L", cfg)
    text = first.to_json()
    back = P.PerturbationResult.from_json(text)
    assert back.key == first.key
    assert back.to_json() == text
    assert back.summary()["n_trials"] == 1
    assert back.n_censored == 1
    assert back.mean is None
    assert back.std is None
    more = P.run_trials("glue_stick", "L", dataclasses.replace(cfg, trials=2), previous=back)
    assert more.key == first.key  # trials is not part of the key
    assert dataclasses.asdict(more.trials[0]) == dataclasses.asdict(first.trials[0])  # reused
    assert more.trials[1].trial == 1
    with pytest.raises(InvalidConfig, match="previous"):
        P.run_trials("glue_stick", "L", dataclasses.replace(cfg, seed=5), previous=back)
    with pytest.raises(InvalidData):
        P.PerturbationResult.from_json(text.replace(first.key, "0" * 16))


def test_statistics_over_uncensored_trials(smoke):
    t = P.run_trial("tennis_ball", "S", smoke, 0)
    trials = [dataclasses.replace(t, trial=k, tau=tau, censored=tau is None)
              for k, tau in enumerate([0.3, 0.42, None, 0.36])]
    res = P.PerturbationResult("tennis_ball", "S", smoke, trials)
    assert res.n_censored == 1
    assert res.mean == pytest.approx(0.36)
    assert res.std == pytest.approx(np.std([0.3, 0.42, 0.36], ddof=1))


def test_object_escapes_at_a_high_level(smoke):
    """Big steps: at tau = 1.2 (joints swung by up to 0.94 rad) the ball leaves bowl S;
    the level reported is the one it left at."""
    cfg = dataclasses.replace(smoke, tau_step=0.6, tau_max=1.2, configs_per_level=4)
    r = P.run_trial("tennis_ball", "S", cfg, 0)
    assert not r.censored
    assert r.tau in (0.6, 1.2)
    assert r.escape_time_s is not None
    assert 0.0 < r.escape_time_s <= r.sim_time_s
    end = np.asarray(r.end_com)
    assert A.outside(end, P.escape_radius("S", cfg))


@pytest.mark.slow
def test_quick_trial_of_the_ball_escapes():
    cfg = dataclasses.replace(P.load_config("quick"), trials=1)
    r = P.run_trial("tennis_ball", "S", cfg, 0)
    assert not r.censored
    assert 0.0 < r.tau < cfg.tau_max
    assert r.sim_to_real > 1.0


def test_trial_sets_through_the_store_resume(smoke, tmp_path, capsys):
    cfg = dataclasses.replace(smoke, trials=1)
    first = P.run_stored("glue_stick", "L", cfg, tmp_path)
    path = P.stored_path(tmp_path, "glue_stick", "L", cfg)
    assert path.exists()
    assert path.parent.name == "perturbation"
    assert P.PerturbationResult.from_json(path.read_text()).to_json() == first.to_json()
    # the escape runs' store does not list it (its keys are 20 hex digits)
    from sfx.store import ResultStore

    assert ResultStore(tmp_path).entries() == []
    # a second call reads it; more trials run only the missing one and rewrite the record
    again = P.run_stored("glue_stick", "L", cfg, tmp_path)
    assert again.to_json() == first.to_json()
    more = P.run_stored("glue_stick", "L", dataclasses.replace(cfg, trials=2), tmp_path)
    assert dataclasses.asdict(more.trials[0]) == dataclasses.asdict(first.trials[0])
    assert len(P.PerturbationResult.from_json(path.read_text()).trials) == 2
    # the command line: the stored record answers (no trial runs), one JSON line per point
    assert P.main(["--profile", "smoke", "--point", "L/glue_stick", "--store", str(tmp_path),
                   "trials=2"]) == 0
    line = capsys.readouterr().out.strip()
    assert '"obj": "glue_stick"' in line
    assert '"n_trials": 2' in line
    assert P.main(["--profile", "smoke", "--point", "XL/glue_stick", "--store",
                   str(tmp_path)]) == 2
    assert "bowl" in capsys.readouterr().err
