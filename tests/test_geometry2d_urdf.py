"""FCL C-space maps of the URDF arms against the analytic maps, planner agreement, figures.

Planner checker: the planner in the agreement tests uses the **URDF
RobotChecker** (FCL, 1 cm edge resolution) built by ``urdf_disc_checker``;
reachability comes from the **analytic** grid at R = 200, so each test also
crosses the two collision implementations.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

import cspace_ompl as co
from cspace_ompl.errors import GeometryError
from cspace_ompl.geometry2d import (
    CircleObstacle,
    arm_cspace_grid,
    arm_is_valid,
    can_reach,
    cell_from_config,
    joint_positions_from_angles,
    link_lengths_from_urdf,
    link_radius_from_urdf,
    torus_components,
    urdf_arm_grid,
    urdf_disc_checker,
)
from cspace_ompl.robot import load_robot

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
TWO_PI = 2 * math.pi
RHO = 0.05  # the capsule radius written in planar_2r.urdf and planar_3r.urdf
LENGTHS_3R = (1.0, 0.8, 0.6)

OBSTACLE_SETS = {
    "one": [CircleObstacle(1.1, 0.15, 0.3)],
    "three": [
        CircleObstacle(1.2, 1.0, 0.3),
        CircleObstacle(-1.3, -0.6, 0.35),
        CircleObstacle(0.2, -1.4, 0.25),
    ],
    # On the +x axis: its C-obstacle straddles θ1 = 0 ≡ 2π and θ2 = 0 ≡ 2π.
    "seam": [CircleObstacle(1.45, 0.0, 0.2)],
}
#: Allowed mismatches, as a fraction of the analytic boundary cells. A capsule
#: radius of 0 instead of 0.05 already flips 11-22% of them (see the control test).
MISMATCH_FRACTION = 0.005


@pytest.fixture(scope="module")
def arm2():
    return load_robot(ROBOTS / "planar_2r.urdf")


@pytest.fixture(scope="module")
def arm3():
    return load_robot(ROBOTS / "planar_3r.urdf")


def boundary_cells(occupancy: np.ndarray) -> np.ndarray:
    """Cells with a differently-labelled cell in their 3^n wrap-around neighbourhood.

    This is "within one cell of the analytic boundary": cell c is a boundary
    cell iff some c + d, d ∈ {-1, 0, 1}^n (indices mod R), has the other label.
    """
    occ = np.asarray(occupancy, dtype=bool)
    out = np.zeros_like(occ)
    axes = tuple(range(occ.ndim))
    for shift in itertools.product((-1, 0, 1), repeat=occ.ndim):
        if any(shift):
            out |= np.roll(occ, shift, axis=axes) != occ
    return out


def compare(fcl_occ: np.ndarray, analytic_occ: np.ndarray) -> tuple[int, int, int]:
    """(mismatches, mismatches away from the boundary, boundary cells)."""
    mismatch = fcl_occ != analytic_occ
    boundary = boundary_cells(analytic_occ)
    return int(mismatch.sum()), int((mismatch & ~boundary).sum()), int(boundary.sum())


def contact_gaps(cells: np.ndarray, resolution: int, lengths, obstacles, rho: float) -> np.ndarray:
    """Least (link-to-disc distance − r − ρ) of grid cells (M, n): 0 means touching."""
    q = TWO_PI * np.asarray(cells, dtype=float) / resolution
    joints = joint_positions_from_angles(q, lengths)  # (M, n + 1, 2)
    a, b = joints[:, :-1, None, :], joints[:, 1:, None, :]  # (M, n, 1, 2)
    c = np.array([[o.cx, o.cy] for o in obstacles])  # (K, 2)
    d = b - a
    t = np.clip(np.sum((c - a) * d, axis=-1) / np.sum(d * d, axis=-1), 0.0, 1.0)
    dist = np.linalg.norm(a + t[..., None] * d - c, axis=-1)  # (M, n, K)
    radii = np.array([o.r for o in obstacles])
    return np.min(dist - radii - rho, axis=(1, 2))


def test_boundary_cells_wraps_around():
    occ = np.zeros((6, 6), dtype=bool)
    occ[0, 0] = True
    b = boundary_cells(occ)
    # The neighbours of (0, 0) across both seams are boundary cells; (3, 3) is not.
    assert b[5, 5] and b[5, 0] and b[0, 5] and b[1, 1] and b[0, 0]
    assert not b[3, 3] and not b[2, 0]
    assert b.sum() == 9


# --------------------------------------------------------------------------- reading the URDF


def test_link_radius_and_lengths_from_urdf(arm2, arm3):
    assert link_radius_from_urdf(arm2) == pytest.approx(RHO, abs=1e-12)
    assert link_radius_from_urdf(arm3) == pytest.approx(RHO, abs=1e-12)
    np.testing.assert_allclose(link_lengths_from_urdf(arm2), [1.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(link_lengths_from_urdf(arm3), LENGTHS_3R, atol=1e-12)


def _edited_urdf(tmp_path, old: str, new: str, count: int = 1) -> Path:
    text = (ROBOTS / "planar_2r.urdf").read_text()
    assert old in text
    path = tmp_path / "edited.urdf"
    path.write_text(text.replace(old, new, count))
    return path


def test_link_radius_errors_name_file_and_link(tmp_path):
    box = _edited_urdf(
        tmp_path,
        '<collision>\n      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>\n'
        '      <geometry><cylinder radius="0.05" length="1"/></geometry>',
        '<collision>\n      <origin xyz="0.5 0 0" rpy="0 0 0"/>\n'
        '      <geometry><box size="1 0.1 0.1"/></geometry>',
    )
    with pytest.raises(GeometryError, match="is a box") as err:
        link_radius_from_urdf(load_robot(box))
    assert err.value.file == str(box) and err.value.element == "link 'link1' collision 0"
    mixed = _edited_urdf(
        tmp_path,
        '<sphere radius="0.05"/></geometry>\n    </collision>',
        '<sphere radius="0.07"/></geometry>\n    </collision>',
    )
    with pytest.raises(GeometryError, match=r"radius 0\.07") as err:
        link_radius_from_urdf(load_robot(mixed))
    assert "link 'link1'" in err.value.element


def test_non_planar_or_non_continuous_arm_is_refused(tmp_path, arm2):
    tilted = _edited_urdf(tmp_path, '<axis xyz="0 0 1"/>', '<axis xyz="0 1 0"/>')
    with pytest.raises(GeometryError, match="turns about") as err:
        urdf_arm_grid(load_robot(tilted), [], 8)
    assert err.value.element == "joint 'joint1'"
    revolute = _edited_urdf(
        tmp_path,
        '<joint name="joint2" type="continuous">',
        '<joint name="joint2" type="revolute">',
    )
    text = revolute.read_text().replace(
        '<limit effort="10" velocity="2"/>\n  </joint>\n  <!-- capsule: length 1, radius 0.05 '
        '= cylinder + 2 spheres -->\n  <link name="link2">',
        '<limit effort="10" velocity="2" lower="-3" upper="3"/>\n  </joint>\n  <link name="link2">',
    )
    revolute.write_text(text)
    with pytest.raises(GeometryError, match="continuous joints") as err:
        urdf_arm_grid(load_robot(revolute), [], 8)
    assert err.value.element == "joint 'joint2'" and err.value.file == str(revolute)
    with pytest.raises(GeometryError, match="polygon"):
        urdf_arm_grid(arm2, [[[0, 0], [1, 0], [1, 1]]], 8)


# --------------------------------------------------------------------------- FCL vs analytic


@pytest.mark.parametrize("name", sorted(OBSTACLE_SETS))
@pytest.mark.parametrize("resolution", [60, 79, 100])
def test_2r_fcl_grid_matches_analytic_except_at_the_boundary(arm2, name, resolution):
    obstacles = OBSTACLE_SETS[name]
    fcl_grid = urdf_arm_grid(arm2, obstacles, resolution)
    analytic = arm_cspace_grid(obstacles, resolution, link_radius=RHO)
    assert fcl_grid.occupancy.shape == (resolution, resolution)
    assert fcl_grid.link_radius == pytest.approx(RHO)
    np.testing.assert_allclose(fcl_grid.lengths, [1.0, 1.0])
    # The maps are not trivial, so agreement is not for free.
    assert 0.02 < analytic.occupancy.mean() < 0.5
    mismatches, off_boundary, boundary = compare(fcl_grid.occupancy, analytic.occupancy)
    assert off_boundary == 0
    assert mismatches <= MISMATCH_FRACTION * boundary
    cells = np.argwhere(fcl_grid.occupancy != analytic.occupancy)
    assert np.all(np.abs(contact_gaps(cells, resolution, (1.0, 1.0), obstacles, RHO)) < 1e-9)
    if name == "seam":
        occ = analytic.occupancy
        assert occ[0].any() and occ[-1].any() and occ[:, 0].any() and occ[:, -1].any()


def test_fcl_only_mode_matches_analytic(arm2, arm3):
    """The same comparison with every pair decided by FCL's narrow phase, if selectable."""
    import inspect

    from cspace_ompl.collision import RobotChecker, World

    if "mode" not in inspect.signature(RobotChecker).parameters:
        pytest.skip("this RobotChecker has no selectable checking mode: it always uses FCL")
    obstacles = OBSTACLE_SETS["three"]
    for model, lengths, resolution in ((arm2, (1.0, 1.0), 79), (arm3, LENGTHS_3R, 16)):
        exact = RobotChecker(model, World(), self_collision=False, mode="fcl")
        grid = urdf_arm_grid(exact, obstacles, resolution)
        analytic = arm_cspace_grid(obstacles, resolution, lengths=lengths, link_radius=RHO)
        mismatches, off_boundary, boundary = compare(grid.occupancy, analytic.occupancy)
        assert off_boundary == 0 and mismatches <= MISMATCH_FRACTION * boundary


