"""Honest quirks of third-party files: accepted as the reference tools accept them, said once.

urdfdom, srdfdom and MoveIt load many files that bend the formats: a mimic tag
on a fixed joint, ``package:///`` with no package name, ±1e16 "no limit"
sentinels, SRDF elements with a missing attribute. cspace_ompl accepts the same
files (the README's leniency table lists each quirk and what is assumed) and
reports every assumption as one :class:`QuirkWarning` whose text names the
file, the element and what was assumed::

    robots/talos.urdf: joint 'gripper_left_inner_double_joint': a fixed joint
    cannot mimic; the <mimic> tag is ignored (urdfdom ignores it too)

The command line prints each such warning as one ``cspace-ompl: warning: ...``
line on stderr. From Python they are ordinary :mod:`warnings`, so
``warnings.simplefilter("error", QuirkWarning)`` turns the leniency off.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

__all__ = ["QuirkWarning", "grouped_quirks", "warn_quirk"]

_GROUPS: ContextVar[dict | None] = ContextVar("cspace_ompl_quirk_groups", default=None)


class QuirkWarning(UserWarning):
    """A third-party file bends its format; what was assumed is in the message."""


def warn_quirk(
    message: str,
    *,
    file: str | os.PathLike[str] | None = None,
    element: str | None = None,
    group: str | None = None,
) -> None:
    """Issue one :class:`QuirkWarning` reading ``FILE: ELEMENT: MESSAGE``.

    Inside :func:`grouped_quirks`, warnings with the same ``group`` (and file)
    are folded into one line: the first one, and how many more there were.
    """
    parts = [str(p) for p in (file, element) if p]
    text = ": ".join([*parts, message])
    groups = _GROUPS.get()
    if group is not None and groups is not None:
        groups.setdefault((str(file), group), []).append(text)
        return
    warnings.warn(text, QuirkWarning, stacklevel=3)


@contextmanager
def grouped_quirks() -> Iterator[None]:
    """Fold repeated quirks of one kind (say, 200 mesh URIs) into one warning each."""
    token = _GROUPS.set({})
    try:
        yield
    finally:
        groups = _GROUPS.get() or {}
        _GROUPS.reset(token)
        for texts in groups.values():
            more = f" (and {len(texts) - 1} more like it)" if len(texts) > 1 else ""
            warnings.warn(texts[0] + more, QuirkWarning, stacklevel=3)
