"""Planning groups: a subset of a robot's joints, the rest held at given values."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .._checks import check_array, check_instance, check_mapping, check_sequence, check_str
from .._quirks import warn_quirk
from ..errors import InputError, ModelError
from ..spaces._spec import Spec
from ._model import RobotModel

__all__ = ["BOUNDS_MARGIN", "JointGroup", "fix_start_bounds"]

#: Values this far outside a bounded joint's limits are clamped, with a warning (the
#: default margin of MoveIt's FixStartStateBounds adapter, radians or metres).
BOUNDS_MARGIN = 0.05


def _clamp_within_margin(comp, v: np.ndarray, file, element: str) -> np.ndarray:
    """``v`` clamped into an interval's limits when it is at most BOUNDS_MARGIN outside."""
    if comp.scalar_limits is None:
        return v
    lower, upper = comp.scalar_limits
    x = float(v[0])
    if lower - BOUNDS_MARGIN <= x < lower or upper < x <= upper + BOUNDS_MARGIN:
        c = min(max(x, lower), upper)
        warn_quirk(
            f"joint '{comp.name}' at {x:g} is outside its limits [{lower:g}, "
            f"{upper:g}] by at most {BOUNDS_MARGIN:g}; clamped to {c:g} (as MoveIt's "
            "FixStartStateBounds does)",
            file=file,
            element=element,
        )
        return np.array([c])
    return v


def fix_start_bounds(spec: Spec, q, file, element: str) -> np.ndarray:
    """A group configuration with joints at most BOUNDS_MARGIN outside clamped in."""
    q = np.array(q, dtype=float)
    for comp, sl in zip(spec.components, spec.slices):
        q[sl] = _clamp_within_margin(comp, q[sl], file, element)
    return q


def _configs(q, d: int, name: str) -> np.ndarray:
    """``q`` as (d,) or (N, d) floats; an array of that kind is taken as is (the hot path)."""
    if type(q) is np.ndarray and q.dtype == np.float64 and q.ndim in (1, 2) and q.shape[-1] == d:
        return q
    arr = check_array(q, name, ndim=(1, 2), finite=False)
    if arr.shape[-1] != d:
        raise InputError(
            f"{name} has shape {arr.shape}, expected ({d},) or (N, {d})",
            hint=f"give {d} values per configuration",
        )
    return arr


class JointGroup:
    """The joints a planner moves, and where the others are held.

    Parameters
    ----------
    model : RobotModel
    joints : sequence of str, optional
        Independent joints to plan for (default: all of them). They are kept in
        the robot's joint order, whatever order they are given in.
    fixed : mapping, optional
        Values of joints outside the group (a float, or a list for planar and
        floating joints). Unlisted joints sit at :meth:`RobotModel.default_config`.

    Attributes
    ----------
    spec : Spec
        The group's configuration space; its columns are the planning layout.
    """

    def __init__(
        self,
        model: RobotModel,
        joints: Sequence[str] | None = None,
        fixed: Mapping[str, float | Sequence[float]] | None = None,
    ) -> None:
        check_instance(model, RobotModel, "model")
        if joints is not None:
            for n in check_sequence(joints, "joints", what="joint names"):
                check_str(n, "a joint name")
        if fixed is not None:
            check_mapping(fixed, "fixed", what="a mapping of joint names to values")
        self.model = model
        full = model.spec
        if full is None:
            raise ModelError(
                "the robot has no movable joints",
                file=model.file,
                hint="give a robot with at least one joint that is not fixed",
            )
        names = list(model.dof_joints) if joints is None else list(joints)
        for n in names:
            if n in model.mimic_joints:
                leader = model.mimic_resolution(n)[0]
                raise ModelError(
                    f"joint '{n}' is a mimic of '{leader}' and is not a DoF",
                    file=model.file,
                    element="group",
                    hint=f"plan for '{leader}' instead",
                )
            if n not in model.dof_joints:
                known = ", ".join(model.dof_joints)
                raise ModelError(
                    f"joint '{n}' does not exist or is fixed",
                    file=model.file,
                    element="group",
                    hint=f"choose from: {known}",
                )
        if len(set(names)) != len(names):
            raise ModelError(
                "a joint is listed twice",
                file=model.file,
                element="group",
                hint="list each joint once",
            )
        if not names:
            raise ModelError(
                "the group is empty",
                file=model.file,
                element="group",
                hint="list at least one joint",
            )
        chosen = set(names)
        comps, slices = [], []
        for comp, sl in zip(full.components, full.slices):
            if comp.name in chosen:
                comps.append(comp)
                slices.append(sl)
        self.joints = [c.name for c in comps]
        self.spec = Spec(comps)
        self.index = np.concatenate([np.arange(sl.start, sl.stop) for sl in slices])
        self.base = model.default_config()
        for name, value in (fixed or {}).items():
            self.set_fixed(name, value)

    def set_fixed(self, name: str, value) -> None:
        """Hold joint ``name`` (outside the group) at ``value``."""
        check_str(name, "a fixed joint's name")
        full = self.model.spec
        comp_index = {c.name: i for i, c in enumerate(full.components)}
        if name in self.model.mimic_joints:
            return  # mimic joints follow their leader; a value given for them is ignored
        if name not in comp_index:
            raise ModelError(
                f"fixed value for unknown joint '{name}'",
                file=self.model.file,
                element="fixed",
                hint=f"choose from: {', '.join(comp_index)}",
            )
        if name in self.joints:
            raise ModelError(
                f"joint '{name}' is in the group and cannot be fixed",
                file=self.model.file,
                element="fixed",
                hint="remove it from the fixed values or from the group",
            )
        sl = full.slices[comp_index[name]]
        try:
            v = np.atleast_1d(np.asarray(value, dtype=float))
        except (TypeError, ValueError, OverflowError):  # a string, a mapping, ragged lists
            v = np.full(0, np.nan)
        if v.shape != (sl.stop - sl.start,) or not np.all(np.isfinite(v)):
            raise ModelError(
                f"fixed value {value!r} for '{name}' needs {sl.stop - sl.start} finite numbers",
                file=self.model.file,
                element="fixed",
            )
        comp = full.components[comp_index[name]]
        v = _clamp_within_margin(comp, v, self.model.file, "fixed")
        msg = comp.bounds_violation(v)
        if msg:
            raise ModelError(
                f"fixed value out of bounds: {msg}",
                file=self.model.file,
                element="fixed",
                hint=f"give a value inside the joint limits (values up to {BOUNDS_MARGIN:g} "
                "outside are clamped)",
            )
        self.base[sl] = comp.wrap(v[None])[0]

    def full_from_group(self, q) -> np.ndarray:
        """Full configurations from group configurations: (d,) → (D,), (N, d) → (N, D)."""
        Q = _configs(q, len(self.index), "group configuration")
        single = Q.ndim == 1
        Q = np.atleast_2d(Q)
        out = np.broadcast_to(self.base, (len(Q), len(self.base))).copy()
        out[:, self.index] = Q
        return out[0] if single else out

    def group_from_full(self, q_full) -> np.ndarray:
        """The group's coordinates of full configurations."""
        Q = _configs(q_full, len(self.base), "full configuration")
        return Q[..., self.index]
