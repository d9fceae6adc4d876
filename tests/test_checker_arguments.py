"""One configuration means one: the checker's single-state methods refuse a batch
(Hardening III, red-team finding 6: ``is_valid(Q)`` and ``clearance(Q)`` with an
(N, d) batch answered for row 0 only, True while row 1 collides)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cspace_ompl.collision import Obstacle, RobotChecker, World
from cspace_ompl.errors import InputError
from cspace_ompl.robot import load_robot

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
FREE, HIT = [np.pi / 2, 0.0], [0.0, 0.0]  # link 2 clear of the post; through it


def _pose(x: float) -> np.ndarray:
    t = np.eye(4)
    t[0, 3] = x
    return t


@pytest.fixture(scope="module", params=["fast", "numpy", "fcl"])
def chk(request):
    model = load_robot(ROBOTS / "planar_2r.urdf")
    world = World([Obstacle("post", "cylinder", (0.2, 1.0), _pose(1.5))])
    return RobotChecker(model, world, mode=request.param)


def test_the_rows_differ(chk):
    assert chk.is_valid(FREE) and not chk.is_valid(HIT)
    np.testing.assert_array_equal(chk.is_valid_batch([FREE, HIT]), [True, False])
    assert chk.clearance(FREE) > 0 > chk.clearance(HIT)


@pytest.mark.parametrize("rows", [[FREE, HIT], [HIT, FREE], [FREE]])
def test_is_valid_refuses_a_batch_and_names_the_batch_method(chk, rows):
    with pytest.raises(InputError, match=r"is_valid\(\) takes one configuration") as info:
        chk.is_valid(np.array(rows))
    assert "is_valid_batch" in str(info.value)


@pytest.mark.parametrize("method", ["clearance", "explain", "collisions"])
def test_single_state_diagnostics_refuse_a_batch(chk, method):
    with pytest.raises(InputError, match=rf"{method}\(\) takes one configuration of shape \(2,\)"):
        getattr(chk, method)(np.array([FREE, HIT]))


@pytest.mark.parametrize(
    "method", ["check_motion", "check_motion_dense", "check_motion_exact", "motion_bound",
               "motion_states"],
)  # fmt: skip
def test_edge_methods_refuse_batches_of_endpoints(chk, method):
    with pytest.raises(InputError, match="edge endpoints have shapes"):
        getattr(chk, method)(np.array([FREE, FREE]), np.array([HIT, HIT]))
    with pytest.raises(InputError, match="edge endpoints have shapes"):
        getattr(chk, method)(np.array(FREE), np.array([HIT]))


@pytest.mark.parametrize("bad", ["abc", [[0.0, 1.0], [2.0]], [0.0], [0.0, 1.0, 2.0], None])
def test_malformed_configurations_are_input_errors(chk, bad):
    for method in (chk.is_valid, chk.clearance, chk.explain, chk.collisions):
        with pytest.raises(InputError, match=r"expected \(2,\)"):
            method(bad)
