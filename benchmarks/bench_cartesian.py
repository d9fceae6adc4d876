"""Cartesian paths: success, tool error and time on random straight moves, per robot.

For each robot (arm7, arm7_mesh, ur6, ur6_continuous) random straight moves of the tool
are drawn: a random valid configuration, a random direction, a length of 5-20 cm, the
orientation held. A **reference tracker** written here decides which lines can be
followed: 1 mm steps, each solved by damped Gauss-Newton on yourdfpy's FK and a
Jacobian built from yourdfpy's joint frames, refused on no convergence, a joint
limit, a collision (FCL at every 1 mm state) or joints moving faster than 20 rad per
metre of tool travel (the physical criterion the library uses too, implemented here
independently). It is slow and simple, so its verdict is independent of the library's.

On the first ``--lines`` lines the reference follows, :func:`cspace_ompl.cartesian_path`
(max_step 5 mm) runs and is measured:

* fraction = 1.0 on at least 98% of them (target);
* the tool error, against the commanded line at the same parameter, at every state
  of ``res.dense(0.005)`` (``densify`` at validate's step) under yourdfpy, at most
  1 mm / 0.01 rad (target);
* the median time per 10 cm at most 5 ms (target).

Then the seam case (a continuous joint across ±π: no 2π swing, the jump checks pass),
the obstacle case (a line into a table: it stops before it, reason "collision", and
the path is valid), and MPlib 0.2.1's ``plan_screw`` side by side on the first
``--mplib-lines`` arm7 lines (in a venv of its own: ``benchmarks/_mplib_venv.py``;
skipped with a message if it cannot install): success, time and tool error (its
distance from the line, measured the same way for both).

Usage::

    python benchmarks/bench_cartesian.py [--lines 1000] [--mplib-lines 200] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import yourdfpy

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _mplib_venv import MplibUnavailable, run_worker

from cspace_ompl.cartesian import Delta, cartesian_path
from cspace_ompl.cartesian._line import so3_exp, so3_log
from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.robot import Kinematics, load_robot
from cspace_ompl.scene import validate_path
from cspace_ompl.topology import quaternion_from_matrix

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
ARM = [f"joint{i}" for i in range(1, 8)]
CASES = {  # name -> (file, link, SRDF, group joints or None, held joints)
    "arm7": ("arm7.urdf", "hand", "arm7.srdf", ARM, {"finger_joint1": 0.02}),
    "arm7_mesh": ("arm7_mesh.urdf", "hand", "arm7_mesh.srdf", ARM, {"finger_joint1": 0.02}),
    "ur6": ("ur6.urdf", "tool0", None, None, {}),
    "ur6_continuous": ("ur6_continuous.urdf", "tool0", None, None, {}),
}
POS_TOL, ORI_TOL = 1e-3, 0.01
RATE = 20.0  # rad (or m) of joint motion per metre of tool travel
REF_STEP = 0.001  # m


def _rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotations (N, 3, 3) about the unit ``axis`` by ``angle`` (N,), Rodrigues."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


class ReferenceFK:
    """Forward kinematics from yourdfpy's parsed model (joint origins, axes, types), a
    product of joint transforms written here and batched over states. It agrees with
    yourdfpy's own ``update_cfg`` + ``get_transform`` (checked by :meth:`agreement`),
    which costs 0.3-2 ms a state here: too slow for 10⁶ states."""

    def __init__(self, ref: yourdfpy.URDF, link: str) -> None:
        self.ref = ref
        by_child = {j.child: j for j in ref.robot.joints}
        chain, cur = [], link
        while cur != ref.base_link:
            chain.append(by_child[cur])
            cur = by_child[cur].parent
        self.chain = chain[::-1]
        self.link = link

    def frames(self, cfg: dict[str, np.ndarray]) -> list[np.ndarray]:
        """Root-frame poses (N, 4, 4) of the child frame of every joint of the chain."""
        n = len(next(iter(cfg.values())))
        t = np.tile(np.eye(4), (n, 1, 1))
        out = []
        for j in self.chain:
            t = t @ (np.eye(4) if j.origin is None else j.origin)
            if j.type != "fixed":
                src = j.mimic.joint if j.mimic is not None else j.name
                v = cfg[src] * (j.mimic.multiplier if j.mimic else 1.0) + (
                    j.mimic.offset if j.mimic else 0.0
                )
                m = np.tile(np.eye(4), (n, 1, 1))
                axis = np.asarray(j.axis, float) / np.linalg.norm(j.axis)
                if j.type == "prismatic":
                    m[:, :3, 3] = v[:, None] * axis
                else:
                    m[:, :3, :3] = _rotation(axis, v)
                t = t @ m
            out.append(t)
        return out

    def tool(self, cfg) -> np.ndarray:
        return self.frames(cfg)[-1]

    def agreement(self, cfgs: list[dict]) -> float:
        """Largest difference from yourdfpy's scene-graph FK over ``cfgs``."""
        worst = 0.0
        for c in cfgs:
            self.ref.update_cfg(c)
            want = self.ref.get_transform(self.link, self.ref.base_link)
            got = self.tool({k: np.array([v]) for k, v in c.items()})[0]
            worst = max(worst, float(np.abs(got - want).max()))
        return worst


