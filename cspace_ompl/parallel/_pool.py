"""The warm pool: worker processes that keep replicas of robot checkers between calls.

One pool per process (:func:`get_pool`), grown on demand to the number of
workers a call needs and kept until the interpreter exits. Each worker
(:mod:`._worker`) keeps a replica of every checker it planned for (at most
:data:`~._worker.MAX_REPLICAS`), built once from the checker's recipe and the disk
model cache (:mod:`cspace_ompl.collision._replica`), so a second call pays no
start-up: no interpreter, no imports, no kernels, no robot to load.

**Keeping replicas in step.** The pool remembers, per worker and checker, the
world version and attachment version the replica was last brought to. Before
an attempt, a replica that is behind gets the edits since (or the whole world
when the world's edit log no longer reaches back), and proves with the
checker's fingerprint that it matches; a replica whose settings changed is
rebuilt. A new replica is built *before* the query's clock starts
(:meth:`PlanningPool.prepare`): that is start-up, reported on its own.

**Lifetime.** Workers run in a session of their own (a Ctrl-C at the terminal
reaches only the parent, which stops their attempts), leave when their socket
closes, and get SIGTERM from the kernel if the parent dies (Linux). At exit the
pool asks them to leave and waits (:func:`close_pool`, registered with
``atexit``); one that does not leave in time is killed. A worker that dies is
dropped from the pool; the next call that needs it starts another.

One call at a time uses the pool (:attr:`PlanningPool.lock`); other threads wait.
"""

from __future__ import annotations

import atexit
import contextlib
import itertools
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import uuid
import weakref
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import Any

from ..errors import PlanningError

__all__ = ["START_TIMEOUT", "PlanningPool", "WorkerHandle", "close_pool", "get_pool"]

#: Seconds a new worker may take to start (a loaded machine is slow to import).
START_TIMEOUT = 120.0
#: Seconds a worker gets to leave at close before it is killed.
EXIT_TIMEOUT = 3.0

_TASKS = itertools.count(1)


def next_task() -> int:
    return next(_TASKS)


class WorkerHandle:
    """The parent's side of one worker: its process, its socket, what it holds."""

    def __init__(self, proc: subprocess.Popen, conn: Connection) -> None:
        self.proc = proc
        self.conn = conn
        self.pid = proc.pid
        self.send_lock = threading.Lock()
        self.busy: int | None = None  # the task it is running (its reply not read yet)
        self.replicas: dict[str, tuple] = {}  # key -> state it was brought to
        self.dead = False
        self.startup_s = 0.0

    def send(self, msg) -> bool:
        """Send one message; False (and the worker marked dead) if it is gone."""
        if self.dead:
            return False
        try:
            with self.send_lock, deferred_sigint():  # never half a message (see recv)
                self.conn.send(msg)
            return True
        except (OSError, EOFError, BrokenPipeError):
            self.dead = True
            return False

    def recv(self):
        """One message, or None when the worker died (the socket closed).

        A Ctrl-C while a message is half read would leave the socket's stream
        out of step (the next read would block on a length that is not one), so
        SIGINT waits until the message is in (:func:`deferred_sigint`)."""
        try:
            with deferred_sigint():
                return self.conn.recv()
        except (EOFError, OSError):
            self.dead = True
            return None

    def __repr__(self) -> str:
        return f"WorkerHandle(pid={self.pid}, busy={self.busy}, dead={self.dead})"


