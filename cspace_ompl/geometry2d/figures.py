"""Matplotlib figures of 2-D C-spaces: arm maps on the torus, paths, SE(2) slices.

Also planned paths (wrapped against naive) on the torus square and SLERP
against Euler-angle interpolation of rotations.

Matplotlib is imported inside the functions that draw, never at module
import, so importing :mod:`cspace_ompl.geometry2d` stays cheap. Figures are
built as :class:`matplotlib.figure.Figure` objects without pyplot (no global
state, no window); the Agg backend is selected only if pyplot has not been
imported by someone else.

Run ``python -m cspace_ompl.geometry2d.figures OUTDIR`` to render the
figures of the C-space geometry issue into ``OUTDIR``.
"""

from __future__ import annotations

import itertools
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from cspace_ompl._optional import require, requires
from cspace_ompl.errors import GeometryError

from .._figure_text import fit_titles
from ._arm_grid import (
    ArmGrid,
    CircleObstacle,
    arm_cspace_grid,
    arm_in_collision,
    joint_positions_from_angles,
)
from ._cobstacles import SE2SliceGrid, cobstacle_slices, rotated_polygon
from ._components import torus_grid_path
from ._minkowski import PolygonWithHoles

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.image import AxesImage
    from matplotlib.lines import Line2D

__all__ = [
    "figure_arm_cspace",
    "figure_minkowski",
    "figure_planned_path",
    "figure_se2_slices",
    "figure_slerp_vs_euler",
    "naive_motion_from_path",
    "plot_arm",
    "plot_cspace_grid",
    "plot_obstacles",
    "plot_torus_path",
    "polyline_from_torus_path",
    "render_issue_figures",
    "save_figure",
]

_TWO_PI = 2.0 * np.pi
_OBSTACLE_COLOR = "#c0392b"
_FREE_COLOR = "#f4f1ea"
_ARM_COLORS = ("#1f4e79", "#2e8b57", "#8e44ad", "#d35400")


def polyline_from_torus_path(path: ArrayLike) -> np.ndarray:
    """Drawable polyline of a path on the torus :math:`[0, 2\\pi)^2`.

    Parameters
    ----------
    path : array-like, shape (N, 2)
        Configurations (angles, wrapped to :math:`[0, 2\\pi)` here).
        Consecutive configurations are joined by the shortest motion on the
        torus, :math:`\\Delta = ((q_{k+1} - q_k + \\pi) \\bmod 2\\pi) - \\pi`
        per coordinate.

    Returns
    -------
    polyline : ndarray, shape (M, 2)
        Points inside the square :math:`[0, 2\\pi]^2`, with rows of NaN
        where the path leaves through one edge of the square and re-enters
        through the opposite one. Each motion that crosses a seam is split at
        the crossing point, so no drawn segment runs across the square.
    """
    p = np.mod(np.asarray(path, dtype=np.float64), _TWO_PI)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0 or not np.all(np.isfinite(p)):
        raise GeometryError(
            f"has shape {np.shape(path)} or non-finite values, expected finite (N, 2)",
            element="path",
            hint="give the path as rows (theta1, theta2)",
        )
    out: list[np.ndarray] = [p[0]]
    nan = np.full(2, np.nan)
    for a, nxt in itertools.pairwise(p):
        d = np.mod(nxt - a + np.pi, _TWO_PI) - np.pi
        ts = [0.0, 1.0]
        for axis in range(2):
            for edge in (0.0, _TWO_PI):
                if d[axis] != 0.0:
                    t = (edge - a[axis]) / d[axis]
                    if 1e-12 < t < 1.0 - 1e-12:
                        ts.append(float(t))
        ts.sort()
        for t0, t1 in itertools.pairwise(ts):
            if t1 - t0 <= 1e-12:
                continue
            u, w = a + t0 * d, a + t1 * d
            shift = np.floor((u + w) / 2.0 / _TWO_PI) * _TWO_PI
            u, w = u - shift, w - shift
            if not np.allclose(u, out[-1], rtol=0.0, atol=1e-9):
                out.extend([nan, u])
            out.append(w)
    return np.array(out)


