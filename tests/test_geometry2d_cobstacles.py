"""C-obstacles of polygonal robots: translation, θ slices, FCL cross-check."""

from __future__ import annotations

import numpy as np
import pytest

from cspace_ompl.errors import GeometryError
from cspace_ompl.geometry2d import (
    assert_polygon_equal,
    cobstacle_pieces,
    cobstacle_slices,
    cobstacle_translation,
    convex_pieces_from_polygon,
    points_in_convex_polygon,
    points_in_pieces,
    rotated_polygon,
    se2_in_collision,
    slice_index_from_theta,
)

shapely = pytest.importorskip("shapely")
fcl = pytest.importorskip("fcl")
from shapely.affinity import translate  # noqa: E402
from shapely.geometry import Point, Polygon  # noqa: E402

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
# Non-convex robot whose reference point (origin) is not its centroid.
ROBOT_L = np.array([[-0.2, -0.1], [0.6, -0.1], [0.6, 0.1], [0.1, 0.1], [0.1, 0.4], [-0.2, 0.4]])
OBSTACLES = [
    np.array([[0, 0], [1, 0], [1, 0.4], [0.4, 0.4], [0.4, 1.0], [0, 1.0]]),
    np.array([[1.5, 0.5], [2.0, 0.6], [1.7, 1.2]]),
]


# --------------------------------------------------------------------------- helpers


def prism(poly: np.ndarray, half_height: float = 1.0):
    """fcl.Convex of a convex CCW polygon extruded to z in [-h, h]."""
    n = len(poly)
    verts = np.vstack(
        [np.c_[poly, -half_height * np.ones(n)], np.c_[poly, half_height * np.ones(n)]]
    )
    faces = [n, *range(n - 1, -1, -1), n, *range(n, 2 * n)]
    for i in range(n):
        j = (i + 1) % n
        faces += [4, i, j, n + j, n + i]
    return fcl.Convex(verts, n + 2, np.array(faces))


def fcl_in_collision(robot: np.ndarray, obstacles, poses: np.ndarray) -> np.ndarray:
    """Robot prism (convex pieces) placed at (x, y, θ) against the obstacle prisms."""
    robot_objs = [fcl.CollisionObject(prism(p)) for p in convex_pieces_from_polygon(robot)]
    obst_objs = [
        fcl.CollisionObject(prism(p)) for b in obstacles for p in convex_pieces_from_polygon(b)
    ]
    out = np.zeros(len(poses), dtype=bool)
    for k, (x, y, th) in enumerate(poses):
        c, s = np.cos(th), np.sin(th)
        tf = fcl.Transform(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]), np.array([x, y, 0.0]))
        for r in robot_objs:
            r.setTransform(tf)
            if any(
                fcl.collide(r, o, fcl.CollisionRequest(), fcl.CollisionResult()) for o in obst_objs
            ):
                out[k] = True
                break
    return out


def exact_cobstacle(robot, obstacles, theta):
    return shapely.union_all(
        [Polygon(p) for b in obstacles for p in cobstacle_pieces(robot, b, theta)]
    )


def random_poses(rng, robot, obstacles, n):
    r_max = np.max(np.hypot(*np.asarray(robot).T))
    allv = np.concatenate(obstacles)
    lo, hi = allv.min(0) - r_max, allv.max(0) + r_max
    return np.c_[rng.uniform(lo, hi, (n, 2)), rng.uniform(0, 2 * np.pi, n)]


# --------------------------------------------------------------------------- translation


def test_translation_cobstacle_of_square_is_exact():
    got = cobstacle_translation(SQUARE, SQUARE * 2 + [3.0, 0.0])
    np.testing.assert_allclose(got.exterior, [[2, -1], [5, -1], [5, 2], [2, 2]])


