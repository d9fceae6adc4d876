"""SRDF: planning groups, named states and disabled collision pairs.

Read with the same locked-down XML parser as URDFs. Supported elements:
``<group>`` (with ``<joint>``, ``<chain>``, ``<link>`` and nested ``<group>``
members), ``<group_state>``, ``<disable_collisions>``. ``<virtual_joint>``,
``<end_effector>`` and ``<passive_joint>`` are read but not needed for
planning in joint space.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from .._checks import check_instance, check_path, check_str
from .._quirks import warn_quirk
from ..errors import ModelError
from ._joint_types import JointType
from ._model import RobotModel
from ._xml import read_xml

__all__ = ["VIRTUAL_JOINT_TYPES", "Srdf", "parse_srdf"]

#: The virtual joint types srdfdom accepts.
VIRTUAL_JOINT_TYPES = JointType.VIRTUAL


@dataclass
class Srdf:
    """What an SRDF says.

    Attributes
    ----------
    groups : dict
        Group name → list of member specs: ``("joint", name)``, ``("link", name)``,
        ``("chain", base, tip)``, ``("group", name)``.
    group_states : dict
        ``(group, state) → {joint: value}``.
    disabled : list of (str, str, str)
        ``(link1, link2, reason)`` pairs never checked for self-collision.
    virtual_joints : list of dict
    """

    file: str
    groups: dict[str, list[tuple]] = field(default_factory=dict)
    group_states: dict[tuple[str, str], dict[str, float]] = field(default_factory=dict)
    disabled: list[tuple[str, str, str]] = field(default_factory=list)
    virtual_joints: list[dict] = field(default_factory=list)

    _checked: dict = field(default_factory=dict, repr=False, compare=False)

    def for_model(self, model: RobotModel) -> Srdf:
        """This SRDF without the names ``model`` lacks, as srdfdom loads it against a URDF.

        Group members, group-state joints, disabled pairs and virtual joints that
        name links or joints the URDF does not have are dropped, with one
        :class:`QuirkWarning` listing them (once per SRDF and model).
        """
        check_instance(model, RobotModel, "model")
        key = (model.file, id(model))
        if key in self._checked:
            return self._checked[key]
        links, joints = set(model.links), set(model.joint_by_name)
        unknown_links: set[str] = set()
        unknown_joints: set[str] = set()

        def link_ok(name: str) -> bool:
            if name in links:
                return True
            unknown_links.add(name)
            return False

        def joint_ok(name: str) -> bool:
            if name in joints:
                return True
            unknown_joints.add(name)
            return False

        out = Srdf(self.file)
        for g, members in self.groups.items():
            kept = []
            for m in members:
                if m[0] == "joint" and not joint_ok(m[1]):
                    continue
                if m[0] == "link" and not link_ok(m[1]):
                    continue
                if m[0] == "chain" and not (link_ok(m[1]) & link_ok(m[2])):
                    continue
                kept.append(m)
            out.groups[g] = kept
        for key_, values in self.group_states.items():
            out.group_states[key_] = {j: v for j, v in values.items() if joint_ok(j)}
        out.disabled = [(a, b, r) for a, b, r in self.disabled if link_ok(a) & link_ok(b)]
        vnames = {v["name"] for v in self.virtual_joints}
        out.virtual_joints = [v for v in self.virtual_joints if link_ok(v["child_link"])]
        unknown_joints -= vnames  # a virtual joint's name is not in the URDF
        if unknown_links or unknown_joints:
            what = []
            if unknown_links:
                what.append(f"links {', '.join(sorted(unknown_links)[:8])}")
            if unknown_joints:
                what.append(f"joints {', '.join(sorted(unknown_joints)[:8])}")
            n = len(unknown_links) + len(unknown_joints)
            warn_quirk(
                f"names {n} link(s)/joint(s) that {model.file} lacks ({'; '.join(what)}"
                f"{', ...' if n > 16 else ''}); those entries are ignored (as srdfdom does)",
                file=self.file,
            )
        out._checked = {key: out}
        self._checked[key] = out
        return out

    def virtual_joint(self, model: RobotModel | None = None) -> dict | None:
        """The first ``<virtual_joint>`` (``name, type, parent_frame, child_link``), or None."""
        vjs = (self.for_model(model) if model is not None else self).virtual_joints
        return dict(vjs[0]) if vjs else None

    def group_joints(self, group: str, model: RobotModel) -> list[str]:
        """The independent joints of a group, in the robot's joint order."""
        srdf = self.for_model(model)
        names = srdf._group_joint_set(group, model, set())
        return [j for j in model.dof_joints if j in names]

    def _group_joint_set(self, group: str, model: RobotModel, seen: set) -> set[str]:
        if group not in self.groups:
            raise ModelError(
                f"group '{group}' is not defined",
                file=self.file,
                hint=f"use one of {', '.join(sorted(self.groups)) or '(none)'}",
            )
        if group in seen:
            raise ModelError(f"group '{group}' contains itself", file=self.file)
        seen = seen | {group}
        out: set[str] = set()
        by_child = {j.child: j for j in model.joints}
        for member in self.groups[group]:
            kind = member[0]
            if kind == "joint":
                if member[1] not in model.joint_by_name:
                    raise ModelError(
                        f"group '{group}' names joint '{member[1]}', which the robot lacks",
                        file=self.file,
                        hint="fix the SRDF",
                    )
                out.add(member[1])
            elif kind == "link":
                j = by_child.get(member[1])
                if member[1] not in model.links:
                    raise ModelError(
                        f"group '{group}' names link '{member[1]}', which the robot lacks",
                        file=self.file,
                        hint="fix the SRDF",
                    )
                if j is not None:
                    out.add(j.name)
            elif kind == "chain":
                base, tip = member[1], member[2]
                for link in (base, tip):
                    if link not in model.links:
                        raise ModelError(
                            f"group '{group}' chain names link '{link}', which the robot lacks",
                            file=self.file,
                            hint="fix the SRDF",
                        )
                link = tip
                while link != base:
                    j = by_child.get(link)
                    if j is None:
                        raise ModelError(
                            f"group '{group}': '{base}' is not an ancestor of '{tip}'",
                            file=self.file,
                            hint="fix the chain",
                        )
                    out.add(j.name)
                    link = j.parent
            else:
                out |= self._group_joint_set(member[1], model, seen)
        return out

    def state(self, group: str, name: str) -> dict[str, float]:
        """Joint values of ``<group_state name=... group=...>``."""
        key = (check_str(group, "group"), check_str(name, "name"))
        if key not in self.group_states:
            known = sorted(s for g, s in self.group_states if g == group)
            raise ModelError(
                f"group '{group}' has no state '{name}'",
                file=self.file,
                hint=f"known states: {', '.join(known) or '(none)'}",
            )
        return dict(self.group_states[key])


