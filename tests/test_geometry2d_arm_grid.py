"""Planar-arm C-space maps, torus components and torus paths."""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cspace_ompl.errors import GeometryError
from cspace_ompl.geometry2d import (
    CircleObstacle,
    arm_cspace_grid,
    arm_in_collision,
    arm_is_valid,
    base_blocking_obstacles,
    can_reach,
    cell_from_config,
    check_grid_shape,
    config_from_cell,
    joint_positions_from_angles,
    torus_components,
    torus_grid_path,
)
from cspace_ompl.geometry2d.figures import polyline_from_torus_path

TWO_PI = 2 * math.pi
PENTAGON = [[-1.5, -1.0], [-0.8, -1.0], [-0.8, -0.3], [-1.2, -0.6], [-1.5, -0.3]]


# --------------------------------------------------------------------------- scalar reference


def _pt_seg_d2(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    dd = dx * dx + dy * dy
    t = 0.0 if dd == 0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / dd))
    ex, ey = px - ax - t * dx, py - ay - t * dy
    return ex * ex + ey * ey


def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def _seg_polygon_dist(ax, ay, bx, by, poly):
    """Distance from segment ab to the closed polygon region (pure Python)."""
    inside = False
    for (ux, uy), (vx, vy) in zip(poly, poly[1:] + poly[:1], strict=True):
        if (uy > ay) != (vy > ay) and ux + (ay - uy) * (vx - ux) / (vy - uy) > ax:
            inside = not inside
    if inside:
        return 0.0
    best = math.inf
    for (ux, uy), (vx, vy) in zip(poly, poly[1:] + poly[:1], strict=True):
        o1, o2 = _orient(ax, ay, bx, by, ux, uy), _orient(ax, ay, bx, by, vx, vy)
        o3, o4 = _orient(ux, uy, vx, vy, ax, ay), _orient(ux, uy, vx, vy, bx, by)
        if o1 * o2 < 0 and o3 * o4 < 0:
            return 0.0
        d2 = min(
            _pt_seg_d2(ax, ay, ux, uy, vx, vy),
            _pt_seg_d2(bx, by, ux, uy, vx, vy),
            _pt_seg_d2(ux, uy, ax, ay, bx, by),
            _pt_seg_d2(vx, vy, ax, ay, bx, by),
        )
        best = min(best, math.sqrt(d2))
    return best


def reference_collides(theta, lengths, circles, polygons, rho, grow=0.0):
    """Plain-Python collision test; ``grow`` inflates every obstacle."""
    x = y = phi = 0.0
    for t, length in zip(theta, lengths, strict=True):
        phi += t
        nx, ny = x + length * math.cos(phi), y + length * math.sin(phi)
        for cx, cy, r in circles:
            if math.sqrt(_pt_seg_d2(cx, cy, x, y, nx, ny)) <= r + rho + grow:
                return True
        for poly in polygons:
            if _seg_polygon_dist(x, y, nx, ny, poly) <= rho + grow:
                return True
        x, y = nx, ny
    return False


def assert_grid_matches_reference(grid, lengths, circles, polygons, rho, cells):
    """Every sampled cell equals the reference, except cells within 1e-9 of a boundary."""
    for cell in cells:
        q = config_from_cell(cell, grid.resolution)
        want = reference_collides(q, lengths, circles, polygons, rho)
        got = bool(grid.occupancy[tuple(cell)])
        if got != want:
            lo = reference_collides(q, lengths, circles, polygons, rho, grow=-1e-9)
            hi = reference_collides(q, lengths, circles, polygons, rho, grow=+1e-9)
            assert lo != hi, f"cell {cell}: grid {got}, reference {want}, not a boundary case"


# --------------------------------------------------------------------------- arm grids


def test_far_obstacle_gives_no_collisions():
    grid = arm_cspace_grid([CircleObstacle(5.0, 0.0, 0.5)], 64, link_radius=0.2)
    assert grid.occupancy.shape == (64, 64) and not grid.occupancy.any()
    assert not grid.base_blocked and grid.message is None


