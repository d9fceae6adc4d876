"""The ``cspace-ompl`` command.

Every subcommand lives in a function ``run_<name>(args) -> int``. Errors the
library raises on purpose (:class:`~cspace_ompl.errors.CspaceError`) become a
one-line message on stderr and exit status 2; the traceback is shown only
with ``--debug``. Ctrl-C exits with status 130. Heavy modules (OMPL, FCL,
yourdfpy, matplotlib) are imported inside the commands that need them, so
``cspace-ompl info`` starts fast.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from .errors import CliError, CspaceError

__all__ = ["build_parser", "main"]


def _add_robot_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--base", choices=("se2", "se3"), help="add a virtual planar/floating base")
    _add_package_args(p)


def _add_package_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--package-root",
        action="append",
        default=[],
        metavar="DIR",
        help="folder in which package://NAME/... is looked up; repeatable",
    )
    p.add_argument(
        "--allow-absolute", action="store_true", help="accept absolute mesh paths in the URDF"
    )


def run_info(args: argparse.Namespace) -> int:
    from .robot import load_robot

    model = load_robot(
        args.urdf,
        package_roots=args.package_root,
        base=args.base,
        allow_absolute=args.allow_absolute,
    )
    info = model.info()
    if args.json:
        print(json.dumps(info, ensure_ascii=False))
        return 0
    rows = model.joint_table()

    def fmt(v):
        if v is None:
            return "-"
        if isinstance(v, list):
            return "[" + ", ".join(f"{x:g}" for x in v) + "]"
        return f"{v:.4g}"

    table = [("joint", "type", "subspace", "lower", "upper", "wraps")]
    for r in rows:
        table.append(
            (r.name, r.type, r.subspace, fmt(r.lower), fmt(r.upper), "yes" if r.wraps else "no")
        )
    widths = [max(len(row[i]) for row in table) for i in range(6)]
    print(f"{model.file}: robot '{model.name}'")
    print(f"DoF {model.dof}, topology {model.topology}, C-space dimension {model.cspace_dim}")
    for row in table:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip())
    if model.unbounded:
        print(
            f"note: {', '.join(model.unbounded)} need translation bounds to plan "
            "(a scene workspace or bounds=...)"
        )
    return 0


def run_srdf(args: argparse.Namespace) -> int:
    """Write ``<disable_collisions>`` with MoveIt's reasons, found by sampling."""
    import numpy as np

    from .collision._acm_tool import _ProgressBar, sample_collision_pairs
    from .robot import load_robot

    if args.samples < 1:
        raise CliError(f"--samples {args.samples} must be at least 1", hint="e.g. --samples 10000")
    model = load_robot(
        args.urdf, package_roots=args.package_root, allow_absolute=args.allow_absolute
    )
    bar = _ProgressBar(f"sampling {model.name}")
    stats = sample_collision_pairs(
        model, args.samples, np.random.default_rng(args.seed), progress=bar
    )
    bar.close()
    text = stats.srdf(model.name)
    counts = {r: 0 for r in ("Adjacent", "Default", "Always", "Never")}
    for *_, r in stats.verdicts():
        counts[r] += 1
    summary = ", ".join(f"{n} {r}" for r, n in counts.items())
    if args.out:
        try:
            with open(args.out, "w", encoding="utf-8") as fh:
                fh.write(text)
        except OSError as exc:
            raise CliError(f"cannot write {args.out}: {exc.strerror}") from None
        print(f"{args.out}: {sum(counts.values())} disabled pairs ({summary})", file=sys.stderr)
    else:
        sys.stdout.write(text)
        print(f"{sum(counts.values())} disabled pairs ({summary})", file=sys.stderr)
    return 0


def run_perf(args: argparse.Namespace) -> int:
    from .bench.perf import dumps, format_report, run_perf

    if args.quick:
        kw = dict(
            states=2000,
            edges=200,
            naive_states=140,
            naive_edges=28,
            plan_seeds=1,
            measure_memory=False,
        )
    else:
        kw = dict(
            states=args.states,
            edges=args.edges,
            naive_states=args.naive_states,
            naive_edges=args.naive_edges,
            plan_seeds=args.plan_seeds,
        )
    result = run_perf(scenes=args.scenes or None, plan_time=args.time, **kw)
    print(dumps(result) if args.json else format_report(result))
    return 0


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

    p = sub.add_parser("info", help="joint table, DoF and topology of a URDF")
    p.add_argument("urdf", help="the URDF file")
    _add_robot_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run_info)

    p = sub.add_parser(
        "srdf", help="disabled self-collision pairs by sampling (MoveIt setup assistant)"
    )
    p.add_argument("urdf", help="the URDF file")
    p.add_argument("--samples", type=int, default=10_000, help="random configurations")
    p.add_argument("--seed", type=int, default=0, help="random seed")
    p.add_argument("--out", metavar="FILE.srdf", help="write here instead of stdout")
    _add_package_args(p)
    p.set_defaults(func=run_srdf)

    p = sub.add_parser("perf", help="fast path against the naive OMPL + FCL baseline")
    p.add_argument("--scenes", nargs="+", help="scene files (default: tests/data/perf/*.yaml)")
    p.add_argument("--states", type=int, default=100_000, help="random states for exactness")
    p.add_argument("--edges", type=int, default=10_000, help="random edges for exactness")
    p.add_argument(
        "--naive-states",
        type=int,
        default=2_000,
        help="states also checked by the (slow) naive baseline",
    )
    p.add_argument(
        "--naive-edges", type=int, default=200, help="edges also checked by the naive baseline"
    )
    p.add_argument("--plan-seeds", type=int, default=3, help="planning runs per problem")
    p.add_argument("--time", type=float, default=1.0, help="planning time limit (s)")
    p.add_argument("--quick", action="store_true", help="a small sample (about a minute)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run_perf)

    from .bench.commands import add_bench_commands
    from .geometry2d.commands import add_geometry_commands
    from .ik.commands import add_ik_command
    from .scene.commands import add_scene_commands
    from .webview.commands import add_view_commands

    add_scene_commands(sub)
    add_bench_commands(sub)
    add_geometry_commands(sub)
    add_view_commands(sub)
    add_ik_command(sub)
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
        from ._limits import set_limit_from_text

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
        print(
            f"cspace-ompl: internal error: {type(exc).__name__}: {exc} "
            "(run with --debug for the traceback and report it)",
            file=sys.stderr,
        )
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
