"""The 2D snap lock: frames, geometry against closed forms, the withdrawal sweep's
certified upper bound against the analytic lower bound, one frame solved, bad input."""

import math

import numpy as np
import pytest

from sfx.config import compose
from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.planning import PlannerSettings
from sfx.scenarios import frames_of, load_scene
from sfx.scenarios import snaplock as S


@pytest.fixture(scope="module")
def cfg():
    return compose(["scenario=snaplock"]).scenario


@pytest.fixture(scope="module")
def frames(cfg):
    return frames_of(cfg)


def _polys_touch(a, b):
    """Separating-axis test written out in numpy (touching counts)."""
    for p, q in ((a, b), (b, a)):
        d = np.roll(p, -1, axis=0) - p
        normals = np.stack([d[:, 1], -d[:, 0]], 1)
        lim = np.einsum("ij,ij->i", normals, p)
        if np.any(np.all(q @ normals.T > lim, axis=0)):
            return False
    return True


def test_frames_follow_insert_press_withdraw(cfg, frames):
    assert len(frames) == cfg.n_insert + cfg.n_press + cfg.n_withdraw == 28
    labels = {f.label: f.index for f in frames if f.label}
    assert labels == {"A": 7, "B": 13, "C": 16, "D": 19}
    phases = [f.params["phase"] for f in frames]
    assert phases == [0.0] * 14 + [1.0] * 6 + [2.0] * 8
    b = frames[labels["B"]]
    assert b.object[3] == 0.0  # latched: the barb sits relaxed in the window
    assert b.object[0] == pytest.approx(-cfg.stop_gap)
    assert frames[labels["A"]].object[3] < -0.05  # bent under the lip
    assert frames[labels["D"]].object[3] < frames[labels["A"]].object[3]  # pressed past it
    for f in (frames[0], b):
        with load_scene(cfg, f.index, frames=frames) as scene:
            assert not scene.problem.collision.in_collision(scene.problem.start[None])[0]


def test_arm_limit_is_where_the_arm_touches_the_tongue(cfg):
    """Closed form against a bisection with the polygon test."""
    tongue = S.key_polygons(cfg)[0]
    beam = S.arm_polygons(cfg)[0]
    pivot = np.array([0.0, S.arm_pivot_y(cfg)])

    def touches(a):
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        return _polys_touch(beam @ rot.T + pivot, tongue)

    lo, hi = -0.5, 0.0  # touching at lo, clear at hi
    assert touches(lo)
    assert not touches(hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if touches(mid) else (lo, mid)
    assert S.arm_lower_limit(cfg) == pytest.approx(hi, abs=1e-12)


def test_the_bent_arm_is_the_closed_form_deflection_under_the_lip(cfg, frames):
    """Frame A: the barb's rear top corner B (the highest point of a bent arm) touches
    the ceiling: y_pivot + rho sin(a + beta) = ceiling."""
    bx, by = S.barb_corner(cfg)
    rho, beta = math.hypot(bx, by), math.atan2(by, bx)
    ceiling = S.channel(cfg)[1]
    a = math.asin((ceiling - S.arm_pivot_y(cfg)) / rho) - beta
    f = frames[7]
    assert f.object[3] == pytest.approx(a - S.FRAME_DEFLECTION_MARGIN, abs=1e-9)
    assert f.params["e_start"] == pytest.approx(0.5 * cfg.stiffness * f.object[3] ** 2)


def test_sweep_and_lower_bound_bracket_the_latched_key(cfg, frames):
    with load_scene(cfg, "B", frames=frames) as scene:
        ref, lb = scene.reference, scene.info["lower_bound"]
        assert scene.unit == "mJ"
        assert scene.energy_scale == 1e-3
        assert 0.7e-3 < lb <= ref <= 1.02 * lb  # a tight bracket, ~0.75 mJ
        cert = scene.problem.certify(scene.info["reference_path"])
        assert cert.valid
        assert cert.cost == pytest.approx(ref, abs=1e-15)
    # pressing lowers both; fully pressed, the key slides out for free
    with load_scene(cfg, "C", frames=frames) as c, load_scene(cfg, "D", frames=frames) as d:
        assert c.info["lower_bound"] <= c.reference < ref
        assert d.reference == 0.0
        assert d.info["lower_bound"] == 0.0


def test_solving_the_latched_frame_lands_in_the_bracket(cfg, frames):
    """BIT* seeded by the model's own motions, then mostly bottleneck refinement (the
    tuned default's split), at a fixed iteration budget: a certified value between the
    analytic lower bound and the sweep's upper bound + 20 % (measured: +12 %)."""
    with load_scene(cfg, "B", frames=frames) as scene:
        r = estimate("optimal", scene.problem, budget=Budget(time_s=120, iterations=8000),
                     seed=0, seed_path=True, refine=0.95,
                     settings=PlannerSettings(samples_per_batch=100))
        assert r.certified
        assert scene.info["lower_bound"] - 1e-12 <= r.escape_energy <= 1.2 * scene.reference


def test_inserting_and_fully_pressed_frames_escape_for_free(cfg, frames):
    for label in ("A", "D"):
        with load_scene(cfg, label, frames=frames) as scene:
            assert scene.reference == 0.0
            r = estimate("optimal", scene.problem, budget=Budget(time_s=60, iterations=50),
                         seed=0, seed_path=True, settings=PlannerSettings(samples_per_batch=50))
            assert r.certified
            assert r.escape_energy == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(("override", "field"), [
    ("scenario.arm_length=0.035", "scenario.arm_length"),
    ("scenario.pin_width=0.006", "scenario.pin_width"),
    ("scenario.arm_gap=0.0005", "scenario.arm_gap"),
    ("scenario.ramp_angle_deg=5", "scenario.ramp_angle_deg"),
    ("scenario.n_insert=1", "scenario.n_insert"),
    ("scenario.stiffness=-1", "scenario.stiffness"),
    ("scenario.handle_height=0.008", "scenario.handle_height"),
])
def test_bad_input_names_the_field(override, field):
    cfg = compose(["scenario=snaplock", override]).scenario
    with pytest.raises(InvalidConfig, match=field.replace(".", r"\.")):
        S.check(cfg)