def test_link_one_only_obstacle_gives_exact_columns():
    # Disc at distance 0.5, radius 0.1: link 2 (length 0.2) starts 1 away and
    # stays >= 0.8 from the base, so only link 1 hits it, exactly when
    # |θ1| <= asin(0.1 / 0.5) (mod 2π), for every θ2.
    r = 64
    grid = arm_cspace_grid([CircleObstacle(0.5, 0.0, 0.1)], r, lengths=(1.0, 0.2))
    a = TWO_PI * np.arange(r) / r
    column = np.abs(np.mod(a + np.pi, TWO_PI) - np.pi) <= math.asin(0.2)
    np.testing.assert_array_equal(grid.occupancy, np.repeat(column[:, None], r, axis=1))
    assert column.sum() == 5  # cells 62, 63, 0, 1, 2: wraps around θ1 = 0


def test_known_configurations():
    obstacles = [CircleObstacle(2.0, 0.0, 0.1)]
    assert arm_in_collision([0.0, 0.0], (1, 1), obstacles) is True  # tip at (2, 0)
    assert arm_in_collision([np.pi, 0.0], (1, 1), obstacles) is False
    assert arm_in_collision([0.0, np.pi / 2], (1, 1), obstacles) is False  # tip at (1, 1)
    # A capsule radius makes a near miss a hit.
    near = [CircleObstacle(1.0, 0.25, 0.1)]
    assert arm_is_valid([0.0, np.pi], (1, 1), near, 0.0) is True
    assert arm_is_valid([0.0, np.pi], (1, 1), near, 0.2) is False
    poly = [[[0.4, 0.1], [0.6, 0.1], [0.6, 0.3], [0.4, 0.3]]]
    assert arm_in_collision([0.0, 0.0], (1, 1), poly, 0.05) is False
    assert arm_in_collision([0.0, 0.0], (1, 1), poly, 0.1) is True  # touching counts
    assert arm_in_collision([math.atan2(0.2, 0.5), 0.0], (1, 1), poly) is True  # through it


@pytest.mark.parametrize("rho", [0.0, 0.07])
def test_2r_grid_matches_plain_python_reference(rho):
    rng = np.random.default_rng(int(rho * 100))
    for _ in range(4):
        lengths = tuple(rng.uniform(0.4, 1.4, 2))
        circles = [(*rng.uniform(-2, 2, 2), rng.uniform(0.05, 0.5)) for _ in range(2)]
        polygons = [[list(p) for p in np.asarray(PENTAGON) + rng.uniform(-0.6, 0.6, 2)]]
        obstacles = [CircleObstacle(*c) for c in circles] + [np.array(p) for p in polygons]
        grid = arm_cspace_grid(obstacles, 60, lengths=lengths, link_radius=rho)
        cells = np.stack(np.unravel_index(np.arange(60 * 60), (60, 60)), axis=1)
        assert_grid_matches_reference(grid, lengths, circles, polygons, rho, cells)
        assert 0.02 < grid.occupancy.mean() < 0.98 or grid.base_blocked


def test_3r_grid_matches_batch_checker_and_reference():
    lengths = (1.0, 0.7, 0.5)
    circles = [(1.2, 0.6, 0.3), (-1.0, -1.1, 0.4)]
    obstacles = [CircleObstacle(*c) for c in circles] + [np.array(PENTAGON) + np.array([2.6, 0.5])]
    r = 24
    grid = arm_cspace_grid(obstacles, r, lengths=lengths, link_radius=0.05)
    assert grid.occupancy.shape == (r, r, r)
    cells = np.stack(np.unravel_index(np.arange(r**3), (r,) * 3), axis=1)
    batch = arm_in_collision(config_from_cell(cells, r), lengths, obstacles, 0.05)
    assert np.mean(batch != grid.occupancy.ravel()) < 1e-3
    rng = np.random.default_rng(2)
    sample = cells[rng.choice(len(cells), 1500, replace=False)]
    polygons = [(np.array(PENTAGON) + np.array([2.6, 0.5])).tolist()]
    assert_grid_matches_reference(grid, lengths, circles, polygons, 0.05, sample)


def test_batch_validity_checker_shapes():
    obstacles = [CircleObstacle(2.0, 0.0, 0.1)]
    q = np.array([[0.0, 0.0], [np.pi, 0.0], [0.1, -0.1]])
    np.testing.assert_array_equal(arm_is_valid(q, (1, 1), obstacles), [False, True, False])
    np.testing.assert_array_equal(arm_in_collision(q, (1, 1), obstacles), [True, False, True])
    joints = joint_positions_from_angles([np.pi / 2, -np.pi / 2], (1.0, 2.0))
    np.testing.assert_allclose(joints, [[0, 0], [0, 1], [2, 1]], atol=1e-15)


