"""The ``info`` and ``srdf`` subcommands: a URDF's joint table, and sampled SRDF pairs.

Both take the translation bounds a planar or floating joint, or a prismatic
joint without limits, needs (``load_robot``'s ``bounds=`` and ``workspace=``)
as ``--bounds JOINT=MIN,MAX[,...]`` and ``--workspace``. ``srdf`` holds planar
and floating joints (they do not change self-collision), so it needs bounds
only for an unlimited prismatic joint.
"""

from __future__ import annotations

import argparse
import json
import sys

from .._seeds import SEED_HELP, check_seed, rng_from_seed
from ..errors import CliError

__all__ = ["add_robot_commands", "run_info", "run_srdf"]


def add_robot_commands(sub) -> None:
    p = sub.add_parser("info", help="joint table, DoF and topology of a URDF")
    p.add_argument("urdf", help="the URDF file")
    _add_robot_args(p)
    _add_bounds_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run_info)

    p = sub.add_parser(
        "srdf", help="disabled self-collision pairs by sampling (MoveIt setup assistant)"
    )
    p.add_argument("urdf", help="the URDF file")
    p.add_argument(
        "--samples",
        type=int,
        default=10_000,
        help="random configurations (at most the max_pair_samples limit, 1,000,000)",
    )
    p.add_argument("--seed", type=int, default=0, help=f"random seed ({SEED_HELP})")
    p.add_argument("--out", metavar="FILE.srdf", help="write here instead of stdout")
    _add_package_args(p)
    _add_bounds_args(p)
    p.set_defaults(func=run_srdf)


def _add_bounds_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--bounds",
        action="append",
        default=[],
        metavar="JOINT=MIN,MAX[,...]",
        help="translation bounds of a joint: MIN,MAX (prismatic without limits), "
        "XMIN,XMAX,YMIN,YMAX (planar), XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX (floating); repeatable",
    )
    p.add_argument(
        "--workspace",
        metavar="XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX",
        help="bounds for every planar, floating or unlimited prismatic joint not in --bounds "
        "(write --workspace=-2,-2,0,2,2,2: a value starting with '-' needs the '=')",
    )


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


def _bound_form(kind: str) -> str:
    """What ``--bounds`` takes for a joint of type ``kind`` (a prismatic joint only when it
    has no limits). A function: the CLI imports the robot layer only when it runs."""
    from ..robot import JointType

    return {
        JointType.PRISMATIC: "MIN,MAX",
        JointType.PLANAR: "XMIN,XMAX,YMIN,YMAX",
        JointType.FLOATING: "XMIN,XMAX,YMIN,YMAX,ZMIN,ZMAX",
    }[kind]


#: written with "=": argparse would read "-2,-2,..." after a space as a flag
_WORKSPACE_FORM = "--workspace=XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX"


def _numbers(text: str, flag: str, hint: str) -> list[float]:
    import math

    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        raise CliError(f"{flag} {text!r} is not comma-separated numbers", hint=hint) from None
    if not all(math.isfinite(v) for v in vals):
        raise CliError(f"{flag} {text!r}: the numbers must be finite", hint=hint)
    return vals


def _bounded_joints(data, base: str | None) -> dict[str, str]:
    """``{joint: type}`` of the joints that take ``--bounds``, in tree order."""
    from ..robot import JointType

    kinds = {
        j.name: j.type
        for j in data.joints
        if j.type in JointType.BASE or (j.type == JointType.PRISMATIC and j.quirk == "no limit")
    }
    if base is not None:  # the virtual base, named as RobotModel names it
        name = "virtual_base" if any(j.name == "base" for j in data.joints) else "base"
        kinds = {name: {"se2": JointType.PLANAR, "se3": JointType.FLOATING}[base], **kinds}
    return kinds


def _bounds_hint(kinds: dict[str, str]) -> str:
    """The fix naming the flags: ``give --bounds base=XMIN,... or --workspace ...``."""
    flags = [f"--bounds {n}={_bound_form(t)}" for n, t in list(kinds.items())[:3]]
    return f"give {', '.join(flags)} or {_WORKSPACE_FORM}"


