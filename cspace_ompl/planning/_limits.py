"""Joint velocity and acceleration limits for time parameterisation.

Where limits come from, in increasing priority (a later source overrides an
earlier one, joint by joint):

1. the URDF's ``<limit velocity="...">`` of revolute, continuous and prismatic
   joints (URDFs carry no acceleration limits);
2. ``Limits`` given by the caller, merged in order: a MoveIt
   ``joint_limits.yaml`` (:func:`read_joint_limits`), a scene's
   ``planner.trajectory`` block (:func:`limits_from_block`), command-line
   ``--max-acceleration NAME=VALUE`` pairs (:func:`limits_from_pairs`).

Then the velocity and acceleration scaling factors (MoveIt's
``max_velocity_scaling_factor`` and ``max_acceleration_scaling_factor``, 0
meaning 1) multiply them. A coordinate left without a velocity or an
acceleration limit is an error naming the joint and the ways to give one.

Names
-----
Limits are looked up per *timing coordinate* (see
:func:`cspace_ompl.planning._timing.timing_names`): a joint's name for
one-coordinate joints; ``NAME.x``, ``NAME.y``, ``NAME.yaw`` for a planar (SE(2))
joint; ``NAME.x``, ``NAME.y``, ``NAME.z`` and ``NAME.rot`` (each component of
the body angular velocity) for a floating (SE(3)) joint. MoveIt's spellings
``NAME/x``, ``NAME/theta``, ``NAME/trans_x`` and ``NAME/rot_x`` are accepted,
and a bare joint name sets every coordinate of that joint.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import TrajectoryError

__all__ = [
    "Limits",
    "as_limits",
    "limits_from_block",
    "limits_from_pairs",
    "read_joint_limits",
    "resolve_limits",
    "scaling_factors",
]

#: Keys of one joint's entry in MoveIt's joint_limits.yaml.
JOINT_LIMIT_KEYS = (
    "has_velocity_limits",
    "max_velocity",
    "has_acceleration_limits",
    "max_acceleration",
    "has_deceleration_limits",
    "max_deceleration",
    "has_jerk_limits",
    "max_jerk",
    "has_effort_limits",
    "max_effort",
    "has_position_limits",
    "min_position",
    "max_position",
    "angle_wraparound",
)
#: Top-level keys of MoveIt's joint_limits.yaml.
FILE_KEYS = (
    "joint_limits",
    "default_velocity_scaling_factor",
    "default_acceleration_scaling_factor",
    "cartesian_limits",
)
#: Keys of a scene's ``planner.trajectory`` block.
BLOCK_KEYS = ("max_velocity", "max_acceleration")

_ALIASES = {
    "theta": "yaw",
    "trans_x": "x",
    "trans_y": "y",
    "trans_z": "z",
    "rot_x": "rot",
    "rot_y": "rot",
    "rot_z": "rot",
    "wx": "rot",
    "wy": "rot",
    "wz": "rot",
}


@dataclass
class Limits:
    """Per-name velocity and acceleration limits (rad/s, m/s; rad/s², m/s²).

    Attributes
    ----------
    velocity, acceleration : dict of str to float
        Keys are joint names or coordinate names (see the module docstring).
    source : str
        Where they came from, for error messages.
    strict : bool
        Refuse names that are neither a joint of the robot nor a timing coordinate
        (command-line pairs and a scene's own block: a typo would be ignored
        silently). A MoveIt ``joint_limits.yaml`` is not strict: it may list joints
        of other robots' groups.
    """

    velocity: dict[str, float] = field(default_factory=dict)
    acceleration: dict[str, float] = field(default_factory=dict)
    source: str = ""
    strict: bool = False

    def merged(self, other: Limits) -> Limits:
        """These limits overridden name by name by ``other``'s."""
        return Limits(
            {**self.velocity, **other.velocity},
            {**self.acceleration, **other.acceleration},
            ", ".join(s for s in (self.source, other.source) if s),
        )


#: Velocity and acceleration limits accepted (rad/s, m/s; rad/s², m/s²), and the
#: smallest scaling factor. TOPP-RA squares path speeds: limits of 1e-300 overflow
#: it, and a motion slower than 1e-6 rad/s is no motion. Together they keep every
#: limit it sees at 1e-12 or more; the sample cap (max_trajectory_samples) then
#: refuses what is too slow to sample.
LIMIT_RANGE = (1e-6, 1e6)
SCALING_MIN = 1e-6


