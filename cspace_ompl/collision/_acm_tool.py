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

from .._checks import check_bool, check_instance, check_real, check_rng
from .._seeds import check_seed, rng_from_seed
from ..errors import InputError
from ..robot import JointType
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


#: Bytes the dense sphere prefilter may hold per batch, (n, P, 3) float64 three times over.
_DENSE_BYTES = 64 * 2**20
#: Above this many candidate pairs P, a k-d tree per sample finds the touching spheres:
#: O(G log G + hits) for G shapes, instead of the dense O(P) = O(G²) per sample.
_SPARSE_PAIRS = 20_000
#: Configurations per forward-kinematics batch, and the bytes its poses may take.
_BATCH = 256
_POSE_BYTES = 64 * 2**20


def _check_samples(samples, what: str = "samples") -> int:
    """``samples`` as an int in [1, ``max_pair_samples``], or an :class:`InputError`.

    ``what`` names the argument in the message (the CLI's ``--samples``).
    """
    from .._limits import get_int_limit, limit_hint
    from ..errors import InputError

    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)):
        raise InputError(f"{what} {samples!r} is not an integer", hint="give a count, e.g. 10000")
    cap = get_int_limit("max_pair_samples")
    if samples < 1:
        raise InputError(f"{what} {samples} must be at least 1", hint="e.g. 10000")
    if samples > cap:
        raise InputError(
            f"{what} {samples:,} is over the {cap:,} limit (max_pair_samples)",
            hint="MoveIt's setup assistant samples 10,000 by default; "
            + limit_hint("max_pair_samples"),
        )
    return int(samples)


