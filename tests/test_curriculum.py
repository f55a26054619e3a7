"""The training mixture (colav/Curriculum-v0) and the warm start of training from an agent."""

from __future__ import annotations

import math
from collections import Counter

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401
from colav.envs.curriculum import CurriculumScenario
from colav.envs.encounters import SPECS
from colav.envs.colav_env import EnvConfig


def test_component_frequencies_follow_weights():
    sc = CurriculumScenario(EnvConfig(), weights={"moving_obstacles": 1.0, "head_on": 3.0})
    rng = np.random.default_rng(0)
    counts = Counter()
    for _ in range(400):
        sc.build(rng, EnvConfig())
        counts[sc.last_component] += 1
    assert set(counts) == {"moving_obstacles", "head_on"}
    # Binomial(400, 0.75): mean 300, sd 8.7.
    assert 270 <= counts["head_on"] <= 330


def test_unknown_component_lists_valid_names():
    with pytest.raises(ValueError, match="crossing_port"):
        CurriculumScenario(EnvConfig(), weights={"head_onn": 1.0})
    with pytest.raises(ValueError):
        CurriculumScenario(EnvConfig(), weights={"head_on": -1.0})
    with pytest.raises(ValueError):
        CurriculumScenario(EnvConfig(), start_range=(1000.0, 2000.0))


def test_encounters_are_randomised_wider_than_the_suite():
    sc = CurriculumScenario(EnvConfig(), weights={"crossing_port": 1.0}, variation=15.0)
    rng = np.random.default_rng(1)
    spec = SPECS["crossing_port"]
    db, angles, ranges = [], [], []
    for _ in range(200):
        w = sc.build(rng, EnvConfig())
        p = sc.last_params
        db.append(p["bearing"] - spec.bearing)
        angles.append(p["path_angle"])
        ranges.append(p["start_range"])
        # The own ship starts at the origin heading along the rotated path.
        assert w.own.x == 0.0 and w.own.y == 0.0
        assert math.isclose(math.cos(w.own.psi), math.cos(math.radians(p["path_angle"])),
                            abs_tol=1e-9)
        # The TS starts at the drawn range and bearing relative to the own ship's heading.
        d = w.ships.position[0]
        assert math.isclose(float(np.hypot(*d)), p["start_range"], rel_tol=1e-9)
        rel = math.degrees(math.atan2(d[1], d[0])) - p["path_angle"]
        assert math.isclose((rel - p["bearing"] + 180) % 360 - 180, 0.0, abs_tol=1e-6)
    db = np.array(db)
    assert db.min() >= -15 and db.max() <= 15 and db.max() - db.min() > 20  # wider than +-5
    assert max(angles) - min(angles) > 300
    assert 1500 <= min(ranges) and max(ranges) <= 2500


def test_same_seed_same_episode():
    def run(seed):
        env = gym.make("colav/Curriculum-v0")
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(30):
            obs, *_ = env.step(np.array([1.0, 0.3]))
            out.append(obs)
        return np.array(out), env.unwrapped.scenario.last_component

    a, ca = run(7)
    b, cb = run(7)
    assert ca == cb and np.array_equal(a, b)
    comps = {run(s)[1] for s in range(12)}
    assert len(comps) >= 2


def test_warm_start_copies_the_actor(tmp_path):
    pytest.importorskip("stable_baselines3")
    import torch
    from stable_baselines3 import PPO

    from colav.agents import load_agent
    from colav.config import ConfigError
    from colav.training.ppo import warm_start

    env = gym.make("colav/MovingObstacles-v0")
    model = PPO("MlpPolicy", env, seed=0, device="cpu", policy_kwargs={
        "net_arch": {"pi": [64, 64], "vf": [64, 64]}, "activation_fn": torch.nn.Tanh})
    agent = load_agent("qualitative")
    rng = np.random.default_rng(0)
    obs = rng.uniform(env.observation_space.low, env.observation_space.high,
                      (300, 34)).astype(np.float32)
    before, _ = model.predict(obs, deterministic=True)
    assert np.max(np.abs(before - agent.act(obs))) > 0.1
    warm_start(model, "qualitative", -1.5)
    after, _ = model.predict(obs, deterministic=True)
    assert np.max(np.abs(after - agent.act(obs))) < 1e-5
    assert np.allclose(model.policy.log_std.detach().numpy(), -1.5)

    warm_start(model, "qualitative", -1.0, thrust_scale=0.25)
    scaled, _ = model.predict(obs, deterministic=True)
    raw = obs.astype(np.float64)
    for w, b in zip(agent.weights[:-1], agent.biases[:-1]):
        raw = np.tanh(raw @ w.T + b)
    raw = raw @ agent.weights[-1].T + agent.biases[-1]
    assert np.allclose(scaled[:, 0], np.clip(0.25 * raw[:, 0], -1, 1), atol=1e-5)
    assert np.allclose(scaled[:, 1], np.clip(raw[:, 1], -1, 1), atol=1e-5)

    small = PPO("MlpPolicy", env, seed=0, device="cpu",
                policy_kwargs={"net_arch": {"pi": [32, 32], "vf": [32, 32]}})
    with pytest.raises(ConfigError, match="shape"):
        warm_start(small, "qualitative", -1.0)
