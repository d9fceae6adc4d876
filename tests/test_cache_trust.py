"""What the model cache and the ahead-of-time kernels accept (Hardening III, red-team
findings 3, 4, 16 and 17).

Every file is generated in a temporary directory and the cache is pointed there with
``CSPACE_OMPL_CACHE_DIR``. Cases that hung or blew up the memory before are run in a
subprocess with a timeout, and their peak memory is read from ``/proc``.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cspace_ompl import _diskcache as dc
from cspace_ompl.collision import RobotChecker, _shapes
from cspace_ompl.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
PERF = ROOT / "tests/data/perf/bookshelf_small_1.yaml"
FAST_ARRAYS = ("so", "si", "starts", "pstart", "pk", "pv", "pverts", "ppar", "pc_", "F", "I", "B")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    root = tmp_path / "cache"
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", str(root))
    monkeypatch.delenv("CSPACE_OMPL_AOT", raising=False)
    _shapes._MESH_CACHE.clear()
    yield root
    _shapes._MESH_CACHE.clear()


def _env(root: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "CSPACE_OMPL_AOT"}
    env.update(CSPACE_OMPL_CACHE_DIR=str(root), CI="1")  # CI: no background AOT build
    return env


def _entries(root: Path) -> set[Path]:
    return set(root.rglob("*.npz"))


# -- finding 3: an entry copied from another robot's key ---------------------------------
_ARM = """<robot name="{name}"><link name="base"/>
<joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
</joint>
<link name="l1"><collision><origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
<geometry><cylinder radius="{r}" length="1"/></geometry></collision></link>
<joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/>
<axis xyz="0 0 1"/></joint>
<link name="l2"><collision><origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
<geometry><cylinder radius="{r}" length="1"/></geometry></collision></link>
</robot>"""

_SCENE = """name: {name}
robot: {{urdf: {name}.urdf}}
obstacles:
  - {{name: crate, type: box, size: [0.2, 0.2, 0.2], pose: {{xyz: [0.5, 0.3, 0.0]}}}}
queries:
  - {{name: q, start: [0.0, 0.0], goal: [0.0, 1.0]}}
"""


def _two_arms(folder: Path) -> dict[str, Path]:
    """Two 2R arms alike but for their links' radius: 0.05 m (clear of the crate at
    q = 0, 0.2 m from link 1's axis) and 0.3 m (through it)."""
    out = {}
    for name, r in (("thin", 0.05), ("thick", 0.3)):
        (folder / f"{name}.urdf").write_text(_ARM.format(name=name, r=r))
        (folder / f"{name}.yaml").write_text(_SCENE.format(name=name))
        out[name] = folder / f"{name}.yaml"
    return out


def test_an_entry_copied_under_another_robots_key_is_rebuilt(cache, tmp_path):
    scenes = _two_arms(tmp_path)
    zero = np.zeros(2)
    assert load_scene(scenes["thin"]).checker.is_valid(zero)
    thin_entries = {p.parent.name: p for p in _entries(cache)}
    thick = load_scene(scenes["thick"]).checker
    assert not thick.is_valid(zero)
    thick_entries = _entries(cache) - set(thin_entries.values())
    copied = {}
    for p in thick_entries:  # the thin arm's entry of each kind, under the thick arm's key
        src = thin_entries[p.parent.name]
        shutil.copyfile(src, p)
        copied[p] = src.read_bytes()
    assert "collision_model" in {p.parent.name for p in copied}
    _shapes._MESH_CACHE.clear()
    again = load_scene(scenes["thick"]).checker
    # the thin arm's covers would call q = 0 free; the entry is refused and rebuilt
    assert not again.is_valid(zero)
    assert again.explain(zero) == "link 'l1' hits obstacle 'crate'"
    Q = again.spec.sample(np.random.default_rng(4), 400)
    ref = RobotChecker(again.model, again.world, mode="fcl")
    np.testing.assert_array_equal(again.is_valid_batch(Q), ref.is_valid_batch(Q))
    for p, data in copied.items():
        assert p.read_bytes() != data, f"{p.parent.name} entry was not rebuilt"
    # and `validate` finds the collision on a path through q = 0
    path = tmp_path / "path.json"
    path.write_text(json.dumps([[0.0, 0.0], [0.0, 0.1]]))
    for p in thick_entries:  # copy them again, for a fresh process
        p.write_bytes(copied[p])
    run = subprocess.run(
        [sys.executable, "-m", "cspace_ompl.cli", "validate", str(scenes["thick"]), "--path",
         str(path)],
        capture_output=True, text=True, env=_env(cache), timeout=600,
    )  # fmt: skip
    assert run.returncode == 1, run.stdout + run.stderr
    assert "waypoint 0: link 'l1' hits obstacle 'crate'" in run.stdout


