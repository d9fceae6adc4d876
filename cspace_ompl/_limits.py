"""Resource limits on every input, with documented defaults a user can raise.

Every reader, planner and checker in cspace_ompl looks its caps up here, so
that one table (below, and the README's robustness section) says what is
refused and how to raise it. A limit is read, in order of precedence, from

1. :func:`set_limit` (the CLI's ``--limit NAME=VALUE`` flag calls it);
2. the environment variable ``CSPACE_OMPL_<NAME>`` (upper case), e.g.
   ``CSPACE_OMPL_MAX_MESH_MB=200``;
3. the default in :data:`DEFAULTS`.

===================  ==========  ==================================================
name                 default     what it bounds
===================  ==========  ==================================================
max_xml_mb           64          URDF / SRDF file size (MiB)
max_mesh_mb          64          mesh file size (MiB); the largest real mesh seen
                                 (example-robot-data) is a 28.8 MB COLLADA file
max_yaml_mb          16          scene / MoveIt YAML file size (MiB)
max_json_mb          64          ``validate --path`` JSON file size (MiB)
max_yaml_nodes       2000000     YAML nodes after alias expansion
max_alias_nodes      100000      nodes aliases may add, plus 2 per byte of the file
max_depth            64          YAML / JSON nesting depth
max_int_digits       30          digits of an integer in YAML / JSON
max_mesh_vertices    5000000     vertices of one mesh
max_mesh_faces       10000000    faces of one mesh
max_coordinate       10000       magnitude of positions / sizes / mesh vertices (m)
max_time_s           3600        planning time per query (s); larger is clamped
max_links            5000        links of one robot
max_self_pairs       1000000     self-collision candidate link pairs (n (n - 1) / 2)
max_obstacles        200000      obstacles of one scene
max_queries          100000      queries of one scene
max_check_states     5000000     states ``validate`` may check for one path
max_cloud_mb         512         point cloud / octomap file size (MiB)
max_cloud_points     5000000     points of one cloud; finest occupied cells of one
                                 octomap (pruned blocks expanded)
max_pair_samples     1000000     random samples of the self-collision pair analysis
                                 (``srdf --samples``; MoveIt's assistant: 10,000)
max_trajectory_      1000000     samples of one timed trajectory (duration / dt + 1)
samples
===================  ==========  ==================================================

Each value must be a finite number inside its range in :data:`RANGES` (counts
whole numbers); anything else is refused with one line naming the limit. The
ceilings are what the code below them supports: ``max_depth`` stops at 1,000,
libyaml's own nesting limit (raising ours past it could not help), and
``max_int_digits`` at 4,300, the digits Python converts to an int.
"""

from __future__ import annotations

import math
import os

from .errors import InputError

__all__ = ["DEFAULTS", "RANGES", "get_limit", "limit_overrides", "reset_limits", "set_limit"]

#: Default value of every limit (see the module docstring for meanings).
DEFAULTS: dict[str, float] = {
    "max_xml_mb": 64,
    "max_mesh_mb": 64,
    "max_yaml_mb": 16,
    "max_json_mb": 64,
    "max_yaml_nodes": 2_000_000,
    "max_alias_nodes": 100_000,
    "max_depth": 64,
    "max_int_digits": 30,
    "max_mesh_vertices": 5_000_000,
    "max_mesh_faces": 10_000_000,
    "max_coordinate": 1e4,
    "max_time_s": 3600.0,
    "max_links": 5_000,
    "max_self_pairs": 1_000_000,
    "max_obstacles": 200_000,
    "max_queries": 100_000,
    "max_check_states": 5_000_000,
    "max_cloud_mb": 512,
    "max_cloud_points": 5_000_000,
    "max_pair_samples": 1_000_000,
    "max_trajectory_samples": 1_000_000,
}

#: OMPL's clock (``std::chrono`` nanoseconds in a signed 64-bit count) overflows
#: near 9.2e9 s; no limit may raise the time cap past this (``RANGES``' ceiling).
OMPL_TIME_CEILING_S = 1e9
#: libyaml refuses nesting deeper than this whatever our limit says (and Python's
#: JSON parser stops near its recursion limit, also about 1,000).
LIBYAML_MAX_DEPTH = 1000
#: Python refuses to convert integers of more digits (``sys.get_int_max_str_digits``).
PYTHON_INT_DIGITS = 4300
_MIB_RANGE = (1e-3, 1e6)  # a kilobyte to a tebibyte
_COUNT_RANGE = (1, 1e12)

