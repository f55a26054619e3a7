"""The ``dnv`` suite: DNV's 55 trafficgen baseline situations scaled for the colav own ship."""

from __future__ import annotations

import collections
import json
import math
import sys

import numpy as np
import pytest

from colav.envs.colav_env import EnvConfig
from colav.suites import load_suite, make_case_env
from colav.suites.dnv import (
    DNV_DIR,
    ROLES,
    SEED,
    TRAFFICGEN_VERSION,
    expected_manoeuvre,
    input_files,
    main,
    regenerate,
    situation_files,
    situation_inputs,
)
from colav.suites.scenario import CaseConfig, CaseScenario

HULL = 12.55  # CyberShip II x10 own-ship length [m]


@pytest.fixture(scope="module")
def cases():
    return load_suite("dnv")


@pytest.fixture(scope="module")
def built(cases):
    """last_params of every case built at the defaults (no variation)."""
    out = {}
    for c in cases:
        sc = CaseScenario.of(c)
        sc.build(np.random.default_rng(0), EnvConfig())
        out[c.id] = sc.last_params
    return out


def test_files_and_attribution():
    files = situation_files()
    assert [f.name for f in files] == [f"traffic_situation_{i:02d}.json" for i in range(1, 56)]
    for f in files:
        assert json.loads(f.read_text())["trafficgenVersion"] == TRAFFICGEN_VERSION
    assert "MIT License" in (DNV_DIR / "LICENSE").read_text()
    readme = (DNV_DIR / "README.md").read_text()
    assert f"--seed {SEED}" in readme and f"trafficgen {TRAFFICGEN_VERSION}" in readme
    inputs = input_files()
    assert len(inputs) == 59 and len(situation_inputs()) == 55
    assert "data/own_ship/own_ship.json" in inputs


def test_counts_and_roles(cases):
    assert [c.id for c in cases] == [f"dnv-{i:02d}" for i in range(1, 56)]
    n = collections.Counter(len(c.targets) for c in cases)
    assert (n[1], n[2], n[3]) == (5, 15, 35)
    # every encounter type 28 times (ICMASS 2023: each multiset of 1-3 of 5 types)
    roles = collections.Counter(t.role for c in cases for t in c.targets)
    assert roles == {r: 28 for r in ROLES.values()}
    for c, (_, spec) in zip(cases, situation_inputs()):
        assert [t.role for t in c.targets] == [ROLES[e["desiredEncounterType"]]
                                               for e in spec["encounters"]]


def test_expected_manoeuvre_rule(cases):
    assert expected_manoeuvre(["crossing_stand_on", "head_on"]) == "starboard"
    assert expected_manoeuvre(["overtaking", "crossing_give_way"]) == "starboard"
    assert expected_manoeuvre(["overtaking", "overtaken"]) == "either"
    assert expected_manoeuvre(["crossing_stand_on", "overtaken"]) == "stand-on"
    got = collections.Counter(c.expected_manoeuvre for c in cases)
    others = [c for c in cases if not {t.role for t in c.targets} & {"head_on",
                                                                    "crossing_give_way"}]
    assert got["starboard"] == 55 - len(others)
    # multisets of size 1-3 from {crossing_stand_on, overtaking, overtaken}: 3 + 6 + 10 = 19,
    # of which those without overtaking (from 2 types): 2 + 3 + 4 = 9 are stand-on
    assert len(others) == 19 and got["stand-on"] == 9 and got["either"] == 10
    assert got["starboard"] == 36


def test_geometry_is_the_generated_one(cases, built):
    """Bearings are trafficgen's input betas, the scene is DNV's scaled by one factor, and the
    nearest hull starts just outside the sensor."""
    start = CaseConfig().start_range
    for c, (_, spec) in zip(cases, situation_inputs()):
        lp = built[c.id]
        per = lp["targets"]
        for t, p, e, src in zip(c.targets, per, spec["encounters"], c.params["targets"]):
            assert abs((p["bearing"] - e["beta"] + 180) % 360 - 180) < 0.05, c.id
            # speed ratio: the input's, or below it where trafficgen capped the target at its
            # ship type's top speed (sogMax 15/17/21 kn against the 10 kn own ship)
            k = p["speed"] / lp["own_speed"]
            assert k == pytest.approx(src["speed_ratio"], rel=1e-12)
            assert k < e["relativeSpeed"] + 0.01, c.id
            assert p["range"] == pytest.approx(src["range_m"] * c.params["length_scale"],
                                               rel=1e-9), c.id
        gaps = [p["range"] - 0.5 * math.hypot(t.length, t.beam)
                for t, p in zip(c.targets, per)]
        assert min(gaps) == pytest.approx(start, abs=5.0), c.id
        assert lp["time_scale"] == pytest.approx(c.params["time_scale"], rel=1e-12)


def test_collision_courses_under_no_action(cases, built):
    """Acceptance: every DNV case the source places on a collision course (all 55:
    maxMeetingDistance 0) has a no-action DCPA below one own hull length, per case."""
    assert all(c.collision_course for c in cases)
    for c in cases:
        lp = built[c.id]
        for p, src in zip(lp["targets"], c.params["targets"]):
            assert p["dcpa_no_action"] < HULL, (c.id, p)
            assert p["dcpa_no_action"] == pytest.approx(src["dcpa_scaled_m"], abs=1e-6)
        assert lp["clearance_no_action"] <= 0.0, c.id  # the hulls overlap


def _collides(case) -> bool:
    from colav.evaluation.rollout import record_episode
    from colav.policies import resolve

    pol, _ = resolve("hold_course")
    env = make_case_env(case)
    try:
        return bool(record_episode(env, pol, seed=0).outcome["collision"])
    finally:
        env.close()


SUBSET = ("dnv-01", "dnv-04", "dnv-05", "dnv-08", "dnv-14", "dnv-23", "dnv-46", "dnv-55")
"""One-, two- and three-target cases covering all five roles (about 3 s of episodes)."""


def test_subset_covers_every_role_and_size(cases):
    sub = [c for c in cases if c.id in SUBSET]
    assert {t.role for c in sub for t in c.targets} == set(ROLES.values())
    assert {len(c.targets) for c in sub} == {1, 2, 3}


@pytest.mark.parametrize("cid", SUBSET)
def test_hold_course_collides_subset(cases, cid):
    case = next(c for c in cases if c.id == cid)
    assert case.collision_course and _collides(case)


@pytest.mark.slow
def test_hold_course_collides_all(cases):
    """Acceptance: hold course collides in every collision-course case (55 episodes, ~30 s)."""
    missed = [c.id for c in cases if c.collision_course and not _collides(c)]
    assert not missed


def test_regenerate_needs_the_extra(monkeypatch, tmp_path):
    for mod in ("trafficgen", "trafficgen.ship_traffic_generator",
                "trafficgen.write_traffic_situation_to_file"):
        monkeypatch.setitem(sys.modules, mod, None)
    with pytest.raises(ImportError, match=r'pip install -e "\.\[suites\]"'):
        regenerate(tmp_path)


@pytest.mark.slow
def test_regenerate_reproduces_the_shipped_files(tmp_path):
    pytest.importorskip("trafficgen")
    assert main(["--regenerate", str(tmp_path), "--check"]) == 0
