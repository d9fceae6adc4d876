"""Stress check: the time-limit and interrupt tests beside CPU-bound processes.

Runs the tests that bound a wall-clock time or send Ctrl-C (:data:`TESTS`) with
``--hogs`` busy-looping processes beside them (default 2, as many as this
machine's cores), ``--rounds`` times in a row (default 3), and reports, per round,
pass or fail, the time it took and the failing tests. The exit status is 0 when
every round passed, else 1.

A test that bounds a wall-clock time keeps the scheduling margin of
tests/wallclock.py (2 × the idle promise + 0.3 s); this is the check that the
margin holds on a busy machine. It takes a few minutes, so it is a command, not a
CI test.

Run:  python benchmarks/stress_time_tests.py [--rounds 3] [--hogs 2] [-- PYTEST ARGS]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _cpu_hogs import cpu_hogs, load_average

ROOT = Path(__file__).resolve().parents[1]

#: Every test that bounds a wall-clock time of a plan or sends Ctrl-C.
TESTS = (
    "tests/test_time_limits.py",
    "tests/test_interrupt.py",
    "tests/test_ompl_bench.py::test_ctrl_c_keeps_the_finished_runs",
    "tests/test_compare.py::test_ctrl_c_keeps_finished_rows_in_order",
    "tests/test_hardening_api.py::test_a_slow_start_check_ends_the_query_within_its_time",
    "tests/test_hardening_api.py::test_time_above_the_cap_is_clamped_with_one_warning",
    "tests/test_cli_plan.py::test_overrides_reach_the_planner",
    "tests/test_pose_goals.py::test_no_planner_goal_pairing_hangs_past_its_time_limit",
    "tests/test_sweep_dask.py::test_a_dead_worker_process_stops_the_sweep_without_losing_what_finished",
)


def run_round(extra: list[str]) -> tuple[bool, float, str, list[str]]:
    """One pytest run of :data:`TESTS`: (passed, seconds, summary line, failures)."""
    t = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *TESTS, *extra],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**os.environ, "COLUMNS": "400"},  # the failure lines whole, with their values
    )
    took = time.perf_counter() - t
    lines = proc.stdout.strip().splitlines()
    summary = lines[-1] if lines else proc.stderr.strip()[-200:]
    failures = [ln for ln in lines if ln.startswith(("FAILED", "ERROR"))]
    return proc.returncode == 0, took, summary, failures


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3, help="runs in a row (default 3)")
    ap.add_argument("--hogs", type=int, default=2, help="CPU-bound processes beside the tests")
    ap.add_argument("pytest_args", nargs="*", help="extra pytest arguments (after --)")
    args = ap.parse_args(argv)
    missing = [t for t in TESTS if not (ROOT / t.split("::")[0]).exists()]
    if missing:
        print(f"missing test files: {', '.join(missing)}", file=sys.stderr)
        return 2
    print(f"{len(TESTS)} test targets, {args.hogs} CPU-bound processes beside them, "
          f"{args.rounds} rounds; machine: {load_average()}")  # fmt: skip
    results = []
    with cpu_hogs(args.hogs):
        for k in range(1, args.rounds + 1):
            ok, took, summary, failures = run_round(args.pytest_args)
            results.append(ok)
            state = "pass" if ok else "FAIL"
            summary = re.sub(r"=+", "", summary).strip()
            print(f"round {k}: {state} in {took:.0f} s ({summary}; {load_average()})")
            for f in failures:
                print(f"    {f}")
            sys.stdout.flush()
    passed = sum(results)
    print(f"{passed}/{len(results)} rounds passed")
    return 0 if passed == len(results) else 1


if __name__ == "__main__":
    sys.exit(main())
