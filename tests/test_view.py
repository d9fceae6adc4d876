"""The viewer's and explorers' state, without a browser (tests/test_view_browser.py has one).

The pages must show what the library computes: these tests compare the state
behind each page (meshes, grids, pictures, panel coordinates, highlighted
links) with independent computations.
"""

from __future__ import annotations

import base64
import logging
import os
import pickle
import socket
import subprocess
import sys
import textwrap
import time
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
        assert set(v.colliding) == {link for r in reasons for link in r.links or ("",)}
        assert v.colliding  # the sampled state is invalid: something is marked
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


# -- hardening (issue 23): names, origins, screenshots, scenes that do not fit -------------

PLANAR_2R = ROOT / "robots" / "planar_2r.urdf"
PLANAR_3R = ROOT / "robots" / "planar_3r.urdf"


def _scene_file(tmp_path, name: str, text: str) -> Path:
    f = tmp_path / f"{name}.yaml"
    f.write_text(textwrap.dedent(text))
    return f


def test_text_for_the_page_renders_literally_in_markdown_and_html():
    """page_text() through an independent CommonMark renderer (html on, like viser's)."""
    markdown_it = pytest.importorskip("markdown_it")
    from html.parser import HTMLParser

    from cspace_ompl.webview._text import node_name, page_text

    md = markdown_it.MarkdownIt("commonmark", {"html": True}).enable("linkify", True)
    nasty = [
        '<iframe srcdoc="<script>parent.pwned=1</script>"></iframe>',
        "<img src=x onerror=alert(1)>",
        "**bold** _it_ `code` [link](javascript:alert(1)) ![i](x)",
        "# heading\n\n- item\n<script>x</script>",
        "&lt;b&gt; &amp; &#60;",
        "back\\slash\\",
        "crate near link 'link2'",
        "http://evil.example/ <http://evil.example>",
    ]

    class Tags(HTMLParser):
        def __init__(self):
            super().__init__()
            self.tags = []
            self.attrs = []
            self.text = []

        def handle_starttag(self, tag, attrs):
            self.tags.append(tag)
            self.attrs.append([k for k, _ in attrs])

        def handle_data(self, data):
            self.text.append(data)

    for raw in nasty:
        for context in ("{}", "- link hits '{}'", '<div title="{}">{}</div>'):
            out = md.render(context.format(*[page_text(raw)] * context.count("{}")))
            parser = Tags()
            parser.feed(out)
            assert set(parser.tags) <= {"p", "ul", "li", "div"}, (raw, context, out)
            shown = "".join(parser.text)  # character references decoded by the parser
            literal = raw.replace("\n", " ")
            if context.startswith("<div"):  # raw HTML: one element, one attribute
                assert parser.tags == ["div"] and parser.attrs == [["title"]], out
                # (markdown escapes are not decoded in raw HTML: the text keeps its "\\")
                assert shown.replace("\\", "") == literal.replace("\\", ""), out
            else:
                assert literal in shown, (raw, context, out)
    # Scene-node names: one path component each, distinct names stay distinct.
    names = ["a/b", "a%2Fb", "a", "a%b", "/", ""]
    assert all("/" not in node_name(n) for n in names)
    assert len({node_name(n) for n in names}) == len(names)


def _two_r_scene(tmp_path, obstacle_name: str) -> Path:
    # A post on link1 (x = 0.5 at q = 0), far from link2 when link2 points up.
    return _scene_file(
        tmp_path,
        "named",
        f"""
        name: named
        robot: {{urdf: {PLANAR_2R}}}
        obstacles:
          - {{name: {obstacle_name!r}, type: cylinder, radius: 0.1, length: 1.0,
              pose: {{xyz: [0.5, 0.0, 0.0]}}}}
        queries:
          - {{name: q, start: [0.0, 1.5708], goal: [1.0, 1.5708]}}
        """,
    )


