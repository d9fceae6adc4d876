"""Time-optimal, collision-checked timing of planned paths with TOPP-RA.

:func:`retime` turns a path (waypoints joined by the planning metric's
interpolation) into a trajectory sampled every ``dt``:

1. **Timing coordinates** (:class:`~cspace_ompl.planning._timing.TimingMap`):
   continuous joints unwrapped along the geodesic route, SE(3) rotations as
   running body rotation vectors, so every edge is a straight line.
2. **Blends** (:class:`~cspace_ompl.planning._timing.BlendedPath`): each corner
   is cut by a quadratic Bézier inside half the shorter adjacent edge.
3. **Checked blends**: the whole blended path is re-checked with the robot
   checker at states no farther apart than its resolution (any robot point
   moves at most ``resolution`` between checked states, bounded by the
   checker's ``motion_bound`` applied to the largest coordinate rates of each
   piece). A blend that collides is halved, four times, then replaced by a
   stop at the waypoint, where the path is the checked polyline itself. A
   collision on a line piece means the path itself collides: an error.
4. **TOPP-RA** (``toppra``, imported here only) times each stop-to-stop part
   from rest to rest under per-coordinate velocity and acceleration limits, on
   a grid with every piece boundary. The motion is then evaluated *on the
   blended path* from the grid's constant-acceleration profile ``s(t)`` (not
   re-fitted by a spline in time), so it never leaves the checked curve.
5. **Limits hold on the samples**: TOPP-RA enforces the limits at grid points
   only, so the result is measured on the ``dt`` samples, the grid points and
   the grid midpoints, and the whole motion is slowed uniformly, ``t → k t``
   (velocities ÷ k, accelerations ÷ k²), until every velocity and every
   finite-difference velocity and acceleration is within its limit. The
   duration is rounded up to a whole number of ``dt`` by the same slowing, so
   samples are exactly ``dt`` apart and the last one is at ``t = duration``.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._checks import check_array, check_instance, check_str
from ..errors import TrajectoryError
from ..spaces import Spec
from ._limits import Limits, resolve_limits
from ._timing import BlendedPath, PartPath, TimingMap

__all__ = ["Trajectory", "check_dt", "retime", "spline_retime"]

#: Halvings of a colliding blend before it becomes a stop.
BLEND_HALVINGS = 4
#: Sample periods accepted (s). Finer ones are refused by the sample cap
#: (max_trajectory_samples) when the motion is long; a period over a minute is no
#: trajectory, and slowing a short motion to it overflows the accelerations (÷ k²).
DT_RANGE = (1e-9, 60.0)
#: Waypoints closer than this to the last one kept (timing coordinates, so in the
#: true metric: π and −π are one point of S¹) are merged before timing: TOPP-RA
#: needs grid steps above 1e-12, and such an edge moves the robot by nothing.
MERGE_TOLERANCE = 1e-9
#: Grid points per unit of path parameter on lines (at most GRID_LINE_MAX on a path's
#: lines in all), and per blend.
GRID_PER_UNIT = 40.0
GRID_LINE_MAX = 1500
GRID_PER_BLEND = 10


@dataclass
class Trajectory:
    """A timed motion, sampled every ``dt``.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times, ``t[k] = k·dt``, ``t[-1] = duration``.
    q, qd, qdd : ndarray, shape (n, d)
        Positions, velocities, accelerations in the spec's columns. Angles are
        unwrapped (continuous in time); an SE(3) quaternion's columns hold the
        quaternion and its time derivatives.
    columns : tuple of str
    duration, dt : float
    coords : list of str
        Timing coordinates (see :class:`~cspace_ompl.planning._timing.TimingMap`).
    x, xd, xdd : ndarray, shape (n, m)
        The motion in timing coordinates; limits apply to ``xd`` and ``xdd``.
    vmax, amax : ndarray, shape (m,)
    stops, blends : int
        Interior waypoints where the motion stops, and corners blended.
    states_checked : int
        States the collision re-check evaluated (0 without a checker).
    slowdown : float
        The uniform slowing ``k`` applied after TOPP-RA (≥ 1).
    retime_s : float
        Wall time of :func:`retime`.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    columns: tuple[str, ...]
    duration: float
    dt: float
    coords: list[str]
    x: np.ndarray = field(repr=False)
    xd: np.ndarray = field(repr=False)
    xdd: np.ndarray = field(repr=False)
    vmax: np.ndarray = field(repr=False)
    amax: np.ndarray = field(repr=False)
    stops: int = 0
    blends: int = 0
    states_checked: int = 0
    slowdown: float = 1.0
    retime_s: float = 0.0
    spec: object = field(default=None, repr=False)

    def write_moveit(self, path, wrap: bool = False) -> None:
        """Write a MoveIt ``RobotTrajectory`` YAML (see :mod:`._trajectory_io`)."""
        from ._trajectory_io import write_moveit

        write_moveit(self, path, wrap)

    def write_csv(self, path) -> None:
        """Write ``t, q…, qd…, qdd…`` as CSV."""
        from ._trajectory_io import write_csv

        write_csv(self, path)

    def write_figure(self, path, title: str = "", prismatic=()) -> None:
        """Plot position, velocity and acceleration per coordinate, limits dashed (PNG).

        ``prismatic``: names of prismatic joints, whose axes are in metres
        (the others of one coordinate are taken as angles, in radians).
        """
        from ._trajectory_io import write_figure

        write_figure(self, path, title, prismatic)

    def to_dict(self) -> dict:
        """The ``trajectory`` value of a ``plan --json`` row."""
        return {
            "t": [float(x) for x in self.t],
            "q": self.q.tolist(),
            "qd": self.qd.tolist(),
            "qdd": self.qdd.tolist(),
            "duration": float(self.duration),
            "dt": float(self.dt),
            "stops": int(self.stops),
            "blends": int(self.blends),
        }


