"""The bowl and tori scenarios on the measured geometry: stored frames (the authors' start
poses freed in the exact geometry), references and bounds, certified scripted escapes as
seeds, a short seeded run, bad values named."""

import math

import numpy as np
import pytest

from sfx.bowls import facts as bowl_facts
from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.scenarios import frames_of, load_scene
from sfx.scenarios.bowl import BowlScenario, check, freed_frame
from sfx.scenarios.tori import ToriScenario
from sfx.scenarios.tori import check as check_tori

BOWL = BowlScenario()
TORI = ToriScenario()
G = 9.81


@pytest.fixture(scope="module")
def bowl_frames():
    return frames_of(BOWL)


@pytest.fixture(scope="module")
def tori_frames():
    return frames_of(TORI)


def test_labels_and_freed_starts(bowl_frames, tori_frames):
    assert bowl_frames.labels[:4] == ["S/tennis_ball", "S/tape_roll", "S/glue_stick",
                                      "S/banana"]
    assert len(bowl_frames) == 12
    assert bowl_frames.labels[-1] == "L/banana"
    assert tori_frames.labels == ["cut45", "cut60", "cut90", "cut120"]
    facts = bowl_facts.load()
    for fs in (bowl_frames, tori_frames):
        for f in fs.frames:
            p = f.params
            shift = np.array([p["free_shift_x"], p["free_shift_y"], p["free_shift_z"]])
            # the freed pose is the authors' pose moved by the recorded shift (< 4 mm)
            obj = ("torus_" + f.label[3:], "S") if fs is tori_frames else tuple(
                reversed(f.label.split("/")))
            authors = facts.poses[obj].pose7()
            np.testing.assert_allclose(f.object[:3], authors[:3] + shift, atol=1e-12)
            np.testing.assert_allclose(f.object[3:], authors[3:], atol=1e-12)
            assert np.linalg.norm(shift) < 4e-3
            assert -3e-3 < p["start_distance"] < 1e-3
            if p["free_by_translation"]:
                assert math.isnan(p["free_lift"])
            else:
                assert p["free_lift"] == pytest.approx(shift[2], abs=1e-12)
                assert shift[0] == shift[1] == 0.0
            if p["start_distance"] > 1e-5:  # already clear: not moved
                assert np.all(shift == 0.0)
    # the banana reaches into the plate's side: no lift frees it, a translation does
    assert all(bowl_frames[bowl_frames.index_of(f"{b}/banana")].params["free_by_translation"]
               for b in "SML")


def test_start_is_free_and_scripted_escape_is_certified(bowl_frames):
    for label in ("S/tennis_ball", "M/glue_stick"):
        f = bowl_frames[bowl_frames.index_of(label)]
        with load_scene(BOWL, label, frames=bowl_frames) as scene:
            p = scene.problem
            assert p.valid(p.start[None])[0]
            assert scene.unit == "dm"
            assert scene.energy_scale == pytest.approx(p.model.mass * G / 10)
            path = f.paths["escape"]
            # the stored path is offered as the first seed and certifies its stored cost
            np.testing.assert_array_equal(p.seed_paths[0], path)
            cert = p.certify(path)
            assert cert.valid
            assert cert.cost == pytest.approx(f.params["escape_J"], rel=1e-9)
            assert scene.info["scripted"] == pytest.approx(cert.cost, rel=1e-9)
            lb = scene.info.get("lower_bound", 0.0)
            assert lb <= cert.cost


def test_ball_exact_value_per_bowl(bowl_frames):
    facts = bowl_facts.load()
    got = {}
    for b in "SML":
        label = f"{b}/tennis_ball"
        with load_scene(BOWL, label, frames=bowl_frames) as scene:
            p = scene.problem
            mg = p.model.mass * G
            crest = facts.bowls[b].crest[1]
            assert scene.reference == pytest.approx(
                mg * (crest + facts.objects["tennis_ball"].dims["radius"] - p.start[2]))
            got[b] = scene.reference / scene.energy_scale
            # the scripted escape round the post bounds it from above, within 3 %
            assert scene.reference <= scene.info["scripted"] <= 1.03 * scene.reference
    # the values the geometry's author found (0.2025 / 0.3668 / 0.4956 dm)
    assert got == pytest.approx({"S": 0.2025, "M": 0.3668, "L": 0.4956}, abs=2e-4)


def test_tori_have_no_lift_out_and_a_certified_bound(tori_frames):
    for f in tori_frames.frames:
        assert math.isfinite(f.params["escape_J"])
        assert f.params["escape_J"] > 0
        assert "lift_out_J" not in f.params
    with load_scene(TORI, "cut120", frames=tori_frames) as scene:
        assert "lift_out" not in scene.info
        assert "lower_bound" not in scene.info
        assert scene.info["cut_deg"] == 120.0
        assert scene.reference is None


