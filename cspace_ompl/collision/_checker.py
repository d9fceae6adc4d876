"""The FCL collision oracle for a robot in a world, as OMPL-ready checks.

:class:`RobotChecker` answers, for configurations of a planning group:

* :meth:`~RobotChecker.is_valid` / :meth:`~RobotChecker.is_valid_batch` -- in
  bounds, no robot geometry touching an obstacle, no self-collision between
  the checked link pairs;
* :meth:`~RobotChecker.check_motion` -- a whole edge, in one call;
* :meth:`~RobotChecker.clearance` -- distance to the obstacles (negative:
  penetration depth, where FCL can tell);
* :meth:`~RobotChecker.explain` -- which link hits what.

**Exactness.** Verdicts are FCL's. A conservative bounding-sphere prefilter
skips only (geometry, obstacle) and (geometry, geometry) pairs that provably
cannot touch: the geometry lies inside its bounding sphere and the obstacle
inside its axis-aligned box, so a sphere that misses the box misses the
obstacle. Every remaining pair goes to FCL's narrow phase.

**Edge resolution.** An edge is checked at states spaced so that no point of
the robot moves more than ``resolution`` metres (default 1 cm) between them,
bounded per segment by ``Σ r_i |Δq_i|``, where ``r_i`` bounds the distance
from joint i's axis to any point of the links it moves (``|Δq_i|`` itself for
prismatic joints and base translations). States are visited in bisection
order, which finds a collision soonest, and the check stops at the first one.
OMPL's default -- 1% of the space's extent -- is a C-space fraction blind to
link lengths; on a 7-DoF arm it lets paths clip obstacles.

**Skipping proven states.** The compiled edge check (fast mode, no SE(3)) does
not evaluate every one of those states: a free state's pair gaps (bounding
sphere, sphere cover or GJK lower bounds) divided by each shape's own motion
per step (``Σ r_gi |Δq_i|`` for that shape, and for a self pair only the joints
that move one shape against the other) prove its neighbours free, and they are
skipped. The verdict is still the one a state-by-state FCL check of the same
states gives; only the work shrinks (about 10x fewer evaluations on the perf
scenes' random edges).

**Threads.** Every public check holds the checker's lock (the FCL objects hold
the last transforms), so a checker shared by threads answers as it does alone;
see :mod:`cspace_ompl._threadsafe`. Threads that check in parallel
get no speed-up from sharing one: give each its own checker.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence

import numpy as np

from .._checks import (
    check_bool,
    check_instance,
    check_int,
    check_real,
    check_sequence,
    check_str,
)
from .._threadsafe import make_thread_safe
from ..errors import InputError, ModelError
from ..robot import JointGroup, Kinematics, RobotModel
from ._codes import CHECK_FREE, CHECK_UNSURE
from ._shapes import Shape, fcl_transform, shape_from_geometry
from ._world import World

__all__ = ["DEFAULT_RESOLUTION", "RobotChecker", "bisection_order"]

#: Largest robot-point displacement between checked states, in metres.
DEFAULT_RESOLUTION = 0.01

#: How states are decided: ``fast`` (compiled sphere tests, then FCL for the
#: undecided pairs), ``numpy`` (bounding-sphere prefilter in numpy, then FCL),
#: ``fcl`` (every pair to FCL: the exactness reference).
MODES = ("fast", "numpy", "fcl")

#: Above this many obstacles the numpy prefilter is replaced by FCL's broad phase.
_DENSE_PREFILTER_MAX = 256


def bisection_order(n: int) -> np.ndarray:
    """Indices 1..n in the order an edge is checked: the end, then halves.

    ``bisection_order(8)`` is ``[8, 4, 2, 6, 1, 3, 5, 7]``: every new state is
    as far as possible from those already checked. Results are cached (edges
    of the same length share them); treat them as read-only.
    """
    if type(n) is not int:  # the checker's own calls pass ints: no cost there
        n = check_int(n, "n")
    if n < 1:
        return np.zeros(0, dtype=int)
    return _bisection_order(n)


@functools.lru_cache(maxsize=8192)
def _bisection_order(n: int) -> np.ndarray:
    try:
        from ._provider import kernels

        out = kernels().bisection_order(n)
    except ImportError:  # pragma: no cover - numba is a dependency
        order, seen, intervals = [n], {0, n}, [(0, n)]
        while intervals:
            nxt = []
            for a, b in intervals:
                if b - a >= 2:
                    m = (a + b) // 2
                    if m not in seen:
                        seen.add(m)
                        order.append(m)
                    nxt.extend([(a, m), (m, b)])
            intervals = nxt
        out = np.array(order, dtype=int)
    out.setflags(write=False)
    return out


def _robot_shape(geom, padding: float, file, element) -> Shape:
    """:func:`shape_from_geometry`, with mesh files read through the model cache."""
    if geom.kind == "mesh" and getattr(geom, "mesh", None) is None:
        from ._modelcache import cached_mesh
        from ._shapes import shape_from_primitive

        mesh = cached_mesh(geom.filename, geom.size, file, element)
        padding = padding + getattr(geom, "padding", 0.0)  # a link's own (MoveIt link_padding)
        return shape_from_primitive("mesh", None, geom.origin, padding, mesh)
    return shape_from_geometry(geom, padding, file, element)


def _numbers(q, name: str) -> np.ndarray:
    """``q`` as a float array (as is when it is one); InputError when it is not numbers."""
    if type(q) is np.ndarray and q.dtype == np.float64:  # OMPL's callbacks: no cost
        return q
    try:
        return np.asarray(q, dtype=float)
    except (TypeError, ValueError, OverflowError):
        text = repr(q) if len(repr(q)) <= 60 else repr(q)[:57] + "..."
        raise InputError(
            f"configuration {name} {text} is not numbers", hint="give one value per coordinate"
        ) from None


def _acm_pairs(acm) -> set[frozenset]:
    """Allowed pairs from a MoveIt ACM ``{entry_names, entry_values}`` or a pair list."""
    if acm is None:
        return set()
    if isinstance(acm, Mapping):
        names = list(acm.get("entry_names", []))
        values = acm.get("entry_values", [])
        if len(values) != len(names):
            raise ModelError(
                f"allowed collision matrix has {len(names)} names but {len(values)} rows",
                element="allowed_collision_matrix",
                hint="give one row of entry_values per entry name",
            )
        out = set()
        for i, row in enumerate(values):
            row = row.get("enabled", row) if isinstance(row, Mapping) else row
            if len(row) != len(names):
                raise ModelError(
                    f"row {i} of the allowed collision matrix has {len(row)} "
                    f"values, expected {len(names)}",
                    element="allowed_collision_matrix",
                )
            for j, allowed in enumerate(row):
                if bool(allowed) and i != j:
                    out.add(frozenset((names[i], names[j])))
        return out
    entries = check_sequence(acm, "acm", what="pairs of link names")
    pairs = [check_sequence(p, "an acm entry", what="link names") for p in entries]
    for p in pairs:
        if not 1 <= len(p) <= 2:
            raise InputError(f"acm entry {p!r} is not a pair of link names", hint="give [a, b]")
        for name in p:
            check_str(name, "a link name in acm")
    return {frozenset(p) for p in pairs}


@make_thread_safe
class RobotChecker:
    """Validity and motion checks of a robot among obstacles, backed by FCL.

    Parameters
    ----------
    model : RobotModel
    world : World, optional
        The obstacles (default: none).
    joints : sequence of str, optional
        The planning group (default: every independent joint).
    fixed : mapping, optional
        Values of the joints outside the group.
    padding : float
        Safety margin (m) added to the robot's geometry.
    self_collision : bool
        Check self-collision (default True).
    srdf : Srdf or path, optional
        Its ``<disable_collisions>`` pairs are never checked.
    acm : mapping or iterable of pairs, optional
        Allowed collisions: a MoveIt matrix ``{entry_names, entry_values}`` or
        ``[(name, name), ...]``. Link–link entries skip self-collision pairs;
        link–obstacle entries skip that obstacle for that link.
    resolution : float
        Largest robot-point displacement (m) between checked states of an edge.

    Attributes
    ----------
    spec : Spec
        The planning group's configuration space (pass the checker to ``plan``).
    self_pairs : list of (str, str)
        The link pairs checked for self-collision.
    state_checks, motion_checks : int
        Counters of :meth:`is_valid` states and :meth:`check_motion` calls.
    """

    def __init__(
        self,
        model: RobotModel,
        world: World | None = None,
        *,
        joints: Sequence[str] | None = None,
        fixed: Mapping | None = None,
        padding: float = 0.0,
        self_collision: bool = True,
        srdf=None,
        acm=None,
        resolution: float = DEFAULT_RESOLUTION,
        mode: str = "fast",
        motion: str = "discrete",
    ) -> None:
        import fcl

        check_instance(model, RobotModel, "model")
        if world is not None:
            check_instance(world, World, "world")
        self_collision = check_bool(self_collision, "self_collision")
        if not isinstance(motion, str) or motion not in ("discrete", "exact"):
            raise InputError(f"unknown motion check {motion!r}", hint="use 'discrete' or 'exact'")
        self.motion = motion

        if not isinstance(mode, str) or mode not in MODES:
            raise InputError(
                f"unknown checker mode {mode!r}", hint=f"use one of {', '.join(MODES)}"
            )

        from .._ranges import check_resolution_reach, check_step

        padding = check_step(padding, "padding", floor=0, error=InputError, allow_zero=True)
        resolution = check_step(resolution, "resolution", floor=1e-6, error=InputError, unit=" m")
        self.model = model
        self.group = joints if isinstance(joints, JointGroup) else JointGroup(model, joints, fixed)
        self.spec = self.group.spec
        self.kin = Kinematics(model)
        self.world = world if world is not None else World()
        if not isinstance(self.world, World):
            raise InputError(
                f"world must be a World, got {type(self.world).__name__}",
                hint="RobotChecker(model, World([...]))",
            )
        # every checker of a world shares the world's lock with its edits: an edit
        # waits for the check in progress (see _world.py, "Edits and queries")
        self.__dict__["_check_lock"] = self.world._lock
        self._world_version = self.world.version
        self.resolution = float(resolution)
        self.padding = float(padding)
        # Robot geometry: one FCL object per URDF collision element.
        self.shapes: list[Shape] = []
        self.shape_link: list[int] = []
        self.shape_names: list[str] = []  # a link's name, or an attached object's
        for lname in self.kin.link_names:
            link = model.links[lname]
            for i, geom in enumerate(link.collisions):
                self.shapes.append(
                    _robot_shape(geom, padding, model.file, f"link '{lname}' collision {i}")
                )
                self.shape_link.append(self.kin.link_index[lname])
                self.shape_names.append(lname)
        self.objects = [fcl.CollisionObject(s.geometry, fcl.Transform()) for s in self.shapes]
        self._link_idx = np.array(self.shape_link, dtype=int)
        self._local = np.array([s.local for s in self.shapes]).reshape(-1, 4, 4)
        self._center = np.array([s.center for s in self.shapes]).reshape(-1, 3)
        self._radius = np.array([s.radius for s in self.shapes])
        self._request = fcl.CollisionRequest()
        self._fcl = fcl
        # Allowed collisions.
        srdf_obj = srdf
        if srdf is not None and not hasattr(srdf, "disabled"):
            from ..robot import parse_srdf

            srdf_obj = parse_srdf(srdf)
        allowed = _acm_pairs(acm)
        if srdf_obj is not None:
            if hasattr(srdf_obj, "for_model"):
                srdf_obj = srdf_obj.for_model(model)
            allowed |= {frozenset((a, b)) for a, b, _ in srdf_obj.disabled}
        self.allowed = allowed
        self._acm_names = {n for pair in allowed for n in pair}
        self._world_skip = self._world_skip_mask()
        self._self_collision = bool(self_collision)
        self.self_pairs, self._pair_shapes = self._self_collision_pairs(self_collision)
        from ._reach import motion_radii, point_chains

        self._shape_chains, reach = point_chains(self)
        self._reach = reach
        self._radii = motion_radii(self, reach)
        check_resolution_reach(self)
        self._rg, self._rp = self._shape_motion_radii()
        # attached objects (attach()) are shapes and pairs after the robot's own
        from ._attach import AttachState

        self._attach = AttachState(self)
        self._lo, self._hi = self._coordinate_bounds()
        # the compiled kernels take no quaternion factor (SE(3), SO(3))
        self._has_se3 = any(c.quaternion_slice is not None for c in self.spec.components)
        # per column: the motion bound's weight; a component's hypot pair (SE(2)'s
        # x, y) counts as one Euclidean step, flagged at its first column
        self._bound_radii = np.ascontiguousarray(self._radii, dtype=float)
        self._se2_yaw = np.full(self.spec.n_coords, -1, dtype=np.int64)
        for comp, sl in zip(self.spec.components, self.spec.slices):
            if comp.hypot_pair is not None:
                i, j = comp.hypot_pair
                self._se2_yaw[sl.start + i] = sl.start + j  # x column points at its y
        self.mode = mode
        self._fast = None
        if mode == "fast":
            from ._fast import FastPath, fast_path_available

            if fast_path_available():
                self._fast = FastPath(self)
            else:  # pragma: no cover - numba is a dependency
                self.mode = "numpy"
        self.state_checks = 0
        self.state_evals = 0
        self.motion_checks = 0

    def __reduce__(self):
        """Pickle as a recipe (model, group, world, settings, attachments): the copy is
        rebuilt from the disk model cache (:mod:`._replica`), its counters at zero."""
        from ._replica import checker_from_recipe, checker_recipe

        return checker_from_recipe, (checker_recipe(self),)

    @property
    def motion_radii(self) -> np.ndarray:
        """Per group coordinate, metres of robot-point motion per unit of it (d,).

        The ``r_i`` of the motion bound ``Σ r_i |Δq_i|``; the planners' default
        step (``planning._defaults.default_range``) is set from them.
        """
        out = np.array(self._radii, dtype=float)
        out.setflags(write=False)
        return out

    # -- setup ------------------------------------------------------------------------
    def _world_skip_mask(self) -> np.ndarray:
        """(G, M) True where the ACM allows robot shape g to touch obstacle m (a view
        of ``_wskip``, whose spare columns take obstacles added to the world)."""
        M = len(self.world)
        self._wskip = np.zeros((len(self.shapes), M + max(8, M // 4)), dtype=bool)
        for m in range(M):
            self._wskip[:, m] = self._skip_column(self.world.names[m])
        return self._wskip[:, :M]

    def _skip_column(self, name: str) -> np.ndarray:
        """(G,) True where the ACM allows shape g to touch the obstacle ``name``."""
        if name not in self._acm_names:
            return np.zeros(len(self.shapes), dtype=bool)
        return np.array([frozenset((n, name)) in self.allowed for n in self.shape_names], bool)

    # -- the live world ---------------------------------------------------------------
    def _sync_world(self) -> None:
        """Take in the world's edits since the last check: the ACM columns and the
        fast path's rows of the edited obstacles only (see ``World.changes_since``)."""
        w = self.world
        with w._lock:
            rows = w.changes_since(self._world_version)
            M = len(w)
            if M > self._wskip.shape[1]:
                grown = np.zeros((len(self.shapes), M + max(16, M // 2)), dtype=bool)
                grown[:, : self._wskip.shape[1]] = self._wskip
                self._wskip = grown
            for r in range(M) if rows is None else rows:
                if r < M:
                    self._wskip[:, r] = self._skip_column(w.names[r])
            self._world_skip = self._wskip[:, :M]
            if self._fast is not None:
                self._fast.refresh_obstacles(self, rows)
            self._world_version = w.version

    @property
    def world_version(self) -> int:
        """The world version this checker's last check saw (``world.version`` is now)."""
        return self._world_version

    @property
    def scene_version(self) -> tuple[int, int]:
        """``(world.version, attachments version)``: what the checker checks against.

        It changes with every world edit and every :meth:`attach` or :meth:`detach`.
        A result records it when it is planned (``res.extra["scene_version"]``), and
        :meth:`PlanResult.trajectory` refuses to re-check a path of another scene."""
        return (self.world.version, self._attach.version)

    def pinned(self, what: str = "a query"):
        """A context that refuses world edits while it runs (see ``World.pinned``);
        ``plan()`` and ``validate_path`` use it. Yields the world version, synced."""
        if self._world_version != self.world.version:
            with self.world._lock:
                self._sync_world()
        return self.world.pinned(what)

    def attach(self, name_or_shape, link: str, q=None, pose_in_link=None, touch_links=()):
        """Attach an object to ``link``: it moves with the link from the next check on.

        Parameters
        ----------
        name_or_shape : str or Obstacle
            The name of a world obstacle (taken out of the world), or an Obstacle.
        link : str
            A link of the robot.
        q : (d,) array, optional
            The configuration at which the object's world pose (the obstacle's
            pose) is fixed to the link, as when a gripper closes on a part:
            ``pose_in_link = T_link(q)⁻¹ · pose``.
        pose_in_link : (4, 4) array, optional
            The object's pose in the link's frame instead (its own pose is then
            ignored). Give ``q`` or ``pose_in_link``.
        touch_links : sequence of str
            Links it may touch besides ``link``.

        The object is robot geometry from then on (the checker's ``padding``):
        checked against the world and against every link except ``link``,
        ``touch_links`` and the links that never move against ``link``, as
        MoveIt does. The configuration space does not change. Returns the
        object's pose in the link frame (4, 4).

        Raises
        ------
        InputError
            An unknown link or obstacle, a name in use, neither or both of ``q``
            and ``pose_in_link``.
        WorldBusyError
            A query is using the world.
        """
        from ._attach import attach

        with self.world._lock:
            return attach(self, name_or_shape, link, q, pose_in_link, touch_links)

    def detach(self, name: str, q=None, back_to_world: bool = True):
        """Detach the object ``name`` (attached with :meth:`attach`).

        With ``back_to_world`` it becomes a world obstacle again, at its pose at
        configuration ``q`` (required then); else it is dropped. Returns the
        object as an Obstacle: posed in the world, or (dropped) in the link frame.
        """
        from ._attach import detach

        with self.world._lock:
            return detach(self, name, q, back_to_world)

    @property
    def attached(self) -> dict:
        """The objects attached with :meth:`attach`: name → ``(link, pose_in_link (4,
        4), touch_links)`` (a copy)."""
        return self._attach.summary()

    def _self_collision_pairs(self, enabled: bool):
        self._moves_with = {}
        if not enabled:
            return [], np.zeros((0, 2), dtype=int)
        from ..robot import adjacent_link_pairs

        model, kin = self.model, self.kin
        adjacent = adjacent_link_pairs(model, {kin.link_names[i] for i in self.shape_link})
        moving = set(self.group.joints) | {
            m for m in model.mimic_joints if model.mimic_resolution(m)[0] in self.group.joints
        }
        from .._ranges import check_pair_count, nearest_moving_joint

        # Two links move against each other iff a moving joint lies on the path
        # between them, i.e. iff their nearest moving ancestor joints differ.
        moves_with = nearest_moving_joint(model.joints, moving)
        self._moves_with = moves_with
        links_with_geom = sorted({self.shape_link[g] for g in range(len(self.shapes))})
        check_pair_count(len(links_with_geom))
        shapes_of: dict[int, list[int]] = {}
        for g, li in enumerate(self.shape_link):
            shapes_of.setdefault(li, []).append(g)
        pairs, shape_pairs = [], []
        for a_i, la in enumerate(links_with_geom):
            na = kin.link_names[la]
            for lb in links_with_geom[a_i + 1 :]:
                nb = kin.link_names[lb]
                if moves_with.get(na) == moves_with.get(nb):
                    continue  # their relative pose can never change
                key = frozenset((na, nb))
                if key in adjacent or key in self.allowed:
                    continue
                pairs.append((na, nb))
                shape_pairs.extend((x, y) for x in shapes_of[la] for y in shapes_of[lb])
        return pairs, np.array(shape_pairs, dtype=int).reshape(-1, 2)

    def _shape_motion_radii(self) -> tuple[np.ndarray, np.ndarray]:
        """The motion bound per robot shape, and per checked self pair (see ``_reach``)."""
        from ._reach import shape_motion_radii

        return shape_motion_radii(self, self._shape_chains)

    def _coordinate_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-column bounds of the group (±inf for angles and quaternion parts)."""
        lo, hi = self.spec.coordinate_bounds()
        return lo - 1e-9, hi + 1e-9

    def _in_bounds(self, Q: np.ndarray) -> np.ndarray:
        return np.all((Q >= self._lo) & (Q <= self._hi), axis=1)

    # -- geometry of states -------------------------------------------------------------
    def _full(self, Q: np.ndarray) -> np.ndarray:
        return self.group.full_from_group(Q)

    def shape_poses(self, Q: np.ndarray) -> np.ndarray:
        """World poses of every robot shape, (N, G, 4, 4), for group configurations (N, d)."""
        links = self.kin.link_poses(self._full(self._as_batch(Q)))
        return links[:, self._link_idx] @ self._local

    def _candidates(self, poses: np.ndarray):
        """Prefilter: which (state, shape, obstacle) and (state, pair) may touch."""
        centers = np.einsum("ngij,gj->ngi", poses[..., :3, :3], self._center) + poses[..., :3, 3]
        world_mask = None
        if len(self.world) and len(self.world) <= _DENSE_PREFILTER_MAX:
            lo, hi = self.world.aabb_lo, self.world.aabb_hi
            c = centers[:, :, None, :]
            gap = np.maximum(np.maximum(lo - c, c - hi), 0.0)
            d2 = np.einsum("ngmk,ngmk->ngm", gap, gap)
            world_mask = d2 <= (self._radius[None, :, None] ** 2) * (1 + 1e-9) + 1e-12
            world_mask &= ~self._world_skip[None]
        pair_mask = None
        if len(self._pair_shapes):
            a, b = self._pair_shapes[:, 0], self._pair_shapes[:, 1]
            d = np.linalg.norm(centers[:, a] - centers[:, b], axis=-1)
            pair_mask = d <= (self._radius[a] + self._radius[b]) * (1 + 1e-9) + 1e-12
        return world_mask, pair_mask

    def _state_free(self, poses_n, world_row, pair_row, qt=None) -> bool:
        """FCL narrow phase for one state, only on the prefilter's candidates.

        Shapes are placed from 4x4 ``poses_n`` (G, 4, 4), or from ``qt`` (G, 7):
        quaternion (w, x, y, z) and translation, which FCL takes three times faster.
        """
        fcl = self._fcl
        placed = set()

        def place(g):
            if g not in placed:
                obj = self.objects[g]
                if qt is not None:
                    obj.setQuatRotation(qt[g, :4])
                    obj.setTranslation(qt[g, 4:])
                else:
                    obj.setTransform(fcl_transform(poses_n[g]))
                placed.add(g)

        if len(self.world):
            if world_row is not None:
                gs, ms = np.nonzero(world_row)
                from ._cloud_check import collides_row

                for g, m in zip(gs.tolist(), ms.tolist()):
                    place(g)
                    if collides_row(self, g, m):  # fcl.collide, or a point cloud's elements
                        return False
            else:  # many obstacles: FCL's broad phase over the cached world tree
                from ._cloud_check import cloud_rows, collides_row

                clouds = cloud_rows(self.world)  # not in the broad phase
                for g in range(len(self.objects)):
                    place(g)
                    cdata = fcl.CollisionData(self._request, fcl.CollisionResult())
                    self.world.manager.collide(self.objects[g], cdata, fcl.defaultCollisionCallback)
                    if cdata.result.is_collision and not self._skip_all_hits(g):
                        return False
                    for m in clouds:
                        if not self._world_skip[g, m] and collides_row(self, g, m):
                            return False
        if pair_row is not None:
            for k in np.nonzero(pair_row)[0].tolist():
                a, b = self._pair_shapes[k]
                place(a)
                place(b)
                if fcl.collide(
                    self.objects[a], self.objects[b], self._request, fcl.CollisionResult()
                ):
                    return False
        return True

    def _skip_all_hits(self, g: int) -> bool:
        """With the broad phase: re-check a hit pairwise if the ACM allows some obstacles."""
        if not self._world_skip[g].any():
            return False
        from ._cloud_check import collides_row

        for m in np.nonzero(~self._world_skip[g])[0].tolist():
            if collides_row(self, g, m):
                return False
        return True

    # -- public checks -----------------------------------------------------------------------
    def _edge_args(self, q1, q2) -> None:
        """Refuse edge endpoints that are not two (d,) configurations (no broadcasting)."""
        d = (self.spec.n_coords,)
        if np.shape(_numbers(q1, "q1")) != d or np.shape(_numbers(q2, "q2")) != d:
            raise InputError(
                f"edge endpoints have shapes {np.shape(q1)} and {np.shape(q2)}, expected {d} "
                f"for joints {list(self.spec.columns)}",
                hint="give two configurations of one value per planning coordinate",
            )

    def _as_batch(self, q) -> np.ndarray:
        Q = _numbers(q, "q")
        Q = np.atleast_2d(Q)
        if Q.ndim != 2 or Q.shape[1] != self.spec.n_coords:
            raise InputError(
                f"configuration has shape {np.shape(q)}, expected ({self.spec.n_coords},) for "
                f"joints {list(self.spec.columns)}",
                hint="give one value per planning coordinate",
            )
        return Q

    def _config(self, q, method: str, batch: str | None = None) -> np.ndarray:
        """``q`` as one configuration (d,), C-contiguous. A 2-D batch is refused (it was
        answered for its first row only), naming ``batch``, the method for batches."""
        d = self.spec.n_coords
        try:
            Q = np.ascontiguousarray(q, dtype=float)
        except (TypeError, ValueError, OverflowError):
            Q = None
        if Q is not None and Q.ndim == 2:
            hint = (
                f"use {batch}(Q) for (N, {d}) batches"
                if batch
                else f"call {method}(q) once per configuration (row) of the batch"
            )
            raise InputError(
                f"{method}() takes one configuration of shape ({d},), got a batch of shape "
                f"{Q.shape}",
                hint=hint,
            )
        if Q is not None and Q.ndim == 0 and d == 1:  # a scalar for a one-joint group
            Q = Q.reshape(1)
        if Q is None or Q.shape != (d,):
            raise InputError(
                f"configuration has shape {np.shape(q) if Q is not None else '?'}, expected "
                f"({d},) for joints {list(self.spec.columns)}",
                hint="give one value per planning coordinate",
            )
        return Q

    def is_valid(self, q) -> bool:
        """Is configuration ``q`` (shape (d,)) in bounds and collision-free?

        One configuration only: a batch (N, d) raises :class:`InputError` (use
        :meth:`is_valid_batch`).
        """
        q = self._config(q, "is_valid", "is_valid_batch")
        if self._world_version != self.world.version:  # the world was edited
            self._sync_world()
        fast = self._fast
        if fast is not None and self.shapes:  # one compiled call
            self.state_checks += 1
            code = fast.check_state(q)
            if code == CHECK_UNSURE:
                return self._state_free(None, fast.wc0, fast.pc0, fast.qts0)
            return code == CHECK_FREE
        return bool(self.is_valid_batch(q[None])[0])

    def is_valid_batch(self, Q) -> np.ndarray:
        """Validity of many configurations at once, (N, d) → (N,) bool.

        Kinematics and the sphere tests run on the whole batch in one compiled
        call; FCL sees only the pairs they leave undecided.
        """
        if self._world_version != self.world.version:  # the world was edited
            self._sync_world()
        Q = self._as_batch(Q)
        self.state_checks += len(Q)
        finite = np.all(np.isfinite(Q), axis=1)
        ok = finite & self._in_bounds(np.where(np.isfinite(Q), Q, 0.0))
        idx = np.nonzero(ok)[0]
        if len(idx) == 0 or not self.shapes:
            return ok
        verdicts = self._decide(Q[idx], stop_at_hit=False)
        ok[idx] = verdicts
        return ok

    def _decide(self, Q: np.ndarray, stop_at_hit: bool) -> np.ndarray:
        """Verdicts for in-bounds states; with ``stop_at_hit`` stop at the first invalid.

        Returns a bool array; with ``stop_at_hit`` only its ``.all()`` is meaningful.
        """
        out = np.ones(len(Q), dtype=bool)
        if self.mode == "fast":
            from ._codes import HIT, UNSURE

            count, status, wc, pc, poses = self._fast.classify(Q, stop_at_hit)
            if stop_at_hit and count and status[count - 1] == HIT:
                out[:] = False
                return out
            st = status[:count]
            out[:count][st == HIT] = False
            fast = self._fast
            qts, clouds = fast.qts, list(fast._cloud_of)
            for k in np.flatnonzero(st == UNSURE).tolist():
                if clouds and wc[k][:, clouds].any():
                    # a cloud's undecided elements are listed for one state at a time:
                    # that state again, alone, then FCL on its list
                    code = fast.check_state(np.ascontiguousarray(Q[k]))
                    free = code == CHECK_FREE or (
                        code == CHECK_UNSURE
                        and self._state_free(None, fast.wc0, fast.pc0, fast.qts0)
                    )
                else:
                    free = self._state_free(None, wc[k], pc[k], qts[k])
                if not free:
                    out[k] = False
                    if stop_at_hit:
                        return out
            return out
        poses = self.shape_poses(Q)
        if self.mode == "fcl":
            wmask = (
                np.ones((len(Q), len(self.shapes), len(self.world)), dtype=bool)
                & ~self._world_skip[None]
            )
            pmask = np.ones((len(Q), len(self._pair_shapes)), dtype=bool)
        else:
            wmask, pmask = self._candidates(poses)
        for k in range(len(Q)):
            if not self._state_free(
                poses[k], None if wmask is None else wmask[k], None if pmask is None else pmask[k]
            ):
                out[k] = False
                if stop_at_hit:
                    return out
        return out

    def motion_bound(self, q1, q2, metric: str = "wrapped") -> float:
        """Upper bound (m) on how far any robot point moves along the edge q1 → q2.

        ``Σ r_i |Δq_i|`` over the group's coordinates, where ``Δq_i`` follows the
        planning metric's interpolation (the long way round for the naive twin)
        and SE(3) rotations count their rotation angle.
        """
        self._edge_args(q1, q2)
        q1 = np.ascontiguousarray(q1, dtype=float)  # the AOT kernels take C arrays only
        q2 = np.ascontiguousarray(q2, dtype=float)
        if self._fast is not None and not self._has_se3:
            return self._fast.edge_bound(
                q1, q2, self._bound_radii, self._fast.angle_mask, self._se2_yaw, metric == "naive"
            )
        return self.spec.reach_bound(q1, q2, self._radii, metric)

    def motion_states(self, q1, q2, metric: str = "wrapped") -> np.ndarray:
        """The states checked on the edge q1 → q2 (excluding q1), in checking order."""
        bound = self.motion_bound(q1, q2, metric)
        n = max(1, math.ceil(bound / self.resolution - 1e-9))
        ts = bisection_order(n) / n
        if self._fast is not None and not self._has_se3:
            return self._fast.interpolate_edge(
                np.ascontiguousarray(q1, dtype=float),
                np.ascontiguousarray(q2, dtype=float),
                ts,
                self._fast.angle_mask,
                metric == "naive",
            )
        return self.spec.interpolate(q1, q2, ts, metric).reshape(len(ts), -1)

    def check_motion(self, q1, q2, metric: str = "wrapped") -> bool:
        """Is the edge from ``q1`` to ``q2`` collision-free at the checker's resolution?

        The start ``q1`` is assumed valid (OMPL's convention); the end and the
        intermediate states are checked, in bisection order, stopping at the
        first invalid one.
        """
        if self._world_version != self.world.version:  # the world was edited
            self._sync_world()
        self._edge_args(q1, q2)
        if self.motion == "exact":
            return self.check_motion_exact(q1, q2, metric)
        self.motion_checks += 1
        if self._fast is not None and not self._has_se3 and self.shapes:
            return self._check_motion_fast(q1, q2, metric)
        states = self.motion_states(q1, q2, metric)
        if not np.all(self._in_bounds(states)):
            return False
        self.state_checks += len(states)
        if not self.shapes:
            return True
        if self.mode == "fast":
            return bool(self._decide(states, stop_at_hit=True).all())
        # FK and the prefilter in chunks: small first, so early exits stay cheap.
        start, chunk = 0, 8
        while start < len(states):
            block = states[start : start + chunk]
            if not self._decide(block, stop_at_hit=True).all():
                return False
            start += chunk
            chunk *= 4
        return True

    def check_motion_dense(
        self, q1, q2, metric: str = "wrapped", joint_step: float = 0.005
    ) -> bool:
        """:meth:`check_motion` at the states :func:`~cspace_ompl.scene.validate_path`
        re-checks: ``n = max(ceil(bound / resolution), ceil(max_i |Δq_i| / joint_step))``
        states ``k/n`` (k = 1..n), so an edge this approves also passes that dense
        re-check. The path shortener accepts its shortcuts with it: a shortcut hugs the
        obstacles it cuts past, where the 1 cm states of :meth:`check_motion` alone can
        step over a corner. Same skipping and the same FCL verdicts as check_motion.
        """
        self._edge_args(q1, q2)
        joint_step = check_real(joint_step, "joint_step", lo=1e-9)
        if self._world_version != self.world.version:  # the world was edited
            self._sync_world()
        q1 = np.asarray(q1, dtype=float)
        q2 = np.asarray(q2, dtype=float)
        d = q2 - q1
        mask = np.asarray(self.spec.wrapped_mask, dtype=bool)
        if mask.any():
            from ..spaces._base import naive
            from ..topology import signed_arc, wrap

            if metric == "naive":
                d[mask] = naive(q2[mask]) - naive(q1[mask])
            else:
                d[mask] = signed_arc(wrap(q1[mask]), wrap(q2[mask]))
        coord = float(np.max(np.abs(d))) if d.size else 0.0
        bound = self.motion_bound(q1, q2, metric)
        if not (math.isfinite(bound) and math.isfinite(coord)):
            return False
        n = max(1, math.ceil(max(coord / joint_step, bound / self.resolution)))
        if (
            self.motion == "discrete"
            and self._fast is not None
            and not self._has_se3
            and self.shapes
            and bound > 0
        ):
            self.motion_checks += 1
            fast = self._fast
            res = bound / n  # the kernel then checks exactly the n states k/n
            naive = metric == "naive"
            code, evaluated = fast.check_edge(q1, q2, fast.radii, res, naive)
            self.state_checks += int(fast.counts[3])
            while code == CHECK_UNSURE:
                if not self._state_free(None, fast.wc0, fast.pc0, fast.qts0):
                    self.state_evals += evaluated
                    return False
                code, evaluated = fast.check_edge(
                    q1, q2, fast.radii, res, naive, int(fast.counts[2])
                )
            self.state_evals += evaluated
            return code == CHECK_FREE
        ts = np.arange(1, n + 1) / n
        states = np.asarray(self.spec.interpolate(q1, q2, ts, metric)).reshape(n, -1)
        self.motion_checks += 1
        self.state_checks += n
        return bool(self._in_bounds(states).all() and self._decide(states, True).all())

    def _check_motion_fast(self, q1, q2, metric: str) -> bool:
        """The compiled edge check: the same states and verdicts as checking
        :meth:`motion_states` one by one, but states that the clearance of an
        evaluated neighbour proves free are skipped (see ``_kernels.check_edge``)."""
        fast = self._fast
        naive = metric == "naive"
        radii, res = self._bound_radii, self.resolution
        code, evaluated = fast.check_edge(q1, q2, radii, res, naive)
        self.state_checks += int(fast.counts[3])
        while code == CHECK_UNSURE:  # FCL decides that state, then the check goes on
            if not self._state_free(None, fast.wc0, fast.pc0, fast.qts0):
                self.state_evals += evaluated
                return False
            code, evaluated = fast.check_edge(q1, q2, radii, res, naive, int(fast.counts[2]))
        self.state_evals += evaluated
        return code == CHECK_FREE

    def check_motion_exact(self, q1, q2, metric: str = "wrapped", floor: float = 1e-4) -> bool:
        """Certified edge check with no resolution: adaptive bisection on clearance.

        A segment is free when the bound on how far any robot point moves along
        it is below the sum of the clearances at its ends (Schwarzer, Saha and
        Latombe 2005); see :mod:`._exact_motion`. An edge that needs segments
        below ``floor`` metres of motion is refused. ``q1`` is assumed valid.
        """
        if self._world_version != self.world.version:  # the world was edited
            self._sync_world()
        from ._exact_motion import check_motion_exact

        self._edge_args(q1, q2)
        return check_motion_exact(self, q1, q2, metric, floor)

    def _clearance_lb(self, q: np.ndarray, margin: float = 1e-3) -> float:
        from ._exact_motion import clearance_lower_bound

        return clearance_lower_bound(self, q, margin)

    def _fcl_clearance(self, q: np.ndarray) -> float:
        from ._exact_motion import fcl_clearance

        return fcl_clearance(self, q)

    def explain(self, q) -> str | None:
        """Why ``q`` (shape (d,)) is invalid, in words (None if it is valid)."""
        hits = self.collisions(self._config(q, "explain"))
        return "; ".join(hits) if hits else None

    def collisions(self, q) -> list[str]:
        """Every reason ``q`` (shape (d,)) is invalid: bounds, link–obstacle and
        link–link contacts.

        Each reason is a ``str`` subclass with the parts as data (``kind``,
        ``links``, ``obstacle``; see :class:`~cspace_ompl.collision._diagnostics.Collision`).
        """
        if self._world_version != self.world.version:  # the world was edited
            self._sync_world()
        from ._diagnostics import collisions

        return collisions(self, self._config(q, "collisions"))

    def clearance(self, q) -> float:
        """Smallest distance (m) from the robot to any obstacle at ``q``.

        Negative when in collision: minus the largest penetration depth FCL's
        contact query reports (exact for primitive pairs; per-triangle for
        meshes). ``inf`` in an empty world. Self-collision is not included.
        One configuration (d,) only: a batch raises :class:`InputError`.
        """
        if self._world_version != self.world.version:  # the world was edited
            self._sync_world()
        from ._diagnostics import clearance

        return clearance(self, self._config(q, "clearance"))

    def reset_counters(self) -> None:
        self.state_checks = 0
        self.state_evals = 0
        self.motion_checks = 0