def plot_torus_path(ax: Axes, path: ArrayLike, **kwargs) -> Line2D:
    """Draw a path on the torus square, split where it crosses a seam.

    Parameters
    ----------
    ax : matplotlib Axes
    path : array-like, shape (N, 2)
        Wrapped angles; see :func:`polyline_from_torus_path`.
    **kwargs
        Passed to :meth:`~matplotlib.axes.Axes.plot` (``label``, ``color``...).

    Returns
    -------
    line : matplotlib Line2D
        One artist (gaps are NaN breaks), so one legend entry.
    """
    poly = polyline_from_torus_path(path)
    kwargs.setdefault("color", "#1f4e79")
    kwargs.setdefault("linewidth", 2.0)
    (line,) = ax.plot(poly[:, 0], poly[:, 1], **kwargs)
    return line


def plot_cspace_grid(
    ax: Axes,
    grid: ArrayLike | ArmGrid,
    *,
    obstacle_label: str = "C-obstacle (in collision)",
    free_label: str = "free",
    legend: bool = True,
) -> AxesImage:
    """Draw a boolean grid on the torus square :math:`[0, 2\\pi)^2`.

    Parameters
    ----------
    ax : matplotlib Axes
    grid : array-like of bool, shape (R1, R2), or ArmGrid (2 joints)
        True = in collision; cell ``[i, j]`` is the sample
        :math:`(2\\pi i/R_1, 2\\pi j/R_2)`, drawn as the pixel centred on it
        (the first row and column are repeated past :math:`2\\pi` so the
        square is covered exactly once).
    obstacle_label, free_label : str
        Legend entries.
    legend : bool, default True

    Returns
    -------
    image : matplotlib AxesImage
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    occ = np.asarray(grid.occupancy if isinstance(grid, ArmGrid) else grid, dtype=bool)
    if occ.ndim != 2:
        raise GeometryError(
            f"has {occ.ndim} dimensions, expected a 2-D grid",
            element="grid",
            hint="pass a 2-D slice or projection of an n-D grid",
        )
    r1, r2 = occ.shape
    wrapped = np.pad(occ, ((0, 1), (0, 1)), mode="wrap")
    h1, h2 = np.pi / r1, np.pi / r2
    image = ax.imshow(
        wrapped.T.astype(np.uint8),
        origin="lower",
        extent=(-h1, _TWO_PI + h1, -h2, _TWO_PI + h2),
        cmap=ListedColormap([_FREE_COLOR, _OBSTACLE_COLOR]),
        vmin=0,
        vmax=1,
        interpolation="nearest",
    )
    ax.set_xlim(0.0, _TWO_PI)
    ax.set_ylim(0.0, _TWO_PI)
    ticks = np.arange(5) * np.pi / 2
    names = ["0", "π/2", "π", "3π/2", "2π"]
    ax.set_xticks(ticks, names)
    ax.set_yticks(ticks, names)
    ax.set_xlabel("θ1 (rad)")
    ax.set_ylabel("θ2 (rad, relative to link 1)")
    ax.set_aspect("equal")
    if legend:
        handles = [
            Patch(facecolor=_OBSTACLE_COLOR, label=obstacle_label),
            Patch(facecolor=_FREE_COLOR, edgecolor="0.6", label=free_label),
        ]
        handles += ax.get_legend_handles_labels()[0]
        ax.legend(handles=handles, loc="upper right", fontsize="small", framealpha=0.9)
    return image


def plot_arm(ax: Axes, theta: ArrayLike, lengths: ArrayLike, **kwargs) -> Line2D:
    """Draw a planar arm at joint angles ``theta`` (n,) as a polyline of its joints."""
    joints = joint_positions_from_angles(np.asarray(theta, dtype=np.float64), lengths)
    kwargs.setdefault("marker", "o")
    kwargs.setdefault("linewidth", 3.0)
    (line,) = ax.plot(joints[:, 0], joints[:, 1], **kwargs)
    return line


def plot_obstacles(
    ax: Axes, obstacles: Sequence[CircleObstacle | ArrayLike], *, label: str = "obstacle", **kwargs
) -> None:
    """Draw circle and polygon obstacles (one legend entry for all)."""
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Polygon as PolygonPatch

    kwargs.setdefault("facecolor", "0.55")
    kwargs.setdefault("edgecolor", "0.2")
    for i, ob in enumerate(obstacles):
        lab = label if i == 0 else None
        if isinstance(ob, CircleObstacle):
            ax.add_patch(CirclePatch((ob.cx, ob.cy), ob.r, label=lab, **kwargs))
        elif np.ndim(ob) == 1:
            cx, cy, r = (float(v) for v in ob)
            ax.add_patch(CirclePatch((cx, cy), r, label=lab, **kwargs))
        else:
            ax.add_patch(PolygonPatch(np.asarray(ob, dtype=float), label=lab, **kwargs))


@requires("matplotlib", feature="drawing figures")
def figure_arm_cspace(
    grid: ArmGrid,
    obstacles: Sequence[CircleObstacle | ArrayLike],
    *,
    configs: ArrayLike | None = None,
    path: ArrayLike | None = None,
    view: str = "slice",
    title: str | None = None,
    names: Sequence[str] | None = None,
) -> Figure:
    """The arm in its workspace beside its C-space square.

    Parameters
    ----------
    grid : ArmGrid
        From :func:`~cspace_ompl.geometry2d.arm_cspace_grid`. For n > 2
        joints the square shows θ1, θ2 with ``view="slice"``: a slice of the
        grid at fixed θ3..θn (see below); or ``view="projection"``: a cell
        is blocked when *every* choice of θ3..θn collides (free = some
        completion is free).
    obstacles : sequence of CircleObstacle or polygons
    configs : array-like, shape (m, n), optional
        Arm configurations drawn in the workspace and marked on the square.
        With ``view="slice"`` and n > 2, each is marked on the slice nearest
        its θ3..θn (cell :func:`~cspace_ompl.geometry2d.cell_from_config`),
        one square per distinct slice, up to four (a config whose slice is
        not among them is marked on the first square, labelled "projected",
        with its own θ3..θn). Without configs the slice is θ3..θn = 0.
        With ``view="projection"`` the marks are projections, and their
        labels say so.
    path : array-like, shape (N, 2), optional
        A path on the torus drawn with :func:`plot_torus_path` (on the first
        square).
    view : {"slice", "projection"}
    title : str, optional
    names : sequence of str, optional
        A name per config (e.g. ``("start", "goal")``); default ``q0, q1...``.
        A config named "start" is a circle on the square, "goal" a star.

    Returns
    -------
    fig : matplotlib Figure
        The workspace, then the squares; every legend sits under its axes,
        outside the drawing, and titles are fitted to the figure.
    """
    from matplotlib.patches import Circle as CirclePatch

    n = grid.n_joints
    configs = np.zeros((0, n)) if configs is None else np.atleast_2d(configs)
    given = names is not None
    names = list(names) if given else [f"q{k}" for k in range(len(configs))]
    squares = _squares_of(grid, view, configs, names)
    fig = _new_figure(figsize=(5.6 * (1 + len(squares)), 6.6))
    ax_w, *axes_c = np.atleast_1d(fig.subplots(1, 1 + len(squares))).ravel()
    reach = float(np.sum(grid.lengths))
    ax_w.add_patch(
        CirclePatch((0, 0), reach, fill=False, linestyle="--", edgecolor="0.5", label="reach")
    )
    plot_obstacles(ax_w, obstacles)
    hits = (
        arm_in_collision(configs, grid.lengths, obstacles, grid.link_radius) if len(configs) else []
    )
    for k, (q, hit) in enumerate(zip(configs, hits, strict=True)):
        color = _ARM_COLORS[k % len(_ARM_COLORS)]
        label = f"{names[k] if given else 'q'} = (" + ", ".join(f"{v:.2f}" for v in q) + ")"
        label += ": collides" if hit else ": free"
        plot_arm(ax_w, q, grid.lengths, color=color, label=label)
    ax_w.plot([0], [0], "ks", label="base")
    lim = 1.1 * reach
    ax_w.set_xlim(-lim, lim)
    ax_w.set_ylim(-lim, lim)
    ax_w.set_aspect("equal")
    ax_w.set_xlabel("x")
    ax_w.set_ylabel("y")
    ax_w.set_title(f"workspace: {n}R arm, lengths {', '.join(f'{v:g}' for v in grid.lengths)}")
    _legend_below(ax_w)
    for ax_c, (occ, what, members) in zip(axes_c, squares):
        if path is not None and ax_c is axes_c[0]:
            plot_torus_path(ax_c, path, label="path (wraps at the seams)")
        for k, note in members:
            _mark_config(ax_c, configs[k], names[k], _ARM_COLORS[k % len(_ARM_COLORS)], note)
        plot_cspace_grid(ax_c, occ, legend=False)
        ax_c.set_title(f"C-space torus, {grid.resolution}² cells{what}")
        if grid.base_blocked:
            ax_c.text(np.pi, np.pi, "base covered:\nall blocked", ha="center", va="center")
        _legend_below(ax_c, grid_patches=True)
    fig.suptitle(title or "Planar arm: workspace and C-space")
    fit_titles(fig)
    return fig


def _legend_below(ax: Axes, grid_patches: bool = False) -> None:
    """The axes' legend under it, outside the drawing (C-obstacle/free patches first)."""
    from matplotlib.patches import Patch

    handles = []
    if grid_patches:
        handles = [
            Patch(facecolor=_OBSTACLE_COLOR, label="C-obstacle (in collision)"),
            Patch(facecolor=_FREE_COLOR, edgecolor="0.6", label="free"),
        ]
    handles += ax.get_legend_handles_labels()[0]
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.13),
        ncol=2,
        fontsize="small",
        frameon=False,
    )