class _Checker:
    """Dense re-checking of a blended path with a robot checker or a validity function."""

    def __init__(self, checker, tmap: TimingMap, resolution: float | None) -> None:
        robot = all(callable(getattr(checker, m, None)) for m in ("is_valid_batch", "motion_bound"))
        self.robot = checker if robot else None
        self.fn = None
        if self.robot is None and checker is not None:
            fn = getattr(checker, "is_valid", checker)
            self.fn = fn if callable(fn) else None
        self.tmap = tmap
        if resolution is None:
            resolution = getattr(self.robot, "resolution", 0.01)
        self.resolution = float(resolution)
        self.cache: dict[bytes, bool] = {}
        self.states = 0

    @property
    def active(self) -> bool:
        return self.robot is not None or self.fn is not None

    def _rate(self, path: BlendedPath, p: int, S: np.ndarray) -> float:
        """Bound on robot-point speed per unit of ``s`` on piece ``p`` (``S``: its
        largest coordinate rates, :meth:`BlendedPath.speed_bound`)."""
        if self.robot is None:
            return float(np.max(S))  # C-space step for a plain validity function
        if self.tmap.has_se3:  # lines only: the edge's exact chord bound
            q = self._configs(path, np.array([0.0, path.lengths[p]]), p)
            return self.robot.motion_bound(q[0], q[1]) / max(path.lengths[p], 1e-300)
        base = path.c0[p]
        return self.robot.motion_bound(base, base + S)

    def _configs(self, path: BlendedPath, sig: np.ndarray, p: int) -> np.ndarray:
        s = path.breaks[p] + sig
        pp = np.full(len(s), p)
        X, _, _ = path.evaluate(s, pp)
        z = np.zeros_like(X)
        q, _, _ = self.tmap.configs(X, z, z, path.seg[pp], path.X)
        return q

    def bad_pieces(self, path: BlendedPath) -> list[tuple[int, np.ndarray]]:
        """Pieces with an invalid state, each with one such state."""
        if not self.active:
            return []
        todo, states, owner = [], [], []
        rates = path.speed_bound()
        for p in range(len(path.lengths)):
            key = b"".join(
                a.tobytes() for a in (path.c0[p], path.c1[p], path.c2[p], path.lengths[p : p + 1])
            )
            if key in self.cache:
                if not self.cache[key]:
                    todo.append((p, key))
                continue
            reach = self._rate(path, p, rates[p]) * path.lengths[p]
            n = max(1, math.ceil(reach / self.resolution))
            sig = np.linspace(0.0, path.lengths[p], n + 1)
            states.append(self._configs(path, sig, p))
            owner.append(np.full(n + 1, p))
            todo.append((p, key))
        bad: dict[int, np.ndarray] = {}
        if states:
            Q = np.concatenate(states)
            own = np.concatenate(owner)
            self.states += len(Q)
            if self.robot is not None:
                ok = self.robot.is_valid_batch(Q)
            else:
                ok = np.array([bool(self.fn(self.tmap.spec.wrap(q))) for q in Q])
            for k in np.nonzero(~ok)[0]:
                bad.setdefault(int(own[k]), Q[k])
        out = []
        for p, key in todo:
            if key in self.cache and not self.cache[key]:
                out.append((p, None))
                continue
            self.cache[key] = p not in bad
            if p in bad:
                out.append((p, bad[p]))
        return out


