"""The roadmap estimator end to end: certified, deterministic, near known escape energies.

Budgets are sample counts (``budget.iterations``) with a generous wall-time safety net, so
every number here is reproducible on a loaded machine; what each asserts:

* a fixed seed and sample budget give bit-identical results (energy, path, traces'
  counts), through :func:`estimate` and through the command line (``force=true``);
* the 2D fixed instance: within 1 % of the exact 0.85 J and never below it; random
  instances never below the grid's certified lower bound;
* a rigid ball in a cup (SE(3)) within 1 % of m g (h + r - z0), the strap on a rod (an
  open band) within 2 % of its closed form, neither below;
* hook frame B within 1.5 % of its exact per-frame value at 15 000 samples, never below;
* the fish (a 15-DoF chain) at D certified and above the certified cup lower bound; the
  band (n_b = 5) certified from a seed path, refined, below the paper's upper bound;
* a collision test without a compiled kernel, or a model without a compiled energy,
  falls back to batched calls and the result says so;
* compilation happens before the clock and is reported;
* bad settings fail naming the field.
"""

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sfx.config import compose
from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.estimators.grid import lower_bound
from sfx.estimators.roadmap import RoadmapEstimator
from sfx.roadmap import run_roadmap
from sfx.scenarios import load_scene
from sfx.scenarios.ellipses import FIXED_INSTANCE_ESCAPE_ENERGY, make_problem, random_instance
from sfx.scenarios.toys import ball_in_cup, strap_on_rod

REPO = Path(__file__).resolve().parents[2]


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
    assert a.iterations == 2000
    assert a.escape_energy == b.escape_energy
    assert np.array_equal(a.path, b.path)
    assert _counts(a) == _counts(b)
    assert a.n_validity_checks == b.n_validity_checks
    assert a.notes["fallback"] == ""
    assert a.notes["compiled"]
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
        run = run_roadmap(scene.problem, RoadmapEstimator(), budget=_budget(15000), seed=0)
        r, stats = run.result, run.stats
        assert r.certified
        assert stats.compiled
        ref = scene.reference  # exact per frame (a certified lower bound too)
        assert ref * (1 - 1e-6) <= r.escape_energy <= 1.015 * ref
        assert stats.samples == 15000
        assert stats.nodes > 5000
        # compiled before the clock: the trace's times and the wall time exclude it
        assert r.notes["compile_s"] == pytest.approx(stats.compile_s, abs=1e-4)
        assert r.wall_time_s == pytest.approx(stats.roadmap_s + stats.seed_s, abs=1e-6)
    finally:
        scene.close()


def _test_module(name: str, *where: str):
    """Another test file of the suite as a module (its helpers), imported once."""
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, REPO.joinpath("tests", *where))
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    return sys.modules[name]


def test_fish_is_certified_above_the_cup_lower_bound():
    fish = _test_module("test_fish", "scenarios", "test_fish.py")
    scene = load_scene(fish.CFG, "D")
    try:
        lb = fish.cup_lower_bound(scene.frame)
        r = estimate("roadmap", scene.problem, seed=0, budget=_budget(3000), seed_path=True)
        assert r.certified
        assert math.isfinite(r.escape_energy)
        assert lb > 0.5
        assert r.escape_energy >= lb - 1e-9
        assert r.escape_energy < 5.0  # below lifting the whole fish 0.5 m
    finally:
        scene.close()


@pytest.mark.slow
def test_band_from_a_seed_path_refined_below_the_paper_reference():
    scene = load_scene(compose(["scenario=band"]).scenario, "n5")
    cfg = RoadmapEstimator(seed_path=True, refine=0.05)
    try:
        run = run_roadmap(scene.problem, cfg, budget=_budget(80000), seed=0)
        r = run.result
        assert r.certified
        assert run.stats.compiled
        assert r.escape_energy <= scene.reference  # the paper's value is an upper bound
        assert r.escape_energy > 0.5 * scene.reference
        again = run_roadmap(scene.problem, cfg, budget=_budget(80000), seed=0).result
        assert again.escape_energy == r.escape_energy  # refinement is deterministic too
    finally:
        scene.close()