def _bounds_from_args(args, kinds: dict[str, str]) -> tuple[dict, list | None]:
    """``(bounds, workspace)`` for :class:`~cspace_ompl.robot.RobotModel` from the flags."""
    from ..robot import JointType

    workspace = None
    if args.workspace is not None:
        hint = "e.g. --workspace=-2,-2,0,2,2,2"
        w = _numbers(args.workspace, "--workspace", hint)
        if len(w) != 6 or any(lo > hi for lo, hi in zip(w[:3], w[3:])):
            raise CliError(
                f"--workspace {args.workspace!r} is not {_WORKSPACE_FORM[12:]}, each minimum "
                "at most its maximum",
                hint=hint,
            )
        workspace = [w[:3], w[3:]]
    bounds: dict = {}
    for item in args.bounds:
        name, _, text = item.rpartition("=")
        if name not in kinds:
            raise CliError(
                f"--bounds {item!r}: "
                + (f"no joint {name!r} takes bounds" if name else "not JOINT=MIN,MAX[,...]"),
                hint=_bounds_hint(kinds)
                if kinds
                else "only planar, floating and unlimited prismatic joints take bounds",
            )
        kind = kinds[name]
        hint = f"a {kind} joint takes --bounds {name}={_bound_form(kind)}"
        vals = _numbers(text, f"--bounds {name}=", hint)
        pairs = [list(p) for p in zip(vals[::2], vals[1::2])]
        if len(vals) != len(_bound_form(kind).split(",")) or any(lo > hi for lo, hi in pairs):
            raise CliError(f"--bounds {item!r}: wrong count or order of numbers", hint=hint)
        bounds[name] = pairs[0] if kind == JointType.PRISMATIC else pairs
    return bounds, workspace


def _model(args, base: str | None = None, hold_free: bool = False):
    """The URDF as a :class:`~cspace_ompl.robot.RobotModel`, with the command's bounds.

    ``hold_free``: planar and floating joints will be held at their default
    (as the self-collision sampling holds them), so those without bounds get
    a unit box: their bounds cannot change the answer.
    """
    from ..robot import JointType, RobotModel, parse_urdf

    data = parse_urdf(args.urdf, args.package_root, args.allow_absolute)
    bounds, workspace = _bounds_from_args(args, _bounded_joints(data, base))
    kw = {"base": base, "workspace": workspace, "package_roots": args.package_root}
    model = RobotModel(data, bounds=bounds, **kw)
    free = {
        n: [[-1.0, 1.0]] * (2 if model.joint_by_name[n].type == JointType.PLANAR else 3)
        for n in model.unbounded
        if model.joint_by_name[n].type in JointType.BASE
    }
    if hold_free and free:
        model = RobotModel(data, bounds={**bounds, **free}, **kw)
    return model


def _unbounded_kinds(model) -> dict[str, str]:
    return {n: model.joint_by_name[n].type for n in model.unbounded}


def run_info(args: argparse.Namespace) -> int:
    model = _model(args, base=args.base)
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
            f"note: {', '.join(model.unbounded)}: planning needs translation bounds (fix: "
            f"{_bounds_hint(_unbounded_kinds(model))} here, or workspace: or "
            "robot: {bounds: ...} in a scene file)"
        )
    return 0


def run_srdf(args: argparse.Namespace) -> int:
    """Write ``<disable_collisions>`` with MoveIt's reasons, found by sampling."""

    from ..collision._acm_tool import _check_samples, _ProgressBar, sample_collision_pairs
    from ..errors import InputError

    try:
        _check_samples(args.samples, "--samples")
    except InputError as exc:  # a usage error of this command: exit 2, before any work
        raise CliError(exc.message, hint=exc.hint) from None
    model = _model(args, hold_free=True)
    if model.unbounded:
        j = model.joint_by_name[model.unbounded[0]]
        raise CliError(
            f"{j.type} joint {j.name!r} has no limits: its travel must be bounded to be sampled",
            file=model.file,
            hint=_bounds_hint(_unbounded_kinds(model)),
        )
    bar = _ProgressBar(f"sampling {model.name}")
    stats = sample_collision_pairs(
        model, args.samples, rng_from_seed(check_seed(args.seed, "--seed", CliError)), progress=bar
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
