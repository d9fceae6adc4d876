"""The documentation runs as written: the README's and ``docs/*.md``'s code, and examples/.

What is checked, document by document:

* every fenced ``python`` block runs (a subprocess, in a folder that mirrors the
  repository root, so relative paths resolve and files it writes land elsewhere),
  unless the line before it is ``<!-- doc:skip REASON -->``;
* every fenced ``bash`` block carries a marker on the line before it:
  ``<!-- doc:run -->`` (it runs, as a ``bash -euo pipefail`` script),
  ``<!-- doc:skip REASON -->`` (it cannot run here, e.g. it needs a cluster), or
  ``<!-- ci:quickstart -->`` (``.ci/run`` runs it);
* every ``cspace-ompl ...`` command of a ``bash`` block, and every inline
  ```cspace-ompl ...``` span that is a command, is parsed by the CLI's own parser
  (:func:`cspace_ompl.cli.build_parser`), with placeholders such as ``URDF`` replaced
  by real files;
* every synopsis (a line with ``[...]``, ``|`` or ``...``, in a plain fenced block or an
  inline span) names only subcommands and options that exist;
* every ``--help`` text names only options that exist;
* every script under ``examples/`` runs with a short time budget (here or, where named
  in :data:`EXAMPLES_RUN_ELSEWHERE`, by the test that runs it).

A block's time budget is :data:`BLOCK_TIMEOUT_S` (most take 1-10 s; the budget covers
numba compiling kernels on a cold cache).
"""

from __future__ import annotations

import contextlib
import functools
import io
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: Seconds a documented block (or an example) may take.
BLOCK_TIMEOUT_S = 300

#: Placeholders of the documented commands, and the real file (or value) each stands for.
PLACEHOLDERS = {
    "URDF": "robots/planar_2r.urdf",
    "SCENE.yaml": "examples/scenes/arm_table.yaml",
    "SCENE": "examples/scenes/arm_table.yaml",
    "PROBLEM": "examples/scenes/arm_table.yaml",
    "REQUEST.yaml": "tests/data/moveit/shelf.request.yaml",
    "CARTESIAN_REQUEST.yaml": "tests/data/moveit/lift.cartesian.yaml",
    "PATH.json": "examples/trajectory/arm_table.path.json",
    "DIFF.yaml": "tests/data/moveit/shelf.scene.yaml",
    "FILE": "examples/scenes/arm_table.yaml",
    "FILE.srdf": "out.srdf",
    "DIR": "robots",
    "N": "2",
    "S": "1.0",
    "L": "hand",
}

_OPTION = re.compile(r"(?<![\w-])--[A-Za-z][\w-]*")
_MARKER = re.compile(r"^<!--\s*(doc:run|doc:skip|ci:quickstart)\b\s*(.*?)\s*-->\s*$")


@dataclass(frozen=True)
class Block:
    """A fenced code block of a Markdown file."""

    doc: Path
    line: int  # the line of the opening fence (1-based)
    lang: str
    text: str
    marker: str | None  # "doc:run", "doc:skip", "ci:quickstart" or None
    reason: str  # the text after doc:skip

    @property
    def where(self) -> str:
        return f"{self.doc.relative_to(ROOT)}:{self.line}"


def blocks(doc: Path) -> list[Block]:
    """The fenced blocks of ``doc`` with the marker on the nearest non-blank line above."""
    lines = doc.read_text(encoding="utf-8").splitlines()
    out, i = [], 0
    while i < len(lines):
        fence = re.match(r"^```\s*([\w+-]*)\s*$", lines[i])
        if not fence:
            i += 1
            continue
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        k = i - 1
        while k >= 0 and not lines[k].strip():
            k -= 1
        m = _MARKER.match(lines[k].strip()) if k >= 0 else None
        out.append(
            Block(
                doc,
                i + 1,
                fence.group(1),
                "\n".join(lines[i + 1 : j]),
                m.group(1) if m else None,
                m.group(2) if m else "",
            )
        )
        i = j + 1
    return out


