"""numpy inference of exported policies matches SB3's deterministic predict."""

from __future__ import annotations

import numpy as np
import pytest

from colav.agents import NumpyPolicy, available_agents, load_agent


def test_numpy_policy_matches_sb3_predict(tmp_path):
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from stable_baselines3 import PPO

    import colav  # noqa: F401
    from colav.training.export import export_model

    env = gym.make("colav/MovingObstacles-v0")
    model = PPO("MlpPolicy", env, seed=0, device="cpu", policy_kwargs={
        "net_arch": {"pi": [64, 64], "vf": [64, 64]}})
    # Perturb the weights so the test does not pass on a near-zero initial action head.
    import torch

    with torch.no_grad():
        for p in model.policy.parameters():
            p.add_(0.3 * torch.randn_like(p))
    model.save(tmp_path / "m.zip")
    d = export_model(tmp_path / "m.zip", tmp_path / "agent", {"name": "test"})
    pol = load_agent(str(d))
    rng = np.random.default_rng(0)
    obs = rng.uniform(env.observation_space.low, env.observation_space.high,
                      (500, 34)).astype(np.float32)
    ref, _ = model.predict(obs, deterministic=True)
    got = pol.act(obs)
    assert np.max(np.abs(ref - got)) < 1e-5
    assert np.any(np.abs(got) == 1.0) and np.any(np.abs(got) < 0.99)  # clipping exercised
    assert pol.meta["name"] == "test"


def test_numpy_policy_validates():
    pol = NumpyPolicy([np.eye(3)], [np.zeros(3)])
    with pytest.raises(ValueError):
        pol.act(np.zeros(4))
    with pytest.raises(FileNotFoundError, match="shipped agents"):
        load_agent("no-such-agent")
    assert isinstance(available_agents(), list)


@pytest.mark.parametrize("name", ["qualitative", "risk"])
def test_shipped_agents_load_and_act_without_torch(name, monkeypatch):
    import sys

    import colav

    monkeypatch.setitem(sys.modules, "torch", None)  # inference must not need torch
    pol = colav.load_agent(name)
    assert pol.meta["reward"] == name
    assert pol.meta["command"].startswith("colav train --reward " + name)
    assert pol.meta["training"]["steps"] >= 1_000_000
    obs = np.random.default_rng(0).uniform(-1, 1, (8, 34)).astype(np.float32)
    a = pol.act(obs)
    assert a.shape == (8, 2) and np.all(np.abs(a) <= 1.0)
    assert np.array_equal(pol.act(obs[3]), a[3])


@pytest.mark.parametrize("name", ["qualitative", "risk"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_shipped_agents_give_way_to_starboard_head_on(name, seed):
    """Head-on (rule 14) the shipped agents alter course to starboard and pass port to port,
    without contact. Holding course (course change 0) or a wrong-way agent (yaw output
    negated: about 105 deg to port, starboard-to-starboard) fails this."""
    import gymnasium as gym

    import colav
    from colav.colregs.judge import judge_episode
    from colav.evaluation import record_episode

    env = gym.make("colav/HeadOn-v0")
    (v,) = judge_episode(record_episode(env, colav.load_agent(name), seed=seed))
    assert v.situation == "head_on"
    assert v.course_change > 30.0 and v.course_change_direction == "starboard"
    assert v.passing_side == "port"
    assert not v.violations["collision"] and v.clearance > 0
