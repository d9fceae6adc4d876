"""Record (or replay) the determinism references of issue 18.

A fixed set of queries -- several planners on T², SE(2), SE(3) and the 7-DoF
mesh arm of a perf scene, each with a fixed seed -- is planned and the verdicts
and paths are stored as JSON in ``tests/data/determinism/paths.json``. The arm
scene also records checker verdicts (``is_valid`` on random configurations,
``check_motion`` on random edges, ``clearance`` signs) so a refactor of the
checker is held to the same answers.

``tests/test_determinism_refs.py`` replans every query and compares. Paths are
rounded to ``DECIMALS`` places; the comparison allows ``ATOL``.

Usage::

    python benchmarks/record_determinism.py            # rewrite the references
    python benchmarks/record_determinism.py --check    # replay and compare (exit 1 on a change)
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "tests" / "data" / "determinism" / "paths.json"
ARM_SCENE = ROOT / "tests" / "data" / "perf" / "box_1.yaml"
DECIMALS = 7
ATOL = 1e-6
TIME = 10.0  # generous: every query solves and simplifies long before the deadline


def _torus_valid(q) -> bool:
    return not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6)


def _se2_valid(q) -> bool:
    return float(np.hypot(q[0], q[1])) > 0.45  # a disc in the middle of [-1, 1]²


def _se3_valid(q) -> bool:
    return float(np.linalg.norm(q[:3])) > 0.4  # a ball in the middle of [-1, 1]³


def _spaces():
    import cspace_ompl as co

    return {
        "torus": (co.torus(2), [1.0, 0.0], [3.0, 0.3], _torus_valid),
        "seam": (co.torus(2), [0.1, 0.0], [2 * np.pi - 0.1, 0.2], _torus_valid),
        "se2": (co.se2(), [-0.8, -0.8, 0.0], [0.8, 0.8, 3.0], _se2_valid),
        "se3": (
            co.se3(),
            [-0.8, -0.8, -0.8, 0.0, 0.0, 0.0, 1.0],
            [0.8, 0.8, 0.8, 0.0, 0.0, 1.0, 0.0],
            _se3_valid,
        ),
    }


#: (space key, planner, seed, metric, params); the last three keep the raw planner path
QUERIES = [
    ("torus", "RRTConnect", 1, "wrapped", None),
    ("torus", "RRT", 2, "wrapped", None),
    ("torus", "KPIECE1", 3, "wrapped", None),
    ("torus", "FMT", 4, "wrapped", {"num_samples": 200}),
    ("seam", "RRTConnect", 5, "wrapped", None),
    ("seam", "RRTConnect", 5, "naive", None),
    ("se2", "RRTConnect", 6, "wrapped", None),
    ("se2", "KPIECE1", 7, "wrapped", None),
    ("se2", "RRT", 8, "naive", None),
    ("se3", "RRTConnect", 9, "wrapped", None),
    ("se3", "KPIECE1", 10, "wrapped", None),
    ("se3", "RRTConnect", 11, "naive", None),
    ("torus", "RRT", 12, "wrapped", {"simplify": False}),
    ("se2", "RRTConnect", 13, "wrapped", {"simplify": False}),
    ("se3", "RRT", 14, "wrapped", {"simplify": False}),
]
#: (planner, seed, simplify)
ARM_QUERIES = [("RRTConnect", 1, True), ("RRTConnect", 2, True), ("RRT", 3, True),
               ("RRTConnect", 4, False)]  # fmt: skip


def _round(a) -> list:
    return np.round(np.asarray(a, dtype=float), DECIMALS).tolist()


def _entry(res) -> dict:
    return {"solved": bool(res.solved), "status": res.status, "path": _round(res.path)}


def record() -> dict:
    """Plan every query and collect the references (a JSON-ready dict)."""
    import cspace_ompl as co
    from cspace_ompl.scene import load_scene

    spaces = _spaces()
    out: dict = {"decimals": DECIMALS, "queries": {}, "arm": {}}
    for key, planner, seed, metric, params in QUERIES:
        spec, start, goal, valid = spaces[key]
        kw = dict(params or {})
        simplify = kw.pop("simplify", True)
        res = co.plan(
            spec, start, goal, valid, planner=planner, seed=seed, time=TIME, metric=metric,
            params=kw or None, simplify=simplify,
        )  # fmt: skip
        out["queries"][f"{key}/{planner}/{seed}/{metric}"] = _entry(res)
    scene = load_scene(ARM_SCENE)
    chk, q = scene.checker, scene.queries[0]
    # Compile (or load) the kernels before the timed plans: a cold numba compile
    # inside plan() would count against its time limit and change the answers.
    chk.is_valid(q.start)
    chk.check_motion(q.start, q.goal)
    chk.check_motion_dense(q.start, q.goal)
    chk.clearance(q.start)
    for planner, seed, simplify in ARM_QUERIES:
        res = co.plan(
            chk, q.start, q.goal, planner=planner, seed=seed, time=TIME,
            goal_tolerance=q.tolerance, simplify=simplify,
        )  # fmt: skip
        out["arm"][f"{planner}/{seed}/{'simplified' if simplify else 'raw'}"] = _entry(res)
    rng = np.random.default_rng(18)
    configs = chk.spec.sample(rng, 200)
    a, b = chk.spec.sample(rng, 100), chk.spec.sample(rng, 100)
    # short edges near the start, where verdicts are mixed
    near = np.asarray(q.start) + rng.normal(0.0, 1.0, size=(100, chk.spec.n_coords))
    near = np.clip(near, chk._lo, chk._hi)
    out["verdicts"] = {
        "is_valid": [bool(chk.is_valid(c)) for c in configs],
        "check_motion": [bool(chk.check_motion(x, y)) for x, y in zip(a, b)],
        "check_motion_near": [bool(chk.check_motion(q.start, y)) for y in near],
        "clearance_positive": [bool(chk.clearance(c) > 0) for c in configs[:40]],
    }
    return out


def compare(ref: dict, new: dict) -> list[str]:
    """Differences between two reference sets, as readable lines (empty: same)."""
    problems = []
    for group in ("queries", "arm"):
        for key, want in ref[group].items():
            got = new[group].get(key)
            if got is None:
                problems.append(f"{group} {key}: missing")
                continue
            if (got["solved"], got["status"]) != (want["solved"], want["status"]):
                problems.append(f"{group} {key}: verdict {got['status']} != {want['status']}")
                continue
            pa, pb = np.asarray(got["path"]), np.asarray(want["path"])
            if pa.shape != pb.shape or not np.allclose(pa, pb, atol=ATOL, rtol=0):
                problems.append(f"{group} {key}: path {pa.shape} differs from {pb.shape}")
    for key, want in ref["verdicts"].items():
        got = new["verdicts"][key]
        diff = [i for i, (x, y) in enumerate(zip(got, want)) if x != y]
        if diff or len(got) != len(want):
            problems.append(f"verdicts {key}: {len(diff)} differ (first {diff[:5]})")
    return problems


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    args = ap.parse_args(argv)
    new = record()
    if args.check:
        problems = compare(json.loads(OUT.read_text()), new)
        for line in problems:
            print(line)
        print("same verdicts and paths" if not problems else f"{len(problems)} differences")
        return 1 if problems else 0
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(new, indent=1, sort_keys=True) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)}: {len(new['queries'])} queries, {len(new['arm'])} arm")
    return 0


if __name__ == "__main__":
    sys.exit(main())
