"""Configuration spaces: topology specs and the OMPL state spaces built from them.

* :class:`Spec` -- a product of components (:class:`Circle`, :class:`Interval`,
  :class:`Box`, :class:`SE2`, :class:`SE3`), with the numpy reference maths of
  the whole product and the topology notation (``SE(3) × T² × I⁵``).
* :class:`OmplSpace` -- the OMPL ``CompoundStateSpace`` of a spec for one
  metric, ``"wrapped"`` (true topology) or ``"naive"`` (angles as reals), with
  numpy ↔ OMPL state conversion.
"""

from ._components import SE2, SE3, Box, Circle, Component, Interval
from ._spec import Spec, box, circle, interval, se2, se3, torus

__all__ = [
    "SE2",
    "SE3",
    "Box",
    "Circle",
    "Component",
    "Interval",
    "OmplSpace",
    "Spec",
    "box",
    "circle",
    "interval",
    "se2",
    "se3",
    "torus",
]

from .._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # wrong argument types -> InputError


def __getattr__(name: str):
    # OmplSpace imports OMPL; keep `import cspace_ompl.spaces` light without it.
    if name == "OmplSpace":
        from .._api_guard import _guard_class
        from ._ompl_space import OmplSpace

        return _guard_class(OmplSpace)
    raise AttributeError(name)
