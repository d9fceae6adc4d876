"""Nearest neighbours on S¹ and Tⁿ: periodic KD-tree, chord embedding and re-ranking."""

from __future__ import annotations

import numpy as np
import pytest

from cspace_ompl.topology import (
    ChordKDTree,
    TorusKDTree,
    chord_embedding,
    circle_distance,
    knn_brute_force,
    torus_distance,
)


def brute(data, q, k, norm="l1", weights=None):
    return knn_brute_force(data, q, k, lambda a, b: torus_distance(a, b, norm, weights))


@pytest.mark.parametrize("norm", ["l1", "l2"])
def test_periodic_kdtree_is_exact(norm, rng):
    data = rng.uniform(-50, 50, (2000, 3))  # any real angles
    tree = TorusKDTree(data, norm)
    for q in rng.uniform(-np.pi, np.pi, (50, 3)):
        d, i = tree.query(q, 7)
        bd, bi = brute(data, q, 7, norm)
        np.testing.assert_allclose(d, bd, atol=1e-9)
        np.testing.assert_array_equal(i, bi)


def test_periodic_kdtree_weighted(rng):
    data = rng.uniform(-np.pi, np.pi, (500, 2))
    w = [2.0, 0.5]
    tree = TorusKDTree(data, "l1", weights=w)
    q = np.array([np.pi - 0.01, -np.pi + 0.02])  # right at the corner of the square
    d, i = tree.query(q, 5)
    bd, bi = brute(data, q, 5, "l1", w)
    np.testing.assert_allclose(d, bd, atol=1e-9)
    np.testing.assert_array_equal(i, bi)


def test_chord_ranks_exactly_on_the_circle(rng):
    data = rng.uniform(-np.pi, np.pi, (3000, 1))
    q = np.array([3.1])
    chord = np.linalg.norm(chord_embedding(data) - chord_embedding(q), axis=1)
    arc = circle_distance(data[:, 0], q[0])
    # the chord 2 sin(d/2) is monotone in the arc: identical orders
    np.testing.assert_array_equal(np.argsort(chord, kind="stable"), np.argsort(arc, kind="stable"))
    np.testing.assert_allclose(chord, 2 * np.sin(arc / 2), atol=1e-12)
    tree = ChordKDTree(data)
    _, i_chord = tree.query(q, 10, exact=False)
    _, i_true = knn_brute_force(data, q, 10, lambda a, b: torus_distance(a, b))
    np.testing.assert_array_equal(i_chord, i_true)


def test_chord_ranking_inverts_on_the_torus_l1():
    """One big coordinate against two medium ones."""
    q = np.zeros(2)
    data = np.array([[1.0, 1.0], [1.9, 0.0]])
    true = torus_distance(q, data, "l1")  # 2.0 and 1.9: the second is nearer
    chord = np.linalg.norm(chord_embedding(data) - chord_embedding(q), axis=1)
    np.testing.assert_allclose(true, [2.0, 1.9])
    np.testing.assert_allclose(chord, [2 * np.sqrt(2) * np.sin(0.5), 2 * np.sin(0.95)])
    assert chord[0] < chord[1]  # ...but the chord ranks the first nearer


def test_chord_ranking_inverts_on_the_torus_l2():
    q = np.zeros(2)
    data = np.array([[2.1, 2.1], [3.1, 0.0]])
    true = torus_distance(q, data, "l2")  # 2.970 and 3.1: the first is nearer
    chord = np.linalg.norm(chord_embedding(data) - chord_embedding(q), axis=1)
    assert true[0] < true[1]
    assert chord[0] > chord[1]  # 2.453 > 2.000: the chord ranks the second nearer


@pytest.mark.parametrize("norm", ["l1", "l2"])
def test_chord_rerank_recovers_exact_answer(norm, rng):
    data = rng.uniform(-np.pi, np.pi, (3000, 4))
    tree = ChordKDTree(data, norm)
    mismatched_plain = 0
    for q in rng.uniform(-np.pi, np.pi, (40, 4)):
        bd, bi = brute(data, q, 8, norm)
        d, i = tree.query(q, 8, exact=True)
        np.testing.assert_array_equal(i, bi)
        np.testing.assert_allclose(d, bd, atol=1e-12)
        _, ip = tree.query(q, 8, exact=False)
        mismatched_plain += int(not np.array_equal(ip, bi))
        # the per-coordinate bounds the re-ranking rests on
        arcs = np.abs(np.angle(np.exp(1j * (data - q))))
        chords = 2 * np.sin(arcs / 2)
        assert np.all(chords <= arcs + 1e-12) and np.all(arcs <= np.pi / 2 * chords + 1e-12)
    assert mismatched_plain > 0  # without re-ranking the answer is wrong for some queries
