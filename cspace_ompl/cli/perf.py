"""The ``perf`` subcommand: the fast path against the naive OMPL + FCL baseline."""

from __future__ import annotations

import argparse

__all__ = ["add_perf_command", "run_perf"]


def add_perf_command(sub) -> None:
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
    p.add_argument(
        "--no-parallel",
        action="store_true",
        help="skip the portfolio, warm-pool and plan_many figures",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run_perf)


def _skip_cartesian(scenes) -> None:
    """One line per scene with ``cartesian:`` queries (perf times planning queries only);
    a scene with no planning query is refused before any work."""
    import sys

    from ..errors import CliError
    from ..scene._fields import read_yaml
    from ..scene._run import cartesian_skip_note

    for path in scenes or ():
        data = read_yaml(path)
        if not isinstance(data, dict) or "cartesian" not in data:
            continue
        items = data["cartesian"] if isinstance(data["cartesian"], list) else []
        names = [str(c.get("name", f"c{i}")) if isinstance(c, dict) else f"c{i}"
                 for i, c in enumerate(items)]  # fmt: skip
        print(cartesian_skip_note(path, names, "perf"), file=sys.stderr)
        if not data.get("queries"):
            raise CliError(
                "the scene has no planning queries (only cartesian ones)",
                file=path,
                hint="perf times planning queries: give a scene with queries:",
            )


def run_perf(args: argparse.Namespace) -> int:
    from ..bench.perf import dumps, format_report, run_perf

    _skip_cartesian(args.scenes)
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
    kw["measure_parallel"] = not args.no_parallel
    result = run_perf(scenes=args.scenes or None, plan_time=args.time, **kw)
    print(dumps(result) if args.json else format_report(result))
    return 0
