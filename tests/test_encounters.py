"""Encounter scenarios: placement by bearing and meeting point, variation, spaces, TS behaviour."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401
from colav.envs.encounters import ENV_IDS, SPECS, EncounterScenario, meeting_geometry
from colav.evaluation import record_episode
from colav.policies import LOSPolicy

NO_VAR = {"bearing_variation": 0.0, "course_variation": 0.0}


def make(name, **opts):
    return gym.make(ENV_IDS[name], scenario_options={"encounter": name, **opts})


@pytest.mark.parametrize("name", list(SPECS))
def test_default_geometry_is_a_collision_course(name):
    env = make(name, **NO_VAR)
    env.reset(seed=0)
    p = env.unwrapped.scenario.last_params
    w = env.unwrapped.world
    assert p["dcpa_no_action"] < w.hull_length          # below one hull length
    assert p["clearance_no_action"] == 0.0
    assert math.hypot(*(w.ships.position[0] - [w.own.x, w.own.y])) >= 1500.0
    assert math.isclose(p["bearing"], SPECS[name].bearing)
    # ... and on the real dynamics, holding the path ends in a collision.
    rec = record_episode(env, LOSPolicy(), seed=0)
    assert rec.outcome["collision"]


def test_meeting_geometry_speeds():
    v, t, d = meeting_geometry(30, -90, 2000, 10.0)
    assert math.isclose(v, 10 * math.tan(math.radians(30)))
    assert math.isclose(d, 2000 * math.cos(math.radians(30)))
    v, t, d = meeting_geometry(-50, 70, 2000, 10.0)
    assert math.isclose(v, 10 * math.sin(math.radians(50)) / math.sin(math.radians(120)))
    v, t, d = meeting_geometry(0, 180, 2000, 10.0, 5.0)
    assert math.isclose(t, 2000 / 15) and v == 5.0
    with pytest.raises(ValueError):
        meeting_geometry(30, -90, 2000, 10.0, ts_speed=5.0)
    with pytest.raises(ValueError):
        meeting_geometry(0, 0, 2000, 10.0, ts_speed=12.0)   # never catches up
    with pytest.raises(ValueError):
        EncounterScenario(None, "head_on", start_range=1000.0)


@pytest.mark.parametrize("name", ["head_on", "crossing_port", "overtaken"])
def test_variation_from_env_rng(name):
    env = make(name)
    half = SPECS[name].variation
    draws = []
    for seed in range(30):
        env.reset(seed=seed)
        p = env.unwrapped.scenario.last_params
        db, dc = p["bearing"] - SPECS[name].bearing, p["course"] - SPECS[name].course
        assert abs(db) <= half and abs(dc) <= half
        draws.append((db, dc))
    draws = np.array(draws)
    assert draws.std(axis=0).min() > 0.2 * half      # really varied
    env.reset(seed=3)
    a = dict(env.unwrapped.scenario.last_params)
    env.reset(seed=3)
    assert env.unwrapped.scenario.last_params == a   # same seed, same draw
    wide = make(name, bearing_variation=20.0, course_variation=0.0)
    spread = []
    for seed in range(30):
        wide.reset(seed=seed)
        p = wide.unwrapped.scenario.last_params
        spread.append(p["bearing"] - SPECS[name].bearing)
        assert p["course"] == SPECS[name].course
    assert max(np.abs(spread)) > half


def test_same_spaces_as_training_env():
    ref = gym.make("colav/MovingObstacles-v0")
    for eid in ENV_IDS.values():
        env = gym.make(eid)
        assert env.observation_space == ref.observation_space
        assert env.action_space == ref.action_space
        obs, _ = env.reset(seed=1)
        assert obs in ref.observation_space
        assert env.unwrapped.feature_names == ref.unwrapped.feature_names


def test_mirror_and_rotation_options():
    env = make("crossing_starboard")
    env.reset(seed=5)
    a = dict(env.unwrapped.scenario.last_params)
    m = make("crossing_starboard", mirror=True)
    m.reset(seed=5)
    b = m.unwrapped.scenario.last_params
    assert math.isclose(b["bearing"], -a["bearing"]) and math.isclose(b["course"], -a["course"])
    assert math.isclose(b["dcpa_no_action"], a["dcpa_no_action"], rel_tol=1e-9)
    r = make("crossing_starboard", path_angle=123.0)
    r.reset(seed=5)
    c = r.unwrapped.scenario.last_params
    assert math.isclose(c["dcpa_no_action"], a["dcpa_no_action"], rel_tol=1e-6)
    w = r.unwrapped.world
    assert math.isclose(math.degrees(w.own.psi), 123.0)


def test_large_non_manoeuvring_target_by_default():
    env = make("head_on", **NO_VAR)
    rec = record_episode(env, LOSPolicy(), seed=0, max_steps=60)
    assert rec.ship_length[0] >= 100.0
    assert np.allclose(rec.ship_vel[:, 0], rec.ship_vel[0, 0])   # constant velocity


@pytest.mark.parametrize("name", ["head_on", "crossing_port"])
def test_rule_based_target_ship_gives_way(name):
    """With ts_behaviour="colreg" the TS (give-way in head-on and when the OS is stand-on)
    alters to starboard, so holding course no longer collides."""
    env = make(name, ts_behaviour="colreg", **NO_VAR)
    rec = record_episode(env, LOSPolicy(), seed=0)
    assert not rec.outcome["collision"]
    course = np.unwrap(rec.ship_heading[:, 0])
    assert np.max(course - course[0]) > math.radians(20)       # turned to starboard
    # Deterministic.
    rec2 = record_episode(env, LOSPolicy(), seed=0)
    assert np.array_equal(rec.ship_pos, rec2.ship_pos)
