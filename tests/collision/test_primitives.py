"""The compiled primitive kernels (sfx.primitives) against pybullet and exact numpy."""

import numpy as np
import pytest

from sfx.collision import collision_for
from sfx.config import compose
from sfx.errors import InvalidConfig, UnknownName
from sfx.geometry import Box, Capsule, Pose, Sphere
from sfx.models import RigidBody
from sfx.primitives import PrimitiveRigidCollision, segment_box_d2
from sfx.scenarios import load_scene
from sfx.world import CollisionWorld


def _point_box_d(p, he):
    return np.linalg.norm(np.maximum(np.abs(p) - he, 0.0), axis=-1)


def test_segment_box_distance_is_exact():
    """Against a dense numpy minimisation along the segment (the distance is convex in t)."""
    rng = np.random.default_rng(3)
    he = np.array([0.3, 0.1, 0.2])
    t = np.linspace(0.0, 1.0, 20001)[:, None]
    worst = 0.0
    for _ in range(300):
        a, b = rng.uniform(-0.6, 0.6, 3), rng.uniform(-0.6, 0.6, 3)
        dense = _point_box_d(a + t * (b - a), he).min()
        exact = np.sqrt(segment_box_d2(a, b, he))
        assert exact <= dense + 1e-12
        worst = max(worst, dense - exact)
    # the dense grid's step is 1.7e-4 m at most: its minimum is within that of the exact one
    assert worst < 2e-4


def test_hook_kernel_agrees_with_pybullet_on_every_pose():
    scene = load_scene(compose(["scenario=hook"]).scenario, "B")
    pr = scene.problem
    assert isinstance(pr.collision, PrimitiveRigidCollision)  # the default on the hook
    pyb = collision_for(pr.model, scene.world, backend="pybullet")
    rng = np.random.default_rng(0)
    x = np.tile(pr.start, (4000, 1))
    x[:, :3] += rng.normal(0.0, 0.03, (4000, 3))
    q = x[:, 3:7] + rng.normal(0.0, 0.3, (4000, 4))
    x[:, 3:7] = q / np.linalg.norm(q, axis=1, keepdims=True)
    a, b = pyb.in_collision(x), pr.collision.in_collision(x)
    assert 0.2 < b.mean() < 0.8  # both answers occur
    assert np.array_equal(a, b)
    assert pr.collision.in_collision(x[7]) == b[7]  # the single-state path
    scene.close()


def test_fish_chain_kernel_agrees_with_pybullet():
    from sfx.primitives import PrimitiveChainCollision
    from sfx.scenarios.fish import FishCollision

    scene = load_scene(compose(["scenario=fish"]).scenario, "D")
    pr = scene.problem
    assert isinstance(pr.collision, PrimitiveChainCollision)
    pyb = FishCollision(scene.world, pr.model)
    rng = np.random.default_rng(2)
    x = np.tile(pr.start, (2000, 1))
    x[:, :3] += rng.normal(0.0, 0.02, (2000, 3))
    q = x[:, 3:7] + rng.normal(0.0, 0.1, (2000, 4))
    x[:, 3:7] = q / np.linalg.norm(q, axis=1, keepdims=True)
    x[:, 7:] += rng.normal(0.0, 0.3, (2000, x.shape[1] - 7))
    a, b = pyb.in_collision(x), pr.collision.in_collision(x)
    assert 0.3 < b.mean() < 0.99
    assert np.array_equal(a, b)
    assert not pr.collision.in_collision(pr.start)[0]
    scene.close()


def test_boxes_and_spheres_against_exact_distances():
    """A capsule object among a rotated box and a sphere: flags equal the exact test."""
    world = CollisionWorld()
    qz = (0.0, 0.0, np.sin(0.3), np.cos(0.3))
    box = Box((0.2, 0.05, 0.1), pose=Pose((0.1, 0.0, 0.0), qz))
    world.add_obstacle([box, Sphere(0.05, pose=Pose((-0.3, 0.1, 0.0)))], name="o")
    cap = Capsule(0.02, 0.1)
    model = RigidBody(shapes=(cap,), mass=1.0, g=9.81)
    col = PrimitiveRigidCollision(world, model)
    pyb = collision_for(model, world, backend="pybullet")
    rng = np.random.default_rng(1)
    x = np.zeros((3000, 7))
    x[:, :3] = rng.uniform(-0.5, 0.5, (3000, 3))
    q = rng.normal(size=(3000, 4))
    x[:, 3:7] = q / np.linalg.norm(q, axis=1, keepdims=True)
    got = col.in_collision(x)
    # exact: the capsule axis in the box frame vs the box; axis vs the sphere centre
    w, v = x[:, 6], x[:, 3:6]
    axis = 2 * np.einsum("ni,n->ni", np.cross(v, np.cross(v, [0, 0, 1]) + w[:, None] * [0, 0, 1]),
                         np.ones(len(x))) + [0, 0, 1]
    a, b = x[:, :3] - 0.05 * axis, x[:, :3] + 0.05 * axis
    rz = np.array([[np.cos(0.6), -np.sin(0.6), 0], [np.sin(0.6), np.cos(0.6), 0], [0, 0, 1]])
    la, lb = (a - [0.1, 0, 0]) @ rz, (b - [0.1, 0, 0]) @ rz
    t = np.linspace(0, 1, 801)[None, :, None]
    seg = la[:, None] + t * (lb - la)[:, None]
    d_box = _point_box_d(seg, np.array([0.2, 0.05, 0.1])).min(axis=1)
    c = np.array([-0.3, 0.1, 0.0])
    s = np.clip(np.einsum("ni,ni->n", c - a, b - a) / np.einsum("ni,ni->n", b - a, b - a), 0, 1)
    d_sph = np.linalg.norm(a + s[:, None] * (b - a) - c, axis=1)
    exact = (d_box < 0.02) | (d_sph < 0.07)
    clear = (np.abs(d_box - 0.02) > 2e-4) & (np.abs(d_sph - 0.07) > 1e-9)
    assert 0.02 < exact.mean() < 0.5
    assert np.array_equal(got[clear], exact[clear])
    assert np.array_equal(got[clear], pyb.in_collision(x)[clear])
    world.close()


def test_unsupported_shapes_are_refused():
    from sfx.geometry import Cylinder

    world = CollisionWorld()
    world.add_obstacle([Cylinder(0.1, 0.1)], name="c")
    model = RigidBody(shapes=(Sphere(0.05),), mass=1.0, g=9.81)
    with pytest.raises(TypeError, match="capsules/spheres/boxes"):
        PrimitiveRigidCollision(world, model)
    assert not isinstance(collision_for(model, world), PrimitiveRigidCollision)
    with pytest.raises(UnknownName, match="auto, capsules, ellipses, frustum, planar, polylines, "
                                          "primitives, pybullet"):
        collision_for(model, world, backend="fcl")
    with pytest.raises(InvalidConfig, match="scenario.collision = 'primitives'.*obstacles capsules/spheres/boxes"):
        collision_for(model, world, backend="primitives")
    world.close()
