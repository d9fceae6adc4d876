"""Write every robot model shipped in ``robots/`` (URDF, SRDF, STL meshes, polygon JSON).

Run from anywhere (paths are relative to this file)::

    python robots/generate_robots.py

The output is deterministic: all numbers below are fixed, nothing depends on the
clock, and the STL meshes are built here from closed-form vertex lists (not from
``trimesh.creation``, whose internals may change between versions) and written as
binary STL with trimesh (all-zero 80-byte header, float32). Re-running it rewrites
every file byte-identically. Only numpy and trimesh are needed (both come with
yourdfpy). Everything is designed here; nothing is copied from other robots.

Conventions: metres, radians; URDF cylinders lie along their local z axis, so a
cylinder "along x" gets rpy (0, π/2, 0) and one "along y" gets rpy (π/2, 0, 0).
``robots/check_robots.py`` loads, checks and samples the models (it produced the
"Never" list of the arm7 SRDF, see ``ARM7_NEVER``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).resolve().parent
PI = math.pi
HALF_PI = math.pi / 2
ALONG_X = (0.0, HALF_PI, 0.0)  # rpy turning a URDF cylinder's z axis onto x
ALONG_Y = (HALF_PI, 0.0, 0.0)  # ... onto (minus) y; a cylinder is symmetric
NO_ROT = (0.0, 0.0, 0.0)
Z, Y = (0, 0, 1), (0, 1, 0)  # joint axes


# --------------------------------------------------------------------------- geometry
# A shape is a dict: {"type": "box", "size": (x, y, z)}, {"type": "cylinder",
# "radius": r, "length": l}, {"type": "sphere", "radius": r}, or {"type": "mesh",
# "filename": ..., "scale": s}, each with "xyz" and "rpy" of its origin in the link.
def box(size, xyz=(0, 0, 0), rpy=NO_ROT):
    return {"type": "box", "size": tuple(size), "xyz": tuple(xyz), "rpy": tuple(rpy)}


def cyl(radius, length, xyz=(0, 0, 0), rpy=NO_ROT):
    return {"type": "cylinder", "radius": radius, "length": length, "xyz": xyz, "rpy": rpy}


def sph(radius, xyz=(0, 0, 0)):
    return {"type": "sphere", "radius": radius, "xyz": tuple(xyz), "rpy": NO_ROT}


def capsule_x(length, radius):
    """A capsule from (0,0,0) to (length,0,0): cylinder along x plus two end spheres.

    URDF has no capsule; this union of three primitives is exactly one.
    """
    mid, end = (length / 2, 0, 0), (length, 0, 0)
    return [cyl(radius, length, mid, ALONG_X), sph(radius), sph(radius, end)]


# --------------------------------------------------------------------------- XML text
def num(x) -> str:
    """Shortest round-trip text of a float; integral values without '.0', no '-0'."""
    x = float(x)
    if x == 0.0:
        return "0"
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def vec(v) -> str:
    return " ".join(num(c) for c in v)


def geometry_xml(g) -> str:
    t = g["type"]
    if t == "box":
        inner = f'<box size="{vec(g["size"])}"/>'
    elif t == "cylinder":
        inner = f'<cylinder radius="{num(g["radius"])}" length="{num(g["length"])}"/>'
    elif t == "sphere":
        inner = f'<sphere radius="{num(g["radius"])}"/>'
    else:
        scale = f' scale="{vec([g["scale"]] * 3)}"' if g.get("scale", 1) != 1 else ""
        inner = f'<mesh filename="{g["filename"]}"{scale}/>'
    origin = f'<origin xyz="{vec(g["xyz"])}" rpy="{vec(g["rpy"])}"/>'
    return f"{origin}\n      <geometry>{inner}</geometry>"


def link_xml(name, collision=(), material="grey", visual=None, comment=None) -> str:
    """A link; visuals mirror the collision shapes unless given explicitly."""
    visual = list(collision) if visual is None else list(visual)
    if not collision and not visual:
        return (f"  <!-- {comment} -->\n" if comment else "") + f'  <link name="{name}"/>\n'
    out = [f"  <!-- {comment} -->\n"] if comment else []
    out.append(f'  <link name="{name}">\n')
    for g in visual:
        out.append(
            f"    <visual>\n      {geometry_xml(g)}\n"
            f'      <material name="{material}"/>\n    </visual>\n'
        )
    for g in collision:
        out.append(f"    <collision>\n      {geometry_xml(g)}\n    </collision>\n")
    out.append("  </link>\n")
    return "".join(out)


def joint_xml(
    name, jtype, parent, child, xyz=(0, 0, 0), rpy=NO_ROT, axis=None, limit=None, mimic=None
) -> str:
    """limit = (lower, upper, effort, velocity); lower/upper None for continuous joints."""
    out = [
        f'  <joint name="{name}" type="{jtype}">\n',
        f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n',
        f'    <origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>\n',
    ]
    if axis is not None:
        out.append(f'    <axis xyz="{vec(axis)}"/>\n')
    if limit is not None:
        lo, hi, effort, velocity = limit
        bounds = "" if lo is None else f'lower="{num(lo)}" upper="{num(hi)}" '
        out.append(f'    <limit {bounds}effort="{num(effort)}" velocity="{num(velocity)}"/>\n')
    if mimic is not None:
        out.append(f'    <mimic joint="{mimic}" multiplier="1" offset="0"/>\n')
    out.append("  </joint>\n")
    return "".join(out)


MATERIALS = (
    '  <material name="grey"><color rgba="0.7 0.7 0.7 1"/></material>\n'
    '  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>\n'
)


def robot_xml(name, header, parts) -> str:
    note = "Generated by robots/generate_robots.py; do not edit by hand."
    body = "".join(parts)
    return (
        f'<?xml version="1.0"?>\n<!-- {header}\n     {note} -->\n'
        f'<robot name="{name}">\n{MATERIALS}{body}</robot>\n'
    )


# --------------------------------------------------------------------------- planar nR arms
CAPSULE_RADIUS = 0.05  # every planar-arm link is a capsule of this radius
CONT = (None, None, 10, 2)  # continuous joints: effort/velocity only, no position limits


def planar_arm(name, lengths) -> str:
    """Planar nR arm in z = 0: continuous joints about z, link k along its local +x."""
    parts = [link_xml("base_link", comment="root link at the world origin, no geometry")]
    prev, offset = "base_link", 0.0
    for k, length in enumerate(lengths, start=1):
        xyz = (offset, 0, 0)
        parts.append(joint_xml(f"joint{k}", "continuous", prev, f"link{k}", xyz, NO_ROT, Z, CONT))
        note = f"capsule: length {num(length)}, radius {num(CAPSULE_RADIUS)} = cylinder + 2 spheres"
        parts.append(link_xml(f"link{k}", capsule_x(length, CAPSULE_RADIUS), comment=note))
        prev, offset = f"link{k}", length
    parts.append(joint_xml("tool_joint", "fixed", prev, "tool", (offset, 0, 0)))
    parts.append(link_xml("tool", comment="tool frame at the tip, no geometry"))
    header = (
        f"Planar {len(lengths)}R arm, continuous joints (T^{len(lengths)}), link lengths "
        f"{', '.join(num(x) for x in lengths)}; links are capsules of radius "
        f"{num(CAPSULE_RADIUS)} moving in the z = 0 plane."
    )
    return robot_xml(name, header, parts)


# --------------------------------------------------------------------------- SE(2) L body
# The L polygon (body frame, reference point = outer corner at the origin).
L_POLYGON = [[0, 0], [0.6, 0], [0.6, 0.2], [0.2, 0.2], [0.2, 1.0], [0, 1.0]]
L_HEIGHT = 0.2  # prism from z = -0.1 to z = 0.1


def se2_lbody() -> str:
    bar_a = box((0.2, 1.0, L_HEIGHT), (0.1, 0.5, 0))  # x in [0, 0.2], y in [0, 1.0]
    bar_b = box((0.6, 0.2, L_HEIGHT), (0.3, 0.1, 0))  # x in [0, 0.6], y in [0, 0.2]
    note = "L prism = union of two boxes, z in [-0.1, 0.1]"
    parts = [
        link_xml("world", comment="fixed frame, no geometry"),
        joint_xml("base", "planar", "world", "body", axis=Z),  # planar: no <limit>
        link_xml("body", [bar_a, bar_b], material="orange", comment=note),
    ]
    header = "L-shaped prism on a planar joint: C-space SE(2). Bounds come from the scene."
    return robot_xml("se2_lbody", header, parts)


# --------------------------------------------------------------------------- SE(3) free flyer
def free_flyer() -> str:
    box_part = box((0.4, 0.2, 0.1))  # z in [-0.05, 0.05]
    mast = cyl(0.03, 0.3, (0, 0, 0.2))  # from the box top z = 0.05 up to z = 0.35
    note = "box 0.4 x 0.2 x 0.1 plus a mast along +z, so orientation shows"
    parts = [
        link_xml("world", comment="fixed frame, no geometry"),
        joint_xml("base", "floating", "world", "body"),  # floating: no axis, no <limit>
        link_xml("body", [box_part, mast], material="orange", comment=note),
    ]
    header = "Rigid body on a floating joint: C-space SE(3). Bounds come from the scene."
    return robot_xml("free_flyer", header, parts)


# --------------------------------------------------------------------------- mobile manipulator
def mobile_manipulator() -> str:
    """Planar base + 3 limited revolute joints + a continuous wrist: SE(2) x S^1 x I^3."""
    parts = [
        link_xml("world", comment="fixed frame (the floor), no geometry"),
        joint_xml("base", "planar", "world", "base_link", axis=Z),
        link_xml("base_link", [box((0.6, 0.4, 0.2), (0, 0, 0.1))], "orange", comment="floor"),
        # the arm stands 0.15 ahead of the base centre, on its top face (z = 0.2)
        joint_xml("shoulder_yaw", "revolute", "base_link", "turret", (0.15, 0, 0.2), NO_ROT, Z,
                  (-2.9, 2.9, 40, 1.5)),
        link_xml("turret", [cyl(0.06, 0.1, (0, 0, 0.05))]),
        joint_xml("shoulder_pitch", "revolute", "turret", "upper_arm", (0, 0, 0.1), NO_ROT, Y,
                  (-1.8, 1.8, 40, 1.5)),
        link_xml("upper_arm", [sph(0.05), cyl(0.04, 0.4, (0, 0, 0.2))], comment="0.4 along +z"),
        joint_xml("elbow", "revolute", "upper_arm", "forearm", (0, 0, 0.4), NO_ROT, Y,
                  (-2.5, 2.5, 20, 2.0)),
        link_xml("forearm", [sph(0.045), cyl(0.035, 0.35, (0, 0, 0.175))], comment="0.35 along +z"),
        joint_xml("wrist", "continuous", "forearm", "wrist_link", (0, 0, 0.35), NO_ROT, Z,
                  (None, None, 5, 3.0)),
        link_xml("wrist_link", [cyl(0.03, 0.1, (0, 0, 0.05))], comment="0.1 along z"),
        joint_xml("gripper_joint", "fixed", "wrist_link", "gripper", (0, 0, 0.1)),
        link_xml("gripper", [box((0.04, 0.1, 0.06), (0, 0, 0.03))], "orange"),
    ]  # fmt: skip
    header = "Planar base + 4-joint arm: SE(2) x S^1 x I^3, 7 DoF. Base bounds come from the scene."
    return robot_xml("mobile_manipulator", header, parts)


# --------------------------------------------------------------------------- 7-DoF arm
# Kinematics (designed here): the joint frames alternate with +-90 deg twists about x,
# each joint turning about its own z axis.
D1 = 0.33  # base to shoulder height
D3 = 0.32  # shoulder to elbow (upper arm)
A4 = 0.08  # elbow offset: forearm and upper arm axes are 2*A4 apart when folded
D5 = 0.38  # elbow to wrist (forearm)
A7 = 0.10  # wrist offset (link7 / hand axis beside the forearm axis)
DF = 0.10  # joint7 axis point to the hand frame (flange)
FINGER_Z = 0.065  # finger joints above the hand frame (the palm top)
FINGER_TRAVEL = 0.04  # each finger opens 0..0.04

# (name, parent, child, xyz, rpy, (lower, upper, effort, velocity)); limits inside +-pi
ARM7_JOINTS = [
    ("joint1", "link0", "link1", (0, 0, D1), NO_ROT, (-2.8, 2.8, 80, 2.0)),
    ("joint2", "link1", "link2", (0, 0, 0), (-HALF_PI, 0, 0), (-1.75, 1.75, 80, 2.0)),
    ("joint3", "link2", "link3", (0, -D3, 0), (HALF_PI, 0, 0), (-2.8, 2.8, 80, 2.0)),
    ("joint4", "link3", "link4", (A4, 0, 0), (HALF_PI, 0, 0), (-3.0, 0.1, 80, 2.0)),
    ("joint5", "link4", "link5", (-A4, D5, 0), (-HALF_PI, 0, 0), (-2.8, 2.8, 12, 2.5)),
    ("joint6", "link5", "link6", (0, 0, 0), (HALF_PI, 0, 0), (-0.2, 3.0, 12, 2.5)),
    ("joint7", "link6", "link7", (A7, 0, 0), (HALF_PI, 0, 0), (-2.8, 2.8, 12, 2.5)),
]
FINGER_LIMIT = (0.0, FINGER_TRAVEL, 20, 0.2)

# Collision primitives per link, in the link frame (1-3 per link). Radii shrink from
# shoulder (0.07) to wrist (0.04); the clearances that keep 'extended' (all zeros,
# hand hanging beside the forearm) free are A7 - 0.05 - 0.04 = 0.01 (link7/link5)
# and A7 - 0.025 - 0.05 = 0.025 (palm/link5).
ARM7_SHAPES = {
    "link0": [cyl(0.09, 0.2, (0, 0, 0.1)),  # pedestal, z in [0, 0.2]
              box((0.26, 0.26, 0.03), (0, 0, 0.015))],  # foot plate
    "link1": [cyl(0.07, 0.12, (0, 0, -0.07)),  # column from the pedestal up to the shoulder
              cyl(0.07, 0.16, (0, 0, 0), ALONG_Y)],  # shoulder housing around the joint2 axis
    "link2": [cyl(0.06, 0.16, (0, -0.12, 0), ALONG_Y)],  # upper arm, 0.04..0.2 from the shoulder
    "link3": [cyl(0.06, 0.12, (0, 0, -0.06)),  # upper arm, the last 0.12 up to the elbow
              cyl(0.06, 0.13, (A4, 0, 0), ALONG_Y)],  # elbow housing around the joint4 axis
    "link4": [cyl(0.055, 0.2, (-A4, 0.1, 0), ALONG_Y),  # forearm, axis along +y at x = -A4
              box((A4, 0.08, 0.08), (-A4 / 2, 0, 0))],  # bridge from the elbow axis
    "link5": [cyl(0.05, 0.18, (0, 0, -0.09)),  # forearm, the last 0.18 up to the wrist
              sph(0.05, (0, 0, -0.18))],  # rounded end over the joint5 seam
    "link6": [cyl(0.06, 0.12),  # wrist housing around the joint6 axis (z)
              box((A7, 0.07, 0.07), (A7 / 2, 0, 0)),  # bridge to the joint7 axis
              cyl(0.05, 0.1, (A7, 0, 0), ALONG_Y)],  # joint7 housing
    "link7": [cyl(0.04, DF, (0, 0, DF / 2))],  # flange from joint7 to the hand frame
    "hand": [cyl(0.04, 0.02, (0, 0, 0.01)),  # mount
             box((0.05, 0.18, 0.05), (0, 0, 0.04))],  # palm, z in [0.015, 0.065]
}  # fmt: skip
# Fingers (boxes in both variants): 0.02 x 0.02 x 0.05, 0.005 from the centre plane when
# closed, so closed fingers keep a 0.01 gap.
FINGER_BOX = (0.02, 0.02, 0.05)
FINGER_SHAPES = {
    "finger_left": [box(FINGER_BOX, (0, 0.015, 0.025))],
    "finger_right": [box(FINGER_BOX, (0, -0.015, 0.025))],
}

ARM7_READY = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]  # folded, hand in front, pointing down
ARM7_EXTENDED = [0.0] * 7  # arm straight up, hand hanging beside the forearm

# Link pairs that never collided in 20,000 uniform random configurations (joint limits,
# fingers included) of BOTH arm7 and arm7_mesh: `python robots/check_robots.py --sample`
# (seed 0, python-fcl) prints this list. Pairs that did collide stay checkable, e.g.
# link0-hand (265 hits), link0-link5 (192), link1-link7 (56), link1-link6 (33),
# link2-hand (33), link0-link4 (2); ARM7_KEEP guards the first ones in any case.
ARM7_NEVER = [
    tuple(pair.split("-"))
    for pair in """
    link0-link2 link0-link3 link1-link3 link1-link4 link1-link5 link2-link4 link2-link5
    link2-link6 link2-link7 link3-link5 link3-link6 link3-link7 link3-hand link3-finger_left
    link3-finger_right link4-link6 link4-link7 link4-hand link6-hand link6-finger_left
    link6-finger_right link7-finger_left link7-finger_right finger_left-finger_right
