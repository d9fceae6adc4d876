"""Configuration spaces: topology specs and the OMPL state spaces built from them.

* :class:`Spec` -- a product of components (:class:`CircleComponent`,
  :class:`IntervalComponent`, :class:`BoxComponent`, :class:`SE2Component`,
  :class:`SO3Component`, :class:`SE3Component`), with the numpy reference maths
  of the whole product and the topology notation (``SE(3) × T² × I⁵``). The
  factories :func:`torus`, :func:`circle`, :func:`interval`, :func:`box`,
  :func:`se2`, :func:`so3` and :func:`se3` build one-factor specs.
* :class:`OmplSpace` -- the OMPL ``CompoundStateSpace`` of a spec for one
  metric, ``"wrapped"`` (true topology) or ``"naive"`` (angles as reals), with
  numpy ↔ OMPL state conversion.
"""

from ._base import Component, ProjectionAxis
from ._components import (
    BoxComponent,
    CircleComponent,
    IntervalComponent,
    SE2Component,
    SE3Component,
    SO3Component,
)
from ._spec import Spec, box, circle, interval, se2, se3, so3, torus

__all__ = [
    "BoxComponent",
    "CircleComponent",
    "Component",
    "IntervalComponent",
    "OmplSpace",
    "ProjectionAxis",
    "SE2Component",
    "SE3Component",
    "SO3Component",
    "Spec",
    "box",
    "circle",
    "interval",
    "se2",
    "se3",
    "so3",
    "torus",
]

from .._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # a call that does not fit a signature -> InputError


def __getattr__(name: str):
    # OmplSpace imports OMPL; keep `import cspace_ompl.spaces` light without it.
    if name == "OmplSpace":
        from ._ompl_space import OmplSpace

        guard_namespace({"OmplSpace": OmplSpace}, ["OmplSpace"])  # its constructor's facade
        return OmplSpace
    from ._deprecated import OLD_NAMES, deprecated_component

    if name in OLD_NAMES:
        return deprecated_component(name)
    raise AttributeError(name)
