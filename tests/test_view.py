"""The viewer's and explorers' state, without a browser (tests/test_view_browser.py has one).

The pages must show what the library computes: these tests compare the state
behind each page (meshes, grids, pictures, panel coordinates, highlighted
links) with independent computations.
"""

from __future__ import annotations

import socket
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("viser")

from cspace_ompl.cli import main
from cspace_ompl.geometry2d import (
    CircleObstacle,
    arm_cspace_grid,
    cell_from_config,
    config_from_cell,
    joint_positions_from_angles,
    minkowski_sum_convex,
)
from cspace_ompl.webview._arm_cspace import FREE_RGB, PALETTE, ArmCspace, MovableObstacle
from cspace_ompl.webview._meshes import mesh_from_primitive, visual_parts

ROOT = Path(__file__).resolve().parents[1]
ARM_TABLE = ROOT / "examples" / "scenes" / "arm_table.yaml"


def _volume(v: np.ndarray, f: np.ndarray) -> float:
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


@pytest.mark.parametrize(
    ("kind", "size", "exact", "rel"),
    [
        ("box", (0.3, 0.2, 0.1), 0.3 * 0.2 * 0.1, 1e-12),
        ("cylinder", (0.1, 0.5), np.pi * 0.01 * 0.5, 0.02),
        ("sphere", (0.2,), 4 / 3 * np.pi * 0.008, 0.05),
        ("capsule", (0.1, 0.4), np.pi * 0.01 * 0.4 + 4 / 3 * np.pi * 0.001, 0.05),
        ("cone", (0.1, 0.3), np.pi * 0.01 * 0.3 / 3, 0.02),
    ],
)
def test_primitive_meshes_are_closed_outward_and_the_right_size(kind, size, exact, rel):
    v, f = mesh_from_primitive(kind, size)
    # Closed: every edge is shared by exactly two faces, once in each direction.
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    fwd = {tuple(e) for e in edges.tolist()}
    assert len(fwd) == len(edges)
    assert all((b, a) in fwd for a, b in fwd)
    vol = _volume(v, f)  # positive: faces wind outwards
    assert vol > 0
    assert vol == pytest.approx(exact, rel=rel)
    # Inscribed tessellation: never outside the true shape.
    if kind != "box":
        assert np.max(np.hypot(v[:, 0], v[:, 1])) <= size[0] + 1e-12


def test_visual_parts_follow_the_urdf_visuals_and_materials():
    from lxml import etree

    from cspace_ompl.robot import load_robot

    urdf = ROOT / "robots" / "arm7.urdf"
    model = load_robot(urdf, package_roots=[ROOT / "robots"])
    parts = visual_parts(model)
    tree = etree.parse(str(urdf))
    visuals = [
        (link.get("name"), vis) for link in tree.findall("link") for vis in link.findall("visual")
    ]
    assert len(parts) == len(visuals)
    colours = {m.get("name"): m.find("color").get("rgba") for m in tree.findall("material")}
    for part, (link, vis) in zip(parts, visuals):
        assert part.link == link
        rgba = [float(x) for x in colours[vis.find("material").get("name")].split()]
        assert part.color == tuple(round(255 * c) for c in rgba[:3])


def test_arm_cspace_union_matches_one_library_grid_and_moves():
    obstacles = [MovableObstacle(1.2, 0.6, 0.3), MovableObstacle(-0.9, -1.0, 0.25)]
    cs = ArmCspace([1.0, 1.0], obstacles, link_radius=0.05, resolution=64)
    ref = arm_cspace_grid(
        [CircleObstacle(1.2, 0.6, 0.3), CircleObstacle(-0.9, -1.0, 0.25)],
        64,
        lengths=(1.0, 1.0),
        link_radius=0.05,
    ).occupancy
    np.testing.assert_array_equal(cs.occupancy, ref)
    cs.move_obstacle(0, -0.2, 1.3)
    moved = arm_cspace_grid(
        [CircleObstacle(-0.2, 1.3, 0.3), CircleObstacle(-0.9, -1.0, 0.25)],
        64,
        lengths=(1.0, 1.0),
        link_radius=0.05,
    ).occupancy
    np.testing.assert_array_equal(cs.occupancy, moved)
    assert (ref != moved).sum() > 100  # the move changed the picture