""".split()
]
ARM7_KEEP = {("link1", "link7"), ("link0", "hand")}  # never disabled (see above)


def arm7_links():
    """(link name, collision shapes) in chain order."""
    chain = [
        (n, ARM7_SHAPES[n])
        for n in ["link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand"]
    ]
    return chain + list(FINGER_SHAPES.items())


def arm7(mesh_shapes=None) -> str:
    """arm7 with primitive shapes, or with ``mesh_shapes[link]`` replacing them."""
    shapes = dict(arm7_links()) | (mesh_shapes or {})
    parts = [link_xml("link0", shapes["link0"], comment="fixed base at the origin")]
    for name, parent, child, xyz, rpy, limit in ARM7_JOINTS:
        parts.append(joint_xml(name, "revolute", parent, child, xyz, rpy, Z, limit))
        parts.append(link_xml(child, shapes[child]))
    parts.append(joint_xml("hand_joint", "fixed", "link7", "hand", (0, 0, DF)))
    parts.append(link_xml("hand", shapes["hand"], "orange"))
    for k, (finger, axis) in enumerate([("finger_left", Y), ("finger_right", (0, -1, 0))], 1):
        mimic = "finger_joint1" if k == 2 else None  # the right finger mirrors the left one
        parts.append(joint_xml(f"finger_joint{k}", "prismatic", "hand", finger, (0, 0, FINGER_Z),
                               NO_ROT, axis, FINGER_LIMIT, mimic))  # fmt: skip
        parts.append(link_xml(finger, shapes[finger], "orange"))
    kind = "Triangle-mesh geometry" if mesh_shapes else "Primitive geometry"
    header = (
        "7-DoF arm (limited revolute joints) with a two-finger hand; finger_joint2 mimics "
        f"finger_joint1. C-space I^8 (7 arm joints + 1 finger). {kind}."
    )
    return robot_xml("arm7_mesh" if mesh_shapes else "arm7", header, parts)


def arm7_srdf(robot_name) -> str:
    links = [n for n, _ in arm7_links()]
    parents = {child: parent for _, parent, child, *_ in ARM7_JOINTS}
    parents |= {"hand": "link7", "finger_left": "hand", "finger_right": "hand"}

    def chain_order(pairs):  # each pair and the list in chain order (link0 ... finger_right)
        pairs = [tuple(sorted(p, key=links.index)) for p in pairs]
        return sorted(pairs, key=lambda p: (links.index(p[0]), links.index(p[1])))

    adjacent = chain_order((c, p) for c, p in parents.items())
    never = chain_order(ARM7_NEVER)
    assert not set(never) & ARM7_KEEP and not set(never) & set(adjacent)
    joint_names = [j[0] for j in ARM7_JOINTS]

    def state(name, group, values):
        js = "".join(f'    <joint name="{j}" value="{num(v)}"/>\n' for j, v in values)
        return f'  <group_state name="{name}" group="{group}">\n{js}  </group_state>\n'

    out = [
        '<?xml version="1.0"?>\n',
        "<!-- SRDF for the arm7 models. Generated by robots/generate_robots.py.\n"
        "     'Never' pairs: no collision in 20,000 uniform random configurations of both arm7\n"
        "     and arm7_mesh (python-fcl, seed 0; robots/check_robots.py with its sample option).\n"
        "     Pairs that can collide stay checkable, e.g. (link0, hand), (link0, link5),\n"
        "     (link1, link6), (link1, link7), (link2, hand). -->\n",
        f'<robot name="{robot_name}">\n',
        '  <group name="arm">\n    <chain base_link="link0" tip_link="link7"/>\n  </group>\n',
        '  <group name="hand">\n    <joint name="finger_joint1"/>\n  </group>\n',
        '  <group name="arm_hand">\n    <group name="arm"/>\n    <group name="hand"/>\n'
        "  </group>\n",
        state("ready", "arm", zip(joint_names, ARM7_READY)),
        state("extended", "arm", zip(joint_names, ARM7_EXTENDED)),
        state("open", "hand", [("finger_joint1", FINGER_TRAVEL)]),
        state("closed", "hand", [("finger_joint1", 0.0)]),
    ]
    for reason, pairs in (("Adjacent", adjacent), ("Never", never)):
        for a, b in pairs:
            out.append(f'  <disable_collisions link1="{a}" link2="{b}" reason="{reason}"/>\n')
    out.append("</robot>\n")
    return "".join(out)


# --------------------------------------------------------------------------- meshes
# Each primitive becomes a closed convex mesh that encloses it: polygons circumscribe
# circles (vertex radius r / cos(pi/n)) and sphere meshes are scaled until every face
# is at distance >= r from the centre. A link's mesh is the concatenation of its
# primitives' meshes (overlapping closed shells; no boolean union, so no extra deps).
CYL_SECTIONS = 48  # 4 * 48 = 192 faces per cylinder (sides + fan caps)
SPHERE_LON, SPHERE_LAT = 20, 10  # 2 * 20 * 9 = 360 faces per sphere
HALF_SIZE_LINKS = {"link0"}  # stored at half size, loaded with scale="2 2 2"


def cylinder_mesh(r, length, n=CYL_SECTIONS):
    big_r = r / math.cos(math.pi / n)
    a = 2 * np.pi * np.arange(n) / n
    ring = np.column_stack([big_r * np.cos(a), big_r * np.sin(a)])
    v = np.vstack(
        [
            np.column_stack([ring, np.full(n, -length / 2)]),
            np.column_stack([ring, np.full(n, length / 2)]),
            [[0, 0, -length / 2], [0, 0, length / 2]],
        ]
    )
    i, j = np.arange(n), (np.arange(n) + 1) % n
    bot, top = 2 * n, 2 * n + 1
    f = np.vstack(
        [
            np.column_stack([i, j, j + n]),
            np.column_stack([i, j + n, i + n]),
            np.column_stack([np.full(n, bot), j, i]),
            np.column_stack([np.full(n, top), i + n, j + n]),
        ]
    )
    return v, f


def sphere_mesh(r, n_lon=SPHERE_LON, n_lat=SPHERE_LAT):
    pol = np.pi * np.arange(1, n_lat) / n_lat  # polar angles of the inner rings
    az = 2 * np.pi * np.arange(n_lon) / n_lon
    pp, aa = np.meshgrid(pol, az, indexing="ij")
    ring = np.column_stack(
        [(np.sin(pp) * np.cos(aa)).ravel(), (np.sin(pp) * np.sin(aa)).ravel(), np.cos(pp).ravel()]
    )
    v = np.vstack([[[0, 0, 1]], ring, [[0, 0, -1]]])
    south, m = len(v) - 1, n_lat - 1
    f = []
    for k in range(n_lon):
        k1 = (k + 1) % n_lon
        f.append([0, 1 + k, 1 + k1])
        f.append([south, 1 + (m - 1) * n_lon + k1, 1 + (m - 1) * n_lon + k])
        for row in range(m - 1):
            a0, a1 = 1 + row * n_lon + k, 1 + row * n_lon + k1
            b0, b1 = a0 + n_lon, a1 + n_lon
            f += [[a0, b0, b1], [a0, b1, a1]]
    f = np.array(f)
    tri = v[f]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    inner = np.min(np.einsum("ij,ij->i", normals, tri[:, 0]))  # closest face plane of the unit mesh
    return v * (r / inner), f


def box_mesh(size):
    sx, sy, sz = (s / 2 for s in size)
    v = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
    f = np.array(
        [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],
            [0, 2, 6],
            [0, 6, 4],
            [1, 5, 7],
            [1, 7, 3],
        ]
    )
    return v, f


def rpy_matrix(rpy):
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def shapes_mesh(shapes) -> trimesh.Trimesh:
    """Concatenate enclosing meshes of the primitives, placed in the link frame."""
    verts, faces, base = [], [], 0
    for g in shapes:
        if g["type"] == "box":
            v, f = box_mesh(g["size"])
        elif g["type"] == "cylinder":
            v, f = cylinder_mesh(g["radius"], g["length"])
        else:
            v, f = sphere_mesh(g["radius"])
        verts.append(v @ rpy_matrix(g["rpy"]).T + np.array(g["xyz"], dtype=float))
        faces.append(f + base)
        base += len(v)
    v = np.round(np.vstack(verts), 9) + 0.0  # snap rounding noise (e.g. cos(pi/2)) and -0
    return trimesh.Trimesh(v, np.vstack(faces), process=False)


# --------------------------------------------------------------------------- UR-style 6R arm
# A 6R arm of the UR kind (designed here): shoulder pan about z, then three parallel
# axes (shoulder lift, elbow, wrist 1) about y, wrist 2 about z, wrist 3 about y. Every
# joint but the elbow turns +-2 pi (the elbow +-pi), so joint values 2 pi apart are
# different configurations of an interval joint. The continuous twin replaces those
# five joints by continuous ones (T^5 x I).
UR_D1 = 0.15  # base to shoulder height
UR_SHOULDER = 0.13  # shoulder offset along y
UR_UPPER = 0.42  # upper arm
UR_ELBOW = -0.11  # elbow offset back along y
UR_FORE = 0.39  # forearm
UR_W1 = 0.10  # wrist 1 to wrist 2 (along y)
UR_W2 = 0.10  # wrist 2 to wrist 3 (along z)
UR_TOOL = 0.09  # wrist 3 to the tool flange (along y)
TWO_PI = 2 * PI
UR_JOINTS = [  # (name, parent, child, xyz, axis, (lower, upper))
    ("shoulder_pan", "base_link", "shoulder_link", (0, 0, UR_D1), Z, (-TWO_PI, TWO_PI)),
    ("shoulder_lift", "shoulder_link", "upper_arm_link", (0, UR_SHOULDER, 0), Y,
     (-TWO_PI, TWO_PI)),
    ("elbow", "upper_arm_link", "forearm_link", (0, UR_ELBOW, UR_UPPER), Y, (-PI, PI)),
    ("wrist_1", "forearm_link", "wrist_1_link", (0, 0, UR_FORE), Y, (-TWO_PI, TWO_PI)),
    ("wrist_2", "wrist_1_link", "wrist_2_link", (0, UR_W1, 0), Z, (-TWO_PI, TWO_PI)),
    ("wrist_3", "wrist_2_link", "wrist_3_link", (0, 0, UR_W2), Y, (-TWO_PI, TWO_PI)),
]  # fmt: skip
UR_SHAPES = {
    "base_link": [cyl(0.075, 0.1, (0, 0, 0.05))],
    "shoulder_link": [cyl(0.06, 0.12, (0, 0, -0.01)), cyl(0.06, 0.13, (0, 0.065, 0), ALONG_Y)],
    "upper_arm_link": [cyl(0.05, 0.3, (0, 0, 0.21))],
    "forearm_link": [cyl(0.05, 0.1, (0, 0, 0), ALONG_Y), cyl(0.04, 0.27, (0, 0, 0.195))],
    "wrist_1_link": [cyl(0.04, 0.1, (0, 0.05, 0), ALONG_Y)],
    "wrist_2_link": [cyl(0.04, 0.08, (0, 0, 0.05))],
    "wrist_3_link": [cyl(0.035, 0.06, (0, 0.05, 0), ALONG_Y)],
}


def ur6(continuous=False) -> str:
    """The UR-style arm; ``continuous``: every +-2 pi joint becomes continuous."""
    parts = [link_xml("base_link", UR_SHAPES["base_link"], comment="fixed base at the origin")]
    for name, parent, child, xyz, axis, (lo, hi) in UR_JOINTS:
        free = continuous and hi > PI
        jtype = "continuous" if free else "revolute"
        limit = (None, None, 50, 3.0) if free else (lo, hi, 50, 3.0)
        parts.append(joint_xml(name, jtype, parent, child, xyz, NO_ROT, axis, limit))
        parts.append(
            link_xml(child, UR_SHAPES[child], "orange" if child == "wrist_3_link" else "grey")
        )
    # tool0: z along wrist_3's +y (the flange normal), as industrial tool frames are
    parts.append(joint_xml("tool_joint", "fixed", "wrist_3_link", "tool0", (0, UR_TOOL, 0),
                           (-HALF_PI, 0, 0)))  # fmt: skip
    parts.append(link_xml("tool0", comment="tool flange frame, z out of the flange"))
    kind = "continuous joints except the elbow: T^5 x I" if continuous else "+-2 pi joints: I^6"
    header = f"UR-style 6R arm (designed here), {kind}."
    return robot_xml("ur6_continuous" if continuous else "ur6", header, parts)


def write(path: Path, content) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8", newline="\n")
    print(f"wrote {path.relative_to(HERE.parent)}")


def main() -> None:
    write(HERE / "planar_2r.urdf", planar_arm("planar_2r", [1.0, 1.0]))
    write(HERE / "planar_3r.urdf", planar_arm("planar_3r", [1.0, 0.8, 0.6]))
    write(HERE / "se2_lbody.urdf", se2_lbody())
    write(HERE / "se2_lbody_polygon.json", json.dumps({"vertices": L_POLYGON}) + "\n")
    write(HERE / "free_flyer.urdf", free_flyer())
    write(HERE / "mobile_manipulator.urdf", mobile_manipulator())
    write(HERE / "arm7.urdf", arm7())
    write(HERE / "arm7.srdf", arm7_srdf("arm7"))
    write(HERE / "ur6.urdf", ur6())
    write(HERE / "ur6_continuous.urdf", ur6(continuous=True))

    mesh_shapes = {}
    for link, shapes in arm7_links():
        if link in FINGER_SHAPES:
            continue  # fingers stay boxes
        mesh = shapes_mesh(shapes)
        scale = 2 if link in HALF_SIZE_LINKS else 1
        if scale != 1:
            mesh.vertices = mesh.vertices / scale  # exact: a power of two
        write(HERE / "arm7_description" / "meshes" / f"{link}.stl", mesh.export(file_type="stl"))
        url = f"package://arm7_description/meshes/{link}.stl"
        mesh_shapes[link] = [
            {"type": "mesh", "filename": url, "scale": scale, "xyz": (0, 0, 0), "rpy": NO_ROT}
        ]
    write(HERE / "arm7_mesh.urdf", arm7(mesh_shapes))
    write(HERE / "arm7_mesh.srdf", arm7_srdf("arm7_mesh"))


if __name__ == "__main__":
    main()
