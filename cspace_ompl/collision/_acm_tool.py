"""Which link pairs can collide? The sampling analysis of MoveIt's setup assistant.

Random configurations of the whole robot are checked for self-collision, pair
by pair, and each pair that is not adjacent gets a verdict:

* ``"Never"`` -- no contact in any sample: safe to disable (with the usual
  caveat of sampling: a pair that collides in a tiny region may be missed;
  more samples lower that risk);
* ``"Always"`` -- in contact in every sample (overlapping geometry of links
  that move together): checking it would make every state invalid;
* ``"Default"`` -- in contact at the default configuration.

The result can be written as SRDF ``<disable_collisions>`` lines.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..robot._model import RobotModel
from ._checker import RobotChecker
from ._shapes import fcl_transform

__all__ = ["PairStatistics", "sample_collision_pairs"]


@dataclass
class PairStatistics:
    """Per link pair: how often it collided in ``samples`` random configurations."""

    samples: int
    counts: dict[tuple[str, str], int]
    default: set[tuple[str, str]]

    def verdicts(self) -> list[tuple[str, str, str]]:
        """``(link1, link2, reason)`` for every pair that may be disabled."""
        out = []
        for pair, c in sorted(self.counts.items()):
            if c == 0:
                out.append((*pair, "Never"))
            elif c == self.samples:
                out.append((*pair, "Always"))
            elif pair in self.default:
                out.append((*pair, "Default"))
        return out

    def srdf(self) -> str:
        """The verdicts as SRDF ``<disable_collisions>`` elements."""
        return "\n".join(
            f'<disable_collisions link1="{a}" link2="{b}" reason="{r}"/>'
            for a, b, r in self.verdicts()
        )


def sample_collision_pairs(
    model: RobotModel, samples: int = 10000, rng: np.random.Generator | None = None
) -> PairStatistics:
    """Count self-collisions of every non-adjacent link pair over random configurations.

    Parameters
    ----------
    model : RobotModel
        Planar and floating joints need bounds (they do not change self-collision,
        but the sampler needs a box).
    samples : int
    rng : numpy.random.Generator, optional
    """
    import fcl

    rng = rng if rng is not None else np.random.default_rng(0)
    chk = RobotChecker(model)
    counts = {tuple(p): 0 for p in chk.self_pairs}
    link_of = [chk.kin.link_names[i] for i in chk.shape_link]
    req = fcl.CollisionRequest()

    def colliding_pairs(poses, pmask) -> set[tuple[str, str]]:
        hit = set()
        for k in np.nonzero(pmask)[0].tolist():
            a, b = chk._pair_shapes[k]
            pair = (link_of[a], link_of[b])
            if pair in hit:
                continue
            chk.objects[a].setTransform(fcl_transform(poses[a]))
            chk.objects[b].setTransform(fcl_transform(poses[b]))
            if fcl.collide(chk.objects[a], chk.objects[b], req, fcl.CollisionResult()):
                hit.add(pair)
        return hit

    done = 0
    while done < samples:
        n = min(256, samples - done)
        Q = chk.spec.sample(rng, n)
        poses = chk.shape_poses(Q)
        _, pmask = chk._candidates(poses)
        if pmask is not None:
            for k in range(n):
                for pair in colliding_pairs(poses[k], pmask[k]):
                    counts[pair] += 1
        done += n
    q0 = model.default_config()[None]
    poses0 = chk.shape_poses(chk.group.group_from_full(q0))
    _, pmask0 = chk._candidates(poses0)
    default = colliding_pairs(poses0[0], pmask0[0]) if pmask0 is not None else set()
    return PairStatistics(samples, counts, default)
