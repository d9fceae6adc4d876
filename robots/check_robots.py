"""Check the generated robot models (dev tool; needs yourdfpy, trimesh, python-fcl, lxml).

    python robots/check_robots.py            # load, XML, joint counts, poses, mesh fit
    python robots/check_robots.py --sample   # + 20,000-sample "Never" pair search (~2 min)

Forward kinematics is yourdfpy's (``update_cfg`` + ``get_transform``), collision is
python-fcl on one object per URDF collision element, so this checks the URDF text
itself, not the generator's tables.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path

import fcl
import numpy as np
import trimesh
import yourdfpy
from lxml import etree

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import generate_robots as gen  # noqa: E402

# file: (actuated joint names, number of mimic joints)
EXPECTED = {
    "planar_2r.urdf": (["joint1", "joint2"], 0),
    "planar_3r.urdf": (["joint1", "joint2", "joint3"], 0),
    "se2_lbody.urdf": (["base"], 0),
    "free_flyer.urdf": (["base"], 0),
    "mobile_manipulator.urdf": (["base", "shoulder_yaw", "shoulder_pitch", "elbow", "wrist"], 0),
    "arm7.urdf": ([f"joint{i}" for i in range(1, 8)] + ["finger_joint1"], 1),
    "arm7_mesh.urdf": ([f"joint{i}" for i in range(1, 8)] + ["finger_joint1"], 1),
    "ur6.urdf": (["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"], 0),
    "ur6_continuous.urdf": (
        ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"],
        0,
    ),
}


def resolve(fname: str) -> str:
    """package://NAME/rest -> robots/NAME/rest (robots/ is the package root)."""
    if fname.startswith("package://"):
        return str(HERE / fname[len("package://") :])
    return str(HERE / fname)


def load(name: str) -> yourdfpy.URDF:
    return yourdfpy.URDF.load(
        str(HERE / name),
        build_scene_graph=True,
        load_meshes=True,
        load_collision_meshes=True,
        filename_handler=resolve,
    )


def check_xml(path: Path) -> None:
    parser = etree.XMLParser(resolve_entities=False, load_dtd=False, no_network=True)
    tree = etree.parse(str(path), parser)
    text = path.read_text()
    assert tree.docinfo.doctype == "" and "<!DOCTYPE" not in text and "<!ENTITY" not in text, path
    assert "&" not in text, path


def origin_matrix(o):
    return np.eye(4) if o is None else np.asarray(o, dtype=float)


class Collider:
    """fcl objects per collision element of a yourdfpy URDF; link-pair collision."""

    def __init__(self, urdf: yourdfpy.URDF):
        self.urdf = urdf
        self.parts: dict[str, list[tuple[fcl.CollisionObject, np.ndarray]]] = {}
        for link in urdf.robot.links:
            objs = []
            for c in link.collisions:
                g = c.geometry
                if g.box is not None:
                    geom = fcl.Box(*g.box.size)
                elif g.cylinder is not None:
                    geom = fcl.Cylinder(g.cylinder.radius, g.cylinder.length)
                elif g.sphere is not None:
                    geom = fcl.Sphere(g.sphere.radius)
                else:
                    m = trimesh.load(resolve(g.mesh.filename), force="mesh")
                    scale = 1.0 if g.mesh.scale is None else np.broadcast_to(g.mesh.scale, 3)
                    geom = fcl.BVHModel()
                    geom.beginModel(len(m.vertices), len(m.faces))
                    geom.addSubModel(m.vertices * scale, m.faces)
                    geom.endModel()
                objs.append((fcl.CollisionObject(geom), origin_matrix(c.origin)))
            if objs:
                self.parts[link.name] = objs
        parent = {j.child: j.parent for j in urdf.robot.joints}
        self.links = list(self.parts)
        self.pairs = [
            (a, b)
            for a, b in itertools.combinations(self.links, 2)
            if parent.get(a) != b and parent.get(b) != a
        ]
        self.request = fcl.CollisionRequest()

    def set_cfg(self, q) -> None:
        self.urdf.update_cfg(np.asarray(q, dtype=float))
        for link, objs in self.parts.items():
            t_link = self.urdf.get_transform(link)
            for obj, t_local in objs:
                t = t_link @ t_local
                obj.setTransform(fcl.Transform(t[:3, :3], t[:3, 3]))

    def colliding_pairs(self, q, pairs=None) -> list[tuple[str, str]]:
        self.set_cfg(q)
        hits = []
        for a, b in pairs or self.pairs:
            for (oa, _), (ob, _) in itertools.product(self.parts[a], self.parts[b]):
                if fcl.collide(oa, ob, self.request, fcl.CollisionResult()):
                    hits.append((a, b))
                    break
        return hits

    def min_distance(self, q) -> tuple[float, tuple[str, str]]:
        self.set_cfg(q)
        best = (np.inf, ("", ""))
        for a, b in self.pairs:
            for (oa, _), (ob, _) in itertools.product(self.parts[a], self.parts[b]):
                d = fcl.distance(oa, ob, fcl.DistanceRequest(), fcl.DistanceResult())
                best = min(best, (d, (a, b)))
        return best