def test_a_link_name_inside_an_obstacle_name_marks_no_link(tmp_path):
    """Finding 29: 'crate near link 'link2'' hits link1 only; link2 stays its colour."""
    from cspace_ompl.scene._scene import load_scene
    from cspace_ompl.webview import PathViewer, colliding_links

    name = "crate near link 'link2'"
    checker = load_scene(_two_r_scene(tmp_path, name)).checker
    q = np.array([0.0, np.pi / 2])
    reasons = checker.collisions(q)
    assert reasons == [f"link 'link1' hits obstacle '{name}'"]  # still the same sentence
    assert reasons[0].kind == "obstacle" and reasons[0].links == ("link1",)
    assert reasons[0].obstacle == name
    assert pickle.loads(pickle.dumps(reasons[0])).links == ("link1",)  # survives a pool
    assert set(colliding_links(checker, q)) == {"link1"}
    with PathViewer(checker, start=q) as v:
        assert set(v.colliding) == {"link1"}
        for link, handles in v._visuals.items():
            for h in handles:
                assert (tuple(h.color) == (230, 40, 40)) == (link == "link1"), link


def test_an_obstacle_named_like_a_link_does_not_hide_a_self_collision(tmp_path):
    """The reasons were de-duplicated on (link, name) across kinds: 'link3' the
    obstacle swallowed link1's self-collision with link3."""
    from cspace_ompl.scene._scene import load_scene

    f = _scene_file(
        tmp_path,
        "fold",
        f"""
        name: fold
        robot: {{urdf: {PLANAR_3R}}}
        self_collision: {{enabled: true}}
        obstacles:
          - {{name: link3, type: sphere, radius: 0.05, pose: {{xyz: [0.3, 0.0, 0.0]}}}}
        queries:
          - {{name: q, start: [0.0, 0.0, 0.0], goal: [0.0, 0.5, 0.0]}}
        """,
    )
    checker = load_scene(f).checker
    q = np.array([0.0, 2.8, 2.8])  # link2 folds back, link3 crosses link1
    kinds = {(r.kind, r.links, r.obstacle) for r in checker.collisions(q)}
    assert ("obstacle", ("link1",), "link3") in kinds
    assert ("self", ("link1", "link3"), None) in kinds or (
        "self",
        ("link3", "link1"),
        None,
    ) in kinds


def test_the_viewer_panel_escapes_names_and_notes(tmp_path):
    from cspace_ompl.scene._scene import load_scene
    from cspace_ompl.webview import PathViewer
    from cspace_ompl.webview._text import page_text

    name = '<iframe srcdoc="<script>parent.pwned=1</script>">'
    checker = load_scene(_two_r_scene(tmp_path, name)).checker
    with PathViewer(checker, start=[0.0, np.pi / 2], note="query '<b>x</b>' failed") as v:
        text = v.status.content
        assert "<" not in text and page_text(name) in text
        assert page_text("query '<b>x</b>' failed") in text


def _handshake(port: int, origin: str | None, host: str = "127.0.0.1") -> bytes:
    """A raw websocket upgrade request (viser's subprotocol); returns the status line."""
    import viser

    lines = [
        "GET / HTTP/1.1",
        f"Host: {host}:{port}",
        "Upgrade: websocket",
        "Connection: Upgrade",
        f"Sec-WebSocket-Key: {base64.b64encode(os.urandom(16)).decode()}",
        "Sec-WebSocket-Version: 13",
        f"Sec-WebSocket-Protocol: viser-v{viser.__version__}",
    ]
    if origin is not None:
        lines.append(f"Origin: {origin}")
    with socket.create_connection((host, port), timeout=10) as s:
        s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        data = b""
        while b"\r\n" not in data:
            chunk = s.recv(1024)
            if not chunk:
                break
            data += chunk
    return data.split(b"\r\n")[0]


