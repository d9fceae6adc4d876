"""Where a path collides, on the viewer's timeline: the stretches ``validate_path`` finds.

The viewer animates a path densified to a few hundred states, and a contact
between two of them would show on no frame. So the stretches are found with
:func:`cspace_ompl.scene.validate_path` itself, at its own density (0.005 rad
and the checker's workspace resolution), on every interval between two
consecutive animation states: each is a piece of the path's own motion
(densifying follows the planning metric), and ``validate_path`` reports it
invalid when an end state collides or a state between them does. A
stretch is a run of such intervals; it covers the states at both ends of
its intervals, so a contact between two frames still marks them, and
"step to next collision" shows the first colliding configuration
``validate_path`` found in it (between frames, when it lies there).

The cost is one ``validate_path`` call per interval: about the states of one
dense re-check of the whole path, plus a fixed cost per call.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["CollidingStretch", "colliding_stretches", "timeline_html", "waypoint_states"]

#: Colours of the timeline bar (the hit red of the robot's links).
_BAR, _HIT, _NOW = "#d9dbe0", "#e62828", "#1f2430"


@dataclass(frozen=True)
class CollidingStretch:
    """One colliding stretch of a path.

    Attributes
    ----------
    segment : int
        The path segment it starts in (waypoints ``segment`` → ``segment +
        1``, ``validate_path``'s numbering).
    t0 : float
        Where its first colliding state lies in that segment (a fraction, 0
        = its first waypoint).
    last_segment : int
    t1 : float
        Where its last interval ends, in ``last_segment``.
    first, last : int
        The animation states it covers, inclusive (both ends of its
        intervals).
    q : ndarray, shape (d,)
        The first colliding configuration ``validate_path`` found in it.
    reason : str
        ``validate_path``'s reason there (which link hits what).
    """

    segment: int
    t0: float
    last_segment: int
    t1: float
    first: int
    last: int
    q: np.ndarray = field(repr=False)
    reason: str = ""


def waypoint_states(spec, path, resolution: float, metric: str) -> np.ndarray:
    """Index of each waypoint among the states of ``spec.densify(path, resolution, metric)``.

    Segment k is densified alone (``densify`` gives each segment its own
    count, so the counts add up), hence waypoint k + 1 comes ``len(densify(
    path[k:k+2])) − 1`` states after waypoint k. Shape (N,), starting at 0.
    """
    p = np.atleast_2d(np.asarray(path, dtype=float))
    steps = [len(spec.densify(p[k : k + 2], resolution, metric)) - 1 for k in range(len(p) - 1)]
    return np.concatenate([[0], np.cumsum(steps, dtype=np.int64)]).astype(np.int64)


def _bad_interval(checker, a, b, metric: str):
    """``validate_path`` on the motion a → b: None, or (t, q, reason) of its first invalid state."""
    from ..scene import validate_path

    rep = validate_path(checker, np.stack([a, b]), metric)
    if rep.valid:
        return None
    if rep.bad_waypoint is not None:
        t = float(rep.bad_waypoint)  # 0: a itself, 1: b itself
        q = a if rep.bad_waypoint == 0 else b
    else:
        t = float(rep.t)
        q = checker.spec.interpolate(a, b, np.array([t]), metric).reshape(-1)
    return t, np.asarray(q, dtype=float), rep.reason or "invalid"


def colliding_stretches(checker, states, metric: str, index, stop=None) -> list[CollidingStretch]:
    """The colliding stretches of the animation ``states``, between consecutive states.

    Parameters
    ----------
    checker : RobotChecker
    states : array-like, shape (M, d)
        The animation states: a path densified along ``metric``, so
        consecutive states are joined by a piece of the path's own motion.
    metric : {"wrapped", "naive"}
        How the path's waypoints are joined (as planned).
    index : array-like of int, shape (N,)
        :func:`waypoint_states`: where each waypoint is among ``states``
        (for the segment numbers and fractions).
    stop : threading.Event, optional
        When set, the check ends early (the viewer was closed); what was
        found so far is returned.

    Returns
    -------
    list of CollidingStretch
        In path order: maximal runs of intervals ``states[i] → states[i+1]``
        in which ``validate_path`` finds a collision (an invalid end state,
        or a state between them at its density).
    """
    x = np.atleast_2d(np.asarray(states, dtype=float))
    idx = np.asarray(index, dtype=np.int64)
    if len(x) == 1:
        if checker.is_valid(x[0]):
            return []
        return [CollidingStretch(0, 0.0, 0, 0.0, 0, 0, x[0], checker.explain(x[0]) or "")]
    out: list[CollidingStretch] = []
    run = None  # (first interval, its (t, q, reason), last interval)
    for i in range(len(x) - 1):
        if stop is not None and stop.is_set():
            break
        hit = _bad_interval(checker, x[i], x[i + 1], metric)
        if hit is not None and run is not None and run[2] == i - 1:
            run = (run[0], run[1], i)
        elif hit is not None:
            if run is not None:
                out.append(_stretch(run, idx))
            run = (i, hit, i)
    if run is not None:
        out.append(_stretch(run, idx))
    return out


def _segment_at(idx: np.ndarray, i: float) -> tuple[int, float]:
    """(segment k, fraction t) of fractional animation state ``i``."""
    k = int(np.clip(np.searchsorted(idx, i, side="right") - 1, 0, max(len(idx) - 2, 0)))
    n = max(int(idx[min(k + 1, len(idx) - 1)] - idx[k]), 1)
    return k, float(min(max((i - idx[k]) / n, 0.0), 1.0))


def _stretch(run, idx: np.ndarray) -> CollidingStretch:
    first, (t, q, reason), last = run
    k0, t0 = _segment_at(idx, first + t)
    k1, t1 = _segment_at(idx, last + 1.0)
    if k1 > k0 and t1 == 0.0:  # ends exactly on a waypoint: the end of the segment before
        k1, t1 = k1 - 1, 1.0
    return CollidingStretch(k0, t0, k1, t1, int(first), int(last + 1), q, reason)


def timeline_html(n_states: int, stretches: list[CollidingStretch], index: int) -> str:
    """The bar under the timeline slider: grey, the colliding stretches red, a mark at ``index``.

    Only numbers go into this HTML (no name from a file), so it needs no
    escaping. Element ids and ``data-`` attributes let tests read it.
    """
    span = max(n_states - 1, 1)

    def left(i: float) -> str:
        return f"{100.0 * i / span:.3f}%"

    hits = "".join(
        f"<div class='cspace-hit' data-first='{s.first}' data-last='{s.last}' "
        f"style='position:absolute;top:0;bottom:0;left:{left(s.first)};"
        f"width:max(3px,{100.0 * (s.last - s.first) / span:.3f}%);background:{_HIT}'></div>"
        for s in stretches
    )
    now = (
        f"<div id='cspace-timeline-now' data-index='{index}' style='position:absolute;"
        f"top:-2px;bottom:-2px;left:{left(index)};width:2px;background:{_NOW}'></div>"
    )
    if stretches:
        caption = (
            f"{len(stretches)} colliding stretch{'es' if len(stretches) > 1 else ''} "
            "(red, validate_path per segment)"
        )
    else:
        caption = "no collision along the path (validate_path per segment)"
    return (
        f"<div id='cspace-timeline' data-states='{n_states}' data-stretches='{len(stretches)}' "
        "style='margin:0 0.75em 0.4em 0.75em'>"
        f"<div style='position:relative;height:10px;background:{_BAR};border-radius:2px'>"
        f"{hits}{now}</div>"
        f"<div style='font-size:0.7em;color:#666;margin-top:2px'>{caption}</div></div>"
    )
