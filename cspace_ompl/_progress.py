"""Progress of a long run on stderr: one bar on a terminal, timed lines elsewhere.

Shared by the self-collision sampler (:func:`cspace_ompl.collision.sample_collision_pairs`,
``progress=True``) and the ``cspace-ompl srdf`` command.
"""

from __future__ import annotations

import sys

__all__ = ["ProgressBar"]


class ProgressBar:
    """Progress of a long sampling run on stderr.

    On a terminal: one bar redrawn in place. Elsewhere (a log, a pipe, CI): one
    line every ``every_s`` seconds, with the count, the share, the time spent
    and an estimate of the time left, so a long run is never silent; a run
    shorter than ``every_s`` prints nothing.
    """

    def __init__(self, label: str, every_s: float | None = None, stream=None) -> None:
        import time

        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.tty = self.stream.isatty()
        self.every_s = _PROGRESS_EVERY_S if every_s is None else every_s
        self._clock = time.monotonic
        self.t0 = self._clock()
        self.last = self.t0

    def __call__(self, done: int, total: int) -> None:
        if self.tty:
            width = 30
            k = int(width * done / max(total, 1))
            self.stream.write(f"\r{self.label}: [{'#' * k}{'.' * (width - k)}] {done}/{total}")
            self.stream.flush()
            return
        now = self._clock()
        if now - self.last < self.every_s or done >= total:
            return
        self.last = now
        spent = now - self.t0
        left = spent * (total - done) / max(done, 1)
        self.stream.write(
            f"{self.label}: {done:,}/{total:,} samples ({100 * done / max(total, 1):.0f}%), "
            f"{_duration(spent)} so far, about {_duration(left)} left\n"
        )
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


#: Seconds between progress lines when stderr is not a terminal.
_PROGRESS_EVERY_S = 5.0


def _duration(s: float) -> str:
    """``42 s``, ``3 min``, ``2.5 h``."""
    if s < 100:
        return f"{s:.0f} s"
    if s < 6000:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"
