"""Shared fixtures: seeded generators and the spaces every harness test runs on."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import settings

import cspace_ompl as co

settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True)
settings.load_profile("ci")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def harness_specs() -> dict[str, co.Spec]:
    """One of every kind of space, and products of them (names are test ids)."""
    return {
        "S1": co.circle(),
        "T2": co.torus(2),
        "T3-weighted": co.Spec([co.CircleComponent(n) for n in "abc"], [1.0, 0.5, 2.0]),
        "I2": co.interval("u", -1.0, 2.0) * co.interval("v", 0.0, 0.5),
        "R3-box": co.box([-1, -2, -3], [1, 2, 3]),
        "SE2": co.se2((-2, -1), (2, 3), rot_weight=0.7),
        "SE3": co.se3((-1, -1, 0), (1, 2, 3), rot_weight=0.3),
        "SO3": co.so3(),
        "SO3xI2-weighted": co.Spec(
            [co.SO3Component("hand"), co.IntervalComponent("a", -1, 1), co.CircleComponent("b")],
            [0.4, 1.0, 2.0],
        ),
        "SE3xT2xI4": co.se3(name="base")
        * co.torus(2)
        * co.Spec([co.IntervalComponent(f"j{i}", -1.5, 1.5) for i in range(4)]),
        "SE2xS1xI3": co.se2((-3, -3), (3, 3), name="base")
        * co.circle("wrist")
        * co.Spec([co.IntervalComponent(f"j{i}", -2, 2) for i in range(3)]),
    }


def default_sigint() -> None:
    """``preexec_fn`` for CLI subprocesses that a test interrupts: a process started
    from a background job inherits SIGINT ignored (POSIX), and Python then installs no
    KeyboardInterrupt handler, so Ctrl-C would be lost whatever the code does."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)