def test_a_websocket_from_a_foreign_origin_is_refused(caplog):
    from cspace_ompl.webview._server import ViewServer

    with ViewServer() as v:
        p = v.port
        for origin in (v.url, f"http://localhost:{p}", f"http://[::1]:{p}", None):
            assert _handshake(p, origin) == b"HTTP/1.1 101 Switching Protocols", origin
        for origin in (
            f"http://evil.example:{p}",
            f"http://localhost.evil.example:{p}",  # DNS rebinding: a name, not ours
            f"http://127.0.0.1:{p + 1}",  # another server on this machine
            f"https://127.0.0.1:{p}",
            "null",  # a sandboxed frame or a file:// page
            "http://127.0.0.1:notaport",
        ):
            assert _handshake(p, origin) == b"HTTP/1.1 403 Forbidden", origin
        # The page itself still loads over plain HTTP.
        with socket.create_connection(("127.0.0.1", p), timeout=10) as s:
            s.sendall(f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{p}\r\n\r\n".encode())
            assert s.recv(64).startswith(b"HTTP/1.1 200")
    # Another websockets server in this process is left alone.
    from websockets.sync.client import connect
    from websockets.sync.server import serve

    with serve(lambda ws: ws.send("hi"), "127.0.0.1", 0) as other:
        import threading

        threading.Thread(target=other.serve_forever, daemon=True).start()
        port = other.socket.getsockname()[1]
        with connect(f"ws://127.0.0.1:{port}", origin="http://evil.example") as c:
            assert c.recv(timeout=10) == "hi"
        other.shutdown()


def test_the_origin_policy_of_wildcard_and_named_hosts():
    from cspace_ompl.webview._handshake import OriginPolicy

    anywhere = OriginPolicy.for_server("0.0.0.0", 8080)
    assert anywhere.allows("http://127.0.0.1:8080") and anywhere.allows("http://[::1]:8080")
    assert anywhere.allows(f"http://{socket.gethostname()}:8080")
    assert not anywhere.allows("http://evil.example:8080")
    assert not anywhere.allows("http://192.0.2.1:8080")  # TEST-NET-1: not this machine
    lan = OriginPolicy.for_server("192.0.2.1", 8080)
    assert lan.allows("http://192.0.2.1:8080") and not lan.allows("http://127.0.0.1:8080")
    v6 = OriginPolicy.for_server("::1", 8080)
    assert v6.allows("http://[::1]:8080") and v6.allows("http://localhost:8080")
    assert not v6.allows("http://[::1]:8081") and not v6.allows("ws://[::1]:8080")


def test_a_client_that_hangs_up_mid_handshake_prints_nothing():
    """Finding 28: a probe that connects and closes made websockets print a traceback."""
    code = textwrap.dedent(
        """
        import socket, sys, time
        from cspace_ompl.webview._server import ViewServer
        v = ViewServer()
        socket.create_connection(("127.0.0.1", v.port)).close()       # nothing sent
        s = socket.create_connection(("127.0.0.1", v.port))
        s.sendall(b"GET / HTTP/1.1\\r\\n")                             # half a request
        s.close()
        s = socket.create_connection(("127.0.0.1", v.port))
        s.sendall(b"GET / HTTP/1.1\\r\\nUpgrade: websocket\\r\\n\\r\\n")  # no key
        s.recv(100)
        s.close()
        time.sleep(1.0)
        v.stop()
        print("ok")
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT
    )
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
    assert out.stderr == ""


def test_an_error_of_the_http_handler_is_still_logged(monkeypatch, caplog):
    """Quiet hang-ups must not hide a real failure (viser's own filter hides it)."""
    from cspace_ompl.webview._server import ViewServer

    with ViewServer() as v:

        def broken(self):
            raise RuntimeError("disk on fire")

        monkeypatch.setattr(Path, "read_bytes", broken)
        with caplog.at_level(logging.ERROR, logger="cspace_ompl.webview"):
            with socket.create_connection(("127.0.0.1", v.port), timeout=10) as s:
                s.sendall(f"GET /index.html HTTP/1.1\r\nHost: 127.0.0.1:{v.port}\r\n\r\n".encode())
                assert s.recv(64).startswith(b"HTTP/1.1 500")
            deadline = time.monotonic() + 10
            while not caplog.records and time.monotonic() < deadline:
                time.sleep(0.05)
        monkeypatch.undo()
    errors = [r for r in caplog.records if r.name == "cspace_ompl.webview"]
    assert errors and errors[0].exc_info and "disk on fire" in str(errors[0].exc_info[1])


def test_urls_put_ipv6_hosts_in_brackets():
    from cspace_ompl.webview._server import url_of

    assert url_of("::1", 8080) == "http://[::1]:8080"
    assert url_of("127.0.0.1", 80) == "http://127.0.0.1:80"
    assert url_of("localhost", 1) == "http://localhost:1"


def _has_ipv6_loopback() -> bool:
    try:
        with socket.socket(socket.AF_INET6) as s:
            s.bind(("::1", 0))
    except OSError:
        return False
    return True


@pytest.mark.skipif(not _has_ipv6_loopback(), reason="no IPv6 loopback here")
def test_a_server_on_ipv6_loopback_prints_a_url_that_works():
    from cspace_ompl.webview._server import ViewServer

    with ViewServer(host="::1") as v:
        assert v.url == f"http://[::1]:{v.port}" == v.local_url
        assert _handshake(v.port, v.url, host="::1") == b"HTTP/1.1 101 Switching Protocols"
    with ViewServer(host="[::1]") as v:  # as written in a URL
        assert v.host == "::1"


def test_screenshot_to_a_folder_is_refused_before_the_render(tmp_path, capsys):
    """Finding 9: it failed with exit 3 after the whole render."""
    folder = tmp_path / "shot.png"
    folder.mkdir()
    t0 = time.monotonic()
    rc = main(["view", str(ROOT / "tests/data/scenes/2r_seam.yaml"), "--screenshot", str(folder)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "is a folder" in err[0], err
    assert time.monotonic() - t0 < 60  # no scene load, no browser (seconds, not a render)


def _no_serving(monkeypatch):
    """Replace the serve-until-Ctrl-C loop: record the page and stop it."""
    import cspace_ompl.webview._server as server

    shown = []

    def once(page):
        shown.append(page)
        page.stop()

    monkeypatch.setattr(server, "serve_until_interrupt", once)
    return shown


def test_view_plan_of_an_unsolved_pose_goal_shows_the_start_and_says_so(
    tmp_path, monkeypatch, capsys
):
    """Finding 10: exit 3 (np.stack of a configuration and a PoseGoal)."""
    f = _scene_file(
        tmp_path,
        "pose_unsolvable",
        f"""
        # The posts at y = +-0.5 cut the torus: the tool pose (the FK of [pi, 0.5])
        # is reachable only in the other component.
        name: pose_unsolvable
        robot: {{urdf: {PLANAR_2R}}}
        obstacles:
          - {{name: up, type: cylinder, radius: 0.1, length: 1.0, pose: {{xyz: [0.0, 0.5, 0.0]}}}}
          - {{name: dn, type: cylinder, radius: 0.1, length: 1.0, pose: {{xyz: [0.0, -0.5, 0.0]}}}}
        queries:
          - name: other_side
            start: [0.0, 0.5]
            goal: {{link: tool, position: [-1.8776, -0.4794, 0.0], tolerance: {{position: 0.01}}}}
        planner: {{name: RRTConnect, time: 0.3, seed: 4}}
        """,
    )
    shown = _no_serving(monkeypatch)
    assert main(["view", str(f), "--plan"]) == 0
    out, err = capsys.readouterr()
    err = err.strip().splitlines()
    assert len(err) == 2 and "'other_side' was not solved" in err[0], err  # + "serving at"
    (page,) = shown
    np.testing.assert_allclose(page.states, [[0.0, 0.5]])
    assert "not solved" in page.note and "not solved" in page.status.content
    assert out.strip() == page.url


def test_explore_refuses_scenes_that_do_not_fit_up_front(tmp_path, monkeypatch, capsys):
    """Findings 10 and 27: a pose goal (exit 3 before); a 3R arm drawn as an SE(2) body."""
    pose = _scene_file(
        tmp_path,
        "pose",
        f"""
        name: pose
        robot: {{urdf: {PLANAR_2R}}}
        queries:
          - {{name: reach, start: [0.1, 0.0],
              goal: {{link: tool, position: [1.0, 1.0, 0.0], tolerance: {{position: 0.01}}}}}}
        """,
    )
    arm = ROOT / "tests" / "data" / "scenes" / "3r_seam.yaml"
    mobile = ROOT / "tests" / "data" / "scenes" / "mobile_manipulator_crates.yaml"
    for argv, words in (
        (["explore", "2r", "--scene", str(pose)], ("pose goal", "--goal")),
        (["explore", "se2", "--scene", str(arm)], ("not an SE(2) body", "explore 2r or 3r")),
        (["explore", "se2", "--scene", str(mobile)], ("not an SE(2) body",)),
    ):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("cspace-ompl: error:"), err
        assert all(w in err[0] for w in words), err
    # With --goal the pose goal does not matter; the SE(2) scene still works.
    shown = _no_serving(monkeypatch)
    assert main(["explore", "2r", "--scene", str(pose), "--goal", "1.0,0.5"]) == 0
    np.testing.assert_allclose(shown[-1].goal, [1.0, 0.5])
    lbody = ROOT / "tests" / "data" / "scenes" / "lbody_gap.yaml"
    assert main(["explore", "se2", "--scene", str(lbody)]) == 0
    np.testing.assert_allclose(shown[-1].pose, [-1.5, -0.5, 0.0])


# -- issue 27: sliders, ghosts, colliding stretches, plan outcomes, axes ------------------

MOBILE = ROOT / "tests" / "data" / "scenes" / "mobile_manipulator_crates.yaml"


def _bare_gui():
    from cspace_ompl.webview._server import ViewServer

    return ViewServer()


def test_angle_sliders_wrap_both_ways_and_limited_ones_stop_at_their_limits():
    from cspace_ompl.webview._config_slider import DEG, ConfigSlider

    got = []
    with _bare_gui() as view:
        gui = view.server.gui
        turn = ConfigSlider(gui, "θ (°)", 0.0, 360.0, 2.6, got.append, wraps=True)
        assert turn.handle.value == 149.0  # 2.6 rad = 148.97°, on a whole degree
        assert turn.user_set(150.0) == pytest.approx(150.0 / DEG)
        assert turn.user_set(365.0) == pytest.approx(5.0 / DEG)  # typed: modulo 360°
        assert turn.handle.value == 5.0
        turn.user_set(359.0)
        assert turn.user_set(360.0) == 0.0 and turn.handle.value == 0.0  # on round: thumb to 0
        turn.user_set(1.0)
        assert turn.user_set(0.0) == 0.0 and turn.handle.value == 360.0  # and back: thumb to 360
        assert turn.user_set(359.0) == pytest.approx(359.0 / DEG)  # the next press goes on
        lo, hi = -2.8 * DEG, 2.8 * DEG
        joint = ConfigSlider(gui, "joint1 (°)", lo, hi, 0.0, got.append)
        assert (joint.handle.min, joint.handle.max) == (-161.0, 161.0)  # whole degrees
        assert joint.user_set(1000.0) == pytest.approx(2.8, abs=1e-12)  # stops at the limit
        assert joint.handle.value == pytest.approx(hi)
        assert joint.user_set(-1000.0) == pytest.approx(-2.8, abs=1e-12)
        joint.set_value(0.5)  # the page moves it: rounded to 1°, no callback
        assert joint.handle.value == round(0.5 * DEG) and len(got) == 9
        metres = ConfigSlider(gui, "x (m)", -3.0, 3.0, 0.123, got.append, scale=1.0, step=0.01)
        assert metres.handle.value == pytest.approx(0.12)
        assert metres.user_set(7.0) == 3.0


def test_joint_sliders_follow_the_topology_of_each_coordinate():
    from cspace_ompl.scene._scene import load_scene
    from cspace_ompl.topology import euler_from_quaternion
    from cspace_ompl.webview._joint_sliders import JointSliders, slider_axes

    scene = load_scene(MOBILE)
    spec = scene.spec
    types = {j.name: j.type for j in scene.model.joints}
    axes = {a.label: a for a in slider_axes(spec, types, scene.queries[0].start)}
    assert list(axes) == [
        "base.x (m)",
        "base.y (m)",
        "base.yaw (°)",
        "shoulder_yaw (°)",
        "shoulder_pitch (°)",
        "elbow (°)",
        "wrist (°)",
    ]
    assert axes["base.x (m)"].lo == -3.0 and not axes["base.x (m)"].wraps  # the workspace
    assert axes["base.yaw (°)"].wraps and axes["wrist (°)"].wraps
    assert not axes["shoulder_yaw (°)"].wraps
    assert axes["shoulder_yaw (°)"].hi == pytest.approx(np.degrees(2.9))
    seen = []
    with _bare_gui() as view:
        js = JointSliders(view.server.gui, spec, types, scene.queries[0].start, seen.append)
        wrist = next(s for s, a in zip(js.sliders, js.axes) if a.label == "wrist (°)")
        wrist.user_set(200.0)  # typed past the end of the turn
        assert seen[-1][6] == pytest.approx(np.radians(-160.0)) and wrist.handle.value == -160.0
        np.testing.assert_array_equal(seen[-1][:6], scene.queries[0].start[:6])
    flyer = load_scene(ROOT / "tests" / "data" / "scenes" / "free_flyer_window.yaml")
    labels = [a.label for a in slider_axes(flyer.spec, {}, flyer.queries[0].start)]
    assert labels == [
        "base.x (m)",
        "base.y (m)",
        "base.z (m)",
        "base roll (°)",
        "base pitch (°)",
        "base yaw (°)",
    ]
    with _bare_gui() as view:
        out = []
        js = JointSliders(view.server.gui, flyer.spec, {}, flyer.queries[0].start, out.append)
        js.sliders[4].user_set(30.0)  # pitch
        rpy = euler_from_quaternion(out[-1][3:7])
        assert rpy[1] == pytest.approx(np.radians(30.0))
        assert np.linalg.norm(out[-1][3:7]) == pytest.approx(1.0)


def _thin_post_scene(tmp_path):
    """The planar 2R arm and a small sphere that only the motion between frames touches."""
    f = tmp_path / "post.yaml"
    f.write_text(
        textwrap.dedent(
            f"""\
            name: post
            robot: {{urdf: {ROOT / "robots" / "planar_2r.urdf"}}}
            obstacles:
              - {{name: post, type: sphere, radius: 0.03,
                 pose: {{xyz: [{1.5 * np.cos(0.375)}, {1.5 * np.sin(0.375)}, 0.0]}}}}
            queries: [{{name: q, start: [0.0, 0.0], goal: [1.0, 0.0]}}]
            """
        )
    )
    from cspace_ompl.scene._scene import load_scene

    return load_scene(f)


def test_colliding_stretches_are_the_intervals_validate_path_reports(tmp_path):
    from cspace_ompl.scene import validate_path
    from cspace_ompl.webview import PathViewer

    scene = _thin_post_scene(tmp_path)
    checker = scene.checker
    path = np.array([[0.0, 0.0], [1.0, 0.0]])
    with PathViewer(checker, path, frames=4) as v:
        assert v.controls.ready.wait(60)
        frames_valid = checker.is_valid_batch(v.states)
        assert frames_valid.all()  # no frame collides: the waypoints alone show nothing
        (s,) = v.controls.stretches
        # The interval the post lies in, and only it, is marked.
        bad = [
            i
            for i in range(len(v.states) - 1)
            if not validate_path(checker, v.states[i : i + 2]).valid
        ]
        assert bad == [1] and (s.first, s.last) == (1, 2)
        assert s.segment == 0 and 0.25 < s.t0 < 0.5
        assert not checker.is_valid(s.q)  # "step to next collision" shows a real contact
        html = v.controls.bar.content
        assert "data-stretches='1'" in html and "data-first='1' data-last='2'" in html
        assert v.controls.step_to_next_collision() is s
        np.testing.assert_allclose(v.q, checker.spec.wrap(s.q), atol=1e-12)
        assert v.index == 1 and v.colliding and "colliding stretch 1 / 1" in v.status.content
        # Nothing collides on a path around the post.
    with PathViewer(checker, np.array([[0.0, 0.0], [-1.0, 0.0]]), frames=4) as v:
        assert v.controls.ready.wait(60)
        assert v.controls.stretches == []
        assert v.controls.step_button.disabled
        assert "no collision along the path" in v.controls.bar.content


def test_viewer_ghosts_stand_at_the_path_ends_and_sliders_follow_the_timeline():
    from cspace_ompl.scene._scene import load_scene
    from cspace_ompl.webview import PathViewer
    from cspace_ompl.webview._config_slider import DEG
    from cspace_ompl.webview._viewer_controls import GHOST_GOAL, GHOST_START

    scene = load_scene(ARM_TABLE)
    checker = scene.checker
    query = scene.queries[0]
    path = np.stack([query.start, query.goal])
    with PathViewer(checker, path, frames=60) as v:
        c = v.controls
        # The robot the page draws at state k, with the frames' poses, is the ghost.
        for which, k in (("start", 0), ("goal", len(v.states) - 1)):
            v.show(k)
            frame = {
                link: (np.array(h.position), np.array(h.wxyz)) for link, h in v._frames.items()
            }
            handles = c.ghosts[which]
            assert len(handles) == len(v._visual_parts)
            for part, h in zip(v._visual_parts, handles):
                from cspace_ompl.topology import matrix_from_quaternion

                pos, wxyz = frame[part.link]
                rot = matrix_from_quaternion(np.r_[wxyz[1:], wxyz[0]])
                np.testing.assert_allclose(h.vertices, part.vertices @ rot.T + pos, atol=1e-5)
                assert tuple(h.color) == (GHOST_START if which == "start" else GHOST_GOAL)
        # A ghost is hidden where the robot stands on it.
        v.show(0)
        assert not c.ghost_visible("start") and c.ghost_visible("goal")
        v.show(len(v.states) // 2)
        assert c.ghost_visible("start") and c.ghost_visible("goal")
        assert all(h.visible for h in c.ghosts["start"])
        # The timeline moves the joint sliders.
        for ax, s in zip(c.joints.axes, c.joints.sliders):
            assert s.handle.value == round(v.states[v.index][ax.column] * DEG)
        # A joint slider moves the robot off the timeline; a limit stops it.
        k = v.index
        c.joints.sliders[0].user_set(1000.0)
        assert v.index == k and v.q[0] == pytest.approx(2.8, abs=1e-12)
        np.testing.assert_allclose(v.q[1:], v.states[k][1:], atol=1e-12)
        assert "joint sliders" in v.status.content
        v.show(k)  # and the timeline takes it back
        np.testing.assert_allclose(v.q, v.states[k])


def _band_explorer(**kw):
    """A 2R arm whose naive plan cannot succeed: a post near the base blocks θ₁ ≈ π."""
    from cspace_ompl.webview import ArmExplorer

    obstacles = [MovableObstacle(-0.5, 0.0, 0.1), MovableObstacle(1.3, 1.3, 0.2)]
    start, goal = np.array([np.pi / 2, 0.3]), np.array([3 * np.pi / 2, 0.3])
    return ArmExplorer((1.0, 1.0), obstacles, start=start, goal=goal, resolution=64, **kw)


def test_explorer_says_which_plan_failed_and_why_and_shows_both_lengths():
    from scipy import ndimage

    from cspace_ompl import torus

    with _band_explorer(plan_time=1.5) as ex:  # time enough on a loaded machine
        # The square has no free way from start to goal (no wrap-around), the torus has.
        free = ~arm_cspace_grid(
            [o.shape() for o in ex.cspace.obstacles], 256, lengths=(1, 1), link_radius=0.0
        ).occupancy
        lab, _ = ndimage.label(free)
        s, g = cell_from_config(ex.start, 256), cell_from_config(ex.goal, 256)
        assert lab[tuple(s)] != lab[tuple(g)]
        assert ex.plans["wrapped"].solved and not ex.plans["naive"].solved
        assert "RRTConnect found no exact path in 1.5 s" in ex.plans["naive"].reason
        text = ex.plan_text()
        assert "naive: no solution" in text and "wrapped**: length" in text
        w = ex.plans["wrapped"].length
        assert w >= torus(2).distance(ex.start, ex.goal) - 1e-9  # no shorter than the geodesic
        assert f"{w:.3f} rad" in text
        # Dragging the post away: the paths are cleared, said, then planned again.
        ex.move_obstacle(0, -1.6, -1.6, replan=False)
        assert ex.paths == {} and ex.plans == {}
        assert "the paths were cleared" in ex.plan_panel.content
        ex.move_obstacle(0, -1.6, -1.6)
        assert ex.plans["wrapped"].solved and ex.plans["naive"].solved
        w, n = ex.plans["wrapped"].length, ex.plans["naive"].length
        assert min(w, n) >= torus(2).distance(ex.start, ex.goal) - 1e-9
        assert f"**lengths**: wrapped {w:.3f} rad · naive {n:.3f} rad" in ex.plan_panel.content
        assert "planned again" in ex.plan_panel.content
        # A start in collision: both plans are refused, with the reason.
        ex.move_obstacle(1, *joint_positions_from_angles(ex.start, (1.0, 1.0))[1])
        for metric in ("wrapped", "naive"):
            assert not ex.plans[metric].solved
            assert "start configuration is invalid" in ex.plans[metric].reason
        assert "wrapped: no solution" in ex.plan_panel.content


def test_explorer_clicks_come_from_the_scene_and_sliders_step_one_degree():
    from types import SimpleNamespace

    from cspace_ompl.webview import ArmExplorer

    with ArmExplorer((1.0, 1.0), [MovableObstacle(1.2, 0.6, 0.3)], resolution=64) as ex:
        assert not ex._image._impl.click_cb  # not clickable: viser draws no outline on it
        x, y = ex.cspace_point([1.0, 2.0])
        down = SimpleNamespace(ray_origin=(x, y, 5.0), ray_direction=(0.0, 0.0, -1.0))
        ex._on_scene_click(down)
        assert ex.cspace.cell() == tuple(cell_from_config([1.0, 2.0], 64))
        ex._on_scene_click(SimpleNamespace(ray_origin=(0.1, 0.1, 5.0), ray_direction=(0, 0, -1)))
        assert ex.cspace.cell() == tuple(cell_from_config([1.0, 2.0], 64))  # workspace: no move
        s = ex.sliders[0]
        assert (s.handle.min, s.handle.max, s.handle.step) == (0.0, 360.0, 1.0)
        value = s.handle.value
        s.user_set(value + 1.0)
        assert ex.cspace.q[0] == pytest.approx(np.radians(value + 1.0))


def test_se2_explorer_has_axes_in_metres_and_theta_in_degrees():
    from types import SimpleNamespace

    from cspace_ompl.webview import SE2Explorer

    wall = np.array([[-0.1, -0.5], [0.1, -0.5], [0.1, 0.5], [-0.1, 0.5]])
    with SE2Explorer(obstacles=[wall], resolution=32, slices=4) as ex:
        labels = ex.axis_labels
        assert labels.count("y (m)") == 2 and "x (m)" in labels
        assert "x (m) of the reference point" in labels
        assert [t for t in labels if t.lstrip("-").isdigit()][:5] == ["-2", "-1", "0", "1", "2"]
        ex.theta.user_set(90.0)
        assert ex.pose[2] == pytest.approx(np.pi / 2)
        assert "θ = 90°" in ex._slice_label.text
        # A click on the slice moves the reference point; a click elsewhere does not.
        x, y = 0.7 + ex.offset, -0.4
        ex._on_click(SimpleNamespace(ray_origin=(x, y, 3.0), ray_direction=(0.0, 0.0, -1.0)))
        np.testing.assert_allclose(ex.pose[:2], [0.7, -0.4])
        ex._on_click(SimpleNamespace(ray_origin=(0.0, 0.0, 3.0), ray_direction=(0, 0, -1.0)))
        np.testing.assert_allclose(ex.pose[:2], [0.7, -0.4])
