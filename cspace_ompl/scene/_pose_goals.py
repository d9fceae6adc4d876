"""Pose goals and alternative goals in scene files.

A query's ``goal`` may be, besides a configuration::

    goal:
      link: hand                      # the link to place
      position: [0.4, 0.0, 0.5]       # in the root/world frame, or in `frame`
      orientation: [1, 0, 0, 0]       # optional quaternion [x, y, z, w]
      frame: link0                    # optional: a robot link the pose is given in
      offset: [0, 0, 0.1]             # optional tool point in the link frame
      free_axis: z                    # optional: free rotation about this axis
      tolerance: {position: 0.001, orientation: 0.01}   # or orientation: [rx, ry, rz]

or alternatives, any one of which satisfies::

    goal:
      any:
        - {link: hand, position: [...], orientation: [...]}
        - [0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.7, 0.0]   # a configuration
        - ready                                        # a group state

Defaults: position tolerance 1 mm, orientation tolerance 0.01 rad.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from ..errors import CspaceError, SceneError
from ._fields import as_list, as_mapping, as_number, as_str, as_vector, check_keys, join

__all__ = ["is_pose_goal", "parse_path_constraint", "parse_pose_goal"]

POSE_KEYS = ("link", "position", "orientation", "frame", "offset", "free_axis", "tolerance")
TOLERANCE_KEYS = ("position", "orientation")


def is_pose_goal(value) -> bool:
    """A mapping with ``link`` (a pose) or ``any`` (alternatives)."""
    return isinstance(value, Mapping) and ("link" in value or "any" in value)


def _pose(d, model, path: str, file):
    from ..planning import PoseGoal

    d = as_mapping(d, path, file)
    check_keys(d, POSE_KEYS, path, file, required=("link",))
    links = sorted(model.links)
    link = as_str(d["link"], join(path, "link"), file, links)
    if "position" not in d and "orientation" not in d:
        raise SceneError(
            "a pose goal needs a position, an orientation or both",
            file=file,
            element=path,
            hint="add position: [x, y, z] and/or orientation: [x, y, z, w]",
        )
    pos = as_vector(d["position"], 3, join(path, "position"), file) if "position" in d else None
    ori = None
    if "orientation" in d:
        ori = as_vector(d["orientation"], 4, join(path, "orientation"), file, "quaternion values")
    frame = as_str(d["frame"], join(path, "frame"), file, links) if "frame" in d else None
    offset = as_vector(d["offset"], 3, join(path, "offset"), file) if "offset" in d else None
    free = None
    if "free_axis" in d:
        free = as_str(d["free_axis"], join(path, "free_axis"), file, ("x", "y", "z"))
    tol_p, tol_o = 1e-3, 0.01
    if "tolerance" in d:
        tp = join(path, "tolerance")
        t = as_mapping(d["tolerance"], tp, file)
        check_keys(t, TOLERANCE_KEYS, tp, file)
        if "position" in t:
            tol_p = as_number(t["position"], join(tp, "position"), file, positive=True)
        if "orientation" in t:
            v = t["orientation"]
            if isinstance(v, list):
                tol_o = as_vector(v, 3, join(tp, "orientation"), file, "per-axis angles")
            else:
                tol_o = as_number(v, join(tp, "orientation"), file, positive=True)
    try:
        return PoseGoal(
            link,
            pos,
            ori,
            position_tolerance=tol_p,
            orientation_tolerance=tol_o,
            free_axis=free,
            frame=frame,
            offset=offset,
        )
    except CspaceError as exc:
        raise exc.relocate(file=file, element=path, kind=SceneError) from None


def parse_pose_goal(value, model, path: str, file, config: Callable):
    """A :class:`~cspace_ompl.planning.PoseGoal` or an :class:`AnyGoal` from a scene.

    Parameters
    ----------
    value : mapping
        The ``goal`` entry (see the module notes).
    model : RobotModel
    path : str
        Its key path, e.g. ``queries[0].goal``.
    config : callable
        ``config(value, path) -> ndarray``: the scene's parser of configurations,
        for configuration alternatives.
    """
    from ..planning import AnyGoal

    if "any" not in value:
        return _pose(value, model, path, file)
    check_keys(value, ("any",), path, file)
    items = as_list(value["any"], join(path, "any"), file)
    if not items:
        raise SceneError(
            "the list of alternative goals is empty", file=file, element=join(path, "any"),
            hint="give at least one goal",
        )  # fmt: skip
    goals = []
    for i, item in enumerate(items):
        p = join(join(path, "any"), i)
        if isinstance(item, Mapping) and "link" in item:
            goals.append(_pose(item, model, p, file))
        else:
            goals.append(config(item, p))
    return AnyGoal(goals)


PATH_KEYS = ("link", "orientation", "position", "position_axes", "frame", "offset", "tolerance")


def parse_path_constraint(value, model, path: str, file):
    """A :class:`~cspace_ompl.planning.PathConstraint` from a query's ``path_constraint``::

    path_constraint:
      link: hand
      orientation: [1, 0, 0, 0]            # held along the path
      position: [0.3, 0.0, 0.5]            # optional: held along position_axes
      position_axes: [[0, 0, 1]]           # default: all three
      tolerance: {orientation: [0.02, 0.02, 3.1416], position: 0.001}
    """
    from ..planning import PathConstraint

    d = as_mapping(value, path, file)
    check_keys(d, PATH_KEYS, path, file, required=("link",))
    links = sorted(model.links)
    kw: dict = {"link": as_str(d["link"], join(path, "link"), file, links)}
    if "orientation" in d:
        kw["orientation"] = as_vector(d["orientation"], 4, join(path, "orientation"), file)
    if "position" in d:
        kw["position"] = as_vector(d["position"], 3, join(path, "position"), file)
    if "position_axes" in d:
        ap = join(path, "position_axes")
        axes = as_list(d["position_axes"], ap, file)
        kw["position_axes"] = [as_vector(a, 3, join(ap, i), file) for i, a in enumerate(axes)]
    if "frame" in d:
        kw["frame"] = as_str(d["frame"], join(path, "frame"), file, links)
    if "offset" in d:
        kw["offset"] = as_vector(d["offset"], 3, join(path, "offset"), file)
    if "tolerance" in d:
        tp = join(path, "tolerance")
        t = as_mapping(d["tolerance"], tp, file)
        check_keys(t, TOLERANCE_KEYS, tp, file)
        if "position" in t:
            kw["position_tolerance"] = as_number(t["position"], join(tp, "position"), file,
                                                 positive=True)  # fmt: skip
        if "orientation" in t:
            v = t["orientation"]
            kw["orientation_tolerance"] = (
                as_vector(v, 3, join(tp, "orientation"), file)
                if isinstance(v, list)
                else as_number(v, join(tp, "orientation"), file, positive=True)
            )
    try:
        return PathConstraint(**kw)
    except CspaceError as exc:
        raise exc.relocate(file=file, element=path, kind=SceneError) from None
