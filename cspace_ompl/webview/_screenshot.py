"""Static export: render a served page in headless Chromium and write a PNG."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ._browser import VIEWPORT, browser_page, find_chromium, wait_for_scene

__all__ = ["check_png_target", "screenshot"]


def check_png_target(out: str) -> Path:
    """The output path of ``--screenshot``, checked before any work is done."""
    import os

    p = Path(out)
    if p.suffix.lower() != ".png":
        raise InputError(f"--screenshot {out}: the file must end in .png", hint="e.g. view.png")
    if p.is_dir():  # a folder called x.png: found now, not after the whole render
        raise InputError(
            f"--screenshot {out}: is a folder", hint=f"give a file name, e.g. {p / 'view.png'}"
        )
    if p.exists() and not p.is_file():
        raise InputError(f"--screenshot {out}: exists and is not a regular file")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"--screenshot {out}: folder {parent} does not exist", hint="create it")
    if not os.access(parent, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise InputError(f"--screenshot {out}: not writable", hint="choose another path")
    from .._optional import require

    require("playwright.sync_api", feature="--screenshot")  # reported before the server starts,
    find_chromium()  # and so is a missing browser
    return p


def screenshot(url: str, out: str | Path, viewport: tuple[int, int] = VIEWPORT) -> Path:
    """Load ``url`` in headless Chromium at ``viewport``, wait for the scene, write ``out``.

    viser's "Software WebGL rendering" notice is closed first. Returns the
    path written.
    """
    out = Path(out)
    with browser_page(url, viewport) as page:
        wait_for_scene(page)
        png = page.screenshot()
    try:
        out.write_bytes(png)
    except OSError as exc:  # checked up front; this is a race or a full disk
        raise InputError(f"--screenshot {out}: cannot write it: {exc.strerror or exc}") from None
    return out