#: ``(lowest, highest)`` value of every limit: what the code beneath it supports.
RANGES: dict[str, tuple[float, float]] = {
    "max_xml_mb": _MIB_RANGE,
    "max_mesh_mb": _MIB_RANGE,
    "max_yaml_mb": _MIB_RANGE,
    "max_json_mb": _MIB_RANGE,
    "max_yaml_nodes": _COUNT_RANGE,
    "max_alias_nodes": _COUNT_RANGE,
    "max_depth": (1, LIBYAML_MAX_DEPTH),
    "max_int_digits": (1, PYTHON_INT_DIGITS),
    "max_mesh_vertices": _COUNT_RANGE,
    "max_mesh_faces": _COUNT_RANGE,
    "max_coordinate": (1e-3, 1e9),
    "max_time_s": (1e-3, OMPL_TIME_CEILING_S),
    "max_links": (1, 1e7),
    "max_self_pairs": _COUNT_RANGE,
    "max_obstacles": (1, 1e9),
    "max_queries": (1, 1e9),
    "max_check_states": _COUNT_RANGE,
    "max_cloud_mb": _MIB_RANGE,
    "max_cloud_points": _COUNT_RANGE,
    "max_pair_samples": _COUNT_RANGE,
    "max_trajectory_samples": (2, 1e10),
}
#: Limits that count things: whole numbers only.
COUNTS = frozenset(n for n in DEFAULTS if not n.endswith(("_mb", "_s")) and n != "max_coordinate")
#: Why a ceiling is where it is, when it is a fact of a library below us.
_CEILING_REASON = {
    "max_depth": "libyaml's own nesting limit; a larger max_depth could not help",
    "max_int_digits": "the digits Python converts to an int",
    "max_time_s": "OMPL's clock overflows near 9.2e9 s",
}


_OVERRIDES: dict[str, float] = {}


def _parse(name: str, raw, source: str | None) -> float:
    """``raw`` as the value of limit ``name``: a finite number inside ``RANGES[name]``
    (whole for counts), else an InputError naming the limit and its range."""
    lo, hi = RANGES[name]
    example = f"e.g. {name}={DEFAULTS[name]:g}"
    try:
        value = float(raw)
    except (TypeError, ValueError, OverflowError):
        raise InputError(
            f"limit {name} = {raw!r} is not a number",
            element=source,
            hint=f"give a number in [{lo:g}, {hi:g}], {example}",
        ) from None
    if not math.isfinite(value) or value <= 0:
        raise InputError(
            f"limit {name} = {raw!r} must be a finite positive number",
            element=source,
            hint=f"give a number in [{lo:g}, {hi:g}], {example}",
        )
    if not lo <= value <= hi:
        why = _CEILING_REASON.get(name) if value > hi else None
        raise InputError(
            f"limit {name} = {raw!r} is outside [{lo:g}, {hi:g}]" + (f" ({why})" if why else ""),
            element=source,
            hint=f"give a number in [{lo:g}, {hi:g}], {example}",
        )
    if name in COUNTS and value != math.floor(value):
        raise InputError(
            f"limit {name} = {raw!r} counts things: it must be a whole number",
            element=source,
            hint=example,
        )
    return value


def _check_name(name: str) -> str:
    if not isinstance(name, str) or name not in DEFAULTS:
        raise InputError(
            f"unknown limit {name!r}",
            hint=f"known limits: {', '.join(DEFAULTS)}",
        )
    return name


def env_name(name: str) -> str:
    """The environment variable that overrides limit ``name``."""
    return "CSPACE_OMPL_" + name.upper()


def get_limit(name: str) -> float:
    """The current value of limit ``name`` (override, environment, default)."""
    _check_name(name)
    if name in _OVERRIDES:
        return _OVERRIDES[name]
    raw = os.environ.get(env_name(name))
    if raw is not None and raw.strip():
        return _parse(name, raw, env_name(name))
    return float(DEFAULTS[name])


def get_int_limit(name: str) -> int:
    """:func:`get_limit` as an int (counts, digits)."""
    return int(get_limit(name))


def set_limit(name: str, value) -> None:
    """Override limit ``name`` for this process (``None`` removes the override)."""
    _check_name(name)
    if value is None:
        _OVERRIDES.pop(name, None)
        return
    _OVERRIDES[name] = _parse(name, value, None)


def set_limit_from_text(text: str) -> None:
    """``NAME=VALUE`` (the CLI's ``--limit``) -> :func:`set_limit`."""
    name, sep, value = str(text).partition("=")
    if not sep:
        raise InputError(f"--limit {text!r} is not NAME=VALUE", hint="e.g. --limit max_mesh_mb=200")
    set_limit(name.strip(), value.strip())


def limit_overrides() -> dict[str, float]:
    """A copy of the overrides made with :func:`set_limit` (what a worker process is given)."""
    return dict(_OVERRIDES)


def reset_limits() -> None:
    """Drop every override made with :func:`set_limit`."""
    _OVERRIDES.clear()


def limit_hint(name: str) -> str:
    """The fix to quote when limit ``name`` refuses an input (at its ceiling, raising
    it cannot help, and the hint says so)."""
    hi = RANGES[name][1]
    if get_limit(name) >= hi:
        why = _CEILING_REASON.get(name, "the highest value it takes")
        return f"{name} is at its ceiling {hi:g} ({why}); make the input smaller"
    return f"raise it with --limit {name}=VALUE or {env_name(name)}=VALUE if the input is genuine"
