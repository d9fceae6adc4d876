"""Parallel planning: plan(..., portfolio=N) over the warm pool, and plan_many.

Every result is compared with the same settings planned here, one after another
(deterministic planners and seeds give the same path in any process), and every
path from a worker is re-checked with ``validate_path`` in this process.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
from conftest import default_sigint

import cspace_ompl as co
from cspace_ompl.collision import Obstacle
from cspace_ompl.parallel import attempt_seed, pool_status
from cspace_ompl.parallel._portfolio import attempt_settings
from cspace_ompl.scene import load_scene, validate_path

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "tests" / "data" / "scenes"
PERF = ROOT / "tests" / "data" / "perf"

#: FMT with a fixed, small sample set gives up as soon as its samples are used:
#: on the 2R slot, seed 20 fails in about 10 ms and attempt 1's seed solves
#: (found by planning seeds 1..39 and their attempt-1 seeds here).
FMT_FAST = {"planner": "FMT", "params": {"num_samples": 40, "extended_f_m_t": False}}
FAIL_FAST_SEED = 20


@pytest.fixture(scope="module")
def narrow():
    scene = load_scene(SCENES / "2r_narrow.yaml")
    q = scene.queries[0]
    co.plan(scene.checker, q.start, q.goal, seed=1, time=2.0)  # kernels loaded, OMPL imported
    return scene.checker, q


def _plain(checker, q, settings, **kw):
    """Attempt settings planned here (``time`` from ``kw``)."""
    s = {k: v for k, v in settings.items() if k != "time"}
    return co.plan(checker, q.start, q.goal, **{**s, **kw})


def test_the_portfolio_returns_the_attempt_that_solved_and_names_it(narrow):
    chk, q = narrow
    kw = dict(FMT_FAST, seed=FAIL_FAST_SEED, time=5.0)
    alone = co.plan(chk, q.start, q.goal, **kw)
    assert not alone.solved and alone.total_time_s < 1.0  # seed 20 fails fast here too
    res = co.plan(chk, q.start, q.goal, portfolio=2, **kw)
    info = res.extra["portfolio"]
    assert res.solved and info["winner"] == 1 and info["mode"] == "first"
    a0, a1 = info["attempts"]
    assert a0["where"] == "here" and a0["solved"] is False
    assert a1["where"].startswith("worker ") and a1["solved"] is True
    assert a1["planner"] == "FMT" and a1["seed"] == attempt_seed(FAIL_FAST_SEED, 1) == res.seed
    # the same attempt planned here, alone, gives the same path
    ref = _plain(chk, q, attempt_settings(1, kw, chk, q.goal), time=5.0)
    assert ref.solved and np.array_equal(ref.path, res.path)
    assert validate_path(chk, res.path).valid  # a worker's path, re-checked here
    assert np.isclose(res.length, chk.spec.length(res.path))
    assert res.extra["checker"] is chk and res.extra["world_version"] == chk.world.version


_DETERMINISTIC = """
import json, sys
import cspace_ompl as co
from cspace_ompl.scene import load_scene
scene = load_scene(sys.argv[1])
q = scene.queries[0]
res = co.plan(scene.checker, q.start, q.goal, planner="FMT", seed=20, time=5.0,
              params={"num_samples": 40, "extended_f_m_t": False}, portfolio=3,
              deterministic=True)
info = res.extra["portfolio"]
print(json.dumps({"winner": info["winner"], "path": res.path.tolist(),
                  "solved": [a["solved"] for a in info["attempts"]]}))
