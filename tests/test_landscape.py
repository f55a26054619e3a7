"""colav reward-landscape: returns of scripted manoeuvres are the env's own episode returns."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401
from colav.evaluation.landscape import manoeuvre_returns, markdown
from colav.policies import make_scripted


def test_rows_match_a_direct_rollout_and_rank_by_return():
    rows = manoeuvre_returns(rewards=("qualitative",), scenarios=("crossing_starboard",),
                             policies=("starboard_early", "port_early"), episodes=2, seed=3)
    assert [r["policy"] for r in rows] == ["starboard_early", "port_early"]
    # Independent rollout: step the env by hand and sum the rewards.
    env = gym.make("colav/CrossingStarboard-v0", reward="qualitative")
    rets = []
    for ep in range(2):
        pol = make_scripted("starboard_early")
        pol.reset(env)
        obs, _ = env.reset(seed=3 + ep)
        total, done = 0.0, False
        while not done:
            obs, r, term, trunc, _ = env.step(pol.act(obs))
            total += r
            done = term or trunc
        rets.append(total)
    assert rows[0]["return_mean"] == pytest.approx(np.mean(rets), rel=1e-9)
    assert rows[0]["thesis_success"] == 1.0 and rows[1]["thesis_success"] == 0.0
    best = max(rows, key=lambda r: r["return_mean"])
    assert best["rank"] == 1 and sorted(r["rank"] for r in rows) == [1, 2]
    assert "starboard_early" in markdown(rows)


def test_bad_arguments():
    with pytest.raises(ValueError, match="head_on"):
        manoeuvre_returns(scenarios=("head_onn",), episodes=1)
    with pytest.raises(ValueError):
        manoeuvre_returns(episodes=0)


def test_reward_options_and_agent_policies():
    kw = dict(rewards=("qualitative",), scenarios=("head_on",), episodes=1, seed=0)
    base = manoeuvre_returns(policies=("late_small_turn", "qualitative"), **kw)
    assert [r["policy"] for r in base] == ["late_small_turn", "qualitative"]
    # A late, small turn passes close: a 10x larger dynamic-penalty scale must cost more.
    harsh = manoeuvre_returns(policies=("late_small_turn",),
                              reward_options={"qualitative": {"alpha_x": 750.0}}, **kw)
    assert harsh[0]["return_mean"] < base[0]["return_mean"] - 1.0
