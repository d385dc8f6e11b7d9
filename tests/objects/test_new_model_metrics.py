"""The displacement metrics of the rope, the star and the planar body (the compiled form
of ``displacement`` that the roadmap estimator reads): equal to ``displacement`` where
the model's bound is a sum (rope, planar body), an upper bound of it for the star (its
bound takes the largest arm's term, the metric sums them)."""

import numpy as np
from scipy.spatial.transform import Rotation

from sfx.objects import ObjectModel
from sfx.objects.planar import PlanarArm, PlanarBody
from sfx.objects.rope import Rope
from sfx.objects.star import Star

SQUARE = np.array([[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01], [-0.01, 0.01]])
BEAM = np.array([[0.0, 0.0], [0.02, 0.0], [0.02, 0.001], [0.0, 0.001]])


def test_rope_metric_is_its_displacement():
    rope = Rope(n_points=6, masses=0.1, segment_length=0.1)
    assert isinstance(rope, ObjectModel)
    rng = np.random.default_rng(3)
    for _ in range(20):
        a, b = rng.normal(size=(2, 18)) * 0.1
        assert rope.metric.distance(rope.space, a, b) == np.float64(rope.displacement(a, b))


def test_planar_metric_is_its_displacement():
    arm = PlanarArm((BEAM,), (0.01, 0.005), 0.5, (-0.4, 0.3))
    body = PlanarBody((SQUARE,), (arm, arm), depth=0.004)
    assert isinstance(body, ObjectModel)
    rng = np.random.default_rng(4)
    for _ in range(20):
        a, b = rng.normal(size=(2, body.space.dim)) * 0.1
        assert abs(body.metric.distance(body.space, a, b) - body.displacement(a, b)) < 1e-12


def test_star_metric_bounds_its_displacement_and_is_tight_for_one_arm():
    star = Star(n_arms=5, spoke=0.02, lengths=(0.03, 0.03), radii=(0.012, 0.009, 0.006),
                body_mass=0.05, link_masses=(0.012, 0.008), limits=(0.6, 0.6), g=10.0)
    assert isinstance(star, ObjectModel)
    rng = np.random.default_rng(5)
    n = star.n_joints
    for _ in range(20):
        a = np.concatenate([rng.normal(size=3) * 0.1, Rotation.random(random_state=rng).as_quat(),
                            rng.uniform(-0.6, 0.6, n)])
        b = np.concatenate([rng.normal(size=3) * 0.1, Rotation.random(random_state=rng).as_quat(),
                            rng.uniform(-0.6, 0.6, n)])
        assert star.metric.distance(star.space, a, b) >= star.displacement(a, b) - 1e-8
        one = a.copy()
        one[7:9] = b[7:9]  # only the first arm's joints move
        assert abs(star.metric.distance(star.space, a, one) - star.displacement(a, one)) < 1e-8  # acos near 1
