"""The fish scenario: exact geometry, the 70 scooping frames, a certified lower bound, BIT*.

What is asserted:

* collision answers of the planning checker (pybullet behind a broad phase) equal an
  independent exact test written here (segment-box and segment-segment distances in
  numpy on link capsules from ``sfx.models.Chain``'s own kinematics) on configurations
  sampled next to every obstacle shape, each shape alone in contact many times;
* every stored frame loads with a valid start (``EscapeProblem.validate``: collision
  free, in bounds, goal below the obstacles), joints within limits, a repair <= 0.2 mm;
  the first frames regenerate identically;
* :func:`cup_lower_bound` (below) never exceeds a sampled shape's energy, lies below the
  certified cost of a scripted escape path over the shovel's front edge and, at D, above
  0.5 J; BIT* (seed 0, <= 10 s) returns a certified energy at least that bound.
"""

import math

import numpy as np
import pytest

from sfx.errors import InvalidConfig
from sfx.estimators import Budget, estimate
from sfx.frames import Frame
from sfx.geometry import Box, Capsule, Pose, aabb
from sfx.models import Chain, quat_rotate, random_quaternions
from sfx.scenarios import fish as F
from sfx.scenarios import frames_of, load_scene

CFG = F.FishScenario()
SHELL = 2e-4  # configurations this close to contact are not compared (m)


@pytest.fixture(scope="module")
def frames():
    return frames_of(CFG)


# ----------------------------------------------------------------- independent exact geometry


def numpy_chain(model: Chain) -> Chain:
    """The same chain with sfx.models' numpy kinematics (not the compiled twin)."""
    return Chain(model.lengths, model.radius, model.masses, model.stiffness, model.limits,
                 model.joint_axis, model.g)