def inline_commands(doc: Path) -> list[tuple[str, str]]:
    """Inline code spans outside fenced blocks that are ``cspace-ompl`` commands:
    ``(where, text)`` with the span's whitespace collapsed (spans may wrap lines)."""
    lines, fenced = [], False
    for line in doc.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            fenced = not fenced
            lines.append("")
        else:
            lines.append("" if fenced else line)
    prose = "\n".join(lines)
    out = []
    for m in re.finditer(r"`([^`]+)`", prose):
        text = " ".join(m.group(1).split())
        if re.match(r"cspace-ompl(\s+[^\s:]|$)", text):  # not "cspace-ompl: error: ..."
            out.append((f"{doc.relative_to(ROOT)}:{prose.count(chr(10), 0, m.start()) + 1}", text))
    return out


ALL_BLOCKS = [b for doc in DOCS for b in blocks(doc)]
PYTHON_BLOCKS = [b for b in ALL_BLOCKS if b.lang == "python"]
BASH_BLOCKS = [b for b in ALL_BLOCKS if b.lang in ("bash", "sh", "shell", "console")]
INLINE = [c for doc in DOCS for c in inline_commands(doc)]


def _ids(items) -> list[str]:
    return [b.where for b in items]


# -- running blocks --------------------------------------------------------------------------


@pytest.fixture
def mirror(tmp_path) -> Path:
    """A folder whose entries link to the repository root's: the cwd of a block."""
    for entry in ROOT.iterdir():
        if entry.name not in (".git", ".venv", "out"):
            (tmp_path / entry.name).symlink_to(entry)
    return tmp_path


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    env.pop("PYTHONPATH", None)  # the installed cspace_ompl, as a reader has it
    return env


def _run(cmd: list[str], cwd: Path, where: str) -> subprocess.CompletedProcess:
    try:
        proc = subprocess.run(
            cmd, cwd=cwd, env=_env(), capture_output=True, text=True, timeout=BLOCK_TIMEOUT_S
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"{where}: did not finish within {BLOCK_TIMEOUT_S} s")
    assert proc.returncode == 0, f"{where}: exit {proc.returncode}\n{proc.stderr[-3000:]}"
    return proc


@pytest.mark.parametrize("block", PYTHON_BLOCKS, ids=_ids(PYTHON_BLOCKS))
def test_python_block_runs(block, mirror):
    if block.marker == "doc:skip":
        pytest.skip(f"{block.where}: {block.reason}")
    # blank lines first, so a traceback's line number is the document's line number
    script = mirror / f"doc_block_{block.line}.py"
    script.write_text("\n" * block.line + block.text + "\n", encoding="utf-8")
    proc = _run([sys.executable, str(script)], mirror, block.where)
    assert "leaked" not in proc.stderr, f"{block.where}: nanobind leak lines\n{proc.stderr}"


@pytest.mark.parametrize("block", BASH_BLOCKS, ids=_ids(BASH_BLOCKS))
def test_bash_block_is_marked_and_runs(block, mirror):
    assert block.marker is not None, (
        f"{block.where}: a bash block needs <!-- doc:run --> or <!-- doc:skip REASON --> "
        "on the line before it"
    )
    if block.marker == "doc:skip":
        assert block.reason, f"{block.where}: doc:skip needs a reason"
        pytest.skip(f"{block.where}: {block.reason}")
    if block.marker == "ci:quickstart":
        pytest.skip(f"{block.where}: .ci/run runs the quickstart in a fresh venv")
    _run(["bash", "-euo", "pipefail", "-c", block.text], mirror, block.where)


def test_the_documents_have_blocks_of_each_kind():
    """The extraction itself: a README without blocks would pass every test above."""
    assert len(PYTHON_BLOCKS) >= 5 and len(BASH_BLOCKS) >= 3
    assert any(b.marker == "doc:run" for b in BASH_BLOCKS)
    assert sum(b.marker == "ci:quickstart" for b in ALL_BLOCKS) == 1


# -- parsing commands ------------------------------------------------------------------------


@functools.cache
def _parser():
    """The CLI's parser (built once: parsing does not change it)."""
    from cspace_ompl.cli import build_parser

    return build_parser()


def _subcommands(parser) -> dict:
    import argparse

    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return sub.choices


def _shell_commands(text: str) -> list[list[str]]:
    """The ``cspace-ompl`` commands of a shell script, as argument lists (after the
    program name): lines joined at ``\\``, comments dropped, cut at ``>``, ``|``, ``;``,
    ``&&``."""
    out = []
    for line in text.replace("\\\n", " ").splitlines():
        try:
            tokens = shlex.split(line, comments=True)
        except ValueError:  # an unbalanced quote: not a command line
            continue
        words: list[str] = []
        for tok in tokens:
            if tok in (">", ">>", "|", ";", "&&", "||", "2>", "2>&1", "&") or tok.startswith(">"):
                break
            words.append(tok)
        if words and words[0] == "cspace-ompl":
            out.append(words[1:])
    return out