def test_reference_point_is_the_robot_origin():
    base = cobstacle_translation(SQUARE, SQUARE * 2).exterior
    shifted = cobstacle_translation(SQUARE + np.array([2.0, 3.0]), SQUARE * 2).exterior
    # Drawing the robot at +(2, 3) from its reference point moves C_obs by -(2, 3).
    assert_polygon_equal(shifted, base - np.array([2.0, 3.0]), atol=1e-12)


@pytest.mark.parametrize("theta", [0.0, 0.7, 2.5])
def test_cobstacle_membership_matches_placed_robot_overlap(theta):
    rng = np.random.default_rng(1)
    obstacle = OBSTACLES[0]
    cobs = exact_cobstacle(ROBOT_L, [obstacle], theta)
    pieces = cobstacle_pieces(ROBOT_L, obstacle, theta)
    placed_robot = Polygon(rotated_polygon(ROBOT_L, theta))
    pts = rng.uniform(-1.2, 2.0, (600, 2))
    got = points_in_pieces(pts, pieces)
    want = np.array([translate(placed_robot, *p).intersects(Polygon(obstacle)) for p in pts])
    far = np.array([cobs.boundary.distance(Point(p)) > 1e-9 for p in pts])
    np.testing.assert_array_equal(got[far], want[far])
    assert 0.1 < want.mean() < 0.9  # the sample straddles the C-obstacle


def test_point_in_convex_polygon_is_closed():
    pts = np.array([[0.5, 0.5], [1.0, 0.5], [1.0, 1.0], [1.0 + 1e-12, 0.5], [-1e-12, 0.0]])
    np.testing.assert_array_equal(points_in_convex_polygon(pts, SQUARE), [1, 1, 1, 0, 0])


# --------------------------------------------------------------------------- slices


def test_slice_index_is_nearest_and_periodic():
    k = 8
    theta = np.array(
        [0.0, np.pi / 8 - 1e-9, np.pi / 8 + 1e-9, 2 * np.pi - 1e-9, -np.pi / 4, 9 * np.pi / 4]
    )
    np.testing.assert_array_equal(slice_index_from_theta(theta, k), [0, 0, 1, 0, 7, 1])


def test_slice_grid_cell_convention():
    # Square robot centred on its reference point; obstacle [0,1]^2 (cell centres
    # chosen off the C-obstacle boundaries). Slice 0
    # is [-0.5, 1.5]^2 and slice K/8 (45 deg) is the octagon B ⊕ diamond.
    robot = SQUARE - 0.5
    grid = cobstacle_slices(robot, [SQUARE], 8, bounds=(-1.0, 2.0, -1.0, 2.0), resolution=(30, 12))
    assert grid.occupancy.shape == (30, 12, 8)
    np.testing.assert_allclose(grid.x, -1.0 + (np.arange(30) + 0.5) * 0.1)
    np.testing.assert_allclose(grid.y, -1.0 + (np.arange(12) + 0.5) * 0.25)
    np.testing.assert_allclose(grid.theta, np.arange(8) * np.pi / 4)
    inside_x = np.abs(grid.x - 0.5) <= 1.0
    inside_y = np.abs(grid.y - 0.5) <= 1.0
    np.testing.assert_array_equal(grid.occupancy[:, :, 0], inside_x[:, None] & inside_y[None, :])
    # Slices 0, 2, 4, 6 are the same square (the robot has 4-fold symmetry).
    for k in (2, 4, 6):
        np.testing.assert_array_equal(grid.occupancy[:, :, k], grid.occupancy[:, :, 0])
    d = np.sqrt(0.5)
    gx, gy = np.meshgrid(grid.x, grid.y, indexing="ij")
    octagon = Polygon(
        np.array(
            [[0, -d], [1, -d], [1 + d, 0], [1 + d, 1], [1, 1 + d], [0, 1 + d], [-d, 1], [-d, 0]]
        )
    )
    want = np.array([octagon.intersects(Point(p)) for p in np.c_[gx.ravel(), gy.ravel()]])
    np.testing.assert_array_equal(grid.occupancy[:, :, 1].ravel(), want)


