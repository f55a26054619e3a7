"""One config tree: typed scenario configs, options that add to the registered ones, range
checks, the env's own step limit, step() after the end, and the config dump/rebuild."""

from __future__ import annotations

import ast
import dataclasses
import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import colav
from colav.config import ConfigError
from colav.dynamics.cybership2 import VesselConfig
from colav.envs import make_from_config
from colav.envs.coastal import CoastalConfig, ReplayConfig
from colav.envs.colav_env import ColavEnv, EnvConfig
from colav.envs.curriculum import CurriculumConfig
from colav.envs.encounters import MIN_START_RANGE, SPECS, EncounterConfig
from colav.envs.scenarios import TrafficConfig
from colav.registration import SCENARIO_OF, max_episode_steps
from colav.rewards.base import RewardConfig
from colav.sensing.rangefinder import SENSOR_RANGE, SensorConfig

ENCOUNTER_IDS = {"colav/HeadOn-v0": "head_on", "colav/CrossingStarboard-v0": "crossing_starboard",
                 "colav/CrossingPort-v0": "crossing_port", "colav/Overtaking-v0": "overtaking",
                 "colav/Overtaken-v0": "overtaken"}


# -- scenario options add to the registered ones -------------------------------------------------
@pytest.mark.parametrize("env_id", list(ENCOUNTER_IDS))
def test_scenario_options_add_to_the_registered_encounter(env_id):
    name = ENCOUNTER_IDS[env_id]
    env = gym.make(env_id, scenario_options={"bearing_variation": 0, "course_variation": 0})
    env.reset(seed=0)
    p = env.unwrapped.scenario.last_params
    assert p["encounter"] == name
    assert p["bearing"] == SPECS[name].bearing and p["course"] == SPECS[name].course


def test_fixed_option_may_be_repeated_but_not_changed():
    env = gym.make("colav/CrossingStarboard-v0", scenario_options={"encounter":
                                                                    "crossing_starboard"})
    env.reset(seed=0)
    assert env.unwrapped.scenario.last_params["encounter"] == "crossing_starboard"
    with pytest.raises(ConfigError, match="fixes encounter='crossing_starboard'"):
        gym.make("colav/CrossingStarboard-v0", scenario_options={"encounter": "head_on"})


@pytest.mark.parametrize("env_id", list(colav.ENV_IDS))
def test_misspelt_scenario_option_lists_valid_keys(env_id):
    with pytest.raises(ConfigError) as exc:
        gym.make(env_id, scenario_options={"bearing_variaton": 0})
    msg = str(exc.value)
    assert "bearing_variaton" in msg and "valid keys" in msg
    cls = type(gym.make(env_id).unwrapped.scenario).config_class
    assert all(f.name in msg for f in dataclasses.fields(cls))


def test_traffic_on_a_scenario_that_does_not_read_it_is_an_error():
    for env_id in ("colav/HeadOn-v0", "colav/Froan-v0", "colav/GoteborgReplay-v0"):
        with pytest.raises(ConfigError, match="traffic"):
            gym.make(env_id, traffic={"n_moving": 5})
    # ... and applies where it is read: the training sea and the curriculum's sea component.
    env = gym.make("colav/MovingObstacles-v0", traffic={"n_moving": 5})
    env.reset(seed=0)
    assert len(env.unwrapped.world.ships) == 5
    cur = gym.make("colav/Curriculum-v0", traffic={"n_moving": 4},
                   scenario_options={"weights": {"moving_obstacles": 1.0}})
    cur.reset(seed=0)
    assert len(cur.unwrapped.world.ships) == 4


def test_training_sea_options_are_its_traffic_config():
    env = gym.make("colav/MovingObstacles-v0", scenario_options={"n_static": 2, "n_moving": 3})
    env.reset(seed=1)
    u = env.unwrapped
    assert u.config.traffic.n_static == 2 and u.config.traffic.n_moving == 3
    assert u.scenario.config == u.config.traffic
    assert len(u.world.circles) == 2 and len(u.world.ships) == 3


