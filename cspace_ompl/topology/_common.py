"""Input checks shared by the manifold modules (private).

The public topology functions accept a single configuration of shape ``(d,)``
or a batch of shape ``(N, d)``. These helpers turn inputs into float arrays,
refuse NaN and infinity with an :class:`~cspace_ompl.errors.InputError`, and
hand scalars back as Python floats.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = [
    "MAX_TRANSLATION",
    "TWO_PI",
    "as_float_array",
    "as_numbers",
    "check_last_dim",
    "check_rotation_weight",
    "check_translation",
    "difference",
    "rigid_array",
    "rigid_distance",
    "scalar_or_array",
    "stable_norm",
]

TWO_PI = 2.0 * np.pi


def as_float_array(x, name: str = "value") -> np.ndarray:
    """Return ``x`` as a float64 array, refusing NaN and infinity."""
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InputError(
            f"cannot read {name} as numbers ({exc})", hint="pass a real number or array"
        ) from None
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} contains NaN or infinity", hint="pass finite real numbers only")
    return arr


def as_numbers(x, name: str = "value") -> np.ndarray:
    """Return ``x`` as a float64 array (NaN and infinity pass: the unchecked hot forms)."""
    try:
        return np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InputError(
            f"cannot read {name} as numbers ({exc})", hint="pass a real number or array"
        ) from None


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


#: Largest translation coordinate accepted (metres). Far beyond any workspace,
#: and small enough that squares and sums cannot overflow.
MAX_TRANSLATION = 1e100


def check_translation(x: np.ndarray, name: str) -> None:
    """Refuse translation coordinates beyond :data:`MAX_TRANSLATION`."""
    if x.size and np.max(np.abs(x)) > MAX_TRANSLATION:
        raise InputError(
            f"{name} has a coordinate beyond {MAX_TRANSLATION:g}",
            hint="use coordinates of a sensible magnitude (metres)",
        )


def difference(b: np.ndarray, a: np.ndarray, name: str = "coordinates") -> np.ndarray:
    """``b - a``, refusing an overflow (finite inputs too large to subtract)."""
    with np.errstate(over="ignore", invalid="ignore"):
        d = b - a
    if not np.all(np.isfinite(d)):
        raise InputError(
            f"{name} are too large: their difference overflows",
            hint="use coordinates of a sensible magnitude (metres)",
        )
    return d


def stable_norm(d: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis (a ``hypot`` reduction); an overflow is refused."""
    if not d.shape[-1]:
        return np.zeros(d.shape[:-1])
    with np.errstate(over="ignore"):
        out = np.hypot.reduce(d, axis=-1)
    if not np.all(np.isfinite(out)):
        raise InputError(
            "coordinates are too large: their distance overflows",
            hint="use coordinates of a sensible magnitude (metres)",
        )
    return out


def check_rotation_weight(w: float, group: str) -> None:
    """Refuse a rotation weight that is not a finite number >= 0."""
    if not np.isfinite(w) or w < 0:
        raise InputError(f"{group} rotation weight {w} is invalid", hint="use a weight >= 0")


def rigid_distance(dt: np.ndarray, dr: np.ndarray, w: float, form: str, group: str):
    """Translation ``dt`` and rotation ``dr`` combined with rotation weight ``w``.

    ``form="ompl"``: ``dt + w·dr`` (OMPL's compound sum); ``form="l2"``:
    ``sqrt(dt² + (w·dr)²)``. Returns a float or an ndarray of the broadcast shape.
    """
    if form == "ompl":
        out = dt + w * dr
    elif form == "l2":
        out = np.sqrt(dt**2 + (w * dr) ** 2)
    else:
        raise InputError(f"unknown {group} metric form {form!r}", hint="use 'ompl' or 'l2'")
    return scalar_or_array(out)


def rigid_array(q, name: str, n: int, n_translation: int) -> np.ndarray:
    """``q`` as a float array with last dimension ``n``, translations checked finite."""
    arr = as_float_array(q, name)
    check_last_dim(arr, n, name)
    check_translation(arr[..., :n_translation], name)
    return arr
