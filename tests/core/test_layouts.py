"""Layout candidates (seed 001): breadth-first search against brute force."""

from __future__ import annotations

import numpy as np

from fixturing.core.layouts import (ContactPair, brute_force_layouts, planar_point_cone,
                                    search_layouts, seed001_workpiece, spans_space)


def test_e3_pair_matches_the_paper_wrenches():
    # Seed 001: d3n(q) = (0, 1, 9 - q), d3t = (-1, 0, 5); F3 = span{d3n +- mu d3t}.
    mu = 0.2
    e3 = seed001_workpiece(mu).pairs[2]
    assert e3.name == "(e3, P)" and len(e3.samples) == 11
    for k, q in enumerate(np.linspace(0, 3, 11)):
        dn, dt = np.array([0, 1, 9 - q]), np.array([-1, 0, 5])
        assert np.allclose(e3.samples[k], np.column_stack([dn + mu * dt, dn - mu * dt]))


def test_search_finds_exactly_the_minimal_layouts_of_brute_force():
    pairs = seed001_workpiece(0.2).pairs[:9]
    bfs = search_layouts(pairs)
    brute = brute_force_layouts(pairs)
    assert sorted(bfs.layouts) == sorted(brute) and bfs.layouts
    # Fewer nodes than the whole tree, and every found layout really spans.
    assert bfs.checked < bfs.tree_size - 1
    for lay in bfs.layouts:
        assert spans_space(np.hstack([pairs[i].span for i in lay]))
        # minimal: dropping any pair breaks it
        for i in lay:
            rest = [j for j in lay if j != i]
            assert not rest or not spans_space(np.hstack([pairs[j].span for j in rest]))


def test_pruning_descendants_only_never_drops_a_minimal_layout():
    pairs = seed001_workpiece(0.3).pairs[:9]
    minimal = set(brute_force_layouts(pairs))
    loose = search_layouts(pairs, prune_supersets=False)
    assert minimal <= set(loose.layouts)
    # The superset rule checks fewer nodes and keeps only the minimal ones.
    tight = search_layouts(pairs)
    assert tight.checked <= loose.checked and set(tight.layouts) == minimal


def test_max_elements_limits_the_size():
    pairs = seed001_workpiece(0.2).pairs
    res = search_layouts(pairs, max_elements=2)
    assert all(len(l) <= 2 for l in res.layouts)
    assert sorted(res.layouts) == sorted(brute_force_layouts(pairs, max_elements=2))


def test_frictionless_planar_part_needs_four_point_contacts():
    # Reuleaux / seed 003: four frictionless contacts are needed (and enough) in the plane.
    sq = [((1, 0), (-1, 0)), ((-1, 0.5), (1, 0)), ((0, 1), (0, -1)), ((0.5, -1), (0, 1)),
          ((-1, -0.5), (1, 0))]
    pairs = [ContactPair(f"p{k}", [planar_point_cone(p, n, 0.0)]) for k, (p, n) in enumerate(sq)]
    res = search_layouts(pairs)
    assert res.layouts and all(len(l) == 4 for l in res.layouts)


def test_realise_scores_a_part_with_many_contact_wrenches(monkeypatch):
    """A cube held by frictionless points on all six faces is in closure however many points
    there are: the layout search compares epsilon values, so the quality report's wrench limit
    must not turn the score into "not computed" (which would rank the layout as not closed)."""
    from fixturing.core import quality
    from fixturing.core.layouts import _pair_columns, realise

    com, L = np.zeros(3), 10.0
    rng = np.random.default_rng(0)
    cols = []
    for axis in range(3):
        for side in (-1.0, 1.0):
            pts = rng.uniform(-9, 9, (4, 3))
            pts[:, axis] = side * 10.0
            normal = np.zeros(3)
            normal[axis] = -side  # pushing the part inward
            cols.append(_pair_columns(pts, normal, 0.0, com, L, 8))
    base = np.hstack(cols)
    free = realise((), [], base, com, L)
    assert free.closed and free.epsilon > 0
    monkeypatch.setattr(quality, "L1_MAX_WRENCHES", base.shape[1] - 1)  # the report would not compute it
    assert np.isnan(quality.epsilon_l1(quality.ContactWrenches(base, np.arange(base.shape[1]), com, L,
                                                               base.shape[1])).value)
    held = realise((), [], base, com, L)
    assert held.closed and held.epsilon == free.epsilon