def _topp(part: PartPath, vmax: np.ndarray, amax: np.ndarray):
    """TOPP-RA on one part: grid ``s`` and path speeds ``ṡ`` (rest to rest)."""
    from .._optional import require

    toppra = require("toppra", feature="timing a path (TOPP-RA)")
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    toppra.setup_logging("CRITICAL")
    per_unit = min(GRID_PER_UNIT, GRID_LINE_MAX / max(part.path.length, 1e-12))
    grid = part.gridpoints(per_unit, GRID_PER_BLEND)
    pc_v = constraint.JointVelocityConstraint(np.stack([-vmax, vmax], axis=1))
    pc_a = constraint.JointAccelerationConstraint(np.stack([-amax, amax], axis=1))
    inst = algo.TOPPRA([pc_v, pc_a], part, gridpoints=grid, solver_wrapper="seidel")
    _, sd, _ = inst.compute_parameterization(0.0, 0.0)
    if sd is None:
        raise TrajectoryError(
            "TOPP-RA found no feasible timing",
            hint="check that every velocity and acceleration limit is positive",
        )
    sd = np.maximum(np.asarray(sd, dtype=float), 0.0)
    sd[0] = sd[-1] = 0.0
    return grid, sd


@dataclass
class _Profile:
    """The piecewise constant-acceleration ``s(t)`` of all parts, end to end."""

    t0: np.ndarray  # interval start times
    s0: np.ndarray
    ds: np.ndarray
    sd0: np.ndarray
    u: np.ndarray  # s̈ on the interval
    dt: np.ndarray
    lo: np.ndarray  # piece range of the interval's part
    hi: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.t0[-1] + self.dt[-1]) if len(self.t0) else 0.0

    def evaluate(self, path: BlendedPath, T: np.ndarray):
        """``X, Ẋ, Ẍ`` and edge indices at times ``T`` (unslowed)."""
        i = np.clip(np.searchsorted(self.t0, T, side="right") - 1, 0, len(self.t0) - 1)
        tau = np.clip(T - self.t0[i], 0.0, self.dt[i])
        s = self.s0[i] + self.sd0[i] * tau + 0.5 * self.u[i] * tau**2
        s = np.clip(s, self.s0[i], self.s0[i] + self.ds[i])
        sd = np.maximum(self.sd0[i] + self.u[i] * tau, 0.0)
        p = np.clip(np.searchsorted(path.breaks, s, side="right") - 1, self.lo[i], self.hi[i])
        X, dX, ddX = path.evaluate(s, p)
        return X, dX * sd[:, None], dX * self.u[i][:, None] + ddX * (sd**2)[:, None], path.seg[p]


