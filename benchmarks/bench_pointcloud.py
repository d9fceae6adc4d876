"""Point clouds and octomaps in place of the perf scenes' obstacles (issue 24's targets).

For each perf scene (``tests/data/perf/``, the mesh 7-DoF arm), the obstacles are
replaced by a cloud of ``--points`` points (100,000) sampled uniformly on their
surfaces, each a sphere of ``--radius`` (1 cm). The surfaces are those of the
obstacles shrunk by the radius (a box's edges by twice it, a cylinder's radius by
it), so that the spheres fill out the obstacles as they were: on the original
surfaces the cloud would grow every obstacle by 1 cm, which puts the start or goal
of half of the perf problems in collision (``--no-inset`` measures that). The run
prints:

* **state check**: the median time per state of ``is_valid_batch`` on the same
  400 random states, cloud against the original obstacles (target: <= 3x);
* **planning**: RRTConnect with the default settings (1 s, seeds 1-3), median
  total time, cloud against the original scene (target: <= 3x), and every
  returned path re-checked by ``validate_path`` against the cloud world; and the
  cost of one edge check (``check_motion``, 30% of the way between two free random
  states) with the states it evaluates, which is where planning spends its time;
* **exactness**: the fast path against FCL references built from the raw data
  (FCL's broad phase over one ``fcl.Sphere`` per point; ``fcl.OcTree`` of the
  same surfaces voxelised at ``--octomap-res``) on ``--states`` random states at
  contact distances of 0-2 radii (half free within a radius of the spheres, half
  touching them but clear of their centres) and ``--edges`` edges between them
  (target: 0 disagreements);
* **structures** (``--structures``): the cost of one ball query against the
  dense grid this project uses, a voxel hash and a k-d tree, on the same cloud;
* **MPlib 0.2.1** (``--mplib``): ``update_point_cloud`` (an octree of
  ``--mplib-resolution`` cells, 1 cm) + ``plan_qpos`` (``--mplib-time``, 2 s) on the
  same arm, query and cloud (``--mplib-scene``, table_objects_1) in its own venv
  (``benchmarks/_mplib_venv.py``), against ours (the cloud replaced in the live world,
  grid included, then a plan), and the share of its paths that our dense re-check
  finds in collision with the 1 cm spheres.

``python benchmarks/bench_pointcloud.py [--quick] [--scenes table_objects_1,...]``
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))


def _median_time(fn, repeats: int = 5) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _problems(names):
    from cspace_ompl.scene import ModelCache, load_scene

    cache = ModelCache()
    perf = ROOT / "tests" / "data" / "perf"
    if names:
        paths = [perf / f"{n}.yaml" for n in names]
    else:
        paths = sorted(perf.glob("*_[0-9].yaml"))
    return [(p.stem, load_scene(p, cache=cache)) for p in paths]


def _inset(obstacles, r: float) -> list:
    """The obstacles shrunk by ``r`` (boxes: every edge by 2 r; spheres, cylinders,
    capsules and cones: the radius by r, cylinders and cones their length by 2 r; at
    least 0.1 mm), so that spheres of radius r on their surfaces fill out the originals."""
    from cspace_ompl.collision import Obstacle

    out = []
    for o in obstacles:
        s = np.asarray(o.size, dtype=float)
        if o.kind == "box":
            s = s - 2 * r
        elif o.kind in ("cylinder", "cone"):
            s = s - np.array([r, 2 * r])
        elif o.kind in ("sphere", "capsule"):
            s = s - np.array([r, 0.0][: len(s)])
        else:
            out.append(o)
            continue
        out.append(Obstacle(o.name, o.kind, tuple(np.maximum(s, 1e-4)), o.pose))
    return out


def _scan(scene, args, rng) -> np.ndarray:
    from cspace_ompl.collision import surface_points

    obs = list(scene.checker.world.obstacles)
    if not args.no_inset:
        obs = _inset(obs, args.radius)
    return surface_points(obs, args.points, rng)


def _cloud_checker(scene, world):
    from cspace_ompl.collision import RobotChecker

    fast = scene.checker
    return RobotChecker(
        fast.model, world, joints=fast.group, srdf=scene.srdf, acm=list(fast.allowed)
    )


# -- speed ---------------------------------------------------------------------------------
def speed(problems, args, rng) -> list[dict]:
    from cspace_ompl import plan
    from cspace_ompl.collision import PointCloud, World
    from cspace_ompl.scene._validate import validate_path

    rows = []
    for name, scene in problems:
        fast = scene.checker
        t = time.perf_counter()
        pts = _scan(scene, args, rng)
        cloud = PointCloud("scan", pts, args.radius)
        chk = _cloud_checker(scene, World([cloud]))
        build = time.perf_counter() - t
        Q = fast.spec.sample(rng, 400)
        for c in (fast, chk):
            c.is_valid_batch(Q[:4])
        t_orig = _median_time(lambda: fast.is_valid_batch(Q)) / len(Q)
        t_cloud = _median_time(lambda: chk.is_valid_batch(Q)) / len(Q)
        q = scene.queries[0]
        row = {
            "scene": name,
            "build_s": build,
            "state_us": t_orig * 1e6,
            "cloud_state_us": t_cloud * 1e6,
        }
        ok = chk.is_valid(q.start) and chk.is_valid(q.goal) if np.ndim(q.goal) == 1 else True
        if not ok:
            row["skipped"] = "the start or goal is in collision with the cloud"
            rows.append(row)
            print(f"  {name}: states {t_cloud / t_orig:.2f}x; planning skipped ({row['skipped']})")
            continue
        # edges the planner would check: from free states, 30% of the way to another
        free = Q[fast.is_valid_batch(Q) & chk.is_valid_batch(Q)]
        E = [(free[i], free[i] + 0.3 * (free[i + 1] - free[i])) for i in range(len(free) - 1)]
        for c, key in ((fast, "edge"), (chk, "cloud_edge")):
            c.check_motion(*E[0])
            t, evals = time.perf_counter(), 0
            for a, b in E:
                c.check_motion(a, b)
                evals += int(c._fast.counts[0]) if c._fast is not None else 0
            row[key + "_us"] = (time.perf_counter() - t) / len(E) * 1e6
            row[key + "_evals"] = evals / len(E)
        po, pc, solved, solved0, invalid = [], [], 0, 0, 0
        params = scene.planner.params or None
        for s in range(args.seeds):
            kw = dict(planner="RRTConnect", time=args.time, seed=s + 1, params=params,
                      goal_tolerance=q.tolerance)  # fmt: skip
            r0 = plan(fast, q.start, q.goal, **kw)
            r1 = plan(chk, q.start, q.goal, **kw)
            po.append(r0.total_time_s)
            pc.append(r1.total_time_s)
            solved0 += bool(r0.solved)
            if r1.solved:
                solved += 1
                invalid += not validate_path(chk, r1.path).valid
        row.update(
            plan_ms=statistics.median(po) * 1e3,
            cloud_plan_ms=statistics.median(pc) * 1e3,
            cloud_solved=solved,
            solved=solved0,
            cloud_invalid=invalid,
            runs=args.seeds,
        )
        rows.append(row)
        print(
            f"  {name}: states {row['cloud_state_us']:.1f} vs {row['state_us']:.1f} us "
            f"({t_cloud / t_orig:.2f}x), plans {row['cloud_plan_ms']:.1f} vs "
            f"{row['plan_ms']:.1f} ms ({row['cloud_plan_ms'] / row['plan_ms']:.2f}x), "
            f"solved {solved}/{args.seeds} (original {solved0}/{args.seeds}), invalid paths "
            f"{invalid}, cloud built in {build:.2f} s; edges {row['cloud_edge_us']:.0f} vs "
            f"{row['edge_us']:.0f} us ({row['cloud_edge_us'] / row['edge_us']:.2f}x), states "
            f"evaluated per edge {row['cloud_edge_evals']:.1f} vs {row['edge_evals']:.1f}"
        )
    return rows


# -- exactness -----------------------------------------------------------------------------
class _Reference:
    """FCL's verdict for the robot's shapes against FCL objects, from scratch.

    Independent of the kernels: the obstacles (one ``fcl.CollisionObject`` each, e.g.
    every cloud sphere) sit in one ``DynamicAABBTreeCollisionManager`` built once, the
    robot's shapes (placed by the kinematics of a ``mode="fcl"`` checker: numpy, no
    compiled fast path) in another, and one ``collide(manager, ...)`` call per state
    lets FCL's C++ walk both trees (the loop over 100,000 spheres never runs in
    Python)."""

    def __init__(self, checker, objects) -> None:
        import fcl

        from cspace_ompl.collision import RobotChecker, World

        self.fcl = fcl
        self.chk = RobotChecker(checker.model, World([]), joints=checker.group,
                                self_collision=False, mode="fcl")  # fmt: skip
        self.man = fcl.DynamicAABBTreeCollisionManager()
        self.man.registerObjects(objects)
        self.man.setup()
        self.robot = fcl.DynamicAABBTreeCollisionManager()
        self.robot.registerObjects(list(self.chk.objects))
        self.robot.setup()
        self._keep = objects
        self.calls = 0

    def _placed(self, q):
        from cspace_ompl.collision._shapes import fcl_transform

        poses = self.chk.shape_poses(np.atleast_2d(q))[0]
        for g, o in enumerate(self.chk.objects):
            o.setTransform(fcl_transform(poses[g]))
        return self.chk.objects

    def valid(self, q) -> bool:
        fcl = self.fcl
        self._placed(q)
        self.robot.update()
        self.calls += 1
        cd = fcl.CollisionData(fcl.CollisionRequest(), fcl.CollisionResult())
        self.man.collide(self.robot, cd, fcl.defaultCollisionCallback)
        return not cd.result.is_collision

    def valid_slow(self, q) -> bool:
        """The same verdict, one robot shape against the obstacles' manager at a time
        (the reference before the two-manager form; kept to cross-check it)."""
        fcl = self.fcl
        for o in self._placed(q):
            cd = fcl.CollisionData(fcl.CollisionRequest(), fcl.CollisionResult())
            self.man.collide(o, cd, fcl.defaultCollisionCallback)
            if cd.result.is_collision:
                return False
        return True


def _near_contact(chk, ref, thin, thick, rng, n):
    """Half free states within reach of ``thick`` (the elements grown), half colliding
    ones clear of ``thin`` (the elements shrunk to 1 mm): collision queries only."""
    free, hit = [], []
    while len(free) < n // 2 or len(hit) < n - n // 2:
        for q in chk.spec.sample(rng, 256):
            if thick.valid(q):  # clear of the grown elements: neither kind (and cheap)
                continue
            if ref.valid(q):
                if len(free) < n // 2:
                    free.append(q)
            elif len(hit) < n - n // 2 and thin.valid(q):
                hit.append(q)
    out = np.array(free + hit)
    return out[rng.permutation(len(out))]


def exactness(problems, args, rng) -> dict:
    import fcl

    from cspace_ompl._octomap_format import binary_from_leaves, keys_from_points, leaves_from_binary
    from cspace_ompl.collision import OctoMap, PointCloud, RobotChecker, World
    from cspace_ompl.collision._shapes import fcl_transform

    out = {}
    per = max(2, args.states // len(problems))
    per_edge = max(1, args.edges // len(problems))
    for kind in args.kinds.split(","):
        n_s = n_e = dis_s = dis_e = 0
        t0 = time.perf_counter()
        for sname, scene in problems:
            pts = _scan(scene, args, rng)
            if kind == "pointcloud":
                ob = PointCloud("scan", pts, args.radius)
                geom = fcl.Sphere(args.radius)
                ref = _Reference(scene.checker, [fcl.CollisionObject(geom, fcl.Transform(p))
                                                 for p in pts])  # fmt: skip
                grow = 2 * args.radius  # free states within one radius of the spheres
            else:
                keys = np.unique(keys_from_points(pts, args.octomap_res), axis=0)
                data = leaves_from_binary(binary_from_leaves(keys), args.octomap_res)
                ob = OctoMap("map", data)
                tree = fcl.OcTree(args.octomap_res, np.frombuffer(data.binary, np.int8).tolist())
                ref = _Reference(
                    scene.checker, [fcl.CollisionObject(tree, fcl_transform(np.eye(4)))]
                )
                pts = ob.world_points()
                grow = 1.5 * args.octomap_res  # within one cell of the cells
            thin_geom, thick_geom = fcl.Sphere(1e-3), fcl.Sphere(grow)
            thin = _Reference(scene.checker, [fcl.CollisionObject(thin_geom, fcl.Transform(p))
                                              for p in pts])  # fmt: skip
            thick = _Reference(scene.checker, [fcl.CollisionObject(thick_geom, fcl.Transform(p))
                                               for p in pts])  # fmt: skip
            fast = scene.checker  # the references have no self-collision: neither does this
            chk = RobotChecker(fast.model, World([ob]), joints=fast.group, self_collision=False)
            Q = _near_contact(chk, ref, thin, thick, rng, per)
            want = np.array([ref.valid(q) for q in Q])
            dis_s += int(np.sum(chk.is_valid_batch(Q) != want))
            dis_s += int(np.sum(np.array([chk.is_valid(q) for q in Q]) != want))
            n_s += 2 * len(Q)
            for a, b in itertools.pairwise(Q[: per_edge + 1]):
                ok = all(ref.valid(s) for s in chk.motion_states(a, b))
                dis_e += int(chk.check_motion(a, b) != ok)
                n_e += 1
            took = time.perf_counter() - t0
            print(f"    {kind} {sname}: {dis_s + dis_e} disagreements so far ({n_s} state "
                  f"checks, {n_e} edges, {took:.0f} s)", flush=True)  # fmt: skip
        out[kind] = {"state_checks": n_s, "edges": n_e, "disagreements": dis_s + dis_e,
                     "seconds": time.perf_counter() - t0}  # fmt: skip
        print(f"  {kind}: {dis_s + dis_e} disagreements on {n_s} state checks (batch and "
              f"single) and {n_e} edges near contact")  # fmt: skip
    return out


# -- structures ----------------------------------------------------------------------------
def structures(problems, args, rng) -> None:
    """One ball query ("the smallest gap from a ball to the cloud, exact within 1 cm")
    against three structures over the same cloud, from compiled code."""
    import numba
    from scipy.spatial import cKDTree

    from cspace_ompl.collision import PointCloud
    from cspace_ompl.collision import _kernels as K

    name, scene = problems[0]
    pts = _scan(scene, args, rng)
    r = args.radius
    # queries where the kernels make them: balls of 1-2 cm within 5 cm of the surfaces
    base = pts[rng.integers(0, len(pts), 20000)]
    dirs = rng.normal(size=base.shape)
    X = base + dirs / np.linalg.norm(dirs, axis=1, keepdims=True) * rng.uniform(0, 0.05, (20000, 1))
    S = rng.uniform(0.01, 0.02, len(X))

    t = time.perf_counter()
    cloud = PointCloud("scan", pts, r)
    g = cloud.grid
    t_grid = time.perf_counter() - t
    clf = np.zeros((1, 25))
    clf[0, 0:3], clf[0, 3], clf[0, 4] = g.origin, g.h, 1.0 / g.h
    clf[0, 5:8], clf[0, 8:11], clf[0, 11], clf[0, 12] = g.lo, g.hi, r, r
    cli = np.array([[*g.dims, 0, 0, 0]], dtype=np.int64)
    cld = np.column_stack([g.dist, g.cdist]).ravel()

    @numba.njit(cache=False)
    def grid_queries(X, S, clf, cli, cle, cls, cld, out):
        for i in range(X.shape[0]):
            x, y, z = X[i, 0], X[i, 1], X[i, 2]
            b = K._cloud_bound(clf, cli, cld, 0, x, y, z) - clf[0, 12] - S[i]
            if b > 0.01:
                out[i] = b
            else:
                out[i] = max(b, K._cloud_ball(clf, cli, cle, cls, 0, x, y, z, S[i], 0.01, -1.0))

    # a voxel hash: the same cells (edge h), open addressing on the occupied ones only
    t = time.perf_counter()
    keys = np.floor((g.elements - g.origin) / g.h).astype(np.int64)
    flat = (keys[:, 0] * g.dims[1] + keys[:, 1]) * g.dims[2] + keys[:, 2]
    occ, first = np.unique(flat, return_index=True)
    cap = 1 << int(np.ceil(np.log2(2 * len(occ) + 1)))
    hk = np.full(cap, -1, np.int64)
    hv = np.zeros((cap, 2), np.int64)
    ends = np.append(first[1:], len(flat))

    @numba.njit(cache=False)
    def fill(hk, hv, occ, first, ends):
        m = hk.shape[0] - 1
        for j in range(occ.shape[0]):
            s = (occ[j] * 11400714819323198485) & m
            while hk[s] >= 0:
                s = (s + 1) & m
            hk[s], hv[s, 0], hv[s, 1] = occ[j], first[j], ends[j]

    fill(hk, hv, occ, first, ends)
    t_hash = time.perf_counter() - t

    @numba.njit(cache=False)
    def hash_queries(X, S, o, h, dims, hk, hv, el, r, out):
        m = hk.shape[0] - 1
        for i in range(X.shape[0]):
            R = S[i] + r + 0.01
            best = 0.01
            a = [int(np.floor((X[i, k] - R - o[k]) / h)) for k in range(3)]
            b = [int(np.floor((X[i, k] + R - o[k]) / h)) for k in range(3)]
            for ix in range(a[0], b[0] + 1):
                for iy in range(a[1], b[1] + 1):
                    for iz in range(a[2], b[2] + 1):
                        key = (ix * dims[1] + iy) * dims[2] + iz
                        s = (key * 11400714819323198485) & m
                        while hk[s] >= 0 and hk[s] != key:
                            s = (s + 1) & m
                        if hk[s] != key:
                            continue
                        for e in range(hv[s, 0], hv[s, 1]):
                            dx, dy, dz = X[i, 0] - el[e, 0], X[i, 1] - el[e, 1], X[i, 2] - el[e, 2]
                            d = np.sqrt(dx * dx + dy * dy + dz * dz) - S[i] - r
                            if d < best:
                                best = d
            out[i] = best

    t = time.perf_counter()
    tree = cKDTree(pts)
    t_tree = time.perf_counter() - t
    out = np.zeros(len(X))
    grid_queries(X[:10], S[:10], clf, cli, g.elements, g.starts, cld, out)
    hash_queries(X[:10], S[:10], g.origin, g.h, g.dims, hk, hv, g.elements, r, out)
    tg = _median_time(lambda: grid_queries(X, S, clf, cli, g.elements, g.starts, cld, out), 3)
    a1 = out.copy()
    th = _median_time(lambda: hash_queries(X, S, g.origin, g.h, g.dims, hk, hv, g.elements, r,
                                           out), 3)  # fmt: skip
    a2 = out.copy()
    tk = _median_time(lambda: tree.query(X, k=1), 3)
    d, _ = tree.query(X, k=1)
    a3 = np.minimum(d - S - r, 0.01)
    agree = np.allclose(np.minimum(a1, 0.01), a3, atol=1e-9) and np.allclose(a2, a3, atol=1e-9)
    n = len(X) / 1e9
    print(f"  on {name} ({len(pts):,} points, cells of {g.h * 100:.1f} cm): ns per ball query "
          f"(balls of 1-2 cm within 5 cm of the surfaces), build time")  # fmt: skip
    print(f"    dense grid + cell distances (this project): {tg / n:8.0f} ns   build {t_grid:.2f} s"
          f"   {g.n_cells:,} cells")  # fmt: skip
    print(f"    voxel hash (occupied cells only):           {th / n:8.0f} ns   build {t_hash:.2f} s"
          f"   {len(occ):,} cells")  # fmt: skip
    print(
        f"    k-d tree (scipy cKDTree, nearest point):     {tk / n:8.0f} ns   build {t_tree:.2f} s"
    )
    print(f"    the three agree on every query's gap (to 1 cm): {agree}")


# -- MPlib ---------------------------------------------------------------------------------
MPLIB_WORKER = r"""
import json, sys, time
import numpy as np
import mplib
req = json.loads(sys.stdin.read())
planner = mplib.Planner(urdf=req["urdf"], srdf=req["srdf"], move_group=req["move_group"])
names = list(planner.user_joint_names)
out = {"joint_names": names,
       "move_group_joints": [names[i] for i in planner.move_group_joint_indices], "runs": []}
