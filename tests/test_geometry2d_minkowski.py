"""Minkowski sums and polygon normalisation (cspace_ompl.geometry2d)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from cspace_ompl.errors import GeometryError
from cspace_ompl.geometry2d import (
    assert_polygon_equal,
    convex_pieces_from_polygon,
    is_convex,
    minkowski_pieces,
    minkowski_sum,
    minkowski_sum_convex,
    negated_polygon,
    polygon_from_json,
    polygon_from_vertices,
    signed_area,
    triangles_from_polygon,
)

shapely = pytest.importorskip("shapely")
from shapely.geometry import Polygon  # noqa: E402

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
L_SHAPE = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], dtype=float)


# --------------------------------------------------------------------------- helpers


def random_convex(rng: np.random.Generator, n_points: int) -> np.ndarray:
    """CCW hull of random points (scipy returns 2-D hull vertices CCW)."""
    pts = rng.normal(size=(n_points, 2)) * rng.uniform(0.1, 10.0, size=2) + rng.uniform(-5, 5, 2)
    return pts[ConvexHull(pts).vertices]


def messy(rng: np.random.Generator, poly: np.ndarray) -> np.ndarray:
    """Same polygon, written badly: any start, either orientation, repeats, collinear points."""
    out = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        out.append(a)
        if rng.random() < 0.3:
            out.append(a)  # duplicate
        if rng.random() < 0.3:
            out.append(a + rng.uniform(0.2, 0.8) * (b - a))  # collinear
    out = np.array(out)
    out = np.roll(out, rng.integers(len(out)), axis=0)
    return out[::-1] if rng.random() < 0.5 else out


def brute_force_sum(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    sums = (a[:, None, :] + b[None, :, :]).reshape(-1, 2)
    return sums[ConvexHull(sums).vertices]


def star_polygon(rng: np.random.Generator, n: int) -> np.ndarray:
    """A random simple, usually non-convex, star-shaped polygon."""
    # Jittered equal spacing keeps every angular gap below π, so the polygon is
    # star-shaped about its centre and therefore simple.
    angles = (np.arange(n) + rng.uniform(0.0, 0.8, n)) * 2 * np.pi / n
    radii = rng.uniform(0.3, 1.5, n)
    return np.c_[radii * np.cos(angles), radii * np.sin(angles)] + rng.uniform(-2, 2, 2)


def reference_sum_convex_b(a: np.ndarray, b: np.ndarray):
    """A ⊕ B for convex B, independent of any triangulation.

    (p − B) is connected, so either it lies inside A (then p ∈ A + b0) or it
    meets ∂A (then p ∈ e ⊕ B for an edge e, the hull of the endpoint sums).
    """
    from shapely import union_all

    parts = [Polygon(a + b[0])]
    for p, q in zip(a, np.roll(a, -1, axis=0), strict=True):
        pts = np.concatenate([p + b, q + b])
        parts.append(Polygon(pts[ConvexHull(pts).vertices]))
    return union_all(parts)


def as_shapely(result) -> Polygon:
    return Polygon(result.exterior, [h for h in result.holes])


# --------------------------------------------------------------------------- convex sums


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), na=st.integers(3, 40), nb=st.integers(3, 40))
def test_convex_sum_matches_hull_of_pairwise_sums(seed, na, nb):
    rng = np.random.default_rng(seed)
    a, b = random_convex(rng, na), random_convex(rng, nb)
    got = minkowski_sum_convex(messy(rng, a), messy(rng, b))
    # Output contract: CCW, starts at lowest (y, x), no collinear vertices.
    np.testing.assert_array_equal(got, polygon_from_vertices(got))
    assert signed_area(got) > 0 and is_convex(got)
    lowest = np.lexsort((got[:, 0], got[:, 1]))[0]
    assert lowest == 0
    assert_polygon_equal(got, brute_force_sum(a, b), atol=1e-9, rtol=1e-9)


def test_convex_sum_of_large_polygons_matches_brute_force():
    rng = np.random.default_rng(7)
    t = np.sort(rng.uniform(0, 2 * np.pi, 400))
    a = np.c_[3 * np.cos(t), np.sin(t)]
    t = np.sort(rng.uniform(0, 2 * np.pi, 300))
    b = np.c_[np.cos(t), 2 * np.sin(t)] + [5.0, -1.0]
    got = minkowski_sum_convex(a, b)
    assert_polygon_equal(got, brute_force_sum(a, b), atol=1e-9)


def test_parallel_edges_merge_into_one_edge():
    rect = np.array([[0, 0], [3, 0], [3, 1], [0, 1]], dtype=float)
    tri = np.array([[0, 0], [1, 0], [0, 1]], dtype=float)
    got = minkowski_sum_convex(rect, tri)
    # Bottom edges (0 deg) and left edges (270 deg) are parallel and merge.
    expected = np.array([[0, 0], [4, 0], [4, 1], [3, 2], [0, 2]], dtype=float)
    np.testing.assert_allclose(got, expected, atol=1e-12)
    np.testing.assert_allclose(minkowski_sum_convex(SQUARE, SQUARE), 2 * SQUARE)


def test_sum_with_negation_is_centrally_symmetric():
    rng = np.random.default_rng(3)
    a = random_convex(rng, 30)
    d = minkowski_sum_convex(a, negated_polygon(a))
    assert_polygon_equal(d, -d, atol=1e-9)
    assert_polygon_equal(negated_polygon(a), -a[::-1], atol=0)


def test_convex_sum_rejects_non_convex_input():
    with pytest.raises(GeometryError, match="not convex") as err:
        minkowski_sum_convex(L_SHAPE, SQUARE)
    assert err.value.hint and "minkowski_sum" in err.value.hint


# --------------------------------------------------------------------------- non-convex


def test_l_shape_plus_square_is_exact():
    got = minkowski_sum(L_SHAPE, SQUARE)
    expected = np.array([[0, 0], [3, 0], [3, 2], [2, 2], [2, 3], [0, 3]], dtype=float)
    np.testing.assert_allclose(got.exterior, expected, atol=1e-12)
    assert got.holes == () and got.area == pytest.approx(8.0)


def test_l_shape_plus_itself_is_a_staircase():
    # x + x' > 3 needs one summand with x > 1, hence y <= 1, so y + y' <= 3, and
    # then y + y' > 2 needs the other with y > 1, hence x <= 1: x + x' <= 3.
    got = minkowski_sum(L_SHAPE, L_SHAPE)
    expected = np.array(
        [[0, 0], [4, 0], [4, 2], [3, 2], [3, 3], [2, 3], [2, 4], [0, 4]], dtype=float
    )
    np.testing.assert_allclose(got.exterior, expected, atol=1e-12)
    assert got.area == pytest.approx(13.0)


def test_closing_a_gap_creates_a_hole():
    frame = np.array(
        [[0, 0], [4, 0], [4, 4], [2.1, 4], [2.1, 3], [3, 3], [3, 1], [1, 1], [1, 3], [1.9, 3],
         [1.9, 4], [0, 4]],
        dtype=float,
    )  # fmt: skip
    got = minkowski_sum(frame, 0.5 * SQUARE)
    np.testing.assert_allclose(got.exterior, 4.5 * SQUARE, atol=1e-12)
    assert len(got.holes) == 1
    assert_polygon_equal(got.holes[0], 1.5 + 1.5 * SQUARE, atol=1e-12)
    assert got.area == pytest.approx(4.5**2 - 1.5**2)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_non_convex_sum_matches_edge_sweep_reference(seed):
    rng = np.random.default_rng(seed)
    a = star_polygon(rng, int(rng.integers(5, 14)))
    b = random_convex(rng, int(rng.integers(3, 8))) * 0.3
    got = as_shapely(minkowski_sum(a, b))
    ref = reference_sum_convex_b(polygon_from_vertices(a), b)
    assert got.symmetric_difference(ref).area <= 1e-9 * ref.area


def test_triangulation_and_convex_pieces_cover_the_polygon():
    rng = np.random.default_rng(11)
    for _ in range(30):
        poly = polygon_from_vertices(star_polygon(rng, int(rng.integers(5, 25))))
        tris = triangles_from_polygon(poly)
        areas = [signed_area(poly[t]) for t in tris]
        assert min(areas) > 0
        assert sum(areas) == pytest.approx(signed_area(poly), rel=1e-12)
        pieces = convex_pieces_from_polygon(poly)
        assert all(is_convex(p) for p in pieces)
        assert len(pieces) <= len(tris)
        assert sum(signed_area(p) for p in pieces) == pytest.approx(signed_area(poly), rel=1e-12)
        union = shapely.union_all([Polygon(p) for p in pieces])
        assert union.symmetric_difference(Polygon(poly)).area < 1e-9


def test_l_shape_decomposes_into_two_convex_pieces():
    pieces = convex_pieces_from_polygon(L_SHAPE)
    # One reflex vertex: Hertel-Mehlhorn must end with the minimum, two pieces.
    assert len(pieces) == 2
    assert all(is_convex(p) for p in pieces)
    assert sum(signed_area(p) for p in pieces) == pytest.approx(3.0)
    assert len(minkowski_pieces(L_SHAPE, SQUARE)) == 2


# --------------------------------------------------------------------------- normal form


def test_normal_form_orients_rolls_and_drops_redundant_vertices():
    cw_messy = [[1, 2], [1, 1], [1, 0], [0.5, 0], [0.5, 0], [0, 0], [0, 2], [0.5, 2]]
    got = polygon_from_vertices(cw_messy)
    np.testing.assert_array_equal(got, [[0, 0], [1, 0], [1, 2], [0, 2]])


def test_closing_vertex_and_spike_are_removed():
    got = polygon_from_vertices([[0, 0], [2, 0], [3, 0], [2, 0], [2, 1], [0, 1], [0, 0]])
    np.testing.assert_array_equal(got, [[0, 0], [2, 0], [2, 1], [0, 1]])


@pytest.mark.parametrize(
    ("vertices", "match", "element"),
    [
        ([[0, 0], [1, 0]], "at least 3", "vertices"),
        ([[0, 0], [1, 1], [2, 2], [3, 3]], "zero area", "vertices"),
        ([[0, 0], [1, 0], [1, 0], [0, 0]], "zero area", "vertices"),
        ([[0, 0], [1, 1], [1, 0], [0, 1]], "self-intersecting", "vertices"),
        ([[0, 0], [1, 0], [1, np.nan]], "not finite", "vertices[2]"),
        ([[0, 0], [np.inf, 0], [1, 1]], "not finite", "vertices[1]"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "shape", "vertices"),
        ([[0, 0], [4, 0], [4, 4], [2, 0.0], [0, 4]], "self-intersecting", "vertices"),
    ],
)
def test_degenerate_polygons_are_refused(vertices, match, element):
    with pytest.raises(GeometryError, match=match) as err:
        polygon_from_vertices(vertices)
    assert err.value.element == element
    assert err.value.hint


def test_pentagram_is_self_intersecting_although_every_turn_is_left():
    t = np.arange(5) * 4 * np.pi / 5
    with pytest.raises(GeometryError, match="self-intersecting"):
        polygon_from_vertices(np.c_[np.cos(t), np.sin(t)])


# --------------------------------------------------------------------------- JSON files


def test_polygon_from_json_round_trip(tmp_path):
    path = tmp_path / "sq.json"
    path.write_text(json.dumps({"vertices": SQUARE[::-1].tolist()}))
    np.testing.assert_array_equal(polygon_from_json(path), SQUARE)


@pytest.mark.parametrize(
    ("text", "match", "element"),
    [
        ('{\n  "vertices": [[0, 0], [1, 0] [1, 1]]\n}', "not valid JSON", "line 2 column 31"),
        ('{"vertices": [[0, 0], [1, 0], [1, 1]', "not valid JSON", "line 1 column 37"),
        ('{"points": [[0, 0], [1, 0], [1, 1]]}', '"vertices"', None),
        ("[[0, 0], [1, 0], [1, 1]]", '"vertices"', None),
        ('{"vertices": "square"}', "list", "vertices"),
        ('{"vertices": [[0, 0], [1, 0], [1]]}', "pair of numbers", "vertices[2]"),
        ('{"vertices": [[0, 0], [1, "a"], [1, 1]]}', "pair of numbers", "vertices[1]"),
        ('{"vertices": [[0, 0], [1, true], [1, 1]]}', "pair of numbers", "vertices[1]"),
        ('{"vertices": [[0, 0], [1, NaN], [1, 1]]}', "not finite", "vertices[1]"),
        ('{"vertices": [[0, 0], [1, 1], [2, 2]]}', "zero area", "vertices"),
    ],
)
def test_bad_polygon_files_name_the_file(tmp_path, text, match, element):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(GeometryError, match=match) as err:
        polygon_from_json(path)
    assert err.value.file == str(path)
    assert err.value.element == element
    assert str(path) in str(err.value) and "fix:" in str(err.value)


def test_missing_polygon_file(tmp_path):
    with pytest.raises(GeometryError, match="cannot be read") as err:
        polygon_from_json(tmp_path / "nope.json")
    assert err.value.file.endswith("nope.json")