class Robot:
    """The library's model and checker, and the independent yourdfpy reference."""

    def __init__(self, name: str) -> None:
        file, self.link, srdf, joints, fixed = CASES[name]
        self.name = name
        self.model = load_robot(ROBOTS / file, package_roots=[ROBOTS])
        srdf = ROBOTS / srdf if srdf else None
        self.checker = RobotChecker(self.model, joints=joints, fixed=fixed, srdf=srdf)
        self.fcl = RobotChecker(self.model, joints=joints, fixed=fixed, srdf=srdf, mode="fcl")
        self.group = self.checker.group
        self.kin = Kinematics(self.model)
        ref = yourdfpy.URDF.load(str(ROBOTS / file), load_meshes=False, build_scene_graph=True)
        self.fk = ReferenceFK(ref, self.link)
        self.moving = [k for k, j in enumerate(self.fk.chain) if j.name in self.group.joints]
        self.axes = [np.asarray(self.fk.chain[k].axis, float) for k in self.moving]
        self.types = [self.fk.chain[k].type for k in self.moving]
        assert [self.fk.chain[k].name for k in self.moving] == self.group.joints
        comps = self.group.spec.components
        self.lo = np.array([getattr(c, "lower", -np.inf) for c in comps])
        self.hi = np.array([getattr(c, "upper", np.inf) for c in comps])

    def cfg(self, Q) -> dict[str, np.ndarray]:
        """yourdfpy's joint values (name -> (N,)) of group configurations (N, d)."""
        full = self.group.full_from_group(np.atleast_2d(Q))
        return {n: full[:, i] for i, n in enumerate(self.model.dof_joints)}

    def ref_poses(self, Q) -> np.ndarray:
        """Tool poses (N, 4, 4) under the reference FK."""
        return self.fk.tool(self.cfg(Q))

    def ref_pose(self, qg) -> np.ndarray:
        return self.ref_poses(qg)[0]

    def ref_pose_jacobian(self, qg):
        """Tool pose and the geometric Jacobian (6, n) from the reference joint frames."""
        frames = self.fk.frames(self.cfg(qg))
        tool = frames[-1][0]
        jac = np.zeros((6, len(self.moving)))
        for k, (i, axis, jtype) in enumerate(zip(self.moving, self.axes, self.types)):
            f = frames[i][0]
            a = f[:3, :3] @ (axis / np.linalg.norm(axis))
            if jtype == "prismatic":
                jac[:3, k] = a
            else:
                jac[:3, k] = np.cross(a, tool[:3, 3] - f[:3, 3])
                jac[3:, k] = a
        return tool, jac

    def agreement(self, rng, n: int = 200) -> float:
        Q = self.group.spec.sample(rng, n)
        cfg = self.cfg(Q)
        return self.fk.agreement([{k: float(v[i]) for k, v in cfg.items()} for i in range(n)])


