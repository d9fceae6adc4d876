"""Small OMPL space builders the components use in :meth:`Component.ompl_space`.

Imported lazily (it imports OMPL), so ``import cspace_ompl.spaces`` stays light.
"""

from __future__ import annotations

import numpy as np

from .._ompl import ob

__all__ = ["compound", "real_vector", "set_translation_bounds"]


def real_vector(lower, upper) -> ob.RealVectorStateSpace:
    """``RealVectorStateSpace(n)`` with bounds ``[lower_i, upper_i]``."""
    lower = np.atleast_1d(lower)
    upper = np.atleast_1d(upper)
    space = ob.RealVectorStateSpace(len(lower))
    space.setBounds(_bounds(lower, upper))
    return space


def set_translation_bounds(space, lower, upper):
    """Set the translation bounds of an ``SE2StateSpace`` or ``SE3StateSpace``; returns it."""
    space.setBounds(_bounds(lower, upper))
    return space


def compound(*parts) -> ob.CompoundStateSpace:
    """A ``CompoundStateSpace`` of ``(space, weight)`` parts."""
    space = ob.CompoundStateSpace()
    for sub, w in parts:
        space.addSubspace(sub, float(w))
    return space


def _bounds(lower, upper) -> ob.RealVectorBounds:
    bounds = ob.RealVectorBounds(len(lower))
    for i, (lo, hi) in enumerate(zip(lower, upper)):
        bounds.setLow(i, float(lo))
        bounds.setHigh(i, float(hi))
    return bounds
