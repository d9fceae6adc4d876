"""Figures tell the truth and fit: labels, titles inside the figure, markers on their slice.

Every figure the package draws (the C-space geometry figures, the comparison
report's box plots and torus figures, the trajectory figure) is rendered
with Agg and checked from the matplotlib objects:

* every axis has a label (an x axis shared with the row below may leave it
  to that row, if its own tick labels are hidden too);
* every title (axes titles, left and right ones included, and figure texts
  such as the suptitle) lies inside the figure, by the renderer's extents,
  and no two titles of one row overlap;
* in the 3R ``cobs`` figure, the start and the goal are marked on the slice
  nearest their θ₃ (computed here from the grid's resolution), and the
  legends sit outside the drawings.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from matplotlib.backends.backend_agg import FigureCanvasAgg

from cspace_ompl.geometry2d import CircleObstacle, arm_cspace_grid

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "tests" / "data" / "scenes"
TWO_PI = 2.0 * np.pi


def renderer_of(fig):
    if not hasattr(fig.canvas, "get_renderer"):
        FigureCanvasAgg(fig)
    fig.draw_without_rendering()
    return fig.canvas.get_renderer()


def visible_axes(fig):
    return [ax for ax in fig.axes if ax.get_visible()]


def all_titles(fig):
    """Every title Text, found here (not with the code under test's own helper)."""
    out = []
    for ax in visible_axes(fig):
        out += [t for t in (ax.title, ax._left_title, ax._right_title) if t.get_text()]
    return out + [t for t in fig.texts if t.get_visible() and t.get_text()]


def assert_axes_labelled(fig) -> None:
    renderer_of(fig)
    for ax in visible_axes(fig):
        name = ax.get_title() or repr(ax)
        assert ax.get_ylabel().strip(), f"{name}: no y label"
        if hasattr(ax, "get_zlabel"):
            assert ax.get_zlabel().strip(), f"{name}: no z label"
        if ax.get_xlabel().strip():
            continue
        siblings = [s for s in ax.get_shared_x_axes().get_siblings(ax) if s is not ax]
        assert any(s.get_xlabel().strip() for s in siblings), f"{name}: no x label"
        shown = [t for t in ax.get_xticklabels() if t.get_visible() and t.get_text()]
        assert not shown, f"{name}: unlabelled x axis shows tick labels"


def assert_titles_inside(fig) -> None:
    r = renderer_of(fig)
    fb = fig.bbox
    boxes = []
    for t in all_titles(fig):
        b = t.get_window_extent(r)
        inside = fb.x0 - 0.5 <= b.x0 and b.x1 <= fb.x1 + 0.5 and fb.y0 - 0.5 <= b.y0
        assert inside and b.y1 <= fb.y1 + 0.5, (t.get_text(), b.bounds, fb.bounds)
        boxes.append((t.get_text(), b))
    for i, (ta, a) in enumerate(boxes):
        for tb, b in boxes[i + 1 :]:
            overlap_x = min(a.x1, b.x1) - max(a.x0, b.x0)
            overlap_y = min(a.y1, b.y1) - max(a.y0, b.y0)
            assert overlap_x <= 0.5 or overlap_y <= 0.5, f"titles overlap: {ta!r} and {tb!r}"


def assert_legends_outside(fig) -> None:
    """No legend covers the data area of its axes."""
    r = renderer_of(fig)
    for ax in visible_axes(fig):
        leg = ax.get_legend()
        if leg is None:
            continue
        a, b = ax.get_window_extent(r), leg.get_window_extent(r)
        overlap = min(a.x1, b.x1) > max(a.x0, b.x0) and min(a.y1, b.y1) > max(a.y0, b.y0)
        assert not overlap, (ax.get_title(), a.bounds, b.bounds)


# -- the 3R figure of cobs -------------------------------------------------------------------


def nearest_slice(theta: float, resolution: int) -> int:
    """Cell i of the grid holds θ = 2πi/R: the nearest is round(θR/2π) mod R."""
    return round(theta * resolution / TWO_PI) % resolution


def _cspace_axes_with(fig, label: str):
    hits = [ax for ax in visible_axes(fig) if any(ln.get_label() == label for ln in ax.get_lines())]
    assert len(hits) == 1, (label, [ax.get_title() for ax in hits])
    (line,) = [ln for ln in hits[0].get_lines() if ln.get_label() == label]
    return hits[0], line


def test_cobs_3r_marks_start_and_goal_on_their_nearest_slices(monkeypatch, tmp_path, capsys):
    import cspace_ompl.geometry2d.figures as figures
    from cspace_ompl.cli import main

    made = []
    real_save = figures.save_figure

    def keep(fig, path, **kw):
        made.append(fig)
        return real_save(fig, path, **kw)

    monkeypatch.setattr(figures, "save_figure", keep)
    res, start, goal = 48, (0.3, 0.4, 0.5), (3.5, -1.0, 5.5)
    out = tmp_path / "cobs3r.png"
    argv = ["cobs", "--arm", "3r", "--obstacle=1.5,0.5,0.4", "--resolution", str(res)]
    argv += ["--start=" + ",".join(map(str, start)), "--goal=" + ",".join(map(str, goal))]
    assert main([*argv, "--png", str(out)]) == 0
    assert out.stat().st_size > 10_000
    (fig,) = made
    grid = arm_cspace_grid([CircleObstacle(1.5, 0.5, 0.4)], res, lengths=(1.0, 1.0, 1.0))
    for name, q in (("start", start), ("goal", goal)):
        k = nearest_slice(q[2], res)
        assert k not in (0, nearest_slice(goal[2] if name == "start" else start[2], res))
        ax, line = _cspace_axes_with(fig, name)
        assert f"slice θ3 = {TWO_PI * k / res:.2f} rad (cell {k})" in ax.get_title()
        assert name in ax.get_title()  # "nearest to start"
        np.testing.assert_allclose(
            [line.get_xdata()[0], line.get_ydata()[0]], np.mod(q[:2], TWO_PI), atol=1e-12
        )
        # The square drawn is that slice of the library's grid (the image repeats
        # its first row and column past 2π).
        shown = np.asarray(ax.get_images()[0].get_array())[:res, :res].T.astype(bool)
        np.testing.assert_array_equal(shown, grid.occupancy[:, :, k])
        # The goal is a big star, drawn above the image, and nothing covers it.
        assert line.get_markersize() >= 12 and line.get_zorder() > ax.get_images()[0].get_zorder()
    assert fig.axes[0].get_title().startswith("workspace")
    assert_legends_outside(fig)
    assert_axes_labelled(fig)
    assert_titles_inside(fig)


def test_projection_view_says_the_marks_are_projected():
    from cspace_ompl.geometry2d.figures import figure_arm_cspace

    grid = arm_cspace_grid([CircleObstacle(1.5, 0.5, 0.4)], 24, lengths=(1.0, 1.0, 1.0))
    fig = figure_arm_cspace(
        grid,
        [CircleObstacle(1.5, 0.5, 0.4)],
        configs=[[0.3, 0.4, 0.5], [3.5, -1.0, 5.5]],
        names=("start", "goal"),
        view="projection",
    )
    ax_c = fig.axes[1]
    labels = [t.get_text() for t in ax_c.get_legend().get_texts()]
    assert "start (projected; its θ3 = 0.50)" in labels
    assert "goal (projected; its θ3 = 5.50)" in labels
    assert_legends_outside(fig)


# -- every figure: axis labels and titles ---------------------------------------------------


def _rows(problems):
    rng = np.random.default_rng(0)
    return [
        {
            "scene": scene,
            "query": query,
            "planner": planner,
            "metric": metric,
            "run": run,
            "solved": True,
            "error": None,
            "length": float(rng.uniform(2, 20)),
            "time_s": float(rng.uniform(0.001, 1)),
        }
        for scene, query in problems
        for planner in ("RRTConnect", "RRT", "PRM")
        for metric in ("wrapped", "naive")
        for run in range(4)
    ]


LONG = ("mobile_manipulator_zero", "corridor_and_turn_across_zero_and_back_again")


def _arm(n, view="slice", configs=None, path=None):
    from cspace_ompl.geometry2d.figures import figure_arm_cspace

    obstacles = [CircleObstacle(1.2, 0.6, 0.3)]
    grid = arm_cspace_grid(obstacles, 32, lengths=(1.0,) * n)
    return figure_arm_cspace(grid, obstacles, configs=configs, path=path, view=view)


def _se2():
    from cspace_ompl.geometry2d import cobstacle_slices
    from cspace_ompl.geometry2d.figures import figure_se2_slices

    robot = np.array([[-0.3, -0.15], [0.5, -0.15], [0.5, 0.15], [-0.3, 0.15]])
    ob = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.4], [0.4, 0.4], [0.4, 1.0], [0.0, 1.0]])
    return figure_se2_slices(cobstacle_slices(robot, [ob], 16, resolution=40), robot, [ob])