def signed_distance(shape, p: np.ndarray) -> np.ndarray:
    """Signed distance of points p (N x 3, link frame) to a primitive (exact for box: outside)."""
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = gen.rpy_matrix(shape["rpy"]), shape["xyz"]
    q = (p - t[:3, 3]) @ t[:3, :3]  # into the shape frame
    if shape["type"] == "sphere":
        return np.linalg.norm(q, axis=1) - shape["radius"]
    if shape["type"] == "cylinder":
        d = np.column_stack(
            [
                np.linalg.norm(q[:, :2], axis=1) - shape["radius"],
                np.abs(q[:, 2]) - shape["length"] / 2,
            ]
        )
    else:
        d = np.abs(q) - np.asarray(shape["size"]) / 2
    outside = np.linalg.norm(np.maximum(d, 0), axis=1)
    return outside + np.minimum(d.max(axis=1), 0)


def primitive_surface_points(shape, n=4000, seed=0) -> np.ndarray:
    """Points on the exact primitive surface (dense fine mesh of the shape), link frame."""
    if shape["type"] == "box":
        m = trimesh.creation.box(shape["size"])
    elif shape["type"] == "cylinder":
        m = trimesh.creation.cylinder(shape["radius"], shape["length"], sections=720)
    else:
        m = trimesh.creation.icosphere(5, shape["radius"])
    pts = np.vstack([m.vertices, trimesh.sample.sample_surface(m, n, seed=seed)[0]])
    return pts @ gen.rpy_matrix(shape["rpy"]).T + np.asarray(shape["xyz"], dtype=float)


def mesh_fit() -> None:
    """Mesh vs primitives: every primitive surface point inside a (convex) mesh shell;
    the max distance of a mesh vertex outside the primitive union (the excess)."""
    print("\narm7_mesh meshes vs arm7 primitives:")
    for link, shapes in gen.arm7_links():
        if link in gen.FINGER_SHAPES:
            continue
        scale = 2.0 if link in gen.HALF_SIZE_LINKS else 1.0
        mesh = trimesh.load(HERE / "arm7_description" / "meshes" / f"{link}.stl")
        mesh.vertices = mesh.vertices * scale
        shells = mesh.split(only_watertight=False)
        worst_inside = -np.inf
        for shape in shapes:
            p = primitive_surface_points(shape)
            # signed distance to a convex shell = max over its face planes; inside any shell
            sd = np.min(
                [
                    np.max(
                        np.einsum(
                            "ijk,jk->ij", p[:, None, :] - s.triangles[None, :, 0, :], s.face_normals
                        ),
                        axis=1,
                    )
                    for s in shells
                ],
                axis=0,
            )
            worst_inside = max(worst_inside, sd.max())
        excess = np.min([signed_distance(s, mesh.vertices) for s in shapes], axis=0).max()
        print(
            f"  {link:7s} faces {len(mesh.faces):4d}  shells {len(shells)}  watertight "
            f"{all(s.is_watertight for s in shells)}  primitive point outside mesh by <= "
            f"{max(worst_inside, 0):.2e} m  mesh excess <= {excess * 1000:.3f} mm"
        )
        assert worst_inside < 1e-6, link


