"""Inverse kinematics on the project's own kinematics: :func:`ik` and :class:`IkSolver`.

Method: Levenberg–Marquardt (damped least squares with an adaptive damping) on
the compiled chain FK and geometric Jacobian of :mod:`._kernel`, from the seed
first and then from uniform random configurations of the group (random
restarts), every step clamped into the joint limits and workspace bounds.

Among equivalent solutions the one nearest the seed is returned:

* continuous joints (and SE(2) yaws) are wrapped to ``[-π, π)``, so a solution
  never "spins 2π" — on S¹ all its lifts are the same point;
* revolute joints whose range exceeds 2π (UR arms, ``±2π``) are shifted by the
  multiple of 2π that stays inside the limits and is nearest the seed (those
  are *different* configurations of an interval joint). Leaders of mimic joints
  are not shifted, since their followers would not follow by 2π.

Solutions are sorted by the true (wrapped) distance to the seed, and two count
as distinct when that distance exceeds ``distinct``.
"""

from __future__ import annotations

import numbers
import time as _time
from dataclasses import dataclass, field, replace

import numpy as np

from .._seeds import rng_from_seed
from ..errors import InputError
from ..robot import JointType
from ..robot._group import JointGroup
from ..robot._kinematics import Kinematics
from ..robot._model import RobotModel
from ._chain import chain_arrays, layout_for
from ._kernel import ORI_AXIS, ORI_FULL, ORI_NONE, group_errors, lm_solve
from ._target import AXES, PoseTarget, pose_errors

__all__ = ["IkResult", "IkSolution", "IkSolver", "ik"]

#: Weight (m/rad) of orientation rows against position rows in the solve.
ORIENTATION_WEIGHT = 0.3
#: rad (or m): how far inside its limits :meth:`IkSolver.interior` wants each joint
#: that moves the target (at most 5% of the joint's range).
LIMIT_MARGIN = 0.1
#: Longest step (in tangent coordinates) of one LM iteration.
MAX_STEP = 0.5
MAX_ITER = 100


@dataclass(frozen=True)
class IkSolution:
    """One IK solution.

    Attributes
    ----------
    q : ndarray, shape (d,)
        The group's configuration (columns of the group's spec).
    q_full : ndarray, shape (D,)
        The full configuration of the robot.
    position_error, orientation_error : float
        Under the project's numpy FK, m and rad (see :mod:`._target`).
    axis_errors : ndarray, shape (3,) or None
        Per-axis orientation errors, when the target has a full orientation.
    collision_free : bool or None
        None when no checker was used.
    """

    q: np.ndarray
    q_full: np.ndarray
    position_error: float
    orientation_error: float
    axis_errors: np.ndarray | None
    collision_free: bool | None = None

    def to_dict(self) -> dict:
        return {
            "q": [float(x) for x in self.q],
            "position_error": self.position_error,
            "orientation_error": self.orientation_error,
            "axis_errors": None if self.axis_errors is None else self.axis_errors.tolist(),
            "collision_free": self.collision_free,
        }


@dataclass
class IkResult:
    """What :func:`ik` returns; an unreachable pose is a result, not an exception.

    Attributes
    ----------
    status : str
        ``"solved"``, ``"unreachable"`` (no restart met the tolerances) or
        ``"in collision"`` (solutions met the pose, but none was collision-free).
    solutions : list of IkSolution
        Nearest the seed first; empty unless solved.
    best : IkSolution or None
        The configuration with the smallest error found, when not solved.
    columns : tuple of str
        Column names of ``q``.
    attempts : int
        Seeds tried.
    time_s : float
    """

    status: str
    solutions: list[IkSolution]
    columns: tuple[str, ...]
    attempts: int
    time_s: float
    best: IkSolution | None = None
    target: PoseTarget | None = field(default=None, repr=False)

    @property
    def success(self) -> bool:
        return self.status == "solved"

    @property
    def q(self) -> np.ndarray | None:
        """The first (nearest) solution, or None."""
        return self.solutions[0].q if self.solutions else None

    def to_dict(self) -> dict:
        return {
            "status": self.status,
            "success": self.success,
            "joint_names": list(self.columns),
            "solutions": [s.to_dict() for s in self.solutions],
            "best": None if self.best is None else self.best.to_dict(),
            "attempts": self.attempts,
            "time_s": self.time_s,
        }