def _profile(path: BlendedPath, vmax, amax) -> _Profile:
    cols: dict[str, list] = {k: [] for k in ("s0", "ds", "sd0", "u", "dt", "lo", "hi")}
    for j in range(len(path.stops) - 1):
        if path.stops[j + 1] - path.stops[j] <= 1e-12:
            continue
        part = PartPath(path, j)
        grid, sd = _topp(part, vmax, amax)
        ds = np.diff(grid)
        x = sd**2
        cols["s0"].append(grid[:-1])
        cols["ds"].append(ds)
        cols["sd0"].append(sd[:-1])
        cols["u"].append((x[1:] - x[:-1]) / (2.0 * ds))
        cols["dt"].append(2.0 * ds / np.maximum(sd[:-1] + sd[1:], 1e-300))
        cols["lo"].append(np.full(len(ds), part.lo))
        cols["hi"].append(np.full(len(ds), part.hi))
    arr = {k: np.concatenate(v) for k, v in cols.items()}
    t0 = np.concatenate([[0.0], np.cumsum(arr["dt"])[:-1]])
    return _Profile(t0, **arr)


def _ratios(xd, xdd, vmax, amax) -> tuple[float, float]:
    return float(np.max(np.abs(xd) / vmax)), float(np.max(np.abs(xdd) / amax))


def _fd_ratios(x: np.ndarray, dt: float, vmax, amax) -> tuple[float, float]:
    if len(x) < 2:
        return 0.0, 0.0
    v = np.diff(x, axis=0) / dt
    rv = float(np.max(np.abs(v) / vmax))
    ra = float(np.max(np.abs(np.diff(v, axis=0)) / dt / amax)) if len(v) > 1 else 0.0
    return rv, ra


def check_dt(dt, what: str = "dt") -> float:
    """``dt`` as a float in :data:`DT_RANGE`, else a TrajectoryError naming ``what``."""
    lo, hi = DT_RANGE
    ok = isinstance(dt, (int, float, np.floating, np.integer)) and not isinstance(dt, bool)
    if not ok or not math.isfinite(float(dt)) or not lo <= float(dt) <= hi:
        raise TrajectoryError(
            f"{what} {dt!r} must be a sample period in [{lo:g}, {hi:g}] s",
            hint=f"e.g. {what} 0.01" if what.startswith("--") else "e.g. dt=0.01",
        )
    return float(dt)


def _clean(tmap: TimingMap, P: np.ndarray) -> np.ndarray:
    """Merge near-duplicate waypoints: each one within :data:`MERGE_TOLERANCE` of the
    last one kept is dropped, except the last waypoint, which replaces the one kept
    before it (so the path still ends exactly at its goal)."""
    X = tmap.coords_from_path(P)
    if len(P) < 2:
        return P
    step = np.linalg.norm(np.diff(X, axis=0), axis=1)
    if np.all(step > MERGE_TOLERANCE):  # the usual case: nothing to merge
        return P
    keep = [0]
    for i in range(1, len(P)):
        if np.linalg.norm(X[i] - X[keep[-1]]) > MERGE_TOLERANCE:
            keep.append(i)
    if keep[-1] != len(P) - 1:
        if len(keep) > 1:
            keep[-1] = len(P) - 1
        else:  # every waypoint on the start: the start alone
            return P[:1]
    return P[keep]


def _check_samples(n: int, duration: float, dt: float) -> None:
    """Refuse a trajectory of more than ``max_trajectory_samples`` samples before any
    array of that size exists."""
    from .._limits import get_limit, limit_hint

    cap = get_limit("max_trajectory_samples")
    if not n <= cap:
        raise TrajectoryError(
            f"the trajectory would have {n:.4g} samples ({duration:.4g} s every {dt:g} s), "
            f"over max_trajectory_samples = {cap:.0f}",
            element="trajectory",
            hint="give a larger dt (--dt) or higher limits, or "
            + limit_hint("max_trajectory_samples"),
        )


