"""The roadmap estimator end to end: certified, deterministic, near known escape energies.

Budgets are sample counts (``budget.iterations``) with a generous wall-time safety net, so
every number here is reproducible on a loaded machine; what each asserts:

* a fixed seed and sample budget give bit-identical results (energy, path, traces' counts);
* the 2D fixed instance: within 1 % of the exact 0.85 J and never below it; random
  instances never below the grid's certified lower bound;
* a rigid ball in a cup (SE(3)) within 1 % of m g (h + r - z0), the strap on a rod (an
  open band) within 2 % of its closed form, neither below;
* hook frame B within 1.5 % of its exact per-frame value at 15 000 samples, never below;
* the fish (a 15-DoF chain) at D certified and above the certified cup lower bound; the
  band (n_b = 5) certified from a seed path, refined, below the paper's upper bound;
* a collision test without a compiled kernel falls back to batched calls and says so;
* bad settings fail naming the field.
"""

import math

import numpy as np
import pytest

import sfx.roadmap  # noqa: F401 (registers estimator=roadmap)
from sfx.config import compose
from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.estimators.grid import lower_bound
from sfx.roadmap import RoadmapSettings, run_roadmap
from sfx.scenarios import load_scene
from sfx.scenarios.ellipses import FIXED_INSTANCE_ESCAPE_ENERGY, make_problem, random_instance
from sfx.scenarios.toys import ball_in_cup, strap_on_rod


def _budget(samples: int) -> Budget:
    return Budget(time_s=300.0, iterations=samples)


def _counts(result) -> list:
    return [(it, c) for _, it, c in result.trace]


def test_fixed_seed_and_budget_are_bit_identical():
    p = make_problem()
    a = estimate("roadmap", p, seed=3, budget=_budget(2000))
    b = estimate("roadmap", p, seed=3, budget=_budget(2000))
    assert a.certified
    assert a.estimator == "roadmap"
    assert a.planner is None
    assert a.escape_energy == b.escape_energy
    assert np.array_equal(a.path, b.path)
    assert _counts(a) == _counts(b)
    assert a.n_validity_checks == b.n_validity_checks
    c = estimate("roadmap", p, seed=4, budget=_budget(2000))
    assert _counts(c) != _counts(a)  # the seed matters


def test_fixed_instance_within_one_percent_never_below():
    p = make_problem()
    for seed in range(5):
        r = estimate("roadmap", p, seed=seed, budget=_budget(3000))
        assert r.certified
        assert FIXED_INSTANCE_ESCAPE_ENERGY - 1e-9 <= r.escape_energy
        assert r.escape_energy <= 1.01 * FIXED_INSTANCE_ESCAPE_ENERGY
        # the anytime bound trace only falls and ends at the result
        costs = [c for _, c in r.bound_trace]
        assert costs == sorted(costs, reverse=True)
        assert costs[-1] == r.escape_energy


@pytest.mark.parametrize("instance", [0, 1, 2])
def test_random_instances_never_below_the_grid_lower_bound(instance):
    p = make_problem(random_instance(instance))
    lb = lower_bound(p, 400)
    for seed in range(2):
        r = estimate("roadmap", p, seed=seed, budget=_budget(3000))
        assert r.certified
        assert r.escape_energy >= lb - 1e-12
        assert r.escape_energy <= lb + 0.05  # and close (the grid's cells are 2.5 mm)


def test_ball_in_cup_within_one_percent():
    toy = ball_in_cup()
    try:
        for seed in range(2):
            r = estimate("roadmap", toy.problem, seed=seed, budget=_budget(8000))
            assert r.certified
            assert toy.escape_energy * (1 - 1e-3) <= r.escape_energy <= 1.01 * toy.escape_energy
    finally:
        toy.close()


