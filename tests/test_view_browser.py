"""The pages in a real browser: Debian's Chromium, headless, driven by Playwright.

Every test serves its page on a free 127.0.0.1 port, loads it, acts through
the browser (mouse drags and clicks, keyboard on the slider) and checks the
pixels and the server's state against the library. The server is stopped at
the end of each test and its port must be closed.

Chromium: ``/usr/bin/chromium`` (or ``$CSPACE_CHROMIUM``). ``.ci/run`` installs
it and sets ``CSPACE_REQUIRE_BROWSER=1``, which turns a missing browser into
a failure; elsewhere the tests are skipped with the reason.

The screenshots the tests assert on are written to ``$CSPACE_SCREENSHOT_DIR``
when it is set (``docs/view/`` holds the ones made so, see the README's
"Seeing it"), else to the test's temporary folder.
"""

from __future__ import annotations

import contextlib
import io
import os
import socket
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("viser")
pytest.importorskip("playwright")

from cspace_ompl.errors import InputError
from cspace_ompl.geometry2d import (
    CircleObstacle,
    arm_cspace_grid,
    config_from_cell,
    joint_positions_from_angles,
    minkowski_sum_convex,
)
from cspace_ompl.webview._arm_cspace import FREE_RGB, PALETTE, MovableObstacle
from cspace_ompl.webview._browser import (
    ACTION_TIMEOUT_S,
    CHROMIUM_ARGS,
    find_chromium,
    settle,
    wait_for_scene,
)

ROOT = Path(__file__).resolve().parents[1]
ARM_TABLE = ROOT / "examples" / "scenes" / "arm_table.yaml"


@pytest.fixture(scope="module")
def browser():
    try:
        exe = find_chromium()
    except InputError as exc:
        if os.environ.get("CSPACE_REQUIRE_BROWSER"):
            pytest.fail(f"CSPACE_REQUIRE_BROWSER is set but {exc}")
        pytest.skip(f"no Chromium on this machine ({exc}); CI installs Debian's chromium")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=list(CHROMIUM_ARGS))
        yield b
        b.close()


class Served:
    """A served page and one browser tab on it; closes both, and checks the port."""

    def __init__(self, browser, page_obj) -> None:
        self.obj = page_obj
        self.tab = browser.new_page(viewport={"width": 1280, "height": 800})
        self.tab.set_default_timeout(ACTION_TIMEOUT_S * 1000)  # software WebGL, loaded CPU
        self.tab.goto(page_obj.url)
        wait_for_scene(self.tab)

    def close(self) -> None:
        self.tab.close()
        port = self.obj.view.port
        self.obj.stop()
        with pytest.raises(OSError), socket.create_connection(("127.0.0.1", port), timeout=1):
            pass


@pytest.fixture
def serve(browser):
    opened = []

    def _serve(page_obj):
        s = Served(browser, page_obj)
        opened.append(s)
        return s

    yield _serve
    for s in opened:
        s.close()


@pytest.fixture
def shots(tmp_path):
    """``save(name, png)``: keep a screenshot (``$CSPACE_SCREENSHOT_DIR`` or a temp folder)."""
    out = Path(os.environ.get("CSPACE_SCREENSHOT_DIR") or tmp_path)
    out.mkdir(parents=True, exist_ok=True)

    def save(name: str, png: bytes) -> Path:
        (out / name).write_bytes(png)
        return out / name

    return save


def body_text(tab) -> str:
    return tab.evaluate("() => document.body.innerText")


def thumb(tab, handle):
    """The keyboard-focusable thumb of a viser slider (its Mantine root has the handle's id)."""
    return tab.locator(f"[id='{handle._impl.uuid}'] [role=slider]")


def number_box(tab, handle):
    """The number box beside a viser slider."""
    return (
        tab.locator(f"[id='{handle._impl.uuid}']")
        .locator("xpath=..")
        .locator("input.mantine-NumberInput-input")
    )


def camera_position(page) -> np.ndarray:
    """The camera position the (one) browser tab reports to the page's server."""
    (client,) = page.server.get_clients().values()
    return np.array(client.camera.position, dtype=float)


