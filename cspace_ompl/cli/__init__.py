"""The ``cspace-ompl`` command: the only place argparse is used.

One module per command group: :mod:`.robot` (info, srdf), :mod:`.perf`,
:mod:`.scene` (plan, validate) and :mod:`.retime`, :mod:`.bench` (compare,
bench, sweep), :mod:`.geometry2d` (minkowski, cspace, cobstacles), :mod:`.view`
(view, explore), :mod:`.ik` and :mod:`.cartesian`; each registers its subcommands with
``add_*(sub)`` and runs them in ``run_<name>(args) -> int``.

Every subcommand lives in a function ``run_<name>(args) -> int``. Errors the
library raises on purpose (:class:`~cspace_ompl.errors.CspaceError`) become a
one-line message on stderr and exit status 2. Any other exception is a bug of
cspace_ompl (an internal error): one line that says so and what to report, and
exit status 3. ``--debug`` shows the traceback of either. Ctrl-C exits with
status 130. The global options ``--debug`` and ``--limit NAME=VALUE`` go before
or after the subcommand (``cspace-ompl --debug plan ...`` or ``cspace-ompl plan
... --debug``); ``--limit`` values from both places add up. Heavy modules (OMPL, FCL,
yourdfpy, matplotlib) are imported inside the commands that need them, so
``cspace-ompl info`` starts fast.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import CspaceError

__all__ = ["build_parser", "internal_error_line", "main", "one_line"]

_DEBUG_HELP = "show tracebacks on errors"
_LIMIT_HELP = "raise a resource limit, e.g. max_mesh_mb=200 (see README, Robustness); repeatable"
#: Where a subcommand's own copy of a global option stores its value until it is merged.
_AFTER = {"debug": "_debug_after", "limit": "_limit_after"}


class _Parser(argparse.ArgumentParser):
    """The top-level parser: merges the global options given after the subcommand.

    A subparser parses into a namespace of its own, which argparse then copies over
    the top-level one; so the subcommand's copies of ``--debug`` and ``--limit`` store
    under other names (with no default at all), and are merged here: ``--debug``
    anywhere turns it on, and ``--limit`` values before and after add up.
    """

    def parse_known_args(self, args=None, namespace=None):
        ns, rest = super().parse_known_args(args, namespace)
        after = vars(ns)
        if after.pop(_AFTER["debug"], False):
            ns.debug = True
        ns.limit = [*getattr(ns, "limit", []), *after.pop(_AFTER["limit"], [])]
        return ns, rest


def _add_global_options(parser: argparse.ArgumentParser, *, top: bool) -> None:
    """``--debug`` and ``--limit NAME=VALUE``: on the top-level parser (``top``), or a
    subcommand's copy that never overwrites what was given before the subcommand."""
    group = parser.add_argument_group("global options (before or after the subcommand)")
    if top:
        debug = {"dest": "debug"}
        limit = {"dest": "limit", "default": []}
    else:  # no default: a value appears only when the option is given
        debug = {"dest": _AFTER["debug"], "default": argparse.SUPPRESS}
        limit = {"dest": _AFTER["limit"], "default": argparse.SUPPRESS}
    group.add_argument("--debug", action="store_true", help=_DEBUG_HELP, **debug)
    group.add_argument("--limit", action="append", metavar="NAME=VALUE", help=_LIMIT_HELP, **limit)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="cspace-ompl",
        description="Configuration spaces with the right topology, planned with OMPL.",
    )
    _add_global_options(parser, top=True)
    # subparsers of the plain class: only the top-level parser merges
    sub = parser.add_subparsers(
        dest="command", metavar="COMMAND", parser_class=argparse.ArgumentParser
    )
    sub.required = True

    from .bench import add_bench_commands
    from .cartesian import add_cartesian_command
    from .geometry2d import add_geometry_commands
    from .ik import add_ik_command
    from .perf import add_perf_command
    from .robot import add_robot_commands
    from .scene import add_scene_commands
    from .view import add_view_commands

    add_robot_commands(sub)
    add_perf_command(sub)
    add_scene_commands(sub)
    add_bench_commands(sub)
    add_geometry_commands(sub)
    add_view_commands(sub)
    add_ik_command(sub)
    add_cartesian_command(sub)
    seen: set[int] = set()
    for command in sub.choices.values():  # an alias maps to the same parser
        if id(command) not in seen:
            seen.add(id(command))
            _add_global_options(command, top=False)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Every warning is one line on stderr: ``cspace-ompl: warning: TEXT``."""
    text = " ".join(str(message).split())
    print(f"cspace-ompl: warning: {text}", file=file or sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: parse ``argv`` and run the command; returns the exit status."""
    import warnings

    warnings.showwarning = _show_warning
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        from .._limits import set_limit_from_text

        for text in args.limit:
            set_limit_from_text(text)
        rc = int(args.func(args) or 0)
        provider = sys.modules.get("cspace_ompl.collision._provider")
        if provider is not None:  # the command ran kernels: maybe build them ahead of time
            provider.after_cli_command()
        return rc
    except KeyboardInterrupt:
        print("cspace-ompl: interrupted", file=sys.stderr)
        return 130
    except CspaceError as exc:
        if args.debug:
            raise
        print(f"cspace-ompl: error: {one_line(str(exc))}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. piped into head
        return 0
    except Exception as exc:  # a bug: say so plainly, one line unless --debug
        if args.debug:
            raise
        print(internal_error_line(exc), file=sys.stderr)
        return 3


def one_line(text: str) -> str:
    """``text`` on one line: each line break (and the blanks around it) becomes one space.

    A message may quote a file's content or a library's multi-line text; the CLI's
    contract is one line per error, whatever the message holds.
    """
    return " ".join(part.strip() for part in text.splitlines() if part.strip())


def internal_error_line(exc: BaseException) -> str:
    """The one line shown for an exception that is not a :class:`CspaceError`: a bug.

    It names the exception, the innermost frame of cspace_ompl it came from, and
    what to report. The text is one line however the exception's message is written
    (long messages are cut at 300 characters).
    """
    from ..bench.compare import error_location

    text = " ".join(str(exc).split())
    if len(text) > 300:
        text = text[:297] + "..."
    return (
        f"cspace-ompl: internal error: {type(exc).__name__}: {text}{error_location(exc)} -- "
        "this is a bug in "
        "cspace_ompl, not a problem with your input: please report it with the command "
        "line and the traceback that 'cspace-ompl --debug COMMAND ...' prints"
    )
