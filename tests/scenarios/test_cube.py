"""The Rubik cube between two grippers: frames, the cage proof checked two more ways
(a finer flood fill, and a long search that finds nothing), open frames solved against
independent values, bad input."""

from dataclasses import replace

import numpy as np
import pytest

from sfx.config import compose
from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.planning import PlannerSettings
from sfx.scenarios import cube as C
from sfx.scenarios import frames_of, load_scene


@pytest.fixture(scope="module")
def cfg():
    return compose(["scenario=cube"]).scenario


@pytest.fixture(scope="module")
def frames(cfg):
    return frames_of(cfg)


def test_frames_approach_turn_open_with_a_cage_between(cfg, frames):
    assert len(frames) == 18
    labels = {f.label: f.index for f in frames if f.label}
    assert labels == {"A": 0, "B": 5, "C": 11, "D": 17}
    caged = [int(f.params["caged"]) for f in frames]
    assert caged == [0] * 4 + [1] * 12 + [0] * 2
    assert frames[11].params["turn_deg"] == pytest.approx(90.0)
    assert frames[17].params["b_open"] == pytest.approx(cfg.open_stroke)
    # the cube rests on A's palm until B covers it, then on A's lower finger
    assert frames[0].object[2] == pytest.approx(0.5 * cfg.cube_size, abs=1e-4)
    for f in frames:
        with load_scene(cfg, f.index, frames=frames) as scene:
            assert not scene.problem.collision.in_collision(scene.problem.start[None])[0]
            assert scene.info["caged"] == bool(caged[f.index])
            assert scene.reference is None
            assert (scene.reference_note == C.CAGE_NOTE) == bool(caged[f.index])


def test_a_finer_grid_proves_the_same_cages(cfg, frames):
    fine = replace(cfg, cage_grid=0.0015)
    for i in (4, 15, 16):  # the first and last proved cage, the first open frame
        f = frames[i]
        assert C.ball_caged(fine, dict(f.obstacles), f.object[:3]) == bool(f.params["caged"])


@pytest.mark.slow
def test_a_long_search_finds_no_way_out_of_the_cage(cfg, frames):
    with load_scene(cfg, "B", frames=frames) as scene:
        p = scene.problem
        assert not any(p.certify(s).valid for s in p.seed_paths)
        r = estimate("optimal", p, budget=Budget(time_s=120, iterations=600), seed=0,
                     seed_path=True, settings=PlannerSettings(samples_per_batch=200))
        assert r.escape_energy == np.inf
        assert not r.certified
        assert r.path is None


def test_open_frames_escape_at_their_independent_values(cfg, frames):
    """A: the cube slides off the open side of A's palm, E never rises: exactly 0.
    3 (B's fingers past the cube's top, B's palm high): over A's 25 mm fingers, at most
    the 3 cm lift of the scripted escape, m g 0.03, and more than nothing. D (B opened
    4.5 cm): the cube drops off A's lower finger: exactly 0."""
    mg = cfg.cube_mass * cfg.g
    kw = dict(budget=Budget(time_s=120, iterations=100), seed=0, seed_path=True,
              settings=PlannerSettings(samples_per_batch=100))
    for frame, low, high in (("A", 0.0, 0.0), (3, 1e-3, mg * 0.03), ("D", 0.0, 0.0)):
        with load_scene(cfg, frame, frames=frames) as scene:
            r = estimate("optimal", scene.problem, **kw)
            assert r.certified
            assert low - 1e-12 <= r.escape_energy <= high + 1e-12, (frame, r.escape_energy)


def test_cage_results_are_never_a_number_in_the_tables(cfg, frames):
    from sfx.studies.additional import CAGE_LABEL, status

    assert status(np.inf, True) == CAGE_LABEL + "; caged (proved: inscribed ball)"
    assert status(np.inf, False) == CAGE_LABEL
    assert CAGE_LABEL == "suspected cage (no certified path within budget)"
    assert status(0.0123, False) == "certified"


@pytest.mark.parametrize(("override", "field"), [
    ("scenario.finger_a_length=0.06", "scenario.finger_a_length"),
    ("scenario.palm_size=[0.09,0.07,0.02]", "scenario.palm_size"),
    ("scenario.finger_width=0.06", "scenario.finger_width"),
    ("scenario.cube_mass=0", "scenario.cube_mass"),
    ("scenario.n_approach=1", "scenario.n_approach"),
])
def test_bad_input_names_the_field(override, field):
    cfg = compose(["scenario=cube", override]).scenario
    with pytest.raises(InvalidConfig, match=field.replace(".", r"\.")):
        C.check(cfg)