"""


def test_deterministic_mode_gives_the_same_path_in_two_processes(narrow):
    runs = [
        subprocess.run(
            [sys.executable, "-c", _DETERMINISTIC, str(SCENES / "2r_narrow.yaml")],
            capture_output=True,
            text=True,
            timeout=300,
            cwd=ROOT,
        )
        for _ in range(2)
    ]
    out = []
    for r in runs:
        assert r.returncode == 0, r.stderr
        assert "leaked" not in r.stderr
        out.append(json.loads(r.stdout))
    assert out[0] == out[1]
    solved = out[0]["solved"]
    assert solved[0] is False and out[0]["winner"] == solved.index(True)  # lowest that solved
    chk, q = narrow  # and this process agrees with both
    kw = dict(FMT_FAST, seed=FAIL_FAST_SEED, time=5.0)
    res = co.plan(chk, q.start, q.goal, portfolio=3, deterministic=True, **kw)
    assert res.extra["portfolio"]["winner"] == out[0]["winner"]
    assert np.array_equal(res.path, np.array(out[0]["path"]))


def test_a_killed_worker_loses_its_attempt_not_the_query():
    scene = load_scene(SCENES / "2r_unsolvable.yaml")
    chk, q = scene.checker, scene.queries[0]
    co.parallel.start_pool(chk, workers=2)
    killed = []

    def kill_one() -> None:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            busy = [w["pid"] for w in pool_status()["workers"] if w["busy"] is not None]
            if busy:
                time.sleep(0.5)  # the attempts are under way
                os.kill(busy[0], signal.SIGKILL)
                killed.append(busy[0])
                return
            time.sleep(0.02)

    killer = threading.Thread(target=kill_one)
    killer.start()
    t0 = time.monotonic()
    res = co.plan(chk, q.start, q.goal, seed=4, time=2.5, portfolio=3, deterministic=True)
    wall = time.monotonic() - t0
    killer.join()
    info = res.extra["portfolio"]
    assert len(killed) == 1
    assert len(info["lost"]) == 1
    lost = info["attempts"][info["lost"][0]]
    assert lost["lost"] and lost["where"] == f"worker {killed[0]}" and "died" in lost["error"]
    others = [a for a in info["attempts"] if not a["lost"]]
    assert len(others) == 2 and all(a["status"] is not None for a in others)
    assert not res.solved and "no attempt of the portfolio solved" in res.status
    assert wall < 2 * (2.5 * 1.1 + 0.05) + 0.3 + 10  # no hang (10 s: a loaded machine)
    # the pool heals: the next call starts a worker in place of the dead one
    again = co.plan(chk, q.start, q.goal, seed=4, time=0.3, portfolio=3)
    assert again.extra["portfolio"]["startup_s"] > 0 and not again.extra["portfolio"]["lost"]
    assert killed[0] not in [w["pid"] for w in pool_status()["workers"]]


def test_world_edits_reach_the_workers(narrow):
    """A worker behind the caller's world replays the edits before it plans: the
    path it returns is the one planned here against the edited world."""
    scene = load_scene(SCENES / "2r_narrow.yaml")  # its own world: the edits stay here
    chk, q = scene.checker, scene.queries[0]
    kw = dict(FMT_FAST, seed=FAIL_FAST_SEED, time=5.0)
    first = co.plan(chk, q.start, q.goal, portfolio=2, **kw)
    assert first.extra["portfolio"]["winner"] == 1
    # a small post where link 2's middle passes at the middle of that path
    q1, q2 = first.path[len(first.path) // 2]
    mid = np.array([np.cos(q1), np.sin(q1)]) + 0.5 * np.array([np.cos(q1 + q2), np.sin(q1 + q2)])
    T = np.eye(4)
    T[:2, 3] = mid
    chk.world.add(Obstacle("new_post", "sphere", (0.02,), T))
    chk.world.move("post_a", chk.world.obstacle("post_a").pose)  # a move that changes nothing
    assert not validate_path(chk, first.path).valid  # the old path is blocked now
    second = co.plan(chk, q.start, q.goal, portfolio=2, **kw)
    a1 = second.extra["portfolio"]["attempts"][1]
    assert a1["sync"] == "update"  # the edits, not a new replica
    ref = _plain(chk, q, attempt_settings(1, kw, chk, q.goal), time=5.0)
    assert a1["solved"] == ref.solved
    if second.extra["portfolio"]["winner"] == 1:
        assert np.array_equal(second.path, ref.path) and validate_path(chk, second.path).valid
    # attachments travel too: a sphere on link 2's tip
    chk.attach(Obstacle("held_ball", "sphere", (0.04,)), "link2", pose_in_link=_at(1.0, 0, 0))
    third = co.plan(chk, q.start, q.goal, portfolio=2, **kw)
    assert third.extra["portfolio"]["attempts"][1]["sync"] == "update"
    ref = _plain(chk, q, attempt_settings(1, kw, chk, q.goal), time=5.0)
    assert third.extra["portfolio"]["attempts"][1]["solved"] == ref.solved
    if third.extra["portfolio"]["winner"] == 1:
        assert np.array_equal(third.path, ref.path)


def _at(x, y, z) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def test_replica_follows_every_kind_of_edit():
    """The replica's fingerprint and verdicts equal the original's after each edit."""
    import pickle

    from cspace_ompl.collision._replica import apply_update, attached_state, fingerprint
    from cspace_ompl.collision._replica import world_update as update_of

    chk = load_scene(PERF / "bookshelf_small_1.yaml").checker
    rep = pickle.loads(pickle.dumps(chk))  # RobotChecker.__reduce__: the recipe
    assert fingerprint(rep) == fingerprint(chk)
    Q = chk.spec.sample(np.random.default_rng(3), 1500)
    names = list(chk.world.names)
    edits = [
        lambda: chk.world.add(Obstacle("crate", "box", (0.2, 0.1, 0.3), _at(0.5, 0.1, 0.4))),
        lambda: chk.world.move(names[0], _at(0.6, -0.2, 0.5)),
        lambda: chk.world.remove(names[2]),
        lambda: chk.world.set_padding(names[3], 0.03),
        lambda: chk.attach("crate", chk.kin.link_names[-1], q=Q[0]),
        lambda: chk.detach("crate", q=Q[1]),
        lambda: chk.world.remove("crate"),
    ]
    free = []
    for edit in edits:
        v = chk.world.version
        edit()
        apply_update(rep, update_of(chk.world, v), attached_state(chk))
        assert fingerprint(rep) == fingerprint(chk)
        verdicts = chk.is_valid_batch(Q)
        assert np.array_equal(rep.is_valid_batch(Q), verdicts)
        free.append(float(np.mean(verdicts)))
    assert len(set(free)) >= 4 and 0.05 < free[-1] < 0.95  # the edits changed the verdicts


def test_paths_from_workers_pass_validate_in_the_parent():
    scene = load_scene(PERF / "table_objects_1.yaml")
    chk, q = scene.checker, scene.queries[0]
    queries = [{"start": q.start, "goal": q.goal, "seed": s} for s in range(1, 7)]
    par = co.plan_many(chk, queries, workers=2, time=3.0, goal_tolerance=q.tolerance)
    here = co.plan_many(chk, queries, time=3.0, goal_tolerance=q.tolerance)
    assert len(par) == len(here) == 6
    for a, b in zip(par, here):
        assert a.solved and b.solved
        assert validate_path(chk, a.path).valid
        assert np.array_equal(a.path, b.path)  # the worker planned what this process plans
        assert a.extra["checker"] is chk


def test_plan_many_keeps_query_order_and_reports_a_bad_query_as_a_row(narrow):
    chk, q = narrow
    Q = chk.spec.sample(np.random.default_rng(0), 200)
    bad_start = Q[~chk.is_valid_batch(Q)][0]  # in collision
    queries = [(q.start, q.goal), {"start": q.start, "goal": q.goal, "seed": 5}]
    queries += [{"start": bad_start, "goal": q.goal}, ([0.0, 7.0, 1.0], q.goal)]
    queries += [{"start": q.start, "goal": q.goal, "seed": s} for s in (6, 7, 8)]
    seen = []
    res = co.plan_many(
        chk, queries, workers=2, seed=3, time=3.0, on_result=lambda i, r: seen.append(i)
    )
    assert seen == list(range(len(queries)))  # streamed in query order
    assert [type(r).__name__ for r in res].count("BatchError") == 2
    for i in (2, 3):
        err = res[i]
        assert err.index == i and not err.internal and not err.solved
    assert "start" in res[2].error and "invalid" in res[2].error
    assert res[3].error_type == "PlanningError"
    for i in (0, 1, 4, 5, 6):
        seed = 3 if i == 0 else queries[i]["seed"]
        ref = co.plan(chk, q.start, q.goal, seed=seed, time=3.0)
        assert res[i].solved == ref.solved and np.array_equal(res[i].path, ref.path)


def test_plan_many_with_a_python_function_runs_here_with_one_warning():
    spec = co.torus(2)
    blocked = lambda q: abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6  # noqa: E731
    queries = [([1.0, 0.0], [3.0, 0.0])] * 3
    with pytest.warns(RuntimeWarning, match="cannot be sent to worker processes") as rec:
        res = co.plan_many(spec, queries, is_valid=lambda q: not blocked(q), workers=2, seed=7)
    assert len(rec) == 1
    for r in res:
        assert (
            r.solved and np.allclose(r.path[0], [1.0, 0.0]) and np.allclose(r.path[-1], [3.0, 0.0])
        )
        dense = r.densify(0.01)
        assert not any(blocked(x) for x in dense)


def test_portfolio_with_a_python_function_plans_attempt_0_here():
    spec = co.torus(2)
    with pytest.warns(RuntimeWarning, match="planning attempt 0 only"):
        res = co.plan(spec, [1.0, 0.0], [3.0, 0.0], lambda q: True, seed=7, portfolio=2)
    plain = co.plan(spec, [1.0, 0.0], [3.0, 0.0], lambda q: True, seed=7)
    assert np.array_equal(res.path, plain.path) and res.extra["portfolio"]["winner"] == 0


def test_bad_portfolio_arguments_are_input_errors(narrow):
    chk, q = narrow
    for bad in (0, -1, 1.5, "2", True, 10_000):
        with pytest.raises(co.PlanningError, match="portfolio"):
            co.plan(chk, q.start, q.goal, portfolio=bad)
    with pytest.raises(co.PlanningError, match="needs a seed"):
        co.plan(chk, q.start, q.goal, portfolio=2, deterministic=True)
    with pytest.raises(co.InputError, match="workers"):
        co.plan_many(chk, [(q.start, q.goal)], workers=0)


_INTERRUPTED = """
import sys, time
import cspace_ompl as co
from cspace_ompl.parallel import pool_status
from cspace_ompl.parallel._pool import get_pool
from cspace_ompl.scene import load_scene
scene = load_scene(sys.argv[1])
q = scene.queries[0]
def first(i, r):
    if i == 0:
        print("PIDS", *[w["pid"] for w in pool_status()["workers"]], flush=True)
