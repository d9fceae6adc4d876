"""Planner settings that fit the robot: the default ``range`` of the tree planners.

OMPL's tree planners (RRT, RRTConnect, RRT*, KPIECE, ...) extend by at most
``range`` in the planning metric per step, and default it to a fifth of the
space's largest extent -- 6.4 rad on a 7-DoF arm whose compound metric sums
seven joint ranges. A step that long sweeps the arm across most of its
workspace, so nearly every extension near an obstacle collides and
narrow-passage problems (a hand reaching into a cage or a shelf) take seconds.

The default here is set in the robot's own terms. With ``r_i`` the motion radius
of coordinate ``i`` (the farthest robot point from that joint's axis, metres per
radian; 1 for translations: :meth:`RobotChecker.motion_radii`) and ``w_i`` the
metric's weight on it, a step of metric length ``L`` along coordinate ``i``
moves robot points by at most ``L · r_i / w_i``. The default

.. math::

    \\text{range} = f \\cdot \\frac{\\max_i r_i / w_i}{\\operatorname{mean}_i r_i / w_i},
    \\qquad f = \\text{STEP\\_FRACTION},

is the step that moves the points of an *average* coordinate by ``f`` of the
robot's reach (the largest radius). It is dimensionless in the metric (radians
for joint spaces) and never larger than OMPL's own default. On the perf scenes'
7-DoF arm it is 1.0 rad, where the median plan time is lowest (see
``benchmarks/bench_planner_range.py``). A scene's or caller's
``params: {range: ...}`` still overrides it.

Without motion radii (a plain ``Spec`` and a Python function as the checker)
OMPL's default stays.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

__all__ = ["STEP_FRACTION", "default_params", "default_range"]

#: Fraction of the robot's reach that one default step moves an average coordinate.
STEP_FRACTION = 0.6


def default_range(checker, spec, metric: str = "wrapped") -> float | None:
    """The default ``range`` (planning-metric units) for ``checker``'s robot, or None.

    Parameters
    ----------
    checker : object
        Anything with ``motion_radii`` (shape (d,), metres per unit of each
        coordinate), e.g. a :class:`~cspace_ompl.collision.RobotChecker`.
    spec : Spec
        The planning space (for the metric's weights and OMPL's extent).
    metric : {"wrapped", "naive"}

    Returns
    -------
    float or None
        ``STEP_FRACTION · max(r/w) / mean(r/w)`` over the coordinates with a
        positive finite radius, capped at OMPL's ``0.2 · max_extent``; None when
        the checker has no radii.
    """
    radii = getattr(checker, "motion_radii", None)
    if radii is None:
        return None
    r = np.asarray(radii, dtype=float).reshape(-1)
    if r.shape != (spec.n_coords,):
        return None
    w = np.ones(spec.n_coords)
    for weight, sl in zip(spec.weights, spec.slices):
        w[sl] = float(weight)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = r / w
    scale = scale[np.isfinite(scale) & (scale > 0)]
    if not len(scale):
        return None
    value = STEP_FRACTION * float(scale.max()) / float(scale.mean())
    ompl_default = 0.2 * float(spec.max_extent(metric))
    if math.isfinite(ompl_default) and ompl_default > 0:
        value = min(value, ompl_default)
    return value if math.isfinite(value) and value > 0 else None


#: checker -> {(spec, metric): default range}; weak keys (the radii are fixed per
#: checker, and computing the range costs about 0.3 ms of every plan's setup).
_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _cached_range(checker, spec, metric: str) -> float | None:
    try:
        per = _CACHE.setdefault(checker, {})
        key = (spec, metric)
        if key not in per:
            per[key] = default_range(checker, spec, metric)
        return per[key]
    except TypeError:  # a checker without weak references, or an unhashable spec
        return default_range(checker, spec, metric)


def default_params(planner, checker, spec, metric: str, params) -> dict:
    """``params`` with the robot's default ``range`` added where the planner has one
    and the caller did not set it (times the planner's own ``range_scale`` when it
    has one: ``CompiledRRTConnect``'s balanced trees step best at 0.6 of it)."""
    out = dict(params or {})
    if "range" in out or not callable(getattr(planner, "setRange", None)):
        return out
    value = _cached_range(checker, spec, metric)
    if value is not None:
        out["range"] = value * float(getattr(planner, "range_scale", 1.0))
    return out
