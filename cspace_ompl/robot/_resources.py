"""Resolving mesh URIs (``package://``, relative, absolute) safely.

Rules, in order:

``package://NAME/REL``
    Each package root ``R`` is tried as a folder that *contains* packages
    (``R/NAME/REL``, the ROS_PACKAGE_PATH layout) and as the package itself
    when its folder is named ``NAME`` (``R/REL``). The URDF's own folder is
    tried last. ``REL`` may not climb out of its package
    (``package://pkg/../../etc/passwd`` is refused).
``file:///ABS`` and ``/ABS``
    Refused unless ``allow_absolute=True``.
``REL``
    Relative to the URDF's folder. It may climb out of that folder (the
    common ``urdf/`` + ``../meshes/`` layout) but must stay inside the folder
    above it or inside a package root.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from .._checks import check_bool, check_path, check_sequence, check_str
from .._quirks import warn_quirk
from ..errors import ModelError

__all__ = ["resolve_resource"]


def _inside(path: Path, root: Path) -> bool:
    try:
        path.relative_to(root)
    except ValueError:
        return False
    return True


def resolve_resource(
    uri: str,
    urdf_file: str | os.PathLike[str],
    package_roots: Sequence[str | os.PathLike[str]] = (),
    allow_absolute: bool = False,
    element: str | None = None,
) -> Path:
    """Map a mesh URI from a URDF to an existing file, or raise :class:`ModelError`.

    Parameters
    ----------
    uri : str
        The ``filename`` attribute as written.
    urdf_file : path
        The URDF the URI comes from (relative URIs are relative to its folder).
    package_roots : sequence of paths
        Where ``package://`` URIs are looked up.
    allow_absolute : bool
        Accept absolute paths and ``file://`` URIs.
    element : str, optional
        Where the URI appears, for error messages.
    """
    check_str(uri, "uri")
    urdf_dir = check_path(urdf_file, "urdf_file").resolve().parent
    roots = check_sequence(package_roots, "package_roots", what="folders")
    roots = [check_path(r, "a package root").resolve() for r in roots]
    check_bool(allow_absolute, "allow_absolute")
    if uri.startswith("package://"):
        rest = uri[len("package://") :]
        if rest.startswith("/") and rest.strip("/"):
            return _resolve_empty_package(uri, rest.lstrip("/"), urdf_file, roots, element)
        name, _, rel = rest.partition("/")
        if not name or not rel:
            raise ModelError(
                f"malformed package URI {uri!r}",
                file=urdf_file,
                element=element,
                hint="write package://PACKAGE/path/to/mesh.stl",
            )
        if name in (".", "..") or "\\" in name:
            raise ModelError(
                f"package URI {uri!r} names the package {name!r}, which is refused",
                file=urdf_file,
                element=element,
                hint="name the package (package://PACKAGE/...); '.' and '..' would leave it",
            )
        tried = []
        for root in [*roots, urdf_dir]:
            for pkg_dir in (root / name, root) if root.name == name else (root / name,):
                candidate = (pkg_dir / rel).resolve()
                lexical = Path(os.path.normpath(pkg_dir / rel))  # symlinked packages stay fine
                if not (_inside(candidate, pkg_dir.resolve()) and _inside(lexical, root)):
                    raise ModelError(
                        f"mesh URI {uri!r} climbs out of its package",
                        file=urdf_file,
                        element=element,
                        hint="keep mesh paths inside the package (no '..' past its root)",
                    )
                tried.append(str(candidate))
                if candidate.is_file():
                    return candidate
        raise ModelError(
            f"mesh {uri!r} not found (tried {', '.join(tried)})",
            file=urdf_file,
            element=element,
            hint="pass the folder holding package "
            f"'{name}' (or the package folder itself) as a package root",
        )
    if uri.startswith("file://"):
        path = Path(uri[len("file://") :])
        absolute = True
    else:
        path = Path(uri)
        absolute = path.is_absolute()
    if absolute:
        if not allow_absolute:
            raise ModelError(
                f"absolute mesh path {uri!r} is refused",
                file=urdf_file,
                element=element,
                hint="use package:// or a path relative to the URDF, or allow absolute paths",
            )
        candidate = path.resolve()
    else:
        candidate = (urdf_dir / path).resolve()
        allowed = [urdf_dir.parent, *roots]
        if not any(_inside(candidate, r) for r in allowed):
            raise ModelError(
                f"mesh path {uri!r} climbs out of the robot's folders",
                file=urdf_file,
                element=element,
                hint="keep meshes beside the URDF or under a package root",
            )
    if not candidate.is_file():
        raise ModelError(
            f"mesh file {uri!r} not found (looked for {candidate})",
            file=urdf_file,
            element=element,
            hint="check the mesh path",
        )
    return candidate


def _resolve_empty_package(uri: str, rel: str, urdf_file, roots: list[Path], element) -> Path:
    """``package:///REL``: an empty package name, looked up as ``ROOT/REL`` in every root.

    urdfdom passes such URIs on to the resource retriever, which finds them
    when ``REL`` starts with a package folder's name, so they are looked up
    in each package root and then in the URDF's folder, with a warning.
    """
    tried = []
    for root in [*roots, Path(urdf_file).resolve().parent]:
        candidate = (root / rel).resolve()
        if not _inside(candidate, root):
            raise ModelError(
                f"mesh URI {uri!r} climbs out of its package root",
                file=urdf_file,
                element=element,
                hint="keep mesh paths inside the package (no '..' past its root)",
            )
        tried.append(str(candidate))
        if candidate.is_file():
            warn_quirk(
                f"mesh URI {uri!r} has an empty package name; resolved as {candidate}",
                file=urdf_file,
                element=element,
                group="empty package name",
            )
            return candidate
    raise ModelError(
        f"mesh {uri!r} (an empty package name) not found (tried {', '.join(tried)})",
        file=urdf_file,
        element=element,
        hint="write package://PACKAGE/path, or pass the folder holding the path as a package root",
    )