def test_obstacle_covering_the_base_blocks_everything():
    grid = arm_cspace_grid([CircleObstacle(3, 3, 0.1), CircleObstacle(0.1, 0.0, 0.2)], 32)
    assert grid.base_blocked and grid.base_blocked_by == (1,)
    assert grid.occupancy.all()
    assert "obstacles[1]" in grid.message and "every configuration" in grid.message
    # Within obstacle + link radius counts: 0.2 away, radius 0.1.
    assert base_blocking_obstacles([CircleObstacle(0.3, 0.0, 0.1)], 0.25) == (0,)
    assert base_blocking_obstacles([CircleObstacle(0.3, 0.0, 0.1)], 0.15) == ()
    square = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
    assert arm_cspace_grid([np.array(square)], 8).base_blocked
    assert torus_components(grid.free).count == 0


def test_resolution_and_memory_limits():
    for bad in (1, 0, -3):
        with pytest.raises(GeometryError, match="at least 2") as err:
            arm_cspace_grid([], bad)
        assert err.value.element == "resolution"
    with pytest.raises(GeometryError, match="integer"):
        arm_cspace_grid([], 20.5)
    with pytest.raises(
        GeometryError, match=r"1,000,000,000 cells and would need [\d.]+ [MG]iB"
    ) as e:
        arm_cspace_grid([], 1000, lengths=(1, 1, 1))
    assert "at most 584" in e.value.hint
    with pytest.raises(GeometryError, match="would need"):
        arm_cspace_grid([], 200, lengths=(1,) * 4)
    assert check_grid_shape((200, 200)) == 40_000


@pytest.mark.parametrize(
    ("kwargs", "element"),
    [
        ({"obstacles": [CircleObstacle(0, 1, -0.1)]}, "obstacles[0]"),
        ({"obstacles": [(1.0, 2.0)]}, "obstacles[0]"),
        ({"obstacles": [(0, 1, 0.1), [[0, 0], [1, 1], [2, 2]]]}, "obstacles[1]"),
        ({"obstacles": [], "lengths": (1.0, -1.0)}, "lengths"),
        ({"obstacles": [], "lengths": ()}, "lengths"),
        ({"obstacles": [], "link_radius": -0.1}, "link_radius"),
        ({"obstacles": [], "link_radius": float("nan")}, "link_radius"),
    ],
)
def test_bad_arm_inputs(kwargs, element):
    with pytest.raises(GeometryError) as err:
        arm_cspace_grid(resolution=8, **kwargs)
    assert err.value.element == element and err.value.hint
    with pytest.raises(GeometryError, match="theta"):
        arm_in_collision([0.0, 0.0, 0.0], (1, 1), [])


# --------------------------------------------------------------------------- torus components


def reference_torus_labels(free: np.ndarray) -> np.ndarray:
    """Flood fill with wrap-around face neighbours (pure Python)."""
    labels = np.zeros(free.shape, dtype=int)
    count = 0
    for start in zip(*np.nonzero(free), strict=True):
        if labels[start]:
            continue
        count += 1
        labels[start] = count
        queue = deque([start])
        while queue:
            cell = queue.popleft()
            for axis in range(free.ndim):
                for step in (-1, 1):
                    nb = list(cell)
                    nb[axis] = (nb[axis] + step) % free.shape[axis]
                    nb = tuple(nb)
                    if free[nb] and not labels[nb]:
                        labels[nb] = count
                        queue.append(nb)
    return labels


def same_partition(a: np.ndarray, b: np.ndarray) -> bool:
    pairs = set(zip(a.ravel().tolist(), b.ravel().tolist(), strict=True))
    return len(pairs) == len({p for p, _ in pairs}) == len({q for _, q in pairs})


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    shape=st.sampled_from([(2, 2), (5, 7), (12, 12), (6, 5, 4)]),
    p=st.floats(0.3, 0.7),
)
def test_components_match_wrapping_flood_fill(seed, shape, p):
    free = np.random.default_rng(seed).random(shape) < p
    comp = torus_components(free)
    ref = reference_torus_labels(free)
    assert comp.count == ref.max()
    assert same_partition(comp.labels, ref)
    np.testing.assert_array_equal(comp.labels == 0, ~free)


