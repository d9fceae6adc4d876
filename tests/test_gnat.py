"""Proof that OMPL's nearest-neighbour structure (GNAT) sees the wrapped metric.

PRM's ``growRoadmap`` connects each new milestone to its k nearest *earlier*
milestones, found through the planner's nearest-neighbour structure. With an
all-valid checker every attempted edge is kept, so, walking the vertices in
index order, each vertex's edges to earlier vertices must be exactly its k
nearest earlier vertices -- under whatever metric the structure really uses.
"""

from __future__ import annotations

import numpy as np
import pytest

import cspace_ompl as co
from cspace_ompl._ompl import ob, og, seed_ompl
from cspace_ompl.spaces import OmplSpace

K = 10  # PRM's default number of neighbours


def grow_roadmap(metric: str, seconds: float = 0.15):
    """Vertices (N, 2) and undirected edge lists of a PRM roadmap on T²."""
    seed_ompl(99)
    spec = co.torus(2)
    osp = OmplSpace(spec, metric)
    ss = og.SimpleSetup(osp.space)
    ss.setStateValidityChecker(lambda s: True)
    si = ss.getSpaceInformation()
    prm = og.PRM(si)
    ss.setPlanner(prm)
    ss.setStartAndGoalStates(osp.state_from_config([0, 0]), osp.state_from_config([1, 1]), 1e-6)
    ss.setup()
    prm.growRoadmap(seconds)
    pd = ob.PlannerData(si)
    prm.getPlannerData(pd)
    verts = np.array(
        [osp.config_from_state(pd.getVertex(i).getState()) for i in range(pd.numVertices())]
    )
    edges = [pd.getEdges(i) for i in range(pd.numVertices())]
    return spec, verts, edges


def torus_l1(q, data, metric):
    """Brute-force L1 distance on T² (wrapped) or on [0, 2π)² (naive)."""
    if metric == "wrapped":
        d = np.abs(data - q)
        return np.minimum(d, 2 * np.pi - d).sum(axis=1)
    return np.abs(np.mod(data, 2 * np.pi) - np.mod(q, 2 * np.pi)).sum(axis=1)


def mismatches(verts, edges, judge_metric="wrapped"):
    """Vertices whose earlier-neighbour set differs from the brute-force k nearest."""
    bad, checked = 0, 0
    for i in range(1, len(verts)):
        earlier = {j for j in edges[i] if j < i}
        d = torus_l1(verts[i], verts[:i], judge_metric)
        expected = set(np.argsort(d, kind="stable")[: min(K, i)].tolist())
        checked += len(earlier)
        bad += earlier != expected
    return bad, checked


@pytest.fixture(scope="module")
def wrapped_roadmap():
    return grow_roadmap("wrapped")


def test_every_edge_is_a_wrapped_k_nearest_edge(wrapped_roadmap):
    _, verts, edges = wrapped_roadmap
    assert len(verts) > 300
    bad, checked = mismatches(verts, edges)
    assert checked > 2000
    assert bad == 0


def test_roadmap_has_edges_across_the_seam(wrapped_roadmap):
    _, verts, edges = wrapped_roadmap
    seam = sum(
        1
        for i, nbrs in enumerate(edges)
        for j in nbrs
        if j < i and np.any(np.abs(verts[i] - verts[j]) > np.pi)
    )
    assert seam > 50  # edges whose shorter arc crosses θ = ±π


def test_naive_twin_fails_the_same_check():
    _, verts, edges = grow_roadmap("naive")
    bad_naive, _ = mismatches(verts, edges, "naive")
    bad_wrapped, _ = mismatches(verts, edges, "wrapped")
    assert bad_naive == 0  # consistent with its own metric, angles as reals...
    assert bad_wrapped > 0.05 * len(verts)  # ...and wrong under the true one
