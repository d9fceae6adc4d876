"""MPlib 0.2.1 in a virtual environment of its own, driven over JSON.

MPlib 0.2.1 needs numpy < 2, and this project runs on numpy 2, so MPlib cannot be
imported here. This helper creates (once) and reuses a separate venv, by default
``benchmarks/out/mplib-venv``, with ``pip install mplib==0.2.1 "numpy<2"``, and runs a
worker script inside it: the script reads one JSON document on stdin and writes one
JSON document on stdout. Benchmarks that compare against MPlib (the Cartesian-motion
benchmark, the live-scene benchmark) share it::

    from _mplib_venv import MplibUnavailable, run_worker

    try:
        out = run_worker(WORKER_SOURCE, {"urdf": ..., "lines": [...]})
    except MplibUnavailable as exc:
        print(f"MPlib: skipped ({exc})")

MPlib's wheel ships no robot: give it our URDF and SRDF as files (paths in the JSON).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

__all__ = ["DEFAULT_VENV", "MPLIB_VERSION", "MplibUnavailable", "ensure_venv", "run_worker"]

MPLIB_VERSION = "0.2.1"
DEFAULT_VENV = Path(__file__).resolve().parent / "out" / "mplib-venv"
#: Marker written after a successful install (its text: the installed requirement).
_MARK = ".mplib-ready"


class MplibUnavailable(RuntimeError):
    """MPlib could not be installed or imported (the message says why)."""


def _python(venv: Path) -> Path:
    return venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def ensure_venv(venv: Path | str = DEFAULT_VENV, timeout: float = 900.0) -> Path:
    """The venv's Python, after creating the venv and installing MPlib if needed.

    Raises
    ------
    MplibUnavailable
        When the venv cannot be created, pip cannot install ``mplib==0.2.1`` and
        ``numpy<2``, or ``import mplib`` then fails.
    """
    venv = Path(venv)
    py = _python(venv)
    want = f"mplib=={MPLIB_VERSION} numpy<2"
    mark = venv / _MARK
    if py.exists() and mark.exists() and mark.read_text() == want:
        return py
    venv.parent.mkdir(parents=True, exist_ok=True)
    steps = [
        [sys.executable, "-m", "venv", str(venv)],
        [str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check",
         f"mplib=={MPLIB_VERSION}", "numpy<2"],
        [str(py), "-c", "import mplib, numpy; print(mplib.__version__, numpy.__version__)"],
    ]  # fmt: skip
    for cmd in steps:
        if cmd[0] == sys.executable and py.exists():
            continue  # the venv exists; only the install was missing or stale
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        except (OSError, subprocess.TimeoutExpired) as exc:
            raise MplibUnavailable(f"{' '.join(cmd[:4])}: {exc}") from None
        if done.returncode != 0:
            tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["no output"]
            raise MplibUnavailable(f"{' '.join(cmd[:4])} failed: {tail[0]}")
    mark.write_text(want)
    return py


def run_worker(source: str, payload, *, venv: Path | str = DEFAULT_VENV,
               timeout: float = 3600.0):  # fmt: skip
    """Run the worker ``source`` (Python text) in the MPlib venv: ``payload`` goes in as
    JSON on stdin, and the JSON the worker prints on its last stdout line comes back.

    Raises
    ------
    MplibUnavailable
        No venv could be made (see :func:`ensure_venv`).
    RuntimeError
        The worker failed (its last stderr line is in the message).
    """
    py = ensure_venv(venv)
    with tempfile.NamedTemporaryFile("w", suffix="_mplib_worker.py", delete=False) as f:
        f.write(source)
        script = f.name
    try:
        done = subprocess.run(
            [str(py), script],
            input=json.dumps(payload),
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    finally:
        os.unlink(script)
    lines = [ln for ln in done.stdout.splitlines() if ln.strip()]
    if done.returncode != 0 or not lines:
        tail = done.stderr.strip().splitlines()[-3:]
        raise RuntimeError(f"MPlib worker failed (exit {done.returncode}): {' | '.join(tail)}")
    return json.loads(lines[-1])


if __name__ == "__main__":  # python benchmarks/_mplib_venv.py: create the venv, print it
    try:
        print(ensure_venv())
    except MplibUnavailable as exc:
        print(f"MPlib unavailable: {exc}", file=sys.stderr)
        sys.exit(1)