def test_wall_splits_the_box_but_not_the_torus():
    free = np.ones((8, 8), dtype=bool)
    free[3, :] = False  # one wall at θ1 = 3 cells: the torus stays connected
    comp = torus_components(free)
    assert comp.count == 1
    q_left, q_right = config_from_cell([1, 4], 8), config_from_cell([6, 4], 8)
    assert comp.can_reach(q_left, q_right)
    free[6, :] = False  # a second wall cuts the torus into two bands
    comp = torus_components(free)
    assert comp.count == 2
    assert not comp.can_reach(q_left, config_from_cell([5, 4], 8))
    # Wrapped angles: -0.1 rad and 2π - 0.1 rad are the same cell as 0.
    assert comp.can_reach([-0.05, 0.0], [TWO_PI - 0.05, 3.0])
    assert comp.label_at(config_from_cell([3, 0], 8)) == 0
    assert not can_reach(free, config_from_cell([3, 0], 8), q_left)  # start blocked


def test_cell_from_config_wraps_to_nearest_cell():
    q = np.array(
        [[0.0, TWO_PI - 1e-9], [-TWO_PI / 10 * 0.49, TWO_PI / 10 * 0.51], [7 * TWO_PI, 0.0]]
    )
    np.testing.assert_array_equal(cell_from_config(q, 10), [[0, 0], [0, 1], [0, 0]])
    np.testing.assert_allclose(config_from_cell([[9, 11]], 10), [[0.9 * TWO_PI, 0.1 * TWO_PI]])


def test_grid_path_is_shortest_and_wraps():
    free = np.ones((10, 10), dtype=bool)
    free[2:8, 2:8] = False
    start, goal = config_from_cell([0, 5], 10), config_from_cell([9, 5], 10)
    path = torus_grid_path(free, start, goal)
    cells = cell_from_config(path, 10)
    np.testing.assert_array_equal(cells[[0, -1]], [[0, 5], [9, 5]])
    assert len(cells) == 2  # one step across the θ1 seam
    assert free[tuple(cells.T)].all()
    # A longer detour: around the block, each step one face neighbour on the torus.
    path = torus_grid_path(free, config_from_cell([1, 5], 10), config_from_cell([8, 5], 10))
    cells = cell_from_config(path, 10)
    steps = np.abs(np.mod(np.diff(cells, axis=0) + 5, 10) - 5)
    assert (steps.sum(axis=1) == 1).all() and free[tuple(cells.T)].all()
    assert len(cells) == 4  # 1 -> 0 -> 9 -> 8 across the seam
    free[:, :] = True
    free[5, :] = False
    free[0, :] = False
    assert torus_grid_path(free, config_from_cell([2, 0], 10), config_from_cell([7, 0], 10)) is None


# --------------------------------------------------------------------------- torus polyline


def test_polyline_splits_at_the_seam():
    path = np.array([[6.0, 1.0], [0.3, 1.5]])  # shortest motion crosses θ1 = 2π
    poly = polyline_from_torus_path(path)
    d = (0.3 + TWO_PI - 6.0, 0.5)
    t = (TWO_PI - 6.0) / d[0]
    y_cross = 1.0 + t * d[1]
    expected = [[6.0, 1.0], [TWO_PI, y_cross], [np.nan, np.nan], [0.0, y_cross], [0.3, 1.5]]
    np.testing.assert_allclose(poly, expected, atol=1e-12)


def test_polyline_never_jumps_across_the_square():
    rng = np.random.default_rng(4)
    path = np.mod(np.cumsum(rng.uniform(-1.2, 1.2, (200, 2)), axis=0), TWO_PI)
    poly = polyline_from_torus_path(path)
    finite = poly[~np.isnan(poly).any(axis=1)]
    assert finite.min() >= -1e-12 and finite.max() <= TWO_PI + 1e-12
    seg = np.diff(poly, axis=0)
    seg = seg[~np.isnan(seg).any(axis=1)]
    assert np.hypot(*seg.T).max() <= math.hypot(1.2, 1.2) + 1e-9
    # Every break leaves one edge and re-enters on the opposite one.
    breaks = np.flatnonzero(np.isnan(poly[:, 0]))
    assert breaks.size > 5
    for b in breaks:
        before, after = poly[b - 1], poly[b + 1]
        on_edge = np.isclose(before, 0.0) | np.isclose(before, TWO_PI)
        assert on_edge.any()
        for axis in np.flatnonzero(on_edge):
            assert abs(before[axis] - after[axis]) == pytest.approx(TWO_PI)