def test_scenario_configs_are_resolved_and_typed():
    env = gym.make("colav/HeadOn-v0")
    cfg = env.unwrapped.scenario.config
    assert isinstance(cfg, EncounterConfig)
    assert cfg.encounter == "head_on" and cfg.start_range == MIN_START_RANGE
    assert cfg.bearing_variation == cfg.course_variation == SPECS["head_on"].variation
    assert cfg.ts_speed == 5.0
    over = gym.make("colav/Overtaking-v0").unwrapped.scenario.config
    assert over.bearing_variation == 1.0
    fr = gym.make("colav/Froan-v0", scenario_options={"n_ships": 3}).unwrapped.scenario
    assert isinstance(fr.config, CoastalConfig) and fr.config.n_ships == (3, 3)
    assert fr.config.horizon == 4000.0
    rep = gym.make("colav/GoteborgReplay-v0").unwrapped.scenario.config
    assert isinstance(rep, ReplayConfig) and rep.own == "ferry"
    cur = gym.make("colav/Curriculum-v0").unwrapped.scenario.config
    assert isinstance(cur, CurriculumConfig) and cur.start_range == (1500.0, 2500.0)


def test_impossible_encounter_geometry_is_an_error_at_make():
    with pytest.raises(ConfigError, match="ts_speed"):
        gym.make("colav/CrossingStarboard-v0", scenario_options={"ts_speed": 5.0})


def test_curriculum_weights_order_does_not_matter():
    w = {"crossing_port": 0.3, "head_on": 0.2, "moving_obstacles": 0.5}
    a = gym.make("colav/Curriculum-v0", scenario_options={"weights": w})
    b = gym.make("colav/Curriculum-v0", scenario_options={"weights": dict(sorted(
        w.items(), key=lambda kv: kv[1]))})
    assert list(a.unwrapped.scenario.config.weights) == ["moving_obstacles", "head_on",
                                                         "crossing_port"]
    for seed in range(5):
        oa, _ = a.reset(seed=seed)
        ob, _ = b.reset(seed=seed)
        assert np.array_equal(oa, ob)
        assert a.unwrapped.scenario.last_component == b.unwrapped.scenario.last_component


# -- one source for the sensor range and the step limit ------------------------------------------
def test_sensor_range_is_one_source():
    assert SensorConfig().range == SENSOR_RANGE == MIN_START_RANGE
    assert EnvConfig().cte_scale is None
    assert ColavEnv().config.cte_scale == SENSOR_RANGE
    env = ColavEnv(sensor={"range": 1000.0})
    assert env.config.cte_scale == 1000.0
    assert ColavEnv(cte_scale=700.0).config.cte_scale == 700.0


def _float_constants(path: Path, value: float):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [n.lineno for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and type(n.value) is float and n.value == value]


def test_no_second_sensor_range_default():
    """1500.0 is written once, as SENSOR_RANGE; the env, sensing and reward modules read it (or
    sensor.range)."""
    from colav import envs, rewards, sensing

    for d in (Path(envs.__file__).parent, Path(sensing.__file__).parent,
              Path(rewards.__file__).parent):
        for path in d.glob("*.py"):
            lines = _float_constants(path, SENSOR_RANGE)
            if path.name == "rangefinder.py":
                assert len(lines) == 1, lines
            else:
                assert lines == [], f"{path.name}: {lines}"


@pytest.mark.parametrize("env_id", list(colav.ENV_IDS))
def test_step_limit_is_the_envs_own(env_id):
    env = gym.make(env_id)
    assert env.spec.max_episode_steps is None   # no second limit (TimeLimit) on top
    steps = max_episode_steps(env_id)
    assert env.unwrapped.config.max_episode_steps == steps
    assert steps == {"moving_obstacles": 2000, "curriculum": 2000, "mixed": 4000,
                     "trondheim": 3000, "orland_agdenes": 4000,
                     "froan": 2500}.get(SCENARIO_OF[env_id], 1500)


def test_step_limit_override_truncates_and_may_exceed_the_default():
    env = gym.make("colav/HeadOn-v0", config={"max_episode_steps": 40})
    env.reset(seed=0)
    for k in range(1, 41):
        _, _, term, trunc, _ = env.step(np.array([0.0, 1.0], np.float32))
        assert trunc == (k == 40) and not term
    long = ColavEnv("head_on", max_episode_steps=1600)
    long.reset(seed=0)
    for _ in range(1550):
        _, _, term, trunc, _ = long.step(np.array([0.0, 1.0], np.float32))
        assert not trunc and not term


# -- step() after the end -------------------------------------------------------------------------
def test_step_after_terminated_raises_until_reset():
    env = gym.make("colav/HeadOn-v0", scenario_options={"bearing_variation": 0,
                                                         "course_variation": 0})
    env.reset(seed=2)
    for _ in range(1000):
        _, _, term, _, info = env.step(np.array([1.0, 0.0], np.float32))
        if term:
            break
    assert term and info["collision"]
    own = env.unwrapped.world.own
    with pytest.raises(RuntimeError, match="terminated.*reset"):
        env.step(np.array([1.0, 0.0], np.float32))
    assert env.unwrapped.world.own == own          # the ship did not sail on
    env.reset(seed=2)
    env.step(np.array([1.0, 0.0], np.float32))