def _mark_config(ax: Axes, q: np.ndarray, name: str, color: str, note: str) -> None:
    """A configuration on a C-space square: a big marker (a star for "goal") and its name."""
    t = np.mod(np.asarray(q, dtype=np.float64)[:2], _TWO_PI)
    marker, size = {"start": ("o", 13), "goal": ("*", 20)}.get(name, ("D", 10))
    ax.plot(
        t[0],
        t[1],
        marker,
        markersize=size,
        color=color,
        markeredgecolor="k",
        markeredgewidth=1.5,
        linestyle="none",
        label=f"{name}{note}",
        zorder=5,
    )
    ax.annotate(
        name,
        (t[0], t[1]),
        xytext=(9, 9),
        textcoords="offset points",
        fontsize="small",
        fontweight="bold",
        bbox={"boxstyle": "round,pad=0.2", "facecolor": "white", "alpha": 0.85, "lw": 0},
        zorder=6,
    )


@requires("matplotlib", feature="drawing figures")
def figure_se2_slices(
    grid: SE2SliceGrid,
    robot: ArrayLike,
    obstacles: Sequence[ArrayLike],
    *,
    slices: Sequence[int] | None = None,
) -> Figure:
    """C-obstacle slices :math:`B \\oplus (-R_{\\theta_k} A)` at several θ.

    Parameters
    ----------
    grid : SE2SliceGrid
    robot, obstacles : polygons
    slices : sequence of int, optional
        Slice indices; default four evenly spaced ones.

    Returns
    -------
    fig : matplotlib Figure
    """
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch
    from matplotlib.patches import Polygon as PolygonPatch

    ks = list(slices) if slices is not None else [int(i * grid.k / 4) for i in range(4)]
    cols = min(len(ks), 4)
    rows = int(np.ceil(len(ks) / cols))
    fig = _new_figure(figsize=(4.2 * cols, 4.4 * rows + 0.4))
    axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
    x0, x1, y0, y1 = grid.bounds
    robot = np.asarray(robot, dtype=float)
    # Show the robot where its reference point sits left of the obstacles.
    ref = np.array([x0 + 0.15 * (x1 - x0), y0 + 0.15 * (y1 - y0)])
    for ax, k in zip(axes, ks, strict=False):
        ax.imshow(
            grid.occupancy[:, :, k].T.astype(np.uint8),
            origin="lower",
            extent=(x0, x1, y0, y1),
            cmap=ListedColormap([_FREE_COLOR, _OBSTACLE_COLOR]),
            vmin=0,
            vmax=1,
            interpolation="nearest",
        )
        for ob in obstacles:
            ax.add_patch(PolygonPatch(np.asarray(ob, float), facecolor="0.45", edgecolor="k"))
        placed = rotated_polygon(robot, grid.theta[k]) + ref
        ax.add_patch(PolygonPatch(placed, fill=False, edgecolor="#1f4e79", linewidth=2))
        ax.plot(*ref, "x", color="#1f4e79")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_title(f"θ = {np.degrees(grid.theta[k]):.1f}°  (slice {k} of {grid.k})")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_aspect("equal")
    for ax in axes[len(ks) :]:
        ax.set_visible(False)
    axes[0].legend(
        handles=[
            Patch(facecolor=_OBSTACLE_COLOR, label="C-obstacle B ⊕ (−R_θ A)"),
            Patch(facecolor="0.45", edgecolor="k", label="obstacle B"),
            Patch(fill=False, edgecolor="#1f4e79", label="robot A at θ (× = reference)"),
        ],
        loc="upper right",
        fontsize="x-small",
    )
    fig.suptitle(f"SE(2) C-obstacle slices, K = {grid.k}, θ_k = 2πk/K")
    fit_titles(fig)
    return fig


