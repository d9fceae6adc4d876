"""Our IK against a pinocchio damped-least-squares IK on the same reachable poses.

The evaluation behind the choice of IK engine (issue "Pose goals"): pinocchio
(``pip install pin``, not a dependency of the project) gives FK, frame Jacobians
and SE(3) ``log``/``Jlog6``; the IK loop around them is the textbook CLIK
iteration written here, with the same random restarts, iteration cap and
tolerances as ours:

.. math:: v = -J^T (J J^T + λ I)^{-1} e, \\quad e = \\log_6(T^{-1} T_d), \\;
          J = -J_{log6}(T_d^{-1} T) \\, J_{frame}

Both are timed per pose (solver set-up included for ours, as ``ik()`` pays it;
pinocchio's model is built once) and checked with yourdfpy.

Usage::

    pip install pin && python benchmarks/bench_ik_pinocchio.py [--poses 300]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import yourdfpy

from cspace_ompl.collision import RobotChecker
from cspace_ompl.ik import ik
from cspace_ompl.robot import Kinematics, load_robot
from cspace_ompl.topology import quaternion_from_matrix, rotation_angle

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
CASES = [("arm7.urdf", "hand"), ("ur6.urdf", "tool0"), ("ur6_continuous.urdf", "tool0")]
POS_TOL, ORI_TOL, RESTARTS, ITERS = 1e-3, 0.01, 100, 100


def pin_ik(pin, model, data, fid, target, rng, q_seed):
    """CLIK with restarts; returns the configuration (pinocchio layout) or None."""
    des = pin.SE3(target[:3, :3], target[:3, 3])
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    for attempt in range(RESTARTS + 1):
        q = q_seed.copy() if attempt == 0 else pin.randomConfiguration(model)
        damp = 1e-3
        for _ in range(ITERS):
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacement(model, data, fid)
            imd = data.oMf[fid].actInv(des)
            err = pin.log(imd).vector
            if np.linalg.norm(err[:3]) < 1e-5 and np.linalg.norm(err[3:]) < 1e-4:
                return q
            jac = pin.computeFrameJacobian(model, data, q, fid)
            jac = -pin.Jlog6(imd.inverse()) @ jac
            v = -jac.T @ np.linalg.solve(jac @ jac.T + damp * np.eye(6), err)
            q = pin.integrate(model, q, v)
            q = np.clip(q, lo, hi)
    return None


def main() -> None:
    import pinocchio as pin

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=300)
    args = ap.parse_args()
    print(f"IK on {args.poses} reachable poses (1 mm / 0.01 rad under yourdfpy)")
    print(f"{'robot':22s} {'ours ok':>8s} {'ours ms':>8s} {'pin ok':>8s} {'pin ms':>8s}")
    for file, link in CASES:
        model = load_robot(ROBOTS / file)
        checker, kin = RobotChecker(model), Kinematics(model)
        ref = yourdfpy.URDF.load(str(ROBOTS / file), load_meshes=False)
        pmodel = pin.buildModelFromUrdf(str(ROBOTS / file))
        pdata = pmodel.createData()
        fid = pmodel.getFrameId(link)
        rng = np.random.default_rng(0)
        pin.seed(0)
        ik(model, link, kin.link_pose(model.default_config(), link), rng=0)  # warm up
        stats = {"ours": [0, []], "pin": [0, []]}
        done = 0
        while done < args.poses:
            q = model.spec.sample(rng)
            if not checker.is_valid(q):
                continue
            goal = kin.link_pose(q, link)
            t0 = time.perf_counter()
            res = ik(model, link, goal, rng=done)
            stats["ours"][1].append(time.perf_counter() - t0)
            got = None
            if res.success:
                ref.update_cfg(dict(zip(model.dof_joints, res.solutions[0].q_full)))
                got = ref.get_transform(link, model.root)
            stats["ours"][0] += _ok(got, goal)
            t0 = time.perf_counter()
            qp = pin_ik(pin, pmodel, pdata, fid, goal, rng, pin.neutral(pmodel))
            stats["pin"][1].append(time.perf_counter() - t0)
            got = None
            if qp is not None:
                pin.framesForwardKinematics(pmodel, pdata, qp)
                m = pdata.oMf[fid]
                got = np.eye(4)
                got[:3, :3], got[:3, 3] = m.rotation, m.translation
            stats["pin"][0] += _ok(got, goal)
            done += 1
        cells = []
        for k in ("ours", "pin"):
            cells += [f"{stats[k][0] / done:.1%}", f"{np.median(stats[k][1]) * 1e3:.2f}"]
        print(f"{file:22s} {cells[0]:>8s} {cells[1]:>8s} {cells[2]:>8s} {cells[3]:>8s}")


def _ok(got, goal) -> bool:
    if got is None:
        return False
    dp = np.linalg.norm(got[:3, 3] - goal[:3, 3])
    do = rotation_angle(quaternion_from_matrix(got[:3, :3]), quaternion_from_matrix(goal[:3, :3]))
    return bool(dp <= POS_TOL and do <= ORI_TOL)


if __name__ == "__main__":
    main()
