"""Input checks shared by the manifold modules (private).

The public topology functions accept a single configuration of shape ``(d,)``
or a batch of shape ``(N, d)``. These helpers turn inputs into float arrays,
refuse NaN and infinity with an :class:`~cspace_ompl.errors.InputError`, and
hand scalars back as Python floats.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

TWO_PI = 2.0 * np.pi


def as_float_array(x, name: str = "value") -> np.ndarray:
    """Return ``x`` as a float64 array, refusing NaN and infinity."""
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(
            f"cannot read {name} as numbers ({exc})", hint="pass a real number or array"
        ) from None
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains NaN or infinity", hint="pass finite real numbers only")
    return arr


def check_last_dim(arr: np.ndarray, d: int, name: str) -> None:
    """Refuse an array whose last axis is not ``d`` long."""
    if arr.ndim == 0 or arr.shape[-1] != d:
        raise InputError(
            f"{name} has shape {arr.shape}, expected (..., {d})",
            hint=f"give {d} coordinates per configuration",
        )


def scalar_or_array(x: np.ndarray):
    """Return a Python float for 0-d input, the array otherwise."""
    if np.ndim(x) == 0:
        return float(x)
    return x