@requires("matplotlib", feature="drawing figures")
def figure_minkowski(
    a: ArrayLike, b: ArrayLike, result: PolygonWithHoles, *, reflect_a: bool = False
) -> Figure:
    """Two polygons and their Minkowski sum (holes drawn white)."""
    from matplotlib.patches import Polygon as PolygonPatch

    fig = _new_figure(figsize=(6.4, 6.0))
    ax = fig.subplots()
    name_a = "−A" if reflect_a else "A"
    ax.add_patch(
        PolygonPatch(
            result.exterior, facecolor="#f5cba7", edgecolor="#d35400", label=f"{name_a} ⊕ B"
        )
    )
    for hole in result.holes:
        ax.add_patch(PolygonPatch(hole, facecolor="white", edgecolor="#d35400"))
    ax.add_patch(
        PolygonPatch(np.asarray(a, float), fill=False, edgecolor="#1f4e79", lw=2, label=name_a)
    )
    ax.add_patch(
        PolygonPatch(np.asarray(b, float), fill=False, edgecolor="#2e8b57", lw=2, label="B")
    )
    pts = np.concatenate([result.exterior, np.asarray(a, float), np.asarray(b, float)])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.08 * float(np.max(hi - lo))
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(loc="best")  # "best" avoids the polygons' patches
    ax.set_title(f"Minkowski sum {name_a} ⊕ B ({len(result.exterior)} vertices)")
    fit_titles(fig)
    return fig


