"""Static export: render a served page in headless Chromium and write a PNG."""

from __future__ import annotations

from pathlib import Path

from ..errors import CliError
from ._browser import VIEWPORT, browser_page, find_chromium, wait_for_scene

__all__ = ["check_png_target", "screenshot"]


def check_png_target(out: str) -> Path:
    """The output path of ``--screenshot``, checked before any work is done."""
    p = Path(out)
    if p.suffix.lower() != ".png":
        raise CliError(f"--screenshot {out}: the file must end in .png", hint="e.g. view.png")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise CliError(f"--screenshot {out}: folder {parent} does not exist", hint="create it")
    find_chromium()  # a missing browser is reported before the server starts
    return p


def screenshot(url: str, out: str | Path, viewport: tuple[int, int] = VIEWPORT) -> Path:
    """Load ``url`` in headless Chromium at ``viewport``, wait for the scene, write ``out``.

    viser's "Software WebGL rendering" notice is closed first. Returns the
    path written.
    """
    out = Path(out)
    with browser_page(url, viewport) as page:
        wait_for_scene(page)
        page.screenshot(path=str(out))
    return out