def _positive(value, what: str, file, element: str | None) -> float:
    """A limit value: a number in :data:`LIMIT_RANGE`, else a TrajectoryError naming it."""
    if isinstance(value, str):  # YAML 1.1 reads 1e-3 as a string
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TrajectoryError(
            f"{what} must be a number, got {value!r}",
            file=file,
            element=element,
            hint="write a positive number, e.g. 2.0",
        )
    x = float(value)
    if not (math.isfinite(x) and x > 0):
        raise TrajectoryError(
            f"{what} {x} must be a finite number > 0",
            file=file,
            element=element,
            hint="write a positive number, e.g. 2.0",
        )
    lo, hi = LIMIT_RANGE
    if not lo <= x <= hi:
        raise TrajectoryError(
            f"{what} {x:g} is outside [{lo:g}, {hi:g}]",
            file=file,
            element=element,
            hint=f"give a limit between {lo:g} and {hi:g}, e.g. 2.0",
        )
    return x


def _mapping(value, file, element: str, hint: str) -> Mapping:
    if not isinstance(value, Mapping):
        raise TrajectoryError(
            f"expected a mapping, got {type(value).__name__}", file=file, element=element, hint=hint
        )
    return value


def limits_from_joint_entries(entries: Mapping, file=None, element: str = "joint_limits") -> Limits:
    """Limits from ``{NAME: {has_velocity_limits, max_velocity, ...}}`` (MoveIt's form)."""
    out = Limits(source=os.fspath(file) if file is not None else "joint_limits")
    entries = _mapping(entries, file, element, "write joint_limits: {NAME: {max_velocity: ...}}")
    for name, entry in entries.items():
        where = f"{element}.{name}"
        entry = _mapping(entry, file, where, "write {max_velocity: V, max_acceleration: A}")
        unknown = [k for k in entry if k not in JOINT_LIMIT_KEYS]
        if unknown:
            raise TrajectoryError(
                f"unknown key '{unknown[0]}'",
                file=file,
                element=where,
                hint=f"known keys: {', '.join(JOINT_LIMIT_KEYS)}",
            )
        for kind, table in (("velocity", out.velocity), ("acceleration", out.acceleration)):
            key = f"max_{kind}"
            if key in entry and entry.get(f"has_{kind}_limits", True) is not False:
                table[str(name)] = _positive(entry[key], key, file, f"{where}.{key}")
    return out


def read_joint_limits(path: str | os.PathLike[str]) -> tuple[Limits, tuple[float, float]]:
    """Read a MoveIt ``joint_limits.yaml``.

    Returns
    -------
    limits : Limits
    default_scaling : (float, float)
        ``default_velocity_scaling_factor`` and
        ``default_acceleration_scaling_factor`` (1.0 when absent). They are
        reported, not applied: MoveIt applies them only to requests that give
        no factor, and our requests always give one.

    Raises
    ------
    TrajectoryError, SceneError
        An unreadable file, an unknown key, a limit that is not a positive number.
    """
    from .._checks import check_path
    from .._readers import read_yaml_file
    from ..errors import SceneError

    check_path(path, "path")
    data = read_yaml_file(path, "joint limits", SceneError)
    if data is None:
        data = {}
    data = _mapping(data, path, "", "write joint_limits: {NAME: {max_velocity: ...}}")
    unknown = [k for k in data if k not in FILE_KEYS]
    if unknown:
        raise TrajectoryError(
            f"unknown key '{unknown[0]}'",
            file=path,
            element="",
            hint=f"known top-level keys: {', '.join(FILE_KEYS)}",
        )
    limits = limits_from_joint_entries(data.get("joint_limits") or {}, path)
    scale = tuple(
        _positive(data[k], k, path, k) if k in data else 1.0
        for k in ("default_velocity_scaling_factor", "default_acceleration_scaling_factor")
    )
    return limits, (float(scale[0]), float(scale[1]))


def limits_from_block(block, file=None, element: str = "planner.trajectory") -> Limits:
    """Limits from a scene's ``planner.trajectory: {max_velocity: {NAME: V},
    max_acceleration: {NAME: A}}`` block."""
    block = _mapping(block, file, element, "write trajectory: {max_acceleration: {NAME: A}}")
    unknown = [k for k in block if k not in BLOCK_KEYS]
    if unknown:
        raise TrajectoryError(
            f"unknown key '{unknown[0]}'",
            file=file,
            element=element,
            hint=f"known keys: {', '.join(BLOCK_KEYS)}",
        )
    out = Limits(source=os.fspath(file) if file is not None else element, strict=True)
    for key, table in (("max_velocity", out.velocity), ("max_acceleration", out.acceleration)):
        where = f"{element}.{key}"
        for name, v in _mapping(block.get(key, {}), file, where, "write {NAME: VALUE}").items():
            table[str(name)] = _positive(v, key, file, f"{where}.{name}")
    return out