def reference_follows(rb: Robot, q0: np.ndarray, p1: np.ndarray) -> str | None:
    """None if the reference tracker follows the line from q0's tool point to ``p1``
    (orientation held), else why not: "ik", "limit", "collision" or "jump"."""
    t0 = rb.ref_pose(q0)
    p0, r0 = t0[:3, 3], t0[:3, :3]
    n = max(1, int(np.ceil(np.linalg.norm(p1 - p0) / REF_STEP)))
    q = q0.astype(float).copy()
    wrapped = np.asarray(rb.group.spec.wrapped_mask, dtype=bool)
    step_len = np.linalg.norm(p1 - p0) / n
    for k in range(1, n + 1):
        target = p0 + (p1 - p0) * (k / n)
        prev = q.copy()
        for _ in range(30):
            tool, jac = rb.ref_pose_jacobian(q)
            e = np.concatenate([target - tool[:3, 3], so3_log(r0 @ tool[:3, :3].T)])
            if np.linalg.norm(e[:3]) < 1e-7 and np.linalg.norm(e[3:]) < 1e-6:
                break
            dq = jac.T @ np.linalg.solve(jac @ jac.T + 1e-8 * np.eye(6), e)
            q = q + dq
        else:
            return "ik"
        if np.any(q < rb.lo) or np.any(q > rb.hi):
            return "limit"
        d = q - prev
        d[wrapped] = (d[wrapped] + np.pi) % (2 * np.pi) - np.pi
        if np.abs(d).max() > RATE * step_len + 1e-9:
            return "jump"
        if not rb.fcl.is_valid(rb.group.spec.wrap(q)):
            return "collision"
    return None


def random_line(rb: Robot, rng) -> tuple[np.ndarray, np.ndarray, float]:
    """A valid start (d,), the tool's goal position (3,) and the length (m)."""
    while True:
        q = rb.group.spec.sample(rng)
        if rb.checker.is_valid(q):
            break
    d = rng.normal(size=3)
    d /= np.linalg.norm(d)
    length = rng.uniform(0.05, 0.20)
    p0 = rb.kin.link_pose(rb.group.full_from_group(q), rb.link)[:3, 3]
    return q, p0 + length * d, length


def line_errors(rb: Robot, Q, p0, p1, r0) -> tuple[float, float]:
    """Largest distance (m) of the tool from the segment p0-p1 and angle (rad) from r0 over
    the states ``Q`` under yourdfpy: "how far from the line", for either library."""
    u = p1 - p0
    worst_p = worst_a = 0.0
    for t in rb.ref_poses(Q):
        s = np.clip((t[:3, 3] - p0) @ u / (u @ u), 0.0, 1.0)
        worst_p = max(worst_p, float(np.linalg.norm(t[:3, 3] - (p0 + s * u))))
        worst_a = max(worst_a, float(np.linalg.norm(so3_log(r0.T @ t[:3, :3]))))
    return worst_p, worst_a


def joint_dense(spec, P: np.ndarray, step: float = 0.005) -> np.ndarray:
    return spec.densify(spec.wrap(P), step) if len(P) > 1 else P


