"""C-space maps of planar URDF arms on the torus :math:`T^n`, computed through FCL.

:func:`~cspace_ompl.geometry2d.arm_cspace_grid` builds the map of an
idealised arm (segments or capsules) analytically. :func:`urdf_arm_grid`
builds the same map from a URDF robot with the FCL checker a planner would
use (:class:`~cspace_ompl.collision.RobotChecker`), so the two can be
compared cell by cell, and so that any URDF geometry (boxes, meshes) gets a
C-space picture.

Obstacles are discs in the plane of motion. FCL is 3-D, so each disc
:math:`(c_x, c_y, r)` becomes an upright cylinder of radius :math:`r` along
z that covers the arm's whole height :math:`[z_{min}, z_{max}]` (from the
bounding spheres of its collision shapes). All joint axes are parallel to z,
so no point of the arm changes height and the arm meets the cylinder iff its
projection onto the plane meets the disc. For a capsule link of radius
:math:`\\rho` about a segment in the plane z = const, that projection is the
planar capsule, which is why the FCL map equals the analytic one up to
FCL's contact tolerance at the boundary.

Grid convention (that of :mod:`~cspace_ompl.geometry2d._components`): cell
:math:`(i_1, \\dots, i_n)` is the joint configuration :math:`q_k = 2\\pi i_k /
R`, in the URDF's joint order; True means in collision.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from cspace_ompl.errors import GeometryError

from ._arm_grid import ArmGrid, CircleObstacle, _obstacles_from_spec
from ._components import MAX_GRID_CELLS, check_grid_shape

if TYPE_CHECKING:
    from cspace_ompl.collision import RobotChecker
    from cspace_ompl.robot import RobotModel

__all__ = [
    "link_lengths_from_urdf",
    "link_radius_from_urdf",
    "urdf_arm_grid",
    "urdf_disc_checker",
]

_TWO_PI = 2.0 * np.pi
#: Configurations per ``is_valid_batch`` call: bounds the (N, G, 4, 4) pose arrays.
_CHUNK = 4096
_Z_AXIS = np.array([0.0, 0.0, 1.0])


def link_radius_from_urdf(model: RobotModel | RobotChecker) -> float:
    """The capsule radius of a URDF arm whose links are cylinders plus spheres.

    Parameters
    ----------
    model : RobotModel or RobotChecker
        A checker stands for its ``model``.

    Returns
    -------
    rho : float
        The common radius of every ``<collision>`` sphere and cylinder of the
        links moved by the arm's joints.

    Raises
    ------
    GeometryError
        A moving link has a box or mesh collision, radii differ (beyond a
        relative 1e-9), or no moving link has collision geometry; the message
        names the URDF file and the link.
    """
    model = _model_of(model)
    found: tuple[float, str] | None = None
    for lname in _moving_links(model):
        for i, geom in enumerate(model.links[lname].collisions):
            where = f"link '{lname}' collision {i}"
            if geom.kind not in ("sphere", "cylinder"):
                raise GeometryError(
                    f"is a {geom.kind}; a capsule link is built of cylinders and spheres only",
                    file=model.file,
                    element=where,
                    hint="model each link as a cylinder plus two end spheres, or use "
                    "urdf_arm_grid, which takes any geometry",
                )
            radius = float(geom.size[0])
            if found is None:
                found = (radius, where)
            elif not np.isclose(radius, found[0], rtol=1e-9, atol=0.0):
                raise GeometryError(
                    f"has radius {radius:g} but {found[1]} has {found[0]:g}; "
                    "the capsule radius must be the same everywhere",
                    file=model.file,
                    element=where,
                    hint="give every sphere and cylinder of the arm the same radius",
                )
    if found is None:
        raise GeometryError(
            "no link moved by a joint has collision geometry",
            file=model.file,
            element="links",
            hint="add <collision> cylinders and spheres to the arm's links",
        )
    return found[0]


def link_lengths_from_urdf(model: RobotModel | RobotChecker) -> np.ndarray:
    """Link lengths of a planar URDF arm, measured in the plane at q = 0.

    Parameters
    ----------
    model : RobotModel or RobotChecker
        A serial arm of n continuous joints about (parallel to) z.

    Returns
    -------
    lengths : ndarray, shape (n,)
        With :math:`p_k` the xy position of joint k's axis at q = 0,
        :math:`L_k = |p_{k+1} - p_k|` for :math:`k < n`, and :math:`L_n` the
        distance from :math:`p_n` to the farthest of: the fixed child frames
        of the last link (a tool frame), its collision sphere centres and its
        cylinders' axis ends.

    Raises
    ------
    GeometryError
        The robot is not a planar arm of continuous joints (see
        :func:`urdf_arm_grid`), or its last link has no extent.
    """
    model = _model_of(model)
    joints = _check_planar_arm(model, model.dof_joints)
    from cspace_ompl.robot import Kinematics

    kin = Kinematics(model)
    poses = kin.link_poses(np.zeros(model.spec.n_coords))
    axis_xy = np.array([poses[kin.link_index[model.joint_by_name[j].child], :2, 3] for j in joints])
    lengths = list(np.linalg.norm(np.diff(axis_xy, axis=0), axis=1))
    last = model.joint_by_name[joints[-1]].child
    points = []
    frames = [last] + [j.child for j in _fixed_descendants(model, last)]
    for lname in frames:
        pose = poses[kin.link_index[lname]]
        points.append(pose[:3, 3])
        for geom in model.links[lname].collisions:
            ends = [np.zeros(3)]
            if geom.kind == "cylinder":
                half = 0.5 * float(geom.size[1])
                ends = [np.array([0.0, 0.0, -half]), np.array([0.0, 0.0, half])]
            for e in ends:
                local = geom.origin[:3, :3] @ e + geom.origin[:3, 3]
                points.append(pose[:3, :3] @ local + pose[:3, 3])
    tip = float(max(np.linalg.norm(np.asarray(points)[:, :2] - axis_xy[-1], axis=1)))
    if tip <= 0.0:
        raise GeometryError(
            "the last link has no geometry or child frame away from its joint axis",
            file=model.file,
            element=f"link '{last}'",
            hint="add a collision shape or a fixed tool frame at the link's tip",
        )
    lengths.append(tip)
    return np.asarray(lengths, dtype=np.float64)


def urdf_arm_grid(
    model_or_checker: RobotModel | RobotChecker,
    obstacles: Sequence[CircleObstacle | Sequence[float]] = (),
    resolution: int = 100,
    *,
    chunk: int = _CHUNK,
    max_cells: int = MAX_GRID_CELLS,
) -> ArmGrid:
    """C-space map of a planar URDF arm among discs, every cell checked by FCL.

    Parameters
    ----------
    model_or_checker : RobotModel or RobotChecker
        The arm: n continuous joints whose axes are parallel to z (at q = 0,
        hence everywhere). A :class:`~cspace_ompl.robot.RobotModel` is checked
        without self-collision (like the analytic map: a planar arm's links
        are stacked in height) and without padding. A ``RobotChecker`` keeps
        its own world, padding, allowed collisions and self-collision pairs;
        its group must be all of the arm's joints.
    obstacles : sequence of CircleObstacle or (cx, cy, r), default ()
        Discs in the plane, added to the checker's world as upright
        cylinders covering the arm's height.
    resolution : int, default 100
        Cells per joint, R >= 2.
    chunk : int, default 4096
        Configurations per :meth:`~cspace_ompl.collision.RobotChecker.is_valid_batch`
        call (bounds the memory of the batched forward kinematics).
    max_cells : int, default :data:`~cspace_ompl.geometry2d.MAX_GRID_CELLS`

    Returns
    -------
    grid : ArmGrid
        ``occupancy[i_1, ..., i_n]`` is ``not is_valid((2π i_1/R, ...))``;
        ``lengths`` from :func:`link_lengths_from_urdf`; ``link_radius`` from
        :func:`link_radius_from_urdf` plus the checker's and its world's
        padding (NaN when the links are not capsules); ``base_blocked_by``
        lists the discs that cover joint 1's axis within that radius (empty
        if it is NaN).

    Raises
    ------
    GeometryError
        The robot is not such a planar arm (names the URDF and the joint),
        an obstacle is not a disc, or :math:`R^n >` ``max_cells``.

    Notes
    -----
    Exactness is FCL's: the map agrees with
    :func:`~cspace_ompl.geometry2d.arm_cspace_grid` away from the C-obstacle
    boundary; cells whose sample lies within FCL's tolerance of contact may
    differ. The cost is one FCL narrow-phase query per cell and nearby disc
    (tens of microseconds per cell); not thread-safe (it drives one checker).
    """
    model = _model_of(model_or_checker)
    if not isinstance(resolution, int | np.integer) or isinstance(resolution, bool):
        raise GeometryError(
            f"is {resolution!r}, expected an integer",
            element="resolution",
            hint="use an integer of at least 2 (e.g. 100)",
        )
    if not isinstance(chunk, int | np.integer) or isinstance(chunk, bool) or chunk < 1:
        raise GeometryError(f"is {chunk!r}", element="chunk", hint="use a positive integer")
    joints = _check_planar_arm(model, model.dof_joints)
    n, r = len(joints), int(resolution)
    check_grid_shape((r,) * n, max_cells=max_cells)
    circles = _discs_from_spec(obstacles)
    checker = urdf_disc_checker(model_or_checker, obstacles)
    # Padding the discs by p is, for a capsule against a disc, padding the links by p.
    padding = checker.padding + checker.world.padding
    occupancy = np.empty(r**n, dtype=bool)
    axis = _TWO_PI * np.arange(r) / r
    for lo in range(0, r**n, int(chunk)):
        flat = np.arange(lo, min(lo + int(chunk), r**n))
        cells = np.stack(np.unravel_index(flat, (r,) * n), axis=-1)
        occupancy[flat] = ~checker.is_valid_batch(axis[cells])
    try:
        rho = link_radius_from_urdf(model) + padding
    except GeometryError:
        rho = float("nan")
    blocked: tuple[int, ...] = ()
    if np.isfinite(rho):
        from cspace_ompl.robot import Kinematics

        kin = Kinematics(model)
        first = model.joint_by_name[joints[0]].child
        base = kin.link_poses(np.zeros(model.spec.n_coords))[kin.link_index[first], :2, 3]
        blocked = tuple(
            idx for idx, cx, cy, rad in circles if np.hypot(cx - base[0], cy - base[1]) <= rad + rho
        )
    return ArmGrid(occupancy.reshape((r,) * n), link_lengths_from_urdf(model), rho, blocked)


def urdf_disc_checker(
    model_or_checker: RobotModel | RobotChecker,
    obstacles: Sequence[CircleObstacle | Sequence[float]] = (),
) -> RobotChecker:
    """An FCL checker of a planar URDF arm among discs in its plane of motion.

    Parameters
    ----------
    model_or_checker : RobotModel or RobotChecker
        A model gets a checker without self-collision and without padding. A
        checker's world, padding, allowed collisions, self-collision pairs,
        edge resolution and checking mode are kept; its group must be all of the arm's joints.
    obstacles : sequence of CircleObstacle or (cx, cy, r), default ()
        Each disc becomes an upright cylinder ``disc_<index>`` covering the
        arm's height range :math:`[z_{min}, z_{max}]` with a margin of half
        that range (at least 1 cm) at both ends.

    Returns
    -------
    checker : RobotChecker
        Ready for :func:`cspace_ompl.plan` (``checker.spec`` is :math:`T^n`).
        The given checker itself when ``obstacles`` is empty.

    Raises
    ------
    GeometryError
        Not a planar arm of continuous joints about z (names the URDF and the
        joint), the checker's group is not the whole arm, or an obstacle is
        not a disc.
    """
    from cspace_ompl.collision import RobotChecker, World

    model = _model_of(model_or_checker)
    given = model_or_checker if isinstance(model_or_checker, RobotChecker) else None
    if given is not None and list(given.group.joints) != list(model.dof_joints):
        raise GeometryError(
            f"the checker plans for joints {list(given.group.joints)}, not for all of the "
            f"arm's joints {list(model.dof_joints)}",
            file=model.file,
            element="checker group",
            hint="build the RobotChecker without joints= (the whole arm)",
        )
    joints = _check_planar_arm(model, model.dof_joints)
    circles = _discs_from_spec(obstacles)
    base = given or RobotChecker(model, World(), self_collision=False)
    if not circles:
        return base
    z_lo, z_hi = _height_range(base, len(joints))
    existing = list(given.world.obstacles) if given is not None else []
    world = World(
        existing + _cylinders(circles, z_lo, z_hi, {o.name for o in existing}),
        padding=given.world.padding if given is not None else 0.0,
    )
    if given is None:
        return RobotChecker(model, world, self_collision=False)
    # Keep how the given checker decides states (e.g. an exact FCL-only mode).
    mode = {"mode": given.mode} if hasattr(given, "mode") else {}
    return RobotChecker(
        model,
        world,
        padding=given.padding,
        self_collision=bool(len(given.self_pairs)),
        acm=sorted(tuple(sorted(p)) for p in given.allowed),
        resolution=given.resolution,
        **mode,
    )


def _discs_from_spec(obstacles) -> list[tuple[int, float, float, float]]:
    circles, polygons = _obstacles_from_spec(obstacles)
    if polygons:
        raise GeometryError(
            "is a polygon; the FCL grid takes discs only",
            element=f"obstacles[{polygons[0][0]}]",
            hint="use circles (cx, cy, r), or pass a RobotChecker whose World holds the "
            "polygon as an extruded mesh",
        )
    return circles


def _model_of(model_or_checker) -> RobotModel:
    model = getattr(model_or_checker, "model", model_or_checker)
    if not hasattr(model, "dof_joints") or not hasattr(model, "links"):
        raise GeometryError(
            f"is a {type(model_or_checker).__name__}, not a robot",
            element="model",
            hint="pass cspace_ompl.robot.load_robot(...) or a RobotChecker",
        )
    return model


def _check_planar_arm(model: RobotModel, joints: Sequence[str]) -> list[str]:
    """The arm's joints, after checking they are continuous and parallel to z."""
    from cspace_ompl.robot import JointType, Kinematics

    if not joints:
        raise GeometryError(
            "the robot has no movable joints",
            file=model.file,
            hint="use a planar arm URDF such as robots/planar_2r.urdf",
        )
    for name in joints:
        j = model.joint_by_name[name]
        if j.type != JointType.CONTINUOUS:
            raise GeometryError(
                f"has type '{j.type}'; a C-space map on the torus needs continuous joints",
                file=model.file,
                element=f"joint '{name}'",
                hint='make every arm joint type="continuous"',
            )
    kin = Kinematics(model)
    poses = kin.link_poses(np.zeros(model.spec.n_coords))
    for name in joints:
        j = model.joint_by_name[name]
        world_axis = poses[kin.link_index[j.child], :3, :3] @ j.axis
        if abs(abs(float(world_axis @ _Z_AXIS)) - 1.0) > 1e-9:
            raise GeometryError(
                f"turns about {np.round(world_axis, 6).tolist()} in the world frame; a "
                "planar arm's joints all turn about z",
                file=model.file,
                element=f"joint '{name}'",
                hint='use <axis xyz="0 0 1"/> and joint origins without roll or pitch',
            )
    return list(joints)


