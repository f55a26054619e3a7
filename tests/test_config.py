"""Typed configs: every field documented (unit + source), strict overrides, JSON dump."""

from __future__ import annotations

import ast
import dataclasses
import inspect
import json
import re

import pytest

from colav.config import ConfigError, dump_json, from_dict, override, to_dict
from colav.dynamics.cybership2 import VesselConfig
from colav.envs.coastal import CoastalConfig, ReplayConfig
from colav.envs.colav_env import EnvConfig
from colav.envs.curriculum import CurriculumConfig
from colav.envs.encounters import EncounterConfig
from colav.envs.scenarios import TrafficConfig
from colav.rewards.base import RewardConfig
from colav.rewards.colreg_term import ColregTermConfig
from colav.rewards.qualitative import QualitativeConfig
from colav.rewards.risk import RiskConfig
from colav.sensing.rangefinder import SensorConfig

CONFIGS = [VesselConfig, SensorConfig, TrafficConfig, RewardConfig, EnvConfig,
           QualitativeConfig, RiskConfig, ColregTermConfig, EncounterConfig, CurriculumConfig,
           CoastalConfig, ReplayConfig]


def field_docstrings(cls) -> dict[str, str]:
    tree = ast.parse(inspect.getsource(cls))
    body = tree.body[0].body
    docs = {}
    for node, nxt in zip(body, body[1:]):
        if isinstance(node, ast.AnnAssign) and isinstance(nxt, ast.Expr) \
                and isinstance(nxt.value, ast.Constant) and isinstance(nxt.value.value, str):
            docs[node.target.id] = nxt.value.value
    return docs


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_every_field_has_unit_and_source(cls):
    docs = field_docstrings(cls)
    for f in dataclasses.fields(cls):
        assert f.name in docs, f"{cls.__name__}.{f.name} has no docstring"
        assert re.search(r"\[[^\]]+\]", docs[f.name]), f"{cls.__name__}.{f.name}: no [unit]"
        assert "Source" in docs[f.name], f"{cls.__name__}.{f.name}: no source"


@pytest.mark.parametrize("cls", CONFIGS, ids=lambda c: c.__name__)
def test_frozen(cls):
    cfg = cls()
    name = dataclasses.fields(cls)[0].name
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(cfg, name, getattr(cfg, name))


def test_nested_and_dotted_overrides():
    cfg = override(EnvConfig(), {"sensor.n_rays": 90, "traffic": {"n_moving": 3}}, step_dt=0.5)
    assert cfg.sensor.n_rays == 90 and cfg.traffic.n_moving == 3 and cfg.step_dt == 0.5
    assert cfg.sensor.range == SensorConfig().range  # untouched siblings keep defaults
    assert EnvConfig().sensor.n_rays == 180  # original unchanged


def test_unknown_key_lists_valid_keys():
    with pytest.raises(ConfigError) as exc:
        override(EnvConfig(), {"sensor.n_raws": 90})
    msg = str(exc.value)
    assert "n_raws" in msg and "n_rays" in msg and "range" in msg


def test_type_errors_are_reported():
    with pytest.raises(ConfigError):
        override(SensorConfig(), n_rays="many")
    assert override(SensorConfig(), range=1000).range == 1000.0


def test_invalid_values_raise():
    with pytest.raises(ValueError):
        from_dict(SensorConfig, {"n_rays": 181})
    with pytest.raises(ValueError):
        from_dict(VesselConfig, {"model": "cybership3"})


def test_dump_roundtrip(tmp_path):
    cfg = override(EnvConfig(), {"traffic.n_static": 4})
    p = tmp_path / "config.json"
    dump_json(cfg, p)
    data = json.loads(p.read_text())
    assert data == json.loads(json.dumps(to_dict(cfg)))
    assert data["traffic"]["n_static"] == 4
    again = from_dict(EnvConfig, data)
    assert again == cfg