def test_strap_on_rod_within_two_percent():
    toy = strap_on_rod()
    for seed in range(2):
        r = estimate("roadmap", toy.problem, seed=seed, budget=_budget(20000))
        assert r.certified
        assert toy.escape_energy * (1 - 2e-3) <= r.escape_energy <= 1.02 * toy.escape_energy


def test_hook_frame_b_within_one_and_a_half_percent():
    scene = load_scene(compose(["scenario=hook"]).scenario, "B")
    try:
        r, stats, _ = run_roadmap(scene.problem, budget=_budget(15000), seed=0)
        assert r.certified
        assert stats.compiled
        ref = scene.reference  # exact per frame (a certified lower bound too)
        assert ref * (1 - 1e-6) <= r.escape_energy <= 1.015 * ref
        assert stats.samples == 15000
        assert stats.nodes > 5000
    finally:
        scene.close()


def test_fish_is_certified_above_the_cup_lower_bound():
    from test_scenario_fish import CFG, cup_lower_bound

    scene = load_scene(CFG, "D")
    try:
        lb = cup_lower_bound(scene.frame)
        r = estimate("roadmap", scene.problem, seed=0, budget=_budget(3000), seed_path=True)
        assert r.certified
        assert math.isfinite(r.escape_energy)
        assert lb > 0.5
        assert r.escape_energy >= lb - 1e-9
        assert r.escape_energy < 5.0  # below lifting the whole fish 0.5 m
    finally:
        scene.close()


def test_band_from_a_seed_path_refined_below_the_paper_reference():
    scene = load_scene(compose(["scenario=band"]).scenario, "n5")
    try:
        r, stats, _ = run_roadmap(scene.problem, budget=_budget(80000), seed=0, seed_path=True,
                                  refine=0.05)
        assert r.certified
        assert stats.compiled
        assert r.escape_energy <= scene.reference  # the paper's value is an upper bound
        assert r.escape_energy > 0.5 * scene.reference
        again = run_roadmap(scene.problem, budget=_budget(80000), seed=0, seed_path=True,
                            refine=0.05)[0]
        assert again.escape_energy == r.escape_energy  # refinement is deterministic too
    finally:
        scene.close()


def test_without_a_compiled_kernel_falls_back_to_batched_calls():
    from sfx.collision import collision_for

    toy = ball_in_cup()
    try:
        toy.problem.collision = collision_for(toy.problem.model, toy.world, backend="pybullet")
        r, stats, _ = run_roadmap(toy.problem, budget=_budget(1500), seed=0)
        assert r.planner == "batched"
        assert not stats.compiled
        assert stats.backend == "RigidCollision"
        assert r.certified
        assert toy.escape_energy * (1 - 1e-3) <= r.escape_energy <= 1.05 * toy.escape_energy
    finally:
        toy.close()


def test_dense_edges_pass_the_certificate_first_time():
    """With ``dense_edges`` every forest edge is checked where the certificate checks."""
    scene = load_scene(compose(["scenario=hook"]).scenario, "B")
    try:
        r, stats, _ = run_roadmap(scene.problem, budget=_budget(3000), seed=1,
                                  settings=RoadmapSettings(dense_edges=True))
        assert r.certified
        assert stats.certificates >= 1
        assert stats.certificate_failures == 0
    finally:
        scene.close()


@pytest.mark.parametrize(("field", "value"), [
    ("samples_per_batch", 0), ("k_factor", 0.0), ("local_fraction", 1.5),
    ("neighbour_slack", 0.5), ("goal_samples", 0), ("sigma_min", -1.0)])
def test_bad_settings_name_the_field(field, value):
    with pytest.raises(InvalidConfig, match=f"estimator.{field}"):
        RoadmapSettings(**{field: value})


def test_gamma_and_refine_are_checked():
    p = make_problem()
    with pytest.raises(InvalidConfig, match="estimator.gamma"):
        estimate("roadmap", p, gamma=0.1)
    with pytest.raises(InvalidConfig, match="estimator.refine"):
        estimate("roadmap", p, refine=1.0)
