"""The compact World (obstacle table, arrays, FCL objects on demand) answers as the eager one did.

The reference is the previous construction, kept here: one padded Shape, one FCL
geometry and one CollisionObject per obstacle, the broad phase built at once,
and bounds from ``Shape.world_aabb``. The real checker (fast path, NumPy mode
with the dense prefilter, NumPy mode with FCL's broad phase above 256
obstacles, and the pure FCL mode) must give exactly the same state and edge
verdicts and clearances with both worlds. A scene file's obstacles read
through the consuming reader must equal the obstacles built one by one.
"""

from __future__ import annotations

from pathlib import Path

import fcl
import numpy as np
import pytest

from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.collision._obstacle_table import ObstacleTable
from cspace_ompl.collision._shapes import fcl_transform
from cspace_ompl.errors import InputError, SceneError
from cspace_ompl.robot import load_robot
from cspace_ompl.topology import matrix_from_quaternion

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
KINDS = ("box", "sphere", "cylinder", "capsule", "cone")


class EagerWorld(World):
    """The previous World: every shape, geometry, object and the broad phase built at once."""

    def __init__(self, obstacles, padding=0.0):
        super().__init__(obstacles, padding)
        obs = list(obstacles)
        self.shapes = [o.shape(padding) for o in obs]
        self.objects = [
            fcl.CollisionObject(s.geometry, fcl_transform(s.local)) for s in self.shapes
        ]
        self._index = {id(o): i for i, o in enumerate(self.objects)}
        self._manager = fcl.DynamicAABBTreeCollisionManager()
        if self.objects:
            self._manager.registerObjects(self.objects)
        self._manager.setup()
        boxes = [s.world_aabb() for s in self.shapes]
        self.aabb_lo = np.array([b[0] for b in boxes]).reshape(-1, 3)
        self.aabb_hi = np.array([b[1] for b in boxes]).reshape(-1, 3)


def _obstacles(n: int, seed: int, spread: float, size: tuple[float, float]):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        kind = KINDS[i % len(KINDS)]
        pose = np.eye(4)
        q = rng.normal(size=4)
        pose[:3, :3] = matrix_from_quaternion(q / np.linalg.norm(q))
        pose[:3, 3] = rng.uniform(-spread, spread, 3)
        if np.linalg.norm(pose[:2, 3]) < 0.3:  # keep the arm's base free
            pose[:2, 3] += 0.6 * np.sign(pose[:2, 3])
        n_size = {"box": 3, "sphere": 1}.get(kind, 2)
        dims = rng.uniform(*size, n_size)
        if i % 7 == 0:  # repeated sizes share one FCL geometry
            dims = np.full(n_size, 0.1)
        out.append(Obstacle(f"o{i}", kind, tuple(dims), pose))
    return out


@pytest.fixture(scope="module")
def arm():
    return load_robot(ROBOTS / "arm7.urdf")


def _compare(model, obstacles, padding, modes, *, n_states, n_edges, n_clear, seed=0):
    compact, eager = World(obstacles, padding), EagerWorld(obstacles, padding)
    assert np.array_equal(compact.aabb_lo, eager.aabb_lo)
    assert np.array_equal(compact.aabb_hi, eager.aabb_hi)
    for a, b in zip(compact.shapes, eager.shapes, strict=True):
        assert (a.kind, a.size, a.radius) == (b.kind, b.size, b.radius)
        assert np.array_equal(a.local, b.local) and np.array_equal(a.center, b.center)
    rng = np.random.default_rng(seed)
    n_valid = 0
    for mode in modes:
        c1 = RobotChecker(model, compact, mode=mode)
        c2 = RobotChecker(model, eager, mode=mode)
        Q = c1.spec.sample(rng, n_states)
        v1 = [c1.is_valid(q) for q in Q]
        v2 = [c2.is_valid(q) for q in Q]
        assert v1 == v2, mode
        assert np.array_equal(c1.is_valid_batch(Q), c2.is_valid_batch(Q)), mode
        n_valid += sum(v1)
        # short edges from valid states, so both verdicts occur
        starts = Q[np.flatnonzero(v1)[:n_edges]]
        ends = starts + rng.normal(scale=0.05, size=starts.shape)
        e1 = [c1.check_motion(a, b) for a, b in zip(starts, ends)]
        e2 = [c2.check_motion(a, b) for a, b in zip(starts, ends)]
        assert e1 == e2, mode
        assert 0 < sum(e1) < len(e1), "edges of both verdicts"
        for q in Q[:n_clear]:
            assert c1.clearance(q) == c2.clearance(q), mode
        q = Q[np.flatnonzero(~np.array(v1))[0]]
        assert c1.collisions(q) == c2.collisions(q)
    return n_valid, n_states * len(modes)


