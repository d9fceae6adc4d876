"""Headless Chromium through Playwright, offline: open a viser page, wait, screenshot.

Playwright's own ``playwright install`` downloads a browser; here the system
Chromium (Debian's ``chromium`` package, ``/usr/bin/chromium``) is used
through ``executable_path``. WebGL runs in software (SwiftShader), and viser
then shows a "Software WebGL rendering" notice, which is dismissed before the
screenshot. The background-networking flags keep Chromium from trying to
reach Google's hosts on a closed network.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import time
from collections.abc import Callable, Iterator
from pathlib import Path

from ..errors import InputError

__all__ = [
    "ACTION_TIMEOUT_S",
    "CHROMIUM_ARGS",
    "VIEWPORT",
    "browser_page",
    "dismiss_notices",
    "find_chromium",
    "settle",
    "wait_for_scene",
]

VIEWPORT = (1280, 800)
#: Playwright's default of 30 s per action is too short for a software-rendered
#: screenshot on a loaded machine (seen: 2 cores at load 10-15).
ACTION_TIMEOUT_S = 120.0
SOFTWARE_NOTICE_ID = "webgl-software-rendering"
CHROMIUM_ARGS = (
    "--no-sandbox",
    "--use-gl=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
    "--no-first-run",
    "--disable-default-apps",
)


def find_chromium() -> str:
    """Path of the Chromium binary: ``$CSPACE_CHROMIUM``, else chromium on the PATH.

    Raises
    ------
    InputError
        When none is found (the message says how to install it).
    """
    env = os.environ.get("CSPACE_CHROMIUM")
    if env:  # an explicit choice is used alone: a wrong path must not fall back silently
        candidates = [env]
    else:
        candidates = [shutil.which(n) for n in ("chromium", "chromium-browser")]
        candidates.append("/usr/bin/chromium")
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return c
    where = f"CSPACE_CHROMIUM={env} is not an executable file" if env else "none on the PATH"
    raise InputError(
        f"no Chromium found for --screenshot ({where})",
        hint="apt-get install chromium, or set CSPACE_CHROMIUM=/path/to/chromium",
    )


@contextlib.contextmanager
def browser_page(url: str, viewport: tuple[int, int] = VIEWPORT) -> Iterator[object]:
    """A Playwright page of headless Chromium at ``url`` (a context manager).

    Raises
    ------
    InputError
        No Chromium, no Playwright, or Chromium does not start.
    """
    exe = find_chromium()
    from .._optional import require

    api = require("playwright.sync_api", feature="--screenshot")
    PlaywrightError, PlaywrightTimeout = api.Error, api.TimeoutError
    sync_playwright = api.sync_playwright
    with sync_playwright() as p:
        try:
            browser = p.chromium.launch(executable_path=exe, args=list(CHROMIUM_ARGS))
        except PlaywrightError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise InputError(f"Chromium ({exe}) did not start: {first}") from None
        try:
            page = browser.new_page(viewport={"width": viewport[0], "height": viewport[1]})
            page.set_default_timeout(ACTION_TIMEOUT_S * 1000)
            page.goto(url)
            yield page
        except PlaywrightTimeout:
            raise InputError(
                f"Chromium did not render {url} within {ACTION_TIMEOUT_S:.0f} s",
                hint="the machine may be overloaded: retry",
            ) from None
        finally:
            browser.close()


def dismiss_notices(page, wait_s: float = 0.0) -> int:
    """Close viser's notifications (the software-rendering notice); returns how many.

    With ``wait_s > 0``, first wait that long for the software-rendering
    notice to appear (viser shows it once WebGL has started, which takes a
    few seconds on a loaded machine; with a GPU it never appears).
    """
    if wait_s > 0:
        with contextlib.suppress(Exception):
            page.wait_for_selector(f"#{SOFTWARE_NOTICE_ID}", timeout=wait_s * 1000)
    # A click from page script: the renderer may keep the main thread busy for
    # seconds, and Playwright's pointer click then times out waiting for it.
    closed = int(
        page.evaluate(
            """() => {
                const buttons = document.querySelectorAll('.mantine-Notification-closeButton');
                buttons.forEach((b) => b.click());
                return buttons.length;
            }"""
        )
    )
    with contextlib.suppress(Exception):
        page.wait_for_selector(f"#{SOFTWARE_NOTICE_ID}", state="detached", timeout=3000)
    return closed


def wait_for_scene(
    page, ready: Callable[[], bool] | None = None, settle_s: float = 1.0, timeout_s: float = 45.0
) -> None:
    """Wait until the canvas exists, ``ready()`` holds, and the picture stops changing.

    The software renderer needs a few seconds for the first frames; "stops
    changing" means two screenshots, ``settle_s`` apart, are byte-identical
    (or the timeout passes). The software-rendering notice is closed first.
    """
    page.wait_for_selector("canvas", timeout=timeout_s * 1000)
    deadline = time.monotonic() + timeout_s
    while ready is not None and not ready() and time.monotonic() < deadline:
        time.sleep(0.1)
    dismiss_notices(page, wait_s=15.0)
    settle(page, settle_s, max(deadline - time.monotonic(), 1.0))
    dismiss_notices(page)


def settle(page, settle_s: float = 1.0, timeout_s: float = 30.0) -> bytes:
    """Screenshots ``settle_s`` apart until two are byte-identical; returns the last (PNG)."""
    deadline = time.monotonic() + timeout_s
    previous = page.screenshot()
    while time.monotonic() < deadline:
        time.sleep(settle_s)
        shot = page.screenshot()
        if shot == previous:
            break
        previous = shot
    return previous
