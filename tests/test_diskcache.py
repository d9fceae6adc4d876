"""The on-disk model cache: round trips, corrupt entries refused, disabled and unwritable dirs."""

from __future__ import annotations

import numpy as np
import pytest

from cspace_ompl import _diskcache as dc


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", str(tmp_path))
    return tmp_path


def test_round_trip_and_key_depends_on_content(cache, tmp_path):
    f = tmp_path / "robot.urdf"
    f.write_text("<robot name='a'/>")
    k1 = dc.content_key("pairs", [f], samples=10)
    assert dc.load_arrays("pairs", k1) is None
    arrays = {"pairs": np.array([[0, 1], [2, 3]]), "names": np.array(["a", "b"])}
    assert dc.save_arrays("pairs", k1, arrays)
    got = dc.load_arrays("pairs", k1)
    assert got is not None
    np.testing.assert_array_equal(got["pairs"], arrays["pairs"])
    assert got["names"].tolist() == ["a", "b"]
    assert dc.content_key("pairs", [f], samples=11) != k1
    f.write_text("<robot name='b'/>")
    assert dc.content_key("pairs", [f], samples=10) != k1


def test_corrupt_entry_is_missing(cache):
    k = dc.content_key("x", [], n=1)
    assert dc.save_arrays("x", k, {"a": np.arange(5)})
    path = next((cache / "x").glob("*.npz"))
    data = bytearray(path.read_bytes())
    path.write_bytes(bytes(data[: len(data) // 2]))
    assert dc.load_arrays("x", k) is None
    # a well-formed archive whose arrays do not match the stored checksum
    np.savez(path, a=np.arange(6), __checksum__=np.array("0" * 64))
    assert dc.load_arrays("x", k) is None


def test_pickled_object_arrays_are_refused(cache):
    k = dc.content_key("x", [], n=2)
    with pytest.raises(ValueError):
        dc.save_arrays("x", k, {"a": np.array([{"x": 1}], dtype=object)})
    path = cache / "x" / f"{k[:40]}.npz"
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, a=np.array([{"x": 1}], dtype=object))  # needs pickle to load
    assert dc.load_arrays("x", k) is None


def test_disabled_and_unwritable(monkeypatch, tmp_path):
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", "off")
    assert dc.cache_dir() is None
    assert not dc.save_arrays("x", "k" * 64, {"a": np.arange(2)})
    assert dc.load_arrays("x", "k" * 64) is None
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("CSPACE_OMPL_CACHE_DIR", str(blocker / "sub"))
    assert not dc.save_arrays("x", "k" * 64, {"a": np.arange(2)})