pts = np.asarray(req["points"], dtype=float)
for prob in req["problems"]:
    qpos = np.array([prob["start"].get(n, 0.0) for n in names])
    goal = np.array([prob["goal"][n] for n in out["move_group_joints"]])
    t0 = time.perf_counter()
    planner.update_point_cloud(pts, resolution=req["resolution"])
    t1 = time.perf_counter()
    res = planner.plan_qpos([goal], qpos, time_step=0.1, planning_time=req["time"])
    t2 = time.perf_counter()
    out["runs"].append({"status": res["status"], "update_s": t1 - t0, "plan_s": t2 - t1,
                        "path": np.asarray(res.get("position", np.zeros((0, 7)))).tolist()})
print(json.dumps(out))
"""


def mplib(problems, args, rng) -> None:
    try:
        from _mplib_venv import MplibUnavailable, run_worker
    except ImportError:
        print("  MPlib 0.2.1: skipped (benchmarks/_mplib_venv.py, the shared venv helper, is not "
              "on this branch yet)")  # fmt: skip
        return
    from cspace_ompl import plan
    from cspace_ompl.collision import PointCloud, World
    from cspace_ompl.scene._validate import validate_path

    by_name = dict(problems)
    name = args.mplib_scene if args.mplib_scene in by_name else problems[0][0]
    scene = by_name[name]
    fast = scene.checker
    pts = _scan(scene, args, rng)
    chk = _cloud_checker(scene, World([PointCloud("scan", pts, args.radius)]))
    q = scene.queries[0]
    names = list(fast.model.dof_joints)
    full0, full1 = fast.group.full_from_group(q.start), fast.group.full_from_group(q.goal)
    probs = [{"start": {n: float(full0[i]) for i, n in enumerate(names)},
              "goal": {n: float(full1[i]) for i, n in enumerate(names)}}
             for _ in range(args.seeds)]  # fmt: skip
    req = {"urdf": str(ROOT / "robots" / "arm7_mesh.urdf"),
           "srdf": str(ROOT / "robots" / "arm7_mesh.srdf"), "move_group": "hand",
           "points": pts.tolist(), "resolution": args.mplib_resolution, "time": args.mplib_time,
           "problems": probs}  # fmt: skip
    try:
        res = run_worker(MPLIB_WORKER, req)
    except (MplibUnavailable, RuntimeError) as exc:
        print(f"  MPlib 0.2.1: skipped ({exc})")
        return
    cols = [res["joint_names"].index(n) for n in fast.spec.columns]
    ours, ours_up, hits, ok = [], [], 0, 0
    world = chk.world
    for s, run in enumerate(res["runs"]):
        t = time.perf_counter()  # our update: a new cloud into the live world, then a plan
        world.remove("scan")
        world.add(PointCloud("scan", pts, args.radius))
        ours_up.append(time.perf_counter() - t)
        plan(chk, q.start, q.goal, planner="RRTConnect", time=args.mplib_time, seed=s + 1,
             params=scene.planner.params or None)  # fmt: skip
        ours.append(time.perf_counter() - t)
        P = np.asarray(run["path"])
        if run["status"] == "Success" and len(P):
            ok += 1
            hits += not validate_path(chk, P[:, cols] if P.shape[1] != len(cols) else P).valid
    up = [r["update_s"] + r["plan_s"] for r in res["runs"]]
    status = {}
    for r in res["runs"]:
        status[r["status"]] = status.get(r["status"], 0) + 1
    print(
        f"  MPlib statuses: {status}; update_point_cloud median "
        f"{statistics.median(r['update_s'] for r in res['runs']) * 1e3:.1f} ms"
    )
    print(f"  MPlib 0.2.1 on {name} ({len(pts):,} points as an octree of {args.mplib_resolution} m "
          f"cells): update + plan median {statistics.median(up) * 1e3:.1f} ms, ours (the cloud "
          f"replaced in the live world, then a plan) {statistics.median(ours) * 1e3:.1f} ms "
          f"(update {statistics.median(ours_up) * 1e3:.1f} ms); "
          f"MPlib paths that "
          f"hit the 1 cm spheres under our dense re-check: {hits}/{ok}")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="", help="comma-separated perf scene names")
    ap.add_argument("--points", type=int, default=100_000)
    ap.add_argument("--radius", type=float, default=0.01)
    ap.add_argument("--octomap-res", type=float, default=0.02)
    ap.add_argument("--states", type=int, default=10_000)
    ap.add_argument("--edges", type=int, default=1_000)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--time", type=float, default=1.0)
    ap.add_argument("--quick", action="store_true", help="2 scenes, 400 states, 40 edges")
    ap.add_argument("--structures", action="store_true")
    ap.add_argument("--mplib", action="store_true")
    ap.add_argument("--mplib-scene", default="table_objects_1", help="the scene MPlib plans on")
    ap.add_argument("--mplib-resolution", type=float, default=0.01, help="its octree cells (m)")
    ap.add_argument("--mplib-time", type=float, default=2.0, help="planning time of both (s)")
    ap.add_argument("--no-exactness", action="store_true")
    ap.add_argument("--no-speed", action="store_true", help="skip the state and plan ratios")
    ap.add_argument("--kinds", default="pointcloud,octomap", help="exactness: which obstacles")
    ap.add_argument("--no-inset", action="store_true", help="sample the original surfaces")
    args = ap.parse_args()
    names = [s for s in args.scenes.split(",") if s]
    if args.quick:
        names = names or ["table_objects_1", "bookshelf_small_1"]
        args.states, args.edges = min(args.states, 400), min(args.edges, 40)
    rng = np.random.default_rng(0)
    problems = _problems(names)
    print(f"Clouds of {args.points:,} points, radius {args.radius} m, on the obstacles' "
          f"surfaces, in place of the obstacles ({len(problems)} perf scenes):")  # fmt: skip
    rows = [] if args.no_speed else speed(problems, args, rng)
    ratios = [r["cloud_state_us"] / r["state_us"] for r in rows]
    plans = [r["cloud_plan_ms"] / r["plan_ms"] for r in rows if "plan_ms" in r]
    solved_all = [r["cloud_plan_ms"] / r["plan_ms"] for r in rows
                  if "plan_ms" in r and r["solved"] == r["cloud_solved"] == r["runs"]]  # fmt: skip
    edges = [r["cloud_edge_us"] / r["edge_us"] for r in rows if "edge_us" in r]
    if rows:
        print(f"state check: median ratio {statistics.median(ratios):.2f}x (max "
              f"{max(ratios):.2f}x; target <= 3x)")  # fmt: skip
    if plans:
        print(f"planning: median ratio {statistics.median(plans):.2f}x (max {max(plans):.2f}x; "
              f"target <= 3x); invalid cloud paths "
              f"{sum(r.get('cloud_invalid', 0) for r in rows)}")  # fmt: skip
    if solved_all:
        print(f"planning, scenes solved in every run on both: median ratio "
              f"{statistics.median(solved_all):.2f}x over {len(solved_all)} scenes")  # fmt: skip
    if edges:
        print(f"edge check: median ratio {statistics.median(edges):.2f}x (max {max(edges):.2f}x)")
    if not args.no_exactness:
        print(f"Exactness against FCL, {args.states:,} states and {args.edges:,} edges near "
              "contact, spread over the scenes:")  # fmt: skip
        exactness(problems, args, rng)
    if args.structures:
        print("Structures:")
        structures(problems, args, rng)
    if args.mplib:
        print("MPlib:")
        mplib(problems, args, rng)


if __name__ == "__main__":
    main()
