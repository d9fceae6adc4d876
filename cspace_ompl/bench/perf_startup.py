"""``cspace-ompl perf``'s start-up, first-plan and per-phase figures.

* :func:`plan_startup` -- wall time of ``cspace-ompl plan PROBLEM --json`` in a
  fresh process, three ways: **cold** (an empty cache directory: no model cache,
  no ahead-of-time kernels; numba's own JIT cache as it is), **model cache
  only** (``CSPACE_OMPL_AOT=off``) and **warm** (model cache and AOT kernels).
* :func:`first_plan_latency` -- in a fresh process with a warm cache: loading the
  problem, the first ``plan()`` call and a second one.
* :func:`phase_split` -- one plan of one problem, timed by phase: the compiled
  state evaluations, FCL's narrow phase, the Python between OMPL and them (the
  callbacks, state conversion and the checker's methods, timed whole), OMPL
  (sampling, nearest neighbours, tree bookkeeping and the C++ -> Python
  crossing -- one figure, as OMPL has no Python hooks to split it; a ``perf
  record`` of a cage run puts 34 of its 39% in the nearest-neighbour distance
  calls), set-up, simplification and ``plan()``'s dense re-check of the returned
  path (after shortening only the edges the shortener did not approve). The timed
  run without simplification skips its own dense re-check, which is no phase of
  the shortened plan, so that it shows in neither the state evaluations nor the set-up.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["first_plan_latency", "phase_split", "plan_startup"]


def _env(**extra) -> dict:
    """The environment of the measured processes: no background AOT builds (``CI``),
    and Python's bytecode cache on, as in a normal install (a shell that sets
    ``PYTHONDONTWRITEBYTECODE`` recompiles ~100 modules per process: +0.2 s)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return {**env, "CI": "1", **extra}


def _run_plan(problem: str, env: dict) -> float:
    t = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", "plan", problem, "--json"],
        check=True,
        capture_output=True,
        env=env,
    )
    return time.perf_counter() - t


def plan_startup(problem: str, repeats: int = 3) -> dict:
    """Median wall seconds of a fresh ``cspace-ompl plan`` (see the module docstring)."""
    from ..collision._aot import build

    env = _env()
    t = time.perf_counter()
    built = build()
    build_s = time.perf_counter() - t
    out: dict = {"aot_available": built is not None, "aot_build_s": build_s}
    cold = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            cold.append(_run_plan(problem, {**env, "CSPACE_OMPL_CACHE_DIR": tmp}))
    _run_plan(problem, env)  # fill the model cache (and the bytecode cache)
    out["cold_s"] = statistics.median(cold)
    out["model_cache_only_s"] = statistics.median(
        _run_plan(problem, {**env, "CSPACE_OMPL_AOT": "off"}) for _ in range(repeats)
    )
    out["warm_s"] = statistics.median(_run_plan(problem, env) for _ in range(repeats))
    return out


_PROBE = """
import json, sys, time
t0 = time.perf_counter()
from cspace_ompl import plan
from cspace_ompl.scene import load_scene
sc = load_scene(sys.argv[1])
q = sc.queries[0]
t1 = time.perf_counter()
r1 = plan(sc.checker, q.start, q.goal, time=5.0, seed=1, goal_tolerance=q.tolerance)
t2 = time.perf_counter()
r2 = plan(sc.checker, q.start, q.goal, time=5.0, seed=1, goal_tolerance=q.tolerance)
t3 = time.perf_counter()
print(json.dumps({"load_s": t1 - t0, "first_plan_s": t2 - t1, "second_plan_s": t3 - t2,
                  "solved": r1.solved and r2.solved, "provider": sc.checker._fast.provider}))
"""


def first_plan_latency(problem: str, repeats: int = 3) -> dict:
    """Import + load, first and second ``plan()`` in fresh processes (medians, s)."""
    runs = []
    for _ in range(repeats):
        res = subprocess.run(
            [sys.executable, "-c", _PROBE, problem],
            check=True,
            capture_output=True,
            text=True,
            env=_env(),
        )
        runs.append(json.loads(res.stdout.strip().splitlines()[-1]))
    out = {k: statistics.median(r[k] for r in runs) for k in runs[0] if k.endswith("_s")}
    out["solved"] = all(r["solved"] for r in runs)
    out["provider"] = runs[-1]["provider"]
    return out