@requires("matplotlib", feature="drawing figures")
def figure_planned_path(
    grid: ArrayLike | ArmGrid,
    wrapped_path: ArrayLike | None,
    naive_path: ArrayLike | None = None,
    *,
    start: ArrayLike | None = None,
    goal: ArrayLike | None = None,
    wrapped_label: str = "wrapped planner (torus metric)",
    naive_label: str = "naive planner (angles as reals in [0, 2π))",
    naive_resolution: float = 0.02,
    title: str | None = None,
) -> Figure:
    """A planned path on the C-space square, beside the naive planner's path.

    Parameters
    ----------
    grid : ArmGrid (2 joints) or array-like of bool, shape (R1, R2)
        The C-obstacle bands (see :func:`plot_cspace_grid`).
    wrapped_path : array-like, shape (N, 2), or None
        Waypoints of a plan on the torus; consecutive waypoints are joined by
        the shortest motion, drawn with :func:`plot_torus_path` (a segment
        that leaves one edge re-enters on the opposite one).
    naive_path : array-like, shape (M, 2), optional
        Waypoints of a plan with the naive metric (any angle range; they are
        mapped to :math:`[0, 2\\pi)`). Its true motion is the straight line in
        :math:`[0, 2\\pi)^2` between waypoints,
        :math:`q(t) = \\tilde q_k + t (\\tilde q_{k+1} - \\tilde q_k)` with
        :math:`\\tilde q = q \\bmod 2\\pi`, which never crosses a seam (it goes
        the long way round instead); it is densified to steps of at most
        ``naive_resolution`` and drawn as is.
    start, goal : array-like, shape (2,), optional
        Marked on the square (default: the first and last waypoint of
        ``wrapped_path``, else of ``naive_path``).
    wrapped_label, naive_label : str
        Legend entries.
    naive_resolution : float, default 0.02
        Largest step (rad, per coordinate) of the drawn naive motion.
    title : str, optional

    Returns
    -------
    fig : matplotlib Figure
        One axes; the legend sits to the right of the square, off the data.
    """
    from matplotlib.patches import Patch

    fig = _new_figure(figsize=(9.0, 6.0))
    ax = fig.subplots()
    plot_cspace_grid(ax, grid, legend=False)
    endpoints = next((p for p in (wrapped_path, naive_path) if p is not None), None)
    if wrapped_path is not None:
        plot_torus_path(ax, wrapped_path, label=wrapped_label, color="#1f4e79", zorder=3)
    if naive_path is not None:
        motion = naive_motion_from_path(naive_path, naive_resolution)
        ax.plot(
            motion[:, 0],
            motion[:, 1],
            color="#d35400",
            linewidth=2.0,
            linestyle="--",
            label=naive_label,
            zorder=3,
        )
    if endpoints is not None:
        ends = np.asarray(endpoints, dtype=np.float64)
        start = ends[0] if start is None else start
        goal = ends[-1] if goal is None else goal
    for q, marker, name in ((start, "o", "start"), (goal, "*", "goal")):
        if q is not None:
            q = np.mod(np.asarray(q, dtype=np.float64), _TWO_PI)
            ax.plot(
                q[0],
                q[1],
                marker,
                markersize=12 if marker == "*" else 9,
                color="#f1c40f",
                markeredgecolor="k",
                linestyle="none",
                label=f"{name} ({q[0]:.2f}, {q[1]:.2f})",
                zorder=4,
            )
    handles = [
        Patch(facecolor=_OBSTACLE_COLOR, label="C-obstacle (in collision)"),
        Patch(facecolor=_FREE_COLOR, edgecolor="0.6", label="free"),
        *ax.get_legend_handles_labels()[0],
    ]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.03, 1.0), fontsize="small")
    ax.set_title(title or "Planned paths on the C-space torus")
    fit_titles(fig)
    return fig