def test_arm_cspace_image_puts_cell_i1_i2_at_column_i1_row_i2():
    cs = ArmCspace(
        [1.0, 1.0],
        [MovableObstacle(1.2, 0.6, 0.3), MovableObstacle(-0.9, -1.0, 0.25)],
        resolution=32,
    )
    img = cs.image(scale=4)
    assert img.shape == (128, 128, 3)
    for i1 in range(32):
        for i2 in range(32):
            px = tuple(int(c) for c in img[4 * i2 + 2, 4 * i1 + 1])
            if cs.grids[0][i1, i2]:
                assert px == PALETTE[0]
            elif cs.grids[1][i1, i2]:
                assert px == PALETTE[1]
            else:
                assert px == FREE_RGB


def test_3r_picture_is_the_slice_at_the_arm_theta3():
    cs = ArmCspace([1.0, 0.8, 0.6], [MovableObstacle(1.3, 0.5, 0.3)], resolution=24)
    cs.set_config([0.0, 0.0, 2.0])
    k3 = cell_from_config([0.0, 0.0, 2.0], 24)[2]
    assert cs.slice_index() == k3
    lab = cs.labels(k3)
    np.testing.assert_array_equal(lab > 0, cs.grids[0][:, :, k3])


def test_explorer_panels_map_configurations_and_back():
    from cspace_ompl.webview import ArmExplorer

    with ArmExplorer([1.0, 1.0], [MovableObstacle(1.2, 0.6, 0.3)], resolution=128) as ex:
        rng = np.random.default_rng(0)
        q = rng.uniform(0, 2 * np.pi, (50, 2))
        back = np.array([ex.config_from_point(*ex.cspace_point(p)) for p in q])
        d = np.abs((back - q + np.pi) % (2 * np.pi) - np.pi)
        assert d.max() < 1e-9
        # Cell i's square on the panel is centred on the sample angle 2πi/R.
        x0, y0, side = ex.layout["cspace"]
        c = ex.cspace_point(config_from_cell([5, 9], 128))
        np.testing.assert_allclose(c, [x0 + (5.5 / 128) * side, y0 + (9.5 / 128) * side])
        # The arm drawn is the arm of the state.
        ex.set_config([0.4, 1.1])
        joints = joint_positions_from_angles([0.4, 1.1], [1.0, 1.0])
        for k, node in enumerate(ex._links):
            np.testing.assert_allclose(node.position[:2], joints[k], atol=1e-6)
        # The torus: θ₂ goes round the tube, θ₁ round the ring, distances preserved.
        a = ex.torus_point([0.0, 0.0])
        b = ex.torus_point([np.pi, 0.0])
        big, small = 0.62 * ex.W, 0.3 * ex.W
        assert np.linalg.norm(a - b) == pytest.approx(2 * (big + small))


def test_explorer_plans_wrapped_across_the_seam_and_naive_the_long_way():
    from cspace_ompl.webview import ArmExplorer

    ex = ArmExplorer(
        [1.0, 1.0], [MovableObstacle(1.5, 1.5, 0.1)], start=[1.0, 0.2], goal=[1.0, 2 * np.pi - 0.2]
    )
    try:
        w, n = ex.paths["wrapped"], ex.paths["naive"]
        assert len(w) and len(n)

        def steps(p):
            return np.abs((np.diff(p, axis=0) + np.pi) % (2 * np.pi) - np.pi).sum()

        assert steps(w) == pytest.approx(0.4, abs=0.05)  # across θ₂ = 0
        assert steps(n) > 5.0  # the straight line inside the square
    finally:
        ex.stop()


