"""Optional dependencies: import one, or say which ``pip install`` line adds it.

``pip install -e .`` installs the run-time core only (OMPL, FCL, numpy, scipy,
yourdfpy, lxml, PyYAML, numba). Everything else belongs to an extra of
``pyproject.toml``, and every lazy import of it goes through :func:`require`,
so that a feature whose extra is missing fails with one line that names the fix::

    cspace-ompl: error: figures need 'matplotlib', which is not installed
    (fix: pip install -e ".[viz]")

The CLI prints that line and exits with status 2, as for any
:class:`~cspace_ompl.errors.CspaceError`.
"""

from __future__ import annotations

import functools
import importlib
import json
import shlex
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import TypeVar
from urllib.parse import unquote, urlparse

from .errors import MissingDependencyError

__all__ = ["EXTRAS", "install_line", "require", "requires"]

#: Top-level module -> (extra of pyproject.toml that installs it, distribution name).
EXTRAS: dict[str, tuple[str, str]] = {
    "matplotlib": ("viz", "matplotlib"),
    "shapely": ("geometry", "shapely"),
    "distributed": ("dask", "distributed"),
    "dask": ("dask", "dask"),
    "toppra": ("traj", "toppra"),
    "viser": ("view", "viser"),
    "websockets": ("view", "websockets"),
    "playwright": ("view", "playwright"),
    "psutil": ("bench", "psutil"),
}

_F = TypeVar("_F", bound=Callable)


def install_line(extra: str, *, upgrade: bool = False) -> str:
    """The ``pip install`` command that adds ``extra`` to this installation.

    An editable install (``pip install -e .`` from a clone, as the README's
    quickstart does) gets ``pip install -e ".[extra]"``, with the clone's path
    in place of ``.`` when the current directory is elsewhere; any other
    installation gets ``pip install "cspace_ompl[extra]"``. ``upgrade`` adds
    ``-U`` (a package too old for the feature).
    """
    pip = "pip install -U" if upgrade else "pip install"
    where = _editable_root()
    if where is None:
        return f'{pip} "cspace_ompl[{extra}]"'
    try:
        here = Path.cwd().resolve() == where.resolve()
    except OSError:  # the current directory was removed
        here = False
    target = f".[{extra}]" if here else f"{where}[{extra}]"
    quoted = f'"{target}"' if not any(c in target for c in '"$`\\') else shlex.quote(target)
    return f"{pip} -e {quoted}"


def _editable_root() -> Path | None:
    """The project folder of an editable install of cspace_ompl, else ``None``."""
    from importlib import metadata

    try:
        text = metadata.distribution("cspace_ompl").read_text("direct_url.json")
        info = json.loads(text) if text else None
    except (metadata.PackageNotFoundError, OSError, ValueError):
        return None
    if not isinstance(info, dict) or not (info.get("dir_info") or {}).get("editable"):
        return None
    url = urlparse(str(info.get("url", "")))
    if url.scheme != "file":
        return None
    return Path(unquote(url.path))


def require(module: str, *, feature: str, extra: str | None = None) -> ModuleType:
    """Import ``module`` (e.g. ``"viser"`` or ``"playwright.sync_api"``) and return it.

    Parameters
    ----------
    module : str
        The module to import.
    feature : str
        What needs it, as the subject of "... needs 'X'": ``"the viewer"``,
        ``"--screenshot"``, ``"figures"``.
    extra : str, optional
        The extra of ``pyproject.toml`` that installs it (default: looked up in
        :data:`EXTRAS` by the top-level package).

    Raises
    ------
    MissingDependencyError
        The package is not installed (or its import fails): one line whose fix
        is the ``pip install`` line of the extra.
    """
    top = module.partition(".")[0]
    extra_name, dist = EXTRAS.get(top, (extra, top))
    extra_name = extra or extra_name
    if extra_name is None:
        raise ValueError(f"require({module!r}): no extra is known for {top!r}")  # our bug
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        missing = exc.name
        upgrade = False
        if missing == top:
            msg = f"{feature} needs '{dist}', which is not installed"
        elif missing is not None and (missing == module or module.startswith(missing + ".")):
            upgrade = True  # the package is there, without the module: an older release
            msg = f"{feature} needs a newer '{dist}' (the installed one has no '{missing}')"
        else:  # installed, but it (or one of its own dependencies) fails to import
            reason = " ".join(f"{type(exc).__name__}: {exc}".split())
            msg = f"{feature} needs '{dist}', which is installed but cannot be imported ({reason})"
        raise MissingDependencyError(msg, hint=install_line(extra_name, upgrade=upgrade)) from None


def requires(module: str, *, feature: str, extra: str | None = None) -> Callable[[_F], _F]:
    """Decorator: call :func:`require` before the function runs (for figure makers).

    The function's own imports of ``module`` then never meet a missing package.
    """

    def wrap(fn: _F) -> _F:
        @functools.wraps(fn)
        def inner(*args, **kwargs):
            require(module, feature=feature, extra=extra)
            return fn(*args, **kwargs)

        return inner  # type: ignore[return-value]

    return wrap
