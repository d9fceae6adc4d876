"""The rows of the Hardening II table as generated CLI cases (shared with the soak).

Each case writes its files into a temporary directory and returns the
command line to run, the exit statuses allowed and a pattern the one-line
error must match. :func:`run_cli` runs ``cspace-ompl`` in a subprocess with an
address-space cap (``RLIMIT_AS``; Linux ignores ``RLIMIT_RSS``) and a wall-clock
limit, and reads the child's peak RSS from ``getrusage(RUSAGE_CHILDREN)``.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
MOVEIT = ROOT / "tests" / "data" / "moveit"

#: Address-space cap of a child: a normal ``plan`` maps about 550 MB.
AS_LIMIT = 3 * 2**30


@dataclass
class Outcome:
    """What one CLI run did."""

    status: int
    stdout: str
    stderr: str
    wall_s: float
    peak_rss_mb: float


def _limit_child() -> None:  # pragma: no cover - runs in the child
    resource.setrlimit(resource.RLIMIT_AS, (AS_LIMIT, AS_LIMIT))


def run_cli(argv: list[str], *, timeout: float = 60.0, env: dict | None = None) -> Outcome:
    """Run ``cspace-ompl argv`` in a fresh process under the caps.

    The peak RSS is that of this child alone: a fresh ``python -c`` wrapper
    runs it and reports ``RUSAGE_CHILDREN`` of its own single child.
    """
    wrapper = (
        "import resource, subprocess, sys, json\n"
        "p = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
        "ru = resource.getrusage(resource.RUSAGE_CHILDREN)\n"
        "sys.stdout.write(p.stdout); sys.stderr.write(p.stderr)\n"
        "sys.stderr.write('\\n@@RSS ' + str(ru.ru_maxrss) + '\\n')\n"
        "sys.exit(p.returncode if p.returncode >= 0 else 128 - p.returncode)\n"
    )
    cmd = [sys.executable, "-c", wrapper, sys.executable, "-m", "cspace_ompl.cli", *argv]
    full_env = dict(os.environ)
    full_env.update(env or {})
    t0 = time.perf_counter()
    proc = subprocess.run(
        cmd,
        capture_output=True,
        text=True,
        timeout=timeout,
        preexec_fn=_limit_child,
        env=full_env,
    )
    wall = time.perf_counter() - t0
    err, _, rss = proc.stderr.rpartition("\n@@RSS ")
    try:
        peak = int(rss.strip()) / 1024
    except ValueError:
        peak, err = float("nan"), proc.stderr
    status = proc.returncode
    if status > 128:  # the wrapper's encoding of a signal
        status = 128 - status
    return Outcome(status, proc.stdout, err.rstrip("\n"), wall, peak)


@dataclass
class Case:
    """One generated input: ``build(tmp) -> argv``; ``exits`` allowed; ``match`` in stderr."""

    name: str
    build: Callable[[Path], list[str]]
    exits: tuple[int, ...] = (2,)
    match: str = ""
    env: dict | None = None
    ci: bool = True  # False: a variant run only by the soak (benchmarks/fuzz_soak.py)


#: Variants of a row already covered in CI by a sibling case; the soak runs them.
SOAK_ONLY = {
    "urdf_utf-16",
    "urdf_utf-32_entity",
    "mesh_index_out_of_range_scene",
    "mesh_index_negative_urdf",
    "mesh_huge_vertex_scene",
    "mesh_nan_vertex_urdf",
    "mesh_nan_vertex_scene",
    "mesh_all_degenerate_scene",
    "dae_utf16",
    "obstacle_size_1e300",
    "alias_bomb_obstacle_name",
    "alias_bomb_expect_error",
    "alias_bomb_query_name",
    "moveit_alias_bomb_group_name",
    "moveit_alias_bomb_name",
    "moveit_alias_bomb_weight",
    "moveit_alias_bomb_position",
    "path_dev_urandom",
    "path_directory",
    "path_ragged",
    "path_strings",
    "path_wrong_names",
    "joint_step_zero",
    "resolution_tiny",
    "state_budget",
    "seed_5000_digits",
    "moveit_operation_map",
    "moveit_position_string",
    "polygon_dev_zero",
    "mesh_dev_zero",
    "mesh_fifo",
    "polygon_5000_digits",
    "polygon_non_utf8",
}


# -- files ---------------------------------------------------------------------------------
ARM = """<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"/>
  <link name="l1"><collision><geometry>{geom}</geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
