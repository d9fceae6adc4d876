"""Every row of the Hardening II table, generated in a temp dir and run through the CLI.

Each case runs ``cspace-ompl`` in a subprocess under an address-space cap and a
wall-clock limit (see ``tests/hardening_cases.py``). A refusal must exit 2 with
one ``cspace-ompl: error:`` line (or one ``error:`` row of the plan table) that
says what is wrong, with no traceback and no "internal error"; the rows whose
right answer is success exit 0. Peak RSS of every child stays under 500 MB.
Wall times are reported by ``benchmarks/fuzz_soak.py``, not asserted here.
"""

from __future__ import annotations

import re
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from hardening_cases import CI_CASES, Outcome, run_cli

MAX_RSS_MB = 500


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory) -> dict[str, Outcome]:
    """Run every case once, two at a time."""

    def one(case):
        tmp = tmp_path_factory.mktemp(case.name[:40])
        return case.name, run_cli(case.build(tmp), env=case.env, timeout=120)

    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(pool.map(one, CI_CASES))


@pytest.mark.parametrize("case", CI_CASES, ids=[c.name for c in CI_CASES])
def test_table_row(case, outcomes):
    o = outcomes[case.name]
    text = o.stdout + o.stderr
    assert o.status in case.exits, f"exit {o.status}\n{text[-2000:]}"
    assert "internal error" not in text and "Traceback" not in text, text[-2000:]
    assert re.search(case.match, text), text[-2000:]
    errors = [ln for ln in text.splitlines() if re.match(r"(cspace-ompl: )?error:", ln)]
    if 2 in case.exits and o.status == 2:
        assert len(errors) == 1, text  # one clear line
    if case.exits == (0,):
        assert not errors, text
    warnings = [ln for ln in o.stderr.splitlines() if "warning:" in ln]
    assert len(warnings) <= 1, o.stderr
    assert o.peak_rss_mb < MAX_RSS_MB, f"peak RSS {o.peak_rss_mb:.0f} MB"


def test_time_clamp_rows_warn_once_and_report_unsolved(outcomes):
    import json

    o = outcomes["time_1e9_clamped"]
    row = json.loads(o.stdout.strip().splitlines()[-1])
    assert row["solved"] is False
    assert 1.5 < row["total_time_s"] < 10  # the clamped 2 s limit, not 1e9 s (loaded CI)
    assert sum("warning:" in ln for ln in o.stderr.splitlines()) == 1
    o = outcomes["moveit_time_1e308"]
    assert "yes" in o.stdout.splitlines()[1]  # solvable, and solved despite 1e308 s
    assert sum("warning:" in ln for ln in o.stderr.splitlines()) == 1


def test_yaml12_float_reads_as_a_number(outcomes):
    import json

    row = json.loads(outcomes["yaml12_float_tolerance"].stdout.strip().splitlines()[-1])
    assert row["solved"] is True
