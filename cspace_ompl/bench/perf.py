"""``cspace-ompl perf``: the fast path against the naive OMPL + FCL baseline.

Run side by side in one invocation, on the same scenes, states and edges
(the parallel figures -- portfolio, warm pool, ``plan_many`` -- are
:mod:`.perf_parallel`'s):

* **the naive baseline** (:class:`~cspace_ompl.bench.naive.NaiveChecker`): a
  per-state Python callback, yourdfpy ``update_cfg``/``get_transform``,
  per-link ``setTransform`` and an FCL broad-phase collide; edges checked the
  way OMPL's discrete motion validator does -- the end state, then midpoints --
  at **the same interpolated states** as the fast path (the same 1 cm
  workspace resolution), so the comparison is fair;
* **the fast path** (:class:`~cspace_ompl.collision.RobotChecker`, mode
  ``fast``): batched compiled kinematics and sphere tests, FCL for the pairs
  they leave undecided, one Python call per edge.

Exactness is measured on many random states and edges against two FCL
references: the checker in ``numpy`` mode (our FK, a bounding-sphere prefilter
in numpy, FCL for everything else) on the full sample, and the naive baseline
on a subsample. Speed: states/s, edges/s, and RRTConnect + simplification
planning (1 s limit, the same seeds) per problem, as medians, with the
**default planner settings** (the robot-derived range; a scene's
``planner.params`` still apply) -- ``plan_median_ms`` and ``success_rate`` --
and, for comparison on the fast path, with ``range: 1`` and with OMPL's own
default range; ``plan_median_cpu_ms`` is the median CPU time of the same default
plans (``time.process_time``), which the other processes' load moves less than
the wall time. Every returned path is re-checked densely with
:func:`~cspace_ompl.scene.validate_path`. Also: the start-up of ``cspace-ompl
plan`` on one problem in a fresh process (cold and warm cache), the first-plan
latency, the same plans with this project's own ``CompiledRRTConnect``
(``plan_median_ms_compiled``, ``success_rate_compiled``), the MoveIt-format problems
of ``tests/data/mbm/`` with the default settings (``moveit_set_median_ms``, against
the naive baseline on one seed), a
per-phase time split of the median problem (see
:mod:`.perf_startup`), the wall time of ``cspace-ompl info`` and the peak RSS
of one ``plan`` invocation over 100 problems.

One untimed ``plan()`` runs before the timed ones: the first call of a process
imports OMPL and the planning modules, which ``first_plan`` reports on its own
and which would otherwise land in the first problem's time.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from .._seeds import rng_from_seed

__all__ = ["DEFAULT_SCENES", "run_perf"]

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_SCENES = sorted(str(p) for p in (ROOT / "tests" / "data" / "perf").glob("*_[0-9].yaml"))
#: MoveIt-format problems in the style of the public benchmark data (MotionBenchMaker):
#: a virtual joint outside the group, fixed finger joints held out of their limits, an
#: attached box (tests/data/mbm/generate.py). ``moveit_set_median_ms`` plans them.
MOVEIT_SET = ROOT / "tests" / "data" / "mbm"


def _log(msg: str) -> None:
    sys.stderr.write(msg + "\n")
    sys.stderr.flush()


def _median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _random_edges(chk, rng, n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Edges from valid states towards random states, up to 1.5 rad long (L2)."""
    edges = []
    while len(edges) < n:
        Q = chk.spec.sample(rng, 4 * n)
        valid = Q[chk.is_valid_batch(Q)]
        targets = chk.spec.sample(rng, len(valid))
        for a, b in zip(valid, targets):
            step = b - a
            norm = np.linalg.norm(step)
            if norm > 1.5:
                b = a + step * (rng.uniform(0.05, 1.5) / norm)
            edges.append((a, b))
            if len(edges) == n:
                break
    return edges


