"""The cached collision model and the ahead-of-time kernels: same arrays, same verdicts.

Nothing here relies on a cache being present: every test points
``CSPACE_OMPL_CACHE_DIR`` at its own temporary directory (or ``off``).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cspace_ompl.collision import RobotChecker
from cspace_ompl.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "tests/data/perf/bookshelf_small_1.yaml"
FAST_ARRAYS = ("so", "si", "starts", "pstart", "pk", "pv", "pverts", "ppar", "pc_", "F", "I", "B")


def _arrays(chk):
    return {name: np.array(getattr(chk._fast, name)) for name in FAST_ARRAYS}


def _same_model(a, b):
    for name in FAST_ARRAYS:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_model_cache_gives_the_computed_model_and_survives_corruption(tmp_path, monkeypatch):
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", "off")
    from cspace_ompl.collision import _shapes

    _shapes._MESH_CACHE.clear()
    ref_scene = load_scene(PROBLEM)
    ref = _arrays(ref_scene.checker)

    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", str(tmp_path))
    _shapes._MESH_CACHE.clear()
    cold = _arrays(load_scene(PROBLEM).checker)
    entries = sorted(p.parent.name for p in tmp_path.rglob("*.npz"))
    assert entries.count("mesh") >= 1 and entries.count("collision_model") == 1
    _shapes._MESH_CACHE.clear()
    warm_scene = load_scene(PROBLEM)
    warm = _arrays(warm_scene.checker)
    _same_model(ref, cold)
    _same_model(ref, warm)

    # a corrupt entry is refused by its checksum and rebuilt
    for p in tmp_path.rglob("*.npz"):
        data = bytearray(p.read_bytes())
        data[len(data) // 2] ^= 0xFF
        p.write_bytes(bytes(data))
    _shapes._MESH_CACHE.clear()
    _same_model(ref, _arrays(load_scene(PROBLEM).checker))

    # and the verdicts are the uncached checker's on random states and edges
    rng = np.random.default_rng(3)
    a, b = ref_scene.checker, warm_scene.checker
    Q = a.spec.sample(rng, 300)
    np.testing.assert_array_equal(a.is_valid_batch(Q), b.is_valid_batch(Q))
    starts = Q[a.is_valid_batch(Q)][:40]
    for q1, q2 in zip(starts, a.spec.sample(rng, len(starts))):
        assert a.check_motion(q1, q2) == b.check_motion(q1, q2)


def test_unwritable_cache_still_loads(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", str(blocker / "cache"))
    from cspace_ompl.collision import _shapes

    _shapes._MESH_CACHE.clear()
    chk = load_scene(PROBLEM).checker
    assert isinstance(chk, RobotChecker) and chk._fast is not None


@pytest.fixture(scope="module")
def aot_cache(tmp_path_factory):
    """A cache directory with the ahead-of-time kernels built (about 30 s)."""
    import os

    root = tmp_path_factory.mktemp("aot")
    old = os.environ.get("CSPACE_OMPL_CACHE_DIR")
    os.environ["CSPACE_OMPL_CACHE_DIR"] = str(root)
    try:
        from cspace_ompl.collision import _aot

        path = _aot.build()
        if path is None:
            pytest.skip("numba's ahead-of-time compiler is not usable here (no C compiler?)")
        yield root, _aot.load()
    finally:
        if old is None:
            os.environ.pop("CSPACE_OMPL_CACHE_DIR", None)
        else:
            os.environ["CSPACE_OMPL_CACHE_DIR"] = old


def test_aot_kernels_give_the_jit_verdicts(aot_cache, monkeypatch):
    from types import SimpleNamespace

    from cspace_ompl.collision import _provider

    _, mod = aot_cache
    assert mod is not None
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", "off")
    monkeypatch.setattr(_provider, "_CACHED", _provider._jit())
    jit = load_scene(PROBLEM).checker
    aot_ns = SimpleNamespace(name="aot", **{n: getattr(mod, n) for n in _provider.ENTRY_POINTS})
    monkeypatch.setattr(_provider, "_CACHED", aot_ns)
    aot = load_scene(PROBLEM).checker
    assert jit._fast.provider == "numba-jit" and aot._fast.provider == "aot"
    ref = RobotChecker(jit.model, jit.world, joints=jit.group, acm=list(jit.allowed), mode="numpy")
    rng = np.random.default_rng(8)
    Q = jit.spec.sample(rng, 400)
    v_jit = jit.is_valid_batch(Q)
    np.testing.assert_array_equal(v_jit, aot.is_valid_batch(Q))
    np.testing.assert_array_equal(v_jit, ref.is_valid_batch(Q))
    assert [jit.is_valid(q) for q in Q[:100]] == [aot.is_valid(q) for q in Q[:100]]
    starts = Q[v_jit][:60]
    for q1, q2 in zip(starts, jit.spec.sample(rng, len(starts))):
        q2 = q1 + (q2 - q1) * 0.5
        e = jit.check_motion(q1, q2)
        assert e == aot.check_motion(q1, q2)
        assert e == bool(ref.is_valid_batch(ref.motion_states(q1, q2)).all())
        assert jit.motion_bound(q1, q2) == aot.motion_bound(q1, q2)
    np.testing.assert_allclose(
        jit._fast.clearance_bound(Q[:20])[0], aot._fast.clearance_bound(Q[:20])[0]
    )


def test_warm_plan_process_imports_neither_trimesh_scipy_nor_numba(aot_cache):
    root, _ = aot_cache
    probe = (
        "import json, sys\n"
        "from cspace_ompl import plan\n"
        "from cspace_ompl.scene import load_scene\n"
        f"sc = load_scene({str(PROBLEM)!r})\n"
        "q = sc.queries[0]\n"
        "r = plan(sc.checker, q.start, q.goal, time=2.0, seed=1, goal_tolerance=q.tolerance)\n"
        "heavy = [m for m in ('trimesh', 'scipy', 'numba') if m in sys.modules]\n"
        "print(json.dumps({'solved': r.solved, 'heavy': heavy,"
        " 'provider': sc.checker._fast.provider}))\n"
    )
    env = {**__import__("os").environ, "CSPACE_OMPL_CACHE_DIR": str(root)}
    runs = [
        json.loads(
            subprocess.run(
                [sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True
            ).stdout
        )
        for _ in range(2)  # the first fills the model cache, the second finds it
    ]
    assert all(r["solved"] for r in runs)
    assert runs[1]["provider"] == "aot"
    assert runs[1]["heavy"] == []


@pytest.mark.slow
def test_a_cold_jit_compile_is_not_counted_in_the_query_time(tmp_path):
    """Red-team finding 5 (Hardening III): with the cache off (no ahead-of-time module)
    a 1 s query on a trivial 2R scene ended "time limit reached while checking the
    start" on every run -- the JIT compile ran inside the query's clock. The kernels are
    now compiled (or loaded from numba's own cache) when the checker is built; then the
    query solves in its second, and no kernel is compiled or loaded while it runs.
    numba's cache is the shared one (warm after the rest of the suite): with it, the
    old code still loaded the kernels inside the query (0.8 s of a 1 s query), which
    ``compiled_during_plan`` sees, since a dispatcher gains its signatures on that first
    call. A cold numba cache (an empty ``NUMBA_CACHE_DIR``: a 3-minute compile under
    load) is measured by hand, not in CI (README: Start-up)."""
    probe = (
        "import json, time\n"
        "from cspace_ompl import plan\n"
        "from cspace_ompl.collision import _kernels as K, _provider\n"
        "from cspace_ompl.scene import load_scene\n"
        "t = time.perf_counter()\n"
        f"sc = load_scene({str(ROOT / 'tests/data/scenes/2r_empty.yaml')!r})\n"
        "load_s = time.perf_counter() - t\n"
        "names = [n for n in dir(K) if hasattr(getattr(K, n), 'signatures')]\n"
        "sigs = lambda: {n: len(getattr(K, n).signatures) for n in names}\n"
        "before = sigs()\n"
        "q = sc.queries[0]\n"
        "r = plan(sc.checker, q.start, q.goal, time=1.0, seed=1)\n"
        "print(json.dumps({'solved': r.solved, 'status': r.status, 'load_s': load_s,\n"
        "    'total_s': r.total_time_s, 'provider': sc.checker._fast.provider,\n"
        "    'compiled_during_plan': {n: c for n, c in sigs().items() if c != before[n]},\n"
        "    'compiled_at_load': sorted(n for n, c in before.items() if c)}))\n"
    )
    env = {
        **__import__("os").environ,
        "CSPACE_OMPL_CACHE_DIR": "off",
    }
    env.pop("CSPACE_OMPL_AOT", None)
    run = subprocess.run(
        [sys.executable, "-c", probe], env=env, capture_output=True, text=True, timeout=1800
    )
    assert run.returncode == 0, run.stderr
    got = json.loads(run.stdout)
    assert got["provider"] == "numba-jit"
    assert got["solved"], got
    assert got["compiled_during_plan"] == {}, got
    assert {"check_state", "check_edge", "classify"} <= set(got["compiled_at_load"])
    assert got["total_s"] < 1.0 * 2 + 0.3  # the query's own time, not the compile's