def run_robot(name: str, n_lines: int, rng, keep_lines: int):
    rb = Robot(name)
    cartesian_path(
        rb.checker,
        rb.group.spec.wrap(rb.group.group_from_full(rb.group.base)),
        [Delta([0, 0, 0.0])],
        link=rb.link,
    )  # load the kernels
    rejected: dict[str, int] = {}
    ok = 0
    times, cpu, errs, stops = [], [], np.zeros((0, 2)), {}
    ours_on_rejected = [0, 0]
    kept = []
    followed = 0
    tic = time.perf_counter()
    while followed < n_lines:
        q, p1, length = random_line(rb, rng)
        why = reference_follows(rb, q, p1)
        t0, c0 = time.perf_counter(), time.process_time()
        res = cartesian_path(rb.checker, q, [p1], link=rb.link, max_step=0.005)
        dt, dc = time.perf_counter() - t0, time.process_time() - c0
        if why is not None:
            rejected[why] = rejected.get(why, 0) + 1
            ours_on_rejected[0] += 1
            ours_on_rejected[1] += res.solved
            continue
        followed += 1
        ok += res.solved
        if not res.solved:
            stops[res.stop_reason] = stops.get(res.stop_reason, 0) + 1
        times.append(dt / (length / 0.1))
        cpu.append(dc / (length / 0.1))
        Qd, s = res.dense(0.005)
        want = np.asarray(res.commanded(s)).reshape(-1, 4, 4)
        got = rb.ref_poses(Qd)
        e_p = np.linalg.norm(got[:, :3, 3] - want[:, :3, 3], axis=1)
        e_o = [np.linalg.norm(so3_log(w[:3, :3].T @ g[:3, :3])) for g, w in zip(got, want)]
        errs = np.vstack([errs, [[e_p.max(), max(e_o)]]])
        if len(kept) < keep_lines:
            kept.append((q, p1, res))
        if followed % 100 == 0:
            print(
                f"  {name}: {followed}/{n_lines} lines ({time.perf_counter() - tic:.0f} s)",
                file=sys.stderr,
            )
    times = np.array(times)
    return (
        {
            "robot": name,
            "fk_agreement": rb.agreement(np.random.default_rng(99)),
            "candidates": followed + sum(rejected.values()),
            "followed": followed,
            "rejected": rejected,
            "success": ok / followed,
            "stops": stops,
            "err_p": float(errs[:, 0].max()),
            "err_o": float(errs[:, 1].max()),
            "err_ok": float(np.mean((errs[:, 0] <= POS_TOL) & (errs[:, 1] <= ORI_TOL))),
            "median_ms": float(np.median(times) * 1e3),
            "median_cpu_ms": float(np.median(cpu) * 1e3),
            "p95_ms": float(np.percentile(times, 95) * 1e3),
            "ours_on_rejected": ours_on_rejected,
        },
        rb,
        kept,
    )


def seam_case() -> list[str]:
    """ur6_continuous: a tool turn across wrist_3's seam, and a line across shoulder_pan's."""
    rb = Robot("ur6_continuous")
    out = []
    turn = [Delta([0, 0, 0], so3_exp(np.array([0.0, 0.0, 0.6])))]
    q0 = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 2.9])
    q1 = np.array([3.0, -1.2, 1.5, -1.9, -1.57, 0.3])
    p = rb.kin.link_pose(rb.group.full_from_group(q1), rb.link)[:3, 3]
    tangent = np.cross([0, 0, 1.0], p)
    line = [Delta(0.15 * tangent / np.linalg.norm(tangent), frame="root")]
    for label, q, wp, col in (("wrist_3 turn", q0, turn, 5), ("shoulder_pan line", q1, line, 0)):
        res = cartesian_path(
            rb.checker, q, wp, link=rb.link, jump_threshold=3.0, revolute_jump_threshold=0.1
        )
        un = res.unwrapped(0.005)[:, col]
        crossed = bool(np.any(np.abs(np.diff(res.path[:, col])) > np.pi))
        out.append(
            f"seam, {label}: fraction {res.fraction:.3f}, stop {res.stop_reason}, crossed ±π "
            f"{crossed}, joint {res.path[0, col]:+.3f} -> {res.path[-1, col]:+.3f} "
            f"(unwrapped change {un[-1] - un[0]:+.3f} rad, largest dense step "
            f"{np.abs(np.diff(un)).max():.4f}), jump checks (relative 3, revolute 0.1 rad) "
            f"{'passed' if res.solved else 'FAILED'}"
        )
    return out


def obstacle_case() -> str:
    rb = Robot("arm7")
    box = np.eye(4)
    box[:3, 3] = [0.45, 0.0, 0.25]  # top at z = 0.30
    checker = RobotChecker(
        rb.model,
        World([Obstacle("table", "box", (0.4, 0.8, 0.1), box)]),
        joints=ARM,
        fixed={"finger_joint1": 0.02},
        srdf=ROBOTS / "arm7.srdf",
    )
    ready = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    res = cartesian_path(checker, ready, [Delta([0, 0, -0.35], frame="root")], link="hand")
    z = res.tool_poses(res.path[-1:])[0, 2, 3]
    valid = validate_path(checker, res.path).valid
    return (
        f"obstacle: hand 35 cm down into a table (top z 0.30): fraction {res.fraction:.3f}, "
        f"stop {res.stop_reason}, hand stops at z {z:.3f}, path valid {valid}"
    )