def test_slice_grid_agrees_with_exact_test_at_cell_centres():
    grid = cobstacle_slices(ROBOT_L, OBSTACLES, 16, resolution=40)
    gx, gy = np.meshgrid(grid.x, grid.y, indexing="ij")
    for k in (0, 3, 11):
        poses = np.c_[gx.ravel(), gy.ravel(), np.full(gx.size, grid.theta[k])]
        np.testing.assert_array_equal(grid.occupancy[:, :, k].ravel(), grid.in_collision(poses))
        np.testing.assert_array_equal(
            grid.occupancy[:, :, k].ravel(), se2_in_collision(ROBOT_L, OBSTACLES, poses)
        )
    # Default bounds contain every slice's C-obstacle (B ⊕ D(r_max), with margin).
    x0, x1, y0, y1 = grid.bounds
    allv = np.concatenate([p for pieces in grid.pieces for p in pieces])
    assert x0 < allv[:, 0].min() and allv[:, 0].max() < x1
    assert y0 < allv[:, 1].min() and allv[:, 1].max() < y1


def test_sat_collision_test_agrees_with_fcl():
    rng = np.random.default_rng(5)
    poses = random_poses(rng, ROBOT_L, OBSTACLES, 1500)
    got = se2_in_collision(ROBOT_L, OBSTACLES, poses)
    want = fcl_in_collision(ROBOT_L, OBSTACLES, poses)
    np.testing.assert_array_equal(got, want)
    assert 0.1 < want.mean() < 0.9


def test_theta_band_shrinks_as_k_grows():
    """Nearest-slice membership vs FCL at the exact θ.

    Disagreements must lie within the Hausdorff bound r_max·π/K of the exact
    C-obstacle boundary, and both their rate and their largest distance to
    the boundary must shrink as K grows.
    """
    rng = np.random.default_rng(0)
    poses = random_poses(rng, ROBOT_L, OBSTACLES, 3000)
    truth = fcl_in_collision(ROBOT_L, OBSTACLES, poses)
    rates, widths = [], []
    for k in (8, 32, 128):
        grid = cobstacle_slices(ROBOT_L, OBSTACLES, k, resolution=8)
        wrong = np.flatnonzero(grid.in_collision(poses) != truth)
        dist = [
            exact_cobstacle(ROBOT_L, OBSTACLES, poses[i, 2]).boundary.distance(Point(poses[i, :2]))
            for i in wrong
        ]
        width = max(dist, default=0.0)
        assert width <= grid.band * (1 + 1e-9) + 1e-12, (k, width, grid.band)
        rates.append(wrong.size / len(poses))
        widths.append(width)
    print(f"θ band: disagreement rates {rates}, max distance to boundary {widths}")
    assert rates[0] > rates[1] > rates[2]
    assert widths[0] > widths[1] > widths[2]
    assert rates[0] > 0.01  # the test has teeth: K = 8 is visibly wrong


# --------------------------------------------------------------------------- bad input


def test_slices_refuse_bad_requests():
    with pytest.raises(GeometryError, match="at least 2"):
        cobstacle_slices(SQUARE, [SQUARE], 1)
    with pytest.raises(GeometryError, match="empty"):
        cobstacle_slices(SQUARE, [], 8)
    with pytest.raises(GeometryError, match=r"would need .*GiB") as err:
        cobstacle_slices(SQUARE, [SQUARE], 4096, resolution=4096)
    assert "lower the resolution" in err.value.hint
    with pytest.raises(GeometryError, match="finite rectangle"):
        cobstacle_slices(SQUARE, [SQUARE], 8, bounds=(1.0, 0.0, 0.0, 1.0))
    with pytest.raises(GeometryError) as err:
        cobstacle_slices(SQUARE, [SQUARE, [[0, 0], [1, 1], [2, 2]]], 8)
    assert err.value.element == "obstacles[1]"
    with pytest.raises(GeometryError, match="poses"):
        se2_in_collision(SQUARE, [SQUARE], [[0.0, np.nan, 0.0]])