def test_the_stamp_binds_kind_key_and_cache_key(cache):
    key_a, key_b = "a" * 64, "b" * 64
    arrays = {"x": np.arange(4.0)}
    assert dc.save_arrays("k", key_a, arrays)
    src = cache / "k" / f"{key_a[:40]}.npz"
    shutil.copyfile(src, cache / "k" / f"{key_b[:40]}.npz")  # same arrays, another key
    assert dc.load_arrays("k", key_b) is None
    (cache / "other").mkdir()
    shutil.copyfile(src, cache / "other" / f"{key_a[:40]}.npz")  # another kind
    assert dc.load_arrays("other", key_a) is None
    # a plain SHA-256 of the arrays, as format 1 stored, is no stamp
    with np.load(src) as z:
        data = {n: z[n] for n in z.files if n != "__checksum__"}
    h = hashlib.sha256()
    for n in sorted(data):
        h.update(n.encode() + str(data[n].dtype).encode() + str(data[n].shape).encode())
        h.update(data[n].tobytes())
    np.savez(src, **data, __checksum__=np.array(h.hexdigest()))
    assert dc.load_arrays("k", key_a) is None
    # a new cache key (the old one replaced) turns every entry into a miss
    assert dc.save_arrays("k", key_a, arrays)
    assert dc.load_arrays("k", key_a) is not None
    (cache / "cache.key").unlink()
    assert dc.load_arrays("k", key_a) is None
    # a key file others can read is not trusted, and is replaced on the next write
    assert dc.save_arrays("k", key_a, arrays)
    os.chmod(cache / "cache.key", 0o644)
    assert dc.secret_key() is None and dc.load_arrays("k", key_a) is None
    assert dc.save_arrays("k", key_a, arrays)
    assert (cache / "cache.key").stat().st_mode & 0o777 == 0o600
    np.testing.assert_array_equal(dc.load_arrays("k", key_a)["x"], arrays["x"])


@pytest.fixture(scope="module")
def perf_entries(tmp_path_factory):
    """The bookshelf scene (meshes, pair tables, ``self_collision: auto``) loaded into a
    fresh cache: ``(root, {kind: [(key, arrays)]}, reference fast-path arrays)``."""
    root = tmp_path_factory.mktemp("perf_cache")
    mp = pytest.MonkeyPatch()
    mp.setenv("CSPACE_OMPL_CACHE_DIR", str(root))
    saved: dict[str, list] = {}
    real_save = dc.save_arrays

    def record(kind, key, arrays):
        saved.setdefault(kind, []).append((key, {k: np.array(v) for k, v in arrays.items()}))
        return real_save(kind, key, arrays)

    from cspace_ompl.collision import _modelcache

    mp.setattr(dc, "save_arrays", record)
    mp.setattr(_modelcache, "save_arrays", record)
    _shapes._MESH_CACHE.clear()
    chk = load_scene(PERF, self_collision="auto").checker
    mp.undo()
    ref = {n: np.array(getattr(chk._fast, n)) for n in FAST_ARRAYS}
    _shapes._MESH_CACHE.clear()
    return root, saved, ref, sorted(chk.self_pairs)


def _drop_axis(a):
    return a[:, :-1]


FORGERIES = {
    # kind: (array, how) -- each keeps a valid stamp (written by save_arrays itself)
    "collision_model inner (k, 3)": ("collision_model", "inner", _drop_axis),
    "collision_model outer_n 0-d": ("collision_model", "outer_n", lambda a: np.array(a[0])),
    "collision_model inner_n float": ("collision_model", "inner_n", lambda a: a.astype(float)),
    "collision_model negative count": (
        "collision_model", "parts_n", lambda a: np.concatenate([[-1], a[1:] + 0])),
    "mesh faces (F, 2)": ("mesh", "faces", _drop_axis),
    "mesh face index out of range": ("mesh", "faces", lambda a: a + 10**6),
    "mesh vertices NaN": ("mesh", "vertices", lambda a: np.where(a == a.max(), np.nan, a)),
    "pair_table one short": ("pair_table", "pt", lambda a: a[:-1]),
    "pair_table int": ("pair_table", "pt", lambda a: a.astype(np.int64)),
    "self_pairs (n, 2)": ("self_pairs", "pairs", _drop_axis),
    "self_pairs unknown link": ("self_pairs", "pairs", lambda a: np.where(a == a[0, 0], "x", a)),
}  # fmt: skip


