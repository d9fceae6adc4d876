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

from ..errors import ModelError
from ._model import RobotModel
from ._xml import read_xml

__all__ = ["Srdf", "parse_srdf"]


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

    def group_joints(self, group: str, model: RobotModel) -> list[str]:
        """The independent joints of a group, in the robot's joint order."""
        names = self._group_joint_set(group, model, set())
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
        key = (group, name)
        if key not in self.group_states:
            known = sorted(s for g, s in self.group_states if g == group)
            raise ModelError(
                f"group '{group}' has no state '{name}'",
                file=self.file,
                hint=f"known states: {', '.join(known) or '(none)'}",
            )
        return dict(self.group_states[key])


def parse_srdf(path: str | os.PathLike[str]) -> Srdf:
    """Parse an SRDF file (strict, entity-free XML)."""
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
            raise ModelError("a <group> has no name", file=file, element=f"line {g.sourceline}")
        members: list[tuple] = []
        for m in g:
            if m.tag in ("joint", "link", "group"):
                if not m.get("name"):
                    raise ModelError(f"<{m.tag}> in group '{name}' has no name", file=file)
                members.append((m.tag, m.get("name")))
            elif m.tag == "chain":
                if not m.get("base_link") or not m.get("tip_link"):
                    raise ModelError(
                        f"<chain> in group '{name}' needs base_link and tip_link", file=file
                    )
                members.append(("chain", m.get("base_link"), m.get("tip_link")))
        out.groups[name] = members
    for s in root.findall("group_state"):
        name, group = s.get("name"), s.get("group")
        if not name or not group:
            raise ModelError(
                "a <group_state> needs name and group", file=file, element=f"line {s.sourceline}"
            )
        values = {}
        for j in s.findall("joint"):
            try:
                values[j.get("name")] = float(j.get("value", "").split()[0])
            except (ValueError, IndexError):
                raise ModelError(
                    f"group_state '{name}': joint '{j.get('name')}' has value {j.get('value')!r}",
                    file=file,
                    hint="give a number",
                ) from None
        out.group_states[(group, name)] = values
    for d in root.findall("disable_collisions"):
        a, b = d.get("link1"), d.get("link2")
        if not a or not b:
            raise ModelError(
                "<disable_collisions> needs link1 and link2",
                file=file,
                element=f"line {d.sourceline}",
            )
        out.disabled.append((a, b, d.get("reason", "")))
    for v in root.findall("virtual_joint"):
        out.virtual_joints.append(dict(v.attrib))
    return out
