"""Generators of hostile inputs for the fuzzers: raw YAML text PyYAML cannot dump.

``yaml.safe_dump`` never writes an alias bomb, a 3,000-deep nest, a duplicate
key or a 5,000-digit integer, so these generators splice raw YAML fragments
into a dumped document in place of one value. Used by ``tests/test_fuzz.py``
(in-process, in a capped subprocess) and by ``benchmarks/fuzz_soak.py`` (through
the CLI).
"""

from __future__ import annotations

import copy
import random
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "tests" / "data" / "scenes"
MOVEIT = ROOT / "tests" / "data" / "moveit"
PLACEHOLDER = "__HOSTILE_VALUE__"


def _bomb(levels: int, width: int) -> tuple[str, str]:
    lines = [f"  h0: &h0 [{', '.join(['xx'] * width)}]"]
    for k in range(1, levels + 1):
        lines.append(f"  h{k}: &h{k} [{', '.join([f'*h{k - 1}'] * width)}]")
    return "x_anchors:\n" + "\n".join(lines) + "\n", f"*h{levels}"


def hostile_fragment(rng: random.Random) -> tuple[str, str]:
    """``(prefix, fragment)``: YAML to put at the top, and the value's text."""
    kind = rng.randrange(12)
    if kind == 0:
        return _bomb(rng.randint(4, 9), rng.randint(5, 12))
    if kind == 1:
        depth = rng.choice([70, 300, 1000, 3000])
        return "", "[" * depth + "]" * depth
    if kind == 2:
        depth = rng.choice([70, 500, 2000])
        return "", "{a: " * depth + "1" + "}" * depth
    if kind == 3:
        return "", rng.choice(["1" * 5000, "-" + "9" * 400, "0x" + "f" * 300])
    if kind == 4:
        return "", rng.choice(["1e300", "-1e308", "1e-320", ".inf", "-.inf", ".nan", "1e999"])
    if kind == 5:
        return "", rng.choice(["'abc'", "''", "null", "true", "[]", "{}", "[1, 'a', null]"])
    if kind == 6:
        return "", rng.choice(["{x: 1, x: 2}", "[{a: 1, a: 1}]"])
    if kind == 7:
        return "", "[" + ", ".join(repr(rng.uniform(-1e6, 1e6)) for _ in range(50)) + "]"
    if kind == 8:
        return "", rng.choice(["!!python/object/apply:os.system ['true']", "!!binary AAAA"])
    if kind == 9:
        return "", rng.choice(["&a [1, *a]", "*undefined"])
    if kind == 10:
        prefix, alias = _bomb(4, 10)
        return prefix, alias  # 1e4 copies: refused unless tiny and legal
    return "", rng.choice(["1e-3", "1E5", "0o17", "010", "1:30", "+.5"])


def _paths(d, prefix=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield (*prefix, k)
            yield from _paths(v, (*prefix, k))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield (*prefix, i)
            yield from _paths(v, (*prefix, i))


def _put(doc, path, value) -> None:
    parent = doc
    for k in path[:-1]:
        parent = parent[k]
    parent[path[-1]] = value


def hostile_yaml(doc, rng: random.Random) -> str:
    """``doc`` with one value (chosen by ``rng``) replaced by a hostile fragment."""
    doc = copy.deepcopy(doc)
    paths = list(_paths(doc))
    prefix, fragment = hostile_fragment(rng)
    if paths:
        _put(doc, paths[rng.randrange(len(paths))], PLACEHOLDER)
        text = yaml.safe_dump(doc, default_flow_style=None, width=10**6)
        text = text.replace(f"'{PLACEHOLDER}'", fragment).replace(PLACEHOLDER, fragment)
    else:
        text = fragment + "\n"
    return prefix + text


def scene_sources() -> list[tuple[Path, dict]]:
    """The shipped scenes (project format) as ``(path, doc)``, robots made absolute."""
    out = []
    for p in sorted(SCENES.glob("*.yaml")):
        doc = yaml.safe_load(p.read_text())
        if isinstance(doc, dict) and isinstance(doc.get("robot"), dict):
            doc["robot"]["urdf"] = str((p.parent / doc["robot"]["urdf"]).resolve())
            for key in ("srdf",):
                if key in doc["robot"]:
                    doc["robot"][key] = str((p.parent / doc["robot"][key]).resolve())
            doc["robot"].pop("package_roots", None)
            out.append((p, doc))
    return out


def moveit_sources() -> dict[str, dict]:
    return {
        k: yaml.safe_load((MOVEIT / f"{k}.yaml").read_text())
        for k in ("table.scene", "table.request", "shelf.scene", "shelf.request")
    }


def bad_mesh_ply(rng: random.Random) -> bytes:
    """An ASCII PLY with one defect: bad indices, huge or non-finite vertices, degenerate faces."""
    n = rng.randint(3, 12)
    verts = np.array([[rng.uniform(-0.2, 0.2) for _ in range(3)] for _ in range(n)])
    faces = [[rng.randrange(n) for _ in range(3)] for _ in range(rng.randint(1, 10))]
    defect = rng.randrange(6)
    if defect == 0:
        faces[rng.randrange(len(faces))][rng.randrange(3)] = rng.choice([n, n + 7, 2**31 - 1])
    elif defect == 1:
        faces[rng.randrange(len(faces))][rng.randrange(3)] = rng.choice([-1, -n, -(2**31)])
    elif defect == 2:
        verts[rng.randrange(n), rng.randrange(3)] = rng.choice([1e300, -1e308, 1e5])
    elif defect == 3:
        verts[rng.randrange(n), rng.randrange(3)] = rng.choice([np.nan, np.inf])
    elif defect == 4:
        faces = [[0, 0, 1], [2, 2, 2]]
    head = (
        "ply\nformat ascii 1.0\n"
        f"element vertex {n}\nproperty double x\nproperty double y\nproperty double z\n"
        f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    body = "".join(" ".join(repr(float(c)) for c in v) + "\n" for v in verts)
    body += "".join("3 " + " ".join(str(i) for i in f) + "\n" for f in faces)
    return (head + body).encode()