def test_step_after_truncated_raises_until_reset():
    env = gym.make("colav/MovingObstacles-v0", config={"max_episode_steps": 3})
    env.reset(seed=0)
    for _ in range(3):
        *_, trunc, _ = env.step(np.zeros(2, np.float32))
    assert trunc
    with pytest.raises(RuntimeError, match="truncated"):
        env.step(np.zeros(2, np.float32))
    env.reset()
    env.step(np.zeros(2, np.float32))


def test_vector_envs_autoreset_past_the_end():
    vec = gym.vector.SyncVectorEnv([lambda: gym.make("colav/MovingObstacles-v0",
                                                     config={"max_episode_steps": 5})] * 2)
    vec.reset(seed=0)
    ends = 0
    for _ in range(17):
        _, _, term, trunc, _ = vec.step(np.zeros((2, 2), np.float32))
        ends += int(np.sum(term | trunc))
    assert ends >= 4
    sb3 = pytest.importorskip("stable_baselines3.common.vec_env")
    dummy = sb3.DummyVecEnv([lambda: gym.make("colav/HeadOn-v0",
                                              config={"max_episode_steps": 4})])
    dummy.reset()
    dones = [dummy.step(np.zeros((1, 2), np.float32))[2][0] for _ in range(13)]
    assert sum(dones) == 3


# -- range checks ---------------------------------------------------------------------------------
BAD = [
    (EnvConfig, "goal_radius", -1.0, "(0, 100000]"),
    (EnvConfig, "lookahead", -5.0, "(0, 100000]"),
    (EnvConfig, "u_max", 0.0, "(0, 100]"),
    (EnvConfig, "step_dt", 1e6, "(0, 10]"),
    (EnvConfig, "max_episode_steps", 0, "[1, 1e+07]"),
    (TrafficConfig, "n_moving", -1, "[0, 1000]"),
    (TrafficConfig, "static_radius", (250.0, 50.0), "low <= high"),
    (RewardConfig, "u_max", 0.0, "(0, 100]"),
    (RewardConfig, "lam", 1.5, "[0, 1]"),
    (EncounterConfig, "start_range", 1000.0, "[1500, 100000]"),
    (EncounterConfig, "speed_variation", 1.0, "[0, 1)"),
    (EncounterConfig, "ts_behaviour", "reactive", "'none', 'colreg'"),
    (CurriculumConfig, "start_range", (1000.0, 2000.0), "[1500, 100000]"),
    (CoastalConfig, "n_ships", (5, 2), "low <= high"),
    (ReplayConfig, "own", "ship", "'ferry', 'tanker'"),
]


@pytest.mark.parametrize("cls,name,value,interval", BAD, ids=lambda v: str(v))
def test_out_of_range_value_names_field_and_range(cls, name, value, interval):
    with pytest.raises(ConfigError) as exc:
        dataclasses.replace(cls(), **{name: value})
    msg = str(exc.value)
    assert f"{cls.__name__}.{name}" in msg and interval in msg


def test_env_overrides_are_range_checked():
    with pytest.raises(ConfigError, match="EnvConfig.goal_radius"):
        gym.make("colav/MovingObstacles-v0", goal_radius=-1.0)
    with pytest.raises(ConfigError, match="TrafficConfig.n_moving"):
        gym.make("colav/MovingObstacles-v0", traffic={"n_moving": -1})
    with pytest.raises(ConfigError, match="step_dt / vessel.sim_dt"):
        ColavEnv(step_dt=10.0, vessel={"sim_dt": 0.001})
    with pytest.raises(ConfigError, match="RewardConfig.u_max"):
        gym.make("colav/HeadOn-v0", config={"reward": {"u_max": 0.0}})


def test_impossible_layout_is_an_error_not_a_hang():
    env = ColavEnv(traffic={"n_static": 3, "static_radius": (5e4, 6e4)})
    with pytest.raises(ConfigError, match="static_radius"):
        env.reset(seed=0)


ALL_CONFIGS = [EnvConfig, TrafficConfig, EncounterConfig, CurriculumConfig, CoastalConfig,
               ReplayConfig, RewardConfig, SensorConfig, VesselConfig]