def test_mismatch_criterion_rejects_a_wrong_link_radius():
    """Control: the criterion has the power to catch a capsule radius of 0 instead of 0.05."""
    for obstacles in OBSTACLE_SETS.values():
        for resolution in (60, 100):
            right = arm_cspace_grid(obstacles, resolution, link_radius=RHO).occupancy
            wrong = arm_cspace_grid(obstacles, resolution, link_radius=0.0).occupancy
            mismatches, _, boundary = compare(wrong, right)
            assert mismatches > 10 * MISMATCH_FRACTION * boundary


def test_checker_input_keeps_its_world(arm2):
    """A RobotChecker's own obstacles stay; the discs are added to them."""
    from cspace_ompl.collision import Obstacle, RobotChecker, World

    pose = np.eye(4)
    pose[:3, 3] = (-1.3, -0.6, 0.0)
    own = World([Obstacle("post", "cylinder", (0.35, 0.5), pose)])
    checker = RobotChecker(arm2, own, self_collision=False)
    both = urdf_arm_grid(checker, [CircleObstacle(1.2, 1.0, 0.3)], 60)
    analytic = arm_cspace_grid(
        [CircleObstacle(1.2, 1.0, 0.3), CircleObstacle(-1.3, -0.6, 0.35)], 60, link_radius=RHO
    )
    mismatches, off_boundary, boundary = compare(both.occupancy, analytic.occupancy)
    assert off_boundary == 0 and mismatches <= MISMATCH_FRACTION * boundary
    assert urdf_disc_checker(checker) is checker
    assert len(urdf_disc_checker(checker, [(1.2, 1.0, 0.3)]).world) == 2