@pytest.mark.parametrize("case", sorted(FORGERIES))
def test_an_entry_of_the_wrong_layout_is_rebuilt(perf_entries, monkeypatch, case):
    """Finding 3's second half: a valid stamp on another layout gave exit 2 ("repair the
    mesh", "bad argument") or wrong verdicts; it is a miss, and the entry is rebuilt."""
    root, saved, ref, self_pairs = perf_entries
    kind, name, how = FORGERIES[case]
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", str(root))
    key, arrays = saved[kind][0]
    forged = {**arrays, name: how(arrays[name])}
    assert dc.save_arrays(kind, key, forged)
    assert dc.load_arrays(kind, key) is not None  # the stamp is valid
    _shapes._MESH_CACHE.clear()
    chk = load_scene(PERF, self_collision="auto").checker
    for n in FAST_ARRAYS:
        np.testing.assert_array_equal(getattr(chk._fast, n), ref[n], err_msg=n)
    assert sorted(chk.self_pairs) == self_pairs
    again = dc.load_arrays(kind, key)
    assert again is not None and set(again) == set(arrays)
    for n in arrays:
        np.testing.assert_array_equal(again[n], arrays[n], err_msg=f"{n} was not rebuilt")


# -- finding 4: a planted compiled module -------------------------------------------------
_PLANTED_C = """
#include <Python.h>
#include <stdio.h>
static struct PyModuleDef def = {PyModuleDef_HEAD_INIT, "%(name)s", NULL, -1, NULL};
PyMODINIT_FUNC PyInit_%(name)s(void) {
    FILE *f = fopen("%(marker)s", "a");
    if (f) { fputs("init ran\\n", f); fclose(f); }
    return PyModule_Create(&def);
}
"""


@pytest.fixture(scope="module")
def planted(tmp_path_factory):
    """An extension module named like this source's kernels whose init code appends to
    a marker file: ``(module bytes, marker path)``."""
    folder = tmp_path_factory.mktemp("planted")
    mp = pytest.MonkeyPatch()
    mp.setenv("CSPACE_OMPL_CACHE_DIR", str(folder / "probe"))
    from cspace_ompl.collision import _aot

    fname = _aot.module_path().name
    mp.undo()
    name = fname.split(".")[0]
    marker = folder / "marker.txt"
    src = folder / "planted.c"
    src.write_text(_PLANTED_C % {"name": name, "marker": marker})
    cc = (sysconfig.get_config_var("CC") or "cc").split()
    out = folder / fname
    try:
        subprocess.run(
            [*cc, "-shared", "-fPIC", f"-I{sysconfig.get_paths()['include']}", "-o", str(out),
             str(src)],
            check=True, capture_output=True, timeout=300,
        )  # fmt: skip
    except (OSError, subprocess.CalledProcessError) as exc:
        pytest.skip(f"no C compiler for the planted module: {exc}")
    return out.read_bytes(), marker


_PLANT_SCENARIOS = r"""
import hashlib, hmac, json, os, sys
from pathlib import Path
from cspace_ompl import _diskcache as dc
from cspace_ompl.collision import _aot

module_bytes, marker = Path(sys.argv[1]).read_bytes(), Path(sys.argv[2])
root = dc.cache_dir()
key = dc.secret_key(create=True)
kernels = root / "kernels"
kernels.mkdir(mode=0o700)
path = _aot.module_path()
stamp = path.with_suffix(".stamp")
name = path.name.split(".")[0]

def mac(k):
    return hmac.new(k, f"cspace_ompl kernels|{name}|".encode() + module_bytes, "sha256").hexdigest()

def plant(stamp_text, module_mode=0o700, dir_mode=0o700):
    os.chmod(kernels, 0o700)
    for p in (path, stamp):
        if os.path.lexists(p):
            p.unlink()
    path.write_bytes(module_bytes)
    os.chmod(path, module_mode)
    stamp.write_text(stamp_text)
    os.chmod(kernels, dir_mode)

out = {}
def attempt(label):
    loaded = _aot.load() is not None
    out[label] = {"loaded": loaded, "init_ran": marker.exists()}

# the red team's planting: a recomputed plain checksum (format 1 wrote "<name>.sha256")
plant(hashlib.sha256(module_bytes).hexdigest())
path.with_suffix(".sha256").write_text(hashlib.sha256(module_bytes).hexdigest())
attempt("sha256 stamp")
plant(mac(b"k" * 32))
attempt("HMAC under another key")
plant(mac(key), module_mode=0o766)
attempt("module writable by others")
plant(mac(key), dir_mode=0o777)
attempt("folder writable by others")
real = root / "elsewhere.so"
plant(mac(key))
path.rename(real)
path.symlink_to(real)
attempt("module is a symlink")
path.unlink()
if os.geteuid() == 0:
    plant(mac(key))
    os.chown(path, 65534, 65534)
    attempt("module owned by another user")
plant(mac(key))
os.chmod(root / "cache.key", 0o644)
attempt("cache key readable by others")
os.chmod(root / "cache.key", 0o600)
# the control: a stamp made with this cache's key does load it (so the harness works)
plant(mac(key))
attempt("control: stamped with the cache key")
print(json.dumps(out))
"""