def test_seeded_run_on_the_ball_is_within_the_bounds(bowl_frames):
    with load_scene(BOWL, "S/tennis_ball", frames=bowl_frames) as scene:
        p = scene.problem
        mg = p.model.mass * G
        budget = Budget(time_s=30.0, iterations=200)
        r = estimate("optimal", p, planner="bitstar", budget=budget, seed=0,
                     seed_path=True, refine=0.5)
        assert r.certified
        assert scene.reference - mg * 1e-5 <= r.escape_energy <= scene.info["scripted"] + 1e-12


def test_freeing_refuses_a_too_small_max_lift():
    # the banana in S is 1.7 mm into the plate's side: 0.1 mm of translation cannot free it
    with pytest.raises(InvalidConfig, match=r"scenario.max_lift.*banana in bowl S"):
        freed_frame(BowlScenario(max_lift=1e-4), "banana", "S", 0, "S/banana")


@pytest.mark.parametrize(("cfg", "field"), [
    (BowlScenario(objects=["pear"]), "scenario.objects"),
    (BowlScenario(bowls=[]), "scenario.bowls"),
    (BowlScenario(frame_set="resting"), "scenario.frame_set"),
    (BowlScenario(clearance=-1e-5), "scenario.clearance"),
    (BowlScenario(max_lift=0.0), "scenario.max_lift"),
])
def test_invalid_bowl_config_names_the_field(cfg, field):
    with pytest.raises(InvalidConfig, match=field.replace(".", r"\.")):
        check(cfg)


def test_invalid_cuts_named():
    with pytest.raises(InvalidConfig, match=r"scenario\.cuts"):
        check_tori(ToriScenario(cuts=[45, 50]))


def test_hydra_composes_both():
    from sfx.config import compose

    cfg = compose(["scenario=bowl", "frame=S/tennis_ball", "scenario.frame_set=settled"])
    assert isinstance(cfg.scenario, BowlScenario)
    assert cfg.scenario.frame_set == "settled"
    cfg = compose(["scenario=tori", "scenario.cuts=[45,90]"])
    assert isinstance(cfg.scenario, ToriScenario)
    assert cfg.scenario.cuts == [45, 90]


def test_settled_frame_is_freed_and_near_the_start():
    cfg = BowlScenario(frame_set="settled")
    f = freed_frame(cfg, "tennis_ball", "S", 0, "S/tennis_ball")
    start = bowl_facts.load().poses[("tennis_ball", "S")].pose7()
    assert f.params["settled"] == 1.0
    assert 0.0 < f.params["settle_time_s"] <= 10.0
    # pybullet's rest lies within a few mm of the authors' pose, and is freed exactly
    assert np.linalg.norm(f.object[:3] - start[:3]) < 5e-3
    assert f.params["settle_moved"] < 5e-3
    assert f.params["start_distance"] > -5e-4


@pytest.mark.slow
def test_settled_frame_sets_are_freed_and_certified():
    """The ``settled`` frame sets of all 16 points (12 bowl points, 4 tori): each pose
    settled by pybullet near the authors' start, freed so that it clears the exact
    geometry, and given a certified scripted escape; the tori still encircle the plate."""
    from sfx.scenarios.bowl import make_frames as bowl_frames
    from sfx.scenarios.tori import make_frames as tori_frames

    cfgs = [BowlScenario(frame_set="settled"), ToriScenario(frame_set="settled")]
    sets = [bowl_frames(cfgs[0]), tori_frames(cfgs[1])]
    frames = [f for fs in sets for f in fs.frames]
    assert len(frames) == 16
    for f in frames:
        p = f.params
        assert p["settled"] == 1.0, f.label
        assert 0.0 < p["settle_time_s"] <= 10.0, f.label
        assert p["settle_moved"] < 5e-3, f.label  # the banana in L moves most: ~3.4 mm
        assert p["escape_certified"] >= 1, f.label
        assert 0.0 < p["escape_J"] < math.inf, f.label
        assert "escape" in f.paths, f.label
    for cfg, fs in zip(cfgs, sets, strict=True):  # every freed pose clears the geometry
        for f in fs.frames:
            with load_scene(cfg, f.index, frames=fs) as scene:
                assert scene.problem.valid_one(np.asarray(f.object, float)), f.label
    for f in sets[1].frames:  # the torus centre stays on the axis: the plate is in the hole
        t = bowl_facts.load().tori[f"torus_{f.label[3:]}"]
        assert math.hypot(f.object[0], f.object[1]) < t.origin_offset + 3e-3, f.label
