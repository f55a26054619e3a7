"""EnvConfig.speed_reference (issue [2.7]): the U_ref feature and the speed-tracking path term."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401
from colav.config import ConfigError
from colav.envs.colav_env import ColavEnv, EnvConfig
from colav.rewards.base import (
    RewardConfig,
    path_reward,
    path_reward_tracking,
    speed_tracking_factor,
)
from colav.scenarios.mixed import part_options


def test_tracking_factor_hand_worked():
    # U_ref = 5 m/s: 4 and 6 m/s are both 1 m/s off, f = 1 - 1/5 = 0.8; at rest 0; 2 U_ref 0
    assert speed_tracking_factor(4.0, 5.0) == pytest.approx(0.8)
    assert speed_tracking_factor(6.0, 5.0) == pytest.approx(0.8)
    assert speed_tracking_factor(5.0, 5.0) == 1.0
    assert speed_tracking_factor(0.0, 5.0) == 0.0
    assert speed_tracking_factor(10.0, 5.0) == 0.0


def test_path_term_with_reference_hand_worked():
    cfg = RewardConfig()  # gamma_r = 1, gamma_e = 0.005 / m
    # on the path, heading error 0: (0.8 + 1)(1 + 1) - 1 = 2.6
    assert path_reward_tracking(4.0, 5.0, 0.0, 0.0, cfg) == pytest.approx(2.6)
    # 100 m off: (0.8 + 1)(exp(-0.5) + 1) - 1 = 1.8 x 1.6065306597 - 1 = 1.8917551875
    assert path_reward_tracking(6.0, 5.0, 0.0, 100.0, cfg) == pytest.approx(1.8917551875)
    # heading error 60 deg: (0.8 x 0.5 + 1)(2) - 1 = 1.8
    assert path_reward_tracking(4.0, 5.0, math.pi / 3, 0.0, cfg) == pytest.approx(1.8)
    # the thesis term at 6 m/s (U_max 10) would give (0.6 + 1) 2 - 1 = 2.2: faster pays there
    assert path_reward(6.0, 0.0, 0.0, cfg) == pytest.approx(2.2)


def test_reference_at_full_thrust_is_the_thesis_term_below_it():
    cfg = RewardConfig()
    u = np.linspace(0.0, 10.0, 41)
    he = np.linspace(-1.0, 1.0, 41)
    e = np.linspace(-300.0, 300.0, 41)
    np.testing.assert_allclose(path_reward_tracking(u, 10.0, he, e, cfg),
                               path_reward(u, he, e, cfg), rtol=0, atol=1e-12)


def test_option_off_is_the_thesis_observation():
    env = ColavEnv(scenario="mixed")
    obs, _ = env.reset(seed=0)
    assert obs.shape == (34,) and env.feature_names[-1] == "lambda"
    assert "speed_reference" not in env.feature_names
    with pytest.raises(ConfigError, match="speed_reference"):
        EnvConfig(speed_reference="yes")


def _slow_env(on: bool):
    return ColavEnv(scenario="mixed", scenario_options=part_options("slow"),
                    speed_reference=on)


def test_feature_and_reward_follow_the_episode_reference():
    on, off = _slow_env(True), _slow_env(False)
    o1, _ = on.reset(seed=3)
    o0, _ = off.reset(seed=3)
    u_ref = on.scenario.last_params["start_speed"]
    assert 3.0 <= u_ref <= 10.0 and on.world.speed_reference == u_ref
    assert on.observation_space.shape == (35,) and on.feature_names[-1] == "speed_reference"
    assert on.feature_names[:34] == off.feature_names
    assert o1[-1] == np.float32(u_ref / 10.0)
    assert np.array_equal(o1[:34], o0)  # the thesis observation is the prefix
    for a in ([1.0, 0.0], [0.0, 0.3], [0.2, -0.5]):
        o1, r1, *_, i1 = on.step(np.array(a))
        o0, r0, *_, i0 = off.step(np.array(a))
        assert np.array_equal(o1[:34], o0) and o1[-1] == np.float32(u_ref / 10.0)
        u = on.world.own.u
        he, e = on.nav.heading_error, on.nav.cross_track_error
        f = 1.0 - abs(u - u_ref) / u_ref
        expect = (f * math.cos(he) + 1.0) * (math.exp(-0.005 * abs(e)) + 1.0) - 1.0
        assert i1["reward_terms"]["path"] == pytest.approx(expect, rel=1e-12)
        thesis = (u / 10.0 * math.cos(he) + 1.0) * (math.exp(-0.005 * abs(e)) + 1.0) - 1.0
        assert i0["reward_terms"]["path"] == pytest.approx(thesis, rel=1e-12)
        lam = i1["reward_terms"]["lam"]
        assert r1 - r0 == pytest.approx(lam * (expect - thesis), abs=1e-9)


def test_parts_without_a_reference_use_full_thrust():
    env = ColavEnv(scenario="mixed", scenario_options=part_options("empty"),
                   speed_reference=True)
    obs, _ = env.reset(seed=1)
    assert env.world.speed_reference is None and obs[-1] == 1.0
    env = ColavEnv(scenario="moving_obstacles", speed_reference=True)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (35,) and obs[-1] == 1.0


def test_vector_env_equals_single_envs_with_the_reference():
    n, cfg = 3, {"max_episode_steps": 12, "speed_reference": True}
    opts = part_options("slow", w_random=1.0, w_empty=1.0)
    venv = gym.make_vec("colav/Mixed-v0", num_envs=n, config=cfg, scenario_options=opts)
    singles = [gym.make("colav/Mixed-v0", config=cfg, scenario_options=opts) for _ in range(n)]
    vobs, _ = venv.reset(seed=21)
    for i, env in enumerate(singles):
        obs, _ = env.reset(seed=21 + i)
        assert np.array_equal(vobs[i], obs)
    rng = np.random.default_rng(0)
    pending = np.zeros(n, bool)
    for _ in range(20):
        a = rng.uniform(-1, 1, (n, 2))
        a[:, 0] = np.abs(a[:, 0])
        vobs, vrew, vterm, vtrunc, _ = venv.step(a)
        for i, env in enumerate(singles):
            if pending[i]:
                obs, r = env.reset()[0], 0.0
            else:
                obs, r, *_ = env.step(a[i])
            assert np.array_equal(vobs[i], obs) and vrew[i] == r, i
        pending = vterm | vtrunc
    venv.close()
