"""Writing trajectories: MoveIt ``RobotTrajectory`` YAML, CSV, and a PNG figure.

MoveIt export
-------------
A ``moveit_msgs/RobotTrajectory`` in ROS 2 field names::

    joint_trajectory:
      header: {frame_id: ''}
      joint_names: [joint1, ...]
      points:
        - positions: [...]
          velocities: [...]
          accelerations: [...]
          effort: []
          time_from_start: {sec: 0, nanosec: 10000000}
    multi_dof_joint_trajectory: {header, joint_names, points: [{transforms, velocities,
      accelerations, time_from_start}]}

One-coordinate joints go to ``joint_trajectory``; planar and floating joints
to ``multi_dof_joint_trajectory``, as ``transforms`` (translation and
quaternion) and twists (linear velocity in the world frame; angular velocity
about z for a planar joint, the body angular velocity for a floating one).
Continuous joints are unwrapped (continuous in time, as MoveIt's ``unwind()``
leaves them) unless ``wrap=True``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable

import numpy as np

from .._checks import check_path
from ..errors import InputError

__all__ = [
    "check_output",
    "coordinate_units",
    "figure_trajectory",
    "moveit_trajectory",
    "write_csv",
    "write_figure",
    "write_moveit",
]


def figure_formats() -> list[str]:
    """File extensions matplotlib can write (``png``, ``pdf``, ``svg``, ...)."""
    from .._optional import require

    matplotlib = require("matplotlib", feature="writing a figure")

    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    return sorted(FigureCanvasAgg(Figure()).get_supported_filetypes())


def check_output(path, what: str, kind: str = "file") -> None:
    """Refuse, before any work, an output ``path`` that cannot be written: a folder, a
    missing or read-only parent folder, or (``kind="figure"``) an extension matplotlib
    cannot write. ``what`` names the flag in the error (``--figure``)."""
    p = os.fspath(path)
    parent = os.path.dirname(os.path.abspath(p))
    problem = None
    if os.path.isdir(p):
        problem = "is a folder"
    elif not os.path.isdir(parent):
        problem = f"is in a folder that does not exist ({parent})"
    elif not os.access(parent, os.W_OK) or (os.path.exists(p) and not os.access(p, os.W_OK)):
        problem = "cannot be written (permission denied)"
    if problem:
        raise InputError(f"{what} {p}: the output {problem}", hint="give a writable file path")
    if kind == "figure":
        ext = os.path.splitext(p)[1].lower().lstrip(".")
        formats = figure_formats()
        if ext not in formats:
            as_what = f".{ext}" if ext else "a file without an extension"
            raise InputError(
                f"{what} {p}: cannot write a figure as {as_what}",
                hint=f"use one of: {', '.join('.' + f for f in formats)}",
            )


def _stamp(t: float) -> dict:
    ns = round(t * 1e9)
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _vec3(v) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def moveit_trajectory(traj, spec, wrap: bool = False) -> dict:
    """The trajectory as a ``moveit_msgs/RobotTrajectory`` dict (see the module docstring)."""
    from ..topology import wrap as wrap_angles

    single, multi = [], []  # one-coordinate joints; planar (SE(2)) and rotating bodies
    for comp, sl in zip(spec.components, spec.slices):
        rigid = comp.hypot_pair is not None or comp.quaternion_slice is not None
        (multi if rigid else single).append((comp, sl))
    cols = [i for _, sl in single for i in range(sl.start, sl.stop)]
    q = traj.q[:, cols]
    if wrap:
        mask = spec.wrapped_mask[cols]
        q = q.copy()
        q[:, mask] = wrap_angles(q[:, mask])
    points = [
        {
            "positions": [float(x) for x in q[k]],
            "velocities": [float(x) for x in traj.qd[k, cols]],
            "accelerations": [float(x) for x in traj.qdd[k, cols]],
            "effort": [],
            "time_from_start": _stamp(traj.t[k]),
        }
        for k in range(len(traj.t))
    ]
    out = {
        "joint_trajectory": {
            "header": {"frame_id": ""},
            "joint_names": [spec.columns[i] for i in cols],
            "points": points,
        }
    }
    if multi:
        mpoints = []
        for k in range(len(traj.t)):
            tf, vel, acc = [], [], []
            for comp, sl in multi:
                q, qd, qdd = traj.q[k, sl], traj.qd[k, sl], traj.qdd[k, sl]
                qs = comp.quaternion_slice
                if qs is None:  # planar: x, y, yaw
                    h = 0.5 * q[2]
                    rot = {"x": 0.0, "y": 0.0, "z": float(np.sin(h)), "w": float(np.cos(h))}
                    tf.append({"translation": _vec3([q[0], q[1], 0.0]), "rotation": rot})
                    for out_list, d in ((vel, qd), (acc, qdd)):
                        out_list.append(
                            {"linear": _vec3([d[0], d[1], 0]), "angular": _vec3([0, 0, d[2]])}
                        )
                else:
                    names = [f"{comp.name}.w{a}" for a in "xyz"]
                    idx = [traj.coords.index(n) for n in names]
                    tf.append(
                        {
                            "translation": _vec3([*q[: qs.start], 0.0, 0.0, 0.0][:3]),
                            "rotation": dict(zip("xyzw", (float(x) for x in q[qs]))),
                        }
                    )
                    lin_v = [*qd[: qs.start], 0.0, 0.0, 0.0][:3]
                    lin_a = [*qdd[: qs.start], 0.0, 0.0, 0.0][:3]
                    vel.append({"linear": _vec3(lin_v), "angular": _vec3(traj.xd[k, idx])})
                    acc.append({"linear": _vec3(lin_a), "angular": _vec3(traj.xdd[k, idx])})
            mpoints.append(
                {
                    "transforms": tf,
                    "velocities": vel,
                    "accelerations": acc,
                    "time_from_start": _stamp(traj.t[k]),
                }
            )
        out["multi_dof_joint_trajectory"] = {
            "header": {"frame_id": ""},
            "joint_names": [c.name for c, _ in multi],
            "points": mpoints,
        }
    return out


def write_moveit(traj, path: str | os.PathLike[str], wrap: bool = False) -> None:
    """Write the MoveIt ``RobotTrajectory`` YAML (``yaml.safe_dump``)."""
    import yaml

    data = moveit_trajectory(traj, traj.spec, wrap)
    _write(path, yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120))


def write_csv(traj, path: str | os.PathLike[str]) -> None:
    """Write ``t, q:<col>..., qd:<col>..., qdd:<col>...``, one row per sample."""
    head = ["t"] + [f"{k}:{c}" for k in ("q", "qd", "qdd") for c in traj.columns]
    data = np.column_stack([traj.t, traj.q, traj.qd, traj.qdd])
    lines = [",".join(head)] + [",".join(f"{x:.10g}" for x in row) for row in data]
    _write(path, "\n".join(lines) + "\n")


def _write(path, text: str) -> None:
    check_path(path, "path")  # an int would be a file descriptor: stdout, closed after
    try:
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror}", hint="check the folder") from None


def coordinate_units(traj, prismatic: Iterable[str] = ()) -> list[str]:
    """The unit of each timing coordinate of ``traj``: ``"rad"`` or ``"m"``.

    Read from the spec's components: wrapped columns and the rotation-vector
    coordinates of an SE(3)/SO(3) factor (``NAME.wx`` ...) are angles; the
    other columns of a factor of several columns (a base's x, y, z, a box)
    are lengths; a one-column factor is an angle unless its joint is named
    in ``prismatic`` (a spec does not know a revolute interval from a
    prismatic one; the URDF does).
    """
    linear = set(prismatic)
    units = {}
    spec = traj.spec
    for comp in getattr(spec, "components", ()):
        for j, name in enumerate(comp.columns):
            if comp.wrapped_mask[j]:
                units[name] = "rad"
            elif comp.n_coords > 1:
                units[name] = "m"
            else:
                units[name] = "m" if comp.name in linear else "rad"
        if comp.quaternion_slice is not None:
            for a in "xyz":
                units[f"{comp.name}.w{a}"] = "rad"
    return [units.get(c, "m" if c in linear else "rad") for c in traj.coords]


def figure_trajectory(traj, title: str = "", prismatic: Iterable[str] = ()):
    """Position, velocity and acceleration per timing coordinate against time.

    One row per coordinate, with the velocity and acceleration limits drawn
    as dashed lines. Every y axis names its coordinate and unit (rad, rad/s,
    rad/s² or m, m/s, m/s², see :func:`coordinate_units`); the x axes share
    ``t (s)``, labelled on the bottom row.

    Returns
    -------
    matplotlib.figure.Figure
        Built without pyplot (no global state); titles fitted to the figure.
    """
    from .._optional import require

    matplotlib = require("matplotlib", feature="writing a figure")

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from .._figure_text import fit_titles

    m = len(traj.coords)
    units = coordinate_units(traj, prismatic)
    fig = Figure(figsize=(11, 1.55 * m + 0.9), layout="constrained")
    axes = fig.subplots(m, 3, sharex=True, squeeze=False)
    for i, (name, unit) in enumerate(zip(traj.coords, units)):
        for j, (y, lim, label, per) in enumerate(
            (
                (traj.x[:, i], None, "position", ""),
                (traj.xd[:, i], traj.vmax[i], "velocity", "/s"),
                (traj.xdd[:, i], traj.amax[i], "acceleration", "/s²"),
            )
        ):
            ax = axes[i, j]
            ax.plot(traj.t, y, lw=1.2, color=f"C{i % 10}")
            if lim is not None:
                for sgn in (1, -1):
                    ax.axhline(sgn * lim, ls="--", lw=0.8, color="0.4")
                ax.set_ylim(-1.15 * lim, 1.15 * lim)
            if i == 0:
                ax.set_title(label)
            ax.set_ylabel(f"{name} ({unit}{per})", fontsize=8)
            ax.tick_params(labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    head = f"{title}  " if title else ""
    fig.suptitle(
        f"{head}duration {traj.duration:.2f} s, {traj.stops} stops, {traj.blends} blends"
        " (dashed: limits)",
        fontsize=10,
    )
    fit_titles(fig)
    return fig


def write_figure(
    traj, path: str | os.PathLike[str], title: str = "", prismatic: Iterable[str] = ()
) -> None:
    """Write :func:`figure_trajectory` to ``path`` (PNG, or any format matplotlib knows)."""
    check_path(path, "path")
    fig = figure_trajectory(traj, title, prismatic)
    try:
        fig.savefig(path, dpi=110)
    except OSError as exc:
        raise InputError(f"cannot write {path}: {exc.strerror}", hint="check the folder") from None