def test_compact_world_verdicts_equal_the_eager_world(arm):
    obstacles = _obstacles(120, seed=1, spread=0.9, size=(0.03, 0.25))
    valid, total = _compare(
        arm, obstacles, 0.0, ("fast", "numpy"), n_states=1000, n_edges=150, n_clear=8
    )
    assert 0.2 * total < valid < 0.9 * total, "a mix of free and colliding states"


def test_compact_world_verdicts_equal_with_padding_and_broad_phase(arm):
    # 400 obstacles: above the dense prefilter's 256, so NumPy mode uses the broad phase
    obstacles = _obstacles(400, seed=2, spread=1.5, size=(0.02, 0.1))
    valid, total = _compare(
        arm, obstacles, 0.02, ("fast", "numpy"), n_states=800, n_edges=80, n_clear=2
    )
    assert 0.2 * total < valid < 0.95 * total


def test_fcl_mode_and_a_mesh_obstacle(arm):
    verts = np.array([[0, 0, 0], [0.3, 0, 0], [0, 0.3, 0], [0, 0, 0.3]], dtype=float)
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    pose = np.eye(4)
    pose[:3, 3] = (0.3, 0.1, 0.5)
    obstacles = [
        *_obstacles(40, seed=3, spread=0.8, size=(0.05, 0.3)),
        Obstacle("tet", "mesh", (1.0, 1.0, 1.0), pose, vertices=verts, faces=faces),
    ]
    _compare(arm, obstacles, 0.01, ("fcl",), n_states=300, n_edges=40, n_clear=10, seed=4)


def test_only_the_objects_a_check_needs_are_built(arm):
    obstacles = _obstacles(3000, seed=5, spread=20.0, size=(0.05, 0.3))
    world = World(obstacles)
    chk = RobotChecker(arm, world)
    rng = np.random.default_rng(0)
    for q in chk.spec.sample(rng, 200):
        chk.is_valid(q)
    assert world._manager is None, "the fast path never needs the broad phase"
    assert len(world._objects) < 300, "FCL objects only for candidates"
    n_kinds = len({(k, o.size) for k, o in ((o.kind, o) for o in obstacles)})
    assert len(world._geoms) <= min(n_kinds, len(world._objects))
    same = [i for i in range(0, 3000, 7)][:3]
    geoms = {id(world._geometry(i)) for i in same if obstacles[i].kind == obstacles[same[0]].kind}
    assert len(geoms) == 1, "equal kind and size share one geometry"


def test_table_reads_back_the_obstacles():
    obstacles = _obstacles(50, seed=6, spread=2.0, size=(0.1, 0.5))
    table = ObstacleTable(obstacles)
    world = World(table)
    assert world.obstacles is table
    for a, b in zip(world.obstacles, obstacles, strict=True):
        assert (a.name, a.kind, a.size) == (b.name, b.kind, b.size)
        assert np.array_equal(a.pose, b.pose)
    assert world.obstacles[-1].name == "o49" and len(world.obstacles[2:5]) == 3
    world.obstacles[0].pose[:] = 0  # a copy: the world is unchanged
    assert world.obstacles[0].pose[3, 3] == 1.0
    assert world.name_of(world.objects[7]) == "o7" and world.name_of(object()) == "?"
    assert len(list(world.manager.getObjects())) == 50
    with pytest.raises(InputError, match="read-only"):
        table.append(obstacles[0])  # the world owns the table now
    assert World([*world.obstacles, Obstacle("x", "sphere", (1.0,))]).names[-1] == "x"
    with pytest.raises(IndexError):
        world.obstacles[50]
    with pytest.raises(IndexError):
        world.objects[-51]


