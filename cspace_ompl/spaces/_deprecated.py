"""The short component names (``Circle``, ``SE2``...), deprecated for one release.

``co.SE2`` (a component class) and ``co.se2`` (a spec factory) differed only by
case; the classes are now ``CircleComponent``, ``IntervalComponent``,
``BoxComponent``, ``SE2Component`` and ``SE3Component``. The old names still
work from ``cspace_ompl`` and ``cspace_ompl.spaces``, with one
``DeprecationWarning`` per name and process.
"""

from __future__ import annotations

import warnings

from ._components import OLD_NAMES

__all__ = ["OLD_NAMES", "deprecated_component"]

_WARNED: set[str] = set()


def deprecated_component(name: str) -> type:
    """The component class behind the old ``name``, warning the first time it is used."""
    from . import _components

    new = OLD_NAMES[name]
    if name not in _WARNED:
        _WARNED.add(name)
        warnings.warn(
            f"cspace_ompl.{name} is deprecated and goes in the next release; use {new} "
            f"(or the spec factory {name.lower()}())",
            DeprecationWarning,
            stacklevel=3,
        )
    return getattr(_components, new)