def link_segments(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Capsule axes (N, 10, 3) x 2 of the links: link 0 centred, link j from its joint."""
    m = numpy_chain(F.fish_model(CFG))
    pos, quat = m.link_frames(x)
    ex = quat_rotate(quat, np.broadcast_to([1.0, 0.0, 0.0], pos.shape))
    start = pos.copy()
    start[:, 0] -= 0.5 * m.lengths[0] * ex[:, 0]
    return start, start + np.asarray(m.lengths)[None, :, None] * ex


def seg_box_distance(a: np.ndarray, b: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Exact distance of segments a-b (..., 3), in box coordinates, to boxes of ``half``.

    f(t) = sum_i max(|a_i + t d_i| - h_i, 0)^2 is convex and quadratic between its
    breakpoints |a_i + t d_i| = h_i: its minimum is at 0, 1, a breakpoint or a piece's
    stationary point; all are candidates.
    """
    d = b - a
    with np.errstate(divide="ignore", invalid="ignore"):
        bp = np.concatenate([(half - a) / d, (-half - a) / d], axis=-1)
    bp = np.where(np.isfinite(bp), np.clip(bp, 0.0, 1.0), 0.0)
    knots = np.sort(np.concatenate([np.zeros(a.shape[:-1] + (1,)), bp,
                                    np.ones(a.shape[:-1] + (1,))], axis=-1), axis=-1)
    lo, hi = knots[..., :-1], knots[..., 1:]
    mid = a[..., None, :] + 0.5 * (lo + hi)[..., None] * d[..., None, :]
    sign = np.where(mid > half[..., None, :], 1.0, np.where(mid < -half[..., None, :], -1.0, 0.0))
    c = np.where(sign != 0, a[..., None, :] - sign * half[..., None, :], 0.0)
    dd = np.where(sign != 0, d[..., None, :], 0.0)
    den = (dd * dd).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ts = np.clip(np.where(den > 0, -(c * dd).sum(-1) / den, lo), lo, hi)
    cand = np.concatenate([knots, ts], axis=-1)
    p = a[..., None, :] + cand[..., None] * d[..., None, :]
    f = (np.maximum(np.abs(p) - half[..., None, :], 0.0) ** 2).sum(-1)
    return np.sqrt(f.min(-1))


def point_seg(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    t = np.clip(((p - a) * d).sum(-1) / (d * d).sum(-1), 0.0, 1.0)
    return np.linalg.norm(p - a - t[..., None] * d, axis=-1)


def seg_seg_distance(p1, q1, p2, q2) -> np.ndarray:
    """Exact distance of segments: the convex quadratic's minimum over the unit square
    is its interior stationary point or lies on one of the four edges."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, b = (d1 * d1).sum(-1), (d2 * d2).sum(-1), (d1 * d2).sum(-1)
    c, f = (d1 * r).sum(-1), (d2 * r).sum(-1)
    den = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s, t = (b * f - c * e) / den, (a * f - b * c) / den
    ok = (den > 1e-14 * a * e) & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
    s, t = np.nan_to_num(s)[..., None], np.nan_to_num(t)[..., None]
    inner = np.linalg.norm(r + s * d1 - t * d2, axis=-1)
    edges = np.stack([point_seg(p1, p2, q2), point_seg(q1, p2, q2),
                      point_seg(p2, p1, q1), point_seg(q2, p1, q1)])
    return np.where(ok, np.minimum(inner, edges.min(0)), edges.min(0))


def world_shapes(frame: Frame) -> list[tuple[str, object, Pose]]:
    """Every obstacle shape with its world pose."""
    poses = {"table": Pose(), **{k: Pose.from_array(v) for k, v in frame.obstacles.items()}}
    shapes = {"table": F.table_shapes(CFG), "shovel": F.shovel_shapes(CFG),
              "hand": F.hand_shapes()}
    return [(f"{k}[{i}]", s, poses[k].compose(s.pose)) for k in shapes
            for i, s in enumerate(shapes[k])]


def exact_clearance(x: np.ndarray, frame: Frame) -> np.ndarray:
    """Signed clearance (N, n_shapes): distance of the fish's capsules to each shape."""
    a, b = link_segments(x)
    r = CFG.link_radius
    out = []
    for _, s, pose in world_shapes(frame):
        if isinstance(s, Box):
            inv = np.array(pose.quat) * [-1, -1, -1, 1]
            la = quat_rotate(inv, a - np.asarray(pose.pos))
            lb = quat_rotate(inv, b - np.asarray(pose.pos))
            d = seg_box_distance(la, lb, np.broadcast_to(s.half_extents, la.shape))
            out.append(d.min(-1) - r)
        else:
            assert isinstance(s, Capsule)
            e = pose.apply(np.array([[0, 0, -0.5 * s.length], [0, 0, 0.5 * s.length]]))
            ends = [np.broadcast_to(p, a.shape) for p in e]
            d = seg_seg_distance(a, b, *ends)
            out.append(d.min(-1) - r - s.radius)
    return np.stack(out, axis=1)


def samples_near_shapes(frame: Frame, per_shape: int, rng: np.random.Generator) -> np.ndarray:
    """Fish configurations whose base or a random link passes near each shape."""
    out = []
    for _, s, pose in world_shapes(frame):
        size = s.half_extents if isinstance(s, Box) else (s.radius, s.radius, 0.5 * s.length)
        local = rng.uniform(-1, 1, (per_shape, 3)) * (np.asarray(size) + 0.04)
        if isinstance(s, Box) and max(size) > 0.2:  # the table: near its top face
            local[:, 2] = size[2] + rng.uniform(-0.01, 0.04, per_shape)
        centre = pose.apply(local)
        q = random_quaternions(rng, per_shape)
        joints = rng.uniform(-1, 1, (per_shape, 9)) * np.asarray(CFG.limits)
        x = np.concatenate([centre, q, joints], axis=1)
        # shift the base so that a random link's centre (not always the base) is there
        m = F.fish_model(CFG)
        k = rng.integers(0, 10, per_shape)
        v = m.kinematics(x)[2]
        link_mid = 0.5 * (v[np.arange(per_shape), k] + v[np.arange(per_shape), k + 1])
        x[:, :3] += centre - link_mid
        out.append(x)
    return np.concatenate(out)


@pytest.mark.parametrize("label", ["B", "D"])
def test_collision_matches_exact_geometry(frames, label):
    """0 mismatches away from contact on 3900 configurations next to the 13 shapes (at D
    each shape is the only one in contact >= 8 times: a dropped shape cannot pass)."""
    frame = frames[frames.index_of(label)]
    x = samples_near_shapes(frame, 300, np.random.default_rng(7))
    with load_scene(CFG, label) as scene:
        got = scene.problem.collision.in_collision(x)
    clear = exact_clearance(x, frame)
    far = np.abs(clear.min(1)) > SHELL
    exact = clear.min(1) < 0
    assert np.sum(got[far] != exact[far]) == 0
    assert far.mean() > 0.99
    assert 0.5 < exact.mean() < 0.95
    if label == "D":  # at B the blade lies on the table and is rarely alone
        alone = (clear < -SHELL).sum(1) == 1
        for j, (name, _, _) in enumerate(world_shapes(frame)):
            assert np.sum(alone & (clear[:, j] < -SHELL)) >= 8, name


def test_compiled_kinematics_match_numpy_chain():
    m = F.fish_model(CFG)
    ref = numpy_chain(m)
    rng = np.random.default_rng(1)
    x = np.concatenate([rng.normal(size=(200, 3)), random_quaternions(rng, 200),
                        rng.uniform(-0.5, 0.5, (200, 9))], axis=1)
    for got, want in zip(m.link_frames(x), ref.link_frames(x), strict=True):
        np.testing.assert_allclose(got, want, atol=1e-12)
    np.testing.assert_allclose(m.energy(x), ref.energy(x), atol=1e-12)
    np.testing.assert_allclose(m.energy(x[3]), ref.energy(x[3]), atol=1e-12)
    path = m.interpolate(x[0], x[1], np.linspace(0, 1, 5))  # Chain.interpolate: wrong width
    assert path.shape == (5, 16)
    np.testing.assert_allclose(path[[0, -1]][:, np.r_[0:3, 7:16]], x[:2, np.r_[0:3, 7:16]])
    assert abs(abs(path[-1, 3:7] @ x[1, 3:7]) - 1.0) < 1e-12  # the same rotation
    np.testing.assert_allclose(np.linalg.norm(path[:, 3:7], axis=1), 1.0)


# ----------------------------------------------------------------- frames


@pytest.mark.slow
def test_every_frame_has_a_valid_start(frames):
    assert len(frames) == CFG.n_frames == 70
    assert [frames.index_of(k) for k in "ABCD"] == [2, 16, 47, 69]
    lim = np.asarray(CFG.limits)
    for f in frames.frames:
        with load_scene(CFG, f.index) as scene:  # validate(): free, in bounds, goal below
            p = scene.problem
            assert p.valid(p.start[None])[0]
            assert np.all(np.abs(f.object[7:]) <= lim)
            assert abs(np.linalg.norm(f.object[3:7]) - 1.0) < 1e-9
            assert 0.0 <= f.params["lift"] <= 2e-4


def test_first_frames_regenerate_identically(frames):
    again = F.make_frames(CFG, until=0.7)
    assert len(again) == 13
    for a, b in zip(again.frames, frames.frames, strict=False):
        np.testing.assert_allclose(a.object, b.object, atol=1e-9)
        for k in ("shovel", "hand"):
            np.testing.assert_allclose(a.obstacles[k], b.obstacles[k], atol=1e-9)
        assert a.params["lift"] == pytest.approx(b.params["lift"], abs=1e-9)


def test_invalid_config_names_the_field():
    with pytest.raises(InvalidConfig, match="scenario.blade_thickness"):
        F.check(F.FishScenario(blade_thickness=0.0))
    with pytest.raises(InvalidConfig, match="scenario.hand_keys"):
        F.check(F.FishScenario(hand_keys=[[0.0, 0.1, 0.0, 0.0]]))
    with pytest.raises(InvalidConfig, match="scenario.grip_time"):
        F.check(F.FishScenario(grip_time=9.0))


# ----------------------------------------------------------------- a certified lower bound


def cup_rim(shovel: Pose) -> float:
    """Lowest rim point z (m): below the lowest of the lip's and walls' inner top edges and
    of the blade's front top edge, obstacles close the prism above the blade on every side."""
    d, w, t = CFG.blade_depth, 0.5 * CFG.blade_width, CFG.blade_thickness
    rim = [(x, s * w, t + h) for s in (1, -1) for x, h in (
        (-d, CFG.lip_height), (-d, CFG.wall_height), (0.0, CFG.wall_height), (0.0, 0.0))]
    return float(shovel.apply(np.asarray(rim, float))[:, 2].min())


def chain_min(c: np.ndarray, k: np.ndarray, limits: np.ndarray, n: int = 1440) -> float:
    """Certified min over planar link directions of sum c_k sin(theta_k) + springs: dynamic
    programming over n direction cells, each term bounded below on its cells (c sin
    exactly, a spring at the cells' least angle difference), never above the true minimum."""
    delta = 2 * np.pi / n
    g = -np.pi + delta * (np.arange(n) + 0.5)
    s = np.sin(np.stack([g - 0.5 * delta, g + 0.5 * delta]))
    s_hi = np.where(np.abs(g - 0.5 * np.pi) <= 0.5 * delta, 1.0, s.max(0))
    s_lo = np.where(np.abs(g + 0.5 * np.pi) <= 0.5 * delta, -1.0, s.min(0))
    v = np.minimum(c[0] * s_lo, c[0] * s_hi)
    for j in range(1, len(c)):
        off = np.arange(-int(limits[j - 1] / delta) - 2, int(limits[j - 1] / delta) + 3)
        spread = np.maximum(np.abs(off) * delta - delta, 0.0)  # least |theta_j - theta_j-1|
        off, spread = off[spread <= limits[j - 1]], spread[spread <= limits[j - 1]]
        v = (v[(np.arange(n)[None, :] - off[:, None]) % n]
             + 0.5 * k[j - 1] * spread[:, None] ** 2).min(0) + np.minimum(c[j] * s_lo, c[j] * s_hi)
    return float(v.min())


def weights(i: int) -> np.ndarray:
    """c_k: with axis vertex i held, link k's centre is sum of l sin(theta) terms from i."""
    m = F.fish_model(CFG)
    ms, ln = np.asarray(m.masses), np.asarray(m.lengths)
    after = np.r_[np.cumsum(ms[::-1])[::-1][1:], 0.0]  # mass beyond link k
    before = np.r_[0.0, np.cumsum(ms)[:-1]]
    return m.g * np.where(np.arange(10) >= i, ln * (0.5 * ms + after), -ln * (0.5 * ms + before))


def cup_lower_bound(frame: Frame) -> float | None:
    """Certified lower bound on the escape energy (J) of a fish lying in the shovel.

    Each point of the fish's axis starts in the cup below its rim height z_rim and ends
    outside (the goal is below the table); kept a radius away from obstacles, it can only
    leave through the open top, so it passes z_rim. With axis vertex i at z_rim, obstacles
    ignored, the planar fish (one joint axis; a tilted plane only shortens the drops) has
    E >= M g z_rim + min sum c_k sin(theta_k) + springs. The bound: the best vertex's value
    minus E(x_init); ``None`` unless the fish lies in the cup below z_rim.
    """
    m = F.fish_model(CFG)
    shovel = Pose.from_array(frame.obstacles["shovel"])
    z_rim = cup_rim(shovel)
    verts = m.kinematics(frame.object)[2][0]
    local = quat_rotate(np.array(shovel.quat) * [-1, -1, -1, 1], verts - np.asarray(shovel.pos))
    w = 0.5 * CFG.blade_width
    inside = (np.all(local[:, 0] > -CFG.blade_depth) and np.all(local[:, 0] < 0)
              and np.all(np.abs(local[:, 1]) < w) and np.all(local[:, 2] > CFG.blade_thickness)
              and np.all(verts[:, 2] < z_rim) and shovel.apply(np.eye(3)[2:])[0, 2] > shovel.pos[2])
    if not inside:
        return None
    k, lim = np.asarray(m.stiffness), np.asarray(m.limits)
    best = max(chain_min(weights(i), k, lim) for i in range(11))
    return m.g * sum(m.masses) * z_rim + best - float(m.energy(frame.object))


def test_shovel_is_the_documented_cup():
    """The rim heights used by the bound are those of the shapes the checker sees."""
    blade, bevel, lip, w1, w2, handle = F.shovel_shapes(CFG)
    d, w, t, h = CFG.blade_depth, 0.5 * CFG.blade_width, CFG.blade_thickness, CFG.wall_height
    np.testing.assert_allclose(aabb([blade]), [[-d, -w - 0.01, 0], [0, w + 0.01, t]], atol=1e-12)
    np.testing.assert_allclose(aabb([lip]), [[-d - 0.01, -w - 0.01, 0],
                                             [-d, w + 0.01, t + CFG.lip_height]], atol=1e-12)
    for wall, s in ((w1, 1), (w2, -1)):
        lo, hi = aabb([wall])
        np.testing.assert_allclose([lo[0], hi[0], min(s * lo[1], s * hi[1]), hi[2]],
                                   [-d - 0.01, 0.0, w, t + h], atol=1e-12)
    # the bevel's top face runs from the blade's top front edge down to the bottom plane
    inv = np.array(bevel.pose.quat) * [-1, -1, -1, 1]
    tip = t / math.tan(math.radians(F.BEVEL))
    top = quat_rotate(inv, np.array([[0, 0, t], [tip, 0, 0]]) - np.asarray(bevel.pose.pos))
    np.testing.assert_allclose(top[:, 2], bevel.half_extents[2], atol=1e-12)
    np.testing.assert_allclose(np.abs(top[:, 0]), bevel.half_extents[0], atol=1e-12)
    assert handle.pose.pos[0] < -d


def test_chain_min_never_exceeds_sampled_shapes():
    rng = np.random.default_rng(3)
    k, lim = np.full(9, CFG.stiffness), np.asarray(CFG.limits)
    for i in (0, 5, 10):
        c = weights(i)
        lb = chain_min(c, k, lim)
        theta0 = rng.uniform(-np.pi, np.pi, (20000, 1))
        a = rng.uniform(-1, 1, (20000, 9)) ** 3 * lim  # many shapes near the limits
        theta = np.concatenate([theta0, theta0 + np.cumsum(a, axis=1)], axis=1)
        e = np.sin(theta) @ c + 0.5 * (a * a) @ k
        assert lb <= e.min() + 1e-12
        assert e.min() - lb < 0.02  # and tight: within 20 mJ of the best of 20000 shapes


def scripted_escape(frame: Frame, scene) -> np.ndarray:
    """Lift the fish straight up until its axis clears the blade's front (top edge and
    bevel tip) by r + 2 mm, carry it out past the table's edge, drop it into the goal,
    joints at rest."""
    p = scene.problem
    shovel = Pose.from_array(frame.obstacles["shovel"])
    tip = CFG.blade_thickness / math.tan(math.radians(F.BEVEL))
    front = shovel.apply(np.array([[0.0, 0.0, CFG.blade_thickness], [tip, 0.0, 0.0]]))[:, 2].max()
    z_axis = p.model.kinematics(p.start)[2][0, :, 2].min()
    up = p.start.copy()
    up[2] += front + CFG.link_radius + 0.002 - z_axis
    out = up.copy()
    out[0] = 0.5 * CFG.table_size[0] + 0.15
    down = out.copy()
    down[2] = p.goal.high[2] - 0.01
    down[7:] = 0.0
    return np.stack([p.start, up, out, down])


def test_lower_bound_brackets_with_a_scripted_escape(frames):
    lbs = {f.index: cup_lower_bound(f) for f in frames.frames}
    assert all(lbs[i] is None for i in range(47))  # on the table and in the level shovel
    d = frames.index_of("D")
    assert lbs[d] > 0.5
    with load_scene(CFG, "D") as scene:
        cert = scene.problem.certify(scripted_escape(frames[d], scene))
    assert cert.valid
    assert lbs[d] <= cert.cost <= 2.0 * lbs[d]  # the true escape energy lies in between


def test_bitstar_at_d_is_certified_and_above_the_lower_bound(frames):
    d = frames[frames.index_of("D")]
    lb = cup_lower_bound(d)
    with load_scene(CFG, "D") as scene:
        r = estimate("optimal", scene.problem, planner="bitstar", seed=0,
                     budget=Budget(time_s=10.0, iterations=400))
    assert r.certified
    assert math.isfinite(r.escape_energy)
    assert lb > 0.5
    assert r.escape_energy >= lb - 1e-9
    assert r.escape_energy < 5.0  # below lifting the whole fish 0.5 m


def test_the_fish_on_the_table_slides_off_along_its_spine_at_zero_energy(frames):
    """Frames 0-12: the fish lies on the table across the shovel's mouth, the hand behind
    it; nothing stops it sliding along its spine (y) off the table's edge, so its escape
    energy is 0 J, and the scripted slide certifies exactly that."""
    from sfx.seeds import evaluate

    for i in (0, 2, 8, 12):
        with load_scene(CFG, i) as scene:
            found = evaluate(scene.problem, seed=0)
        assert found.cost <= 1e-12, i  # 0 up to rounding (sfx.seeds.ZERO_J)
        assert found.name.startswith("slide 90 deg"), found.name  # along +y, the spine
        assert found.certificate.valid


@pytest.mark.parametrize("index", [19, 21])
def test_slides_under_the_hand_move_out_from_under_it_first(frames, index):
    """The hand's palm hangs over the fish: a straight lift hits it. The slide escapes
    move the fish out from under it first, then lift it by the least height that clears
    the shovel's front (or the hand), and certify."""
    from sfx.seeds import slide_escapes

    with load_scene(CFG, index) as scene:
        p = scene.problem
        up = p.start.copy()
        up[2] = p.high[2] - 1e-3
        assert not p.edge(p.start, up, dense=True)[0]  # straight up: into the palm
        named = list(slide_escapes(p))
        assert named
        costs = [p.certify(path) for _, path in named]
        assert all(c.valid for c in costs)
        assert all("after" in name for name, _ in named)  # shifted before the lift
        assert 0.5 < min(c.cost for c in costs) < 1.0  # about m g h, h ~ 8.5 cm


def test_frame_b_is_not_caged_the_frozen_fish_turns_round_the_hand(frames):
    """At B (frame 16) the fish lies on the table in the shovel's mouth, the hand in
    front of it. Its shape frozen, the rigid roadmap (seed 1, 80 000 samples) finds the
    way out: back into the mouth, round the narrow hand, off the table's side. Certified
    on the 15-DoF fish, it costs about 1 mJ where every 15-DoF search of the best-known
    table (BIT*, RRT*, the roadmap; 20 s x 3 seeds) stayed at 0.119 J or above and the
    scripted slides at 0.8 J: the joints are held all the way (the shape of x_init) until
    the fish is below the table."""
    from sfx.frozen import frozen_escapes

    with load_scene(CFG, "B") as scene:
        p = scene.problem
        [(name, path)] = list(frozen_escapes(p, seeds=(1,)))
        cert = p.certify(path)
    assert name == "frozen shape, rigid roadmap of 80000 samples (seed 1)"
    assert cert.valid
    assert 0.0 <= cert.cost < 0.005
    held = path[:-1, 7:]
    np.testing.assert_array_equal(held, np.broadcast_to(p.start[7:], held.shape))
    assert path[-1, 2] < p.require_goal_below
    assert not np.any(path[-1, 7:])
