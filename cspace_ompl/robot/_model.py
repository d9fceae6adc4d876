"""The robot model: joints mapped to configuration-space components.

============ ============================= =========================================
URDF joint   subspace                      notes
============ ============================= =========================================
continuous   S¹ (``Circle``)               wraps at ±π
revolute     bounded interval (``I``)      even when the range is 2π or more (UR
                                           arms): the limits are physical stops and
                                           the planner must respect them, so the
                                           joint is an interval, not a circle
prismatic    bounded interval (``I``)
planar       SE(2)                         x, y bounds from the scene's workspace or
                                           the user; never invented
floating     SE(3)                         x, y, z bounds likewise
fixed        nothing
mimic        nothing (follows its leader)  ``q = multiplier · q_leader + offset``
============ ============================= =========================================

DoF by Grübler's formula for spatial mechanisms,
``M = 6 (N − 1 − J) + Σ f_i`` over the N links and J joints, with each mimic joint
counted as a constraint removing its freedom. A URDF is a tree, so N − 1 = J and M
is the sum of the freedoms of the independent joints; the C-space dimension must
equal it, and a mismatch is reported as an error.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .._checks import (
    check_array,
    check_instance,
    check_mapping,
    check_path,
    check_real,
    check_sequence,
    check_str,
)
from ..errors import InputError, ModelError
from ..spaces._base import Component
from ..spaces._components import CircleComponent, IntervalComponent
from ..spaces._rigid import SE2Component, SE3Component
from ..spaces._spec import Spec
from ._joint_types import JOINT_TYPES, JointType
from ._urdf import JointData, LinkData, UrdfData, parse_urdf

__all__ = ["RobotModel", "load_robot"]

_SUBSPACE = {
    JointType.CONTINUOUS: "S¹",
    JointType.REVOLUTE: "I",
    JointType.PRISMATIC: "I",
    JointType.PLANAR: "SE(2)",
    JointType.FLOATING: "SE(3)",
    JointType.FIXED: "-",
}


def _check_model_options(base, bounds, workspace, package_roots, rot_weight, virtual_joint):
    """The keyword arguments of :class:`RobotModel` and :func:`load_robot`, by type."""
    if base is not None:
        check_str(base, "base")  # its value: _add_virtual_base names the choices
    if bounds is not None:
        for name, b in check_mapping(bounds, "bounds", what="a mapping of joint names").items():
            check_str(name, "a joint name in bounds")
            check_array(b, f"bounds['{name}']", finite=False)
    if workspace is not None:
        check_array(workspace, "workspace", shape=(2, 3), finite=False)
    for root in check_sequence(package_roots, "package_roots", what="folders"):
        check_path(root, "a package root")
    if rot_weight is not None:
        check_real(rot_weight, "rot_weight", lo=0.0)
    if virtual_joint is not None:
        vj = check_mapping(virtual_joint, "virtual_joint", what="a mapping (name, type, ...)")
        for key, value in vj.items():
            if value is not None:
                check_str(value, f"virtual_joint['{key}']")


def _bounds_for(joint: JointData, n: int, bounds, workspace, file) -> tuple[tuple, tuple]:
    """Translation bounds of a planar (n=2) or floating (n=3) joint."""
    if bounds is not None and joint.name in bounds:
        b = np.asarray(bounds[joint.name], dtype=float)
    elif workspace is not None:
        w = np.asarray(workspace, dtype=float)
        if w.shape != (2, 3):
            raise ModelError(
                f"workspace has shape {w.shape}",
                file=file,
                hint="give workspace as [[xmin, ymin, zmin], [xmax, ymax, zmax]]",
            )
        b = w[:, :n].T
    else:
        raise ModelError(
            f"{joint.type} joint has unbounded translation and no bounds were given",
            file=file,
            element=f"joint '{joint.name}'",
            hint=f"pass bounds={{'{joint.name}': [[xmin, xmax], [ymin, ymax]"
            + (", [zmin, zmax]" if n == 3 else "")
            + "]} or a workspace (a scene file: robot: {bounds: ...} or workspace:; "
            f"cspace-ompl info and srdf: --bounds {joint.name}=XMIN,XMAX,YMIN,YMAX"
            + (",ZMIN,ZMAX" if n == 3 else "")
            + ")",
        )
    if b.shape != (n, 2) or not np.all(np.isfinite(b)) or np.any(b[:, 0] > b[:, 1]):
        raise ModelError(
            f"bounds {b.tolist()} are not {n} finite [min, max] pairs",
            file=file,
            element=f"joint '{joint.name}'",
            hint="give [[xmin, xmax], [ymin, ymax], ...]",
        )
    return tuple(b[:, 0].tolist()), tuple(b[:, 1].tolist())


def _prismatic_bounds(joint: JointData, bounds, workspace, file) -> tuple[float, float]:
    """Travel of a prismatic joint without limits: ``bounds[name]``, else from the workspace.

    Inside a workspace box of diagonal ``D`` no point can travel further than
    ``D``, so the joint is given ``[-D, D]``.
    """
    if bounds is not None and joint.name in bounds:
        b = np.asarray(bounds[joint.name], dtype=float).reshape(-1)
        if b.shape != (2,) or not np.all(np.isfinite(b)) or b[0] > b[1]:
            raise ModelError(
                f"bounds {b.tolist()} are not one finite [min, max] pair",
                file=file,
                element=f"joint '{joint.name}'",
                hint="give [min, max] in metres",
            )
        return float(b[0]), float(b[1])
    if workspace is not None:
        w = np.asarray(workspace, dtype=float)
        d = float(np.linalg.norm(w[1] - w[0]))
        return -d, d
    raise ModelError(
        "prismatic joint has no limit and no bounds were given",
        file=file,
        element=f"joint '{joint.name}'",
        hint=f"pass bounds={{'{joint.name}': [min, max]}} or a workspace (a scene file: "
        f"robot: {{bounds: ...}} or workspace:; cspace-ompl info and srdf: --bounds "
        f"{joint.name}=MIN,MAX)",
    )


@dataclass(frozen=True)
class JointRow:
    """One row of the joint table (planar/floating: translation bounds as lists, or None)."""

    name: str
    type: str
    subspace: str
    lower: float | list | None
    upper: float | list | None
    wraps: bool
    mimic: str | None = None

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "type": self.type,
            "subspace": self.subspace,
            "lower": self.lower,
            "upper": self.upper,
            "wraps": self.wraps,
        }


class RobotModel:
    """A URDF robot as a configuration space.

    Use :func:`load_robot`. The *full* configuration has one block of
    coordinates per independent joint (not fixed, not mimic), in tree order:
    1 for continuous, revolute and prismatic joints, 3 for planar (x, y, yaw),
    7 for floating (x, y, z, qx, qy, qz, qw). :attr:`spec` describes it.

    Attributes
    ----------
    file, name : str
    links : dict of LinkData
    joints : list of JointData
        In tree order (every joint after its parent link's joint), including
        the virtual base joint if one was added.
    dof_joints : list of str
        The independent joints, in configuration order.
    spec : Spec
        The full configuration space.
    """

    def __init__(
        self,
        data: UrdfData,
        base: str | None = None,
        bounds: Mapping[str, Sequence] | None = None,
        workspace: Sequence | None = None,
        package_roots: Sequence[str | os.PathLike[str]] = (),
        rot_weight: float | None = None,
        virtual_joint: Mapping[str, str] | None = None,
    ) -> None:
        check_instance(data, UrdfData, "data", what="UrdfData (from parse_urdf)")
        _check_model_options(base, bounds, workspace, package_roots, rot_weight, virtual_joint)
        self.file = data.file
        self.name = data.name
        self.links: dict[str, LinkData] = dict(data.links)
        self.joints: list[JointData] = list(data.joints)
        self.root = data.root
        self.package_roots = tuple(str(p) for p in package_roots)
        self._data = data
        if base is not None and virtual_joint is not None:
            raise InputError(
                "give either base= or virtual_joint=, not both",
                file=self.file,
                hint="an SRDF virtual joint already places the robot's root",
            )
        if base is not None:
            self._add_virtual_base(base)
        self.virtual_joint: str | None = None
        if virtual_joint is not None:
            self._add_virtual_joint(virtual_joint)
        self.joint_by_name = {j.name: j for j in self.joints}
        self.dof_joints = [
            j.name for j in self.joints if j.type != JointType.FIXED and j.mimic is None
        ]
        self.mimic_joints = [j.name for j in self.joints if j.mimic is not None]
        components: list[Component] = []
        self.unbounded: list[str] = []  # planar/floating joints still lacking bounds
        self._bounds_error: ModelError | None = None
        for name in self.dof_joints:
            try:
                comp = self._component(self.joint_by_name[name], bounds, workspace, rot_weight)
            except ModelError as exc:
                if "no bounds were given" not in exc.message:
                    raise
                # Keep loading: the joint table and topology do not need bounds,
                # only planning does (see the ``spec`` property).
                self.unbounded.append(name)
                self._bounds_error = self._bounds_error or exc
                j = self.joint_by_name[name]
                n = {JointType.PLANAR: 2, JointType.FLOATING: 3}.get(j.type, 1)
                comp = self._component(j, {name: [[-1.0, 1.0]] * n}, None, rot_weight)
            components.append(comp)
        self._spec = Spec(components) if components else None
        self._check_dof()

    # -- construction ----------------------------------------------------------------
    def _add_virtual_base(self, base: str) -> None:
        kinds = {"se2": JointType.PLANAR, "se3": JointType.FLOATING}
        if base not in kinds:
            raise InputError(
                f"unknown base {base!r}",
                file=self.file,
                hint="use base='se2' (planar) or base='se3' (floating)",
            )
        name = "base" if not any(j.name == "base" for j in self.joints) else "virtual_base"
        world = "world" if "world" not in self.links else "virtual_world"
        self.links[world] = LinkData(world)
        joint = JointData(
            name, kinds[base], world, self.root, np.eye(4), np.array([0.0, 0.0, 1.0]), virtual=True
        )
        self.joints.insert(0, joint)
        self.root = world

    def _add_virtual_joint(self, vj: Mapping[str, str]) -> None:
        """An SRDF ``<virtual_joint>`` as the root joint, as MoveIt makes it."""
        name, jtype = vj.get("name"), vj.get("type")
        parent, child = vj.get("parent_frame") or "world", vj.get("child_link") or self.root
        if not name or jtype not in JointType.VIRTUAL:
            raise ModelError(
                f"virtual joint {dict(vj)!r} needs a name and a type fixed, planar or floating",
                file=self.file,
                hint="give {name: ..., type: fixed|planar|floating}",
            )
        if child != self.root:
            raise ModelError(
                f"virtual joint '{name}' attaches link '{child}', not the root link '{self.root}'",
                file=self.file,
                element=f"virtual joint '{name}'",
                hint="the virtual joint's child_link must be the URDF's root link",
            )
        if name in {j.name for j in self.joints}:
            raise ModelError(
                f"virtual joint '{name}' has the name of a URDF joint",
                file=self.file,
                hint="rename the virtual joint",
            )
        parent = parent.lstrip("/") or "world"
        if parent in self.links:
            raise ModelError(
                f"virtual joint '{name}': parent frame '{parent}' is a link of the robot",
                file=self.file,
                hint="use the world frame (e.g. 'world' or 'odom') as parent_frame",
            )
        self.links[parent] = LinkData(parent)
        joint = JointData(
            name, jtype, parent, self.root, np.eye(4), np.array([0.0, 0.0, 1.0]), virtual=True
        )
        self.joints.insert(0, joint)
        self.root = parent
        self.virtual_joint = name

    def _component(self, j: JointData, bounds, workspace, rot_weight) -> Component:
        if j.type == JointType.CONTINUOUS:
            return CircleComponent(j.name)
        if j.type == JointType.PRISMATIC and j.quirk == "no limit":
            lo, hi = _prismatic_bounds(j, bounds, workspace, self.file)
            return IntervalComponent(j.name, lo, hi)
        if j.type in JointType.LIMITED:
            return IntervalComponent(j.name, float(j.lower), float(j.upper))
        if j.type == JointType.PLANAR:
            lo, hi = _bounds_for(j, 2, bounds, workspace, self.file)
            kw = {} if rot_weight is None else {"rot_weight": rot_weight}
            return SE2Component(j.name, lo, hi, **kw)
        if j.type == JointType.FLOATING:
            lo, hi = _bounds_for(j, 3, bounds, workspace, self.file)
            kw = {} if rot_weight is None else {"rot_weight": rot_weight}
            return SE3Component(j.name, lo, hi, **kw)
        raise AssertionError(j.type)  # pragma: no cover

    def _check_dof(self) -> None:
        n_links = len(self.links)
        n_joints = len(self.joints)
        freedoms = sum(JOINT_TYPES[j.type] for j in self.joints)
        constraints = sum(JOINT_TYPES[j.type] for j in self.joints if j.mimic is not None)
        self.dof = 6 * (n_links - 1 - n_joints) + freedoms - constraints
        self.cspace_dim = self._spec.dim if self._spec is not None else 0
        if self.dof != self.cspace_dim:
            raise ModelError(
                f"Grübler's formula gives {self.dof} DoF but the configuration space has "
                f"dimension {self.cspace_dim}",
                file=self.file,
                hint="the joints must form a tree; check for disconnected links",
            )

    # -- reporting ---------------------------------------------------------------------
    @property
    def spec(self) -> Spec | None:
        """The full configuration space (None for a robot without movable joints).

        Raises :class:`ModelError` when a planar or floating joint has no bounds.
        """
        if self._bounds_error is not None:
            raise self._bounds_error
        return self._spec

    @property
    def topology(self) -> str:
        """The full configuration space in the project's notation, e.g. ``SE(2) × S¹ × I³``."""
        return self._spec.notation if self._spec is not None else "{pt}"

    def joint_table(self) -> list[JointRow]:
        """One row per non-fixed joint (mimic joints included, marked), in tree order."""
        rows = []
        for j in self.joints:
            if j.type == JointType.FIXED:
                continue
            if j.mimic is not None:
                rows.append(
                    JointRow(
                        j.name, j.type, f"mimic({j.mimic[0]})", j.lower, j.upper, False, j.mimic[0]
                    )
                )
                continue
            lower, upper = j.lower, j.upper
            if j.type == JointType.CONTINUOUS:
                lower, upper = -np.pi, np.pi
            elif j.type in JointType.BASE and j.name not in self.unbounded:
                comp = next(c for c in self._spec.components if c.name == j.name)
                lower, upper = list(comp.lower), list(comp.upper)
            elif j.quirk == "no limit" and j.name not in self.unbounded:
                comp = next(c for c in self._spec.components if c.name == j.name)
                lower, upper = float(comp.lower), float(comp.upper)
            rows.append(
                JointRow(
                    j.name,
                    j.type,
                    _SUBSPACE[j.type],
                    lower,
                    upper,
                    j.type in (JointType.CONTINUOUS, *JointType.BASE),
                )
            )
        return rows

    def info(self) -> dict:
        """``{dof, topology, joints: [...]}`` as the ``info`` command prints it."""
        return {
            "name": self.name,
            "file": self.file,
            "dof": self.dof,
            "topology": self.topology,
            "cspace_dim": self.cspace_dim,
            "joints": [r.as_dict() for r in self.joint_table()],
        }

    # -- configurations ----------------------------------------------------------------
    def mimic_resolution(self, name: str) -> tuple[str, float, float]:
        """``(root leader, multiplier, offset)`` of a mimic joint, chains folded."""
        if not isinstance(name, str) or name not in self.joint_by_name:
            raise InputError(
                f"robot '{self.name}' has no joint {name!r}", file=self.file, hint="name a joint"
            )
        j = self.joint_by_name[name]
        mult, off = 1.0, 0.0
        while j.mimic is not None:
            leader, m, o = j.mimic
            # q_self = mult·q_j + off and q_j = m·q_leader + o
            mult, off = mult * m, mult * o + off
            j = self.joint_by_name[leader]
        return j.name, mult, off

    def default_config(self) -> np.ndarray:
        """A full configuration of zeros, clipped into every joint's limits.

        Planar and floating joints sit at the middle of their bounds with no rotation.
        """
        return np.concatenate([c.default_config() for c in self.spec.components]).astype(float)


def load_robot(
    path: str | os.PathLike[str],
    *,
    package_roots: Sequence[str | os.PathLike[str]] = (),
    base: str | None = None,
    bounds: Mapping[str, Sequence] | None = None,
    workspace: Sequence | None = None,
    allow_absolute: bool = False,
    rot_weight: float | None = None,
    virtual_joint: Mapping[str, str] | None = None,
) -> RobotModel:
    """Load a URDF as a :class:`RobotModel`.

    Parameters
    ----------
    path : path
        The URDF file.
    package_roots : sequence of paths
        Folders in which ``package://NAME/...`` is looked up (ROS_PACKAGE_PATH
        style), or package folders named NAME themselves.
    base : {"se2", "se3"}, optional
        Add a virtual planar or floating joint above the root link (for
        fixed-base URDFs of mobile robots, quadrupeds, humanoids).
    bounds : mapping, optional
        Translation bounds per planar/floating joint,
        ``{"base": [[xmin, xmax], [ymin, ymax]]}``.
    workspace : array_like, shape (2, 3), optional
        ``[[xmin, ymin, zmin], [xmax, ymax, zmax]]``: translation bounds for any
        planar/floating joint not given in ``bounds``.
    allow_absolute : bool
        Accept absolute mesh paths.
    rot_weight : float, optional
        Rotation weight ``w`` of planar/floating joints (default 0.5).
    virtual_joint : mapping, optional
        An SRDF ``<virtual_joint>`` (``name``, ``type`` fixed/planar/floating,
        ``parent_frame``, ``child_link``; see :meth:`Srdf.virtual_joint`): it
        becomes the root joint, as MoveIt makes it. A planar or floating one
        takes its translation bounds from ``bounds`` or ``workspace``.

    Raises
    ------
    ModelError
        For anything wrong with the file (see :func:`parse_urdf`), an unknown
        base, or a planar/floating joint without bounds.
    """
    check_path(path, "path")
    _check_model_options(base, bounds, workspace, package_roots, rot_weight, virtual_joint)
    data = parse_urdf(path, package_roots, allow_absolute)
    return RobotModel(
        data,
        base=base,
        bounds=bounds,
        workspace=workspace,
        package_roots=package_roots,
        rot_weight=rot_weight,
        virtual_joint=virtual_joint,
    )
