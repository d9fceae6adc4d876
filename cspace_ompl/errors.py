"""The error hierarchy of cspace_ompl.

Every error the library raises on purpose is a :class:`CspaceError`. Each one
carries three things a user needs to act on it:

* ``file`` -- the file the problem is in (a URDF, a scene, a polygon), if any;
* ``element`` -- the element or key path inside it (``joint 'wrist'``,
  ``queries[0].goal``), if any;
* ``hint`` -- what to do about it.

``str(err)`` renders all three on one line, e.g.::

    robots/arm.urdf: joint 'wrist': type 'screw' is not supported
    (fix: use one of revolute, continuous, prismatic, planar, floating, fixed)

The CLI maps any ``CspaceError`` to exit status 2 and prints that line.
"""

from __future__ import annotations

import os

__all__ = [
    "CliError",
    "CspaceError",
    "GeometryError",
    "InputError",
    "MissingDependencyError",
    "ModelError",
    "PlanningError",
    "SceneError",
    "TrajectoryError",
]


_KEEP = object()  # relocate(): "keep this error's own value"


class CspaceError(Exception):
    """Base class of every error cspace_ompl raises on purpose.

    Parameters
    ----------
    message : str
        What is wrong.
    file : str or os.PathLike, optional
        The file the problem was found in.
    element : str, optional
        The element, joint, link or key path inside ``file``.
    hint : str, optional
        How to fix it.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | os.PathLike[str] | None = None,
        element: str | None = None,
        hint: str | None = None,
    ) -> None:
        self.message = message
        self.file = os.fspath(file) if file is not None else None
        self.element = element
        self.hint = hint
        super().__init__(self._render())

    def _render(self) -> str:
        parts = []
        if self.file:
            parts.append(f"{self.file}:")
        if self.element:
            parts.append(f"{self.element}:")
        parts.append(self.message)
        text = " ".join(parts)
        if self.hint:
            text += f" (fix: {self.hint})"
        return text

    def relocate(
        self,
        *,
        file: str | os.PathLike[str] | object | None = _KEEP,
        element: str | object | None = _KEEP,
        kind: type[CspaceError] | None = None,
    ) -> CspaceError:
        """The same problem, placed in another file or element (and error class).

        A reader that calls a lower layer (an SRDF group lookup, a ``World``)
        re-raises what it gets where the user wrote it::

            except CspaceError as exc:
                raise exc.relocate(file=scene, element="robot.group", kind=SceneError) from None

        Parameters
        ----------
        file, element : optional
            The new location; a value left out keeps the error's own.
        kind : CspaceError subclass, optional
            The class of the new error (default: this error's class).
        """
        cls = kind or type(self)
        return cls(
            self.message,
            file=self.file if file is _KEEP else file,
            element=self.element if element is _KEEP else element,
            hint=self.hint,
        )

    def __reduce__(self):  # keep errors picklable across process pools
        return (
            _rebuild,
            (type(self), self.message, self.file, self.element, self.hint),
        )


def _rebuild(cls, message, file, element, hint):
    return cls(message, file=file, element=element, hint=hint)


class InputError(CspaceError, ValueError):
    """An argument is malformed: a wrong shape, NaN, out of bounds, a bad option value,
    an output path that cannot be written. The library raises it; the command line
    (``cli/``) raises :class:`CliError` for its own usage errors."""


class ModelError(CspaceError):
    """A robot model (URDF, SRDF, mesh) cannot be loaded or is inconsistent."""


class SceneError(CspaceError):
    """A scene or MoveIt problem file cannot be loaded or is inconsistent."""


class PlanningError(CspaceError):
    """A planning request cannot be run (bad start or goal, unknown planner...)."""


class GeometryError(CspaceError, ValueError):
    """A polygon or grid request is degenerate or too large."""


class CliError(CspaceError):
    """Command-line usage that cannot be honoured (bad flag values, unwritable output).

    Raised only in ``cli/`` (``tests/test_layering.py`` checks it): the library raises
    :class:`InputError`, which the command line reports the same way (exit status 2)."""


class TrajectoryError(PlanningError):
    """A path cannot be timed: a missing or bad joint limit, or a timed motion that collides."""


class MissingDependencyError(CspaceError, ImportError):
    """An optional dependency a feature needs is not installed (or cannot be imported).

    Raised by :func:`cspace_ompl._optional.require`; the hint is the ``pip install``
    line of the extra that adds it. It is an :class:`ImportError` too, so code that
    falls back when a module is missing keeps working.
    """
