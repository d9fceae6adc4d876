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
status 130. Heavy modules (OMPL, FCL,
yourdfpy, matplotlib) are imported inside the commands that need them, so
``cspace-ompl info`` starts fast.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import CspaceError

__all__ = ["build_parser", "internal_error_line", "main"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cspace-ompl",
        description="Configuration spaces with the right topology, planned with OMPL.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    parser.add_argument(
        "--limit",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="raise a resource limit, e.g. max_mesh_mb=200 (see README, Robustness); repeatable",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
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
        print(f"cspace-ompl: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. piped into head
        return 0
    except Exception as exc:  # a bug: say so plainly, one line unless --debug
        if args.debug:
            raise
        print(internal_error_line(exc), file=sys.stderr)
        return 3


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