try:
    co.plan_many(scene.checker, [(q.start, q.goal)] * 60, workers=2, time=1.0, seed=4,
                 on_result=first)
except KeyboardInterrupt as exc:
    time.sleep(1.5)  # the stopped attempts answer
    get_pool().drain()
    busy = [w["busy"] for w in pool_status()["workers"]]
    print("PARTIAL", len(exc.partial_result), "BUSY", busy, flush=True)
    sys.exit(130)
"""


def test_ctrl_c_during_plan_many_stops_the_workers_and_leaves_no_orphans():
    proc = subprocess.Popen(
        [sys.executable, "-c", _INTERRUPTED, str(SCENES / "2r_unsolvable.yaml")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        preexec_fn=default_sigint,
    )
    line = proc.stdout.readline()  # after the first result: the workers are running
    assert line.startswith("PIDS"), proc.stderr.read()
    pids = [int(p) for p in line.split()[1:]]
    assert len(pids) == 2 and all(psutil.pid_exists(p) for p in pids)
    children = {c.pid for c in psutil.Process(proc.pid).children(recursive=True)}
    assert set(pids) <= children
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    partial = out.split()
    assert partial[0] == "PARTIAL" and 1 <= int(partial[1]) < 60
    assert out.strip().endswith("BUSY [None, None]")  # both attempts stopped and answered
    assert "Traceback" not in err and "leaked" not in err
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_running(p) for p in children):
        time.sleep(0.1)
    assert not any(_running(p) for p in children), "orphan worker processes"


def _running(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


_EXIT = """
import sys
import cspace_ompl as co
from cspace_ompl.parallel import pool_status
from cspace_ompl.scene import load_scene
scene = load_scene(sys.argv[1])
q = scene.queries[0]
res = co.plan(scene.checker, q.start, q.goal, seed=1, portfolio=2)
print(" ".join(str(w["pid"]) for w in pool_status()["workers"]), flush=True)
"""


def test_an_interpreter_that_used_the_pool_exits_clean():
    r = subprocess.run(
        [sys.executable, "-c", _EXIT, str(SCENES / "2r_seam.yaml")],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr
    assert "leaked" not in r.stderr and "Traceback" not in r.stderr
    pids = [int(p) for p in r.stdout.split()]
    assert len(pids) == 1
    time.sleep(0.2)
    assert not any(_running(p) for p in pids)


def test_plan_command_with_workers_streams_the_serial_rows_in_order(tmp_path):
    names = ("2r_seam.yaml", "2r_start_in_collision.yaml", "2r_narrow.yaml", "3r_seam.yaml")
    problems = [str(SCENES / n) for n in names]

    def run(*extra):
        r = subprocess.run(
            [sys.executable, "-m", "cspace_ompl.cli", "plan", *problems, "--json", *extra],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=300,
        )
        rows = [json.loads(x) for x in r.stdout.splitlines()]
        for row in rows:
            for k in ("plan_time_s", "simplify_time_s", "total_time_s"):
                row.pop(k, None)
        return r.returncode, rows, r.stderr

    rc1, serial, _ = run()
    rc2, par, err = run("--workers", "2")
    assert rc1 == rc2 == 2  # the start in collision is an error row in both
    assert par == serial and len(serial) >= 5, err
    order = [problems.index(r["problem"]) for r in par]
    assert order == sorted(order) and set(order) == {0, 1, 2, 3}  # problem order kept
    assert "error" in par[order.index(1)]


def test_plan_command_portfolio_row_names_the_winner():
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "cspace_ompl.cli",
            "plan",
            str(SCENES / "2r_narrow.yaml"),
            "--json",
            "--portfolio",
            "2",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    row = json.loads(r.stdout.splitlines()[0])
    p = row["portfolio"]
    assert row["solved"] and p["winner"] in (0, 1) and len(p["attempts"]) == 2
    assert p["attempts"][p["winner"]]["solved"] is True
    assert "portfolio:" in r.stderr and "starting worker processes" in r.stderr


@pytest.mark.parametrize(
    "flags",
    [
        ["--portfolio", "2", "--workers", "2"],
        ["--portfolio", "0"],
        ["--deterministic"],
        ["--workers", "0"],
        ["--workers", "2", "--trajectory"],
    ],
)
def test_plan_command_refuses_bad_parallel_flags(flags):
    r = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", "plan", str(SCENES / "2r_seam.yaml"), *flags],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as c:
        yield c


def test_plan_many_on_dask_equals_planning_here(cluster, narrow):
    chk, q = narrow
    queries = [{"start": q.start, "goal": q.goal, "seed": s} for s in range(1, 6)]
    queries.insert(2, ([0.0, 7.0, 1.0], q.goal))
    res = co.plan_many(chk, queries, dask=cluster.scheduler_address, time=3.0)
    here = co.plan_many(chk, queries, time=3.0)
    assert res[2].error_type == "PlanningError" and res[2].index == 2
    for i in (0, 1, 3, 4, 5):
        assert res[i].solved == here[i].solved and np.array_equal(res[i].path, here[i].path)
        assert validate_path(chk, res[i].path).valid


def test_plan_command_on_dask_streams_the_serial_rows(cluster):
    problems = [str(SCENES / n) for n in ("2r_seam.yaml", "2r_narrow.yaml", "3r_seam.yaml")]

    def rows(*extra):
        r = subprocess.run(
            [sys.executable, "-m", "cspace_ompl.cli", "plan", *problems, "--json", *extra],
            capture_output=True, text=True, cwd=ROOT, timeout=300,
        )  # fmt: skip
        assert r.returncode == 0, r.stderr
        out = [json.loads(x) for x in r.stdout.splitlines()]
        for row in out:
            for k in ("plan_time_s", "simplify_time_s", "total_time_s"):
                row.pop(k)
        return out

    assert rows("--dask", cluster.scheduler_address) == rows()


def test_ctrl_c_during_plan_with_workers_leaves_no_orphans():
    scenes = [str(SCENES / "2r_unsolvable.yaml")] * 30
    proc = subprocess.Popen(
        [sys.executable, "-m", "cspace_ompl.cli", "plan", *scenes, "--json", "--time", "1.0",
         "--workers", "2"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
        preexec_fn=default_sigint,
    )  # fmt: skip
    first = proc.stdout.readline()  # a row is out: the workers are running
    assert first and json.loads(first)["problem"].endswith("2r_unsolvable.yaml")
    children = {c.pid for c in psutil.Process(proc.pid).children(recursive=True)}
    assert len(children) >= 2
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert 1 + len(out.splitlines()) < 30  # stopped early
    assert "interrupted" in err and "Traceback" not in err and "leaked" not in err
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_running(p) for p in children):
        time.sleep(0.1)
    assert not any(_running(p) for p in children), "orphan worker processes"
