"""Same seed, same path: in one process (re-seeding), and across processes."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl.planning import PLANNERS

DETERMINISTIC = sorted(n for n, p in PLANNERS.items() if p.deterministic)


def obstacle(q):
    return not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6)


def run(planner: str, seed: int) -> np.ndarray:
    params = {"num_samples": 200} if planner in ("FMT", "BFMT") else None
    res = co.plan(
        co.torus(2),
        [1.0, 0.0],
        [3.0, 0.3],
        obstacle,
        planner=planner,
        seed=seed,
        time=5.0,
        params=params,
    )
    assert res.solved
    return res.path


def test_deterministic_flag_set():
    assert {"RRT", "RRTConnect", "KPIECE1", "FMT"} <= set(DETERMINISTIC)
    assert not PLANNERS["PRM"].deterministic and not PLANNERS["RRTstar"].deterministic


@pytest.mark.parametrize("planner", DETERMINISTIC)
def test_reseeding_in_one_process_repeats_the_path(planner):
    first = run(planner, 11)
    other = run(planner, 12)
    again = run(planner, 11)
    np.testing.assert_array_equal(first, again)  # bit for bit
    assert first.shape != other.shape or not np.array_equal(first, other)  # the seed matters


SCRIPT = """
import json, sys
import cspace_ompl as co
res = co.plan(co.torus(2), [1.0, 0.0], [3.0, 0.3],
              lambda q: not (abs(q[0] - 2.0) < 0.6 and abs(q[1]) < 0.6),
              planner=sys.argv[1], seed=11, time=5.0)
print(json.dumps(res.to_dict(timing=False), sort_keys=True))
"""


@pytest.mark.parametrize("planner", ["RRTConnect", "RRT", "KPIECE1"])
def test_separate_processes_give_byte_identical_json(planner):
    outs = [
        subprocess.run(
            [sys.executable, "-c", SCRIPT, planner], capture_output=True, text=True, check=True
        ).stdout
        for _ in range(2)
    ]
    assert outs[0] == outs[1]
    d = json.loads(outs[0])
    assert d["solved"] and "plan_time_s" not in d
    in_process = co.plan(
        co.torus(2), [1.0, 0.0], [3.0, 0.3], obstacle, planner=planner, seed=11, time=5.0
    )
    assert json.dumps(in_process.to_dict(timing=False), sort_keys=True) + "\n" == outs[0]