class _PairPrefilter:
    """Which self pairs' bounding spheres touch, per sample, in bounded memory.

    A pair ``(a, b)`` of shapes with sphere centres ``c`` and radii ``r`` is a
    candidate when ``|c_a - c_b| <= (r_a + r_b)(1 + 1e-9) + 1e-12``, the
    checker's own prefilter test; both paths below compute exactly that set.

    * dense (P <= ``_SPARSE_PAIRS``): every pair at once, for as many samples
      as ``_DENSE_BYTES`` allows (a 1,000-link chain's 499,500 pairs took a
      (499500, 256, 3) array before: 3 GB);
    * sparse: a k-d tree over the G centres returns the pairs closer than
      ``2 max r`` (``scipy.spatial.cKDTree.query_pairs``); the exact test then
      keeps the candidates among the self pairs (a sorted key lookup).
    """

    def __init__(self, chk: RobotChecker) -> None:
        self.center = chk._center
        self.radius = chk._radius
        self.pairs = chk._pair_shapes
        self.G = len(self.radius)
        P = len(self.pairs)
        self.sparse = P > _SPARSE_PAIRS
        self.chunk = max(1, min(_BATCH, _DENSE_BYTES // max(1, P * 3 * 8 * 3)))
        if self.sparse:
            lo = np.minimum(self.pairs[:, 0], self.pairs[:, 1]).astype(np.int64)
            hi = np.maximum(self.pairs[:, 0], self.pairs[:, 1]).astype(np.int64)
            keys = lo * self.G + hi
            self.order = np.argsort(keys, kind="stable")
            self.keys = keys[self.order]
            self.reach = 2.0 * float(self.radius.max()) * (1 + 1e-9) + 1e-12

    def centers(self, poses: np.ndarray) -> np.ndarray:
        """Sphere centres (n, G, 3) of shape poses (n, G, 4, 4)."""
        return (poses[..., :3, :3] @ self.center[:, :, None])[..., 0] + poses[..., :3, 3]

    def candidates(self, poses: np.ndarray) -> list[np.ndarray]:
        """Per sample of ``poses`` (n, G, 4, 4), the indices of the candidate pairs."""
        c = self.centers(poses)
        if not self.sparse:
            a, b = self.pairs[:, 0], self.pairs[:, 1]
            bound = (self.radius[a] + self.radius[b]) * (1 + 1e-9) + 1e-12
            out = []
            for s in range(0, len(c), self.chunk):
                d = np.linalg.norm(c[s : s + self.chunk, a] - c[s : s + self.chunk, b], axis=-1)
                out.extend(np.flatnonzero(row) for row in d <= bound)
            return out
        from scipy.spatial import cKDTree

        out = []
        for ck in c:
            near = cKDTree(ck).query_pairs(self.reach, output_type="ndarray")
            if not len(near):
                out.append(np.empty(0, dtype=np.int64))
                continue
            i, j = near[:, 0], near[:, 1]
            d = np.linalg.norm(ck[i] - ck[j], axis=-1)
            keep = d <= (self.radius[i] + self.radius[j]) * (1 + 1e-9) + 1e-12
            keys = np.minimum(i, j)[keep].astype(np.int64) * self.G + np.maximum(i, j)[keep]
            pos = np.minimum(np.searchsorted(self.keys, keys), len(self.keys) - 1)
            out.append(np.sort(self.order[pos[self.keys[pos] == keys]]))
        return out


def sample_collision_pairs(
    model: RobotModel,
    samples: int = 10000,
    rng: np.random.Generator | None = None,
    *,
    padding: float = 0.0,
    progress: Callable[[int, int], None] | None = None,
) -> PairStatistics:
    """Count self-collisions of every non-adjacent link pair over random configurations.

    Memory is bounded whatever the robot (see :class:`_PairPrefilter`); the
    time is about ``samples`` times one forward kinematics pass, one sphere
    prefilter (O(G log G) for robots of many shapes) and the FCL calls on
    the candidates.

    Parameters
    ----------
    model : RobotModel
        Planar and floating joints are held at their default (they do not
        change self-collision).
    samples : int
        At most the ``max_pair_samples`` limit (1,000,000 by default).
    rng : numpy.random.Generator, optional
    padding : float
        The robot padding the pairs will be checked with.
    progress : callable, optional
        Called as ``progress(done, samples)`` after each batch.

    Raises
    ------
    InputError
        ``samples`` not an integer in [1, ``max_pair_samples``].
    """
    import fcl

    from ..robot._adjacency import adjacent_link_pairs

    check_instance(model, RobotModel, "model")
    samples = _check_samples(samples)
    rng = check_rng(rng) if rng is not None else np.random.default_rng(0)
    padding = check_real(padding, "padding", lo=0.0)
    if progress is not None and not callable(progress):
        raise InputError(f"progress {progress!r} is not callable", hint="pass a function or None")
    joints = [n for n in model.dof_joints if model.joint_by_name[n].type not in JointType.BASE]
    chk = RobotChecker(model, joints=joints or None, padding=padding, mode="numpy")
    counts = {tuple(p): 0 for p in chk.self_pairs}
    link_of = [chk.kin.link_names[i] for i in chk.shape_link]
    req = fcl.CollisionRequest()
    prefilter = _PairPrefilter(chk)

    pair_shapes = chk._pair_shapes.tolist()
    objects = chk.objects

    def colliding_pairs(poses, ks) -> set[tuple[str, str]]:
        hit: set[tuple[str, str]] = set()
        placed: set[int] = set()
        for k in ks.tolist():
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

    # the (n, G, 4, 4) shape poses of a batch (and the link poses behind them) stay small
    batch = max(1, min(_BATCH, _POSE_BYTES // (len(objects) * 16 * 8 * 2 + 1)))
    done = 0
    while done < samples and counts:
        n = min(batch, samples - done)
        poses = chk.shape_poses(chk.spec.sample(rng, n))
        for k, ks in enumerate(prefilter.candidates(poses)):
            for pair in colliding_pairs(poses[k], ks):
                counts[pair] += 1
        done += n
        if progress is not None:
            progress(done, samples)
    default: set[tuple[str, str]] = set()
    if counts:
        for q_full in (model.default_config(), _mid_config(model)):
            poses0 = chk.shape_poses(chk.group.group_from_full(q_full[None]))
            default |= colliding_pairs(poses0[0], prefilter.candidates(poses0)[0])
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
    samples = _check_samples(samples)
    if seed is None:  # the pairs are cached by seed: a fresh one would never hit
        raise InputError("seed None is not allowed here", hint="give an integer seed, e.g. 0")
    seed = check_seed(seed)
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
    hit = _diskcache.load_arrays("self_pairs", key, {"pairs": ("U", (None, 3))})
    if hit is not None and set(hit["pairs"][:, :2].ravel().tolist()) <= set(model.links):
        return [tuple(str(x) for x in row) for row in hit["pairs"].tolist()]
    bar = _ProgressBar(f"self-collision pairs of {model.name}") if progress else None
    stats = sample_collision_pairs(
        model, samples, rng_from_seed(seed), padding=padding, progress=bar
    )
    if bar is not None:
        bar.close()
    out = stats.verdicts(("Adjacent", "Default", "Always"))
    arr = np.array(out, dtype=str).reshape(-1, 3)
    _diskcache.save_arrays("self_pairs", key, {"pairs": arr})
    return out


class _ProgressBar:
    """Progress of a long sampling run on stderr.

    On a terminal: one bar redrawn in place. Elsewhere (a log, a pipe, CI): one
    line every ``every_s`` seconds, with the count, the share, the time spent
    and an estimate of the time left, so a long run is never silent; a run
    shorter than ``every_s`` prints nothing.
    """

    def __init__(self, label: str, every_s: float | None = None, stream=None) -> None:
        import time

        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.tty = self.stream.isatty()
        self.every_s = _PROGRESS_EVERY_S if every_s is None else every_s
        self._clock = time.monotonic
        self.t0 = self._clock()
        self.last = self.t0

    def __call__(self, done: int, total: int) -> None:
        if self.tty:
            width = 30
            k = int(width * done / max(total, 1))
            self.stream.write(f"\r{self.label}: [{'#' * k}{'.' * (width - k)}] {done}/{total}")
            self.stream.flush()
            return
        now = self._clock()
        if now - self.last < self.every_s or done >= total:
            return
        self.last = now
        spent = now - self.t0
        left = spent * (total - done) / max(done, 1)
        self.stream.write(
            f"{self.label}: {done:,}/{total:,} samples ({100 * done / max(total, 1):.0f}%), "
            f"{_duration(spent)} so far, about {_duration(left)} left\n"
        )
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


#: Seconds between progress lines when stderr is not a terminal.
_PROGRESS_EVERY_S = 5.0


def _duration(s: float) -> str:
    """``42 s``, ``3 min``, ``2.5 h``."""
    if s < 100:
        return f"{s:.0f} s"
    if s < 6000:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"
