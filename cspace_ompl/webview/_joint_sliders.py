"""The viewer's joint sliders: one per coordinate of the group, in degrees or metres.

Built from the group's :class:`~cspace_ompl.spaces.Spec`, component by
component, so each slider has the topology of its coordinate
(:mod:`._config_slider`):

* a continuous joint, an SE(2) yaw: wrapped, −180°..180°, 1° per key press;
* a revolute joint with limits: its limits in degrees, where it stops;
* a prismatic joint, a base translation: its limits (the workspace for a
  base) in metres, where it stops;
* a rotation (the quaternion of an SE(3) or SO(3) factor): roll, pitch and
  yaw sliders, URDF convention ``R = Rz(y) Ry(p) Rx(r)``; roll and yaw wrap,
  pitch stops at ±90°.

Moving a slider puts the robot at the configuration the sliders describe,
off the timeline; moving the timeline moves the sliders to its state.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._config_slider import DEG, ConfigSlider

__all__ = ["JointSliders", "slider_axes"]


@dataclass(frozen=True)
class SliderAxis:
    """What one slider shows.

    Attributes
    ----------
    label : str
        Column name and unit, e.g. ``"joint1 (°)"``, ``"base.x (m)"``.
    column : int
        The group column it sets; for a rotation slider, the first column of
        its quaternion.
    lo, hi : float
        Range in display units.
    scale : float
        Display units per configuration unit (:data:`DEG` or 1).
    step : float
    wraps : bool
    euler : int or None
        0, 1, 2 (roll, pitch, yaw) for a rotation slider, else None.
    """

    label: str
    column: int
    lo: float
    hi: float
    scale: float
    step: float
    wraps: bool
    euler: int | None = None


def _length_step(lo: float, hi: float) -> float:
    """About 1/200 of the range, rounded down to 1, 2 or 5 × 10^k (at least 1e-4 m)."""
    raw = max((hi - lo) / 200.0, 1e-4)
    mag = 10.0 ** math.floor(math.log10(raw))
    return max(m * mag for m in (1.0, 2.0, 5.0) if m * mag <= raw)


def slider_axes(spec, joint_types: dict[str, str], q) -> list[SliderAxis]:
    """The sliders of ``spec``'s columns, in column order (rotations as roll, pitch, yaw).

    Parameters
    ----------
    spec : Spec
        The group's configuration space.
    joint_types : dict
        URDF joint type per joint name (``RobotModel.joint_by_name``): a
        one-coordinate component of a ``revolute`` joint is an angle, of a
        ``prismatic`` joint a length.
    q : array-like, shape (d,)
        A configuration, for the range of an unbounded translation (its
        value ± 2 m).
    """
    from ..robot import JointType

    q = np.asarray(q, dtype=float)
    axes: list[SliderAxis] = []
    for comp, sl in zip(spec.components, spec.slices):
        lo, hi = comp.coordinate_bounds()
        quat = range(comp.n_coords)[comp.quaternion_slice] if comp.quaternion_slice else range(0)
        for j, name in enumerate(comp.columns):
            col = sl.start + j
            if j in quat:
                continue
            if comp.wrapped_mask[j]:
                axes.append(SliderAxis(f"{name} (°)", col, -180.0, 180.0, DEG, 1.0, True))
            elif comp.n_coords == 1 and joint_types.get(comp.name) == JointType.REVOLUTE:
                axes.append(
                    SliderAxis(f"{name} (°)", col, lo[j] * DEG, hi[j] * DEG, DEG, 1.0, False)
                )
            else:
                a, b = float(lo[j]), float(hi[j])
                if not (math.isfinite(a) and math.isfinite(b)):
                    a, b = q[col] - 2.0, q[col] + 2.0
                axes.append(SliderAxis(f"{name} (m)", col, a, b, 1.0, _length_step(a, b), False))
        if len(quat):
            first = sl.start + quat[0]
            for e, (part, lim, wraps) in enumerate(
                (("roll", 180.0, True), ("pitch", 90.0, False), ("yaw", 180.0, True))
            ):
                axes.append(
                    SliderAxis(f"{comp.name} {part} (°)", first, -lim, lim, DEG, 1.0, wraps, e)
                )
    return axes


class JointSliders:
    """A folder of :class:`ConfigSlider` s, one per :func:`slider_axes` axis.

    Parameters
    ----------
    gui : viser GuiApi
    spec : Spec
    joint_types : dict
        See :func:`slider_axes`.
    q : array-like, shape (d,)
        The configuration shown at first.
    on_change : callable
        ``on_change(q)`` with the configuration the sliders describe, after a
        user moved one (wrapped angles in ``[-π, π)``, limits respected).
    order : float, optional
        viser's order of the folder in the panel.

    Attributes
    ----------
    axes : list of SliderAxis
    sliders : list of ConfigSlider
    q : ndarray, shape (d,)
        The configuration the sliders describe.
    """

    def __init__(
        self,
        gui,
        spec,
        joint_types: dict[str, str],
        q,
        on_change: Callable[[np.ndarray], None],
        *,
        order: float | None = None,
    ) -> None:
        from ..topology import euler_from_quaternion

        self.spec = spec
        self.q = np.asarray(q, dtype=float).copy()
        self._on_change = on_change
        self.axes = slider_axes(spec, joint_types, self.q)
        self.sliders: list[ConfigSlider] = []
        with gui.add_folder("joints (° and m)", order=order):
            for k, ax in enumerate(self.axes):
                value = (
                    self.q[ax.column]
                    if ax.euler is None
                    else euler_from_quaternion(self.q[ax.column : ax.column + 4])[ax.euler]
                )
                self.sliders.append(
                    ConfigSlider(
                        gui,
                        ax.label,
                        ax.lo,
                        ax.hi,
                        float(value),
                        lambda v, k=k: self._moved(k, v),
                        scale=ax.scale,
                        step=ax.step,
                        wraps=ax.wraps,
                    )
                )

    def _moved(self, k: int, value: float) -> None:
        from ..topology import euler_from_quaternion, quaternion_from_euler

        ax = self.axes[k]
        q = self.q.copy()
        if ax.euler is None:
            q[ax.column] = value
        else:
            sl = slice(ax.column, ax.column + 4)
            rpy = euler_from_quaternion(q[sl])
            rpy[ax.euler] = value
            q[sl] = quaternion_from_euler(rpy)
        self.q = np.asarray(self.spec.wrap(q), dtype=float)
        self._on_change(self.q.copy())

    def set_config(self, q) -> None:
        """Move every slider to configuration ``q`` (the timeline moved)."""
        from ..topology import euler_from_quaternion

        self.q = np.asarray(q, dtype=float).copy()
        rpy = {}
        for ax, s in zip(self.axes, self.sliders):
            if ax.euler is None:
                s.set_value(float(self.q[ax.column]))
                continue
            if ax.column not in rpy:
                rpy[ax.column] = euler_from_quaternion(self.q[ax.column : ax.column + 4])
            s.set_value(float(rpy[ax.column][ax.euler]))
