"""A tour of C-space geometry: Minkowski sums, C-obstacles, the arm's torus, SLERP.

Steps, each printing what it computes and writing one figure:

1. ``minkowski.png`` -- the Minkowski sum A ⊕ B of two convex polygons.
2. ``translation_cobstacle.png`` -- the L-shaped body of
   ``robots/se2_lbody_polygon.json`` translating near a square obstacle B:
   its C-obstacle is B ⊕ (−A), the reference positions where it touches B.
3. ``se2_slices.png`` -- the same body allowed to rotate: the C-space is
   R² × S¹, shown as slices B ⊕ (−R_θ A) at several θ.
4. ``arm_cspace.png`` -- the 2R arm of ``robots/planar_2r.urdf`` beside its
   C-space square (a torus: opposite edges are the same); one round obstacle
   becomes bands that wrap across the edges. The map is computed
   analytically and checked against FCL on the URDF.
5. ``planned_path.png`` -- the same square with a path planned by OMPL on the
   torus (it crosses the θ2 seam) and one planned with the naive metric
   (angles as reals, which has to go the long way round).
6. A printout of connected components and reachability, wrap-around included.
7. ``slerp_vs_euler.png`` -- rotations: SLERP turns at constant angular speed,
   linear interpolation of Euler angles does not.

Run:  python examples/cspace_tour.py [--out DIR]   (default out/cspace_tour/)
Needs the viz extra (matplotlib): pip install -e ".[viz]".
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import cspace_ompl as co
from cspace_ompl.geometry2d import (
    CircleObstacle,
    arm_cspace_grid,
    can_reach,
    cobstacle_slices,
    cobstacle_translation,
    link_radius_from_urdf,
    minkowski_sum,
    negated_polygon,
    polygon_from_json,
    torus_components,
    urdf_arm_grid,
    urdf_disc_checker,
)
from cspace_ompl.geometry2d.figures import (
    figure_arm_cspace,
    figure_minkowski,
    figure_planned_path,
    figure_se2_slices,
    figure_slerp_vs_euler,
    save_figure,
)
from cspace_ompl.robot import load_robot
from cspace_ompl.topology import quaternion_from_euler, rotation_angle

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"

#: The files the tour writes, in order.
FIGURES = (
    "minkowski.png",
    "translation_cobstacle.png",
    "se2_slices.png",
    "arm_cspace.png",
    "planned_path.png",
    "slerp_vs_euler.png",
)


def _say(text: str) -> None:
    print(text, flush=True)


def minkowski_step(out: Path) -> Path:
    a = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.8]])  # triangle
    b = np.array([[2.0, 0.5], [3.0, 0.5], [3.0, 1.5], [2.0, 1.5]])  # unit square
    s = minkowski_sum(a, b)
    _say(
        f"[1] Minkowski sum of a triangle (3 vertices) and a square (4): "
        f"{len(s.exterior)} vertices, area {s.area:.3f}"
    )
    return save_figure(figure_minkowski(a, b, s), out / "minkowski.png")


def translation_step(out: Path) -> tuple[Path, np.ndarray, np.ndarray]:
    body = polygon_from_json(ROBOTS / "se2_lbody_polygon.json")
    square = np.array([[1.0, 0.2], [1.6, 0.2], [1.6, 0.8], [1.0, 0.8]])
    cobs = cobstacle_translation(body, square)
    _say(
        f"[2] L-body ({len(body)} vertices, from robots/se2_lbody_polygon.json) translating "
        f"near a square: C-obstacle B ⊕ (−A) has {len(cobs.exterior)} vertices, "
        f"area {cobs.area:.3f}"
    )
    fig = figure_minkowski(negated_polygon(body), square, cobs, reflect_a=True)
    fig.axes[0].set_title("Translation C-obstacle B ⊕ (−A) of the L-body (A) and a square (B)")
    return save_figure(fig, out / "translation_cobstacle.png"), body, square


def slices_step(out: Path, body: np.ndarray, square: np.ndarray) -> Path:
    grid = cobstacle_slices(body, [square], 64, resolution=200)
    shown = [0, 8, 16, 40]
    frac = grid.occupancy.mean(axis=(0, 1))
    _say(
        f"[3] SE(2) slices: K = 64 angles on a 200 x 200 grid; C-obstacle covers "
        f"{100 * frac.min():.1f}% to {100 * frac.max():.1f}% of a slice; drawn: θ = "
        + ", ".join(f"{np.degrees(grid.theta[k]):.0f}°" for k in shown)
    )
    return save_figure(
        figure_se2_slices(grid, body, [square], slices=shown), out / "se2_slices.png"
    )


def arm_step(out: Path) -> tuple[Path, object, list, object]:
    model = load_robot(ROBOTS / "planar_2r.urdf")
    rho = link_radius_from_urdf(model)
    obstacles = [CircleObstacle(1.1, 0.15, 0.3)]
    grid = arm_cspace_grid(obstacles, 200, link_radius=rho)
    fcl_grid = urdf_arm_grid(model, obstacles, 100)
    analytic_100 = arm_cspace_grid(obstacles, 100, link_radius=rho)
    differ = int(np.count_nonzero(fcl_grid.occupancy != analytic_100.occupancy))
    wraps = bool(grid.occupancy[0].any() and grid.occupancy[-1].any())
    _say(
        f"[4] 2R arm (planar_2r.urdf, capsule radius {rho:g}) and one disc at (1.1, 0.15), "
        f"r = 0.3: {100 * grid.occupancy.mean():.1f}% of the torus is in collision; "
        f"the band wraps across θ1 = 0 ≡ 2π: {wraps}"
    )
    _say(
        f"    FCL on the URDF vs the analytic map at 100 x 100: {differ} of "
        f"{fcl_grid.occupancy.size} cells differ"
    )
    configs = np.array([[1.6, 2.0], [0.15, 0.0]])
    fig = figure_arm_cspace(
        grid,
        obstacles,
        configs=configs,
        title="2R arm: one round obstacle becomes bands that wrap around the torus",
    )
    return save_figure(fig, out / "arm_cspace.png"), grid, obstacles, model


def plan_step(out: Path, grid, obstacles, model) -> Path:
    checker = urdf_disc_checker(model, obstacles)
    start, goal = np.array([4.5, 0.45]), np.array([5.6, 5.6])
    wrapped = co.plan(checker, start, goal, seed=3, time=2.0)
    naive = co.plan(checker, start, goal, seed=3, time=2.0, metric="naive")
    # Unwrapped θ2 passes a multiple of 2π exactly when the motion crosses θ2 = 0 ≡ 2π.
    theta2 = np.unwrap(wrapped.densify(0.01)[:, 1]) if wrapped.solved else np.zeros(1)
    crosses = bool(np.any(np.diff(np.floor(theta2 / (2 * np.pi))) != 0))
    _say(
        f"[5] plan (FCL checker on the URDF) from {start.tolist()} to {goal.tolist()}: "
        f"wrapped solved={wrapped.solved}, length {wrapped.length:.2f}, θ2 moves "
        f"{theta2[-1] - theta2[0]:+.2f} rad, crosses the seam θ2 = 0 ≡ 2π: {crosses}; "
        f"naive solved={naive.solved}, length {naive.length:.2f} (no seam crossing: the long way)"
    )
    fig = figure_planned_path(
        grid,
        wrapped.path if wrapped.solved else None,
        naive.path if naive.solved else None,
        start=start,
        goal=goal,
        wrapped_label=f"wrapped plan, length {wrapped.length:.2f}",
        naive_label=f"naive plan, length {naive.length:.2f}",
        title="OMPL on the torus crosses the seam; the naive metric goes the long way",
    )
    return save_figure(fig, out / "planned_path.png")


def components_step() -> None:
    halves = [CircleObstacle(0.6, 0.0, 0.2), CircleObstacle(-0.6, 0.0, 0.2)]
    one = [CircleObstacle(-0.6, 0.0, 0.2)]
    for name, obstacles, pairs in (
        ("two discs near the base, at θ1 = 0 and π", halves, [((1.57, 1.0), (4.71, 1.0))]),
        ("one disc near the base, at θ1 = π", one, [((1.57, 0.0), (4.71, 0.0))]),
    ):
        grid = arm_cspace_grid(obstacles, 200, link_radius=0.05)
        comps = torus_components(grid.free)
        cut = grid.free.copy()
        cut[0, :] = False  # forbid crossing θ1 = 0 ≡ 2π
        _say(f"[6] {name}: {comps.count} free component(s) on the torus")
        for s, g in pairs:
            _say(
                f"    can_reach {s} -> {g}: {can_reach(grid.free, s, g)} "
                f"(without crossing θ1 = 0: {can_reach(cut, s, g)})"
            )


def slerp_step(out: Path) -> Path:
    q1 = quaternion_from_euler([0.3, 1.2, 0.2])
    q2 = quaternion_from_euler([2.9, -0.4, 2.6])
    _say(
        f"[7] SLERP vs Euler-angle lerp between rpy (0.3, 1.2, 0.2) and (2.9, -0.4, 2.6): "
        f"rotation angle {np.degrees(float(rotation_angle(q1, q2))):.1f}°"
    )
    return save_figure(figure_slerp_vs_euler(q1, q2), out / "slerp_vs_euler.png")


def main(argv: list[str] | None = None) -> list[Path]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/cspace_tour", help="output folder (created)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    _say(f"writing figures to {out}/")
    written = [minkowski_step(out)]
    path, body, square = translation_step(out)
    written.append(path)
    written.append(slices_step(out, body, square))
    path, grid, obstacles, model = arm_step(out)
    written.append(path)
    written.append(plan_step(out, grid, obstacles, model))
    components_step()
    written.append(slerp_step(out))
    _say("wrote:")
    for p in written:
        _say(f"  {p}")
    return written


if __name__ == "__main__":
    main(sys.argv[1:])
