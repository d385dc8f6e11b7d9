"""The lazy Kruskal pass and the forest's path (:mod:`sfx.roadmap.core`) on a small graph."""

import math

import numpy as np

from sfx.objects import PointMass
from sfx.roadmap import core
from sfx.roadmap.cspace import compiled_space
from sfx.roadmap.kernels import call, first_class, no_hits, no_segment


def test_kruskal_finds_the_bottleneck_of_a_small_graph():
    """A hand-made graph: two routes from node 0 to the goal node 3, the lower one's
    highest edge at 2 J; the lazy pass returns it and the forest path follows it."""
    from sfx.objects.kernels import linear_energy

    X = np.zeros((5, 2))
    E = np.array([0.0, 3.0, 1.0, 0.0, 2.0])
    goal = np.array([0, 0, 0, 1, 0], np.uint8)
    ca = np.array([0, 1, 0, 2, 4], np.int64)
    cb = np.array([1, 3, 2, 4, 3], np.int64)
    ck = np.maximum(E[ca], E[cb])
    cstat = np.full(5, core.VALID, np.int8)
    cw = ck.copy()
    cnt = np.zeros(len(core.COUNTERS), np.int64)
    cnt[core.N_NODES] = 5
    out = [np.empty(5, np.int64), np.empty(5, np.int64), np.empty(5)]
    cs = compiled_space(PointMass(), np.zeros(2), np.ones(2))
    qlo, qhi = core.bisection_scratch(4)
    joined, bott, m = call(
        core.kruskal, X, E, goal, np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0),
        0, ca, cb, ck, cstat, cw, 5, math.inf, *out, np.empty(6, np.int64),
        np.empty(6, np.int64), np.empty(10), np.empty(10, np.int64), first_class(no_hits, ()),
        first_class(linear_energy, (np.array([1.0, 1.0]),)), first_class(no_segment, (), 2),
        False, True, 0.1, 0.01, False, cs.ci, cs.cf, cs.jw, cnt, np.empty((0, 2)),
        np.empty(2), qlo, qhi)
    assert joined
    assert bott == 2.0
    idx, w = core.forest_path(out[0], out[1], out[2], m, 5, goal)
    assert idx.tolist() == [0, 2, 4, 3]
    assert w.tolist() == [1.0, 2.0, 2.0]
    assert cnt[core.N_EDGES] == 0  # every edge was known valid: none checked
