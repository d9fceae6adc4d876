"""Which link pairs can collide? The sampling analysis of MoveIt's setup assistant.

Every link pair with geometry gets a verdict, with MoveIt's reasons:

* ``"Adjacent"`` -- rigidly connected or adjacent in the tree
  (:func:`~cspace_ompl.robot.adjacent_link_pairs`); never checked;
* ``"Always"`` -- in contact in every random sample (overlapping geometry of
  links that move together): checking it would make every state invalid;
* ``"Default"`` -- in contact at the zero pose or at the mid-range pose
  (MoveIt's default pose is the zero pose; the mid-range pose is where this
  library starts robots out of the box);
* ``"Never"`` -- no contact in any sample: safe to disable, with the usual
  caveat of sampling (a pair that collides in a tiny region may be missed;
  more samples lower that risk).

:func:`auto_disabled_pairs` is what ``self_collision: auto`` uses: the
Adjacent, Always and Default pairs, computed once per model and kept in the
on-disk model cache. "Never" pairs stay checked there, because a sampled
"never" can be wrong and every returned path must be valid; ``cspace-ompl
srdf`` writes them too, for users who want MoveIt's exact behaviour.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .._checks import check_bool, check_instance, check_int, check_real, check_rng
from ..errors import InputError
from ..robot._model import RobotModel
from ._checker import RobotChecker
from ._shapes import fcl_transform

__all__ = [
    "AUTO_SAMPLES",
    "PairStatistics",
    "auto_disabled_pairs",
    "sample_collision_pairs",
]

#: Random samples behind ``self_collision: auto`` ("Always" needs contact in all).
AUTO_SAMPLES = 300
#: The SRDF ``reason`` strings, in the order they are decided.
REASONS = ("Adjacent", "Default", "Always", "Never")


@dataclass
class PairStatistics:
    """Per link pair: how often it collided in ``samples`` random configurations.

    Attributes
    ----------
    samples : int
    counts : dict
        ``(link_a, link_b) → collisions`` for every pair that is checked.
    default : set
        Pairs in contact at the zero or mid-range pose.
    adjacent : set
        Rigidly connected or adjacent pairs (never checked, not counted).
    """

    samples: int
    counts: dict[tuple[str, str], int]
    default: set[tuple[str, str]]
    adjacent: set[tuple[str, str]] = field(default_factory=set)

    def verdicts(self, reasons=REASONS) -> list[tuple[str, str, str]]:
        """``(link1, link2, reason)`` for every pair that may be disabled, among ``reasons``."""
        out = [(*p, "Adjacent") for p in sorted(self.adjacent)] if "Adjacent" in reasons else []
        for pair, c in sorted(self.counts.items()):
            if pair in self.default:
                reason = "Default"
            elif c == self.samples:
                reason = "Always"
            elif c == 0:
                reason = "Never"
            else:
                continue
            if reason in reasons:
                out.append((*pair, reason))
        return out

    def srdf(self, robot: str | None = None) -> str:
        """The verdicts as SRDF ``<disable_collisions>`` elements (a whole file with ``robot``)."""
        lines = [
            f'<disable_collisions link1="{a}" link2="{b}" reason="{r}"/>'
            for a, b, r in self.verdicts()
        ]
        if robot is None:
            return "\n".join(lines)
        body = "\n".join("  " + x for x in lines)
        return (
            f'<?xml version="1.0"?>\n<!-- written by cspace-ompl srdf from {self.samples} '
            f'random samples -->\n<robot name="{robot}">\n{body}\n</robot>\n'
        )


def _mid_config(model: RobotModel) -> np.ndarray:
    """The mid-range pose: bounded joints at their middle, the others as in the zero pose."""
    q = model.default_config()
    for comp, sl in zip(model.spec.components, model.spec.slices):
        if comp.n_coords == 1 and not comp.wrapped_mask[0]:  # a bounded joint
            lo, hi = comp.coordinate_bounds()
            q[sl] = 0.5 * (lo + hi)
    return q


def sample_collision_pairs(
    model: RobotModel,
    samples: int = 10000,
    rng: np.random.Generator | None = None,
    *,
    padding: float = 0.0,
    progress: Callable[[int, int], None] | None = None,
) -> PairStatistics:
    """Count self-collisions of every non-adjacent link pair over random configurations.

    Parameters
    ----------
    model : RobotModel
        Planar and floating joints are held at their default (they do not
        change self-collision).
    samples : int
    rng : numpy.random.Generator, optional
    padding : float
        The robot padding the pairs will be checked with.
    progress : callable, optional
        Called as ``progress(done, samples)`` after each batch.
    """
    import fcl

    from ..robot._adjacency import adjacent_link_pairs

    check_instance(model, RobotModel, "model")
    samples = check_int(samples, "samples", lo=1)
    rng = check_rng(rng) if rng is not None else np.random.default_rng(0)
    padding = check_real(padding, "padding", lo=0.0)
    if progress is not None and not callable(progress):
        raise InputError(f"progress {progress!r} is not callable", hint="pass a function or None")
    joints = [
        n for n in model.dof_joints if model.joint_by_name[n].type not in ("planar", "floating")
    ]
    chk = RobotChecker(model, joints=joints or None, padding=padding, mode="numpy")
    counts = {tuple(p): 0 for p in chk.self_pairs}
    link_of = [chk.kin.link_names[i] for i in chk.shape_link]
    req = fcl.CollisionRequest()

    pair_shapes = chk._pair_shapes.tolist()
    objects = chk.objects

    def colliding_pairs(poses, pmask) -> set[tuple[str, str]]:
        hit: set[tuple[str, str]] = set()
        placed: set[int] = set()
        for k in np.flatnonzero(pmask).tolist():
            a, b = pair_shapes[k]
            pair = (link_of[a], link_of[b])
            if pair in hit:
                continue
            for g in (a, b):
                if g not in placed:  # each shape is placed once per sample
                    objects[g].setTransform(fcl_transform(poses[g]))
                    placed.add(g)
            if fcl.collide(objects[a], objects[b], req, fcl.CollisionResult()):
                hit.add(pair)
        return hit

    done = 0
    while done < samples and counts:
        n = min(256, samples - done)
        Q = chk.spec.sample(rng, n)
        poses = chk.shape_poses(Q)
        _, pmask = chk._candidates(poses)
        if pmask is not None:
            for k in range(n):
                for pair in colliding_pairs(poses[k], pmask[k]):
                    counts[pair] += 1
        done += n
        if progress is not None:
            progress(done, samples)
    default: set[tuple[str, str]] = set()
    if counts:
        for q_full in (model.default_config(), _mid_config(model)):
            poses0 = chk.shape_poses(chk.group.group_from_full(q_full[None]))
            _, pmask0 = chk._candidates(poses0)
            if pmask0 is not None:
                default |= colliding_pairs(poses0[0], pmask0[0])
    geom_links = {chk.kin.link_names[i] for i in chk.shape_link}
    adjacent = {tuple(sorted(p)) for p in adjacent_link_pairs(model, geom_links) if len(p) == 2}
    return PairStatistics(samples, counts, default, adjacent)


def _model_files(model: RobotModel) -> list[str]:
    files = [model.file]
    for link in model.links.values():
        files.extend(g.filename for g in link.collisions if g.filename)
    return files


def auto_disabled_pairs(
    model: RobotModel,
    *,
    samples: int = AUTO_SAMPLES,
    seed: int = 0,
    padding: float = 0.0,
    progress: bool = False,
) -> list[tuple[str, str, str]]:
    """The pairs ``self_collision: auto`` disables: Adjacent, Always and Default.

    Computed once per model and kept in the on-disk model cache
    (:mod:`cspace_ompl._diskcache`), keyed by the URDF's and meshes' bytes,
    the sample count, the seed, the padding and the library version. The
    held (zero-width) joints and quirks are part of the URDF, so they are
    covered by its bytes.

    Returns
    -------
    list of (str, str, str)
        ``(link1, link2, reason)``.
    """
    from .. import _diskcache

    check_instance(model, RobotModel, "model")
    samples = check_int(samples, "samples", lo=1)
    seed = check_int(seed, "seed", lo=0)
    padding = check_real(padding, "padding", lo=0.0)
    progress = check_bool(progress, "progress")
    key = _diskcache.content_key(
        "self_pairs",
        _model_files(model),
        samples=int(samples),
        seed=int(seed),
        padding=float(padding),
        joints=tuple(model.dof_joints),
    )
    hit = _diskcache.load_arrays("self_pairs", key)
    if hit is not None and hit.get("pairs") is not None and hit["pairs"].ndim == 2:
        return [tuple(str(x) for x in row) for row in hit["pairs"].tolist()]
    bar = _ProgressBar(f"self-collision pairs of {model.name}") if progress else None
    stats = sample_collision_pairs(
        model, samples, np.random.default_rng(seed), padding=padding, progress=bar
    )
    if bar is not None:
        bar.close()
    out = stats.verdicts(("Adjacent", "Default", "Always"))
    arr = np.array(out, dtype=str).reshape(-1, 3)
    _diskcache.save_arrays("self_pairs", key, {"pairs": arr})
    return out


class _ProgressBar:
    """A one-line progress bar on stderr (only when stderr is a terminal)."""

    def __init__(self, label: str) -> None:
        self.label = label
        self.tty = sys.stderr.isatty()

    def __call__(self, done: int, total: int) -> None:
        if not self.tty:
            return
        width = 30
        k = int(width * done / max(total, 1))
        sys.stderr.write(f"\r{self.label}: [{'#' * k}{'.' * (width - k)}] {done}/{total}")
        sys.stderr.flush()

    def close(self) -> None:
        if self.tty:
            sys.stderr.write("\n")
            sys.stderr.flush()
