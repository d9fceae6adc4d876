"""Setting blocks both scene readers share: ``planner``, ``expect``, ``virtual_joint``.

Each takes the :class:`~._fields.Doc` of the file it reads, so errors name that
file and the key path.
"""

from __future__ import annotations

from .._seeds import check_seed
from ..errors import CspaceError
from ..robot import JointType
from ._fields import Doc, join
from ._model import PlannerSettings

__all__ = [
    "EXPECT_KEYS",
    "PLANNER_KEYS",
    "expectations",
    "planner_settings",
    "virtual_joint_setting",
]

PLANNER_KEYS = (
    "name", "time", "seed", "simplify", "metric", "resolution", "params", "trajectory"
)  # fmt: skip
EXPECT_KEYS = ("solvable", "max_length", "error")
VIRTUAL_JOINT_KEYS = ("name", "type", "parent_frame", "child_link")


def expectations(doc: Doc, d, path: str) -> dict:
    """An ``expect`` block: ``solvable``, ``max_length``, ``error``."""
    d = doc.mapping(d, path)
    doc.keys(d, EXPECT_KEYS, path)
    out = {}
    if "solvable" in d:
        out["solvable"] = doc.boolean(d["solvable"], join(path, "solvable"))
    if "max_length" in d:
        out["max_length"] = doc.number(d["max_length"], join(path, "max_length"), positive=True)
    if "error" in d:
        out["error"] = doc.text(d["error"], join(path, "error"))
    return out


def planner_settings(doc: Doc, d) -> PlannerSettings:
    """The ``planner`` block (None: the defaults)."""
    from ..planning import planner_names

    s = PlannerSettings()
    if d is None:
        return s
    d = doc.mapping(d, "planner")
    doc.keys(d, PLANNER_KEYS, "planner")
    if "name" in d:
        s.name = doc.text(d["name"], "planner.name", planner_names())
    if "time" in d:
        s.time = doc.number(d["time"], "planner.time", positive=True)
    if "seed" in d:
        v = d["seed"]
        try:
            s.seed = check_seed(v, "seed")
        except CspaceError as exc:
            raise doc.fail(
                "planner.seed", f"{exc.message} (or null)", "write e.g. seed: 1, or seed: null"
            ) from None
    if "simplify" in d:
        s.simplify = doc.boolean(d["simplify"], "planner.simplify")
    if "metric" in d:
        s.metric = doc.text(d["metric"], "planner.metric", ("wrapped", "naive"))
    if "resolution" in d:
        s.resolution = doc.number(d["resolution"], "planner.resolution", positive=True)
    if "params" in d:
        s.params = doc.mapping(d["params"], "planner.params")
    if "trajectory" in d:
        from ..planning._limits import limits_from_block

        s.trajectory = limits_from_block(d["trajectory"], doc.file, "planner.trajectory")
    return s


def virtual_joint_setting(doc: Doc, v, srdf) -> dict | None:
    """``robot.virtual_joint``: ``from_srdf``, ``none`` or ``{name, type, ...}``."""
    if v == "none":
        return None
    if v == "from_srdf":
        if srdf is None:
            raise doc.fail(
                "robot.virtual_joint",
                "virtual_joint: from_srdf needs robot.srdf",
                "add robot.srdf, or give {name: ..., type: planar|floating|fixed}",
            )
        if not srdf.virtual_joints:
            raise doc.fail(
                "robot.virtual_joint",
                f"{srdf.file} has no <virtual_joint>",
                "give {name: ..., type: planar|floating|fixed} instead",
            )
        return dict(srdf.virtual_joints[0])
    d = doc.mapping(v, "robot.virtual_joint")
    doc.keys(d, VIRTUAL_JOINT_KEYS, "robot.virtual_joint", required=("type",))
    out = {k: doc.text(d[k], f"robot.virtual_joint.{k}") for k in d}
    doc.text(out["type"], "robot.virtual_joint.type", JointType.VIRTUAL)
    out.setdefault("name", "virtual_joint")
    out.setdefault("parent_frame", "world")
    return out