def test_checker_padding_counts_as_link_radius(arm2):
    from cspace_ompl.collision import RobotChecker, World

    padded = RobotChecker(arm2, World(), padding=0.02, self_collision=False)
    obstacles = OBSTACLE_SETS["three"]
    grid = urdf_arm_grid(padded, obstacles, 60)
    assert grid.link_radius == pytest.approx(RHO + 0.02)
    analytic = arm_cspace_grid(obstacles, 60, link_radius=RHO + 0.02)
    mismatches, off_boundary, boundary = compare(grid.occupancy, analytic.occupancy)
    assert off_boundary == 0 and mismatches <= MISMATCH_FRACTION * boundary
    assert grid.occupancy.sum() > urdf_arm_grid(arm2, obstacles, 60).occupancy.sum()


def test_base_covering_disc_is_reported(arm2):
    grid = urdf_arm_grid(arm2, [CircleObstacle(0.1, 0.0, 0.2), CircleObstacle(1.5, 0, 0.1)], 12)
    assert grid.base_blocked_by == (0,)
    assert grid.occupancy.all()


@pytest.mark.parametrize("name", sorted(OBSTACLE_SETS))
def test_3r_fcl_grid_matches_analytic_except_at_the_boundary(arm3, name):
    resolution = 24
    obstacles = OBSTACLE_SETS[name]
    fcl_grid = urdf_arm_grid(arm3, obstacles, resolution)
    analytic = arm_cspace_grid(obstacles, resolution, lengths=LENGTHS_3R, link_radius=RHO)
    assert fcl_grid.occupancy.shape == (resolution,) * 3
    assert 0.02 < analytic.occupancy.mean() < 0.5
    mismatches, off_boundary, boundary = compare(fcl_grid.occupancy, analytic.occupancy)
    assert off_boundary == 0
    assert mismatches <= MISMATCH_FRACTION * boundary
    # Every mismatch is a configuration in exact contact (the analytic map counts
    # touching as collision; FCL's verdict at distance 0 can go either way).
    cells = np.argwhere(fcl_grid.occupancy != analytic.occupancy)
    gaps = contact_gaps(cells, resolution, LENGTHS_3R, obstacles, RHO)
    assert np.all(np.abs(gaps) < 1e-9), gaps


