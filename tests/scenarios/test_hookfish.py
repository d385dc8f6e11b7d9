"""The fish on the fishing hook: frames, geometry against independent computations, the
analytic bound attained by x*_max, frames solved against it, bad input."""

from dataclasses import replace

import numpy as np
import pytest

from sfx.collision import make_collision
from sfx.config import compose
from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.geometry import inside_any, mass_properties
from sfx.planning import PlannerSettings
from sfx.scenarios import frames_of, load_scene
from sfx.scenarios import hookfish as H


@pytest.fixture(scope="module")
def cfg():
    return compose(["scenario=hookfish"]).scenario


@pytest.fixture(scope="module")
def frames(cfg):
    return frames_of(cfg)


def test_frames_lift_the_fish_off_the_table(cfg, frames):
    assert len(frames) == cfg.n_frames == 16
    labels = {f.label: f.index for f in frames if f.label}
    assert set(labels) == set("ABCD")
    assert labels["A"] == 0
    assert labels["D"] == 15
    a = frames[0]
    np.testing.assert_allclose(a.object[3:], [0, 0, 0, 1], atol=1e-9)  # lying on its side
    assert a.params["lowest_z"] == pytest.approx(0.001, abs=1e-4)
    c = labels["C"]
    assert all(f.params["lowest_z"] > H.OFF_TABLE for f in frames.frames[c:])  # hanging
    assert all(f.params["lowest_z"] <= H.OFF_TABLE for f in frames.frames[:c])  # tail down
    assert frames[15].params["hook_z"] == pytest.approx(
        H.first_hook_pose(cfg)[2] + cfg.lift_height, abs=1e-3)
    assert max(f.params["nudge"] for f in frames) < 1e-3  # pybullet's overlaps are small


def test_the_loop_hole_is_free_of_the_body_and_the_com_is_right(cfg):
    shapes, centre = H.fish_shapes(cfg), H.loop_centre(cfg)
    hole = cfg.loop_radius * np.cos(np.pi / cfg.loop_segments) - cfg.loop_tube  # chords
    rng = np.random.default_rng(0)
    r, t = hole * np.sqrt(rng.random(4000)), rng.uniform(0, 2 * np.pi, 4000)
    # the loop's plane is the fish's frontal plane (local xz)
    pts = centre + np.stack([r * np.cos(t), np.zeros_like(r), r * np.sin(t)], 1)
    assert not inside_any(shapes, pts).any()
    ring = centre + np.array([[cfg.loop_radius, 0, 0], [0, 0, cfg.loop_radius]])
    assert inside_any(shapes, ring).all()  # and the ring is there
    com, _ = mass_properties(list(shapes), cfg.fish_mass, step=1.3e-3)  # a finer, other grid
    assert np.linalg.norm(com) < 5e-4


def test_critical_height_is_where_the_upright_loop_clears_the_point(cfg, frames):
    """x*_max: the closed form z_t - R + c / cos(pi / n) against a bisection on the loop's
    height with the exact capsule test of the whole fish."""
    f = frames[15]
    hook = f.obstacles["hook"]
    m = H.model(cfg)
    world = H.make_world(cfg, hook)
    col = make_collision(m, world, "primitives")
    lo, hi = -3e-3, 3e-3  # lower: the point cuts the loop; higher: clear
    assert col.in_collision(H.x_star(cfg, hook, lo)[None])[0]
    assert not col.in_collision(H.x_star(cfg, hook, hi)[None])[0]
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if col.in_collision(H.x_star(cfg, hook, mid)[None])[0] else (lo, mid)
    assert abs(hi) < 1e-9
    world.close()


def test_hanging_frames_have_the_exact_reference(cfg, frames):
    c = next(f.index for f in frames if f.label == "C")
    mg = cfg.fish_mass * cfg.g
    for i in (c, 15):
        with load_scene(cfg, i, frames=frames) as scene:
            assert scene.info["reference_exact"]
            assert scene.reference == pytest.approx(scene.info["lower_bound"])
            assert scene.info["reference_path_cost"] - scene.reference <= 1.5 * mg * cfg.path_margin
            assert 0.05 < scene.reference < 0.1  # J: the fish lifted by ~2 cm
            assert scene.info["pure_lift"] >= scene.reference


def test_solving_a_hanging_frame_against_the_exact_bound(cfg, frames):
    """Frame D: the tuned default (seeds + refinement, fixed iterations) certifies within
    2 mg path_margin of the exact value; seeded by the lift-and-slide escape only, it
    stays between the bound and that escape."""
    mg = cfg.fish_mass * cfg.g
    with load_scene(cfg, "D", frames=frames) as scene:
        p, lb = scene.problem, scene.info["lower_bound"]
        kw = dict(budget=Budget(time_s=120, iterations=300), seed=0, seed_path=True,
                  refine=0.5, settings=PlannerSettings(samples_per_batch=100))
        r = estimate("optimal", p, **kw)
        assert r.certified
        assert lb - 1e-12 <= r.escape_energy <= lb + 2 * mg * cfg.path_margin
        q = replace(p, seed_paths=(scene.info["pure_lift_path"],))
        r = estimate("optimal", q, **kw)
        assert r.certified
        assert lb - 1e-12 <= r.escape_energy <= scene.info["pure_lift"] + 1e-12


def test_a_table_frame_certifies_above_its_bound(cfg, frames):
    with load_scene(cfg, "A", frames=frames) as scene:
        assert scene.reference is None
        assert scene.info["lower_bound"] == 0.0
        r = estimate("optimal", scene.problem, budget=Budget(time_s=120, iterations=200),
                     seed=0, seed_path=True, settings=PlannerSettings(samples_per_batch=100))
        assert r.certified
        assert 0.0 <= r.escape_energy <= scene.info["pure_lift"] + 1e-12


@pytest.mark.parametrize(("override", "field"), [
    ("scenario.loop_tube=0.01", "scenario.loop_tube"),
    ("scenario.bend_radius=0.004", "scenario.bend_radius"),
    ("scenario.tip_height=0.03", "scenario.tip_height"),
    ("scenario.loop_radius=0.03", "scenario.loop_radius"),
    ("scenario.loop_segments=20", "scenario.loop_segments"),
    ("scenario.fish_mass=0", "scenario.fish_mass"),
])
def test_bad_input_names_the_field(override, field):
    cfg = compose(["scenario=hookfish", override]).scenario
    with pytest.raises(InvalidConfig, match=field.replace(".", r"\.")):
        H.check(cfg)