def naive_motion_from_path(path: ArrayLike, resolution: float = 0.02) -> np.ndarray:
    """The motion a naive-metric path traces, densified in :math:`[0, 2\\pi)^n`.

    Parameters
    ----------
    path : array-like, shape (N, n)
        Waypoints; angles of any range are mapped to
        :math:`\\tilde q = q \\bmod 2\\pi \\in [0, 2\\pi)`.
    resolution : float, default 0.02
        Largest step per coordinate.

    Returns
    -------
    motion : ndarray, shape (M, n)
        :math:`\\tilde q_k + t (\\tilde q_{k+1} - \\tilde q_k)` for
        :math:`t = 0, 1/m_k, \\dots` with
        :math:`m_k = \\lceil \\lVert \\tilde q_{k+1} - \\tilde q_k
        \\rVert_\\infty / \\text{resolution} \\rceil`, then the last waypoint;
        inside :math:`[0, 2\\pi)^n`, with no jump at a seam.
    """
    from cspace_ompl.topology import naive_angle

    p = np.asarray(path, dtype=np.float64)
    if p.ndim != 2 or len(p) == 0 or not np.all(np.isfinite(p)):
        raise GeometryError(
            f"has shape {p.shape} or non-finite values, expected finite (N, n)",
            element="naive_path",
            hint="give the path as rows of joint angles",
        )
    if not (np.isfinite(resolution) and resolution > 0):
        raise GeometryError(
            f"is {resolution!r}", element="naive_resolution", hint="use a step > 0, e.g. 0.02"
        )
    p = np.asarray(naive_angle(p)).reshape(p.shape)
    pieces = []
    for a, b in itertools.pairwise(p):
        m = max(1, int(np.ceil(np.max(np.abs(b - a)) / resolution - 1e-12)))
        t = np.arange(m)[:, None] / m
        pieces.append(a + t * (b - a))
    pieces.append(p[-1:])
    return np.concatenate(pieces)