class _Problem:
    """One scene with its fast checker, FCL reference and naive baseline."""

    def __init__(self, path: str, cache) -> None:
        from ..collision import RobotChecker
        from ..scene import load_scene
        from .naive import NaiveChecker

        self.path = path
        self.scene = load_scene(path, cache=cache)
        fast = self.scene.checker
        self.fast = fast
        self.ref = RobotChecker(
            fast.model,
            fast.world,
            joints=fast.group,
            srdf=self.scene.srdf,
            acm=list(fast.allowed),
            mode="numpy",
        )
        self.naive = NaiveChecker(fast.model, fast.world, fast.self_pairs, fast.group)

    def naive_edge(self, q1, q2, metric: str = "wrapped") -> bool:
        """OMPL's discrete validation order (end state, then midpoints) at the fast
        path's states, each state checked by the naive baseline."""
        for q in self.fast.motion_states(q1, q2, metric):
            if not self.naive.is_valid(q):
                return False
        return True

    def states_valid(self, checker, states) -> bool:
        ok = checker._in_bounds(states)
        if not ok.all():
            return False
        return bool(checker._decide(states, stop_at_hit=True).all())


def run_perf(
    scenes: list[str] | None = None,
    *,
    states: int = 100_000,
    edges: int = 10_000,
    naive_states: int = 2_000,
    naive_edges: int = 200,
    plan_time: float = 1.0,
    plan_seeds: int = 3,
    seed: int = 0,
    measure_startup: bool = True,
    measure_memory: bool = True,
    repeats: int = 3,
    measure_parallel: bool = True,
) -> dict:
    """Run the whole comparison and return the figures (see the module docstring).

    The stages run in this order: loading and warm-up, exactness, throughput,
    planning with the default settings, the same plans with other ranges, the
    per-phase split of the median problem, then start-up and memory.
    """
    scenes = scenes or DEFAULT_SCENES
    rng = rng_from_seed(seed)
    problems = _load_problems(scenes, rng)
    exactness, all_edges = _exactness(problems, rng, states, edges, naive_states, naive_edges)
    out = {"scenes": [Path(s).stem for s in scenes], "exactness": exactness}
    out.update(_throughput(problems, rng, all_edges, repeats))
    planning, per_problem = _planning(problems, plan_time, plan_seeds)
    out.update(planning)
    out.update(_range_comparison(problems, plan_time, plan_seeds))
    compiled, compiled_rows = _compiled_comparison(problems, plan_time, plan_seeds)
    out.update(compiled)
    out.update(_moveit_set(plan_time, plan_seeds))
    if measure_parallel:  # portfolio, warm pool, plan_many (bench/perf_parallel.py)
        from .perf_parallel import parallel_figures

        out.update(parallel_figures(problems, plan_time, plan_seeds, per_problem))
    out["phases"] = _median_phases(problems, per_problem, plan_time)
    out["plans"] = per_problem
    out["plans_compiled"] = compiled_rows
    if measure_startup:
        from .perf_startup import first_plan_latency, plan_startup

        out["startup_s"] = _startup_time()
        _log("perf: start-up of `cspace-ompl plan` in fresh processes")
        out["plan_startup"] = plan_startup(scenes[0])
        out["first_plan"] = first_plan_latency(scenes[0])
    if measure_memory:
        out["peak_rss_mb_100_problems"] = _peak_rss(scenes)
    return out


def _load_problems(scenes: list[str], rng) -> list[_Problem]:
    """Load every scene (joint goals only) and warm its kernels and OMPL outside the
    timings."""
    from .. import plan
    from ..scene import ModelCache
    from .compare import require_joint_goal  # pose goals: benchmarks/bench_pose_goals.py

    cache = ModelCache()
    _log(f"perf: loading {len(scenes)} scenes")
    problems = [_Problem(p, cache) for p in scenes]
    for p in problems:
        require_joint_goal(p.scene, p.scene.queries[0], "perf",
                           "measure pose goals with benchmarks/bench_pose_goals.py")  # fmt: skip
    for p in problems:  # compile (or load) the kernels outside the timings
        warm = p.fast.spec.sample(rng, 4)
        p.fast.is_valid_batch(warm)
        p.fast.is_valid(warm[0])
        p.fast.check_motion(warm[0], warm[1])
    # One untimed plan first: the first plan() of a process also imports OMPL and the
    # planning modules (70-130 ms, counted once in the first problem's time until this
    # warm-up); the fresh-process cost is reported separately as ``first_plan``.
    q0 = problems[0].scene.queries[0]
    plan(problems[0].fast, q0.start, q0.goal, planner="RRTConnect", time=0.2, seed=12345,
         goal_tolerance=q0.tolerance)  # fmt: skip
    return problems


