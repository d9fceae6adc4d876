"""Matplotlib figures of 2-D C-spaces: arm maps on the torus, paths, SE(2) slices.

Matplotlib is imported inside the functions that draw, never at module
import, so importing :mod:`cspace_ompl.geometry2d` stays cheap. Figures are
built as :class:`matplotlib.figure.Figure` objects without pyplot (no global
state, no window); the Agg backend is selected only if pyplot has not been
imported by someone else.

Run ``python -m cspace_ompl.geometry2d.figures OUTDIR`` to render the
figures of the C-space geometry issue into ``OUTDIR``.
"""

from __future__ import annotations

import argparse
import itertools
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from cspace_ompl.errors import GeometryError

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
    "figure_se2_slices",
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


def figure_arm_cspace(
    grid: ArmGrid,
    obstacles: Sequence[CircleObstacle | ArrayLike],
    *,
    configs: ArrayLike | None = None,
    path: ArrayLike | None = None,
    view: str = "slice",
    title: str | None = None,
) -> Figure:
    """The arm in its workspace beside its C-space square.

    Parameters
    ----------
    grid : ArmGrid
        From :func:`~cspace_ompl.geometry2d.arm_cspace_grid`. For n > 2
        joints the square shows θ1, θ2 with ``view="slice"``: θ3 = ... = 0;
        or ``view="projection"``: a cell is blocked when *every* choice of
        θ3..θn collides (free = some completion is free).
    obstacles : sequence of CircleObstacle or polygons
    configs : array-like, shape (m, n), optional
        Arm configurations drawn in the workspace and marked on the square.
    path : array-like, shape (N, 2), optional
        A path on the torus drawn with :func:`plot_torus_path`.
    view : {"slice", "projection"}
    title : str, optional

    Returns
    -------
    fig : matplotlib Figure
    """
    fig = _new_figure(figsize=(11.5, 5.4))
    ax_w, ax_c = fig.subplots(1, 2)
    n = grid.n_joints
    occ, what = _square_of(grid, view)
    reach = float(np.sum(grid.lengths))
    from matplotlib.patches import Circle as CirclePatch

    ax_w.add_patch(
        CirclePatch((0, 0), reach, fill=False, linestyle="--", edgecolor="0.5", label="reach")
    )
    plot_obstacles(ax_w, obstacles)
    configs = np.zeros((0, n)) if configs is None else np.atleast_2d(configs)
    hits = (
        arm_in_collision(configs, grid.lengths, obstacles, grid.link_radius) if len(configs) else []
    )
    for k, (q, hit) in enumerate(zip(configs, hits, strict=True)):
        color = _ARM_COLORS[k % len(_ARM_COLORS)]
        label = "q = (" + ", ".join(f"{v:.2f}" for v in q) + ")"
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
    ax_w.legend(loc="upper right", fontsize="small")
    for k, q in enumerate(configs):
        ax_c.plot(
            np.mod(q[0], _TWO_PI),
            np.mod(q[1], _TWO_PI),
            "o",
            color=_ARM_COLORS[k % len(_ARM_COLORS)],
            markeredgecolor="k",
            label=f"q{k}",
        )
    if path is not None:
        plot_torus_path(ax_c, path, label="path (wraps at the seams)")
    plot_cspace_grid(ax_c, occ)
    ax_c.set_title(f"C-space torus, {grid.resolution}² cells{what}")
    if grid.base_blocked:
        ax_c.text(np.pi, np.pi, "base covered:\nall blocked", ha="center", va="center")
    fig.suptitle(title or "Planar arm: workspace and C-space")
    return fig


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
    return fig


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
    ax.legend(loc="upper right")
    ax.set_title(f"Minkowski sum {name_a} ⊕ B ({len(result.exterior)} vertices)")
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


def _square_of(grid: ArmGrid, view: str) -> tuple[np.ndarray, str]:
    """The (θ1, θ2) square of an n-D grid and a title suffix saying which."""
    n = grid.n_joints
    if n == 2:
        return grid.occupancy, ""
    if n == 1:
        raise GeometryError(
            "a 1R arm has a 1-D C-space (a circle), not a square",
            element="--arm",
            hint="use at least two links",
        )
    if view == "slice":
        return grid.occupancy[(slice(None), slice(None)) + (0,) * (n - 2)], (
            f"\nslice θ3{'…θ' + str(n) if n > 3 else ''} = 0"
        )
    if view == "projection":
        axes = tuple(range(2, n))
        return grid.occupancy.all(axis=axes), (
            f"\nprojection: blocked iff every θ3{'…θ' + str(n) if n > 3 else ''} collides"
        )
    raise GeometryError(f"is {view!r}", element="view", hint="use 'slice' or 'projection'")


def _new_figure(**kwargs) -> Figure:
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    from matplotlib.figure import Figure

    kwargs.setdefault("layout", "constrained")
    return Figure(**kwargs)


def _main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Render the C-space geometry figures.")
    parser.add_argument("outdir", help="existing directory to write the PNGs into")
    args = parser.parse_args(argv)
    for p in render_issue_figures(args.outdir):
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
