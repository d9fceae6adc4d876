"""Plan across the ±π seam of the torus T², with the wrapped and the naive metric.

The start (0.1, 0) and goal (2π − 0.1, 0) are 0.2 apart on the torus: the short
way crosses θ₁ = 0 ≡ 2π, the seam of the [0, 2π) chart. A planner that treats
the angles as reals in [0, 2π) sees them 2π − 0.2 ≈ 6.08 apart and sweeps the
long way round.

Run:  python examples/torus_seam.py
"""

from __future__ import annotations

import numpy as np

import cspace_ompl as co


def main() -> dict[str, float]:
    spec = co.torus(2, names=["theta1", "theta2"])
    start = [0.1, 0.0]
    goal = [2 * np.pi - 0.1, 0.0]  # given in [0, 2π); wrapped to -0.1 internally
    lengths = {}
    print(f"space {spec.notation}, start {start}, goal [{goal[0]:.4f}, {goal[1]}]")
    for metric in ("wrapped", "naive"):
        res = co.plan(spec, start, goal, planner="RRTConnect", time=1.0, seed=7, metric=metric)
        lengths[metric] = res.length
        print(
            f"{metric:>8}: solved={res.solved}  length={res.length:.4f}  "
            f"waypoints={len(res.path)}  validity checks={res.validity_checks}"
        )
    print(f"naive / wrapped length ratio: {lengths['naive'] / lengths['wrapped']:.1f}x")
    return lengths


if __name__ == "__main__":
    main()