def _skip(file, el, what: str) -> None:
    warn_quirk(
        f"{what}; the element is skipped (as srdfdom skips it)",
        file=file,
        element=f"line {el.sourceline}",
    )


def parse_srdf(path: str | os.PathLike[str]) -> Srdf:
    """Parse an SRDF file (strict, entity-free XML).

    Elements that srdfdom skips (a ``<group_state>`` without ``group=``, a
    ``<disable_collisions>`` without ``link2``, a virtual joint of an unknown
    type, ...) are skipped here too, each with a :class:`QuirkWarning`. Names
    the URDF lacks are dropped by :meth:`Srdf.for_model`.
    """
    check_path(path, "path")
    file = str(path)
    root, _ = read_xml(path, "SRDF")
    if root.tag != "robot":
        raise ModelError(
            f"the root element is <{root.tag}>, not <robot>", file=file, hint="is this an SRDF?"
        )
    out = Srdf(file)
    for g in root.findall("group"):
        name = g.get("name")
        if not name:
            _skip(file, g, "a <group> has no name")
            continue
        members: list[tuple] = []
        for m in g:
            if m.tag in ("joint", "link", "group"):
                if not m.get("name"):
                    _skip(file, m, f"<{m.tag}> in group '{name}' has no name")
                    continue
                members.append((m.tag, m.get("name")))
            elif m.tag == "chain":
                if not m.get("base_link") or not m.get("tip_link"):
                    _skip(file, m, f"<chain> in group '{name}' needs base_link and tip_link")
                    continue
                members.append(("chain", m.get("base_link"), m.get("tip_link")))
        out.groups[name] = members
    for st in root.findall("group_state"):
        name, group = st.get("name"), st.get("group")
        if not name or not group:
            _skip(file, st, f"<group_state name={name!r}> needs both name and group")
            continue
        values = {}
        for j in st.findall("joint"):
            try:
                values[j.get("name")] = float(j.get("value", "").split()[0])
            except (ValueError, IndexError):
                _skip(
                    file,
                    j,
                    f"group_state '{name}': joint '{j.get('name')}' has value "
                    f"{j.get('value')!r}, not a number",
                )
                continue
        out.group_states[(group, name)] = values
    for d in root.findall("disable_collisions"):
        a, b = d.get("link1"), d.get("link2")
        if not a or not b:
            _skip(file, d, "<disable_collisions> needs link1 and link2")
            continue
        out.disabled.append((a, b, d.get("reason", "")))
    for v in root.findall("virtual_joint"):
        attrs = dict(v.attrib)
        missing = [k for k in ("name", "type", "parent_frame", "child_link") if not attrs.get(k)]
        if missing:
            _skip(file, v, f"<virtual_joint> lacks {', '.join(missing)}")
            continue
        if attrs["type"] not in VIRTUAL_JOINT_TYPES:
            _skip(
                file,
                v,
                f"<virtual_joint> type {attrs['type']!r} is not one of "
                f"{', '.join(VIRTUAL_JOINT_TYPES)}",
            )
            continue
        out.virtual_joints.append(attrs)
    return out