def _settle_blends(X: np.ndarray, alpha: np.ndarray, check: _Checker) -> BlendedPath:
    """The blended path whose dense re-check passes: colliding blends are halved
    :data:`BLEND_HALVINGS` times, then become stops. A collision on a line is an error."""
    for _ in range(2 * (BLEND_HALVINGS + 1) + 1):
        bpath = BlendedPath(X, alpha)
        bad = check.bad_pieces(bpath)
        if not bad:
            return bpath
        for p, q_bad in bad:
            k = int(bpath.corner[p])
            if k < 0:
                reason = check.robot.explain(q_bad) if check.robot is not None else "invalid"
                raise TrajectoryError(
                    f"the path collides on its own edge {int(bpath.seg[p])} "
                    f"(waypoints {int(bpath.seg[p])} -> {int(bpath.seg[p]) + 1}): {reason}",
                    hint="re-plan, or validate the path with `cspace-ompl validate`",
                )
            alpha[k] = alpha[k] / 2.0 if alpha[k] > 0.5**BLEND_HALVINGS else 0.0
    raise TrajectoryError(  # pragma: no cover - every round halves or zeroes a blend
        "blends did not converge", hint="report this path"
    )


def _sample(prof: _Profile, bpath: BlendedPath, X: np.ndarray, dt: float, vmax, amax):
    """Samples every ``dt`` of the profile slowed by ``k`` (``t → k t``), the smallest
    ``k`` with a whole number of steps that keeps every sampled and finite-difference
    rate within its limit. Returns ``t, x, xd, xdd, seg, k``."""
    T0 = prof.duration
    mids = prof.t0 + 0.5 * prof.dt
    _, xd_g, xdd_g, _ = prof.evaluate(bpath, np.concatenate([prof.t0, mids, [T0]]))
    rv, ra = _ratios(xd_g, xdd_g, vmax, amax)
    k = max(1.0, rv, math.sqrt(ra))
    for _ in range(8):
        steps = k * T0 / dt
        _check_samples(steps + 1 if math.isfinite(steps) else math.inf, k * T0, dt)
        n = max(1, math.ceil(steps - 1e-9))
        t = np.arange(n + 1) * dt
        k = float(t[-1]) / T0
        x, xd, xdd, seg = prof.evaluate(bpath, np.minimum(t / k, T0))
        xd, xdd = xd / k, xdd / k**2
        x[0], x[-1] = X[0], X[-1]
        xd[0] = xd[-1] = 0.0
        seg[0], seg[-1] = 0, len(X) - 2
        rv, ra = _ratios(xd, xdd, vmax, amax)
        fv, fa = _fd_ratios(x, dt, vmax, amax)
        worst = max(rv, fv, math.sqrt(max(ra, fa)))
        if worst <= 1.0 + 1e-9:
            break
        k *= worst * (1.0 + 1e-6)
    return t, x, xd, xdd, seg, k