# --------------------------------------------------------------------------- plan agreement

SEAM_ONLY = [CircleObstacle(-0.6, 0.0, 0.2), CircleObstacle(1.4, 0.9, 0.3)]
TWO_HALVES = [CircleObstacle(0.6, 0.0, 0.2), CircleObstacle(-0.6, 0.0, 0.2)]
PI = math.pi
# (obstacles, start, goal, reachable on the torus, reachable without any seam)
PLAN_CASES = {
    # A disc near the base at θ1 = π blocks a full θ1 band: the only way from
    # θ1 = π/2 to 3π/2 is through θ1 = 0 ≡ 2π.
    "seam-only": (SEAM_ONLY, (PI / 2, 0.0), (3 * PI / 2, 0.0), True, False),
    "short-across-seam": (SEAM_ONLY, (0.3, 2.0), (5.9, 4.0), True, False),
    # Two such discs, at θ1 = 0 and π: two free components.
    "different-components": (TWO_HALVES, (PI / 2, 1.0), (3 * PI / 2, 1.0), False, False),
    "same-component": (TWO_HALVES, (PI / 2 - 0.5, 0.5), (PI / 2 + 0.5, 5.5), True, True),
}


@pytest.fixture(scope="module")
def analytic_200():
    return {id(obs): arm_cspace_grid(obs, 200, link_radius=RHO) for obs in (SEAM_ONLY, TWO_HALVES)}


@pytest.mark.parametrize("case", sorted(PLAN_CASES))
def test_planner_agrees_with_grid_reachability(arm2, analytic_200, case):
    obstacles, start, goal, torus_reach, box_reach = PLAN_CASES[case]
    # Start and goal keep 10 cm of clearance: the nearest cell's sample is at most
    # π/200 away per joint, which moves no point of the arm (within 2.05 m of the
    # base, 1.05 m of the elbow) by more than 3.1 π/200 ≈ 4.9 cm, so it is free too.
    for q in (start, goal):
        assert arm_is_valid(q, (1.0, 1.0), obstacles, RHO + 0.1)
    grid = analytic_200[id(obstacles)]
    assert can_reach(grid.free, start, goal) is torus_reach
    # Reachability without wrap-around: the naive metric's square [0, 2π)^2.
    labels, _ = ndimage.label(grid.free)
    s_cell, g_cell = (tuple(cell_from_config(q, 200)) for q in (start, goal))
    assert bool(labels[s_cell] == labels[g_cell]) is box_reach
    if case.startswith("different"):
        assert torus_components(grid.free).count == 2

    checker = urdf_disc_checker(arm2, obstacles)
    res = co.plan(checker, start, goal, seed=1, time=5.0 if torus_reach else 0.5)
    assert res.solved is torus_reach
    if torus_reach:
        dense = res.densify(0.01)
        np.testing.assert_allclose(np.mod(dense[0] - start + PI, TWO_PI) - PI, 0, atol=1e-9)
        np.testing.assert_allclose(np.mod(dense[-1] - goal + PI, TWO_PI) - PI, 0, atol=1e-6)
        assert np.all(arm_is_valid(dense, (1.0, 1.0), obstacles, RHO))  # the analytic verdict
        if case == "seam-only":
            theta1 = np.unwrap(dense[:, 0])
            assert theta1[-1] - theta1[0] == pytest.approx(-PI, abs=1e-6)  # through 0, not π
    naive = co.plan(checker, start, goal, seed=1, time=5.0 if box_reach else 0.5, metric="naive")
    assert naive.solved is box_reach