"""


def urdf(tmp: Path, geom: str = '<box size="0.1 0.1 0.1"/>', name: str = "r") -> Path:
    p = tmp / "r.urdf"
    p.write_text(ARM.format(name=name, geom=geom))
    return p


def robot_scene(tmp: Path, urdf_path: Path) -> list[str]:
    """``plan`` on a one-query scene for the 1-joint robot of :func:`urdf` (meshes load)."""
    p = tmp / "rs.yaml"
    p.write_text(f"robot: {{urdf: {urdf_path}}}\nqueries:\n  - {{start: [0], goal: [1]}}\n")
    return ["plan", str(p)]


def ply(verts, faces, binary_double: bool = False) -> bytes:
    head = (
        "ply\nformat ascii 1.0\n"
        f"element vertex {len(verts)}\nproperty double x\nproperty double y\nproperty double z\n"
        f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    body = "".join(" ".join(repr(float(c)) for c in v) + "\n" for v in verts)
    body += "".join("3 " + " ".join(str(int(i)) for i in f) + "\n" for f in faces)
    return (head + body).encode()


TETRA = [[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]]


def scene2r(tmp: Path, body: str = "", queries: str | None = None, planner: str = "") -> Path:
    """A 2R scene file with extra top-level YAML ``body``."""
    q = queries if queries is not None else "queries:\n  - {name: q, start: [0, 0], goal: [1, 1]}\n"
    text = f"robot: {{urdf: {ROBOTS / 'planar_2r.urdf'}}}\n{body}{planner}{q}"
    p = tmp / "s.yaml"
    p.write_text(text)
    return p


def bomb(levels: int = 9, width: int = 10, leaf: str = '"x"') -> tuple[str, str]:
    """YAML anchors a0..aN, each a list of ``width`` aliases of the previous: width**N leaves."""
    lines = [f"a0: &a0 [{', '.join([leaf] * width)}]"]
    for k in range(1, levels + 1):
        lines.append(f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * width)}]")
    return "\n".join(lines) + "\n", f"*a{levels}"


def moveit_pair(tmp: Path, scene_extra: str = "", request_edit=None, scene_edit=None) -> str:
    """A copy of the shipped shelf problem, edited; returns ``SCENE:REQUEST``."""
    s = (MOVEIT / "shelf.scene.yaml").read_text()
    r = (MOVEIT / "shelf.request.yaml").read_text()
    if scene_edit:
        s = scene_edit(s)
    if request_edit:
        r = request_edit(r)
    (tmp / "m.scene.yaml").write_text(s + scene_extra)
    (tmp / "m.request.yaml").write_text(r)
    return f"{tmp / 'm.scene.yaml'}:{tmp / 'm.request.yaml'}"


def moveit_args(tmp: Path, pair: str) -> list[str]:
    return ["plan", pair, "--urdf", str(ROBOTS / "arm7.urdf"), "--srdf", str(ROBOTS / "arm7.srdf")]


def _bomb_into(text: str, key: str, anchor_block: str, alias: str) -> str:
    """Replace the first ``key: value`` line's value by ``alias`` and prepend the anchors."""
    out, done = [], False
    for line in text.splitlines():
        stripped = line.lstrip()
        if not done and stripped.startswith(f"{key}:"):
            indent = line[: len(line) - len(stripped)]
            out.append(f"{indent}{key}: {alias}")
            done = True
        else:
            out.append(line)
    assert done, key
    return (
        "x_bomb:\n"
        + "".join("  " + ln + "\n" for ln in anchor_block.splitlines())
        + "\n".join(out)
        + "\n"
    )