def test_se2_slice_is_the_library_cobstacle_at_theta():
    from cspace_ompl.geometry2d import cobstacle_pieces, points_in_pieces
    from cspace_ompl.webview import SE2Explorer
    from cspace_ompl.webview._se2_page import LBODY

    wall = np.array([[-0.1, -0.5], [0.1, -0.5], [0.1, 0.5], [-0.1, 0.5]])
    with SE2Explorer(LBODY, [wall], resolution=48, slices=4) as ex:
        ex.set_pose((0.5, 0.5, 1.0))
        xs, ys = ex.cell_centres()
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        ref = points_in_pieces(
            np.stack([gx.ravel(), gy.ravel()], 1), cobstacle_pieces(LBODY, wall, 1.0)
        )
        np.testing.assert_array_equal(ex.occupancy, ref.reshape(48, 48))
        assert ex.occupancy.any() and not ex.occupancy.all()
        # Reference point inside the C-obstacle <=> the body touches the wall.
        assert ex.in_collision((0.0, 0.0, 1.0)) == [0]
        assert ex.in_collision((2.0, 1.5, 1.0)) == []


def test_minkowski_page_draws_the_library_sums_and_refuses_nonconvex_moves():
    from cspace_ompl.webview import MinkowskiPage

    with MinkowskiPage() as page:
        a, b = page.a.copy(), page.b.copy()
        assert page.move_vertex("b", 1, 2.2, 0.7)
        b[1] = (2.2, 0.7)
        np.testing.assert_allclose(page.sum, minkowski_sum_convex(a, b))
        np.testing.assert_allclose(page.cobstacle, minkowski_sum_convex(b, -a))
        before = page.b.copy()
        assert not page.move_vertex("b", 0, 1.7, 1.0)  # would fold B inwards
        np.testing.assert_array_equal(page.b, before)
        assert page.refused == 1


def test_viewer_highlights_exactly_the_links_the_checker_names():
    from cspace_ompl.scene._scene import load_scene
    from cspace_ompl.webview import PathViewer, colliding_links

    scene = load_scene(ARM_TABLE)
    checker = scene.checker
    rng = np.random.default_rng(3)
    bad = next(q for q in checker.spec.sample(rng, 400) if not checker.is_valid(q))
    q0 = scene.queries[0].start
    with PathViewer(checker, np.stack([q0, bad])) as v:
        v.show(len(v.states) - 1)
        np.testing.assert_allclose(v.q, checker.spec.wrap(bad), atol=1e-12)
        reasons = checker.collisions(bad)
        assert set(v.colliding) == {
            name for r in reasons for name in __import__("re").findall(r"link '([^']+)'", r)
        } or reasons[0].startswith("out of bounds")
        assert v.colliding == colliding_links(checker, bad)
        for link, handles in v._visuals.items():
            for h in handles:
                assert (tuple(h.color) == (230, 40, 40)) == (link in v.colliding)
        v.show(0)
        assert v.colliding == {} and checker.is_valid(q0)


def test_server_binds_localhost_on_a_free_port_and_closes_it():
    from cspace_ompl.webview._server import ViewServer

    v = ViewServer()
    assert v.host == "127.0.0.1" and v.url == f"http://127.0.0.1:{v.port}"
    with socket.create_connection(("127.0.0.1", v.port), timeout=2):
        pass
    v.stop()
    with pytest.raises(OSError), socket.create_connection(("127.0.0.1", v.port), timeout=1):
        pass