def _moving_links(model: RobotModel) -> list[str]:
    """Links whose pose depends on some joint of the arm, in tree order."""
    moving: set[str] = set()
    out = []
    for j in model.joints:
        if j.name in model.dof_joints or j.mimic is not None or j.parent in moving:
            moving.add(j.child)
            out.append(j.child)
    return out


def _fixed_descendants(model: RobotModel, link: str) -> list:
    """Joints of the rigid subtree below ``link`` (fixed joints only)."""
    from cspace_ompl.robot import JointType

    out, frontier = [], [link]
    while frontier:
        parent = frontier.pop()
        for j in model.joints:
            if j.parent == parent and j.type == JointType.FIXED:
                out.append(j)
                frontier.append(j.child)
    return out


def _height_range(checker: RobotChecker, n: int) -> tuple[float, float]:
    """``[z_min, z_max]`` of the robot's bounding spheres at q = 0 (the same for every q)."""
    if not checker.shapes:
        return (-1.0, 1.0)
    poses = checker.shape_poses(np.zeros((1, n)))[0]  # (G, 4, 4)
    z = np.array(
        [p[2, :3] @ s.center + p[2, 3] for p, s in zip(poses, checker.shapes, strict=True)]
    )
    radius = np.array([s.radius for s in checker.shapes])
    return float(np.min(z - radius)), float(np.max(z + radius))


def _cylinders(
    circles: list[tuple[int, float, float, float]], z_lo: float, z_hi: float, taken: set[str]
) -> list:
    """Upright FCL cylinders over the discs, reaching beyond ``[z_lo, z_hi]`` on both sides."""
    from cspace_ompl.collision import Obstacle

    # A margin keeps the arm's top and bottom caps off the cylinder's end faces,
    # where a contact would be decided by the faces rather than the side wall.
    margin = max(0.5 * (z_hi - z_lo), 0.01)
    height = (z_hi - z_lo) + 2.0 * margin
    out = []
    for idx, cx, cy, rad in circles:
        name = f"disc_{idx}"
        while name in taken:
            name += "_"
        taken.add(name)
        pose = np.eye(4)
        pose[:3, 3] = (cx, cy, 0.5 * (z_lo + z_hi))
        if rad <= 0.0:
            # FCL needs a positive radius: a point obstacle is a hair-thin cylinder.
            rad = 1e-9
        out.append(Obstacle(name, "cylinder", (rad, height), pose))
    return out
