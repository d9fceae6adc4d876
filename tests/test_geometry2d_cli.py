"""The cobs, minkowski and slices subcommands, through a small argparse parser."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from cspace_ompl.cli.geometry2d import add_geometry_commands
from cspace_ompl.errors import GeometryError
from cspace_ompl.geometry2d import (
    CircleObstacle,
    arm_cspace_grid,
    cobstacle_slices,
    minkowski_sum,
    polygon_from_json,
)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SQUARE = [[0, 0], [1, 0], [1, 1], [0, 1]]
L_SHAPE = [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="cspace-ompl")
    add_geometry_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


def write_polygon(path, vertices) -> str:
    path.write_text(json.dumps({"vertices": vertices}))
    return str(path)


@pytest.fixture
def polys(tmp_path):
    return {
        "square": write_polygon(tmp_path / "square.json", SQUARE),
        "l": write_polygon(tmp_path / "l.json", L_SHAPE),
        "tri": write_polygon(tmp_path / "tri.json", [[3, 0], [4, 0], [3.5, 1]]),
        "near": write_polygon(tmp_path / "near.json", [[1.2, 0.2], [1.8, 0.3], [1.5, 0.8]]),
    }


# --------------------------------------------------------------------------- minkowski


def test_minkowski_json_prints_only_the_polygon(polys, capsys):
    assert run(["minkowski", polys["square"], polys["l"], "--json"]) == 0
    out = capsys.readouterr().out
    assert out.endswith("\n") and out.count("\n") == 1
    data = json.loads(out)
    assert list(data) == ["vertices"]
    np.testing.assert_allclose(data["vertices"], [[0, 0], [3, 0], [3, 2], [2, 2], [2, 3], [0, 3]])


def test_minkowski_reflect_a_gives_the_cobstacle(polys, capsys, tmp_path):
    png = tmp_path / "m.png"
    assert (
        run(
            ["minkowski", polys["square"], polys["tri"], "--reflect-a", "--json", "--png", str(png)]
        )
        == 0
    )
    got = np.array(json.loads(capsys.readouterr().out)["vertices"])
    want = minkowski_sum(-np.array(SQUARE, float), polygon_from_json(polys["tri"])).exterior
    np.testing.assert_allclose(got, want)
    assert got.min(axis=0).tolist() == [2.0, -1.0]
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_minkowski_summary_reports_area(polys, capsys):
    assert run(["minkowski", polys["l"], polys["l"]]) == 0
    out = capsys.readouterr().out
    assert "A (+) B: 8 vertices, 0 hole(s), area 13" in out


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ("{not json", "not valid JSON"),
        ('{"vertices": [[0, 0], [1, 1], [2, 2]]}', "zero area"),
        ('{"vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}', "self-intersecting"),
    ],
)
def test_minkowski_bad_file_names_it(polys, tmp_path, content, match):
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    with pytest.raises(GeometryError, match=match) as err:
        run(["minkowski", polys["square"], str(bad)])
    assert err.value.file == str(bad)


# --------------------------------------------------------------------------- cobs


def test_cobs_npy_matches_library_and_negative_coordinates_parse(tmp_path, capsys):
    npy, png = tmp_path / "grid.npy", tmp_path / "grid.png"
    argv = ["cobs", "--arm", "2r", "--obstacle=-1.2,0.5,0.3", "--obstacle=1,-1,0.25"]
    argv += ["--link-radius", "0.05", "--resolution", "90", "--npy", str(npy), "--png", str(png)]
    assert run(argv) == 0
    want = arm_cspace_grid(
        [CircleObstacle(-1.2, 0.5, 0.3), CircleObstacle(1, -1, 0.25)], 90, link_radius=0.05
    )
    np.testing.assert_array_equal(np.load(npy), want.occupancy)
    out = capsys.readouterr().out
    assert f"in collision: {100 * want.occupancy.mean():.2f}% of the cells" in out
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_cobs_reports_reachability(capsys):
    # Two walls of link-1 collisions at θ1 ≈ 0 and θ1 ≈ π split the torus in two.
    walls = ["--obstacle=0.5,0,0.1", "--obstacle=-0.5,0,0.1"]
    assert run(["cobs", *walls, "--lengths", "1,0.2", "--start=1.5,0", "--goal=1.6,3"]) == 0
    out = capsys.readouterr().out
    assert "free components on the torus (wrap-around, face neighbours): 2" in out
    assert "reachable: yes" in out
    assert run(["cobs", *walls, "--lengths", "1,0.2", "--start=1.5,0", "--goal=-1.5,0"]) == 0
    assert (
        "reachable: no (start and goal are in different free components)" in capsys.readouterr().out
    )
    assert run(["cobs", *walls, "--lengths", "1,0.2", "--start=0,0", "--goal=2,0"]) == 0
    assert "reachable: no (start in collision" in capsys.readouterr().out


def test_cobs_base_blocked_is_reported(capsys):
    assert run(["cobs", "--obstacle=0.1,0.1,0.3", "--resolution", "16"]) == 0
    captured = capsys.readouterr()
    assert "whole C-space blocked: obstacles[0] cover(s) the arm base" in captured.out
    assert "in collision: 100.00%" in captured.out
    assert captured.err.startswith("warning: obstacles[0]")


def test_cobs_3r_npy_and_slice_png(tmp_path, capsys):
    npy, png = tmp_path / "g3.npy", tmp_path / "g3.png"
    argv = ["cobs", "--arm", "3r", "--obstacle=1.5,0.5,0.4", "--resolution", "20"]
    assert run([*argv, "--npy", str(npy), "--png", str(png)]) == 0
    want = arm_cspace_grid([CircleObstacle(1.5, 0.5, 0.4)], 20, lengths=(1, 1, 1))
    np.testing.assert_array_equal(np.load(npy), want.occupancy)
    assert "(slice of the 3-D grid in theta1, theta2)" in capsys.readouterr().out
    assert run([*argv, "--png", str(png), "--view", "projection"]) == 0
    assert "(projection of the 3-D grid" in capsys.readouterr().out


def test_cobs_polygon_obstacle_file(polys, tmp_path):
    npy = tmp_path / "p.npy"
    assert (
        run(["cobs", "--obstacle-polygon", polys["near"], "--resolution", "40", "--npy", str(npy)])
        == 0
    )
    want = arm_cspace_grid([polygon_from_json(polys["near"])], 40)
    np.testing.assert_array_equal(np.load(npy), want.occupancy)
    assert 0 < want.occupancy.mean() < 1


@pytest.mark.parametrize(
    ("argv", "element", "match"),
    [
        (["--obstacle=1,2"], "--obstacle", "3 comma-separated numbers"),
        (["--obstacle=1,2,x"], "--obstacle", "3 comma-separated numbers"),
        (["--obstacle=1,2,-0.5"], "obstacles[0]", "radius >= 0"),
        (["--arm", "nr"], "--arm nr", "needs link lengths"),
        (["--arm", "2r", "--lengths", "1,1,1"], "--lengths", "3 values"),
        (["--lengths", "1,0"], "lengths", "positive"),
        (["--resolution", "1"], "resolution", "at least 2"),
        (["--resolution", "abc"], "--resolution", "not an integer"),
        (["--link-radius", "-1"], "link_radius", ">= 0"),
        (["--start=0,0"], "--start/--goal", "both"),
        (["--start=0,0,0", "--goal=1,1,1"], "--start", "2 comma-separated"),
    ],
)
def test_cobs_bad_arguments(argv, element, match):
    with pytest.raises(GeometryError, match=match) as err:
        run(["cobs", *argv])
    assert err.value.element == element and err.value.hint


def test_cobs_refuses_huge_grids_with_the_memory_needed():
    with pytest.raises(GeometryError, match=r"would need [\d.]+ GiB") as err:
        run(["cobs", "--arm", "3r", "--resolution", "2000", "--obstacle=2,2,0.1"])
    assert "lower the resolution" in err.value.hint


def test_unwritable_outputs_are_refused_before_computing(tmp_path, polys):
    missing = tmp_path / "no" / "such" / "dir" / "out.png"
    with pytest.raises(GeometryError, match="does not exist") as err:
        run(["cobs", "--resolution", "200000", "--png", str(missing)])  # fails before the grid
    assert err.value.file == str(missing)
    with pytest.raises(GeometryError, match="is a directory"):
        run(["cobs", "--npy", str(tmp_path)])
    with pytest.raises(GeometryError, match="does not exist"):
        run(["minkowski", polys["square"], polys["l"], "--png", str(missing)])
    with pytest.raises(GeometryError, match="does not exist"):
        run(["slices", polys["square"], polys["l"], "--npy", str(missing)])


def test_paths_nobody_can_write_are_refused(tmp_path):
    """Root-proof unwritable outputs: a parent that is a file, and /proc."""
    afile = tmp_path / "plain.txt"
    afile.write_text("x")
    with pytest.raises(GeometryError, match="does not exist") as err:
        run(["cobs", "--resolution", "8", "--png", str(afile / "x.png")])
    assert err.value.file == str(afile / "x.png")
    with pytest.raises(GeometryError) as err:
        run(["cobs", "--resolution", "8", "--npy", "/proc/cspace_ompl_test.npy"])
    assert err.value.file == "/proc/cspace_ompl_test.npy"


def test_bad_png_suffix_is_a_geometry_error(tmp_path):
    with pytest.raises(GeometryError, match="cannot write the figure") as err:
        run(["cobs", "--resolution", "8", "--png", str(tmp_path / "x.notaformat")])
    assert err.value.file.endswith("x.notaformat")


# --------------------------------------------------------------------------- slices


def test_slices_npy_matches_library(polys, tmp_path, capsys):
    npy, png = tmp_path / "s.npy", tmp_path / "s.png"
    argv = ["slices", polys["square"], polys["l"], polys["tri"], "--k", "12", "--resolution", "30"]
    assert run([*argv, "--npy", str(npy), "--png", str(png)]) == 0
    robot = polygon_from_json(polys["square"])
    obstacles = [polygon_from_json(polys["l"]), polygon_from_json(polys["tri"])]
    want = cobstacle_slices(robot, obstacles, 12, resolution=30)
    got = np.load(npy)
    assert got.shape == (30, 30, 12)
    np.testing.assert_array_equal(got, want.occupancy)
    out = capsys.readouterr().out
    assert f"r_max*pi/K = {np.sqrt(2) * np.pi / 12:.4g}" in out
    assert "wrote" in out and "(slices 0, 3, 6, 9)" in out
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_slices_bad_k(polys):
    with pytest.raises(GeometryError, match="at least 2"):
        run(["slices", polys["square"], polys["l"], "--k", "1"])
    with pytest.raises(GeometryError, match="not an integer"):
        run(["slices", polys["square"], polys["l"], "--k", "many"])


# --------------------------------------------------------------------------- figures, start-up


def test_figures_have_titles_labels_and_legends():
    from cspace_ompl.geometry2d.figures import figure_arm_cspace, figure_se2_slices

    obstacles = [CircleObstacle(1.1, 0.15, 0.3)]
    grid = arm_cspace_grid(obstacles, 40)
    path = np.array([[0.5, 2.0], [6.0, 2.2]])
    fig = figure_arm_cspace(grid, obstacles, configs=[[1.6, 2.0], [0.15, 0.0]], path=path)
    ax_w, ax_c = fig.axes
    assert ax_w.get_xlabel() == "x" and ax_c.get_xlabel() == "θ1 (rad)"
    labels = [t.get_text() for t in ax_w.get_legend().get_texts()]
    assert "q = (1.60, 2.00): free" in labels and "q = (0.15, 0.00): collides" in labels
    c_labels = [t.get_text() for t in ax_c.get_legend().get_texts()]
    assert "C-obstacle (in collision)" in c_labels and "path (wraps at the seams)" in c_labels
    # The path crosses the θ1 seam: drawn as two pieces, split by a NaN.
    (line,) = [ln for ln in ax_c.get_lines() if ln.get_label().startswith("path")]
    assert np.isnan(line.get_xdata()).sum() == 1
    assert ax_c.get_title() and fig.get_suptitle()
    square = np.array(SQUARE, float)
    slices = cobstacle_slices(square - 0.5, [square], 8, resolution=20)
    fig = figure_se2_slices(slices, square - 0.5, [square], slices=[0, 1, 2])
    titles = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    assert titles == [
        "θ = 0.0°  (slice 0 of 8)",
        "θ = 45.0°  (slice 1 of 8)",
        "θ = 90.0°  (slice 2 of 8)",
    ]
    assert len(fig.axes[0].get_legend().get_texts()) == 3


def test_registering_commands_does_not_import_matplotlib_or_shapely():
    code = (
        "import argparse, sys\n"
        "from cspace_ompl.cli.geometry2d import add_geometry_commands\n"
        "p = argparse.ArgumentParser(); add_geometry_commands(p.add_subparsers())\n"
        "print(sorted(m for m in ('matplotlib', 'shapely') if m in sys.modules))\n"
    )
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    assert out.stdout.strip() == "[]"
