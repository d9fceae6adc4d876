"""Arrow keys on a focused slider move the slider, and not the camera too.

viser's camera controls listen for the arrow keys on the whole document and
skip them only when the key goes to an ``<input>``, ``<textarea>`` or
``<select>``. A slider's thumb is a ``<div role="slider">``, so one press on
a focused joint slider turned the joint by its step *and* rotated the 3-D
view: in the explorers, seen from above, the drawing tipped over after a few
presses, and the next drag on it missed (seen in the browser test).

The fix is a listener on ``document.body`` that stops the propagation of an
arrow, Home, End, PageUp or PageDown key whose target is a ``role="slider"``
element: the slider (React handles the key on its root element, below
``body``) still gets it, the camera's listener (on ``document``, above) does
not. viser offers no hook for page script, so the listener is installed by
the ``onerror`` of an image that cannot load, in an HTML element of the
panel (viser sets that HTML as ``innerHTML``), which then removes itself.
The text is ours and fixed; nothing from a file goes into it.
"""

from __future__ import annotations

__all__ = ["SLIDER_KEYS_HTML", "keep_keys_on_sliders"]

_SCRIPT = (
    "if(!window.__cspaceSliderKeys){window.__cspaceSliderKeys=1;"
    "document.body.addEventListener('keydown',function(e){var t=e.target;"
    "if(t&&t.getAttribute&&t.getAttribute('role')==='slider'&&"
    "/^(Arrow|Page)|^(Home|End)$/.test(e.key)){e.stopPropagation();}});}"
    "this.remove();"
)

#: The panel element that installs the listener (an image that cannot load).
SLIDER_KEYS_HTML = f'<img src="data:," alt="" style="display:none" onerror="{_SCRIPT}">'


def keep_keys_on_sliders(gui) -> None:
    """Install the listener in every page this viser ``gui`` serves (see the module)."""
    gui.add_html(SLIDER_KEYS_HTML)
