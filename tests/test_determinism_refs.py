"""Same verdicts and the same paths per seed as recorded before the issue-18 refactor.

The references live in ``tests/data/determinism/paths.json`` and were written by
``benchmarks/record_determinism.py`` (before any architecture change). A change
of planner behaviour that is *meant* (a new default, a new simplifier) re-records
them with that script in its own commit, saying why.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "benchmarks" / "record_determinism.py"


@pytest.fixture(scope="module")
def recorder():
    spec = importlib.util.spec_from_file_location("record_determinism", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def replayed(recorder):
    return json.loads(recorder.OUT.read_text()), recorder.record()


def test_references_cover_the_spaces_and_planners(replayed):
    ref, _ = replayed
    keys = list(ref["queries"])
    assert {k.split("/")[0] for k in keys} >= {"torus", "seam", "se2", "se3"}
    assert {k.split("/")[1] for k in keys} >= {"RRTConnect", "RRT", "KPIECE1", "FMT"}
    assert len(ref["arm"]) >= 3
    # the verdict sets are mixed, so a checker that answers one way fails them
    for key, v in ref["verdicts"].items():
        assert 0 < sum(v) < len(v), key


def test_replanned_paths_and_verdicts_match(recorder, replayed):
    ref, new = replayed
    assert recorder.compare(ref, new) == []


def test_compare_notices_a_changed_path(recorder, replayed):
    ref, new = replayed
    bent = json.loads(json.dumps(new))
    key = next(iter(bent["queries"]))
    path = np.asarray(bent["queries"][key]["path"])
    path[-1, 0] += 1e-3
    bent["queries"][key]["path"] = path.tolist()
    bent["verdicts"]["is_valid"][0] = not bent["verdicts"]["is_valid"][0]
    problems = recorder.compare(ref, bent)
    assert len(problems) == 2 and key in problems[0]
