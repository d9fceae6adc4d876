"""Problems as files: the project's scene format, MoveIt interop, dense path validation.

* :func:`load_scene` -- a scene YAML (or one with a ``moveit:`` block);
* :func:`load_moveit_problem` -- a MoveIt PlanningScene + MotionPlanRequest pair;
* :func:`validate_path` -- re-check any path densely against a problem;
* :func:`apply_planning_scene` -- a MoveIt PlanningScene diff applied to a loaded scene;
* :func:`check_expect` -- the regression contract of a scene's ``expect`` block.

Both readers build the one scene model of :mod:`._model` (:class:`Scene`,
:class:`Query`, :class:`PlannerSettings`, :class:`ModelCache`) and read their
files through a :class:`~._fields.Doc`, which binds the file once so every
error names it with the key path.
"""

from ._model import ModelCache, PlannerSettings, Query, Scene
from ._moveit_diff import DiffReport, apply_planning_scene
from ._moveit_problem import load_moveit_problem
from ._run import check_expect, effective_expect, error_row, result_row
from ._scene import load_scene, pose_matrix
from ._validate import PathReport, path_from_json, validate_path

__all__ = [
    "DiffReport",
    "ModelCache",
    "PathReport",
    "PlannerSettings",
    "Query",
    "Scene",
    "apply_planning_scene",
    "check_expect",
    "effective_expect",
    "error_row",
    "load_moveit_problem",
    "load_scene",
    "path_from_json",
    "pose_matrix",
    "result_row",
    "validate_path",
]

from .._api_guard import guard_namespace

guard_namespace(globals(), __all__)  # a call that does not fit a signature -> InputError