def _minkowski():
    from cspace_ompl.geometry2d import minkowski_sum
    from cspace_ompl.geometry2d.figures import figure_minkowski

    a = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.8]])
    b = np.array([[2.0, 0.5], [3.0, 0.5], [3.0, 1.5], [2.0, 1.5]])
    return figure_minkowski(a, b, minkowski_sum(a, b))


def _planned():
    from cspace_ompl.geometry2d.figures import figure_planned_path

    grid = arm_cspace_grid([CircleObstacle(1.2, 0.6, 0.3)], 40)
    return figure_planned_path(
        grid, np.array([[0.3, 0.2], [5.9, 0.4]]), np.array([[0.3, 0.2], [5.9, 0.4]])
    )


def _slerp():
    from cspace_ompl.geometry2d.figures import figure_slerp_vs_euler

    return figure_slerp_vs_euler([0, 0, 0, 1], [0.0, 0.7071068, 0.0, 0.7071068], samples=21)


def _boxplots(problems, field="length"):
    from cspace_ompl.bench.report import figure_boxplots

    return figure_boxplots(
        _rows(problems),
        field,
        ylabel="path length (true metric)",
        title="Path length of solved runs, per planner and metric",
        solved_only=True,
        log_scale=field == "time_s",
    )


def _torus():
    from cspace_ompl.bench.report import figure_torus_paths

    occ = arm_cspace_grid([CircleObstacle(1.2, 0.6, 0.3)], 40).occupancy
    return figure_torus_paths(
        occ,
        ("shoulder", "elbow"),
        np.array([[0.3, 0.2], [5.9, 0.4]]),
        None,
        title=f"{LONG[0]} / {LONG[1]}\nRRTConnect, run 0, one seed for both metrics; "
        "the naive twin found no path in time",
        wrapped_label="wrapped, torus (length 0.70)",
        naive_label="naive twin: not solved",
    )