def test_screenshot_without_chromium_is_one_line_and_exit_2(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("CSPACE_CHROMIUM", str(tmp_path / "no-such-chromium"))
    rc = main(["explore", "2r", "--screenshot", str(tmp_path / "x.png")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert "no Chromium found" in err[0] and "CSPACE_CHROMIUM" in err[0]
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["explore", "2r", "--obstacle=1,2"],
        ["explore", "2r", "--obstacle=1,2,-1"],
        ["explore", "3r", "--lengths", "1,1"],
        ["explore", "2r", "--port", "70000"],
        ["explore", "2r", "--screenshot", "out.jpg"],
        ["explore", "2r", "--host", "999.1.1.1"],  # viser alone would retry forever
        ["view", "examples/scenes/arm_table.yaml", "--host", "10.255.255.1"],  # not ours
    ],
)
def test_bad_explore_flags_are_one_line_errors(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("cspace-ompl: error:")


def test_co_view_from_python_serves_the_path_and_prints_the_url(capsys):
    import cspace_ompl as co
    import cspace_ompl.cli.view  # a submodule import must not shadow co.view
    from cspace_ompl.scene._scene import load_scene

    scene = load_scene(ROOT / "tests" / "data" / "scenes" / "2r_seam.yaml")
    q = scene.queries[0]
    res = co.plan(scene.checker, q.start, q.goal, seed=1, time=2.0)
    assert res.solved
    v = co.view(scene.checker, path=res.path, block=False)
    try:
        assert capsys.readouterr().out.strip() == v.url
        assert v.url.startswith("http://127.0.0.1:")
        np.testing.assert_allclose(v.states[0], scene.spec.wrap(res.path[0]))
        np.testing.assert_allclose(v.states[-1], scene.spec.wrap(res.path[-1]))
        # The animation follows the geodesic: 0.2 rad across the seam, not 2π − 0.2.
        assert scene.spec.length(v.states) == pytest.approx(res.length, rel=1e-6)
        assert res.length == pytest.approx(0.2, abs=1e-3)
    finally:
        v.stop()


def test_a_port_in_use_is_an_error_not_a_silent_move(capsys):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert main(["explore", "minkowski", "--port", str(port)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"127.0.0.1:{port}" in err[0] and "in use" in err[0]


def test_viewer_shows_clouds_octomap_cells_and_attached_objects():
    from cspace_ompl._octomap_format import binary_from_leaves, keys_from_points, leaves_from_binary
    from cspace_ompl.collision import Obstacle, OctoMap, PointCloud
    from cspace_ompl.scene._scene import load_scene
    from cspace_ompl.webview import PathViewer
    from cspace_ompl.webview._meshes import ATTACHED_COLOR, CLOUD_COLOR, OCTOMAP_COLOR

    scene = load_scene(ARM_TABLE)
    checker = scene.checker
    rng = np.random.default_rng(2)
    sensor = np.eye(4)
    sensor[:3, 3] = (0.5, 0.4, 0.3)
    cloud = PointCloud("scan", rng.uniform(-0.05, 0.05, (300, 3)), 0.01, sensor)
    cells = rng.uniform(-0.4, -0.2, (50, 3))
    data = leaves_from_binary(
        binary_from_leaves(np.unique(keys_from_points(cells, 0.02), axis=0)), 0.02
    )
    checker.world.add(cloud)
    checker.world.add(OctoMap("map", data))
    q0 = scene.queries[0].start
    checker.attach(Obstacle("cup", "cylinder", (0.03, 0.1)), "hand", pose_in_link=np.eye(4))
    with PathViewer(checker, None, start=q0) as v:
        kind, n, h = v.clouds["scan"]
        assert kind == "pointcloud" and n == 300
        np.testing.assert_allclose(h.points, cloud.world_points(), atol=1e-6)
        assert tuple(np.asarray(h.colors).reshape(-1, 3)[0]) == CLOUD_COLOR
        kind, n, h = v.clouds["map"]
        assert kind == "octomap" and n == len(data.voxels())
        np.testing.assert_allclose(h.batched_positions, data.voxels(), atol=1e-6)
        assert tuple(np.asarray(h.batched_colors).reshape(-1, 3)[0]) == OCTOMAP_COLOR
        assert len(v.attached) == 1 and tuple(v.attached[0].color) == ATTACHED_COLOR
        assert v.attached[0].name.endswith("/hand/attached/cup")
