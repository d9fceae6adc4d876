"""Limit values are checked against per-limit ranges, and depth messages say what can
help (red-team findings 15 and 26, issue 23). Inputs are generated in a temp dir."""

from __future__ import annotations

import math

import pytest

from cspace_ompl import _limits
from cspace_ompl.cli import main
from cspace_ompl.errors import InputError, SceneError


@pytest.fixture(autouse=True)
def _clean_limits():
    yield
    _limits.reset_limits()


def test_every_limit_has_a_range_holding_its_default():
    assert set(_limits.RANGES) == set(_limits.DEFAULTS)
    for name, (lo, hi) in _limits.RANGES.items():
        assert 0 < lo <= _limits.DEFAULTS[name] <= hi < math.inf, name
        _limits.set_limit(name, hi)  # both ends are accepted
        _limits.set_limit(name, lo)
        assert _limits.get_limit(name) == lo


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("max_yaml_mb=1e308", r"max_yaml_mb = '1e308' is outside \[0\.001, 1e\+06\]"),
        ("max_yaml_mb=1e400", "finite positive number"),
        ("max_yaml_mb=nan", "finite positive number"),
        ("max_yaml_mb=-1", "finite positive number"),
        ("max_links=2.5", "whole number"),
        ("max_int_digits=5000", "digits Python converts"),
        ("max_depth=1000000", "libyaml's own nesting limit; a larger max_depth could not help"),
        ("max_trajectory_samples=1", r"outside \[2, 1e\+10\]"),
    ],
)
def test_out_of_range_values_are_one_line_errors(text, match, capsys):
    with pytest.raises(InputError, match=match):
        _limits.set_limit_from_text(text)
    assert main(["--limit", text, "info", "no/such.urdf"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("cspace-ompl: error: limit "), err


def test_environment_values_are_checked_too(monkeypatch):
    monkeypatch.setenv("CSPACE_OMPL_MAX_YAML_MB", "1e308")
    with pytest.raises(InputError, match=r"CSPACE_OMPL_MAX_YAML_MB.*outside"):
        _limits.get_limit("max_yaml_mb")


def _scene(tmp_path, depth: int):
    f = tmp_path / "deep.yaml"
    f.write_text("a: " + "[" * depth + "]" * depth + "\n")
    return f


def test_yaml_deeper_than_libyaml_says_max_depth_cannot_help(tmp_path):
    from cspace_ompl.scene import load_scene

    _limits.set_limit("max_depth", _limits.LIBYAML_MAX_DEPTH)
    f = _scene(tmp_path, 200_000)
    with pytest.raises(SceneError) as err:
        load_scene(f)
    msg = str(err.value)
    assert "deeper than 1000 levels" in msg and "--limit max_depth" not in msg
    assert "max_depth cannot raise it" in msg or "at its ceiling" in msg
    _limits.set_limit("max_depth", 64)
    with pytest.raises(SceneError, match=r"deeper than 64 levels \(max_depth\)"):
        load_scene(_scene(tmp_path, 100))  # our own cap: raising it helps, and says so


def test_cli_deep_yaml_is_one_truthful_line(tmp_path, capsys):
    f = _scene(tmp_path, 200_000)
    assert main(["--limit", "max_depth=1000", "plan", str(f)]) == 2
    out = capsys.readouterr()
    text = out.out + out.err
    assert "deeper than 1000 levels" in text and "1000000" not in text


def test_json_deeper_than_python_parses_says_max_depth_cannot_help(tmp_path):
    from cspace_ompl._yaml import load_json

    _limits.set_limit("max_depth", _limits.LIBYAML_MAX_DEPTH)
    with pytest.raises(SceneError, match="max_depth cannot raise it"):
        load_json("[" * 995 + "]" * 995, tmp_path / "p.json", SceneError)
    assert load_json("[" * 200 + "]" * 200, tmp_path / "p.json", SceneError) is not None


def test_a_limit_at_its_ceiling_does_not_hint_at_raising_it():
    assert "--limit max_depth" in _limits.limit_hint("max_depth")
    _limits.set_limit("max_depth", _limits.LIBYAML_MAX_DEPTH)
    hint = _limits.limit_hint("max_depth")
    assert "--limit" not in hint and "at its ceiling 1000" in hint and "libyaml" in hint
