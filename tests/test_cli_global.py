"""The CLI's global options go before or after the subcommand, and every error is one line."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import cspace_ompl.errors as errors_module
from cspace_ompl._limits import get_limit, reset_limits
from cspace_ompl.cli import build_parser, main, one_line
from cspace_ompl.errors import CspaceError, ModelError

ROOT = Path(__file__).resolve().parents[1]
URDF = str(ROOT / "robots" / "planar_2r.urdf")


@pytest.fixture(autouse=True)
def _fresh_limits():
    reset_limits()
    yield
    reset_limits()


@pytest.mark.parametrize(
    ("argv", "debug", "limits"),
    [
        (["info", URDF], False, []),
        (["--debug", "info", URDF], True, []),
        (["info", URDF, "--debug"], True, []),
        (["info", "--debug", URDF], True, []),
        (["--debug", "info", URDF, "--debug"], True, []),
        (["--limit", "max_links=9", "info", URDF], False, ["max_links=9"]),
        (["info", URDF, "--limit", "max_links=9"], False, ["max_links=9"]),
        (["info", URDF, "--limit=max_links=9"], False, ["max_links=9"]),
        (
            ["--limit", "max_links=9", "info", URDF, "--limit", "max_depth=7"],
            False,
            ["max_links=9", "max_depth=7"],
        ),
        (["--debug", "plan", "a.yaml", "--limit", "max_links=9"], True, ["max_links=9"]),
    ],
)
def test_global_options_parse_in_both_positions(argv, debug, limits):
    args = build_parser().parse_args(argv)
    assert args.debug is debug
    assert args.limit == limits
    assert not [k for k in vars(args) if k.startswith("_")]  # the copies were merged away


def test_every_subcommand_takes_the_global_options():
    parser = build_parser()
    (sub,) = [a for a in parser._actions if hasattr(a, "choices") and isinstance(a.choices, dict)]
    for name, command in sub.choices.items():
        assert {"--debug", "--limit"} <= set(command._option_string_actions), name
        assert "--limit NAME=VALUE" in command.format_help(), name


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_shows_the_error_in_either_position(where, capsys):
    argv = ["info", "no/such/robot.urdf"]
    assert main(argv) == 2  # without --debug: one line, exit 2
    assert capsys.readouterr().err.count("\n") == 1
    argv = ["--debug", *argv] if where == "before" else [*argv, "--debug"]
    with pytest.raises(ModelError, match="does not exist"):  # with it: the exception itself
        main(argv)


@pytest.mark.parametrize(
    "argv",
    [
        ["--limit", "max_links=1", "info", URDF],
        ["info", URDF, "--limit", "max_links=1"],
        ["--limit", "max_depth=50", "info", URDF, "--limit", "max_links=1"],
    ],
)
def test_a_limit_applies_in_either_position(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "over the 1 limit (max_links)" in err
    assert get_limit("max_links") == 1
    if "max_depth=50" in argv:  # the value before the subcommand was kept, not clobbered
        assert get_limit("max_depth") == 50


def test_global_options_after_the_subcommand_from_a_shell():
    proc = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", "info", URDF, "--json", "--limit", "max_links=1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "max_links" in proc.stderr


def test_a_multi_line_error_is_printed_on_one_line(monkeypatch, capsys):
    import cspace_ompl.cli.robot as robot_cli

    def run_info(args):
        raise ModelError("first line\nsecond line\r\n  third", file="a\nb.urdf", hint="do\nthis")

    monkeypatch.setattr(robot_cli, "run_info", run_info)
    assert main(["info", URDF]) == 2
    err = capsys.readouterr().err
    assert err == "cspace-ompl: error: a b.urdf: first line second line third (fix: do this)\n"
    assert one_line("a\n\n  b \n") == "a b"


def _error_classes() -> set[str]:
    out, todo = set(), [CspaceError]
    while todo:
        cls = todo.pop()
        out.add(cls.__name__)
        todo += cls.__subclasses__()
    return out | {n for n in errors_module.__all__}


def _literal_parts(node) -> list[str]:
    """The literal text of a message expression (constants, f-string and ``+`` parts)."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, ast.JoinedStr):
        return [v.value for v in node.values if isinstance(v, ast.Constant)]
    if isinstance(node, ast.BinOp):
        return _literal_parts(node.left) + _literal_parts(node.right)
    return []


def test_no_error_message_of_the_library_is_written_on_several_lines():
    """Every message, element and hint written literally at a raise site of a
    CspaceError (or a ``doc.fail(where, message, hint)``) holds no line break."""
    names = _error_classes()
    bad, seen = [], 0
    for path in sorted((ROOT / "cspace_ompl").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.Call):
                continue
            fn = node.func
            name = fn.id if isinstance(fn, ast.Name) else getattr(fn, "attr", "")
            if name in names:
                parts = node.args[:1] + [k.value for k in node.keywords]
            elif name == "fail" and isinstance(fn, ast.Attribute):
                parts = node.args[1:3] + [k.value for k in node.keywords]
            else:
                continue
            seen += 1
            for text in (t for p in parts for t in _literal_parts(p)):
                if "\n" in text or "\r" in text:
                    bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: {text!r}")
    assert seen > 300  # the scan found the raise sites
    assert not bad, bad