def limits_from_pairs(pairs: Iterable[str], kind: str = "acceleration") -> Limits:
    """Limits from command-line ``NAME=VALUE`` strings (``kind`` is velocity or acceleration).

    They are ``strict``: a name that is no joint or coordinate is refused."""
    out = Limits(source=f"--max-{kind}", strict=True)
    table = out.velocity if kind == "velocity" else out.acceleration
    for p in pairs:
        name, sep, value = p.partition("=")
        if not sep or not name:
            raise TrajectoryError(
                f"--max-{kind} {p!r} is not NAME=VALUE", hint=f"write e.g. --max-{kind} joint1=3.0"
            )
        table[name.strip()] = _positive(value.strip(), f"--max-{kind} {name}", None, None)
    return out


def scaling_factors(scaling, what: str | None = None) -> tuple[float, float]:
    """``(velocity, acceleration)`` factors from a float, a pair or None; 0 means 1.

    Each must lie in [0, 1], as in MoveIt, and be 0 or at least :data:`SCALING_MIN`.
    ``what`` names the source in errors (``"--scaling"``).
    """
    if scaling is None:
        return 1.0, 1.0
    pair = (scaling, scaling) if np.ndim(scaling) == 0 else tuple(scaling)
    if len(pair) != 2:
        raise TrajectoryError(
            f"scaling {scaling!r} must be a number or (velocity, acceleration)",
            element=what,
            hint="pass e.g. scaling=0.5 or scaling=(1.0, 0.5)",
        )
    out = []
    for name, f in zip(("velocity", "acceleration"), pair):
        f = float(f)
        if not (math.isfinite(f) and 0.0 <= f <= 1.0) or 0.0 < f < SCALING_MIN:
            raise TrajectoryError(
                f"{name} scaling factor {f:g} is outside [{SCALING_MIN:g}, 1] (or 0)",
                element=what,
                hint="give a factor in (0, 1]; 0 means 1, as in MoveIt",
            )
        out.append(1.0 if f == 0.0 else f)
    return out[0], out[1]


def _candidates(coord: str, joint: str) -> list[str]:
    """Names that may hold the limit of ``coord`` (a timing coordinate of ``joint``)."""
    names = [coord]
    if coord != joint:
        sub = coord[len(joint) + 1 :]
        alias = "rot" if sub in ("wx", "wy", "wz") else sub
        names += [f"{joint}.{alias}", joint]
    return names


def _normalise(name: str, joints: Sequence[str]) -> str:
    """MoveIt spellings: ``NAME/theta`` → ``NAME.yaw``, ``NAME/trans_x`` → ``NAME.x``,
    ``NAME/rot_x`` → ``NAME.rot``."""
    for j in joints:
        for sep in ("/", "."):
            if name.startswith(j + sep) and len(name) > len(j) + 1:
                sub = name[len(j) + 1 :]
                return f"{j}.{_ALIASES.get(sub, sub)}"
    return name


def _check_names(lim: Limits, known: set, choices: Sequence[str]) -> None:
    """Refuse a name of strict limits that no joint or coordinate has (did you mean?)."""
    import difflib

    for kind, table in (("velocity", lim.velocity), ("acceleration", lim.acceleration)):
        for name in table:
            if name in known:
                continue
            close = difflib.get_close_matches(name, choices, n=1)
            raise TrajectoryError(
                f"{kind} limit for {name!r}, which is not a joint or coordinate of the robot",
                element=lim.source or None,
                hint=(f"did you mean {close[0]!r}? " if close else "")
                + f"joints: {', '.join(choices)}",
            )


