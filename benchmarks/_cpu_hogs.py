"""CPU-bound processes to run beside a measurement: ``with cpu_hogs(2): ...``.

Each hog is a child Python process spinning in a loop; they are started and
stopped by handle (never by name), so nothing else on the machine is touched.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import time

SPIN = "while True:\n    pass\n"


@contextlib.contextmanager
def cpu_hogs(n: int, settle_s: float = 0.5):
    """Run ``n`` busy-looping processes for the duration of the block."""
    procs = [
        subprocess.Popen([sys.executable, "-c", SPIN], stdin=subprocess.DEVNULL)
        for _ in range(max(0, int(n)))
    ]
    try:
        time.sleep(settle_s if procs else 0.0)  # let them reach the CPU
        yield procs
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def load_average() -> str:
    """The 1-minute load average and the core count, for the record."""
    try:
        one = os.getloadavg()[0]
    except OSError:
        return "load n/a"
    return f"load {one:.1f} on {os.cpu_count()} cores"