def test_band_from_a_seed_path_is_certified_and_refined():
    """The band's seed path enters the roadmap (its certified cost bounds the result)
    and refinement spends its share of the samples."""
    from sfx.seeds import best_seed

    scene = load_scene(compose(["scenario=band"]).scenario, "n5")
    try:
        p = scene.problem
        seed_cost = p.certify(best_seed(p, seed=0)).cost
        run = run_roadmap(p, RoadmapEstimator(seed_path=True, refine=0.2),
                          budget=_budget(5000), seed=0)
        assert run.result.certified
        assert run.stats.samples == 4000  # 20 % of the budget went to refinement
        assert run.stats.refine_s > 0
        assert run.result.escape_energy <= seed_cost + 1e-12
        assert run.result.bound_trace[0][1] <= seed_cost + 1e-12  # the seed was a path
    finally:
        scene.close()


def test_a_seed_path_of_zero_cost_ends_the_run():
    """Mask frame 0 (the strap slack, its scripted removal certifies 0 J): nothing can be
    lower, so the roadmap stops after its first pass instead of drawing the budget."""
    scene = load_scene(compose(["scenario=mask"]).scenario, 0)
    try:
        run = run_roadmap(scene.problem, RoadmapEstimator(seed_path=True, refine=0.5),
                          budget=_budget(400000), seed=0)
        assert run.result.certified
        assert abs(run.result.escape_energy) <= 1e-12
        assert run.stats.samples == 0  # the first pass certified the seed: no batch drawn
        assert run.stats.refine_s == 0.0
    finally:
        scene.close()


def test_without_a_compiled_kernel_falls_back_to_batched_calls():
    from sfx.collision import make_collision

    toy = ball_in_cup()
    try:
        toy.problem.collision = make_collision(toy.problem.model, toy.world, "pybullet")
        run = run_roadmap(toy.problem, RoadmapEstimator(), budget=_budget(1000), seed=0)
        r, stats = run.result, run.stats
        assert not stats.compiled
        assert stats.collision == "RigidCollision"
        assert "batched in_collision calls" in r.notes["fallback"]
        assert not r.notes["compiled"]
        assert r.certified
        assert toy.escape_energy * (1 - 1e-3) <= r.escape_energy <= 1.05 * toy.escape_energy
    finally:
        toy.close()


def test_a_model_without_a_compiled_energy_falls_back_too():
    """The worked example of a new model (tests/objects/test_new_model.py) has no
    compiled energy: the roadmap plans it with batched ``model.energy`` calls."""
    from sfx.collision.capsules import CapsuleWorld

    ex = _test_module("test_new_model", "objects", "test_new_model.py")

    model = ex.SpringPoint(k=0.0)
    problem = ex.problem_of(model, CapsuleWorld(ex.cup_capsules(), model))
    run = run_roadmap(problem, RoadmapEstimator(), budget=_budget(3000), seed=0)
    r = run.result
    assert "SpringPoint has no compiled energy" in r.notes["fallback"]
    assert run.stats.compiled is False
    exact = ex.WALL + ex.R - 0.05
    assert r.certified
    assert exact - 1e-9 <= r.escape_energy <= 1.05 * exact


def test_dense_edges_pass_the_certificate_first_time():
    """With ``dense_edges`` every forest edge is checked where the certificate checks."""
    scene = load_scene(compose(["scenario=hook"]).scenario, "B")
    try:
        run = run_roadmap(scene.problem, RoadmapEstimator(dense_edges=True),
                          budget=_budget(3000), seed=1)
        assert run.result.certified
        assert run.stats.certificates >= 1
        assert run.stats.certificate_failures == 0
    finally:
        scene.close()