def figure_slerp_vs_euler(
    q1: ArrayLike,
    q2: ArrayLike,
    *,
    samples: int = 201,
    body_axis: ArrayLike = (1.0, 0.0, 0.0),
    title: str | None = None,
) -> Figure:
    """SLERP against linear interpolation of Euler angles, between two rotations.

    Parameters
    ----------
    q1, q2 : array-like, shape (4,)
        Unit quaternions (x, y, z, w) of the end rotations.
    samples : int, default 201
        Equal steps in t over [0, 1].
    body_axis : array-like, shape (3,), default (1, 0, 0)
        The body-frame axis whose world direction :math:`R(t)\\,a` is traced
        on the unit sphere.
    title : str, optional

    Returns
    -------
    fig : matplotlib Figure
        Left: the angular speed of both interpolations over t, estimated per
        step as

        .. math:: \\omega_k = \\frac{\\angle(q(t_k), q(t_{k+1}))}{t_{k+1} - t_k},

        with :math:`\\angle` the rotation angle of :math:`q(t_k)^{-1}
        q(t_{k+1})`. SLERP's is the constant total angle :math:`\\angle(q_1,
        q_2)`: equal steps in t turn equal angles. The Euler-angle lerp of
        :func:`~cspace_ompl.topology.euler_lerp` has varying speed and turns
        further in total. Right: the paths of the body axis on the unit sphere
        (3-D axes).
    """
    from cspace_ompl.topology import (
        euler_lerp,
        matrix_from_quaternion,
        quaternion_slerp,
        rotation_angle,
    )

    ends = []
    for name, q in (("q1", q1), ("q2", q2)):
        arr = np.asarray(q, dtype=np.float64)
        if arr.shape != (4,) or not np.all(np.isfinite(arr)) or np.linalg.norm(arr) < 1e-12:
            raise GeometryError(
                f"is {q!r}, expected a finite non-zero quaternion (x, y, z, w)",
                element=name,
                hint="use cspace_ompl.topology.quaternion_from_euler([roll, pitch, yaw])",
            )
        ends.append(arr / np.linalg.norm(arr))
    axis = np.asarray(body_axis, dtype=np.float64)
    if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) < 1e-12:
        raise GeometryError(
            f"is {body_axis!r}", element="body_axis", hint="give a non-zero 3-vector"
        )
    if not isinstance(samples, int | np.integer) or samples < 3:
        raise GeometryError(f"is {samples!r}", element="samples", hint="use at least 3")
    axis = axis / np.linalg.norm(axis)
    t = np.linspace(0.0, 1.0, int(samples))
    curves = {
        "SLERP": (quaternion_slerp(ends[0], ends[1], t), "#1f4e79", "-"),
        "Euler-angle lerp": (euler_lerp(ends[0], ends[1], t), "#d35400", "--"),
    }
    fig = _new_figure(figsize=(12.0, 5.4))
    ax_s = fig.add_subplot(1, 2, 1)
    ax_b = fig.add_subplot(1, 2, 2, projection="3d")
    mid = 0.5 * (t[1:] + t[:-1])
    for name, (quats, color, style) in curves.items():
        steps = np.asarray(rotation_angle(quats[:-1], quats[1:]))
        speed = steps / np.diff(t)
        turned = float(np.sum(steps))
        ax_s.plot(
            mid,
            speed,
            color=color,
            linestyle=style,
            linewidth=2.0,
            label=f"{name}: turns {np.degrees(turned):.0f}° in total",
        )
        tip = matrix_from_quaternion(quats) @ axis
        ax_b.plot(*tip.T, color=color, linestyle=style, linewidth=2.0, label=name)
    direct = float(rotation_angle(ends[0], ends[1]))
    ax_s.set_xlabel("interpolation parameter t")
    ax_s.set_ylabel("angular speed |ω| (rad per unit t)")
    ax_s.set_xlim(0.0, 1.0)
    ax_s.set_ylim(bottom=0.0)
    ax_s.set_title(f"angular speed (rotation angle q1 → q2 = {np.degrees(direct):.0f}°)")
    ax_s.legend(loc="best", fontsize="small")
    u, v = np.meshgrid(np.linspace(0, _TWO_PI, 37), np.linspace(0, np.pi, 19))
    ax_b.plot_wireframe(
        np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v), color="0.8", linewidth=0.5
    )
    first = matrix_from_quaternion(ends[0]) @ axis
    last = matrix_from_quaternion(ends[1]) @ axis
    ax_b.scatter(*first, color="#f1c40f", edgecolor="k", s=60, label="start", depthshade=False)
    ax_b.scatter(*last, color="k", marker="*", s=110, label="end", depthshade=False)
    ax_b.set_xlabel("x")
    ax_b.set_ylabel("y")
    ax_b.set_zlabel("z")
    ax_b.set_xlim(-1, 1)
    ax_b.set_ylim(-1, 1)
    ax_b.set_zlim(-1, 1)
    ax_b.set_box_aspect((1, 1, 1))
    for setter in (ax_b.set_xticks, ax_b.set_yticks, ax_b.set_zticks):
        setter([-1.0, 0.0, 1.0])
    names = ("x", "y", "z")
    label = (
        f"body {names[int(np.argmax(np.abs(axis)))]} axis"
        if np.count_nonzero(axis) == 1
        else "body axis " + np.array2string(axis, precision=2)
    )
    ax_b.set_title(f"{label} on the unit sphere")
    ax_b.legend(loc="upper left", bbox_to_anchor=(-0.02, 1.0), fontsize="small")
    fig.suptitle(title or "SLERP turns at constant speed; Euler-angle interpolation does not")
    fit_titles(fig)
    return fig


