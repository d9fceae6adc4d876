"""``plan`` on several problems: no problem ends the batch, and the exit status says
what the rows hold (0 results, 2 bad input, 3 an internal error; README, "Command line")."""

from __future__ import annotations

import json
from pathlib import Path

from cspace_ompl.cli import main

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "tests" / "data" / "scenes"


def rows_of(capsys) -> list[dict]:
    return [json.loads(x) for x in capsys.readouterr().out.splitlines()]


def test_an_internal_error_in_one_problem_is_a_row_and_the_batch_goes_on(monkeypatch, capsys):
    import cspace_ompl.scene as run_module  # the CLI takes result_row from the package

    real = run_module.result_row
    calls = []

    def buggy(problem, query, res):
        calls.append(problem)
        if len(calls) == 2:
            raise KeyError("injected-bug")
        return real(problem, query, res)

    monkeypatch.setattr(run_module, "result_row", buggy)
    empty, unsolvable = str(SCENES / "2r_empty.yaml"), str(SCENES / "2r_unsolvable.yaml")
    status = main(["plan", empty, empty, unsolvable, "--json", "--time", "0.5"])
    assert status == 3
    out = capsys.readouterr()
    rows = [json.loads(x) for x in out.out.splitlines()]
    assert len(rows) == 3
    assert "cspace-ompl: internal error in 1 row(s)" in out.err and "injected-bug" in out.err
    assert rows[0]["solved"] is True and "error" not in rows[0]
    assert rows[1]["internal"] is True and rows[1]["error_type"] == "KeyError"
    assert rows[1]["error"].startswith("internal error: KeyError: 'injected-bug'")
    assert rows[2]["solved"] is False and "error" not in rows[2]  # unsolved is a result


def test_bad_input_rows_give_2_and_internal_rows_win(monkeypatch, capsys):
    import cspace_ompl.scene as run_module  # the CLI takes result_row from the package

    bad = str(SCENES / "2r_start_in_collision.yaml")
    empty = str(SCENES / "2r_empty.yaml")
    assert main(["plan", bad, empty, "--json", "--time", "0.5"]) == 2
    rows = rows_of(capsys)
    assert "hits obstacle 'post'" in rows[0]["error"] and "internal" not in rows[0]
    assert rows[1]["solved"] is True

    def buggy(problem, query, res):
        raise RuntimeError("injected-bug")

    monkeypatch.setattr(run_module, "result_row", buggy)
    assert main(["plan", bad, empty, "--json", "--time", "0.5"]) == 3
    rows = rows_of(capsys)
    assert "internal" not in rows[0] and rows[1]["internal"] is True