@contextlib.contextmanager
def deferred_sigint():
    """Hold a Ctrl-C (SIGINT) that arrives in the block until the block ends, then
    raise it (main thread only; elsewhere a no-op, as signals go to the main thread)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got: list[int] = []
    try:
        previous = signal.signal(signal.SIGINT, lambda signum, frame: got.append(signum))
    except ValueError:  # pragma: no cover - not the main interpreter
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if got:
            if callable(previous):
                previous(signal.SIGINT, None)
            elif previous == signal.SIG_DFL:
                raise KeyboardInterrupt


def _spawn_worker() -> tuple[subprocess.Popen, Connection]:
    """Start one worker interpreter with one end of a socket pair."""
    parent_sock, child_sock = socket.socketpair()
    root = str(Path(__file__).resolve().parents[2])  # the directory holding cspace_ompl
    env = dict(os.environ)
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    main = threading.current_thread() is threading.main_thread()
    fd = child_sock.fileno()
    try:
        boot = "from cspace_ompl.parallel._worker import boot; boot()"
        proc = subprocess.Popen(
            [sys.executable, "-c", boot, str(fd), "1" if main else "0"],
            pass_fds=(fd,),
            stdin=subprocess.DEVNULL,
            stdout=sys.stderr.fileno() if _has_fileno(sys.stderr) else subprocess.DEVNULL,
            env=env,
            start_new_session=True,
            close_fds=True,
        )
    finally:
        child_sock.close()
    return proc, Connection(parent_sock.detach())


def _has_fileno(stream) -> bool:
    try:
        stream.fileno()
        return True
    except (AttributeError, OSError, ValueError):
        return False


class PlanningPool:
    """Worker processes kept warm between calls (see the module docstring)."""

    def __init__(self) -> None:
        self.workers: list[WorkerHandle] = []
        self.lock = threading.RLock()
        self.owner = os.getpid()
        self._keys: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self._fingerprints: dict[str, tuple] = {}
        self._dropped: list[str] = []
        self.closed = False

    # -- workers -----------------------------------------------------------------------
    def alive(self) -> list[WorkerHandle]:
        self.reap()
        return [h for h in self.workers if not h.dead]

    def reap(self) -> None:
        """Forget workers that died."""
        for h in self.workers:
            if not h.dead and h.proc.poll() is not None:
                h.dead = True
        for h in [h for h in self.workers if h.dead]:
            self.workers.remove(h)
            _close_handle(h)

    def ensure(self, n: int) -> float:
        """At least ``n`` live workers; returns the seconds spent starting new ones."""
        if self.closed:
            raise PlanningError("the planning pool was closed", hint="start a new process")
        missing = n - len(self.alive())
        if missing <= 0:
            return 0.0
        t0 = time.perf_counter()
        new = [WorkerHandle(*_spawn_worker()) for _ in range(missing)]
        waiting = {h.conn: h for h in new}
        deadline = time.monotonic() + START_TIMEOUT
        failed = []
        try:
            while waiting:
                ready = wait(list(waiting), timeout=max(0.0, deadline - time.monotonic()))
                if not ready:
                    failed.extend(f"pid {h.pid}: no answer in {START_TIMEOUT:g} s"
                                  for h in waiting.values())  # fmt: skip
                    for h in waiting.values():
                        h.dead = True
                    break
                for conn in ready:
                    h = waiting.pop(conn)
                    msg = h.recv()
                    if msg is None or msg[0] != "ready":
                        h.dead = True
                        failed.append(f"pid {h.pid}: {msg[2] if msg else 'it exited'}")
                    else:
                        h.startup_s = time.perf_counter() - t0
        except BaseException:
            for h in new:
                _close_handle(h, kill=True)
            raise
        for h in new:
            if h.dead:
                _close_handle(h, kill=True)
            else:
                self.workers.append(h)
        if failed and len(self.alive()) < n:
            raise PlanningError(
                f"the planning pool could not start {len(failed)} worker process(es) "
                f"({'; '.join(failed)})",
                hint="check that `python -c 'import cspace_ompl'` works, or plan without "
                "portfolio= / workers=",
            )
        return time.perf_counter() - t0

    # -- replicas ----------------------------------------------------------------------
    def key_of(self, checker) -> str:
        """The pool's name for ``checker`` (its replicas go when it is collected)."""
        key = self._keys.get(checker)
        if key is None:
            key = uuid.uuid4().hex[:16]
            self._keys[checker] = key
            weakref.finalize(checker, self._dropped.append, key)
        return key

    @staticmethod
    def _state(checker) -> tuple:
        """What a replica must match: settings, world version, attachments' version."""
        settings = (id(checker.world), checker.padding, checker.resolution, checker.mode,
                    checker.motion, checker._self_collision, len(checker.allowed))  # fmt: skip
        return settings, checker.world.version, checker._attach.version

    def _fingerprint(self, key: str, checker, state: tuple) -> str:
        from ..collision._replica import fingerprint

        cached = self._fingerprints.get(key)
        if cached is None or cached[0] != state:
            cached = (state, fingerprint(checker))
            self._fingerprints[key] = cached
        return cached[1]

    def sync_for(self, h: WorkerHandle, checker) -> tuple[str, dict | None]:
        """``(key, sync)``: what worker ``h`` needs before it can plan for ``checker``
        (None: its replica is up to date). The bookkeeping assumes it succeeds; a
        failure reported by the worker forgets the replica (:meth:`forget`)."""
        from .._limits import limit_overrides
        from ..collision._replica import attached_state, checker_recipe, world_update

        key = self.key_of(checker)
        state = self._state(checker)
        have = h.replicas.get(key)
        if have == state:
            return key, None
        fp = self._fingerprint(key, checker, state)
        if have is None or have[0] != state[0]:
            sync = {"recipe": checker_recipe(checker), "limits": limit_overrides(),
                    "fingerprint": fp}  # fmt: skip
        else:
            sync = {"update": world_update(checker.world, have[1]),
                    "attached": attached_state(checker), "fingerprint": fp}  # fmt: skip
        h.replicas[key] = state
        return key, sync

    def forget(self, h: WorkerHandle, key: str) -> None:
        h.replicas.pop(key, None)

    def flush_dropped(self) -> None:
        """Tell the workers about checkers that were garbage-collected."""
        while self._dropped:
            key = self._dropped.pop()
            self._fingerprints.pop(key, None)
            for h in self.workers:
                if h.replicas.pop(key, None) is not None:
                    h.send(("drop", key))

    def prepare(self, handles: list[WorkerHandle], checker) -> float:
        """Build the replicas of ``checker`` that ``handles`` lack (start-up, before a
        query's clock); returns the seconds it took. Replicas that are only behind
        are updated with the attempt itself."""
        t0 = time.perf_counter()
        self.flush_dropped()
        pending: dict[Connection, tuple[WorkerHandle, str]] = {}
        key = self.key_of(checker)
        for h in handles:
            if key in h.replicas and h.replicas[key][0] == self._state(checker)[0]:
                continue
            key, sync = self.sync_for(h, checker)
            if h.send(("sync", key, sync)):
                pending[h.conn] = (h, key)
        errors = []
        while pending:
            ready = wait(list(pending), timeout=START_TIMEOUT)
            if not ready:
                for h, key in pending.values():
                    self.forget(h, key)
                    errors.append(f"worker {h.pid} did not load the robot in {START_TIMEOUT:g} s")
                break
            for conn in ready:
                h, key = pending[conn]
                msg = self.read_one(h)
                if msg is None:  # died
                    pending.pop(conn)
                    self.forget(h, key)
                    errors.append(f"worker {h.pid} died while loading the robot")
                elif msg[0] == "synced" and msg[1] == key:
                    pending.pop(conn)
                elif msg[0] == "sync_failed" and msg[1] == key:
                    pending.pop(conn)
                    self.forget(h, key)
                    if not msg[3]:  # bad input (a limit): what planning here would say
                        raise msg[2]
                    errors.append(f"worker {h.pid}: {msg[2]}")
        if errors:
            raise RuntimeError("planning pool: " + "; ".join(errors))  # our bug, said so
        return time.perf_counter() - t0

    def read_one(self, h: WorkerHandle):
        """The next message of ``h`` (None: it died; ``("stale",)``: a reply to a task
        that a finished call abandoned, dropped). Any reply frees the worker."""
        msg = h.recv()
        if msg is None:
            return None
        if msg[0] in ("result", "failed"):
            if h.busy == msg[1]:
                h.busy = None
            if msg[1] in _ABANDONED:
                _ABANDONED.discard(msg[1])
                return ("stale",)
        return msg

    def drain(self) -> None:
        """Read the replies of abandoned tasks that are already in (never blocks)."""
        for h in self.alive():
            while h.busy is not None and not h.dead and h.conn.poll(0):
                self.read_one(h)

    def close(self) -> None:
        """Ask every worker to leave; kill those that do not in time."""
        self.closed = True
        workers, self.workers = self.workers, []
        for h in workers:
            h.send(("exit",))
        deadline = time.monotonic() + EXIT_TIMEOUT
        for h in workers:
            try:
                h.proc.wait(timeout=max(0.05, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
            _close_handle(h, kill=True)


#: Tasks whose replies nobody waits for any more (first-wins calls that returned).
_ABANDONED: set[int] = set()


def abandon(task: int) -> None:
    _ABANDONED.add(task)


def _close_handle(h: WorkerHandle, kill: bool = False) -> None:
    h.dead = True
    if kill and h.proc.poll() is None:
        h.proc.kill()
        try:
            h.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:  # pragma: no cover
            pass
    try:
        h.conn.close()
    except OSError:
        pass


_POOL: PlanningPool | None = None
_POOL_LOCK = threading.Lock()


def get_pool() -> PlanningPool:
    """This process's pool (made on first use; a forked child gets its own)."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is None or _POOL.owner != os.getpid() or _POOL.closed:
            _POOL = PlanningPool()
        return _POOL


def close_pool() -> None:
    """Stop this process's workers (also run at exit)."""
    global _POOL
    with _POOL_LOCK:
        pool, _POOL = _POOL, None
    if pool is not None and pool.owner == os.getpid():
        pool.close()


atexit.register(close_pool)


def pool_status() -> dict[str, Any]:
    """The pool's workers: pids, busy tasks, replicas held (for tests and ``perf``)."""
    pool = _POOL
    if pool is None:
        return {"workers": []}
    return {
        "workers": [
            {"pid": h.pid, "busy": h.busy, "replicas": len(h.replicas), "startup_s": h.startup_s}
            for h in pool.alive()
        ]
    }
