"""Configuration loading refuses unknown keys, wrong types and out-of-range values."""
from __future__ import annotations

import json
from dataclasses import dataclass

import pytest

from tbcrun.config import (Config, ConfigError, describe, from_mapping, load_config, param,
                           parse_overrides, replace, to_dict)


@dataclass(frozen=True)
class Tool(Config):
    rake_deg: float = param(11.6, unit="deg", doc="rake angle", gt=-45.0, lt=45.0)
    shape: str = param("wedge", choices=("wedge", "ball"))


@dataclass(frozen=True)
class Cut(Config):
    depth_m: float = param(25e-6, unit="m", doc="depth of cut", gt=0.0)
    passes: int = param(1, ge=1)
    speeds_m_per_s: tuple[float, ...] = param((2.0, 4.0), unit="m/s", gt=0.0)
    symmetric: bool = param(False)
    tool: Tool = param(Tool())

    def validate(self) -> None:
        if self.passes > 1 and self.symmetric:
            raise ConfigError("Cut: symmetric runs allow one pass only")


def test_defaults_round_trip():
    cfg = Cut()
    assert from_mapping(Cut, to_dict(cfg)) == cfg
    assert to_dict(cfg)["tool"] == {"rake_deg": 11.6, "shape": "wedge"}


@pytest.mark.parametrize(
    "data, fragment",
    [
        ({"depht_m": 1e-6}, "unknown key(s) 'depht_m'; allowed keys are depth_m, passes"),
        ({"depth_m": "deep"}, "Cut.depth_m = 'deep': must be a number"),
        ({"depth_m": -1e-6}, "Cut.depth_m = -1e-06: must be > 0.0 (depth of cut, m)"),
        ({"depth_m": float("nan")}, "must be a finite number"),
        ({"passes": 1.5}, "Cut.passes = 1.5: must be an integer"),
        ({"passes": True}, "must be an integer"),
        ({"passes": 0}, "Cut.passes = 0: must be >= 1"),
        ({"symmetric": "yes"}, "Cut.symmetric = 'yes': must be true or false"),
        ({"speeds_m_per_s": [2.0, -1.0]}, "Cut.speeds_m_per_s = (2.0, -1.0): must be > 0.0"),
        ({"speeds_m_per_s": 3.0}, "must be a list"),
        ({"tool": {"rake_deg": 60.0}}, "Cut.tool.rake_deg = 60.0: must be > -45.0 and < 45.0"),
        ({"tool": {"shape": "cone"}}, "Cut.tool.shape = 'cone': must be one of 'wedge', 'ball'"),
        ({"tool": {"colour": 1}}, "Cut.tool: unknown key(s) 'colour'"),
        ({"passes": 2, "symmetric": True}, "symmetric runs allow one pass only"),
    ],
)
def test_bad_values_are_named(data, fragment):
    with pytest.raises(ConfigError) as exc:
        from_mapping(Cut, data)
    assert fragment in str(exc.value)


def test_direct_construction_validates():
    with pytest.raises(ConfigError, match="Tool.rake_deg"):
        Tool(rake_deg=90.0)
    assert Cut(passes=3).passes == 3
    assert isinstance(Cut(depth_m=1).depth_m, float)  # int widened to float


def test_overrides_and_files(tmp_path):
    assert parse_overrides(["tool.rake_deg=26.6", "symmetric=true", "tool.shape=ball"]) == {
        "tool": {"rake_deg": 26.6, "shape": "ball"}, "symmetric": True}
    toml = tmp_path / "cut.toml"
    toml.write_text("depth_m = 5e-6\n[tool]\nrake_deg = 26.6\n")
    cfg = load_config(Cut, toml, ["passes=2"])
    assert (cfg.depth_m, cfg.tool.rake_deg, cfg.passes, cfg.tool.shape) == (5e-6, 26.6, 2, "wedge")
    js = tmp_path / "cut.json"
    js.write_text(json.dumps({"tool": {"rake": 1}}))
    with pytest.raises(ConfigError, match=r"Cut.tool: unknown key\(s\) 'rake'"):
        load_config(Cut, js)
    with pytest.raises(ConfigError, match="does not exist"):
        load_config(Cut, tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("depth_m = = 1")
    with pytest.raises(ConfigError, match="cannot parse"):
        load_config(Cut, bad)
    with pytest.raises(ConfigError, match="expected KEY=VALUE"):
        load_config(Cut, None, ["depth_m"])
    with pytest.raises(ConfigError, match="unknown key"):
        load_config(Cut, None, ["tool.colour=red"])


def test_replace_and_describe():
    cfg = replace(Cut(), depth_m=75e-6)
    assert cfg.depth_m == 75e-6
    with pytest.raises(ConfigError):
        replace(Cut(), depth_m=0.0)
    keys = [row[0] for row in describe(Cut)]
    assert keys == ["depth_m", "passes", "speeds_m_per_s", "symmetric", "tool.rake_deg",
                    "tool.shape"]


@dataclass(frozen=True)
class Rig(Config):
    ball: Tool = param(Tool(rake_deg=0.0, shape="ball"))


def test_describe_shows_the_parents_default_of_a_nested_config():
    shown = {row[0]: row[1] for row in describe(Rig)}
    assert shown == {"ball.rake_deg": "0.0", "ball.shape": "'ball'"}   # not Tool()'s 11.6 and 'wedge'


@dataclass(frozen=True)
class Pairs(Config):
    points: tuple[tuple[float, int], ...] = param(((1.0, 2),), gt=0)


def test_fixed_length_tuples_check_each_entry():
    assert from_mapping(Pairs, {"points": [[0.5, 3], [2, 1]]}).points == ((0.5, 3), (2.0, 1))
    with pytest.raises(ConfigError, match=r"Pairs.points\[0\]\[1\] = 1.5: must be an integer"):
        from_mapping(Pairs, {"points": [[0.5, 1.5]]})
    with pytest.raises(ConfigError, match=r"Pairs.points\[0\] = \[0.5\]: must have 2 entries"):
        from_mapping(Pairs, {"points": [[0.5]]})