@pytest.mark.parametrize(("field", "value"), [
    ("samples_per_batch", 0), ("k_factor", 0.0), ("local_fraction", 1.5),
    ("neighbour_slack", 0.5), ("goal_samples", 0), ("sigma_min", -1.0), ("k_max", 2.5),
    ("refine", 1.0), ("gamma", 0.1), ("block_fraction", 1.5), ("block_fraction", -0.1)])
def test_bad_settings_name_the_field(fixed_problem, field, value):
    with pytest.raises(InvalidConfig, match=f"estimator.{field}"):
        estimate("roadmap", fixed_problem, **{field: value})


def test_sigma_max_below_sigma_min_is_refused(fixed_problem):
    with pytest.raises(InvalidConfig, match="estimator.sigma_max.*sigma_min"):
        estimate("roadmap", fixed_problem, sigma_min=0.1, sigma_max=0.01)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "sfx.run", *args], cwd=REPO,
                          capture_output=True, text=True, timeout=300)


def _twice_from_the_command_line(tmp_path, samples: int, *scenario: str) -> tuple[dict, dict]:
    """``estimator=roadmap`` from the command line, twice with ``force=true``: both stored
    results agree bit for bit (energy, path, counts)."""
    args = [*scenario, "estimator=roadmap", f"budget.iterations={samples}",
            f"store={tmp_path}/s", "force=true"]
    runs = []
    for i in range(2):
        p = _cli(*args, f"hydra.run.dir={tmp_path}/run{i}")
        assert p.returncode == 0, p.stderr
        assert "roadmap seed=0: escape_energy=" in p.stdout
        runs.append((json.loads((tmp_path / f"run{i}" / "result.json").read_text()),
                     (tmp_path / f"run{i}" / "path.csv").read_text()))
    (a, pa), (b, pb) = runs
    assert a["certified"]
    assert a["config_hash"] == b["config_hash"]
    for key in ("escape_energy", "iterations", "n_validity_checks", "n_motion_checks",
                "planner_cost"):
        assert a[key] == b[key], key
    assert [row[1:] for row in a["trace"]] == [row[1:] for row in b["trace"]]
    assert pa == pb
    assert a["notes"]["fallback"] == ""
    assert a["iterations"] == samples
    return a, b


def test_the_command_line_runs_it_bit_identically(tmp_path):
    cfg = compose(["estimator=roadmap"])
    assert isinstance(cfg.estimator, RoadmapEstimator)
    a, _ = _twice_from_the_command_line(tmp_path, 2000, "scenario=ellipses")
    assert FIXED_INSTANCE_ESCAPE_ENERGY - 1e-9 <= a["escape_energy"]


@pytest.mark.slow
def test_the_issue_command_is_bit_identical_and_close(tmp_path):
    """The issue's command: ``scenario=hook frame=B estimator=roadmap
    budget.iterations=20000``, rerun with ``force=true``; within 1 % of the exact value."""
    a, _ = _twice_from_the_command_line(tmp_path, 20000, "scenario=hook", "frame=B")
    assert a["reference"] * (1 - 1e-6) <= a["escape_energy"] <= 1.01 * a["reference"]


def test_block_moves_lower_the_mask_strap_at_d():
    """Mask D (frame 43) from its seed path at 100 000 samples, seed 0: with every local
    sample a block move (a few strap points moved, the rest held) the certified cost is
    lower than with every point moved: 0.03088 J against 0.03569 J (the runs are
    bit-identical for a seed and a sample budget; the best-known value is 0.0288 J)."""
    scene = load_scene(compose(["scenario=mask"]).scenario, 43)
    try:
        e = {b: run_roadmap(scene.problem, RoadmapEstimator(seed_path=True, block_fraction=b),
                            budget=_budget(100000), seed=0).result for b in (0.0, 1.0)}
        assert e[0.0].certified
        assert e[1.0].certified
        assert e[1.0].escape_energy == pytest.approx(0.03088064281471, rel=1e-9)
        assert e[0.0].escape_energy == pytest.approx(0.03569012287468742, rel=1e-9)
    finally:
        scene.close()
