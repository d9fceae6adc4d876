"""Kinds own their behaviour: no dispatch on component classes or joint-type strings
outside the layers that define them, and the ``Component`` hooks that replace it.

The scans read the package with ``ast``:

* a *component kind site* is a use of a component class name (``IntervalComponent``,
  the old alias ``Interval``, ...) outside ``spaces/`` and ``topology/`` other than
  constructing one or importing it: an ``isinstance`` argument, a dict key, a
  comparison. Behaviour that differs by kind is a ``Component`` hook instead.
* a *joint-type string site* is a comparison with, or a dict key of, a joint-type
  literal (``"revolute"``...) outside ``robot/_joint_types.py``; the code compares
  with :class:`cspace_ompl.robot.JointType`.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.robot import JOINT_TYPES, JointType

ROOT = Path(__file__).resolve().parents[1] / "cspace_ompl"

KIND_NAMES = {
    "BoxComponent",
    "CircleComponent",
    "IntervalComponent",
    "SE2Component",
    "SE3Component",
    "SO3Component",
}
#: The old short names (removed; none may come back), as bare names or ``co.X``, ``spaces.X``
#: (``fcl.Box`` is FCL's).
SHORT_NAMES = {"Box", "Circle", "Interval", "SE2", "SE3"}
PACKAGE_ALIASES = {"co", "cspace_ompl", "spaces", "_components"}
JOINT_TYPE_NAMES = set(JOINT_TYPES)

#: Files whose joint-type-looking literals are something else, with the reason.
JOINT_STRING_ALLOWED = {
    "scene/_model.py": "'fixed' is the scene key robot.fixed (an error's element), not a type",
}


def _files(skip_dirs: tuple[str, ...]):
    for f in sorted(ROOT.rglob("*.py")):
        rel = f.relative_to(ROOT).as_posix()
        if not rel.startswith(skip_dirs):
            yield rel, ast.parse(f.read_text(encoding="utf-8"))


def _name(node) -> str | None:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return node.attr
    return None


def _is_kind(node) -> bool:
    name = _name(node)
    if name in KIND_NAMES:
        return True
    if name in SHORT_NAMES:
        return isinstance(node, ast.Name) or _name(node.value) in PACKAGE_ALIASES
    return False


def kind_sites() -> list[str]:
    """``file:line name`` of every component kind site outside spaces/ and topology/."""
    out = []
    for rel, tree in _files(("spaces/", "topology/")):
        called = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
        for node in ast.walk(tree):
            if isinstance(node, (ast.Name, ast.Attribute)) and _is_kind(node):
                if id(node) in called or isinstance(getattr(node, "ctx", None), ast.Store):
                    continue
                out.append(f"{rel}:{node.lineno} {_name(node)}")
    return out


def _literals(node) -> list[str]:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return [v for e in node.elts for v in _literals(e)]
    return []


def joint_string_sites() -> list[str]:
    """``file:line literal`` of joint-type literals compared with, or used as dict keys."""
    out = []
    for rel, tree in _files(("robot/_joint_types.py",)):
        if rel in JOINT_STRING_ALLOWED:
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.Compare):
                values = [v for e in (node.left, *node.comparators) for v in _literals(e)]
            elif isinstance(node, ast.Dict):
                values = [v for k in node.keys if k is not None for v in _literals(k)]
            else:
                continue
            out += [f"{rel}:{node.lineno} {v!r}" for v in values if v in JOINT_TYPE_NAMES]
    return out


def test_no_component_kind_dispatch_outside_spaces():
    assert kind_sites() == []


def test_no_joint_type_strings_compared():
    assert joint_string_sites() == []


def test_scans_find_what_they_look_for(tmp_path, monkeypatch):
    """The scans count the patterns they forbid (so an empty result means something)."""
    pkg = tmp_path / "cspace_ompl"
    (pkg / "ik").mkdir(parents=True)
    (pkg / "spaces").mkdir()
    (pkg / "ik" / "a.py").write_text(
        "from ..spaces import IntervalComponent, SE3\n"
        "def f(c, j):\n"
        "    t = {SE3: 6}\n"
        "    x = IntervalComponent('a', 0, 1)\n"  # construction: not a site
        "    return isinstance(c, IntervalComponent) or j.type in ('planar', 'floating')\n"
        "K = {'revolute': 1}\n",
        encoding="utf-8",
    )
    (pkg / "spaces" / "b.py").write_text("def g(c):\n    return isinstance(c, SE3)\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", pkg)
    assert kind_sites() == ["ik/a.py:3 SE3", "ik/a.py:5 IntervalComponent"]
    assert sorted(joint_string_sites()) == [
        "ik/a.py:5 'floating'",
        "ik/a.py:5 'planar'",
        "ik/a.py:6 'revolute'",
    ]


def test_joint_type_groups():
    assert JointType.ONE_DOF == ("revolute", "continuous", "prismatic")
    assert set(JointType.BASE) | {JointType.FIXED} == set(JointType.VIRTUAL)
    assert JOINT_TYPES == {
        "revolute": 1,
        "continuous": 1,
        "prismatic": 1,
        "planar": 3,
        "floating": 6,
        "fixed": 0,
    }
    for group in (JointType.ONE_DOF, JointType.ROTATING, JointType.LIMITED, JointType.BASE):
        assert set(group) <= set(JOINT_TYPES)


# -- the hooks -------------------------------------------------------------------------
HOOKS = [  # component, tangent_dim, vector_columns, has a quaternion, scalar_limits
    (co.IntervalComponent("i", -1.0, 2.0), 1, 1, False, (-1.0, 2.0)),
    (co.CircleComponent("c"), 1, 1, False, None),
    (co.BoxComponent("b", [0.0, 0.0], [1.0, 1.0]), 2, 2, False, None),
    (co.SE2Component("p", [-1, -1], [1, 1]), 3, 3, False, None),
    (co.SO3Component("r"), 3, 0, True, None),
    (co.SE3Component("f", [-1, -1, -1], [1, 1, 1]), 6, 3, True, None),
]


@pytest.mark.parametrize(("comp", "tan", "vec", "quat", "limits"), HOOKS, ids=lambda v: "")
def test_component_hooks(comp, tan, vec, quat, limits):
    assert comp.tangent_dim == tan
    assert comp.vector_columns == vec
    assert (comp.quaternion_slice is not None) == quat
    # the tangent step covers the vector coordinates plus 3 rotation columns
    assert comp.tangent_dim == comp.vector_columns + 3 * quat
    assert comp.scalar_limits == limits


def test_ik_retraction_of_every_kind():
    """The IK kernel's ``q ⊕ δ`` from the hooks, against numpy: vector coordinates add,
    a quaternion turns on the right by ``exp(δ_ω)`` (SO(3) included, which no robot
    model makes)."""
    from cspace_ompl.ik._kernel import _retract
    from cspace_ompl.topology import matrix_from_quaternion, quaternion_multiply

    comps = [h[0] for h in HOOKS]
    spec = co.Spec(comps)
    rng = np.random.default_rng(7)
    q = spec.sample(rng, 1)[0]
    cvec = np.array([c.vector_columns for c in comps], dtype=np.int64)
    cquat = np.array([c.quaternion_slice is not None for c in comps], dtype=np.int64)
    cq = np.array([sl.start for sl in spec.slices], dtype=np.int64)
    ct = np.concatenate([[0], np.cumsum([c.tangent_dim for c in comps])[:-1]]).astype(np.int64)
    d = rng.normal(scale=0.1, size=sum(c.tangent_dim for c in comps))
    inf = np.full(spec.n_coords, np.inf)
    out = _retract(q, d, cvec, cquat, cq, ct, -inf, inf)
    for comp, sl, t in zip(comps, spec.slices, ct):
        got, start = out[sl], q[sl]
        n = comp.vector_columns
        np.testing.assert_allclose(got[:n], start[:n] + d[t : t + n], atol=1e-15)
        if comp.quaternion_slice is not None:
            w = d[t + n : t + n + 3]
            th = np.linalg.norm(w)
            step = np.r_[np.sin(th / 2) * w / th, np.cos(th / 2)]
            ref = quaternion_multiply(start[n:], step)
            np.testing.assert_allclose(got[n:], ref, atol=1e-12)
            # right multiplication: R0ᵀ R1 = exp([δ_ω]×), whose skew part is 2 sin θ n
            r0, r1 = matrix_from_quaternion(start[n:]), matrix_from_quaternion(got[n:])
            axis = r0.T @ r1 - (r0.T @ r1).T
            np.testing.assert_allclose(
                [axis[2, 1], axis[0, 2], axis[1, 0]], 2 * np.sin(th) * w / th, atol=1e-12
            )