def _group_of(robot, joints, fixed):
    """(model, group, checker or None, kinematics) of a model, group or checker."""
    if isinstance(robot, RobotModel):
        group = JointGroup(robot, joints, fixed)
        return robot, group, None, Kinematics(robot)
    if isinstance(robot, JointGroup):
        return robot.model, robot, None, Kinematics(robot.model)
    group = getattr(robot, "group", None)
    if isinstance(group, JointGroup) and callable(getattr(robot, "is_valid", None)):
        if joints is not None or fixed is not None:
            raise InputError(
                "joints/fixed are given by the checker",
                hint="build the RobotChecker with joints=... and fixed=... instead",
            )
        kin = getattr(robot, "kin", None) or Kinematics(group.model)
        return group.model, group, robot, kin
    raise InputError(
        f"cannot solve IK for {type(robot).__name__}",
        hint="pass a RobotModel (load_robot), a JointGroup or a RobotChecker",
    )


class IkSolver:
    """A prepared IK problem: one robot group, one target link, frame and tool point.

    Parameters
    ----------
    robot : RobotModel, JointGroup or RobotChecker
        With a checker, its group is solved for and its ``is_valid`` filters
        solutions (``check_collision``).
    target : PoseTarget
    joints, fixed : optional
        The group for a bare model (see :class:`~cspace_ompl.robot.JointGroup`).
    """

    def __init__(self, robot, target: PoseTarget, joints=None, fixed=None) -> None:
        from ._kernel import warm_up

        warm_up()  # the first call in a process compiles or loads the kernels
        self.model, self.group, self.checker, self.kin = _group_of(robot, joints, fixed)
        self.spec = self.group.spec
        self.layout = layout_for(self.model, self.group.joints)
        self._shiftable = self._shiftable_columns()
        self._index = np.ascontiguousarray(self.group.index, dtype=np.int64)  # group_errors
        self._base = np.ascontiguousarray(self.group.base, dtype=float)
        self._no_lo = np.full(len(self.layout.lo), -np.inf)  # kernel_errors: no clamping
        self._no_hi = np.full(len(self.layout.lo), np.inf)
        self.target: PoseTarget | None = None
        self.set_target(target)

    def set_target(self, target: PoseTarget) -> None:
        """Aim the solver at another target, reusing what depends only on the robot.

        The chains (and the limit margins) are rebuilt only when ``link`` or
        ``frame`` change; a new pose, tool point or tolerance costs a few µs
        instead of building a solver (``benchmarks/bench_ik.py`` measures both).
        """
        model = self.model
        for what, name in (("link", target.link), ("frame", target.frame)):
            if name is not None and name not in model.links:
                raise InputError(
                    f"{what} '{name}' is not a link of robot '{model.name}'",
                    element=what,
                    hint=f"choose from: {', '.join(sorted(model.links))}",
                )
        old = self.target
        if old is None or (old.link, old.frame) != (target.link, target.frame):
            self._link = chain_arrays(model, target.link, self.layout)
            self._frame = chain_arrays(model, target.frame, self.layout)
            if self.layout.ntan == 0 or not self._moves_target():
                raise InputError(
                    f"no joint of the group moves link '{target.link}' relative to "
                    f"'{target.frame or model.root}'",
                    hint="include the joints between them in the group",
                )
            self._margin_cols, self._margin_lo, self._margin_hi = self._limit_margins()
        self.target = target
        self._tool = np.ascontiguousarray(target.tool)
        self._pose = np.ascontiguousarray(target.matrix)
        if target.orientation is None:
            self._ori, self._axis = ORI_NONE, 0
        elif target.free_axis is not None:
            self._ori, self._axis = ORI_AXIS, AXES[target.free_axis]
        else:
            self._ori, self._axis = ORI_FULL, 0
        self._stop_p = 0.01 * target.position_tolerance
        self._stop_o = 0.01 * target.angle_tolerance
        # Per-axis tolerances are checked on the numpy FK; the kernel's angle bounds
        # every per-axis error only up to the largest tolerance (and then some).
        tol_o = np.atleast_1d(target.orientation_tolerance)
        self._angle_gate = 2.0 * float(np.max(tol_o)) if self._ori == ORI_FULL else np.inf
        if self._ori == ORI_AXIS:
            self._angle_gate = target.angle_tolerance

    def _moves_target(self) -> bool:
        return bool(np.any(self._link[6] >= 0) or np.any(self._frame[6] >= 0))

    def _limit_margins(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Group columns of the revolute/prismatic joints that move the target, with
        their limits pulled in by :data:`LIMIT_MARGIN` (for :meth:`interior`)."""
        to_col = {int(f): c for c, f in enumerate(self.group.index)}
        cols = set()
        for chain in (self._link, self._frame):
            for jt, qi, tc in zip(chain[0], chain[3], chain[6]):
                if jt in (1, 2) and tc >= 0 and int(qi) in to_col:
                    cols.add(to_col[int(qi)])
        out = []
        for comp, sl in zip(self.spec.components, self.spec.slices):
            limits = comp.scalar_limits
            if limits is not None and sl.start in cols:
                lower, upper = limits
                m = min(LIMIT_MARGIN, 0.05 * (upper - lower))
                out.append((sl.start, lower + m, upper - m))
        a = np.array(out, dtype=float).reshape(-1, 3)
        return a[:, 0].astype(np.int64), a[:, 1], a[:, 2]

    def interior(self, qg) -> bool:
        """Whether every limited joint that moves the target is at least
        :data:`LIMIT_MARGIN` (or 5% of its range) inside its limits. LM clamps steps
        into the limits, so IK solutions often sit on a limit, where half of the
        neighbourhood is out of bounds: a poor goal for a planner's goal tree."""
        v = np.asarray(qg, dtype=float)[self._margin_cols]
        return bool(np.all(v >= self._margin_lo) and np.all(v <= self._margin_hi))

    def _shiftable_columns(self) -> list[tuple[int, float, float]]:
        """(group column, lower, upper) of revolute joints with a range over 2π."""
        leaders = {self.model.mimic_resolution(n)[0] for n in self.model.mimic_joints}
        out = []
        for comp, sl in zip(self.spec.components, self.spec.slices):
            joint = self.model.joint_by_name.get(comp.name)
            limits = comp.scalar_limits
            if (
                limits is not None
                and joint is not None
                and joint.type == JointType.REVOLUTE
                and limits[1] - limits[0] > 2 * np.pi
                and comp.name not in leaders
            ):
                out.append((sl.start, *limits))
        return out

    # -- one solve -------------------------------------------------------------------
    def _run(self, q_full: np.ndarray) -> tuple[np.ndarray, float, float]:
        lay = self.layout
        q, ep, eo, _ = lm_solve(
            np.ascontiguousarray(q_full, dtype=float),
            self._link,
            self._frame,
            self._tool,
            self._pose,
            lay.ntan,
            lay.cvec,
            lay.cquat,
            lay.cq,
            lay.ct,
            lay.lo,
            lay.hi,
            self.target.position is not None,
            self._ori,
            self._axis,
            ORIENTATION_WEIGHT,
            self._stop_p,
            self._stop_o,
            MAX_ITER,
            MAX_STEP,
        )
        return q, ep, eo

    def kernel_errors(self, q_full: np.ndarray) -> tuple[float, float]:
        """Position and orientation errors of a full configuration under the compiled FK
        (no iteration: :func:`lm_solve` with ``max_iter = 0``)."""
        q = np.asarray(q_full, dtype=float)
        lay = self.layout
        _, ep, eo, _ = lm_solve(
            q, self._link, self._frame, self._tool, self._pose, lay.ntan, lay.cvec, lay.cquat,
            lay.cq, lay.ct, self._no_lo, self._no_hi,
            self.target.position is not None, self._ori, self._axis, ORIENTATION_WEIGHT,
            self._stop_p, self._stop_o, 0, MAX_STEP,
        )  # fmt: skip
        return ep, eo

    def solve_pose(
        self, q_full: np.ndarray, pose: np.ndarray, *, clamp: bool = True, max_iter: int = MAX_ITER
    ) -> tuple[np.ndarray, float, float]:
        """One Levenberg–Marquardt solve from the full configuration ``q_full`` toward
        ``pose`` (4, 4, in the target's frame), with the target's link, tool point,
        orientation mode and stopping tolerances: the seeded step of a Cartesian path
        (``cspace_ompl.cartesian``). No restarts, no wrapping, no collision check;
        ``clamp=False`` drops the joint limits (to tell a step that a limit blocks
        from one that no configuration meets).

        Returns
        -------
        q_full : ndarray, shape (D,)
        position_error, orientation_error : float
            Under the compiled FK (m, rad).
        """
        lay = self.layout
        lo, hi = (lay.lo, lay.hi) if clamp else (self._no_lo, self._no_hi)
        q, ep, eo, _ = lm_solve(
            np.ascontiguousarray(q_full, dtype=float), self._link, self._frame, self._tool,
            np.ascontiguousarray(pose, dtype=float), lay.ntan, lay.cvec, lay.cquat, lay.cq, lay.ct,
            lo, hi,
            self.target.position is not None, self._ori, self._axis, ORIENTATION_WEIGHT,
            self._stop_p, self._stop_o, max_iter, MAX_STEP,
        )  # fmt: skip
        return q, ep, eo

    def tool_pose(self, q_full: np.ndarray) -> np.ndarray:
        """The root-frame pose (4, 4) of the target's tool (link frame times offset) at
        the full configuration ``q_full``, from the compiled chain FK."""
        from ._kernel import chain_fk_jac

        q = np.ascontiguousarray(q_full, dtype=float)
        return chain_fk_jac(q, *self._link, self._tool, self.layout.ntan)[0]

    def group_errors(self, qg: np.ndarray) -> tuple[float, float]:
        """:meth:`kernel_errors` of a *group* configuration ``qg`` (d,), float64, in one
        compiled call (:func:`~._kernel.group_errors`): a goal region's hot path."""
        return group_errors(
            qg, self._index, self._base, self._link, self._frame, self._tool, self._pose,
            self.layout.ntan, self.target.position is not None, self._ori, self._axis,
        )  # fmt: skip

    def may_accept(self, ep: float, eo: float) -> bool:
        """False when the compiled errors already rule the target out (1% slack)."""
        return ep <= 1.01 * self.target.position_tolerance and eo <= 1.01 * self._angle_gate

    def _nearest(self, qg: np.ndarray, seed: np.ndarray) -> np.ndarray:
        qg = self.spec.wrap(qg)
        for col, lo, hi in self._shiftable:
            k = np.round((seed[col] - qg[col]) / (2 * np.pi))
            for kk in (k, k - 1, k + 1):
                v = qg[col] + 2 * np.pi * kk
                if lo <= v <= hi and abs(v - seed[col]) < abs(qg[col] - seed[col]):
                    qg[col] = v
        return qg

    def solution(self, qg: np.ndarray, collision_free: bool | None = None) -> IkSolution:
        """An :class:`IkSolution` of group configuration ``qg``, errors from numpy FK."""
        q_full = self.group.full_from_group(qg)
        ep, eo, per_axis = self.errors(q_full)
        return IkSolution(np.asarray(qg, float), q_full, ep, eo, per_axis, collision_free)

    def errors(self, q_full: np.ndarray) -> tuple[float, float, np.ndarray | None]:
        """Pose errors of a full configuration under the numpy FK (:mod:`._target`)."""
        poses = self.kin.link_poses(q_full)
        tool = poses[self.kin.link_index[self.target.link]] @ self.target.tool
        frame = (
            np.eye(4)
            if self.target.frame is None
            else poses[self.kin.link_index[self.target.frame]]
        )
        return pose_errors(self.target, tool, frame)

    def satisfied(self, qg) -> bool:
        """Whether group configuration ``qg`` meets the target within tolerance."""
        ep, eo, per_axis = self.errors(self.group.full_from_group(qg))
        return self.target.accepts(ep, eo, per_axis)

    def solve(
        self,
        seed=None,
        *,
        rng: np.random.Generator | None = None,
        n_solutions: int = 1,
        restarts: int = 100,
        time_limit: float | None = None,
        check_collision: bool = True,
        distinct: float = 0.05,
        is_valid=None,
    ) -> IkResult:
        """Solve from ``seed`` (group layout; default the group's held values), then
        from random restarts until ``n_solutions`` distinct solutions are found.

        ``restarts`` counts seeds after the first; ``time_limit`` (s) stops early.
        ``is_valid(q)`` (group layout), when given, filters solutions instead of
        the checker's own ``is_valid``.
        """
        t0 = _time.perf_counter()
        _check_count(n_solutions, "n_solutions", 1)
        _check_count(restarts, "restarts", 0)
        rng = np.random.default_rng() if rng is None else rng
        if seed is None:
            seed_g = self.group.group_from_full(self.group.base)
        else:
            seed_g = self.spec.check_config(seed, "seed")
        base = self.group.full_from_group(seed_g)
        valid = is_valid
        if valid is None and check_collision and self.checker is not None:
            valid = self.checker.is_valid
        found: list[IkSolution] = []
        best, best_err = None, np.inf
        collided = 0
        attempts = 0
        for attempt in range(restarts + 1):
            if time_limit is not None and attempt and _time.perf_counter() - t0 > time_limit:
                break
            attempts += 1
            start = base if attempt == 0 else self.group.full_from_group(self.spec.sample(rng))
            q, ep, eo = self._run(start)
            qg = self._nearest(self.group.group_from_full(q), seed_g)
            score = ep + ORIENTATION_WEIGHT * eo
            if score < best_err:
                best, best_err = qg, score
            if not self.may_accept(ep, eo):
                continue  # the kernel's own errors already rule it out
            if any(self.spec.distance(s.q, qg) <= distinct for s in found):
                continue
            # the filter before the numpy FK check: most rejected attempts skip it
            if valid is not None and not valid(qg):
                if not collided:  # "in collision" needs one that met the pose
                    sol = self.solution(qg)
                    collided += self.target.accepts(
                        sol.position_error, sol.orientation_error, sol.axis_errors
                    )
                continue
            sol = self.solution(qg)
            if not self.target.accepts(sol.position_error, sol.orientation_error, sol.axis_errors):
                continue
            if valid is not None:
                sol = replace(sol, collision_free=True)
            found.append(sol)
            if len(found) >= n_solutions:
                break
        found.sort(key=lambda s: float(self.spec.distance(s.q, seed_g)))
        if found:
            status = "solved"
        else:
            status = "in collision" if collided else "unreachable"
        return IkResult(
            status=status,
            solutions=found,
            columns=self.spec.columns,
            attempts=attempts,
            time_s=_time.perf_counter() - t0,
            best=None if found or best is None else self.solution(best),
            target=self.target,
        )


def _check_count(value, what: str, least: int) -> int:
    """An integer count of at least ``least`` (``n_solutions=0`` used to mean 1)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < least:
        raise InputError(
            f"{what} {value!r} must be an integer >= {least}", hint=f"give e.g. {what}={least + 1}"
        )
    return int(value)


def _target_from(link, pose, **kw) -> PoseTarget:
    if isinstance(pose, PoseTarget):
        return pose
    p = np.asarray(pose, dtype=float)
    if p.shape == (4, 4):
        from ..topology import quaternion_from_matrix

        return PoseTarget(link, p[:3, 3], quaternion_from_matrix(p[:3, :3]), **kw)
    if p.shape == (3,):
        return PoseTarget(link, p, None, **kw)
    if p.shape == (7,):
        return PoseTarget(link, p[:3], p[3:], **kw)
    raise InputError(
        f"pose has shape {p.shape}",
        hint="give a 4x4 matrix, a position (3,), [x, y, z, qx, qy, qz, qw] or a PoseTarget",
    )


def ik(
    robot,
    link: str,
    pose,
    *,
    seed=None,
    frame: str | None = None,
    offset=None,
    position_tolerance: float = 1e-3,
    orientation_tolerance=0.01,
    free_axis: str | None = None,
    parameterization: str = "rotation_vector",
    n_solutions: int = 1,
    restarts: int = 100,
    time_limit: float | None = None,
    check_collision: bool = True,
    rng: np.random.Generator | int | None = None,
    joints=None,
    fixed=None,
) -> IkResult:
    """Inverse kinematics of one link of a robot.

    Parameters
    ----------
    robot : RobotModel, JointGroup or RobotChecker
        A checker fixes the group and (with ``check_collision``) keeps only
        collision-free solutions.
    link : str
        The link to place (its tool point: the link frame times ``offset``).
    pose : array_like or PoseTarget
        A 4×4 pose, a position (3,) (position only), ``[x, y, z, qx, qy, qz, qw]``,
        or a :class:`PoseTarget` (then the keyword tolerances are ignored).
    seed : array_like, shape (d,), optional
        Where to start, in the group's columns; solutions nearest it come first.
    frame : str, optional
        The link the pose is expressed in (default: the root / world).
    position_tolerance, orientation_tolerance, free_axis, parameterization
        See :class:`PoseTarget`.
    n_solutions : int
        How many distinct solutions to look for (at least 1).
    restarts : int
        Random restarts after the seed (at least 0).
    rng : Generator or int, optional
        Randomness of the restarts: a Generator, or a seed from -2**63 to 2**64 - 1
        (:mod:`cspace_ompl._seeds`).

    Returns
    -------
    IkResult
        ``status == "unreachable"`` when no solution was found (never an exception).
    """
    if not isinstance(rng, np.random.Generator):
        rng = rng_from_seed(rng, "rng")  # any 64-bit seed, negative ones too
    target = _target_from(
        link,
        pose,
        position_tolerance=position_tolerance,
        orientation_tolerance=orientation_tolerance,
        free_axis=free_axis,
        frame=frame,
        offset=offset,
        parameterization=parameterization,
    )
    solver = IkSolver(robot, target, joints=joints, fixed=fixed)
    return solver.solve(
        seed,
        rng=rng,
        n_solutions=n_solutions,
        restarts=restarts,
        time_limit=time_limit,
        check_collision=check_collision,
    )