def retime(
    spec,
    path,
    *,
    checker=None,
    model=None,
    limits: Limits | Iterable[Limits] = (),
    scaling=None,
    dt: float = 0.01,
    metric: str = "wrapped",
    blend: bool = True,
    resolution: float | None = None,
) -> Trajectory:
    """Time a path: time-optimal under the limits, collision-checked, sampled every ``dt``.

    Parameters
    ----------
    spec : Spec
    path : array_like, shape (N, d)
        Waypoints in the spec's columns, joined by ``metric``'s interpolation.
    checker : RobotChecker or callable, optional
        Re-checks the blended path (see the module docstring); its ``model``
        supplies URDF velocity limits when ``model`` is not given.
    model : RobotModel, optional
    limits : Limits or iterable of Limits
        Merged in order over the URDF's velocity limits.
    scaling : float or (float, float), optional
        Velocity and acceleration scaling factors in [0, 1] (0 means 1).
    dt : float
        Sample period in seconds (default 0.01).
    metric : {"wrapped", "naive"}
    blend : bool
        Blend corners (default); False stops at every waypoint.
    resolution : float, optional
        Re-check resolution (default: the checker's).

    Returns
    -------
    Trajectory

    Raises
    ------
    TrajectoryError
        A missing limit or one out of range; ``dt`` outside :data:`DT_RANGE`; more
        samples than ``max_trajectory_samples``; a path that collides on one of its
        own edges.
    """
    t_begin = _time.perf_counter()
    check_instance(spec, Spec, "spec")
    path = check_array(path, "path", finite=False, error=TrajectoryError)
    check_str(metric, "metric", choices=("wrapped", "naive"))
    dt = check_dt(dt)
    if isinstance(limits, Limits):
        limits = [limits]
    tmap = TimingMap(spec, metric)
    if model is None:
        model = getattr(checker, "model", None)
    vmax, amax = resolve_limits(tmap.coords, model, list(limits), scaling)
    P = np.asarray(path, dtype=float)
    if P.ndim != 2 or P.shape[1] != spec.n_coords or len(P) == 0:
        raise TrajectoryError(
            f"path has shape {P.shape}, expected (N, {spec.n_coords}) for {list(spec.columns)}",
            hint="give at least one waypoint with one value per column",
        )
    P = _clean(tmap, P)
    X = tmap.coords_from_path(P)
    if len(P) == 1:
        z = np.zeros((1, spec.n_coords))
        zx = np.zeros((1, tmap.m))
        return Trajectory(
            np.zeros(1), P.copy(), z, z.copy(), spec.columns, 0.0, float(dt),
            [c for c, _ in tmap.coords], X, zx, zx.copy(), vmax, amax,
            retime_s=_time.perf_counter() - t_begin, spec=spec,
        )  # fmt: skip
    alpha = np.full(len(X), 1.0 if blend and not tmap.has_se3 else 0.0)
    check = _Checker(checker, tmap, resolution)
    bpath = _settle_blends(X, alpha, check)
    t, x, xd, xdd, seg, k = _sample(_profile(bpath, vmax, amax), bpath, X, float(dt), vmax, amax)
    duration = float(t[-1])
    q, qd, qdd = tmap.configs(x, xd, xdd, seg, X)
    return Trajectory(
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        columns=spec.columns,
        duration=duration,
        dt=float(dt),
        coords=[c for c, _ in tmap.coords],
        x=x,
        xd=xd,
        xdd=xdd,
        vmax=vmax,
        amax=amax,
        stops=len(bpath.stops) - 2,
        blends=int(np.sum(bpath.corner >= 0)),
        states_checked=check.states,
        slowdown=k,
        retime_s=_time.perf_counter() - t_begin,
        spec=spec,
    )


def spline_retime(
    spec, path, vmax: Sequence[float], amax: Sequence[float], dt: float = 0.01, metric="wrapped"
):
    """The common baseline: a cubic spline through the waypoints, timed by TOPP-RA.

    This is what peers do (toppra's ``SplineInterpolator`` over the waypoints,
    ``compute_trajectory``); the spline leaves the checked edges. Returns the
    sample times (n,) and configurations (n, d), for comparison only.
    """
    from .._optional import require

    toppra = require("toppra", feature="timing a path (TOPP-RA)")
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    toppra.setup_logging("CRITICAL")
    tmap = TimingMap(spec, metric)
    P = _clean(tmap, np.asarray(path, dtype=float))
    X = tmap.coords_from_path(P)
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(X, axis=0), axis=1))])
    ss = ss / ss[-1]
    spl = toppra.SplineInterpolator(ss, X, bc_type="clamped")
    vmax, amax = np.asarray(vmax, float), np.asarray(amax, float)
    inst = algo.TOPPRA(
        [
            constraint.JointVelocityConstraint(np.stack([-vmax, vmax], 1)),
            constraint.JointAccelerationConstraint(np.stack([-amax, amax], 1)),
        ],
        spl,
        parametrizer="ParametrizeConstAccel",
    )
    traj = inst.compute_trajectory(0.0, 0.0)
    if traj is None:
        raise TrajectoryError("TOPP-RA found no timing for the spline")
    T = float(traj.duration)
    dt = check_dt(dt)
    _check_samples(T / dt + 1, T, dt)
    t = np.linspace(0.0, T, max(2, math.ceil(T / dt) + 1))
    Xs = traj(t)
    seg = np.searchsorted(ss, np.interp(t, [0, T], [0, 1]), side="right") - 1
    seg = np.clip(seg, 0, len(X) - 2)
    z = np.zeros_like(Xs)
    q, _, _ = tmap.configs(Xs, z, z, seg, X)
    return t, q
