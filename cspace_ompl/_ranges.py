"""Numbers in range: magnitudes, steps, resolutions and counts that C++ can take.

FCL segfaults on coordinates near 1e300, a step of 1e-300 asks for an
allocation of exabytes, and a checking resolution larger than the robot can
move proves nothing. These checks run before any of that happens (a world's
obstacles are checked in :mod:`cspace_ompl.collision._world_arrays`):

* :func:`check_step` -- a step is a finite number above a floor;
* :func:`check_resolution_reach` -- a checker's edge resolution is no larger
  than the robot's reach (its largest lever arm or shape);
* :func:`check_state_budget` -- a dense re-check asks for at most
  ``max_check_states`` states.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ._limits import get_int_limit, limit_hint
from .errors import CspaceError, InputError, ModelError, SceneError

__all__ = [
    "check_count",
    "check_pair_count",
    "check_resolution_reach",
    "check_state_budget",
    "check_step",
    "nearest_moving_joint",
]


def check_step(
    value,
    what: str,
    *,
    floor: float,
    error: type[CspaceError] = InputError,
    unit: str = "",
    allow_zero: bool = False,
) -> float:
    """A finite step strictly above ``floor`` (and never a bool); 0 too if ``allow_zero``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{what} {value!r} is not a number", hint=f"give a number above {floor:g}")
    x = float(value)
    if allow_zero and x == 0:
        return 0.0
    if not math.isfinite(x) or x <= 0:
        raise error(
            f"{what} {value!r} must be a finite positive number",
            hint=f"give a number above {floor:g}{unit}",
        )
    if x < floor:
        raise error(
            f"{what} {value!r} is below the floor of {floor:g}{unit}: the check would "
            "allocate and visit an unbounded number of states",
            hint=f"give at least {floor:g}{unit}",
        )
    return x


def robot_reach(checker) -> float:
    """The robot's reach (m): its largest lever arm, or its largest shape, at least 1 mm."""
    radii = np.asarray(getattr(checker, "_radii", ()), dtype=float)
    shapes = np.asarray(getattr(checker, "_radius", ()), dtype=float)
    best = max(
        float(np.max(radii[np.isfinite(radii)], initial=0.0)),
        float(np.max(shapes[np.isfinite(shapes)], initial=0.0)),
    )
    return max(best, 1e-3)


def check_resolution_reach(checker) -> None:
    """Refuse an edge resolution larger than the robot's reach: such a check cannot fail."""
    if not getattr(checker, "shapes", None):
        return  # no geometry: nothing can collide, any resolution gives the same answer
    reach = robot_reach(checker)
    if checker.resolution > reach:
        raise ModelError(
            f"resolution {checker.resolution:g} m is larger than the robot's reach "
            f"({reach:.3g} m): edge checks at it could never find a collision",
            element="resolution",
            hint=f"give a resolution well below {reach:.3g} m, e.g. 0.01",
        )


def check_state_budget(n_states: int, what: str = "the re-check") -> None:
    """Refuse a dense check of more than ``max_check_states`` states."""
    cap = get_int_limit("max_check_states")
    if n_states > cap:
        raise SceneError(
            f"{what} would visit {n_states:,} states, over the {cap:,} limit (max_check_states)",
            hint="use a coarser --joint-step or --resolution, or " + limit_hint("max_check_states"),
        )


def nearest_moving_joint(joints, moving) -> dict[str, str | None]:
    """For every link, the name of the nearest joint above it that moves (or None).

    ``joints`` are URDF joints (``name``, ``parent``, ``child``); ``moving`` is a
    set of joint names. Walks the tree once from its roots: O(links), with no
    recursion, so a 10,000-link chain costs milliseconds.
    """
    children: dict[str, list] = {}
    has_parent = set()
    for j in joints:
        children.setdefault(j.parent, []).append(j)
        has_parent.add(j.child)
    out: dict[str, str | None] = {}
    stack = [(link, None) for link in children if link not in has_parent]
    while stack:
        link, above = stack.pop()
        if link in out:
            continue
        out[link] = above
        for j in children.get(link, ()):
            stack.append((j.child, j.name if j.name in moving else above))
    return out


def check_pair_count(n_links: int) -> None:
    """Refuse a robot whose self-collision candidates (n (n - 1) / 2) pass ``max_self_pairs``."""
    pairs = n_links * (n_links - 1) // 2
    cap = get_int_limit("max_self_pairs")
    if pairs > cap:
        raise ModelError(
            f"{n_links:,} links with collision geometry make {pairs:,} self-collision "
            f"candidate pairs, over the {cap:,} limit (max_self_pairs)",
            element="self_collision",
            hint="disable self-collision, or " + limit_hint("max_self_pairs"),
        )


def check_count(items: list, file=None, what: str = "queries", limit: str = "max_queries") -> list:
    """Refuse a list longer than its limit (``max_queries`` by default); return it."""
    cap = get_int_limit(limit)
    if len(items) > cap:
        raise SceneError(
            f"{len(items):,} {what}, over the {cap:,} limit ({limit})",
            file=file,
            element=what,
            hint=limit_hint(limit),
        )
    return items