FIGURES = {
    "arm 2R with a path": lambda: _arm(
        2, configs=[[1.6, 2.0], [0.15, 0.0]], path=[[0.5, 2], [6, 2.2]]
    ),
    "arm 3R slices": lambda: _arm(3, configs=[[1.6, 2.0, 0.5], [0.15, 0.0, 5.5]]),
    "arm 3R projection": lambda: _arm(3, view="projection", configs=[[1.6, 2.0, 0.5]]),
    "arm 3R no configs": lambda: _arm(3),
    "se2 slices": _se2,
    "minkowski": _minkowski,
    "planned path": _planned,
    "slerp vs euler": _slerp,
    "box plots, one long problem": lambda: _boxplots([LONG]),
    "box plots, seven problems": lambda: _boxplots([LONG] + [(f"scene{k}", "q") for k in range(6)]),
    "time box plots, two problems": lambda: _boxplots([LONG, ("2r", "x")], "time_s"),
    "torus figure, long title": _torus,
}


@pytest.mark.parametrize("name", list(FIGURES))
def test_every_figure_labels_its_axes_and_keeps_its_titles_inside(name):
    fig = FIGURES[name]()
    assert_axes_labelled(fig)
    assert_titles_inside(fig)


def test_titles_are_wrapped_only_when_they_do_not_fit():
    from matplotlib.figure import Figure

    from cspace_ompl._figure_text import fit_titles

    fig = Figure(figsize=(4.0, 3.0), layout="constrained")
    left, right = fig.subplots(1, 2)
    left.set_title("short")
    long = "a title much too long for half of a four inch figure / with_a_long_word_in_it"
    right.set_title(long)
    for ax in (left, right):
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    assert fit_titles(fig) == 1
    assert left.get_title() == "short"
    assert "\n" in right.get_title()
    assert "".join(right.get_title().split()) == "".join(long.split())  # the same characters
    assert_titles_inside(fig)


