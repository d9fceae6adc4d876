"""One configuration coordinate on a viser slider: angles in degrees, wrapped or limited.

Every page of :mod:`cspace_ompl.webview` that lets the user turn a joint
uses this slider, so they all behave alike:

* an angle is shown in **degrees** with a step of 1°: one arrow-key press on
  the focused slider moves it by 1° (a configuration coordinate in radians
  on a slider of step 0.001 moved 0.001 rad, 0.06°, per press);
* a **wrapped** coordinate (a continuous joint, a yaw, the arm explorer's
  angles) covers one turn, and its two ends are the same configuration:
  arriving at one end puts the thumb on the other, so the arrow keys and the
  mouse keep turning it round, and a typed value of any size is taken
  modulo 360°;
* a **limited** coordinate (a revolute or prismatic joint with limits, a
  base translation inside its bounds) stops at its limits: a typed value
  beyond them is clamped, and the thumb shows the clamped value.

Updates the page makes itself (``event.client is None``: viser calls the
callbacks of a server-side assignment synchronously) are not fed back.
"""

from __future__ import annotations

import math
from collections.abc import Callable

__all__ = ["DEG", "ConfigSlider"]

#: Degrees per radian.
DEG = 180.0 / math.pi


class ConfigSlider:
    """A viser slider for one configuration coordinate.

    Parameters
    ----------
    gui : viser GuiApi
    label : str
        Our own text (a joint name from a file must be escaped by the caller
        before it gets here: viser shows labels as text, not markdown).
    lo, hi : float
        The coordinate's range in display units (degrees or metres): one
        turn for a wrapped one, the limits of a limited one. The track of a
        limited slider runs from ``lo`` and ``hi`` rounded out to whole
        steps (so its thumb sits on whole degrees), and a value past a limit
        is clamped to it.
    value : float
        The coordinate's value in configuration units (radians or metres).
    on_change : callable
        ``on_change(value)`` with the user's new value in configuration units
        (wrapped or clamped), called from viser's thread pool.
    scale : float
        Display units per configuration unit: :data:`DEG` for an angle, 1 for
        a length.
    step : float
        The slider's step in display units (1° for angles).
    wraps : bool
        True for a wrapped coordinate (``hi - lo`` is one turn), False for a
        limited one.
    order : float, optional
        viser's order of the control in the panel.
    """

    def __init__(
        self,
        gui,
        label: str,
        lo: float,
        hi: float,
        value: float,
        on_change: Callable[[float], None],
        *,
        scale: float = DEG,
        step: float = 1.0,
        wraps: bool = False,
        order: float | None = None,
    ) -> None:
        self.lo, self.hi = float(lo), float(hi)
        self.scale = float(scale)
        self.step = float(step)
        self.wraps = bool(wraps)
        self._on_change = on_change
        self._last = self.display(value)
        track = (self.lo, self.hi)
        if not self.wraps:
            track = (
                math.floor(self.lo / self.step + 1e-9) * self.step,
                math.ceil(self.hi / self.step - 1e-9) * self.step,
            )
        self.handle = gui.add_slider(
            label,
            min=track[0],
            max=track[1],
            step=self.step,
            initial_value=float(self._last),
            order=order,
        )
        self.handle.on_update(self._on_update)

    # -- conversions ---------------------------------------------------------------
    def display(self, value: float) -> float:
        """The thumb position of configuration value ``value``, rounded to a whole step.

        Wrapped: ``lo + ((value·scale − lo) mod (hi − lo))``, in ``[lo, hi)``;
        limited: ``value·scale`` clamped to ``[lo, hi]``. Rounding to whole
        steps keeps every arrow-key press exactly one step long.
        """
        v = float(value) * self.scale
        if self.wraps:
            v = self.lo + math.fmod(v - self.lo, self.hi - self.lo)
            if v < self.lo:
                v += self.hi - self.lo
        v = round(v / self.step) * self.step
        if self.wraps and v >= self.hi:
            v -= self.hi - self.lo
        return min(max(v, self.lo), self.hi)

    def accept(self, shown: float) -> tuple[float, float]:
        """A value the user put on the slider -> (configuration value, thumb position).

        Wrapped: the value modulo one turn; arriving at ``hi`` from below puts
        the thumb at ``lo``, arriving at ``lo`` from above puts it at ``hi``
        (the same configuration), so the next press keeps turning. Limited:
        clamped to ``[lo, hi]``.
        """
        v = float(shown)
        if not math.isfinite(v):
            v = self._last
        if not self.wraps:
            v = min(max(v, self.lo), self.hi)
            return v / self.scale, v
        span = self.hi - self.lo
        thumb = v
        if not self.lo <= v <= self.hi:  # typed: take it modulo one turn
            thumb = self.lo + (v - self.lo) % span
        elif v >= self.hi and self._last < self.hi:
            thumb = self.lo
        elif v <= self.lo and self._last > self.lo:
            thumb = self.hi
        wrapped = self.lo + (thumb - self.lo) % span
        return wrapped / self.scale, thumb

    # -- events --------------------------------------------------------------------
    def _on_update(self, event) -> None:
        if getattr(event, "client", None) is None:
            return  # the page's own assignment (set_value), not the user
        self.user_set(float(self.handle.value))

    def user_set(self, shown: float) -> float:
        """Take ``shown`` as if the user had put it on the slider; returns the config value.

        The browser's path into the slider (also used by tests without a
        browser): wrap or clamp, move the thumb if that changed the value,
        and call ``on_change``.
        """
        value, thumb = self.accept(shown)
        self._last = thumb
        if thumb != float(self.handle.value):
            self.handle.value = float(thumb)
        self._on_change(value)
        return value

    def set_value(self, value: float) -> None:
        """Show configuration value ``value`` (the page moved it; no callback)."""
        shown = self.display(value)
        self._last = shown
        if abs(float(self.handle.value) - shown) > 1e-9:
            self.handle.value = float(shown)

    @property
    def value(self) -> float:
        """The thumb's value in configuration units (radians or metres)."""
        return float(self.handle.value) / self.scale