def yellowish(img: np.ndarray) -> np.ndarray:
    """Pixels tinted by viser's yellow hover outline (0xfbff00 at 80 % over the panels)."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 190) & (g > 190) & (b < 175) & (r - b > 55)


def rgb(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def screen_points(tab, camera, xyz) -> np.ndarray:
    """Pixels (N, 2) of world points ``xyz`` (N, 3) for a top-down camera.

    ``camera`` is ``(position, look_at, up, fov_deg)`` looking straight down
    with up = +y. Pinhole model of three.js' perspective camera: ``f = (H/2) /
    tan(fov/2)`` with H the canvas height; +x is right and +y is up.
    """
    box = tab.locator("canvas").first.bounding_box()
    pos, _, _, fov = camera
    p = np.atleast_2d(np.asarray(xyz, dtype=float))
    f = (box["height"] / 2) / np.tan(np.radians(fov) / 2)
    depth = pos[2] - p[:, 2]
    return np.stack(
        [
            box["x"] + box["width"] / 2 + f * (p[:, 0] - pos[0]) / depth,
            box["y"] + box["height"] / 2 - f * (p[:, 1] - pos[1]) / depth,
        ],
        axis=1,
    )


def screen_point(tab, camera, xyz) -> tuple[float, float]:
    """Pixel of one world point (see :func:`screen_points`)."""
    x, y = screen_points(tab, camera, [xyz])[0]
    return float(x), float(y)


def wait_until(cond, timeout: float = 30.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.05)
    return bool(cond())


def zoom_on_cspace(ex):
    """A top-down camera whose view is filled by the C-space square (≈ 5 px per cell)."""
    x0, y0, side = ex.layout["cspace"]
    fov = 50.0
    height = side / 2 * 1.05 / np.tan(np.radians(fov / 2))
    cam = (
        (x0 + side / 2, y0 + side / 2, height),
        (x0 + side / 2, y0 + side / 2, 0.0),
        (0.0, 1.0, 0.0),
        fov,
    )
    ex.view.set_camera(*cam)
    return cam


def shown_cspace(tab, ex, cam) -> tuple[np.ndarray, np.ndarray]:
    """The C-space grid as the browser shows it, and where it can be seen.

    Returns ``shown`` (True where a cell's centre pixel has the obstacle's
    colour rather than the free colour) and ``visible`` (False for cells
    under the red marker of the arm's configuration).
    """
    img = rgb(settle(tab, 0.7))
    r = ex.cspace.resolution
    cells = np.stack(np.meshgrid(np.arange(r), np.arange(r), indexing="ij"), -1).reshape(-1, 2)
    xy = ex.cspace_point(config_from_cell(cells, r))
    px = screen_points(tab, cam, np.column_stack([xy, np.zeros(len(xy))]))
    col = img[np.floor(px[:, 1]).astype(int), np.floor(px[:, 0]).astype(int)]
    free = np.linalg.norm(col - np.array(FREE_RGB), axis=1)
    blocked = np.linalg.norm(col - np.array(PALETTE[0]), axis=1)
    marker = screen_points(tab, cam, [ex._marker.position])[0]
    edge = screen_points(
        tab, cam, [np.add(ex._marker.position, (0.025 * ex.layout["cspace"][2], 0, 0))]
    )
    radius = np.linalg.norm(edge[0] - marker) + 4.0
    visible = np.linalg.norm(px - marker, axis=1) > radius
    return (blocked < free).reshape(r, r), visible.reshape(r, r)


def interior(grid: np.ndarray) -> np.ndarray:
    """Cells whose 8 neighbours (on the torus) have their value: safe to sample at a pixel."""
    same = np.ones_like(grid)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            same &= np.roll(np.roll(grid, di, 0), dj, 1) == grid
    return same


def test_viewer_robot_colours_slider_to_the_end_and_red_links_in_collision(serve):
    from cspace_ompl.scene._scene import load_scene
    from cspace_ompl.webview import PathViewer

    scene = load_scene(ARM_TABLE)
    checker = scene.checker
    rng = np.random.default_rng(5)
    bad = next(
        q
        for q in checker.spec.sample(rng, 2000)
        if any("hits obstacle" in r for r in checker.collisions(q))
    )
    query = scene.queries[0]
    path = np.stack([query.start, bad, query.goal])
    s = serve(PathViewer(checker, path))
    v, tab = s.obj, s.tab

    def scene_part(img):  # left of the floating control panel (its icons are coloured)
        return img[:, :930]

    def orange(img):  # the arm's "orange" material, rgba 0.9 0.5 0.1, lit
        img = scene_part(img)
        r, g, b = img[..., 0], img[..., 1], img[..., 2]
        return int(np.count_nonzero((r > 150) & (r - g > 50) & (g - b > 40) & (b < 90)))

    img = rgb(tab.screenshot())
    assert img.std() > 10 and len(np.unique(img.reshape(-1, 3), axis=0)) > 200  # not blank
    with_robot = orange(img)
    assert with_robot > 150

    def green(img):  # the collision shapes' colour (60, 200, 120), translucent and lit
        img = scene_part(img)
        r, g, b = img[..., 0], img[..., 1], img[..., 2]
        return int(np.count_nonzero((g > r + 40) & (g > b + 20)))

    assert green(img) < 20
    # The timeline slider, from the keyboard, reaches the path's last state.
    slider = tab.get_by_role("slider").first
    slider.focus()
    slider.press("End")
    last = len(v.states) - 1
    assert wait_until(lambda: v.index == last)
    np.testing.assert_allclose(v.q, checker.spec.wrap(query.goal), atol=1e-9)
    assert slider.get_attribute("aria-valuenow") == str(last)

    # Scrub to the invalid waypoint: its links turn red, as the checker says.
    k_bad = int(np.argmin(np.abs(v.states - checker.spec.wrap(bad)).sum(axis=1)))
    field = tab.locator(".mantine-NumberInput-input").first  # the slider's number box
    field.fill(str(k_bad))
    field.press("Enter")
    assert wait_until(lambda: v.index == k_bad)
    np.testing.assert_allclose(v.q, checker.spec.wrap(bad), atol=1e-9)
    assert v.colliding and all(link in v._visuals or link == "" for link in v.colliding)
    img = scene_part(rgb(settle(tab, 0.7)))
    red = (img[..., 0] > 150) & (img[..., 1] < 70) & (img[..., 2] < 70)
    assert np.count_nonzero(red) > 50

    # Play runs the animation forward.
    tab.get_by_role("button", name="Play").click()
    assert wait_until(lambda: v.index > k_bad + 3)
    v.set_playing(False)

    # Visual meshes off, collision geometry on: the orange goes, the green comes.
    tab.get_by_text("visual meshes").click()
    tab.get_by_text("collision geometry").click()
    assert wait_until(lambda: not v.show_visual.value and v.show_collision.value)
    img = rgb(settle(tab, 0.7))
    assert orange(img) < 0.1 * with_robot  # those pixels were the robot's visuals
    assert green(img) > 150


MOBILE = ROOT / "tests" / "data" / "scenes" / "mobile_manipulator_crates.yaml"


def test_viewer_ghosts_colliding_stretches_step_and_joint_sliders(serve, shots):
    """Issue 27, item 4, on one page: a mobile manipulator driving straight through a crate."""
    from cspace_ompl.scene import validate_path
    from cspace_ompl.scene._scene import load_scene
    from cspace_ompl.webview import PathViewer
    from cspace_ompl.webview._config_slider import DEG

    scene = load_scene(MOBILE)
    checker = scene.checker
    query = scene.queries[0]
    path = np.stack([query.start, query.goal])
    assert not validate_path(checker, path).valid  # the straight line collides
    s = serve(PathViewer(checker, path))
    v, tab = s.obj, s.tab
    c = v.controls
    assert c.ready.wait(120)
    stretches = c.stretches
    assert stretches  # found by validate_path between frames

    # The timeline bar: one red block per stretch, where the stretch is.
    def bar_state():
        return tab.evaluate(
            """() => {
                const bar = document.querySelector('#cspace-timeline');
                if (!bar) return null;
                const hits = [...bar.querySelectorAll('.cspace-hit')].map(
                    (h) => [+h.dataset.first, +h.dataset.last]);
                return [bar.dataset.stretches, hits];
            }"""
        )

    want = [str(len(stretches)), [[x.first, x.last] for x in stretches]]
    assert wait_until(lambda: bar_state() == want, timeout=60), (bar_state(), want)
    img = rgb(settle(tab, 0.7))
    box = tab.locator(".cspace-hit").first.bounding_box()
    red = img[int(box["y"] + box["height"] / 2), int(box["x"] + box["width"] / 2)]
    assert red[0] > 200 and red[1] < 80 and red[2] < 80, red
    bar = tab.locator("#cspace-timeline > div").first.bounding_box()
    if stretches[0].first > 3:  # the grey before the first stretch
        x = bar["x"] + 0.5 * (box["x"] - bar["x"])
        grey = img[int(bar["y"] + bar["height"] / 2), int(x)]
        assert abs(int(grey[0]) - int(grey[2])) < 20 and 190 < grey[0] < 240, grey

    # Ghosts: green at the start, purple at the goal, both seen from a middle state.
    def scene_part(img):
        return img[:, :930]

    def purple(img):
        r, g, b = (scene_part(img)[..., k] for k in range(3))
        return int(np.count_nonzero((b > g + 40) & (r > g + 20)))

    def green(img):
        r, g, b = (scene_part(img)[..., k] for k in range(3))
        return int(np.count_nonzero((g > r + 40) & (g > b + 20)))

    mid = len(v.states) // 2
    field = tab.locator(".mantine-NumberInput-input").first
    field.fill(str(mid))
    field.press("Enter")
    assert wait_until(lambda: v.index == mid)
    png = settle(tab, 0.7)
    shots("view_ghosts.png", png)
    on = rgb(png)
    assert purple(on) > 300 and green(on) > 300, (purple(on), green(on))
    tab.get_by_text("start and goal ghosts").click()
    assert wait_until(lambda: not c.show_ghosts.value)
    off = rgb(settle(tab, 0.7))
    assert purple(off) < 0.1 * purple(on) and green(off) < 0.1 * green(on)
    tab.get_by_text("start and goal ghosts").click()
    assert wait_until(lambda: c.show_ghosts.value)

    # Step to next collision: the first colliding configuration validate_path found.
    tab.get_by_role("button", name="step to next collision").click()
    assert wait_until(lambda: c.current == 0)
    first = stretches[0]
    np.testing.assert_allclose(v.q, checker.spec.wrap(first.q), atol=1e-12)
    assert not checker.is_valid(v.q) and v.colliding
    assert wait_until(lambda: f"colliding stretch 1 / {len(stretches)}" in body_text(tab))
    assert tab.get_by_role("slider").first.get_attribute("aria-valuenow") == str(first.first)
    png = settle(tab, 0.7)
    shots("view_step_to_collision.png", png)
    img = scene_part(rgb(png))
    hit = (img[..., 0] > 150) & (img[..., 1] < 70) & (img[..., 2] < 70)
    assert np.count_nonzero(hit) > 50

    # Joint sliders: the wrist and the base yaw wrap, the shoulder stops at its limit.
    sliders = {a.label: sl for a, sl in zip(c.joints.axes, c.joints.sliders)}
    wrist = thumb(tab, sliders["wrist (°)"].handle)
    wrist.focus()
    k = v.index
    wrist.press("End")  # 180° is -180°: the thumb goes round to the other end
    assert wait_until(lambda: sliders["wrist (°)"].handle.value == -180.0)
    assert v.q[6] == pytest.approx(-np.pi) and v.index == k
    assert wait_until(lambda: wrist.get_attribute("aria-valuenow") == "-180")
    wrist.press("ArrowRight")  # one press: exactly 1°
    assert wait_until(lambda: v.q[6] == pytest.approx(np.radians(-179.0)))
    wrist.press("Home")
    # the page and the server agree on -180° before the next key (a busy machine lags)
    assert wait_until(lambda: v.q[6] == pytest.approx(-np.pi))
    settle(tab, 0.5)  # and the page has drawn it
    wrist.press("ArrowLeft")  # and round the other way
    assert wait_until(lambda: v.q[6] == pytest.approx(np.radians(179.0)))
    shoulder = thumb(tab, sliders["shoulder_yaw (°)"].handle)
    shoulder.focus()
    shoulder.press("End")
    assert wait_until(lambda: v.q[3] == pytest.approx(2.9, abs=1e-12))  # the URDF limit
    shoulder.press("ArrowRight")
    time.sleep(1.0)
    assert v.q[3] == pytest.approx(2.9, abs=1e-12)  # and no further
    assert sliders["shoulder_yaw (°)"].handle.value == pytest.approx(2.9 * DEG)
    box_x = number_box(tab, sliders["base.x (m)"].handle)
    box_x.fill("5")
    box_x.press("Enter")
    assert wait_until(lambda: v.q[0] == pytest.approx(3.0))  # the workspace bound
    assert "joint sliders (off the timeline)" in body_text(tab)
    np.testing.assert_allclose(v.q[[1, 2, 4, 5]], checker.spec.wrap(first.q)[[1, 2, 4, 5]])
    assert bool(v.colliding) == (not checker.is_valid(v.q))  # the page says what the checker says
    shots("view_joint_sliders.png", settle(tab, 0.7))


def test_dragging_an_obstacle_redraws_the_cspace_as_the_library_grid(serve):
    from cspace_ompl.webview import ArmExplorer

    lengths, rho = (1.0, 1.0), 0.05
    ex = ArmExplorer(lengths, [MovableObstacle(1.2, 0.6, 0.3)], link_radius=rho, resolution=128)
    zoom = zoom_on_cspace(ex)
    s = serve(ex)
    tab = s.tab
    old = arm_cspace_grid([CircleObstacle(1.2, 0.6, 0.3)], 128, lengths=lengths, link_radius=rho)
    shown, visible = shown_cspace(tab, ex, zoom)
    safe = interior(old.occupancy) & visible
    np.testing.assert_array_equal(shown[safe], old.occupancy[safe])

    # Back to the overview, and drag the disc with the mouse.
    ex.view.set_camera(*ex.camera)
    settle(tab, 0.7)
    a = screen_point(tab, ex.camera, (1.2, 0.6, 0.01))
    target = np.array([-0.4, 1.1])
    b = screen_point(tab, ex.camera, (*target, 0.01))
    updates = ex.updates
    tab.mouse.move(*a)
    tab.mouse.down()
    tab.mouse.move((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, steps=3)
    tab.mouse.move(*b, steps=3)
    tab.mouse.up()
    ob = ex.cspace.obstacles[0]
    assert wait_until(lambda: np.hypot(ob.cx - target[0], ob.cy - target[1]) < 0.05)
    assert ex.updates > updates

    new = arm_cspace_grid(
        [CircleObstacle(ob.cx, ob.cy, 0.3)], 128, lengths=lengths, link_radius=rho
    )
    changed = old.occupancy != new.occupancy
    assert changed.sum() > 500
    zoom = zoom_on_cspace(ex)
    shown, visible = shown_cspace(tab, ex, zoom)
    safe = interior(new.occupancy) & visible
    np.testing.assert_array_equal(shown[safe], new.occupancy[safe])
    assert (shown[changed & safe] != old.occupancy[changed & safe]).all()  # the image changed
    assert (shown == new.occupancy).mean() > 0.98


def test_explorer_plans_drags_clicks_and_keys_as_the_panel_says(serve, shots):
    """Issue 27, item 5, on one page: plan outcomes, the drag note, clicks, 1° key steps."""
    from cspace_ompl.webview import ArmExplorer

    post = MovableObstacle(-0.5, 0.0, 0.1)  # blocks θ₁ ≈ π for every θ₂: naive cannot pass
    ex = ArmExplorer(
        (1.0, 1.0),
        [post, MovableObstacle(1.2, 0.6, 0.3)],
        resolution=128,
        start=np.array([np.pi / 2, 0.3]),
        goal=np.array([3 * np.pi / 2, 0.3]),
        plan_time=1.5,
    )
    s = serve(ex)
    tab = s.tab
    r = ex.cspace.resolution

    # A failed plan says so, with its metric and the reason; the solved one its length.
    assert ex.plans["wrapped"].solved and not ex.plans["naive"].solved
    w = ex.plans["wrapped"].length
    assert wait_until(lambda: "naive: no solution" in body_text(tab))
    text = body_text(tab)
    assert "RRTConnect found no exact path in 1.5 s" in text
    assert f"wrapped: length {w:.3f} rad" in text
    shots("explore_plan_failed.png", settle(tab, 0.7))

    # Dragging the post clears the paths, and the panel says so; letting go replans.
    a = screen_point(tab, ex.camera, (post.cx, post.cy, 0.01))
    b = screen_point(tab, ex.camera, (-1.6, -1.6, 0.01))
    tab.mouse.move(*a)
    tab.mouse.down()
    tab.mouse.move((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, steps=3)
    assert wait_until(lambda: "the paths were cleared" in body_text(tab))
    assert ex.paths == {}
    shots("explore_paths_cleared.png", settle(tab, 0.7))
    tab.mouse.move(*b, steps=3)
    tab.mouse.up()
    assert wait_until(lambda: "planned again" in body_text(tab), timeout=60)
    assert ex.plans["wrapped"].solved and ex.plans["naive"].solved
    w, n = ex.plans["wrapped"].length, ex.plans["naive"].length
    assert f"lengths: wrapped {w:.3f} rad · naive {n:.3f} rad" in body_text(tab)
    shots("explore_lengths.png", settle(tab, 0.7))

    # Clicks on the square move the arm, and leave no yellow over the square.
    zoom = zoom_on_cspace(ex)
    assert wait_until(lambda: np.allclose(camera_position(ex), zoom[0], atol=1e-3)), (
        camera_position(ex),
        zoom[0],
    )
    settle(tab, 0.7)  # the page has the new camera: now pixels map to cells

    def cell_pixel(cell):
        x, y = ex.cspace_point(config_from_cell(cell, r))
        return screen_point(tab, zoom, (x, y, 0.0))

    for cell in [(40, 90), (100, 17)]:
        tab.mouse.click(*cell_pixel(cell))
        assert wait_until(lambda c=cell: ex.cspace.cell() == c), (cell, ex.cspace.cell())
        with ex.view.lock:  # the page's update of the arm runs on viser's thread
            q = ex.cspace.q
            positions = [node.position[:2] for node in ex._links]
        d = np.abs((q - config_from_cell(cell, r) + np.pi) % (2 * np.pi) - np.pi)
        assert d.max() <= np.pi / r + 1e-9
        joints = joint_positions_from_angles(q, ex.cspace.lengths)
        for k, pos in enumerate(positions):
            np.testing.assert_allclose(pos, joints[k], atol=1e-6)
    png = settle(tab, 0.7)  # the pointer still rests on the square
    shots("explore_after_click.png", png)
    img = rgb(png)
    x0, y0, side = ex.layout["cspace"]
    (u0, v1), (u1, v0) = screen_points(tab, zoom, [(x0, y0, 0), (x0 + side, y0 + side, 0)])
    square = img[int(v0) + 2 : int(v1) - 2, int(u0) + 2 : int(u1) - 2]
    assert yellowish(square).mean() < 0.01, yellowish(square).mean()
    free = np.linalg.norm(square - np.array(FREE_RGB), axis=-1) < 12
    assert free.mean() > 0.5  # most of the square shows the free colour itself, untinted

    # One arrow-key press turns θ₁ by exactly 1°, and leaves the camera where it is (viser
    # turns the camera on arrow keys unless the page keeps them on the slider).
    knob = thumb(tab, ex.sliders[0].handle)
    knob.focus()
    start = float(ex.sliders[0].handle.value)
    eye = camera_position(ex)
    for press in (1, 2):
        knob.press("ArrowRight")
        assert wait_until(lambda p=press: ex.cspace.q[0] == pytest.approx(np.radians(start + p)))
        assert knob.get_attribute("aria-valuenow") == f"{start + press:g}"
    time.sleep(1.0)
    np.testing.assert_allclose(camera_position(ex), eye, atol=1e-6)

    # A drag across the square drags the arm along.
    a, b = cell_pixel((20, 20)), cell_pixel((64, 70))
    tab.mouse.move(*a)
    tab.mouse.down()
    tab.mouse.move(*b, steps=4)
    tab.mouse.up()
    assert wait_until(lambda: np.abs(np.subtract(ex.cspace.cell(), (64, 70))).max() <= 1), (
        ex.cspace.cell()
    )


def test_se2_theta_slider_shows_the_library_slice(serve, shots):
    from cspace_ompl.geometry2d import cobstacle_pieces, points_in_pieces
    from cspace_ompl.webview import SE2Explorer
    from cspace_ompl.webview._se2_page import LBODY

    walls = [
        np.array([[-0.1, 0.35], [0.1, 0.35], [0.1, 2.0], [-0.1, 2.0]]),
        np.array([[-0.1, -2.0], [0.1, -2.0], [0.1, -0.35], [-0.1, -0.35]]),
    ]
    s = serve(SE2Explorer(LBODY, walls, resolution=96))
    ex, tab = s.obj, s.tab
    box = number_box(tab, ex.theta.handle)  # θ in degrees
    box.fill("90")
    box.press("Enter")
    assert wait_until(lambda: abs(ex.pose[2] - np.pi / 2) < 1e-12)
    xs, ys = ex.cell_centres()
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel()], 1)
    ref = np.zeros(len(pts), dtype=bool)
    for w in walls:
        ref |= points_in_pieces(pts, cobstacle_pieces(LBODY, w, np.pi / 2))
    ref = ref.reshape(gx.shape)
    np.testing.assert_array_equal(ex.occupancy, ref)
    # And the browser shows it: sample cell centres of the slice panel.
    png = settle(tab, 0.7)
    shots("explore_se2_axes.png", png)
    img = rgb(png)
    sel = np.argwhere(interior_plane(ref))
    marker = np.array([ex.pose[0], ex.pose[1]])
    far = np.hypot(xs[sel[:, 0]] - marker[0], ys[sel[:, 1]] - marker[1]) > 1.1  # body outline
    sel = sel[far]
    pts = np.column_stack([xs[sel[:, 0]] + ex.offset, ys[sel[:, 1]], np.zeros(len(sel))])
    px = np.floor(screen_points(tab, ex.camera, pts)).astype(int)
    c = img[px[:, 1], px[:, 0]]
    shown = np.linalg.norm(c - np.array(FREE_RGB), axis=1) > 60
    bad = shown != ref[sel[:, 0], sel[:, 1]]
    assert not bad.any(), (sel[bad].tolist(), px[bad].tolist(), c[bad].tolist())
    # Axes: a dark line under the slice and under the workspace, tick labels below it.
    x0, x1, y0, y1 = ex.bounds
    pad = 0.03 * max(x1 - x0, y1 - y0)
    for dx in (0.0, ex.offset):
        for x in np.linspace(x0 + 0.1, x1 - 0.1, 7):
            u, v = screen_point(tab, ex.camera, (x + dx, y0 - pad, 0.0))
            strip = img[int(v) - 3 : int(v) + 4, int(u)]
            assert strip.sum(axis=1).min() < 450, (x, dx, strip.tolist())  # (70, 70, 80)
        for tick in (-2, 0, 2):  # "-2", "0", "2" written under their ticks
            u, v = screen_point(tab, ex.camera, (tick + dx, y0 - pad, 0.0))
            label = img[int(v) + 6 : int(v) + 24, int(u) - 8 : int(u) + 9]
            assert label.sum(axis=-1).min() < 400, (tick, dx)
    # One arrow-key press turns the body by exactly 1°.
    knob = thumb(tab, ex.theta.handle)
    knob.focus()
    eye = camera_position(ex)
    knob.press("ArrowRight")
    assert wait_until(lambda: ex.pose[2] == pytest.approx(np.radians(91.0), abs=1e-12))
    time.sleep(1.0)
    np.testing.assert_allclose(camera_position(ex), eye, atol=1e-6)
    # A click on the slice moves the reference point there and leaves no yellow over it.
    target = (0.9, -1.0)
    tab.mouse.click(*screen_point(tab, ex.camera, (target[0] + ex.offset, target[1], 0.0)))
    assert wait_until(lambda: np.hypot(*(ex.pose[:2] - target)) < 0.05)
    img = rgb(settle(tab, 0.7))
    (u0, v1), (u1, v0) = screen_points(
        tab, ex.camera, [(x0 + ex.offset, y0, 0), (x1 + ex.offset, y1, 0)]
    )
    panel = img[int(v0) + 2 : int(v1) - 2, int(u0) + 2 : int(u1) - 2]
    assert yellowish(panel).mean() < 0.01


def interior_plane(grid: np.ndarray) -> np.ndarray:
    """Like :func:`interior` but without wrap-around (the SE(2) slice is a rectangle)."""
    g = np.pad(grid, 1, mode="edge")
    same = np.ones_like(grid)
    n, m = grid.shape
    for di in (0, 1, 2):
        for dj in (0, 1, 2):
            same &= g[di : di + n, dj : dj + m] == grid
    return same


def test_minkowski_vertex_drag_updates_the_sum_and_the_cobstacle(serve):
    from cspace_ompl.webview import MinkowskiPage

    s = serve(MinkowskiPage())
    page, tab = s.obj, s.tab
    a0 = page.a.copy()
    v = page.b[1].copy()
    target = v + np.array([0.4, -0.1])
    p0 = screen_point(tab, page.camera, (*v, 0.05))
    p1 = screen_point(tab, page.camera, (*target, 0.05))
    tab.mouse.move(*p0)
    tab.mouse.down()
    tab.mouse.move(*p1, steps=4)
    tab.mouse.up()
    assert wait_until(lambda: np.linalg.norm(page.b[1] - target) < 0.05)
    np.testing.assert_allclose(page.sum, minkowski_sum_convex(a0, page.b))
    np.testing.assert_allclose(page.cobstacle, minkowski_sum_convex(page.b, -a0))
    img = rgb(settle(tab, 0.7))
    # The C-obstacle's purple, seen through its 45 % opacity, where neither A nor B covers it.
    from cspace_ompl.geometry2d import points_in_convex_polygon

    lo, hi = page.cobstacle.min(axis=0), page.cobstacle.max(axis=0)
    grid = np.stack(np.meshgrid(np.linspace(lo[0], hi[0], 40), np.linspace(lo[1], hi[1], 40)), -1)
    pts = grid.reshape(-1, 2)
    inside = points_in_convex_polygon(pts, page.cobstacle)
    for poly in (page.a, page.b):
        inside &= ~points_in_convex_polygon(pts, poly)
    px = np.floor(
        screen_points(tab, page.camera, np.column_stack([pts[inside], np.zeros(inside.sum())]))
    )
    c = img[px[:, 1].astype(int), px[:, 0].astype(int)]
    purple = (c[:, 2] > c[:, 1] + 20) & (c[:, 0] > c[:, 1])  # blue and red above green
    assert purple.mean() > 0.9


# -- hardening (issue 23) ------------------------------------------------------------------

HOSTILE_NAMES = (
    '<img src=x onerror="window.__pwned_img = 1">',
    '<iframe srcdoc="<script>parent.__pwned_iframe = 1</script>"></iframe>',
)


@contextlib.contextmanager
def tab_at(browser, url: str):
    """A tab on ``url``, without waiting for the 3-D scene (these tests read the DOM)."""
    tab = browser.new_page(viewport={"width": 1280, "height": 800})
    tab.set_default_timeout(ACTION_TIMEOUT_S * 1000)
    try:
        tab.goto(url)
        yield tab
    finally:
        tab.close()


def _flags(tab) -> list:
    return tab.evaluate("() => [window.__pwned_img ?? null, window.__pwned_iframe ?? null]")


def test_names_holding_html_run_no_script_and_show_as_text(browser, tmp_path):
    """Finding 1: an obstacle name went unescaped into viser's markdown panel."""
    import textwrap

    from cspace_ompl.scene._scene import load_scene
    from cspace_ompl.webview import PathViewer
    from cspace_ompl.webview._server import ViewServer

    # The control: the same names as raw markdown in a bare viser page do run.
    with ViewServer() as bare:
        for name in HOSTILE_NAMES:
            bare.server.gui.add_markdown(name)
        with tab_at(browser, bare.url) as tab:
            assert wait_until(lambda: _flags(tab)[1] == 1, timeout=60), _flags(tab)

    obstacles = "\n".join(
        f"  - {{name: {n!r}, type: cylinder, radius: 0.1, length: 1.0, "
        f"pose: {{xyz: [{0.3 + 0.4 * k}, 0.0, 0.0]}}}}"
        for k, n in enumerate(HOSTILE_NAMES)
    )
    f = tmp_path / "hostile.yaml"
    f.write_text(
        textwrap.dedent(
            f"""\
            name: hostile
            robot: {{urdf: {ROOT / "robots" / "planar_2r.urdf"}}}
            queries: [{{name: q, start: [0.0, 1.5708], goal: [1.0, 1.5708]}}]
            obstacles:
            """
        )
        + obstacles
        + "\n"
    )
    checker = load_scene(f).checker
    assert {r.obstacle for r in checker.collisions([0.0, np.pi / 2])} == set(HOSTILE_NAMES)
    with (
        PathViewer(checker, start=[0.0, np.pi / 2], note=HOSTILE_NAMES[1]) as v,
        tab_at(browser, v.url) as tab,
    ):

        def text() -> str:
            return tab.evaluate("() => document.body.innerText")

        assert wait_until(lambda: "in collision" in text(), timeout=60)
        time.sleep(1.0)  # an iframe's script would have run by now (it ran in the control)
        assert _flags(tab) == [None, None]
        for name in HOSTILE_NAMES:
            assert f"hits obstacle '{name}'" in text()  # the literal characters
        assert HOSTILE_NAMES[1] in text()  # the note
        assert tab.evaluate("() => document.querySelectorAll('iframe, img[onerror]').length") == 0


def _try_websocket(tab, url: str) -> str:
    import viser

    return tab.evaluate(
        """([url, proto]) => new Promise((resolve) => {
            const ws = new WebSocket(url, [proto]);
            ws.onopen = () => { resolve("open"); ws.close(); };
            ws.onerror = () => resolve("refused");
        })""",
        [url, f"viser-v{viser.__version__}"],
    )


def test_a_page_of_another_origin_cannot_open_the_viewer_websocket(browser):
    """Finding 2: any page could read the scene through the websocket."""
    import http.server
    import threading

    from cspace_ompl.webview import MinkowskiPage

    page = MinkowskiPage()
    ws_url = f"ws://127.0.0.1:{page.view.port}"
    with tab_at(browser, page.url) as tab:
        assert _try_websocket(tab, ws_url) == "open"  # the viewer's own page

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def do_GET(self):
            body = b"<!doctype html><title>elsewhere</title>"
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args):
            pass

    other = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
    threading.Thread(target=other.serve_forever, daemon=True).start()
    try:
        with tab_at(browser, f"http://127.0.0.1:{other.server_address[1]}/") as tab:
            assert _try_websocket(tab, ws_url) == "refused"
    finally:
        other.shutdown()
        other.server_close()
        page.stop()


def test_screenshot_of_a_server_on_ipv6_loopback(browser, tmp_path):
    """Finding 9: the URL was printed as http://::1:PORT and the screenshot failed.

    In a subprocess: Playwright's sync API does not nest inside this module's browser.
    """
    import subprocess
    import sys

    try:
        with socket.socket(socket.AF_INET6) as probe:
            probe.bind(("::1", 0))
    except OSError:
        pytest.skip("no IPv6 loopback here")
    out = tmp_path / "v6.png"
    argv = ["explore", "minkowski", "--host", "::1", "--screenshot", str(out)]
    run = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", *argv],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == f"wrote {out}" and run.stderr == ""
    img = rgb(out.read_bytes())
    assert img.shape == (800, 1280, 3) and img.std() > 10  # a rendered page, not blank