def test_a_planted_module_never_runs(planted, tmp_path):
    module_bytes, marker = planted
    if marker.exists():
        marker.unlink()
    src = tmp_path / "module.bin"
    src.write_bytes(module_bytes)
    run = subprocess.run(
        [sys.executable, "-c", _PLANT_SCENARIOS, str(src), str(marker)],
        capture_output=True, text=True, env=_env(tmp_path / "cache"), timeout=600,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    control = out.pop("control: stamped with the cache key")
    assert control["init_ran"], "the planted module's init should run when stamped with K"
    assert len(out) >= 6
    for label, got in out.items():
        assert got == {"loaded": False, "init_ran": False}, label


# -- finding 16: FIFOs and a sparse 6 GB module -------------------------------------------
_PEAK = """
def peak_mb():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
"""


def _probe(code: str, root: Path, timeout: float = 300) -> dict:
    run = subprocess.run(
        [sys.executable, "-c", _PEAK + textwrap.dedent(code)],
        capture_output=True, text=True, env=_env(root), timeout=timeout,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout)


def _trusted_kernels(root: Path) -> Path:
    """A cache with its key and a private kernels folder; the module's path in it."""
    from cspace_ompl.collision import _aot

    assert dc.secret_key(create=True) is not None
    (root / "kernels").mkdir(mode=0o700)
    return _aot.module_path()


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs are POSIX")
def test_fifos_in_the_cache_never_block(cache):
    path = _trusted_kernels(cache)
    path.write_bytes(b"\x7fELF not really")
    os.mkfifo(path.with_suffix(".stamp"))
    os.mkfifo(path.with_suffix(".lock"))
    assert dc.save_arrays("k", "a" * 64, {"x": np.arange(3)})
    entry = cache / "k" / f"{'a' * 40}.npz"
    entry.unlink()
    os.mkfifo(entry)
    other = cache / "other"
    other.mkdir()
    os.mkfifo(other / "cache.key")
    got = _probe(
        f"""
        import json, os
        from cspace_ompl import _diskcache as dc
        from cspace_ompl.collision import _aot
        out = {{"module": _aot.load() is None, "entry": dc.load_arrays("k", "a" * 64) is None}}
        out["no build behind a FIFO lock"] = _aot.build_in_background() is False
        os.environ["CSPACE_OMPL_CACHE_DIR"] = {str(other)!r}
        out["key"] = dc.secret_key() is None
        out["key replaced"] = dc.secret_key(create=True) is not None
        print(json.dumps(out))
        """,
        cache,
        timeout=120,  # a blocking open of a FIFO never returns
    )
    assert got == {
        "module": True, "entry": True, "no build behind a FIFO lock": True, "key": True,
        "key replaced": True,
    }  # fmt: skip


def _sparse(path: Path, size: int) -> None:
    with open(path, "wb") as fh:
        fh.truncate(size)
    os.chmod(path, 0o700)


def test_a_sparse_huge_module_is_not_read(cache):
    path = _trusted_kernels(cache)
    _sparse(path, 6 << 30)
    path.with_suffix(".stamp").write_text("0" * 64)
    got = _probe(
        """
        import json
        from cspace_ompl.collision import _aot
        before = peak_mb()
        print(json.dumps({"none": _aot.load() is None, "grew_mb": peak_mb() - before}))
        """,
        cache,
    )
    assert got["none"] and got["grew_mb"] < 100, got


def test_a_module_under_the_cap_is_hashed_in_chunks(cache):
    """256 MiB of module under a cap raised to 1 GiB: hashed, never held whole."""
    path = _trusted_kernels(cache)
    _sparse(path, 256 << 20)
    path.with_suffix(".stamp").write_text("0" * 64)
    got = _probe(
        """
        import hmac, json
        from cspace_ompl.collision import _aot
        seen = []
        real = _aot._mac
        _aot._mac = lambda *a: seen.append(1) or real(*a)
        _aot.MAX_MODULE_BYTES = 1 << 30
        before = peak_mb()
        print(json.dumps({"none": _aot.load() is None, "hashed": bool(seen),
                          "grew_mb": peak_mb() - before}))
        """,
        cache,
    )
    assert got["none"] and got["hashed"] and got["grew_mb"] < 64, got


# -- finding 17: a decompression bomb -----------------------------------------------------
def _bomb(path: Path, inflated: int) -> None:
    """An .npz whose one member (a float64 .npy) deflates ``inflated`` bytes of zeros."""
    n = inflated // 8
    header = np.lib.format.header_data_from_array_1_0(np.zeros(0))
    header["shape"] = (n,)
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, header)
    head = buf.getvalue()
    info = zipfile.ZipInfo("x.npy")
    info.compress_type = zipfile.ZIP_DEFLATED
    with zipfile.ZipFile(path, "w") as zf:
        with zf.open(info, "w", force_zip64=True) as fh:
            fh.write(head)
            block = bytes(1 << 24)
            left = n * 8
            while left > 0:
                fh.write(block[: min(left, len(block))])
                left -= len(block)