def _substitute(args: list[str]) -> list[str]:
    """Placeholders replaced by real files, also inside ``A:B`` and ``--flag=VALUE``."""

    def one(tok: str) -> str:
        if tok in PLACEHOLDERS:
            return PLACEHOLDERS[tok]
        if tok.startswith("--") and "=" in tok:
            flag, _, value = tok.partition("=")
            return f"{flag}={one(value)}"
        if ":" in tok and not tok.startswith(("tcp://", "http")):
            return ":".join(one(part) for part in tok.split(":"))
        return tok

    return [one(t) for t in args]


def _parse(args: list[str]) -> str | None:
    """``None`` if the CLI's parser accepts ``args``, else what it printed."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            _parser().parse_args(args)
        except SystemExit as exc:
            if exc.code not in (0, None):
                return err.getvalue().strip().splitlines()[-1]
    return None


def _is_synopsis(text: str) -> bool:
    return bool(re.search(r"\[|\||\.\.\.|…", text))


def _documented_commands() -> list[tuple[str, list[str]]]:
    """Every runnable documented command: bash blocks (quickstart aside) and inline spans."""
    out = []
    for b in BASH_BLOCKS:
        for args in _shell_commands(b.text):
            out.append((b.where, args))
    for where, text in INLINE:
        if not _is_synopsis(text):
            out.append((where, shlex.split(text)[1:]))
    return out


DOCUMENTED = _documented_commands()


@pytest.mark.parametrize(
    ("where", "args"), DOCUMENTED, ids=[f"{w} {' '.join(a)[:40]}" for w, a in DOCUMENTED]
)
def test_documented_command_parses(where, args):
    commands = _subcommands(_parser())
    if len(args) == 1 and args[0] in commands:  # a mention of the command, as in `cspace-ompl perf`
        return
    problem = _parse(_substitute(args))
    assert problem is None, f"{where}: cspace-ompl {' '.join(args)}: {problem}"


def _synopses() -> list[tuple[str, str]]:
    """``(where, text)`` of every synopsis: ``cspace-ompl`` lines of plain fenced blocks
    with their indented continuation lines, and inline synopsis spans. A right-hand
    comment (two spaces, then ``(...)``) is left out: it may quote another command."""
    out = []
    for b in ALL_BLOCKS:
        if b.lang:
            continue
        current: list[str] | None = None
        for k, line in enumerate(b.text.splitlines()):
            line = re.sub(r"(^|\s{2,})\(.*$", "", line).rstrip()
            if line.lstrip().startswith("cspace-ompl "):
                current = [f"{b.doc.relative_to(ROOT)}:{b.line + 1 + k}", line]
                out.append(current)
            elif current is not None and line.startswith(" ") and line.strip():
                current[1] += " " + line.strip()
            else:
                current = None
    out += [[w, t] for w, t in INLINE if _is_synopsis(t)]
    return [(w, t) for w, t in out]


SYNOPSES = _synopses()


@pytest.mark.parametrize(("where", "text"), SYNOPSES, ids=[w for w, _ in SYNOPSES])
def test_synopsis_names_only_existing_options(where, text):
    parser = _parser()
    commands = _subcommands(parser)
    global_options = set(parser._option_string_actions)
    words = text.split()[1:]
    while words and words[0].startswith("--"):  # global options before the command
        assert words[0].split("=")[0] in global_options, f"{where}: {words[0]}"
        words = words[1:] if "=" in words[0] or words[0] == "--debug" else words[2:]
    named = [words[0]] if words else []
    rest = words[1:]
    while len(rest) >= 2 and rest[0] == "|":  # cspace-ompl compare | bench ...
        named.append(rest[1])
        rest = rest[2:]
    if named and not re.fullmatch(r"[a-z][a-z0-9-]*", named[0]):
        named = []  # COMMAND or ...: any command, only the global options count
    for name in named:
        assert name in commands, f"{where}: no subcommand {name!r} (have {sorted(commands)})"
    for option in _OPTION.findall(" ".join(rest)):
        for name in named or [None]:
            known = global_options | (set(commands[name]._option_string_actions) if name else set())
            assert option in known, f"{where}: cspace-ompl {name or ''} has no option {option}"


def test_every_help_text_names_only_existing_options():
    """Each ``--help`` mentions only its own options (or, after a command name, that
    command's: "a plan --json row")."""
    parser = _parser()
    commands = _subcommands(parser)
    global_options = set(parser._option_string_actions)
    problems = []
    for name, sub in [(None, parser), *sorted(commands.items())]:
        own = global_options | set(sub._option_string_actions)
        text = sub.format_help()
        for m in _OPTION.finditer(text):
            before = text[: m.start()].split()
            other = before[-1] if before and before[-1] in commands else None
            known = own if other is None else set(commands[other]._option_string_actions)
            if m.group(0) not in known:
                problems.append(f"cspace-ompl {name or ''} --help: {m.group(0)}")
    assert not problems, problems
    assert len(commands) >= 10  # the scan saw the subcommands


def test_the_checks_catch_a_wrong_command():
    """The parsing and synopsis checks fail on a made-up option."""
    assert _parse(["plan", "examples/scenes/arm_table.yaml", "--no-such-flag"]) is not None
    assert _parse(["info", "robots/planar_2r.urdf", "--json"]) is None
    assert _parse(_substitute(["validate", "PROBLEM", "--path", "PATH.json"])) is None
    with pytest.raises(AssertionError, match="no option --frobnicate"):
        test_synopsis_names_only_existing_options("x", "cspace-ompl plan PROBLEM [--frobnicate]")
    with pytest.raises(AssertionError, match="no subcommand"):
        test_synopsis_names_only_existing_options("x", "cspace-ompl plann PROBLEM")
    assert _shell_commands("cspace-ompl plan a.yaml --json > row.json  # rows\n") == [
        ["plan", "a.yaml", "--json"]
    ]


# -- examples ----------------------------------------------------------------------------------

#: Each example run here: its arguments (short time budgets where it takes them).
EXAMPLES_RUN_HERE: dict[str, list[str]] = {
    "examples/torus_seam.py": [],
    "examples/plan_arm.py": [],
    "examples/pose_goals.py": [],
    "examples/geometry_figures.py": ["{tmp}/figures"],
    # two of the seven scenes (the quick ones), compared with the files under tests/data/perf
    "examples/perf/generate_perf_scenes.py": [
        "--out",
        "{tmp}/perf",
        "--scene",
        "under_table",
        "--scene",
        "cage",
    ],
}

#: Examples another test runs, and that test (it must name the example's path).
EXAMPLES_RUN_ELSEWHERE: dict[str, str] = {
    "examples/cspace_tour.py": "tests/test_cspace_tour.py",
    "examples/pick_and_place.py": "tests/test_pick_and_place.py",
}


def test_every_example_is_run_in_ci():
    scripts = {str(p.relative_to(ROOT)) for p in (ROOT / "examples").rglob("*.py")}
    covered = set(EXAMPLES_RUN_HERE) | set(EXAMPLES_RUN_ELSEWHERE)
    assert scripts == covered, f"not run: {sorted(scripts - covered)}; gone: {covered - scripts}"
    for script, test in EXAMPLES_RUN_ELSEWHERE.items():
        assert Path(script).name in (ROOT / test).read_text(encoding="utf-8"), (script, test)


@pytest.mark.parametrize("script", sorted(EXAMPLES_RUN_HERE))
def test_example_runs(script, mirror):
    args = [a.format(tmp=mirror) for a in EXAMPLES_RUN_HERE[script]]
    proc = _run([sys.executable, script, *args], mirror, script)
    assert proc.stdout.strip(), f"{script} printed nothing"
    assert "leaked" not in proc.stderr
    if script.endswith("geometry_figures.py"):  # the three PNGs it names, non-trivial images
        names = sorted(Path(line).name for line in proc.stdout.split())
        assert names == ["arm_cspace.png", "se2_slices.png", "torus_path.png"], names
        for name in names:
            assert (mirror / "figures" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
            assert (mirror / "figures" / name).stat().st_size > 20_000, name
    if script.endswith("generate_perf_scenes.py"):  # the shipped files are what it writes
        written = sorted((mirror / "perf").iterdir())
        assert len(written) == 10  # per scene: the scene, and two queries of two files each
        for f in written:
            assert f.read_text() == (ROOT / "tests/data/perf" / f.name).read_text(), f.name