# -- the trajectory figure -------------------------------------------------------------------

pytest.importorskip("toppra")

UNIT = re.compile(r"^(?P<name>\S+) \((?P<unit>rad|m)(?P<per>/s|/s²)?\)$")


def _units_per_column(fig) -> dict[str, list[str]]:
    """``{coordinate: [position, velocity, acceleration units]}`` read from the y labels."""
    out: dict[str, list[str]] = {}
    axes = visible_axes(fig)
    for k, ax in enumerate(axes):
        m = UNIT.match(ax.get_ylabel())
        assert m, ax.get_ylabel()
        assert (m["per"] or "") == ("", "/s", "/s²")[k % 3], ax.get_ylabel()
        out.setdefault(m["name"], []).append(m["unit"])
    return out


def test_trajectory_figure_has_units_on_every_axis(tmp_path, capsys, monkeypatch):
    from cspace_ompl.cli import main
    from cspace_ompl.planning import Limits, retime
    from cspace_ompl.planning._timing import TimingMap
    from cspace_ompl.planning._trajectory_io import figure_trajectory
    from cspace_ompl.robot import load_robot
    from cspace_ompl.scene import load_scene

    def limits(spec):
        coords = [c for c, _ in TimingMap(spec).coords]
        return Limits({c: 1.0 for c in coords}, {c: 2.0 for c in coords}, "test")

    # A prismatic finger among revolute joints: metres and radians.
    model = load_robot(ROOT / "robots" / "arm7.urdf", package_roots=[ROOT / "robots"])
    spec = model.spec
    a = spec.default_config()
    b = a.copy()
    b[0] += 0.5
    b[-1] = 0.03
    tr = retime(spec, np.stack([a, b]), model=model, limits=limits(spec), dt=0.05)
    prismatic = [j.name for j in model.joints if j.type == "prismatic"]
    fig = figure_trajectory(tr, "arm7", prismatic)
    units = _units_per_column(fig)
    assert units["finger_joint1"] == ["m"] * 3
    assert all(units[f"joint{k}"] == ["rad"] * 3 for k in range(1, 8))
    assert_axes_labelled(fig)
    assert_titles_inside(fig)
    # An SE(3) base: metres for x, y, z; radians for the rotation vector.
    scene = load_scene(SCENES / "free_flyer_window.yaml")
    res = scene.plan(0)
    tr = res.trajectory(limits=limits(scene.spec))
    units = _units_per_column(figure_trajectory(tr))
    assert {k: v[0] for k, v in units.items()} == {
        "base.x": "m",
        "base.y": "m",
        "base.z": "m",
        "base.wx": "rad",
        "base.wy": "rad",
        "base.wz": "rad",
    }
    # The CLI's figure, through retime --figure, names the finger's metres too.
    path = tmp_path / "path.json"
    path.write_text(json.dumps(np.stack([a, b]).tolist()))
    problem = tmp_path / "arm7.yaml"
    accel = ", ".join(f"{c}: 2.0" for c, _ in TimingMap(spec).coords)
    problem.write_text(
        f"name: arm7\nrobot: {{urdf: {ROOT / 'robots' / 'arm7.urdf'}, "
        f"package_roots: [{ROOT / 'robots'}]}}\n"
        f"planner:\n  trajectory:\n    max_acceleration: {{{accel}}}\n"
        f"queries: [{{name: q, start: {a.tolist()}, goal: {b.tolist()}}}]\n"
    )
    import cspace_ompl.planning._trajectory_io as tio

    drawn = []
    real = tio.figure_trajectory
    monkeypatch.setattr(
        tio, "figure_trajectory", lambda *args: drawn.append(real(*args)) or drawn[-1]
    )
    out = tmp_path / "traj.png"
    assert main(["retime", str(problem), "--path", str(path), "--figure", str(out)]) == 0, (
        capsys.readouterr().err
    )
    assert out.stat().st_size > 10_000
    assert _units_per_column(drawn[0])["finger_joint1"] == ["m"] * 3
