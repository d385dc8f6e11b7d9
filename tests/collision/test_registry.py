"""The backend registry: names, errors, switching by a config key, and a new backend in
one module plus one registry line (worked example)."""

import numpy as np
import pytest

from sfx.collision import BACKENDS, Collision, CollisionBase, make_collision, register_backend
from sfx.collision.base import UnsupportedBackend
from sfx.config import compose
from sfx.errors import InvalidConfig, UnknownName
from sfx.scenarios import load_scene


def test_unknown_backend_lists_the_valid_names():
    with pytest.raises(UnknownName, match="valid collision backends are: auto, capsules, "
                                          "ellipses, frustum, planar, polylines, "
                                          "primitives, pybullet"):
        make_collision(None, None, "fcl")


def test_a_backend_that_cannot_test_the_model_says_why():
    with pytest.raises(InvalidConfig, match=r"scenario.collision = 'frustum'.*Frustum obstacle"):
        load_scene(compose(["scenario=hook", "scenario.collision=frustum"]).scenario, "B")


@pytest.mark.parametrize(("scenario", "frame", "default", "other"), [
    ("hook", "B", "PrimitiveRigidCollision", "RigidCollision"),
    ("band", "n4", "FrustumCollision", "BandCollision"),
    ("mask", 43, "CapsuleWorld", "BandCollision"),
    ("fish", "B", "PrimitiveChainCollision", "ChainCollision"),
])
def test_switching_backends_is_a_config_key(scenario, frame, default, other):
    """Worked example: ``scenario.collision=pybullet`` and nothing else."""
    cfg = compose([f"scenario={scenario}"]).scenario
    with load_scene(cfg, frame) as a:
        assert type(a.problem.collision).__name__ == default
        x = a.problem.start
        assert not a.problem.collision.in_collision(x[None])[0]
    cfg = compose([f"scenario={scenario}", "scenario.collision=pybullet"]).scenario
    with load_scene(cfg, frame) as b:
        assert type(b.problem.collision).__name__ == other
        assert isinstance(b.problem.collision, Collision)
        assert not b.problem.collision.in_collision(x[None])[0]


class HalfSpaceCollision(CollisionBase):
    """A new backend (would be its own module, e.g. sfx/collision/halfspace.py): every
    anchor point of the object must stay above the plane z = ``floor`` (m)."""

    def __init__(self, model, floor: float) -> None:
        self.model, self.floor = model, float(floor)
        self._min_feature = 1.0

    def in_collision(self, x):
        x = np.atleast_2d(x)
        self.n_queries += len(x)
        return self.model.anchors(x)[..., 2].min(axis=-1) < self.floor

    def motion_free(self, a, b):  # exact: the anchors move linearly, the plane is convex
        return bool(not self.in_collision(a[None])[0] and not self.in_collision(b[None])[0])


def halfspace(model, world):
    """The backend's factory: ``world`` is the floor height (a number)."""
    if not isinstance(world, int | float):
        raise UnsupportedBackend("halfspace: the world is a floor height (m)")
    return HalfSpaceCollision(model, world)


def test_a_new_backend_is_one_module_and_one_registry_line():
    from sfx.objects import PointMass
    from sfx.problem import EscapeProblem, GoalRegion

    register_backend("halfspace", halfspace)  # the registry line (or an entry in BACKENDS)
    try:
        model = PointMass(dim=3)
        collision = make_collision(model, -0.1, "halfspace")
        assert isinstance(collision, Collision)
        p = EscapeProblem(model, collision, low=np.array([-1, -1, -1.0]),
                          high=np.array([1, 1, 1.0]), start=np.zeros(3),
                          goal=GoalRegion((0.5, -0.1, -0.1), (0.6, 0.1, 0.0)), resolution=0.01)
        ok, e = p.edge(np.zeros(3), np.array([0.5, 0, -0.05]))
        assert ok
        assert e == pytest.approx(0.0)
        assert not p.edge(np.zeros(3), np.array([0.5, 0, -0.2]))[0]
        with pytest.raises(InvalidConfig, match="halfspace: the world is a floor height"):
            make_collision(model, "not a number", "halfspace")
    finally:
        BACKENDS.pop("halfspace")