def resolve_limits(
    coords: Sequence[tuple[str, str]],
    model=None,
    limits: Iterable[Limits] = (),
    scaling=None,
) -> tuple[np.ndarray, np.ndarray]:
    """The velocity and acceleration limit of every timing coordinate.

    Parameters
    ----------
    coords : sequence of (coordinate name, joint name)
        The timing coordinates, in order.
    model : RobotModel, optional
        Supplies the URDF velocity limits.
    limits : iterable of Limits
        Merged in order over the URDF's.
    scaling : float or (float, float), optional
        Velocity and acceleration scaling factors (0 means 1).

    Returns
    -------
    vmax, amax : ndarray, shape (m,)

    Raises
    ------
    TrajectoryError
        A coordinate without a velocity or an acceleration limit, naming all of them;
        a name of ``strict`` limits that is no joint or coordinate (with a did-you-mean).
    """
    from ..robot import JointType

    joints = sorted({j for _, j in coords}, key=len, reverse=True)
    known = {n for coord, joint in coords for n in _candidates(coord, joint)}
    choices = list(dict.fromkeys([j for _, j in coords] + [c for c, _ in coords]))
    merged = Limits()
    if model is not None:
        known |= {j.name for j in model.joints}  # joints outside the group: not used
        lo, hi = LIMIT_RANGE
        for j in model.joints:
            if j.velocity is not None and j.type in JointType.ONE_DOF:
                if lo <= j.velocity <= hi:  # else as if absent: a limit must be given
                    merged.velocity[j.name] = float(j.velocity)
        merged.source = f"{model.file} (<limit velocity>)"
    for lim in limits:
        lim = Limits(
            {_normalise(k, joints): v for k, v in lim.velocity.items()},
            {_normalise(k, joints): v for k, v in lim.acceleration.items()},
            lim.source,
            lim.strict,
        )
        if lim.strict:
            _check_names(lim, known, choices)
        for kind, table in (("velocity", lim.velocity), ("acceleration", lim.acceleration)):
            for name, v in table.items():  # Limits built in Python were not checked yet
                table[name] = _positive(v, f"{kind} limit of {name!r}", None, lim.source or None)
        merged = merged.merged(lim)
    vs, acc_s = scaling_factors(scaling)
    vmax, amax, missing = [], [], {"velocity": [], "acceleration": []}
    for coord, joint in coords:
        for kind, table, out in (
            ("velocity", merged.velocity, vmax),
            ("acceleration", merged.acceleration, amax),
        ):
            hit = next((table[n] for n in _candidates(coord, joint) if n in table), None)
            if hit is None:
                missing[kind].append(coord)
                hit = math.nan
            out.append(hit)
    for kind, names in missing.items():
        if names:
            flag = "--max-acceleration" if kind == "acceleration" else "--max-velocity"
            raise TrajectoryError(
                f"no {kind} limit for {', '.join(repr(n) for n in names)}",
                element="trajectory",
                hint=(
                    f"give one with {flag} {names[0]}=VALUE, --limits joint_limits.yaml, or "
                    f"planner.trajectory.max_{kind} in the scene"
                    + (" (or <limit velocity=...> in the URDF)" if kind == "velocity" else "")
                ),
            )
    return np.array(vmax) * vs, np.array(amax) * acc_s


def as_limits(value) -> list[Limits]:
    """A list of Limits from None, a Limits, a joint_limits.yaml path, a mapping or a list."""
    if value is None:
        return []
    if isinstance(value, Limits):
        return [value]
    if isinstance(value, (str, os.PathLike)):
        return [read_joint_limits(value)[0]]
    if isinstance(value, Mapping):
        entries = value.get("joint_limits", value)
        return [limits_from_joint_entries(entries, None, "limits")]
    if isinstance(value, Iterable):
        return [lim for item in value for lim in as_limits(item)]
    raise TrajectoryError(
        f"cannot read limits from {type(value).__name__}",
        hint="pass Limits, a joint_limits.yaml path, or {NAME: {max_acceleration: A}}",
    )


def fallback_limits(
    spec, model=None, metric: str = "wrapped", velocity: float = 1.0, acceleration: float = 2.0
) -> list[Limits]:
    """Defaults where nothing else gives a limit, for comparisons that must time every path.

    ``acceleration`` for every timing coordinate, and ``velocity`` for those whose
    joint has no URDF velocity limit (planar and floating bases always). Pass
    them first, so a scene's own limits override them.

    The timing coordinates' names do not depend on the metric, so they are taken
    from the wrapped reading even for a naive plan: whether that plan can be timed
    at all (a naive SE(3) plan cannot) is for the timing itself to say, not for
    the defaults.
    """
    from ..robot import JointType
    from ._timing import TimingMap

    coords = TimingMap(spec, "wrapped").coords
    joints = getattr(model, "joint_by_name", {})

    def urdf_velocity(j: str) -> bool:
        jd = joints.get(j)
        return jd is not None and jd.velocity is not None and jd.type not in JointType.BASE

    slow = {c: velocity for c, j in coords if not urdf_velocity(j)}
    return [Limits(slow, {c: acceleration for c, _ in coords}, "defaults")]
