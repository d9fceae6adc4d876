"""The ``info`` and ``srdf`` subcommands: a URDF's joint table, and sampled SRDF pairs."""

from __future__ import annotations

import argparse
import json
import sys

from ..errors import CliError

__all__ = ["add_robot_commands", "run_info", "run_srdf"]


def add_robot_commands(sub) -> None:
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
    from ..robot import load_robot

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

    from ..collision._acm_tool import _ProgressBar, sample_collision_pairs
    from ..robot import load_robot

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