class _Timer:
    """Seconds spent inside the functions it wraps, by ``clock`` (wall by default)."""

    def __init__(self, clock=time.perf_counter) -> None:
        self.total = 0.0
        self.calls = 0
        self.clock = clock

    def wrap(self, fn):
        clock = self.clock

        def timed(*args, **kwargs):
            t = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                self.total += clock() - t
                self.calls += 1

        return timed


def time_callbacks(timer: _Timer) -> list:
    """Wrap the methods OMPL calls on the plan's callbacks (state checker and edge
    validator, direct and public) in ``timer``, at class level; returns what
    :func:`restore_callbacks` puts back."""
    from ..planning import _callbacks as cb

    patched = []
    for cls, name in (
        (cb.StateChecker, "__call__"),
        (cb._DirectStateChecker, "__call__"),
        (cb.EdgeValidator, "checkMotion"),
        (cb._DirectEdgeValidator, "checkMotion"),
    ):
        fn = cls.__dict__[name]
        patched.append((cls, name, fn))
        setattr(cls, name, timer.wrap(fn))
    return patched


def restore_callbacks(patched: list) -> None:
    for cls, name, fn in patched:
        setattr(cls, name, fn)


def phase_split(checker, query, seed: int, time_limit: float = 1.0, params=None) -> dict:
    """Milliseconds per phase of one plan + simplification (see the module docstring).

    The plan is run twice with the same seed (deterministic planner): once without
    simplification, timed by phase, and once with it for the simplification time.
    """
    from .. import plan

    fast = checker._fast
    kernel, fcl, calls = _Timer(), _Timer(), _Timer()
    fast.check_state = kernel.wrap(fast.check_state)
    fast.check_edge = kernel.wrap(fast.check_edge)
    checker._state_free = fcl.wrap(checker._state_free)
    # The callbacks OMPL calls are timed whole (class level, restored below), so that
    # "checker Python" is everything between OMPL and the kernels and the OMPL figure
    # is OMPL's own work plus the C++ -> Python crossings.
    patched = time_callbacks(calls)
    # The unshortened path's dense re-check is not a phase of the plan being split
    # (after shortening it re-checks almost nothing: dense_recheck_ms below), so the
    # timed run skips it and its kernel and Python time land in no phase.
    from ..planning import _plan as plan_module

    dense_verify = plan_module._dense_verify
    plan_module._dense_verify = lambda q, path, status: (path, True, False, status)
    try:
        raw = plan(
            checker, query.start, query.goal, time=time_limit, seed=seed,
            goal_tolerance=query.tolerance, simplify=False, params=params,
        )  # fmt: skip
    finally:  # restore the classes; the instance attributes shadowed methods: drop them
        plan_module._dense_verify = dense_verify
        restore_callbacks(patched)
        del checker._state_free
        del fast.check_state, fast.check_edge
    full = plan(
        checker, query.start, query.goal, time=time_limit, seed=seed,
        goal_tolerance=query.tolerance, params=params,
    )  # fmt: skip
    ms = 1e3
    return {
        "problem": Path(getattr(query, "name", "") or "").stem or None,
        "solved": bool(raw.solved and full.solved),
        "state_evaluations_ms": kernel.total * ms,
        "fcl_ms": fcl.total * ms,
        "checker_python_ms": max(calls.total - kernel.total - fcl.total, 0.0) * ms,
        "ompl_sampling_nn_crossing_ms": max(raw.plan_time_s - calls.total, 0.0) * ms,
        "plan_setup_ms": max(raw.total_time_s - raw.plan_time_s, 0.0) * ms,
        "dense_recheck_ms": full.extra.get("dense_recheck_s", 0.0) * ms,
        "simplification_ms": full.simplify_time_s * ms,
        "total_ms": full.total_time_s * ms,
        "checks": calls.calls,
        "kernel_calls": kernel.calls,
        "fcl_calls": fcl.calls,
    }