def arm_configs(urdf, n, seed):
    rng = np.random.default_rng(seed)
    lo = np.array([j.limit.lower for j in urdf.actuated_joints])
    hi = np.array([j.limit.upper for j in urdf.actuated_joints])
    return lo + (hi - lo) * rng.random((n, len(lo)))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument(
        "--sample", action="store_true", help="search Never pairs (20,000 samples, ~2 min)"
    )
    ap.add_argument("--n", type=int, default=20000)
    args = ap.parse_args()

    for path in sorted(HERE.glob("*.urdf")) + sorted(HERE.glob("*.srdf")):
        check_xml(path)
    print("XML: all URDF/SRDF files well-formed, no DOCTYPE/entities")

    for name, (joints, n_mimic) in EXPECTED.items():
        u = load(name)
        mimics = [j.name for j in u.robot.joints if j.mimic is not None]
        print(f"{name:24s} actuated {u.actuated_joint_names}  mimic {mimics}")
        assert u.actuated_joint_names == joints and len(mimics) == n_mimic, name
        assert u.validate(), (name, u.errors)
        if len(u.link_map) > 1 and name != "arm7.urdf" and name != "arm7_mesh.urdf":
            hits = Collider(u).colliding_pairs(np.zeros(len(u.actuated_joints)))
            assert not hits, (name, hits)  # zero configuration free of self-collision

    srdf = etree.parse(str(HERE / "arm7.srdf"))
    disabled = {(e.get("link1"), e.get("link2")) for e in srdf.iter("disable_collisions")}
    disabled |= {(b, a) for a, b in disabled}
    for pair in gen.ARM7_KEEP:
        assert pair not in disabled, pair
    a, b = ((HERE / f).read_text().splitlines() for f in ("arm7.srdf", "arm7_mesh.srdf"))
    assert [x for x in a if "<robot " not in x] == [x for x in b if "<robot " not in x]

    colliders = {}
    for name in ["arm7.urdf", "arm7_mesh.urdf"]:
        c = colliders[name] = Collider(load(name))
        for state, q in [("ready", gen.ARM7_READY), ("extended", gen.ARM7_EXTENDED)]:
            for finger in (0.0, gen.FINGER_TRAVEL):
                hits = c.colliding_pairs([*q, finger])
                d, pair = c.min_distance([*q, finger])
                print(
                    f"{name:15s} {state:8s} finger {finger:.2f}: collisions {hits}  "
                    f"min non-adjacent distance {d:.4f} ({pair[0]}, {pair[1]})"
                )
                assert not hits, (name, state, hits)
        tip = c.urdf.get_transform("hand")
        print(f"  hand frame at extended: {np.round(tip[:3, 3], 4)}")
    mesh_fit()

    if args.sample:
        counts = {}
        for name, c in colliders.items():
            qs = arm_configs(c.urdf, args.n, seed=0)
            cnt = dict.fromkeys(c.pairs, 0)
            for q in qs:
                for pair in c.colliding_pairs(q):
                    cnt[pair] += 1
            counts[name] = cnt
            print(f"\n{name}: collision counts per non-adjacent pair over {args.n} samples")
            for pair, k in sorted(cnt.items(), key=lambda kv: -kv[1]):
                print(f"  {pair[0]:12s} {pair[1]:12s} {k}")
        pairs = colliders["arm7.urdf"].pairs
        never = [p for p in pairs if all(counts[n][p] == 0 for n in counts)]
        never = [p for p in never if p not in gen.ARM7_KEEP]
        print("\nNever (no collision in both variants):", never)
        same = {tuple(sorted(p)) for p in never} == {tuple(sorted(p)) for p in gen.ARM7_NEVER}
        print("matches generate_robots.ARM7_NEVER:", same)


if __name__ == "__main__":
    main()