# --------------------------------------------------------------------------- figures


def _png_stats(path: Path) -> tuple[tuple[int, int], float]:
    from matplotlib.image import imread

    assert path.is_file() and path.stat().st_size > 1000
    img = imread(path)
    return img.shape[:2], float(img[..., :3].var())


def test_figure_planned_path_draws_both_motions(tmp_path):
    from cspace_ompl.geometry2d.figures import (
        figure_planned_path,
        naive_motion_from_path,
        save_figure,
    )

    grid = arm_cspace_grid([CircleObstacle(1.1, 0.15, 0.3)], 80, link_radius=RHO)
    wrapped = np.array([[4.5, 0.45], [5.0, -0.2], [5.6, -0.68]])  # crosses θ2 = 0
    naive = np.array([[4.5, 0.45], [4.2, 3.0], [5.6, 5.6]])
    fig = figure_planned_path(grid, wrapped, naive, title="T")
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("wrapped" in s for s in labels) and any("naive" in s for s in labels)
    assert ax.get_title() == "T" and "θ1" in ax.get_xlabel() and "θ2" in ax.get_ylabel()
    lines = {line.get_label(): line for line in ax.get_lines()}
    w = np.column_stack(lines["wrapped planner (torus metric)"].get_data())
    n = np.column_stack(lines["naive planner (angles as reals in [0, 2π))"].get_data())
    assert np.isnan(w[:, 0]).any()  # split where it crosses the seam
    assert np.nanmax(w[:, 1]) == pytest.approx(TWO_PI) and np.nanmin(w[:, 1]) == 0.0
    # The naive motion is densified and continuous: no jump, no seam crossing.
    assert not np.isnan(n).any() and len(n) > 100
    assert np.max(np.abs(np.diff(n, axis=0))) <= 0.02 + 1e-12
    np.testing.assert_allclose(n, naive_motion_from_path(naive, 0.02))
    assert n[:, 1].min() == pytest.approx(0.45) and n[:, 1].max() == pytest.approx(5.6)
    path = save_figure(fig, tmp_path / "planned.png", dpi=100)
    shape, var = _png_stats(path)
    assert shape == (600, 900) and var > 1e-3


def test_figure_slerp_vs_euler_speeds(tmp_path):
    from cspace_ompl.geometry2d.figures import figure_slerp_vs_euler, save_figure
    from cspace_ompl.topology import quaternion_from_euler, rotation_angle

    q1 = quaternion_from_euler([0.3, 1.2, 0.2])
    q2 = quaternion_from_euler([2.9, -0.4, 2.6])
    fig = figure_slerp_vs_euler(q1, q2, samples=101)
    ax_speed, ax_sphere = fig.axes[:2]
    assert "t" in ax_speed.get_xlabel() and "angular speed" in ax_speed.get_ylabel()
    slerp, euler = ax_speed.get_lines()[:2]
    total = float(rotation_angle(q1, q2))
    # SLERP: equal steps in t turn equal angles, the total angle per unit t.
    np.testing.assert_allclose(slerp.get_ydata(), total, rtol=1e-6)
    speeds = np.asarray(euler.get_ydata())
    assert speeds.max() / speeds.min() > 1.5  # Euler lerp: far from constant
    assert np.mean(speeds) > 1.2 * total  # and it turns further in total
    # The body x axis stays on the unit sphere and starts where q1 puts it.
    for line in ax_sphere.get_lines()[:2]:
        xyz = np.array(line.get_data_3d()).T
        np.testing.assert_allclose(np.linalg.norm(xyz, axis=1), 1.0, atol=1e-9)
        np.testing.assert_allclose(
            xyz[0], [np.cos(1.2) * np.cos(0.2), np.cos(1.2) * np.sin(0.2), -np.sin(1.2)], atol=1e-9
        )
    labels = [t.get_text() for t in ax_speed.get_legend().get_texts()]
    assert labels[0].startswith("SLERP") and labels[1].startswith("Euler")
    path = save_figure(fig, tmp_path / "slerp.png", dpi=50)
    shape, var = _png_stats(path)
    assert shape == (270, 600) and var > 1e-3
    with pytest.raises(GeometryError, match="quaternion"):
        figure_slerp_vs_euler([0, 0, 0, 0], q2)