def save_figure(fig: Figure, path: str | os.PathLike[str], *, dpi: int = 120) -> Path:
    """Write a figure to ``path`` (format from the suffix, e.g. ``.png``).

    Raises
    ------
    GeometryError
        The directory does not exist or is not writable, or the format is
        unknown; names the file.
    """
    path = Path(path)
    try:
        fig.savefig(path, dpi=dpi)
    except (OSError, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise GeometryError(
            f"cannot write the figure ({reason})",
            file=path,
            hint="choose a .png path in an existing, writable directory",
        ) from None
    return path


def render_issue_figures(outdir: str | os.PathLike[str]) -> list[Path]:
    """Render the figures of the C-space geometry issue into ``outdir``.

    Writes ``arm_cspace.png`` (one round obstacle becomes wrapping bands),
    ``torus_path.png`` (a grid path that crosses the seams) and
    ``se2_slices.png``. Returns the written paths.
    """
    out = Path(outdir)
    obstacles = [CircleObstacle(1.1, 0.15, 0.3)]
    grid = arm_cspace_grid(obstacles, 200)
    configs = np.array([[1.6, 2.0], [0.15, 0.0]])
    written = [
        save_figure(
            figure_arm_cspace(
                grid,
                obstacles,
                configs=configs,
                title="One round obstacle becomes a band that wraps around the torus",
            ),
            out / "arm_cspace.png",
        )
    ]
    obstacles2 = [CircleObstacle(1.2, 1.0, 0.3), CircleObstacle(-1.3, -0.6, 0.35)]
    grid2 = arm_cspace_grid(obstacles2, 200, link_radius=0.05)
    q_s, q_g = np.array([0.3, 2.6]), np.array([5.6, 4.2])
    path = torus_grid_path(grid2.free, q_s, q_g)
    written.append(
        save_figure(
            figure_arm_cspace(
                grid2,
                obstacles2,
                configs=np.stack([q_s, q_g]),
                path=path,
                title="A free path on the torus leaves one edge and re-enters on the opposite one",
            ),
            out / "torus_path.png",
        )
    )
    robot = np.array([[-0.3, -0.15], [0.5, -0.15], [0.5, 0.15], [-0.3, 0.15]])
    obstacle = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.4], [0.4, 0.4], [0.4, 1.0], [0.0, 1.0]])
    slices = cobstacle_slices(robot, [obstacle], 64, resolution=240)
    written.append(
        save_figure(
            figure_se2_slices(slices, robot, [obstacle], slices=[0, 8, 16, 24]),
            out / "se2_slices.png",
        )
    )
    return written


def _slice_name(n: int) -> str:
    return f"θ3{'…θ' + str(n) if n > 3 else ''}"


def _squares_of(
    grid: ArmGrid, view: str, configs: np.ndarray, names: Sequence[str]
) -> list[tuple[np.ndarray, str, list[tuple[int, str]]]]:
    """The (θ1, θ2) squares to draw: ``(occupancy, title suffix, [(config, label note)])``.

    2R: the grid itself. n > 2, ``"slice"``: one square per distinct
    nearest slice of the configs (at most four; θ3..θn = 0 without configs).
    ``"projection"``: one square, every config marked "projected".
    """
    n = grid.n_joints
    everyone = [(k, "") for k in range(len(configs))]
    if n == 2:
        return [(grid.occupancy, "", everyone)]
    if n == 1:
        raise GeometryError(
            "a 1R arm has a 1-D C-space (a circle), not a square",
            element="--arm",
            hint="use at least two links",
        )
    rest = _slice_name(n)
    if view == "projection":
        notes = [
            (k, f" (projected; its {rest} = " + ", ".join(f"{v:.2f}" for v in q[2:]) + ")")
            for k, q in enumerate(configs)
        ]
        return [
            (
                grid.occupancy.all(axis=tuple(range(2, n))),
                f"\nprojection: blocked iff every {rest} collides",
                notes,
            )
        ]
    if view != "slice":
        raise GeometryError(f"is {view!r}", element="view", hint="use 'slice' or 'projection'")
    from ._components import cell_from_config

    cells = [tuple(int(c) for c in cell_from_config(q[2:], grid.resolution)) for q in configs]
    order = list(dict.fromkeys(cells))[:4] or [(0,) * (n - 2)]
    out = []
    for cell in order:
        members = [(k, "") for k, c in enumerate(cells) if c == cell]
        angles = ", ".join(f"{_TWO_PI * c / grid.resolution:.2f}" for c in cell)
        at = f"\nslice {rest} = {angles} rad (cell {', '.join(map(str, cell))})"
        if members:
            near = " and ".join(names[k] for k, _ in members)
            at += f", nearest to {near}"
        out.append((grid.occupancy[(slice(None), slice(None), *cell)], at, members))
    for k, c in enumerate(cells):  # slices beyond the fourth: projected onto the first
        if c not in order:
            note = f" (projected; its {rest} = " + ", ".join(f"{v:.2f}" for v in configs[k][2:])
            out[0][2].append((k, note + ")"))
    return out


def _new_figure(**kwargs) -> Figure:
    matplotlib = require("matplotlib", feature="drawing figures")

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    from matplotlib.figure import Figure

    kwargs.setdefault("layout", "constrained")
    return Figure(**kwargs)