def test_table_caps_name_the_obstacle():
    far = np.eye(4)
    far[:3, 3] = (0, 2e4, 0)
    table = ObstacleTable([Obstacle("a", "sphere", (1.0,)), Obstacle("far", "sphere", (1.0,), far)])
    with pytest.raises(SceneError, match=r"obstacle 'far'.*position .* beyond the 10000 m limit"):
        World(table)
    with pytest.raises(SceneError, match=r"size \[20000.0\] is beyond"):
        World(ObstacleTable([Obstacle("big", "sphere", (2e4,))]))
    with pytest.raises(SceneError, match=r"\['a'\] are used twice"):
        World(ObstacleTable([Obstacle("a", "sphere", (1.0,))] * 2))
    with pytest.raises(InputError):
        World([Obstacle("a", "sphere", (1.0,)), "b"])


def _scene_text(n: int) -> str:
    rows = []
    rng = np.random.default_rng(7)
    for i in range(n):
        x, y, z = rng.uniform(-3, 3, 3)
        kind = ("box", "sphere", "cylinder")[i % 3]
        shape = {
            "box": "size: [0.1, 0.2, 0.3]",
            "sphere": "radius: 0.15",
            "cylinder": "radius: 0.1, length: 0.4",
        }[kind]
        rows.append(
            f"  - {{name: o{i}, type: {kind}, {shape}, "
            f"pose: {{xyz: [{x:.4f}, {y:.4f}, {z:.4f}], rpy: [0.1, 0.2, {i / n:.3f}]}}}}"
        )
    return (
        f"robot: {{urdf: {ROBOTS / 'arm7.urdf'}}}\nobstacles:\n"
        + "\n".join(rows)
        + "\nqueries:\n  - {start: [0, 0, 0, 0, 0, 0, 0, 0], goal: [0.1, 0, 0, 0, 0, 0, 0, 0]}\n"
    )


def test_scene_reader_consumes_into_the_table(tmp_path):
    from cspace_ompl._yaml import load_yaml
    from cspace_ompl.scene import load_scene
    from cspace_ompl.scene._scene import _obstacle

    p = tmp_path / "s.yaml"
    p.write_text(_scene_text(300))
    scene = load_scene(p)
    table = scene.checker.world.obstacles
    assert isinstance(table, ObstacleTable) and len(table) == 300
    data = load_yaml(p.read_text(), str(p), "scene", SceneError)
    one_by_one = [_obstacle(o, i, tmp_path, str(p)) for i, o in enumerate(data["obstacles"])]
    for a, b in zip(table, one_by_one, strict=True):
        assert (a.name, a.kind, a.size) == (b.name, b.kind, b.size)
        assert np.array_equal(a.pose, b.pose)


def test_moveit_reader_consumes_into_the_table(arm):
    from cspace_ompl.scene._moveit import load_planning_scene

    data = Path(__file__).parent / "data" / "moveit" / "shelf.scene.yaml"
    ps = load_planning_scene(data, model=arm)
    assert isinstance(ps.obstacles, ObstacleTable)
    assert ps.obstacles.names == [f"shelf/{k}" for k in range(6)]
    back = ps.obstacles[0]
    assert back.size == (0.02, 0.5, 1.0)
    np.testing.assert_allclose(back.pose[:3, 3], (0.62 + 0.14, 0.0, 0.5))


def test_yaml_sink_streams_the_top_level_list_only():
    from cspace_ompl._yaml import load_yaml

    text = (
        "name: s\nobstacles:\n  - {a: 1}\n  - &x {b: [1, 2]}\n  - *x\n"
        "other: [{c: 3}]\nnested: {obstacles: [1, 2]}\n"
    )
    got = []
    data = load_yaml(text, "f", "scene", SceneError, {"obstacles": lambda v, i: got.append((i, v))})
    assert got == [(0, {"a": 1}), (1, {"b": [1, 2]}), (2, {"b": [1, 2]})]
    assert data == {
        "name": "s",
        "obstacles": [],
        "other": [{"c": 3}],
        "nested": {"obstacles": [1, 2]},
    }
    # an anchored list, or one given by an alias, is left in the data
    for text in ("obstacles: &l [1, 2]\n", "a: &l [1, 2]\nobstacles: *l\n"):
        got.clear()
        data = load_yaml(text, "f", "scene", SceneError, {"obstacles": lambda v, i: got.append(v)})
        assert got == [] and data["obstacles"] == [1, 2]