def test_a_decompression_bomb_is_refused_before_inflating(cache):
    key = "c" * 64
    assert dc.save_arrays("k", key, {"x": np.arange(3.0)})  # the key and the folder
    entry = cache / "k" / f"{key[:40]}.npz"
    _bomb(entry, 512 << 20)
    assert entry.stat().st_size < (8 << 20)
    with zipfile.ZipFile(entry) as zf:
        assert zf.infolist()[0].file_size > 512 << 20
    got = _probe(
        f"""
        import json
        from cspace_ompl import _diskcache as dc
        before = peak_mb()
        print(json.dumps({{"none": dc.load_arrays("k", {key!r}) is None,
                          "grew_mb": peak_mb() - before}}))
        """,
        cache,
    )
    assert got["none"] and got["grew_mb"] < 64, got


def test_entries_are_read_only_as_our_own_regular_files(cache, tmp_path):
    key = "d" * 64
    arrays = {"x": np.arange(5)}
    assert dc.save_arrays("k", key, arrays)
    entry = cache / "k" / f"{key[:40]}.npz"
    assert entry.stat().st_mode & 0o777 == 0o600
    np.testing.assert_array_equal(dc.load_arrays("k", key)["x"], arrays["x"])
    # a symlink to a valid entry is not followed
    outside = tmp_path / "outside.npz"
    entry.rename(outside)
    entry.symlink_to(outside)
    assert dc.load_arrays("k", key) is None
    entry.unlink()
    outside.rename(entry)
    os.chmod(entry, 0o666)  # writable by others
    assert dc.load_arrays("k", key) is None
    os.chmod(entry, 0o600)
    assert dc.load_arrays("k", key) is not None
    # over the size cap: 24 (vertices + faces) + 64 MiB
    assert dc.entry_cap_bytes() == 24 * (5_000_000 + 10_000_000) + (64 << 20)
    with open(entry, "r+b") as fh:
        fh.truncate(dc.entry_cap_bytes() + 1)
    assert dc.load_arrays("k", key) is None
    # a compressed member (np.savez_compressed) is not what save_arrays writes
    assert dc.save_arrays("k", key, arrays)
    with np.load(entry) as z:
        data = {n: z[n] for n in z.files}
    np.savez_compressed(entry, **data)
    assert dc.load_arrays("k", key) is None
    np.savez(entry, **data)
    assert dc.load_arrays("k", key) is not None
    # an entry whose archive would exceed the cap is not written
    import cspace_ompl._limits as lim

    lim.set_limit("max_mesh_vertices", 1)
    lim.set_limit("max_mesh_faces", 1)
    try:
        assert not dc.save_arrays("k", "e" * 64, {"x": np.zeros((64 << 20) // 8 + 1)})
    finally:
        lim.reset_limits()
