"""Third-party URDF corpora and the small motion each loadable robot must plan.

Shared by ``tests/test_corpus.py`` (the example-robot-data wheel, in CI) and
``benchmarks/corpus_sweep.py`` (that wheel, pybullet_data and rtb-data, by hand).

The oracle is urdfdom's ``check_urdf`` from the ``cmeel-urdfdom`` wheel (the
test extra): a file it accepts must load here. The motion: from the mid-range
pose (0 for unbounded joints) to +0.3 further in each joint's unit, clamped to
its limits, in an empty world with ``self_collision: auto`` (RRTConnect, 5 s,
seed 1), re-checked densely. Moving every joint +0.3 at once folds some hands
into their palms and crosses some humanoids' legs, a real self-collision
(MoveIt reports it too); for those the mirrored motion (-0.3) is planned.
"""

from __future__ import annotations

import os
import subprocess
import sysconfig
from pathlib import Path

import numpy as np

PREFIX = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix"
SHARE = PREFIX / "share"
#: The example-robot-data wheel's robots (``package://`` resolves against SHARE).
ERD = SHARE / "example-robot-data" / "robots"
CHECK_URDF = PREFIX / "bin" / "check_urdf"
WORKSPACE = [[-2.0, -2.0, -2.0], [2.0, 2.0, 2.0]]


def urdfdom_accepts(path: Path) -> bool:
    """Whether urdfdom's ``check_urdf`` loads ``path`` (exit status 0)."""
    env = {**os.environ, "LD_LIBRARY_PATH": str(PREFIX / "lib")}
    try:
        proc = subprocess.run(
            [str(CHECK_URDF), str(path)], capture_output=True, env=env, timeout=60
        )
    except subprocess.TimeoutExpired:
        return False
    return proc.returncode == 0


def matching_srdf(path: Path) -> Path | None:
    """``../srdf/NAME.srdf`` beside ``urdf/NAME.urdf`` (example-robot-data's layout)."""
    srdf = path.parent.parent / "srdf" / f"{path.stem}.srdf"
    return srdf if srdf.is_file() else None


def small_motion(spec, sign: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Mid-range (0 when unbounded) to ``sign · 0.3`` further in every joint, clamped.

    Parameters
    ----------
    spec : Spec
        The configuration space (its components in column order).
    sign : float
        +1 or -1 (the mirrored motion).

    Returns
    -------
    start, goal : ndarray, shape (d,)
    """
    from cspace_ompl.spaces._components import SE3, Interval

    start, goal = [], []
    d = 0.3 * sign
    for comp in spec.components:
        if isinstance(comp, Interval):
            mid = 0.5 * (comp.lower + comp.upper)
            start.append(mid)
            goal.append(min(max(mid + d, comp.lower), comp.upper))
        elif isinstance(comp, SE3):
            mid = 0.5 * (np.add(comp.lower, comp.upper))
            start.extend([*mid, 0, 0, 0, 1])
            goal.extend([*(mid + d), 0, 0, np.sin(d / 2), np.cos(d / 2)])  # d rad about z
        else:  # a circle
            start.append(0.0)
            goal.append(d)
    return np.array(start), np.array(goal)


def plan_small_motion(model, srdf_path: Path | None = None, time: float = 5.0):
    """Plan :func:`small_motion` for ``model`` with ``self_collision: auto``.

    Returns
    -------
    planned : bool
        Solved, and the path valid under a dense re-check (5 mm).
    why : str
        Why not (empty when planned); "mirrored" when the -0.3 motion was used.

    Raises
    ------
    AssertionError
        When a returned path collides under the dense re-check.
    """
    import cspace_ompl as co
    from cspace_ompl.collision import RobotChecker, auto_disabled_pairs
    from cspace_ompl.robot import parse_srdf

    pairs = [(a, b) for a, b, _ in auto_disabled_pairs(model)]
    srdf = parse_srdf(srdf_path) if srdf_path else None
    chk = RobotChecker(model, srdf=srdf, acm=pairs)
    start, goal = small_motion(chk.spec)
    note = ""
    if not chk.is_valid(start):
        return False, f"start in collision: {chk.explain(start)}"
    if not chk.is_valid(goal):
        why = chk.explain(goal)
        start, goal = small_motion(chk.spec, -1.0)
        note = "mirrored"
        if not chk.is_valid(goal):
            return False, f"both goals (±0.3) in self-collision: {why}; {chk.explain(goal)}"
    res = co.plan(chk, start, goal, planner="RRTConnect", time=time, seed=1)
    if not res.solved:
        return False, f"not solved in {time:g} s"
    dense = chk.spec.densify(res.path, 0.005)
    assert chk.is_valid_batch(dense).all(), f"{model.file}: the path collides when re-checked"
    return True, note
