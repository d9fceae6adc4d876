"""OMPL's own benchmark format: ``ompl.tools.Benchmark`` logs and their SQLite database.

One *task* is one ``ompl.tools.Benchmark``: a (scene, query, metric) with a
set of planners, each run ``runs`` times by OMPL itself. The wrapped space and
its naive twin are different OMPL state spaces, so they are different
experiments, named ``"<scene>/<query>/<metric>"`` and tagged with the
experiment parameters ``metric`` and ``sweep_seed``. Both metrics of a (scene, query) are seeded
alike, from the sweep seed, before their Benchmark is built.

What the nanobind wheel (ompl 2.0) offers, checked here:

* ``ompl.tools.Benchmark(simple_setup, name)``, ``addPlanner``,
  ``addExperimentParameter``, ``setPreRunEvent``, ``benchmark(request)``,
  ``saveResultsToFile(path)``;
* the request is ``ompl.tools.Request(maxTime, maxMem, runCount,
  timeBetweenUpdates, displayProgress, saveConsoleOutput, simplify)`` (not
  ``Benchmark.Request``); ``displayProgress`` must stay off: it prints to stdout;
* the log's ``random seed`` line is ``RNG::getSeed()``, the *first* seed set in
  the process (checked: after ``setSeed(5)``, an RNG, then ``setSeed(7)``, it
  still says 6), so in a worker that ran other tasks before it is not this
  experiment's seed. The seed really used is the ``sweep_seed`` experiment
  parameter (a column of the ``experiments`` table);
* Python validity checkers and motion validators work inside it: the planner
  runs in a thread of OMPL's with the GIL released around it;
* the ``RunProperties`` a post-run event receives is a copy (checked: a key set
  on it never reaches the log), so no property can be added to a run from
  Python; the logged lengths are the planning metric's
  (for the naive twin of an angle that is the arc swept, the true length).

**One experiment per log file.** ``ompl_benchmark_statistics`` reads one
experiment from each file it is given (checked: from a concatenation it reads
the first and silently drops the rest). ``FILE.log`` is the concatenation of
complete OMPL logs, one per task, in task order; :func:`build_database` (and
``bench --db``) splits it back into one file per experiment and passes them
all to ``ompl_benchmark_statistics``. :func:`split_benchmark_log` does the
split for other tools.

Ctrl-C in a serial run takes effect between two OMPL runs (a pre-run event is
the one place Python gets control in the main thread; a Ctrl-C that lands in a
check OMPL makes from the main thread is held until then). The runs finished
so far are kept, and the experiment is renamed
``"<scene>/<query>/<metric>/partial"``.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import CspaceError, InputError

__all__ = [
    "BenchInterrupted",
    "CheckerFailed",
    "bench_task",
    "build_database",
    "failed_result",
    "make_bench_tasks",
    "split_benchmark_log",
    "statistics_command",
]

#: Memory limit per run handed to OMPL (MB).
MAX_MEMORY_MB = 4096.0


class CheckerFailed(RuntimeError):
    """The scene's checker raised something other than a CspaceError inside a
    Benchmark: an internal error of the run."""


class BenchInterrupted(KeyboardInterrupt):
    """Ctrl-C inside a Benchmark; ``partial_result`` holds the runs finished so far."""

    def __init__(self, partial_result: dict) -> None:
        super().__init__("interrupted")
        self.partial_result = partial_result


def experiment_name(scene: str, query: str, metric: str) -> str:
    """``scene/query/metric``, without whitespace: ``ompl_benchmark_statistics`` keeps
    only the last word of the experiment line (checked: "a b [wrapped]" became "[wrapped]")."""
    return re.sub(r"\s+", "_", f"{scene}/{query}/{metric}")


def make_bench_tasks(
    scenes: Sequence[tuple[str, Any]],
    planners: Sequence[str],
    runs: int,
    time: float,
    seed0: int,
    *,
    metrics: Sequence[str] = ("wrapped", "naive"),
    simplify: bool = True,
) -> list[dict[str, Any]]:
    """One task per (scene, query, metric), as keyword dicts for :func:`bench_task`.

    The seed is :func:`~cspace_ompl.bench.compare.derive_seed` of the sweep
    seed, the scene, the query and the planner set, the same for both metrics.
    """
    from .compare import derive_seed

    tasks = []
    for path, scene in scenes:
        for q in scene.queries:
            seed = derive_seed(seed0, scene.name, q.name, "+".join(planners), 0)
            for metric in metrics:
                tasks.append(
                    dict(
                        scene_path=os.path.abspath(path),
                        query=q.name,
                        metric=metric,
                        planners=list(planners),
                        runs=int(runs),
                        time=float(time),
                        seed=seed,
                        simplify=simplify,
                    )
                )
    return tasks


def bench_task(
    scene_path: str,
    query: str,
    metric: str,
    planners: Sequence[str],
    *,
    runs: int,
    time: float,
    seed: int,
    simplify: bool = True,
) -> dict[str, Any]:
    """Run one ``ompl.tools.Benchmark`` and return its log as text.

    The SimpleSetup is the one :func:`~cspace_ompl.plan` builds: the scene's
    robot checker as a Python state validity checker and a whole-edge motion
    validator (``check_motion(q1, q2, metric=...)``), a projection for the KPIECE
    family, a Python path-length objective for the informed planners. OMPL
    simplifies each solution itself when ``simplify`` (``ss.simplifySolution``).

    Returns
    -------
    dict
        ``scene, query, metric, seed, planners, runs, experiment, log`` (the text
        OMPL wrote), ``partial`` (False unless interrupted), ``error``
        (``None`` or a message; ``log`` is then empty) and ``internal``
        (``True`` when that error is a bug of ours, not a
        :class:`~cspace_ompl.errors.CspaceError`). Nothing else is raised.

    Raises
    ------
    BenchInterrupted
        On Ctrl-C, carrying the result with the runs finished so far.
    """
    from .compare import _TASK_LOCK, _scene, internal_error_message

    with _TASK_LOCK:
        result: dict[str, Any] = dict(
            scene=Path(scene_path).stem,
            query=query,
            metric=metric,
            seed=int(seed),
            planners=list(planners),
            runs=int(runs),
            experiment=None,
            log="",
            partial=False,
            error=None,
            internal=False,
        )
        try:
            scene = _scene(scene_path)
            result["scene"] = scene.name
            result["experiment"] = experiment_name(scene.name, query, metric)
            result["log"], result["partial"] = _run_benchmark(
                scene, query, metric, planners, runs=runs, time=time, seed=seed, simplify=simplify
            )
        except BenchInterrupted as exc:
            result.update(exc.partial_result)
            raise BenchInterrupted(result) from None
        except CspaceError as exc:
            result["error"] = str(exc)
        except Exception as exc:  # a bug of ours: a result that says so; the sweep goes on
            result["error"] = internal_error_message(exc)
            result["internal"] = True
        return result


def failed_result(task: dict, exc: BaseException) -> dict[str, Any]:
    """The result of a task whose call failed outside :func:`bench_task` (lost on a
    Dask worker, say): an internal error without a log."""
    from .compare import internal_error_message

    return dict(
        scene=Path(str(task.get("scene_path", "?"))).stem,
        query=task.get("query"),
        metric=task.get("metric"),
        seed=task.get("seed"),
        planners=list(task.get("planners") or ()),
        runs=task.get("runs"),
        experiment=None,
        log="",
        partial=False,
        error=internal_error_message(exc),
        internal=True,
    )


def _run_benchmark(
    scene, query, metric, planners, *, runs, time, seed, simplify
) -> tuple[str, bool]:
    from ompl import tools as ot

    from .._ompl import ob, og, seed_ompl
    from ..planning import DEFAULT_GOAL_TOLERANCE, get_planner
    from ..planning._callbacks import (
        CoordinateProjection,
        EdgeValidator,
        PathLengthObjective,
        StateChecker,
    )
    from ..spaces import OmplSpace
    from .compare import require_joint_goal

    q = scene.query(query)
    # OMPL's Benchmark shares one C++ GoalState across its planners and runs
    require_joint_goal(scene, q, "bench", "plan pose goals with `cspace-ompl compare` or `plan`")
    infos = [get_planner(p) for p in planners]
    checker = scene.checker
    q_start = scene.spec.check_config(q.start, "start")
    q_goal = scene.spec.check_config(q.goal, "goal")
    seed_ompl(seed)  # before any OMPL object exists: every planner's stream starts here
    ospace = OmplSpace(scene.spec, metric)
    if any(i.projection for i in infos):
        ospace.space.registerDefaultProjection(CoordinateProjection(ospace))
    ss = og.SimpleSetup(ospace.space)
    si = ss.getSpaceInformation()
    ctrl_c = _DeferredInterrupt()
    state_checker = StateChecker(ospace, ctrl_c.wrap(checker.is_valid), math.inf)
    si.setStateValidityChecker(state_checker)
    edges = EdgeValidator(
        si, ospace, ctrl_c.wrap(lambda a, b: checker.check_motion(a, b, metric=metric)), math.inf
    )
    si.setMotionValidator(edges)
    goal = ob.GoalState(si)
    goal.setState(ospace.state_from_config(q_goal))
    goal.setThreshold(DEFAULT_GOAL_TOLERANCE if q.tolerance is None else float(q.tolerance))
    ss.getProblemDefinition().addStartState(ospace.state_from_config(q_start))
    ss.setGoal(goal)
    if any(i.informed for i in infos):
        ss.setOptimizationObjective(PathLengthObjective(si))
    name = experiment_name(scene.name, query, metric)
    bench = ot.Benchmark(ss, name)
    bench.addExperimentParameter("metric", "VARCHAR(16)", metric)
    bench.addExperimentParameter("sweep_seed", "INTEGER", str(int(seed)))
    for info in infos:
        bench.addPlanner(info.factory(si))

    def between_runs(planner) -> None:
        # Called in the main thread before every run: a Ctrl-C that arrived during
        # a check OMPL made from the main thread (set-up, simplification) was
        # deferred to here, so the run it arrived in finished correctly.
        if ctrl_c.requested or any(
            isinstance(cb.error, KeyboardInterrupt) for cb in (state_checker, edges)
        ):
            raise KeyboardInterrupt

    bench.setPreRunEvent(between_runs)
    request = ot.Request(float(time), MAX_MEMORY_MB, int(runs), 0.05, False, False, bool(simplify))
    interrupted = False
    try:
        with _interrupt_as_flag(ctrl_c):
            bench.benchmark(request)
    except KeyboardInterrupt:
        interrupted = True
    with tempfile.TemporaryDirectory(prefix="cspace-bench-") as tmp:
        log_path = os.path.join(tmp, "bench.log")
        if not bench.saveResultsToFile(log_path):
            raise InputError(f"OMPL could not write its benchmark log for {name}")
        text = Path(log_path).read_text()
    if not text.endswith("\n"):
        text += "\n"
    errors = [cb.error for cb in (state_checker, edges) if cb.error is not None]
    state_checker.error = edges.error = None  # the traceback would keep OMPL objects alive
    if any(isinstance(e, KeyboardInterrupt) for e in errors):
        # Ctrl-C in the callback's own code, outside the deferred check: every
        # later check answered "invalid", so no run can be trusted; keep none.
        raise BenchInterrupted(dict(log="", partial=True))
    if errors:
        err = errors[0]
        if isinstance(err, CspaceError):
            raise err.relocate()
        # our checker raised: a bug, reported as one (a new exception: the stored one's
        # traceback runs through OMPL's frames)
        from .compare import error_location

        where = error_location(err)
        raise CheckerFailed(f"{name}: the checker raised {type(err).__name__}: {err}{where}")
    if interrupted:
        text = text.replace(f"Experiment {name}\n", f"Experiment {name}/partial\n", 1)
        raise BenchInterrupted(dict(log=text, partial=True))
    return text, False


@contextlib.contextmanager
def _interrupt_as_flag(ctrl_c: _DeferredInterrupt):
    """While OMPL benchmarks, Ctrl-C only sets a flag; the next pre-run event raises.

    A ``KeyboardInterrupt`` raised by Python's signal handler at an arbitrary point
    of a callback can unwind through C++ while a planner's thread (PRM's roadmap
    thread) is still joinable, and ``std::terminate`` aborts the process ("terminate
    called without an active exception", exit -6). With this handler the only
    exception is the one ``between_runs`` raises before a run, when no planner
    thread exists; the run that was going on ends at its own time limit. A second
    Ctrl-C raises at once.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_sigint(signum, frame) -> None:
        if ctrl_c.requested:  # a second Ctrl-C: the user insists
            signal.default_int_handler(signum, frame)
        ctrl_c.request()
        print(
            "cspace-ompl: interrupt: finishing the current run (Ctrl-C again to abort)",
            file=sys.stderr,
        )

    previous = signal.signal(signal.SIGINT, on_sigint)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if ctrl_c.requested:
        raise KeyboardInterrupt


class _DeferredInterrupt:
    """Hold a Ctrl-C that lands inside a validity check until the next run starts.

    OMPL's Benchmark runs Python checks in the main thread while it sets up and
    while it simplifies a solution; a ``KeyboardInterrupt`` raised there would
    make every later check of the run answer "invalid". :meth:`wrap` instead
    notes the request and repeats the interrupted check, which is pure.
    """

    def __init__(self) -> None:
        self.requested = False

    def request(self) -> None:
        self.requested = True

    def wrap(self, fn):
        def call(*args):
            while True:
                try:
                    return fn(*args)
                except KeyboardInterrupt:
                    self.requested = True

        return call


def split_benchmark_log(text: str) -> list[str]:
    """Split a concatenation of OMPL benchmark logs into one log per experiment.

    Every OMPL log starts with an ``OMPL version ...`` line (the library
    header); a new experiment starts at each such line.
    """
    parts: list[list[str]] = []
    for line in text.splitlines(keepends=True):
        if line.startswith("OMPL version") or not parts:
            parts.append([])
        parts[-1].append(line)
    return ["".join(p) for p in parts if "".join(p).strip()]


def statistics_command() -> list[str]:
    """How to run ``ompl_benchmark_statistics``: the script next to this Python, else
    ``python -m ompl.ompl_benchmark_statistics``."""
    exe = Path(sys.executable).parent / "ompl_benchmark_statistics"
    if exe.exists():
        return [str(exe)]
    return [sys.executable, "-m", "ompl.ompl_benchmark_statistics"]


def build_database(logs: Sequence[str], db_path: str | os.PathLike[str]) -> Path:
    """Build the SQLite database (Planner Arena format) from benchmark log texts.

    Each text may hold several concatenated experiments; all are split into
    one file per experiment and handed to ``ompl_benchmark_statistics`` at once.
    An existing database at ``db_path`` is replaced.

    Raises
    ------
    InputError
        ``ompl_benchmark_statistics`` failed; its message is included.
    """
    db_path = Path(db_path)
    parts = [p for text in logs for p in split_benchmark_log(text)]
    if not parts:
        raise InputError("no benchmark results to put in a database", file=db_path)
    with tempfile.TemporaryDirectory(prefix="cspace-bench-db-") as tmp:
        files = []
        for i, part in enumerate(parts):
            f = Path(tmp) / f"experiment_{i:04d}.log"
            f.write_text(part)
            files.append(str(f))
        out_tmp = Path(tmp) / "out.db"
        proc = subprocess.run(
            [*statistics_command(), "-d", str(out_tmp), *files],
            capture_output=True,
            text=True,
        )
        if proc.returncode != 0 or not out_tmp.exists():
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
            raise InputError(
                "ompl_benchmark_statistics failed: " + " | ".join(tail),
                file=db_path,
                hint="check that the ompl wheel's ompl_benchmark_statistics runs",
            )
        try:
            db_path.write_bytes(out_tmp.read_bytes())
        except OSError as exc:
            raise InputError(f"cannot write the database ({exc.strerror})", file=db_path) from None
    return db_path