def _bad_values(value):
    if isinstance(value, bool):
        return ["yes"]
    if isinstance(value, str):
        return ["bogus"]
    if isinstance(value, dict):
        return [{"bogus": 1.0}, {k: -1.0 for k in value}]
    if isinstance(value, tuple):
        return [(math.nan, math.nan), (-1e12, -1e12)]
    return [math.nan, math.inf, -1e12, "1"]


@pytest.mark.parametrize("cls", ALL_CONFIGS, ids=lambda c: c.__name__)
def test_every_field_is_checked(cls):
    """Every scalar field rejects NaN, infinity, a huge negative value and a wrong type, and
    the message names the field."""
    default = cls()
    for f in dataclasses.fields(cls):
        value = getattr(default, f.name)
        if dataclasses.is_dataclass(value):
            continue
        if value is None:  # an optional field: check the type it takes
            value = 1.0
        for bad in _bad_values(value):
            with pytest.raises(ValueError, match=f.name):
                dataclasses.replace(default, **{f.name: bad})


# -- the config dump and the rebuild -------------------------------------------------------------
CASES = [
    ("colav/MovingObstacles-v0", {"traffic": {"n_moving": 6}, "sensor": {"range": 1200.0},
                                  "reward": "risk"}),
    ("colav/HeadOn-v0", {"scenario_options": {"bearing_variation": 12.0, "ts_behaviour":
                                              "colreg"},
                         "reward_options": {"colreg": {"weight": 2.5}}}),
    ("colav/CrossingPort-v0", {"config": {"max_episode_steps": 300, "goal_radius": 50.0}}),
    ("colav/Curriculum-v0", {"scenario_options": {"weights": {"head_on": 1.0,
                                                              "moving_obstacles": 1.0}}}),
    ("colav/Froan-v0", {"scenario_options": {"n_ships": [2, 3]}}),
    ("colav/GoteborgReplay-v0", {"scenario_options": {"own": "tanker"}, "reward": "path"}),
]


def _episode(env, seed=4, n=120):
    rng = np.random.default_rng(9)
    out = [env.reset(seed=seed)[0]]
    rewards = []
    for _ in range(n):
        obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            out.append(env.reset()[0])
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("env_id,kwargs", CASES, ids=[c[0] for c in CASES])
def test_config_dump_rebuilds_the_same_env(env_id, kwargs, tmp_path):
    env = gym.make(env_id, **kwargs)
    d = env.unwrapped.config_dict()
    path = tmp_path / "config.json"
    path.write_text(json.dumps(d, indent=2, sort_keys=True))   # as a run's config.json
    back = json.loads(path.read_text())
    again = make_from_config(back)
    assert json.loads(json.dumps(again.unwrapped.config_dict())) == back
    assert again.unwrapped.config == env.unwrapped.config
    assert again.spec.id == env_id
    o1, r1 = _episode(env)
    o2, r2 = _episode(again)
    assert np.array_equal(o1, o2) and np.array_equal(r1, r2)
    # A bare env (no id) rebuilds too.
    bare = make_from_config({**back, "env_id": None})
    assert isinstance(bare, ColavEnv) and bare.config == env.unwrapped.config


def test_config_dump_holds_the_resolved_settings():
    env = gym.make("colav/HeadOn-v0", reward="risk",
                   reward_options={"colreg": True, "risk": {"cpa_gate": True}})
    d = env.unwrapped.config_dict()
    assert set(d) == {"env_id", "scenario", "scenario_options", "reward", "reward_options",
                      "config"}
    assert d["scenario"] == "head_on" and d["scenario_options"]["encounter"] == "head_on"
    assert d["scenario_options"]["bearing_variation"] == 5.0
    assert d["reward"] == "risk"
    assert d["reward_options"]["colreg"]["latch_range"] == 1500.0   # the COLREG term, resolved
    assert d["reward_options"]["risk"]["cpa_gate"] is True
    assert "alpha_x" in d["reward_options"]["qualitative"]
    assert d["config"]["max_episode_steps"] == 1500 and d["config"]["cte_scale"] == 1500.0
    plain = gym.make("colav/MovingObstacles-v0").unwrapped.config_dict()
    assert plain["reward_options"]["colreg"] is None and plain["scenario_options"] == {}
    with pytest.raises(ConfigError, match="valid keys"):
        make_from_config({**d, "scenaro": "head_on"})


def test_reward_options_config_sets_the_env_reward_config():
    env = gym.make("colav/HeadOn-v0", reward_options={"config": {"lam": 0.3}})
    assert env.unwrapped.config.reward.lam == 0.3
    assert env.unwrapped.reward_fn.config.lam == 0.3
