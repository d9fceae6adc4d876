"""``cartesian:`` queries in scene files: straight-line moves of a link.

::

    cartesian:
      - name: lift
        link: hand
        start: ready                      # as a query's start
        delta: [0, 0, 0.1]                # relative move (or waypoints: [...])
        frame: root                       # the delta's axes: tool (default) or root
        max_step: 0.005                   # m (default 0.005)
        expect: {fraction: 1.0}           # checked within 0.01; also stop_reason
      - name: to_points
        link: hand
        start: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.02]
        waypoints:
          - {xyz: [0.45, 0.0, 0.40]}                       # position, orientation kept
          - {xyz: [0.45, 0.1, 0.40], quat: [1, 0, 0, 0]}   # a pose (or rpy: [...])
          - {delta: [0, 0, -0.05], frame: tool}             # a relative move

Other keys, passed to :func:`~cspace_ompl.cartesian_path`: ``offset`` (tool point in
the link), ``interpolation`` (linear | screw), ``max_rotation_step``,
``jump_threshold``, ``revolute_jump_threshold``, ``prismatic_jump_threshold``,
``avoid_collisions``, ``free_axis``, ``position_only`` and ``tolerance: {position,
orientation}``. Absolute waypoints are in the root (world) frame.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ._fields import Doc, join
from ._model import CartesianQuery

__all__ = ["CARTESIAN_EXPECT_KEYS", "CARTESIAN_KEYS", "parse_cartesian_queries"]

CARTESIAN_KEYS = (
    "name", "link", "start", "waypoints", "delta", "frame", "rpy", "max_step",
    "max_rotation_step", "offset", "interpolation", "jump_threshold",
    "revolute_jump_threshold", "prismatic_jump_threshold", "avoid_collisions", "free_axis",
    "position_only", "tolerance", "expect",
)  # fmt: skip
CARTESIAN_EXPECT_KEYS = ("fraction", "stop_reason", "error")
WAYPOINT_KEYS = ("xyz", "quat", "rpy", "delta", "frame")
_NUMBERS = {  # key -> (positive, nonnegative)
    "max_step": (True, False),
    "max_rotation_step": (True, False),
    "jump_threshold": (False, True),
    "revolute_jump_threshold": (False, True),
    "prismatic_jump_threshold": (False, True),
}


def _rotation(doc: Doc, d: dict, path: str):
    """The quaternion of ``quat`` or ``rpy`` in ``d`` (None when neither)."""
    from ..topology import quaternion_from_euler

    if "quat" in d and "rpy" in d:
        raise doc.fail(path, "give either quat or rpy, not both", "keep one of them")
    if "quat" in d:
        q = np.array(doc.numbers(d["quat"], 4, join(path, "quat"), "quaternion values"))
        doc.unit_rotation(q, join(path, "quat"), stacklevel=5)  # zero: an error; else warn
        return q / np.linalg.norm(q)
    if "rpy" in d:
        return quaternion_from_euler(np.array(doc.numbers(d["rpy"], 3, join(path, "rpy"))))
    return None


def _delta(doc: Doc, vec, frame, rot, path: str):
    from ..cartesian import DELTA_FRAMES, Delta

    d = doc.numbers(vec, 3, path)
    frame = "tool" if frame is None else doc.text(frame, join(path.rsplit(".", 1)[0], "frame"),
                                                  DELTA_FRAMES)  # fmt: skip
    return Delta(d, rot, frame)


def _waypoint(doc: Doc, w, path: str):
    w = doc.mapping(w, path)
    doc.keys(w, WAYPOINT_KEYS, path)
    rot = _rotation(doc, w, path)
    if "delta" in w:
        if "xyz" in w:
            raise doc.fail(path, "a waypoint is either xyz (absolute) or delta (relative)",
                           "keep one of them")  # fmt: skip
        return _delta(doc, w["delta"], w.get("frame"), rot, join(path, "delta"))
    if "frame" in w:
        raise doc.fail(join(path, "frame"), "frame belongs to a delta waypoint",
                       "absolute waypoints are in the root frame")  # fmt: skip
    if "xyz" not in w:
        raise doc.fail(path, "a waypoint needs xyz (absolute) or delta (relative)",
                       "write {xyz: [x, y, z]} or {delta: [dx, dy, dz]}")  # fmt: skip
    xyz = np.array(doc.numbers(w["xyz"], 3, join(path, "xyz")))
    return xyz if rot is None else np.concatenate([xyz, rot])


def _options(doc: Doc, qd: dict, path: str, model) -> dict:
    from ..cartesian import INTERPOLATIONS

    opts: dict = {}
    for key, (pos, nonneg) in _NUMBERS.items():
        if key in qd:
            opts[key] = doc.number(qd[key], join(path, key), positive=pos, nonnegative=nonneg)
    if "offset" in qd:
        opts["offset"] = np.array(doc.numbers(qd["offset"], 3, join(path, "offset")))
    if "interpolation" in qd:
        opts["interpolation"] = doc.text(qd["interpolation"], join(path, "interpolation"),
                                         INTERPOLATIONS)  # fmt: skip
    for key in ("avoid_collisions", "position_only"):
        if key in qd:
            opts[key] = doc.boolean(qd[key], join(path, key))
    if "free_axis" in qd:
        opts["free_axis"] = doc.text(qd["free_axis"], join(path, "free_axis"), ("x", "y", "z"))
    if "tolerance" in qd:
        tp = join(path, "tolerance")
        t = doc.mapping(qd["tolerance"], tp, ("position", "orientation"))
        if "position" in t:
            opts["position_tolerance"] = doc.number(t["position"], join(tp, "position"),
                                                    positive=True)  # fmt: skip
        if "orientation" in t:
            v, op = t["orientation"], join(tp, "orientation")
            if isinstance(v, list):
                opts["orientation_tolerance"] = doc.numbers(v, 3, op, "per-axis angles")
            else:
                opts["orientation_tolerance"] = doc.number(v, op, positive=True)
    return opts


def _expect(doc: Doc, d, path: str) -> dict:
    from ..cartesian import STOP_REASONS

    d = doc.mapping(d, path, CARTESIAN_EXPECT_KEYS)
    out: dict = {}
    if "fraction" in d:
        f = doc.number(d["fraction"], join(path, "fraction"), nonnegative=True)
        if f > 1:
            raise doc.fail(join(path, "fraction"), f"fraction {f} is above 1", "give 0..1")
        out["fraction"] = f
    if "stop_reason" in d:
        v = d["stop_reason"]
        out["stop_reason"] = None if v is None else doc.text(v, join(path, "stop_reason"),
                                                             STOP_REASONS)  # fmt: skip
    if "error" in d:
        out["error"] = doc.text(d["error"], join(path, "error"))
    return out


def parse_cartesian_queries(doc: Doc, items, model, config: Callable) -> list[CartesianQuery]:
    """The ``cartesian`` list of a scene file.

    Parameters
    ----------
    doc : Doc
    items : list
        The raw list.
    model : RobotModel
        Links are checked against it.
    config : callable
        ``config(value, path) -> ndarray``: the scene's reader of start configurations.
    """
    from .._ranges import check_count

    out = []
    links = sorted(model.links)
    for i, qd in enumerate(check_count(doc.sequence(items, "cartesian"), doc.file)):
        path = f"cartesian[{i}]"
        qd = doc.mapping(qd, path)
        doc.keys(qd, CARTESIAN_KEYS, path, required=("link", "start"))
        name = doc.text(qd.get("name", f"c{i}"), join(path, "name"))
        link = doc.text(qd["link"], join(path, "link"), links)
        start = config(qd["start"], join(path, "start"))
        if ("waypoints" in qd) == ("delta" in qd):
            raise doc.fail(path, "give either waypoints or delta",
                           "delta: [dx, dy, dz], or waypoints: [{xyz: [...]}, ...]")  # fmt: skip
        if "delta" in qd:
            rot = _rotation(doc, {"rpy": qd["rpy"]}, path) if "rpy" in qd else None
            waypoints = [_delta(doc, qd["delta"], qd.get("frame"), rot, join(path, "delta"))]
        else:
            for key in ("frame", "rpy"):
                if key in qd:
                    raise doc.fail(join(path, key), f"{key} goes with delta",
                                   "put it on a {delta: ...} waypoint")  # fmt: skip
            wp = doc.sequence(qd["waypoints"], join(path, "waypoints"))
            if not wp:
                raise doc.fail(join(path, "waypoints"), "no waypoints", "give at least one")
            waypoints = [_waypoint(doc, w, f"{path}.waypoints[{k}]") for k, w in enumerate(wp)]
        opts = _options(doc, qd, path, model)
        expect = _expect(doc, qd.get("expect", {}), join(path, "expect"))
        out.append(CartesianQuery(name, link, start, waypoints, opts, expect))
    if not out:
        raise doc.fail("cartesian", "the cartesian list is empty", "add at least one move")
    names = [q.name for q in out]
    if len(set(names)) != len(names):
        raise doc.fail("cartesian", "cartesian query names must be unique", "rename duplicates")
    return out
