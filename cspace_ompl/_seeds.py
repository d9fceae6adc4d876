"""Seeds: one documented range and one check for every seed argument and flag.

A seed is ``None`` (fresh entropy) or an integer from :data:`SEED_MIN` (−2**63) to
:data:`SEED_MAX` (2**64 − 1): every value of a signed or an unsigned 64-bit
integer, so a seed read from any other tool fits. The same seed always gives the
same streams:

* OMPL's RNG gets ``seed mod (2**32 − 1) + 1`` (:func:`cspace_ompl._ompl.seed_ompl`:
  OMPL refuses 0);
* numpy gets :func:`numpy_seed`, which maps the range one to one onto non-negative
  integers (numpy refuses negative seeds): ``s`` for ``s ≥ 0``, ``2**64 − 1 − s``
  for ``s < 0`` (−1 → 2**64). Non-negative seeds keep the streams they always had.

Command-line flags call :func:`check_seed` with the flag's name, so ``--seed -1``
and ``seed=-1`` are accepted alike and ``--seed 2**64`` is refused with the range.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from .errors import CspaceError, InputError

__all__ = ["SEED_HELP", "SEED_MAX", "SEED_MIN", "check_seed", "numpy_seed", "rng_from_seed"]

#: The smallest and the largest seed (a signed and an unsigned 64-bit integer).
SEED_MIN = -(2**63)
SEED_MAX = 2**64 - 1
#: The range in words, for ``--seed`` help texts and hints.
SEED_HELP = "an integer from -2**63 to 2**64 - 1"


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def check_seed(seed: Any, what: str = "seed", error: type[CspaceError] = InputError) -> int | None:
    """``seed`` as an int in ``[SEED_MIN, SEED_MAX]`` (None stays None), else ``error``
    naming ``what`` (``"seed"``, ``"--seed"``) and the range."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise error(f"{what} {_short(seed)} is not an integer", hint=f"give {SEED_HELP}, e.g. 42")
    s = int(seed)
    if not SEED_MIN <= s <= SEED_MAX:
        raise error(f"{what} {_short(seed)} does not fit in 64 bits", hint=f"give {SEED_HELP}")
    return s


def numpy_seed(seed: int) -> int:
    """The non-negative numpy seed of a checked seed (one to one, see the module notes)."""
    return seed if seed >= 0 else 2**64 - 1 - seed


def rng_from_seed(seed: Any, what: str = "seed") -> np.random.Generator:
    """``numpy.random.default_rng`` of a seed in the documented range (None: fresh)."""
    s = check_seed(seed, what)
    return np.random.default_rng(None if s is None else numpy_seed(s))
