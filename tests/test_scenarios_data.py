"""The coastline scenarios' traffic data (coastal_traffic.json) and lane file, apart from the
code that uses them (colav.scenarios, colav.data.traffic)."""

from __future__ import annotations

import json

import pytest

from colav import registration as R
from colav.data.coast import REGIONS
from colav.data.locations import PACKAGE_FILES
from colav.data.traffic import (
    TRAFFIC_FILE,
    Lane,
    VesselClass,
    load_traffic_model,
    traffic_regions,
)
from colav.envs.colav_env import EnvConfig
from colav.scenarios.lanes import LANE_FILE, _lane_file, write_lane_file


def test_every_coastal_scenario_reads_its_traffic_model():
    coastal = R.entries("coastal")
    assert sorted(traffic_regions()) == sorted(e.scenario_class.map_name for e in coastal)
    for e in coastal:
        cls = e.scenario_class
        model = load_traffic_model(cls.map_name)
        assert model.scenario == e.scenario and model.region in REGIONS
        sc = cls(EnvConfig())
        assert sc.lanes == model.lanes and sc.classes == model.classes
        assert sc.config.n_ships == model.n_ships == tuple(model.n_ships)
        names = {lane.name for lane in model.lanes}
        assert all(isinstance(c, VesselClass) and set(c.lanes) <= names for c in model.classes)
        assert all(isinstance(lane, Lane) and isinstance(lane.via, tuple) for lane in model.lanes)
    assert load_traffic_model("agdenes").overtaking_pair["lane"] == "sea_fjord"
    assert load_traffic_model("froan").overtaking_pair is None


def test_unknown_region():
    with pytest.raises(KeyError, match="no traffic model"):
        load_traffic_model("oslo")


def test_shipped_lane_file_matches_the_traffic_model():
    """Every shipped centre line is keyed by its lane's via points and clearance: a lane that
    changed in coastal_traffic.json without rewriting traffic_lanes.json would be re-routed at
    every process start (slow), so the two must agree."""
    from colav.scenarios.lanes import _lane_key

    shipped = _lane_file()
    for region in traffic_regions():
        lanes = load_traffic_model(region).lanes
        assert {lane.name: _lane_key(lane) for lane in lanes} == \
            {name: rec["key"] for name, rec in shipped[region].items()}


@pytest.mark.slow  # 24 s on the 2-core machine: it routes the Froan lanes again
def test_write_lane_file_writes_only_where_told(tmp_path):
    package_file = PACKAGE_FILES / LANE_FILE
    before = package_file.stat().st_mtime_ns
    with pytest.raises(TypeError):
        write_lane_file()  # no default into the installed package
    with pytest.raises(ValueError, match="output path"):
        write_lane_file(None)
    out = tmp_path / "lanes.json"
    assert write_lane_file(out, regions=["froan"]) == str(out)
    assert json.loads(out.read_text())["regions"]["froan"] == _lane_file()["froan"]
    assert package_file.stat().st_mtime_ns == before


def test_traffic_provenance_is_documented():
    text = (PACKAGE_FILES / "PROVENANCE.md").read_text(encoding="utf-8")
    assert TRAFFIC_FILE in text and "synthetic" in text.lower()


def _traffic_fingerprint(cls) -> str:
    import hashlib

    import numpy as np

    cfg = EnvConfig()
    sc = cls(cfg)
    h = hashlib.sha256()
    for seed in range(8):
        ships = sc.build(np.random.default_rng(seed), cfg).ships
        h.update(np.asarray(ships.lengths, float).tobytes())
        h.update(np.asarray(ships.beams, float).tobytes())
        for t, xy in ships.tracks:
            h.update(np.asarray(t, float).tobytes())
            h.update(np.asarray(xy, float).tobytes())
    return h.hexdigest()[:20]


@pytest.mark.parametrize(("name", "digest"), [
    ("TrondheimScenario", "bbc5d8484bc7796c0f03"),
    ("OrlandAgdenesScenario", "5ff4afb5ed7284e026d0"),
    ("FroanScenario", "b231f9651b0db7e9c1eb"),
])
def test_traffic_is_bit_for_bit_the_python_literal_model(name, digest):
    """Every ship (length, beam, timed track) of 8 seeded episodes per area, hashed. Recorded
    with the traffic model still written as Python in colav/envs/coastal.py; the env
    regression test alone misses traffic changes in Froan and Ørland-Agdenes (no ship comes
    within sensor range in its 150 steps)."""
    from colav.scenarios import coastal

    assert _traffic_fingerprint(getattr(coastal, name)) == digest
