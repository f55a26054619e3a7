"""One definition of the per-episode statistics (colav.evaluation.records.episode_statistics).

``colav evaluate``, ``colav colreg-test``, the reward landscape and the training monitor
(:class:`colav.envs.wrappers.EpisodeStats`) all take their numbers from it. These tests check the
definition by hand on recorded episodes, and check that the monitor gives exactly the record's
numbers on the same episode: one that reaches the goal, one that ends in a collision, one that
is truncated and one that runs aground.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401  (registers the envs)
from colav.envs.wrappers import EPISODE_KEYS, EpisodeStats
from colav.evaluation.evaluate import episode_row
from colav.evaluation.records import (
    EpisodeRecord,
    episode_statistics,
    is_success,
    sample_statistics,
)
from colav.evaluation.rollout import record_episode
from colav.policies import resolve


class _LastInfo(gym.Wrapper):
    """Keeps the final ``info`` of the episode (what SB3's Monitor writes to the CSV)."""

    def step(self, action):
        out = self.env.step(action)
        self.last_info = out[-1]
        return out


# (env id, make kwargs, policy, seed, expected outcome)
EPISODES = {
    "goal": ("colav/HeadOn-v0", {}, "los", 0, "reached_goal"),
    "collision": ("colav/MovingObstacles-v0", {}, "los-path", 0, "collision"),
    "truncated": ("colav/HeadOn-v0", {"max_episode_steps": 60}, "hold_course", 1, "truncated"),
    "aground": ("colav/Froan-v0", {"scenario_options": {"traffic": False}}, "los", 0,
                "grounding"),
}


def _episode(name):
    env_id, kw, pol, seed, _ = EPISODES[name]
    env = _LastInfo(EpisodeStats(gym.make(env_id, **kw)))
    p, p_name = resolve(pol)
    rec = record_episode(env, p, seed=seed, policy_name=p_name)
    return rec, env.last_info


@pytest.fixture(scope="module", params=list(EPISODES))
def episode(request):
    rec, info = _episode(request.param)
    return request.param, rec, info


def test_the_seeded_episodes_end_as_intended(episode):
    name, rec, _ = episode
    st = episode_statistics(rec)
    assert st[EPISODES[name][4]]
    assert st["success"] == (name == "goal")


def test_monitor_columns_are_the_records_statistics(episode):
    """EpisodeStats and episode_statistics agree exactly on every monitor column."""
    name, rec, info = episode
    st = episode_statistics(rec)
    assert set(EPISODE_KEYS) <= set(info)
    for k in EPISODE_KEYS:
        want = st[k]
        if k in ("collision", "reached_goal"):
            want = int(want)
        if k == "min_obstacle_distance" and not math.isfinite(want):
            want = -1.0
        assert info[k] == want, (name, k)


def test_statistics_by_hand(episode):
    """The definition, from the record's arrays: mean and max |CTE| over all T+1 samples (the
    reset sample included), sums over the T steps, success = goal without collision."""
    name, rec, _ = episode
    st = episode_statistics(rec)
    T = rec.n_steps
    assert len(rec.cte) == len(rec.obstacle_dist) == T + 1 == len(rec.rewards) + 1
    assert st["steps"] == T == rec.outcome["steps"]
    assert st["mean_abs_cte"] == pytest.approx(sum(abs(e) for e in rec.cte) / (T + 1),
                                               rel=1e-12)
    assert st["max_abs_cte"] == max(abs(e) for e in rec.cte)
    assert st["progress"] == rec.progress[-1] == rec.outcome["progress"]
    assert st["return"] == pytest.approx(sum(rec.rewards), rel=1e-12, abs=1e-9)
    for k, v in rec.reward_terms.items():
        assert st[f"r_{k}"] == pytest.approx(sum(v), rel=1e-12, abs=1e-9)
    assert st["min_obstacle_distance"] == min(rec.obstacle_dist)
    assert st["success"] == (rec.outcome["reached_goal"] and not rec.outcome["collision"])
    assert st["grounding"] == (name == "aground")
    assert st["ship_collision"] == (st["collision"] and name != "aground")
    for k in ("mean_abs_cte", "return"):            # the record's outcome is the same number
        assert rec.outcome[k] == st[k]


def test_evaluate_row_is_the_rounded_statistics(episode):
    _, rec, _ = episode
    st, row = episode_statistics(rec), episode_row(rec)
    for k in ("success", "collision", "grounding", "ship_collision", "steps"):
        assert row[k] == st[k]
    assert row["mean_abs_cte"] == round(st["mean_abs_cte"], 2)
    assert row["max_abs_cte"] == round(st["max_abs_cte"], 2)
    assert row["return"] == round(st["return"], 3)


def test_record_round_trip_keeps_the_statistics(episode, tmp_path):
    _, rec, _ = episode
    back = EpisodeRecord.load(rec.save(tmp_path / "ep.npz"))
    a, b = episode_statistics(rec), episode_statistics(back)
    assert a.keys() == b.keys()
    assert all(a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k])) for k in a)


def test_success_needs_the_goal_without_a_collision():
    """The env can report goal and collision on the same step: that is not a success, in the
    statistics, the training logger and the training curves alike."""
    from colav.training.callbacks import _success_rate

    st = sample_statistics(cte=[0.0, 1.0], progress=[0.0, 1.0], rewards=[1.0],
                           reward_terms={}, collision=True, reached_goal=True)
    assert st["collision"] and st["reached_goal"] and not st["success"]
    assert is_success(True, False) and not is_success(False, False)
    assert is_success(np.array([1, 1, 0]), np.array([0, 1, 0])).tolist() == [True, False, False]
    eps = [{"reached_goal": 1.0, "collision": 1.0}, {"reached_goal": 1.0, "collision": 0.0}]
    assert _success_rate(eps) == 0.5


def test_training_curves_success_excludes_collisions(tmp_path):
    from colav.plotting.training_curves import seed_curves

    d = tmp_path / "run" / "monitor"
    d.mkdir(parents=True)
    rows = ["r,l,t,collision,reached_goal,progress"] + [
        f"0,100,{i},{c},1,1.0" for i, c in enumerate([1, 1, 0, 0], 1)]
    (d / "0.monitor.csv").write_text('#{"t_start": 0.0}\n' + "\n".join(rows) + "\n")
    c = seed_curves([tmp_path / "run"], np.array([100.0, 200.0, 300.0, 400.0]), window=1)
    assert c["reached_goal"][0].tolist() == [1.0, 1.0, 1.0, 1.0]
    assert c["success"][0].tolist() == [0.0, 0.0, 1.0, 1.0]
    assert c["to_half"][0] == 300.0