# -- the cases -------------------------------------------------------------------------------
def _cases() -> list[Case]:
    cases: list[Case] = []
    add = cases.append

    # Security and silent wrong answers.
    def pkg_dotdot(tmp):
        (tmp / "root").mkdir()
        (tmp / "outside.stl").write_bytes(b"solid x\nendsolid x\n")
        p = urdf(tmp, '<mesh filename="package://../outside.stl"/>')
        return ["info", str(p), "--package-root", str(tmp / "root")]

    add(Case("package_dotdot", pkg_dotdot, match="names the package '..'"))

    for enc, bom in (("utf-16", "UTF-16"), ("utf-32", "UTF-32")):

        def utf_entity(tmp, enc=enc):
            text = (
                f'<?xml version="1.0" encoding="{enc.upper()}"?>\n'
                '<!DOCTYPE r [<!ENTITY n "pwned">]>\n'
                '<robot name="&n;"><link name="a"/></robot>\n'
            )
            p = tmp / "r.urdf"
            p.write_bytes(text.encode(enc))
            return ["info", str(p)]

        add(Case(f"urdf_{enc}_entity", utf_entity, match=bom))

        def utf_plain(tmp, enc=enc):
            p = tmp / "r.urdf"
            p.write_bytes(ARM.format(name="r", geom='<box size="1 1 1"/>').encode(enc))
            return ["info", str(p)]

        add(Case(f"urdf_{enc}", utf_plain, match=bom))

    add(
        Case(
            "duplicate_keys",
            lambda t: ["plan", str(scene2r(t, "name: a\nname: b\n"))],
            match=r"duplicate key 'name' \(first on line 2, again on line 3\)",
        )
    )
    add(
        Case(
            "yaml12_float_tolerance",
            lambda t: [
                "plan",
                str(
                    scene2r(
                        t,
                        queries="queries:\n  - {name: q, start: [0, 0], goal: [1, 1], "
                        "tolerance: 1e-3}\n",
                        planner="planner: {time: 5}\n",
                    )
                ),
                "--json",
            ],
            exits=(0,),
            match="",
        )
    )

    # Meshes.
    for name, verts, faces, why in (
        ("mesh_index_out_of_range", TETRA, [[0, 1, 2], [0, 1, 99]], "out of range"),
        ("mesh_index_negative", TETRA, [[0, 1, 2], [0, -7, 2]], "out of range"),
        ("mesh_huge_vertex", [[0, 0, 0], [1e300, 0, 0], [0, 1, 0]], [[0, 1, 2]], "beyond"),
        ("mesh_nan_vertex", [[0, 0, 0], [float("nan"), 0, 0], [0, 1, 0]], [[0, 1, 2]], "finite"),
        ("mesh_all_degenerate", TETRA, [[0, 0, 1], [2, 2, 2]], "degenerate"),
    ):

        def mesh_urdf(tmp, verts=verts, faces=faces):
            (tmp / "m.ply").write_bytes(ply(verts, faces))
            return robot_scene(tmp, urdf(tmp, '<mesh filename="m.ply"/>'))

        add(Case(f"{name}_urdf", mesh_urdf, match=why))

        def mesh_scene(tmp, verts=verts, faces=faces):
            (tmp / "m.ply").write_bytes(ply(verts, faces))
            body = "obstacles:\n  - {name: m, type: mesh, file: m.ply, pose: {xyz: [1, 1, 0]}}\n"
            return ["plan", str(scene2r(tmp, body))]

        add(Case(f"{name}_scene", mesh_scene, match=why))

    def big_mesh(tmp):
        p = tmp / "big.stl"
        with open(p, "wb") as fh:  # a sparse 200 MB file: no disk used
            fh.truncate(200 * 2**20)
        return robot_scene(tmp, urdf(tmp, '<mesh filename="big.stl"/>'))

    add(Case("mesh_200mb", big_mesh, match="over the 64 MiB limit"))

    # A mesh that is a FIFO or a device (the URDF resolver refuses both; the model
    # cache's content digest no longer reads such files either).
    def special_mesh(target):
        def build(tmp):
            p = tmp / "m.stl"
            if target == "fifo":
                os.mkfifo(p)
            else:
                p.symlink_to(target)
            return robot_scene(tmp, urdf(tmp, '<mesh filename="m.stl"/>'))

        return build

    add(Case("mesh_fifo", special_mesh("fifo"), match="not found"))
    add(Case("mesh_dev_zero", special_mesh("/dev/zero"), match="climbs out"))

    def dae_entity(tmp):
        (tmp / "m.dae").write_text(
            '<?xml version="1.0"?>\n<!DOCTYPE c [<!ENTITY x SYSTEM "file:///etc/passwd">]>\n'
            '<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema">&x;</COLLADA>\n'
        )
        return robot_scene(tmp, urdf(tmp, '<mesh filename="m.dae"/>'))

    add(Case("dae_entity", dae_entity, match="DTD or XML entities"))

    def dae_utf16(tmp):
        (tmp / "m.dae").write_bytes('<?xml version="1.0"?><COLLADA/>'.encode("utf-16"))
        return robot_scene(tmp, urdf(tmp, '<mesh filename="m.dae"/>'))

    add(Case("dae_utf16", dae_utf16, match="UTF-16"))

    add(
        Case(
            "obstacle_pose_1e300",
            lambda t: [
                "plan",
                str(
                    scene2r(
                        t,
                        "obstacles:\n  - {name: b, type: box, size: [1, 1, 1], "
                        "pose: {xyz: [1e300, 0, 0]}}\n",
                    )
                ),
            ],
            match="max_coordinate",
        )
    )
    add(
        Case(
            "obstacle_size_1e300",
            lambda t: [
                "plan",
                str(scene2r(t, "obstacles:\n  - {name: b, type: sphere, radius: 1e300}\n")),
            ],
            match="max_coordinate",
        )
    )

    # Alias bombs in scene fields.
    anchors, alias = bomb()
    for where in ("name", "obstacle_name", "expect_error", "query_name"):

        def scene_bomb(tmp, where=where):
            if where == "name":
                body = f"x_bomb:\n{_indent(anchors)}name: {alias}\n"
                return ["plan", str(scene2r(tmp, body))]
            if where == "obstacle_name":
                body = (
                    f"x_bomb:\n{_indent(anchors)}obstacles:\n"
                    f"  - {{name: {alias}, type: sphere, radius: 0.1}}\n"
                )
                return ["plan", str(scene2r(tmp, body))]
            if where == "expect_error":
                body = f"x_bomb:\n{_indent(anchors)}expect: {{error: {alias}}}\n"
                return ["plan", str(scene2r(tmp, body))]
            body = f"x_bomb:\n{_indent(anchors)}"
            q = f"queries:\n  - {{name: {alias}, start: [0, 0], goal: [1, 1]}}\n"
            return ["plan", str(scene2r(tmp, body, queries=q))]

        add(Case(f"alias_bomb_{where}", scene_bomb, match="alias"))

    def many_obstacles(tmp):
        a0 = "{name: o, type: sphere, radius: 0.01, pose: {xyz: [5, 5, 0]}}"
        lines = [f"  a0: &a0 [{', '.join([a0] * 10)}]"]
        for k in range(1, 5):
            lines.append(f"  a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 10)}]")
        body = "x_bomb:\n" + "\n".join(lines) + "\nobstacles: *a4\n"
        return ["plan", str(scene2r(tmp, body))]

    add(Case("alias_1e5_obstacles", many_obstacles, match="alias"))

    def many_queries(tmp):
        q0 = "{start: [0, 0], goal: [1, 1]}"
        lines = [f"  a0: &a0 [{', '.join([q0] * 10)}]"]
        for k in range(1, 5):
            lines.append(f"  a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 10)}]")
        body = "x_bomb:\n" + "\n".join(lines) + "\n"
        return ["plan", str(scene2r(tmp, body, queries="queries: *a4\n"))]

    add(Case("alias_1e5_queries", many_queries, match="alias"))

    # Alias bombs in MoveIt fields.
    for key, in_request in (
        ("planner_id", True),
        ("group_name", True),
        ("position", True),
        ("weight", True),
        ("name", False),
        ("entry_names", False),
    ):

        def moveit_bomb(tmp, key=key, in_request=in_request):
            edit = (lambda s: _bomb_into(s, key, anchors, alias)) if key != "weight" else None
            if key == "weight":

                def edit(s):
                    s = s.replace(
                        "{joint_name: joint1, position: 1.108}",
                        f"{{joint_name: joint1, position: 1.108, weight: {alias}}}",
                    )
                    return "x_bomb:\n" + _indent(anchors) + s

            if key == "entry_names":

                def sedit(s):
                    return (
                        "x_bomb:\n"
                        + _indent(anchors)
                        + s
                        + f"allowed_collision_matrix:\n  entry_names: {alias}\n"
                        "  entry_values: []\n"
                    )

                return moveit_args(tmp, moveit_pair(tmp, scene_edit=sedit))
            if in_request:
                return moveit_args(tmp, moveit_pair(tmp, request_edit=edit))
            return moveit_args(tmp, moveit_pair(tmp, scene_edit=edit))

        add(Case(f"moveit_alias_bomb_{key}", moveit_bomb, match="alias"))

    # Deep nesting.
    deep = "[" * 2000 + "]" * 2000
    add(
        Case(
            "deep_scene",
            lambda t: ["plan", str(scene2r(t, f"name: {deep}\n"))],
            match="max_depth",
        )
    )
    add(
        Case(
            "deep_moveit_scene",
            lambda t: moveit_args(t, moveit_pair(t, scene_edit=lambda s: s + f"x_deep: {deep}\n")),
            match="max_depth",
        )
    )

    def deep_json(tmp):
        (tmp / "p.json").write_text(deep)
        return ["validate", str(scene2r(tmp)), "--path", str(tmp / "p.json")]

    add(Case("deep_path_json", deep_json, match="max_depth"))

    # validate --path.
    def path_case(content: bytes | None, extra=(), special=None):
        def build(tmp):
            p = tmp / "p.json"
            if special == "fifo":
                os.mkfifo(p)
            elif special is not None:
                p = Path(special)
            else:
                p.write_bytes(content)
            return ["validate", str(scene2r(tmp)), "--path", str(p), *extra]

        return build

    add(Case("path_dev_zero", path_case(None, special="/dev/zero"), match="not a regular file"))
    add(Case("path_dev_urandom", path_case(None, special="/dev/urandom"), match="regular file"))
    add(Case("path_fifo", path_case(None, special="fifo"), match="FIFO"))
    add(Case("path_directory", path_case(None, special="/tmp"), match="directory"))
    add(Case("path_non_utf8", path_case(b"[[0, 0], [1, \xff]]"), match="UTF-8"))
    add(Case("path_5000_digits", path_case(b"[[" + b"1" * 5000 + b", 0]]"), match="digits"))
    add(Case("path_wrong_rows", path_case(b'[{"path": 5}, 3]'), match="not a JSON object"))
    add(
        Case(
            "path_wrong_names",
            path_case(b'{"joint_names": [1, 2], "path": [[0, 0]]}'),
            match="joint_names",
        )
    )
    add(Case("path_ragged", path_case(b"[[0, 0], [1]]"), match="numeric waypoints"))
    add(Case("path_strings", path_case(b'[["a", "b"]]'), match="numeric waypoints"))
    good = b"[[0, 0], [1, 1]]"
    add(Case("joint_step_zero", path_case(good, ("--joint-step", "0")), match="joint step"))
    add(Case("joint_step_nan", path_case(good, ("--joint-step", "nan")), match="joint step"))
    add(Case("joint_step_tiny", path_case(good, ("--joint-step", "1e-300")), match="floor"))
    add(
        Case(
            "resolution_tiny",
            path_case(good, ("--resolution", "1e-300")),
            match="resolution",
        )
    )
    add(
        Case(
            "state_budget",
            path_case(b"[" + b", ".join([b"[0, 0], [3, 3]"] * 12) + b"]", ("--joint-step", "1e-5")),
            match="max_check_states",
        )
    )
    add(Case("resolution_huge", path_case(good, ("--resolution", "1e9")), match="reach"))

    # Numbers.
    big = "1" * 5000
    add(
        Case(
            "time_5000_digits",
            lambda t: ["plan", str(scene2r(t, planner=f"planner: {{time: {big}}}\n"))],
            match="digits",
        )
    )
    add(
        Case(
            "seed_5000_digits",
            lambda t: ["plan", str(scene2r(t, planner=f"planner: {{seed: {big}}}\n"))],
            match="digits",
        )
    )
    add(
        Case(
            "seed_over_64_bits",
            lambda t: ["plan", str(scene2r(t, planner=f"planner: {{seed: {2**70}}}\n"))],
            match="64 bits",
        )
    )

    def unsolvable_1e9(tmp):
        src = (ROOT / "tests" / "data" / "scenes" / "2r_unsolvable.yaml").read_text()
        src = src.replace("../../../robots", str(ROBOTS)).replace("time: 0.5", "time: 1e9")
        (tmp / "u.yaml").write_text(src)
        return ["plan", str(tmp / "u.yaml"), "--json"]

    add(
        Case(
            "time_1e9_clamped",
            unsolvable_1e9,
            exits=(0,),
            match="above the 2 s cap",
            env={"CSPACE_OMPL_MAX_TIME_S": "2"},
        )
    )
    add(
        Case(
            "moveit_time_1e308",
            lambda t: moveit_args(
                t,
                moveit_pair(
                    t,
                    request_edit=lambda r: r.replace(
                        "allowed_planning_time: 5", "allowed_planning_time: 1e308"
                    ),
                ),
            ),
            exits=(0,),
            match="above the 3600 s cap",
        )
    )
    for params, why in (
        ("{name: FMT, params: {radius_multiplier: -5}}", "radius_multiplier"),
        ("{name: KPIECE1, params: {border_fraction: 7}}", "border_fraction"),
        ("{name: RRT, params: {range: -1}}", "range"),
        ("{name: RRT, params: {range: .nan}}", "range"),
        ("{name: RRT, params: {range: true}}", "range"),
        ("{name: RRT, params: {goal_bias: 2}}", "goal_bias"),
        ("{name: FMT, params: {num_samples: 1e12}}", "num_samples"),
        ("{name: PRM, params: {max_nearest_neighbors: abc}}", "max_nearest_neighbors"),
        ("{name: RRT, params: {intermediate_states: 3}, time: 5}", "intermediate_states"),
        ("{name: PRM, params: {default_connection_strategy: 1}}", "cannot be set"),
    ):
        add(
            Case(
                f"params_{why}_{len(cases)}",
                lambda t, params=params: [
                    "plan",
                    str(scene2r(t, planner=f"planner: {params}\n")),
                ],
                match=why,
            )
        )

    # MoveIt quirks.
    for op in ("[0, 1]", "{a: 1}"):
        add(
            Case(
                f"moveit_operation_{'list' if op[0] == '[' else 'map'}",
                lambda t, op=op: moveit_args(
                    t,
                    moveit_pair(
                        t,
                        scene_edit=lambda s: s.replace(
                            "- id: shelf", f"- id: shelf\n      operation: {op}"
                        ),
                    ),
                ),
                match="operation",
            )
        )
    add(Case("held_joint_string", _held_string, match="joint3"))

    def chain(tmp):
        parts = ['<robot name="chain">', '<link name="l0"/>']
        for i in range(1, 10_001):
            parts.append(
                f'<link name="l{i}"/><joint name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
                f'<child link="l{i}"/><axis xyz="0 0 1"/>'
                '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
            )
        (tmp / "chain.urdf").write_text("\n".join([*parts, "</robot>"]))
        return ["info", str(tmp / "chain.urdf")]

    add(Case("chain_10000_links", chain, match="max_links"))
    add(
        Case(
            "moveit_position_string",
            lambda t: moveit_args(
                t,
                moveit_pair(
                    t, request_edit=lambda r: r.replace("position: 1.108", "position: 'abc'")
                ),
            ),
            match="number",
        )
    )

    # Polygon JSON (minkowski, slices, cobs --obstacle-polygon): found in Hardening II's
    # second pass, read unbounded before (deep nesting: exit 3; a FIFO: a hang).
    square = '{"vertices": [[0, 0], [1, 0], [1, 1], [0, 1]]}'

    def polygon_case(content: bytes | None, special=None):
        def build(tmp):
            p = tmp / "a.json"
            if special == "fifo":
                os.mkfifo(p)
            elif special is not None:
                p = Path(special)
            else:
                p.write_bytes(content)
            (tmp / "b.json").write_text(square)
            return ["minkowski", str(p), str(tmp / "b.json")]

        return build

    add(Case("polygon_deep_json", polygon_case(deep.encode()), match="max_depth"))
    add(Case("polygon_fifo", polygon_case(None, special="fifo"), match="FIFO"))
    add(Case("polygon_dev_zero", polygon_case(None, special="/dev/zero"), match="regular file"))
    add(
        Case(
            "polygon_5000_digits",
            polygon_case(square.replace("[1, 1]", f"[{'1' * 5000}, 1]").encode()),
            match="digits",
        )
    )
    add(Case("polygon_non_utf8", polygon_case(b'{"vertices": [[0, \xff]]}'), match="UTF-8"))
    return cases


def _held_string(tmp: Path) -> list[str]:
    text = (
        f"robot: {{urdf: {ROBOTS / 'arm7.urdf'}, joints: [joint1, joint2],"
        " fixed: {joint3: 'abc'}}\n"
        "queries:\n  - {name: q, start: [0, 0], goal: [1, 1]}\n"
    )
    (tmp / "h.yaml").write_text(text)
    return ["plan", str(tmp / "h.yaml")]


def _indent(block: str) -> str:
    return "".join("  " + ln + "\n" for ln in block.splitlines())


def _params_soak_only(cases: list[Case]) -> None:
    keep = ("radius_multiplier", "border_fraction")
    seen_range = 0
    for c in cases:
        if c.name.startswith("params_"):
            if c.name.startswith("params_range_"):
                seen_range += 1
                continue
            if not any(k in c.name for k in keep):
                c.ci = False
        if c.name in SOAK_ONLY:
            c.ci = False


CASES = _cases()
_params_soak_only(CASES)
#: The cases CI runs (one per row of the table, at least).
CI_CASES = [c for c in CASES if c.ci]