def test_streamed_scene_errors_name_the_item_and_the_cap(tmp_path):
    from cspace_ompl import _limits
    from cspace_ompl.scene import load_scene

    p = tmp_path / "s.yaml"
    text = _scene_text(30)
    p.write_text(text.replace("name: o15, type: box", "name: o15, type: boxx"))
    with pytest.raises(SceneError, match=r"obstacles\[15\]\.type"):
        load_scene(p)
    p.write_text(text)
    _limits.set_limit("max_obstacles", 20)
    try:
        with pytest.raises(SceneError, match=r"more than 20 obstacles \(max_obstacles\)"):
            load_scene(p)
    finally:
        _limits.reset_limits()
    # a list given by an alias is consumed from the data: the same table
    from cspace_ompl._yaml import load_yaml
    from cspace_ompl.scene._obstacle_stream import ObstacleSink, read_obstacles
    from cspace_ompl.scene._scene import _obstacle

    _, _, rest = text.partition("obstacles:\n")
    rows, _, _ = rest.partition("\nqueries:")
    tables = []
    for doc in (f"obstacles:\n{rows}\n", f"x: &l\n{rows}\nobstacles: *l\n"):
        sink = ObstacleSink(lambda o, i: _obstacle(o, i, tmp_path, "f"), "f")
        data = load_yaml(doc, "f", "scene", SceneError, {"obstacles": sink})
        tables.append(read_obstacles(data, "obstacles", "f", sink.build, sink=sink))
        assert data["obstacles"] == ([] if len(tables) == 1 else [None] * 30)
    assert tables[0].names == tables[1].names == [f"o{i}" for i in range(30)]
    assert np.array_equal(tables[0].arrays()[2], tables[1].arrays()[2])


def test_cache_digest_never_reads_special_or_oversized_files(tmp_path):
    import os

    from cspace_ompl import _limits
    from cspace_ompl._diskcache import file_digest

    fifo = tmp_path / "f.stl"
    os.mkfifo(fifo)
    assert file_digest(fifo).startswith("not-a-regular-file")  # would block if opened
    assert file_digest("/dev/zero").startswith("not-a-regular-file")  # would never end
    big = tmp_path / "big.stl"
    with open(big, "wb") as fh:
        fh.truncate(3 * 2**20)
    _limits.set_limit("max_mesh_mb", 1)
    _limits.set_limit("max_xml_mb", 1)
    _limits.set_limit("max_yaml_mb", 1)
    try:
        assert file_digest(big).startswith("over-the-caps:3145728:")
    finally:
        _limits.reset_limits()
    assert len(file_digest(big)) == 64  # within the caps: the bytes' SHA-256
    assert file_digest(tmp_path / "nope") == "missing"


@pytest.mark.parametrize(
    "text",
    [
        "1.5", "-0.0", "+1.", "1e5", "1E-3", ".5", "-.5e3", "010", "-0", "+7", "1_000",
        "0x1F", "0o17", "1.5e", "yes", "null", "~", "2001-12-14", "1:30", ".inf", "-.inf",
        "12345678901234567890", "123456789012345678", "'1.5'", '"7"', "1e400", "0.1",
    ],
)  # fmt: skip
def test_stream_loader_fast_scalars_equal_the_bounded_loader(text):
    import math

    import yaml

    from cspace_ompl._yaml import BoundedLoader
    from cspace_ompl._yaml_stream import stream_load

    doc = f"a: {text}\nb: [{text}, {text}]\n"
    got, want = stream_load(doc), yaml.load(doc, Loader=BoundedLoader)
    for a, b in ((got["a"], want["a"]), *zip(got["b"], want["b"])):
        assert type(a) is type(b)
        assert a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))
        if isinstance(a, float):
            assert math.copysign(1, a) == math.copysign(1, b)
