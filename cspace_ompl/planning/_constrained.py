"""Constrained paths: a link pose condition held along the whole motion.

OMPL's constrained planning (``ProjectedStateSpace`` + ``ConstrainedSpaceInformation``)
plans on the manifold ``{x : f(x) = 0}`` of a Python ``ob.Constraint`` whose
``jacobian`` is the analytic one from our compiled kinematics
(:func:`cspace_ompl.ik._kernel.chain_fk_jac`).

OMPL constraints are equalities and MoveIt's are tolerance regions. Here a
region is modelled by its **centre**: the rows of ``f`` are

* orientation, all three axis tolerances below π: ``f = log(R_tᵀ R)`` (3 rows,
  the rotation vector of the difference in the target frame, Jacobian
  ``R_tᵀ J_ω`` — exact at ``f = 0``, where Newton's projection ends);
* orientation with one free axis ``a`` (tolerance ≥ π, e.g. "keep the tray
  level" frees z): ``f = [e_b · R_tᵀ R e_a, e_c · R_tᵀ R e_a]`` (2 rows, the tilt
  of the link's ``a`` axis), Jacobian ``−[e_b, e_c]ᵀ R_tᵀ [R e_a]_× J_ω``;
* position along each held unit axis ``u`` (root frame): ``f = u · (p − c)``,
  Jacobian ``uᵀ J_v``; position axes that are not held are free.

Every state is also checked against the tolerances themselves (a state the
projection left outside them is invalid), so a returned path is within
tolerance at every state of its dense interpolation (``PathGeometric.interpolate``),
and those dense states are what is returned.

Limits: ``ProjectedStateSpace`` refuses compound ambient spaces ("Stride length
of member variables != 1"), so the ambient space is one ``RealVectorStateSpace``
over the group's joints. Continuous joints become reals on the window
``[−2π, 2π]`` (the start is wrapped into ``[−π, π)``, the goal lifted to the value
nearest the start; returned paths are wrapped again). Planar and floating bases
are refused. The constraint's frame is the root or a link the group does not move.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass

import numpy as np

from .._seeds import rng_from_seed
from ..errors import InputError, PlanningError
from ..topology import wrap

__all__ = ["PathConstraint", "plan_constrained"]

#: Circle joints are planned as reals on [-WINDOW, WINDOW].
WINDOW = 2 * math.pi
#: OMPL's projection tolerance on ``‖f‖``.
PROJECTION_TOLERANCE = 1e-5


@dataclass(frozen=True)
class PathConstraint:
    """A pose condition on one link, held at every state of the path.

    Parameters
    ----------
    link : str
    orientation : array_like, shape (4,), optional
        Quaternion ``[x, y, z, w]`` in ``frame``.
    orientation_tolerance : float or array_like, shape (3,)
        Per-axis bounds (rad) on the rotation vector of ``R_tᵀ R``; π or more
        frees that axis (one axis at most).
    position : array_like, shape (3,), optional
        The centre, in ``frame``.
    position_axes : array_like, shape (k, 3), optional
        Unit axes (in ``frame``) along which the position is held (default: all
        three); e.g. ``[[0, 0, 1]]`` keeps the height only.
    position_tolerance : float
        Bound (m) on each held axis' offset from the centre.
    frame : str, optional
        The root (default) or a link the group does not move.
    offset : array_like, shape (3,), optional
        Tool point in the link frame.
    checks : tuple of callables
        Extra conditions ``check(q_full, poses) -> violation`` (0 when met) on
        every state, e.g. a MoveIt region's free extents.
    """

    link: str
    orientation: np.ndarray | None = None
    orientation_tolerance: float | np.ndarray = 0.01
    position: np.ndarray | None = None
    position_axes: np.ndarray | None = None
    position_tolerance: float = 1e-3
    frame: str | None = None
    offset: np.ndarray | None = None
    checks: tuple = ()

    def __post_init__(self) -> None:
        if self.orientation is None and self.position is None:
            raise InputError("a path constraint needs an orientation, a position or both")
        tol = np.broadcast_to(np.asarray(self.orientation_tolerance, dtype=float), (3,)).copy()
        if np.any(~(tol > 0)):
            raise InputError(f"orientation tolerance {self.orientation_tolerance!r} must be > 0")
        if np.sum(tol >= np.pi) > 1 and self.orientation is not None:
            raise InputError(
                "a path orientation constraint may leave one axis free, not two",
                hint="drop the orientation constraint instead",
            )
        object.__setattr__(self, "orientation_tolerance", tol)
        if self.position is not None:
            axes = np.eye(3) if self.position_axes is None else np.atleast_2d(self.position_axes)
            axes = np.asarray(axes, dtype=float)
            norms = np.linalg.norm(axes, axis=1)
            if axes.shape[1:] != (3,) or np.any(norms < 1e-9):
                raise InputError("position_axes must be nonzero 3-vectors")
            object.__setattr__(self, "position_axes", axes / norms[:, None])
            object.__setattr__(self, "position", np.asarray(self.position, dtype=float))


class _Rows:
    """``f(x)`` and ``J(x)`` of a :class:`PathConstraint` for group vectors ``x``."""

    def __init__(self, checker, pc: PathConstraint):
        from ..ik._chain import chain_arrays, layout_for
        from ..robot import Kinematics
        from ..topology import matrix_from_quaternion

        self.group = checker.group
        model = self.group.model
        for comp in self.group.spec.components:
            if comp.n_coords != 1:  # joints of one coordinate: revolute, prismatic, continuous
                raise PlanningError(
                    f"constrained planning cannot move '{comp.name}' ({type(comp).__name__})",
                    hint="plan constrained paths for groups of revolute, prismatic and "
                    "continuous joints; hold planar/floating bases fixed",
                )
        if pc.link not in model.links:
            raise PlanningError(f"link '{pc.link}' is not a link of robot '{model.name}'")
        self.layout = layout_for(model, self.group.joints)
        self.kin = Kinematics(model)
        self.chain = chain_arrays(model, pc.link, self.layout)
        frame = np.eye(4)
        if pc.frame is not None and pc.frame != model.root:
            fchain = chain_arrays(model, pc.frame, self.layout)
            if np.any(fchain[6] >= 0):
                raise PlanningError(
                    f"the path constraint's frame '{pc.frame}' moves with the group",
                    hint="give the constraint in the world or in a link the group does not move",
                )
            frame = Kinematics(model).link_pose(self.group.base, pc.frame)
        self.tool = np.eye(4)
        if pc.offset is not None:
            self.tool[:3, 3] = pc.offset
        self.pc = pc
        self.r_t = None
        self.free = None
        rows = 0
        if pc.orientation is not None:
            self.r_t = frame[:3, :3] @ matrix_from_quaternion(np.asarray(pc.orientation, float))
            free = np.nonzero(pc.orientation_tolerance >= np.pi)[0]
            self.free = int(free[0]) if len(free) else None
            rows += 3 if self.free is None else 2
        if pc.position is not None:
            self.centre = frame[:3, :3] @ pc.position + frame[:3, 3]
            self.axes = pc.position_axes @ frame[:3, :3].T
            rows += len(self.axes)
        self.rows = rows
        self._base = np.asarray(self.group.base, dtype=float).copy()
        self._index = np.asarray(self.group.index)
        self._r_t = np.eye(3) if self.r_t is None else np.ascontiguousarray(self.r_t)
        self._free = -1 if self.free is None else self.free
        has_pos = pc.position is not None
        self._axes = np.ascontiguousarray(self.axes) if has_pos else np.zeros((0, 3))
        self._centre = np.asarray(self.centre, dtype=float) if has_pos else np.zeros(3)

    def _full(self, x) -> np.ndarray:
        q = self._base.copy()
        q[self._index] = x
        return q

    def _fk(self, x):
        from ..ik._kernel import chain_fk_jac

        lj, lo, la, lq, lm, lf, lc, lp = self.chain
        return chain_fk_jac(self._full(x), lj, lo, la, lq, lm, lf, lc, lp, self.tool,
                            self.layout.ntan)  # fmt: skip

    def evaluate(self, x, jacobian: bool = True):
        """``f`` (rows,) and ``J`` (rows, n) at group vector ``x`` (compiled: ``path_rows``)."""
        from ..ik._kernel import path_rows

        f = np.empty(self.rows)
        jac = np.empty((self.rows, self.layout.ntan))
        path_rows(self._full(x), self.chain, self.tool, self.layout.ntan, self._r_t,
                  self._free, self.r_t is not None, self._axes, self._centre,
                  self.pc.position is not None, f, jac)  # fmt: skip
        return f, (jac if jacobian else None)

    def within(self, x) -> bool:
        """The tolerances themselves (not only the projection's) hold at ``x``."""
        from ..ik._target import axis_errors

        t, _ = self._fk(x)
        pc = self.pc
        if self.r_t is not None:
            d = self.r_t.T @ t[:3, :3]
            if self.free is None:
                if np.any(np.abs(axis_errors(d, "rotation_vector")) > pc.orientation_tolerance):
                    return False
            else:
                tilt = math.acos(min(1.0, max(-1.0, d[self.free, self.free])))
                others = [k for k in range(3) if k != self.free]
                if tilt > min(pc.orientation_tolerance[others]):
                    return False
        if pc.position is not None:
            if np.any(np.abs(self.axes @ (t[:3, 3] - self.centre)) > pc.position_tolerance):
                return False
        if pc.checks:
            q_full = self.group.full_from_group(np.asarray(x, dtype=float))
            poses = self.kin.link_poses(q_full)
            return all(chk(q_full, poses) == 0.0 for chk in pc.checks)
        return True

    def max_error(self, path) -> float:
        """Largest ``‖f‖∞`` over the states of ``path`` (N, n)."""
        return max((float(np.max(np.abs(self.evaluate(x, False)[0]))) for x in path), default=0.0)


def _ompl_constraint(rows: _Rows, n: int):
    from .._ompl import ob

    class PoseConstraint(ob.Constraint):
        def __init__(self):
            super().__init__(n, rows.rows, PROJECTION_TOLERANCE)
            self.error = None

        def function(self, x, out):
            try:
                out[:] = rows.evaluate(x, False)[0]
            except BaseException as exc:  # never unwind through C++
                self.error = self.error or exc
                out[:] = 1e9

        def jacobian(self, x, out):
            try:
                out[:, :] = rows.evaluate(x)[1]
            except BaseException as exc:
                self.error = self.error or exc
                out[:, :] = 0.0

    return PoseConstraint()


class _Status:
    def __init__(self, text):
        self.text = text

    def asString(self):
        return self.text


def _fine(spec, path, step: float = 0.01):
    """The path's states and its first and last segment densified (joint steps <= step)."""
    out = list(path)
    for a, b in ((path[0], path[1]), (path[-2], path[-1])) if len(path) > 1 else ():
        n = int(np.ceil(float(spec.distance(a, b)) / step))  # L1: bounds every joint step
        if n > 1:
            out.extend(spec.interpolate(a, b, np.arange(1, n) / n).reshape(-1, len(a)))
    return out


def _ambient_bounds(spec) -> tuple[np.ndarray, np.ndarray]:
    """Per column bounds of the ambient Rⁿ: joint limits, ``±WINDOW`` for continuous joints."""
    lo = np.concatenate([c.coordinate_bounds()[0] for c in spec.components])
    hi = np.concatenate([c.coordinate_bounds()[1] for c in spec.components])
    return np.where(np.isfinite(lo), lo, -WINDOW), np.where(np.isfinite(hi), hi, WINDOW)


def _lift(spec, q, ref):
    """Circle coordinates of ``q`` moved to the lift nearest ``ref`` (reals)."""
    out = np.array(q, dtype=float)
    m = spec.wrapped_mask
    out[m] = ref[m] + wrap(out[m] - ref[m])
    return out


def _on_manifold(css, con, read, q):
    """An OMPL state of ``q`` projected onto ``f = 0`` (Newton), and its values."""
    st = css.allocState()
    st.copy(np.asarray(q, dtype=float).tolist())
    if not con.project(st):
        raise PlanningError(
            "a start or goal state cannot be projected onto the path constraint",
            hint="start and end where the constraint holds",
        )
    return st, read(st)


def _ends(checker, spec, rows, start, goal, time: float, seed):
    """``(q0, goal configurations, prepared pose goal or None, validity)``: the start and
    the goal checked against the checker and the constraint."""
    from ._goal_samples import prepare_goal
    from ._goals import is_goal_object

    q0 = spec.check_config(start, "start")
    if not checker.is_valid(q0) or not rows.within(q0):
        raise PlanningError(
            "start configuration is invalid or violates the path constraint",
            element="start",
            hint="start where the constraint holds, collision-free",
        )
    valid = lambda q: checker.is_valid(q) and rows.within(q)  # noqa: E731
    if is_goal_object(goal):
        prepared = prepare_goal(goal, checker, spec, valid, tolerance=1e-6, budget=0.25 * time,
                                rng=rng_from_seed(seed), seed=q0)  # fmt: skip
        goals = prepared.pool
    else:
        prepared = None
        qg = spec.check_config(goal, "goal")
        if not valid(qg):
            raise PlanningError(
                "goal configuration is invalid or violates the path constraint", element="goal",
                hint="choose a collision-free goal where the constraint holds",
            )  # fmt: skip
        goals = [qg]
    return q0, goals, prepared, valid


def plan_constrained(checker, start, goal, constraint: PathConstraint, *, planner="RRTConnect",
                     time: float = 5.0, seed=None, simplify: bool = True):  # fmt: skip
    """Plan with ``constraint`` held along the path (see the module notes).

    ``goal`` is a configuration or a pose goal (its IK solutions that meet the
    constraint are tried, nearest the start first). Returns a
    :class:`~cspace_ompl.planning.PlanResult` whose path is the dense
    interpolation of OMPL's solution, simplified (``simplifySolution``, which
    shortcuts along the manifold) within the time left; ``extra["constraint_error"]``
    is the largest ``‖f‖∞`` over it.
    """
    from .._ompl import ob, og, seed_ompl
    from ._goals import is_goal_object
    from ._registry import get_planner
    from ._result import PlanResult

    t_begin = _time.perf_counter()
    if not hasattr(checker, "group"):
        raise PlanningError("constrained planning needs a robot", hint="plan with a RobotChecker")
    rows = _Rows(checker, constraint)
    spec = checker.spec
    n = spec.n_coords
    q0, goals, prepared, valid = _ends(checker, spec, rows, start, goal, time, seed)
    if seed is not None:
        seed_ompl(seed)
    amb = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for i, (a, b) in enumerate(zip(*_ambient_bounds(spec))):
        bounds.setLow(i, a)
        bounds.setHigh(i, b)
    amb.setBounds(bounds)
    con = _ompl_constraint(rows, n)
    css = ob.ProjectedStateSpace(amb, con)
    csi = ob.ConstrainedSpaceInformation(css)
    ss = og.SimpleSetup(csi)
    read = lambda s: np.array([css.getValueAddressAtIndex(s, i) for i in range(n)])  # noqa: E731
    counter = {"n": 0}

    def is_valid(s) -> bool:
        counter["n"] += 1
        return bool(valid(spec.wrap(read(s))))

    ss.setStateValidityChecker(is_valid)

    s, q0_on = _on_manifold(css, con, read, q0)
    ss.getProblemDefinition().addStartState(s)
    g = ob.GoalStates(csi)
    # one goal state: PRM hangs on goals of several states (planning/_goals.py)
    gs, qg_on = _on_manifold(css, con, read, _lift(spec, goals[0], q0))
    g.addState(gs)
    ss.setGoal(g)
    info = get_planner(planner)
    ss.setPlanner(info.factory(csi))
    remaining = max(t_begin + time - _time.perf_counter(), 1e-3)
    t0 = _time.perf_counter()
    status = ss.solve(remaining)
    plan_time = _time.perf_counter() - t0
    if con.error is not None:  # the constraint is the library's own code: raised as itself
        err, con.error = con.error, None
        raise err
    exact = bool(ss.haveExactSolutionPath())
    path = np.empty((0, n))
    simplify_time = 0.0
    if exact or "Approximate" in status.asString():
        left = t_begin + time - _time.perf_counter()
        if exact and simplify and left > 0:
            # OMPL's shortcutting follows the manifold (csi interpolates on it)
            t1 = _time.perf_counter()
            ss.simplifySolution(left)
            simplify_time = _time.perf_counter() - t1
        opath = ss.getSolutionPath()
        opath.interpolate()
        states = [read(opath.getState(i)) for i in range(opath.getStateCount())]
        # The start and goal as given lie within the tolerances but not exactly on
        # f = 0: join them to their projections (a step of about 1e-3 or less),
        # checked like every other state below.
        if np.max(np.abs(states[0] - q0_on)) < 1e-9 and np.max(np.abs(q0_on - q0)) > 0:
            states.insert(0, q0)
        if exact and not is_goal_object(goal) and np.max(np.abs(qg_on - goals[0])) > 0:
            states.append(_lift(spec, goals[0], q0))
        path = spec.wrap(np.array(states))
        if exact and not all(valid(x) for x in _fine(spec, path)):
            exact = False
            status = _Status(status.asString() + " (a join to the start or goal leaves the "
                             "tolerances)")  # fmt: skip
    if exact and prepared is not None and not prepared.satisfied(path[-1]):
        exact = False
        status = _Status(status.asString() + " (last state misses the goal under the numpy FK)")
    extra = {"constraint_error": rows.max_error(path) if len(path) else None, "checker": checker}
    if exact:
        extra["goal_state"] = [float(x) for x in path[-1]]
        if prepared is not None:
            extra.update(prepared.report(path[-1]))
    return PlanResult(
        solved=exact,
        approximate=(not exact) and len(path) > 0,
        status=status.asString(),
        path=path,
        columns=spec.columns,
        length=spec.length(path) if len(path) else math.inf,
        plan_time_s=plan_time,
        simplify_time_s=simplify_time,
        total_time_s=_time.perf_counter() - t_begin,
        validity_checks=counter["n"],
        motion_checks=0,
        planner=info.name,
        metric="wrapped",
        seed=seed,
        spec=spec,
        extra=extra,
    )