MPLIB_WORKER = r"""
import json, sys, time
import numpy as np
import mplib
req = json.loads(sys.stdin.read())
planner = mplib.Planner(urdf=req["urdf"], srdf=req["srdf"], move_group=req["move_group"])
names = list(planner.user_joint_names)
out = {"joint_names": names,
       "move_group_joints": [names[i] for i in planner.move_group_joint_indices], "runs": []}
for line in req["lines"]:
    qpos = np.array([line["q"].get(n, 0.0) for n in names])
    p, q = line["goal"][:3], line["goal"][3:]
    goal = mplib.Pose(p, [q[3], q[0], q[1], q[2]])  # mplib quaternions are w, x, y, z
    t0 = time.perf_counter()
    res = planner.plan_screw(goal, qpos)
    dt = time.perf_counter() - t0
    out["runs"].append({"status": res["status"], "time_s": dt,
                        "path": np.asarray(res.get("position", np.zeros((0, 7)))).tolist()})
print(json.dumps(out))
"""


def mplib_case(rb: Robot, kept) -> list[str]:
    """MPlib plan_screw against cartesian_path on the same arm7 lines (pure translations,
    so the screw is the line)."""
    lines = []
    for q, p1, _ in kept:
        t = rb.kin.link_pose(rb.group.full_from_group(q), rb.link)
        full = rb.group.full_from_group(q)
        qd = {n: float(full[i]) for i, n in enumerate(rb.model.dof_joints)}
        qd["finger_joint2"] = qd["finger_joint1"]  # a mimic in our model, a joint in MPlib's
        lines.append(
            {"q": qd, "goal": [*map(float, p1), *map(float, quaternion_from_matrix(t[:3, :3]))]}
        )
    req = {
        "urdf": str(ROBOTS / "arm7.urdf"),
        "srdf": str(ROBOTS / "arm7.srdf"),
        "move_group": "hand",
        "lines": lines,
    }
    try:
        out = run_worker(MPLIB_WORKER, req)
    except MplibUnavailable as exc:
        return [f"MPlib 0.2.1: skipped ({exc})"]
    mg = out["move_group_joints"]
    assert mg == ARM, mg
    rows = {"ours": [], "mplib": []}
    for (q, p1, res), run in zip(kept, out["runs"]):
        t = rb.kin.link_pose(rb.group.full_from_group(q), rb.link)
        p0, r0 = t[:3, 3], t[:3, :3]
        ours_end = rb.ref_pose(res.path[-1])
        ep, eo = line_errors(rb, joint_dense(rb.group.spec, res.path), p0, p1, r0)
        rows["ours"].append(
            (res.solved, res.total_time_s, ep, eo, np.linalg.norm(ours_end[:3, 3] - p1))
        )
        P = np.asarray(run["path"])
        if run["status"] == "Success" and len(P):
            end = rb.ref_pose(P[-1])
            mp, mo = line_errors(rb, joint_dense(rb.group.spec, P), p0, p1, r0)
            end_err = float(np.linalg.norm(end[:3, 3] - p1))
            end_ang = float(np.linalg.norm(so3_log(r0.T @ end[:3, :3])))
            good = end_err <= POS_TOL and end_ang <= ORI_TOL
            rows["mplib"].append((True, run["time_s"], mp, mo, end_err, good))
        else:
            rows["mplib"].append((False, run["time_s"], np.nan, np.nan, np.nan, False))
    n = len(kept)
    ours = np.array([r[:5] for r in rows["ours"]], dtype=float)
    mpl = np.array([r[:5] for r in rows["mplib"]], dtype=float)
    mgood = sum(r[5] for r in rows["mplib"])
    s_ok = mpl[:, 0] == 1
    lines_out = [
        f"MPlib 0.2.1 plan_screw vs cartesian_path on {n} arm7 lines the reference follows "
        "(pure translations, so the screw is the line; MPlib's time includes its TOPP-RA timing):",
        f"  {'':14s} {'success':>9s} {'median ms':>10s} {'off-line max mm':>16s} "
        f"{'angle max rad':>14s} {'end err med mm':>15s}",
        f"  {'cartesian_path':14s} {ours[:, 0].mean():9.1%} {np.median(ours[:, 1]) * 1e3:10.2f} "
        f"{np.nanmax(ours[:, 2]) * 1e3:16.4f} {np.nanmax(ours[:, 3]):14.5f} "
        f"{np.median(ours[:, 4]) * 1e3:15.4f}",
        f"  {'mplib':14s} {s_ok.mean():9.1%} {np.median(mpl[:, 1]) * 1e3:10.2f} "
        f"{np.nanmax(mpl[s_ok, 2]) * 1e3 if s_ok.any() else np.nan:16.4f} "
        f"{np.nanmax(mpl[s_ok, 3]) if s_ok.any() else np.nan:14.5f} "
        f"{np.nanmedian(mpl[s_ok, 4]) * 1e3 if s_ok.any() else np.nan:15.4f}",
        f"  MPlib 'Success' with the end within 1 mm / 0.01 rad of the goal: {mgood}/{n}",
    ]
    return lines_out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=1000, help="followable lines per robot")
    ap.add_argument("--mplib-lines", type=int, default=200, help="arm7 lines for MPlib (0: off)")
    ap.add_argument("--robots", default=",".join(CASES), help="comma-separated robot names")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    results, arm = [], None
    for name in args.robots.split(","):
        res, rb, kept = run_robot(name, args.lines, rng, args.mplib_lines if name == "arm7" else 0)
        results.append(res)
        if name == "arm7":
            arm = (rb, kept)
    print(
        f"Cartesian paths on random straight moves of 5-20 cm (orientation held), "
        f"max_step 5 mm; {args.lines} lines per robot that the reference tracker follows"
    )
    print(
        f"{'robot':15s} {'lines':>6s} {'drawn':>6s} {'success':>8s} {'err max mm':>11s} "
        f"{'err max rad':>12s} {'med ms/10cm':>12s} {'p95':>7s} {'cpu med':>8s}  "
        "stops / reference refusals"
    )
    for r in results:
        print(
            f"{r['robot']:15s} {r['followed']:6d} {r['candidates']:6d} {r['success']:8.1%} "
            f"{r['err_p'] * 1e3:11.4f} {r['err_o']:12.5f} {r['median_ms']:12.2f} "
            f"{r['p95_ms']:7.2f} {r['median_cpu_ms']:8.2f}  {r['stops'] or '-'} / {r['rejected']}"
        )
    print(
        "the reference FK (yourdfpy's parsed joints, batched here) agrees with yourdfpy's "
        "update_cfg/get_transform to "
        + ", ".join(f"{r['robot']} {r['fk_agreement']:.1e}" for r in results)
    )
    for r in results:
        a, b = r["ours_on_rejected"]
        print(f"  {r['robot']}: of {a} lines the reference refused, cartesian_path completed {b}")
    verdict = all(
        r["success"] >= 0.98 and r["err_ok"] == 1.0 and r["median_ms"] <= 5.0 for r in results
    )
    print(
        "targets (>= 98% success; tool error <= 1 mm / 0.01 rad at every dense state under "
        f"yourdfpy; median <= 5 ms per 10 cm): {'met' if verdict else 'NOT met'}"
    )
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"(wall times; 'cpu med' is this process's CPU time; load average {load:.1f} on "
        f"{os.cpu_count()} cores at the end)"
    )
    for line in seam_case():
        print(line)
    print(obstacle_case())
    if arm is not None and args.mplib_lines > 0:
        for line in mplib_case(*arm):
            print(line)
    out = Path(__file__).resolve().parent / "out"
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_cartesian.json").write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