def _exactness(problems, rng, states, edges, naive_states, naive_edges):
    """Fast-path verdicts against the reference and the naive baseline.

    Returns the ``exactness`` block and the random edges per problem (reused by the
    throughput stage).
    """
    per = max(1, states // len(problems))
    per_edge = max(1, edges // len(problems))
    n_states = n_edges = dis_states = dis_edges = 0
    naive_checked_states = naive_checked_edges = naive_dis_states = naive_dis_edges = 0
    nper = max(1, naive_states // len(problems))
    neper = max(1, naive_edges // len(problems))
    all_edges = {}
    for k, p in enumerate(problems):
        _log(f"perf: exactness {k + 1}/{len(problems)} {Path(p.path).stem}")
        Q = p.fast.spec.sample(rng, per)
        fv = p.fast.is_valid_batch(Q)
        rv = p.ref.is_valid_batch(Q)
        n_states += len(Q)
        dis_states += int(np.sum(fv != rv))
        nv = np.array([p.naive.is_valid(q) for q in Q[:nper]])
        naive_checked_states += len(nv)
        naive_dis_states += int(np.sum(nv != fv[:nper]))
        E = _random_edges(p.fast, rng, per_edge)
        all_edges[p.path] = E
        for i, (a, b) in enumerate(E):
            states_ab = p.fast.motion_states(a, b)
            f_ok = p.fast.check_motion(a, b)
            r_ok = p.states_valid(p.ref, states_ab)
            n_edges += 1
            dis_edges += int(f_ok != r_ok)
            if i < neper:
                naive_checked_edges += 1
                naive_dis_edges += int(p.naive_edge(a, b) != f_ok)
    block = {
        "states": n_states,
        "edges": n_edges,
        "disagreements": dis_states + dis_edges,
        "reference": "RobotChecker(mode='numpy'): our FK, numpy bounding-sphere prefilter, FCL",
        "naive_states": naive_checked_states,
        "naive_edges": naive_checked_edges,
        "naive_disagreements": naive_dis_states + naive_dis_edges,
    }
    return block, all_edges


def _throughput(problems, rng, all_edges, repeats) -> dict:
    """Median time per state (one call, batch) and per edge, fast and naive."""
    _log("perf: throughput")
    t_naive, t_single, t_batch, t_edge_fast, t_edge_naive = [], [], [], [], []
    for p in problems:
        Q = p.fast.spec.sample(rng, 400)
        t_naive.append(_median_time(lambda: [p.naive.is_valid(q) for q in Q[:60]], 1) / 60)
        t_single.append(_median_time(lambda: [p.fast.is_valid(q) for q in Q], repeats) / len(Q))
        t_batch.append(_median_time(lambda: p.fast.is_valid_batch(Q), repeats) / len(Q))
        E = all_edges[p.path][:60]
        t_edge_fast.append(
            _median_time(lambda: [p.fast.check_motion(a, b) for a, b in E], repeats) / len(E)
        )
        En = E[:8]
        t_edge_naive.append(_median_time(lambda: [p.naive_edge(a, b) for a, b in En], 1) / len(En))
    naive_state_s = statistics.median(t_naive)
    single_s = statistics.median(t_single)
    batch_s = statistics.median(t_batch)
    edge_fast_s = statistics.median(t_edge_fast)
    edge_naive_s = statistics.median(t_edge_naive)
    return {
        "naive_state_us": naive_state_s * 1e6,
        "single_state_us": single_s * 1e6,
        "batch_state_us": batch_s * 1e6,
        "state_speedup": naive_state_s / batch_s,
        "state_speedup_single": naive_state_s / single_s,
        "naive_edge_ms": edge_naive_s * 1e3,
        "edge_ms": edge_fast_s * 1e3,
        "edge_speedup": edge_naive_s / edge_fast_s,
    }


def _planning(problems, plan_time, plan_seeds):
    """RRTConnect with the default settings, fast path against the naive baseline;
    every solved fast path re-checked with ``validate``.

    Returns the planning figures and one row per problem and seed.
    """
    from .. import plan
    from ..scene._validate import validate_path

    fast_times, naive_times, fast_ok, naive_ok, per_problem = [], [], [], [], []
    fast_cpu = []  # CPU seconds of each fast plan: the other sessions' load moves it less
    invalid_paths = 0
    for k, p in enumerate(problems):
        _log(f"perf: planning {k + 1}/{len(problems)} {Path(p.path).stem}")
        q = p.scene.queries[0]
        params = p.scene.planner.params or None  # the scene's planner settings, both sides
        for s in range(plan_seeds):
            cpu = time.process_time()
            r = plan(
                p.fast, q.start, q.goal, planner="RRTConnect", time=plan_time, seed=s + 1,
                goal_tolerance=q.tolerance, params=params,
            )  # fmt: skip
            fast_cpu.append(time.process_time() - cpu)
            rn = plan(
                p.fast.spec, q.start, q.goal, p.naive.is_valid, check_motion=p.naive_edge,
                planner="RRTConnect", time=plan_time, seed=s + 1, goal_tolerance=q.tolerance,
                params=params,
            )  # fmt: skip
            valid = bool(validate_path(p.fast, r.path).valid) if r.solved else None
            invalid_paths += valid is False
            fast_times.append(r.total_time_s)
            naive_times.append(rn.total_time_s)
            fast_ok.append(r.solved)
            naive_ok.append(rn.solved)
            per_problem.append(
                {
                    "problem": Path(p.path).stem,
                    "seed": s + 1,
                    "fast_ms": r.total_time_s * 1e3,
                    "fast_cpu_ms": fast_cpu[-1] * 1e3,
                    "fast_solved": r.solved,
                    "fast_valid": valid,
                    "fast_plan_ms": r.plan_time_s * 1e3,
                    "fast_simplify_ms": r.simplify_time_s * 1e3,
                    "fast_length": r.length,
                    "baseline_ms": rn.total_time_s * 1e3,
                    "baseline_solved": rn.solved,
                }
            )
    plan_median = statistics.median(fast_times)
    base_median = statistics.median(naive_times)
    figures = {
        "plan_median_ms": plan_median * 1e3,
        "plan_median_cpu_ms": statistics.median(fast_cpu) * 1e3,
        "baseline_plan_median_ms": base_median * 1e3,
        "plan_speedup": base_median / plan_median,
        "success_rate": float(np.mean(fast_ok)),
        "baseline_success_rate": float(np.mean(naive_ok)),
        "plan_time_limit_s": plan_time,
        "invalid_paths": invalid_paths,
    }
    return figures, per_problem


def _range_comparison(problems, plan_time, plan_seeds) -> dict:
    """The same problems and seeds with ``range: 1`` and with OMPL's default range
    (fast path only)."""
    from .. import plan

    out = {}
    for label, extra in (("range1", {"range": 1.0}), ("ompl_range", {"range": 0.0})):
        _log(f"perf: planning with {extra} for comparison")
        times, oks = [], []
        for p in problems:
            q = p.scene.queries[0]
            params = {**(p.scene.planner.params or {}), **extra}
            for s in range(plan_seeds):
                r = plan(
                    p.fast, q.start, q.goal, planner="RRTConnect", time=plan_time,
                    seed=s + 1, goal_tolerance=q.tolerance, params=params,
                )  # fmt: skip
                times.append(r.total_time_s)
                oks.append(r.solved)
        out[f"plan_median_ms_{label}"] = statistics.median(times) * 1e3
        out[f"success_rate_{label}"] = float(np.mean(oks))
    return out


def _compiled_comparison(problems, plan_time, plan_seeds, planner="CompiledRRTConnect"):
    """The same problems and seeds with this project's own RRTConnect (planning/_rrtc.py,
    its default settings; a scene's ``planner.params`` still apply), every solved path
    re-checked with ``validate``: ``({plan_median_ms_compiled, plan_median_cpu_ms_compiled,
    success_rate_compiled, invalid_paths_compiled}, rows)``."""
    from .. import plan
    from ..scene._validate import validate_path

    _log(f"perf: planning with {planner} for comparison")
    times, cpu, oks, rows, invalid = [], [], [], [], 0
    for p in problems:
        q = p.scene.queries[0]
        params = p.scene.planner.params or None
        plan(p.fast, q.start, q.goal, planner=planner, time=0.2, seed=12345,
             goal_tolerance=q.tolerance, params=params)  # fmt: skip
        for s in range(plan_seeds):
            c = time.process_time()
            r = plan(p.fast, q.start, q.goal, planner=planner, time=plan_time, seed=s + 1,
                     goal_tolerance=q.tolerance, params=params)  # fmt: skip
            cpu.append(time.process_time() - c)
            times.append(r.total_time_s)
            oks.append(r.solved)
            valid = bool(validate_path(p.fast, r.path).valid) if r.solved else None
            invalid += valid is False
            rows.append({"problem": Path(p.path).stem, "seed": s + 1, "ms": r.total_time_s * 1e3,
                         "cpu_ms": cpu[-1] * 1e3, "solved": r.solved, "valid": valid})  # fmt: skip
    figures = {
        "plan_median_ms_compiled": statistics.median(times) * 1e3,
        "plan_median_cpu_ms_compiled": statistics.median(cpu) * 1e3,
        "success_rate_compiled": float(np.mean(oks)),
        "invalid_paths_compiled": invalid,
    }
    return figures, rows


def _moveit_set(plan_time, plan_seeds, folder: Path = MOVEIT_SET) -> dict:
    """The MoveIt-format problems of ``folder`` (``*.scene.yaml`` + ``*.request.yaml``,
    the robot in ``arm7_fixed_fingers.urdf/.srdf``), planned unmodified with the
    default settings as perf plans its scenes (RRTConnect, plan + simplification,
    ``plan_time``, seeds 1..N): ``moveit_set_median_ms`` (and its CPU time), the
    success rate, invalid paths under ``validate``, and the naive baseline's median on
    one seed per problem (``moveit_set_speedup``)."""
    import logging
    import warnings

    from .. import plan
    from .._quirks import QuirkWarning
    from ..scene import ModelCache, load_moveit_problem
    from ..scene._validate import validate_path
    from .naive import NaiveChecker

    names = sorted(p.name.removesuffix(".scene.yaml") for p in folder.glob("*.scene.yaml"))
    if not names:
        return {}
    _log(f"perf: the MoveIt-format set ({len(names)} problems in {folder.name})")
    cache = ModelCache()
    times, cpu, oks, naive_times, invalid = [], [], [], [], 0
    for name in names:
        with warnings.catch_warnings():  # the set's quirks (fixed mimic joints...) warn
            warnings.simplefilter("ignore", QuirkWarning)
            sc = load_moveit_problem(
                folder / f"{name}.scene.yaml", folder / f"{name}.request.yaml",
                urdf=folder / "arm7_fixed_fingers.urdf", srdf=folder / "arm7_fixed_fingers.srdf",
                package_roots=[ROOT / "robots"], cache=cache,
            )  # fmt: skip
        chk, q = sc.checker, sc.queries[0]
        params = sc.planner.params or None
        plan(chk, q.start, q.goal, planner="RRTConnect", time=0.2, seed=12345,
             goal_tolerance=q.tolerance, params=params)  # fmt: skip
        for s in range(plan_seeds):
            c = time.process_time()
            r = plan(chk, q.start, q.goal, planner="RRTConnect", time=plan_time, seed=s + 1,
                     goal_tolerance=q.tolerance, params=params)  # fmt: skip
            cpu.append(time.process_time() - c)
            times.append(r.total_time_s)
            oks.append(r.solved)
            invalid += bool(r.solved and not validate_path(chk, r.path).valid)
        # yourdfpy logs one warning per FK call for the set's fixed mimic joint
        log = logging.getLogger("yourdfpy.urdf")
        level = log.level
        log.setLevel(logging.ERROR)
        try:
            naive = NaiveChecker(chk.model, chk.world, chk.self_pairs, chk.group)

            def naive_edge(q1, q2, chk=chk, naive=naive) -> bool:
                return all(naive.is_valid(x) for x in chk.motion_states(q1, q2))

            rn = plan(chk.spec, q.start, q.goal, naive.is_valid, check_motion=naive_edge,
                      planner="RRTConnect", time=plan_time, seed=1, goal_tolerance=q.tolerance,
                      params=params)  # fmt: skip
        finally:
            log.setLevel(level)
        naive_times.append(rn.total_time_s)
    median = statistics.median(times)
    return {
        "moveit_set_problems": names,
        "moveit_set_median_ms": median * 1e3,
        "moveit_set_median_cpu_ms": statistics.median(cpu) * 1e3,
        "moveit_set_success_rate": float(np.mean(oks)),
        "moveit_set_invalid_paths": invalid,
        "moveit_set_baseline_median_ms": statistics.median(naive_times) * 1e3,
        "moveit_set_speedup": statistics.median(naive_times) / median,
    }


def _median_phases(problems, per_problem, plan_time) -> dict | None:
    """The per-phase split of the median solved plan (default settings), or None."""
    solved = sorted((x for x in per_problem if x["fast_solved"]), key=lambda x: x["fast_ms"])
    if not solved:
        return None
    from .perf_startup import phase_split

    mid = solved[len(solved) // 2]
    pm = next(p for p in problems if Path(p.path).stem == mid["problem"])
    phases = phase_split(
        pm.fast, pm.scene.queries[0], mid["seed"], plan_time, pm.scene.planner.params or None
    )
    phases["problem"] = mid["problem"]
    phases["seed"] = mid["seed"]
    return phases


def _startup_time(repeats: int = 3) -> float:
    urdf = str(ROOT / "robots" / "arm7_mesh.urdf")
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "cspace_ompl.cli", "info", urdf], check=True, capture_output=True
        )
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _peak_rss(scenes: list[str], n: int = 100) -> float:
    """Peak RSS (MB) of one ``plan`` process over ``n`` problems (the set repeated)."""
    probe = (
        "import resource, subprocess, sys\n"
        "subprocess.run([sys.executable, '-m', 'cspace_ompl.cli', 'plan', *sys.argv[1:], "
        "'--json', '--time', '0.5'], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)\n"
        "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)\n"
    )
    args = [scenes[i % len(scenes)] for i in range(n)]
    res = subprocess.run(
        [sys.executable, "-c", probe, *args], capture_output=True, text=True, check=True
    )
    return float(res.stdout.strip())


def format_report(r: dict) -> str:
    """The printed table of :func:`run_perf`'s figures."""
    e = r["exactness"]
    lines = [
        f"scenes: {', '.join(r['scenes'])}",
        f"exactness: {e['states']} states, {e['edges']} edges, {e['disagreements']} "
        f"disagreements (vs {e['reference']}); naive baseline subsample: "
        f"{e['naive_states']} states, {e['naive_edges']} edges, {e['naive_disagreements']} "
        "disagreements",
        "",
        f"{'measure':34s} {'naive':>12s} {'fast':>12s} {'speed-up':>9s}",
        f"{'state check, batch (us/state)':34s} {r['naive_state_us']:12.1f} "
        f"{r['batch_state_us']:12.1f} {r['state_speedup']:9.1f}",
        f"{'state check, one call (us/state)':34s} {r['naive_state_us']:12.1f} "
        f"{r['single_state_us']:12.1f} {r['state_speedup_single']:9.1f}",
        f"{'edge check (ms/edge)':34s} {r['naive_edge_ms']:12.2f} {r['edge_ms']:12.3f} "
        f"{r['edge_speedup']:9.1f}",
        f"{'RRTConnect+simplify, median (ms)':34s} {r['baseline_plan_median_ms']:12.1f} "
        f"{r['plan_median_ms']:12.1f} {r['plan_speedup']:9.1f}",
        f"{'success rate':34s} {r['baseline_success_rate']:12.2f} {r['success_rate']:12.2f}",
    ]
    lines.append(
        f"{'  with range 1 / OMPL default range':34s} {'':12s} "
        f"{r['plan_median_ms_range1']:12.1f} (success {r['success_rate_range1']:.2f}) / "
        f"{r['plan_median_ms_ompl_range']:.1f} (success {r['success_rate_ompl_range']:.2f})"
    )
    if "plan_median_cpu_ms" in r:
        lines.append(
            f"{'  CPU time of the same plans (ms)':34s} {'':12s} {r['plan_median_cpu_ms']:12.1f} "
            "(median; wall time on a shared machine includes the others' load)"
        )
    if "plan_median_ms_compiled" in r:
        lines.append(
            f"{'  CompiledRRTConnect (ours), median':34s} {'':12s} "
            f"{r['plan_median_ms_compiled']:12.1f} (CPU {r['plan_median_cpu_ms_compiled']:.1f} "
            f"ms, success {r['success_rate_compiled']:.2f}, {r['invalid_paths_compiled']} "
            "invalid)"
        )
    if "moveit_set_median_ms" in r:
        lines.append(
            f"{'MoveIt-format set, median (ms)':34s} {r['moveit_set_baseline_median_ms']:12.1f} "
            f"{r['moveit_set_median_ms']:12.1f} {r['moveit_set_speedup']:9.1f} "
            f"({len(r['moveit_set_problems'])} problems, success "
            f"{r['moveit_set_success_rate']:.2f}, CPU {r['moveit_set_median_cpu_ms']:.1f} ms, "
            f"{r['moveit_set_invalid_paths']} invalid)"
        )
    lines.append(
        f"success at {r['plan_time_limit_s']:g} s, default settings: {r['success_rate']:.2f}; "
        f"returned paths invalid under validate: {r['invalid_paths']}"
    )
    ph = r.get("phases")
    if ph:
        lines.append(
            f"phases of the median problem ({ph['problem']}, seed {ph['seed']}), ms: "
            f"state evaluations {ph['state_evaluations_ms']:.1f}, FCL {ph['fcl_ms']:.1f}, "
            f"checker Python {ph['checker_python_ms']:.1f}, OMPL (sampling, NN, crossing) "
            f"{ph['ompl_sampling_nn_crossing_ms']:.1f}, setup {ph['plan_setup_ms']:.1f}, "
            f"dense re-check {ph.get('dense_recheck_ms', 0.0):.1f}, "
            f"simplification {ph['simplification_ms']:.1f}; total {ph['total_ms']:.1f}"
        )
    if "startup_s" in r:
        lines.append(f"cspace-ompl info start-up: {r['startup_s']:.2f} s")
    if "plan_startup" in r:
        ps, fp = r["plan_startup"], r["first_plan"]
        lines.append(
            f"cspace-ompl plan start-up (fresh process, one problem): warm cache "
            f"{ps['warm_s']:.2f} s, model cache without AOT kernels "
            f"{ps['model_cache_only_s']:.2f} s, cold {ps['cold_s']:.2f} s"
        )
        lines.append(
            f"first-plan latency (fresh process, warm cache, {fp['provider']} kernels): "
            f"import + load {fp['load_s']:.2f} s, first plan {fp['first_plan_s'] * 1e3:.0f} ms, "
            f"second {fp['second_plan_s'] * 1e3:.0f} ms"
        )
    if "peak_rss_mb_100_problems" in r:
        lines.append(
            f"peak RSS, one plan invocation over 100 problems: "
            f"{r['peak_rss_mb_100_problems']:.0f} MB"
        )
    from .perf_parallel import parallel_lines

    lines.extend(parallel_lines(r))
    return "\n".join(lines)


def dumps(r: dict) -> str:
    return json.dumps(r)
