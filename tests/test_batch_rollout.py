"""record_episodes (the batched episode runner of colav benchmark) equals record_episode on the
single env, seed for seed and array for array."""

from __future__ import annotations

import numpy as np
import pytest

from colav.envs.colav_env import ColavEnv
from colav.evaluation.batch_rollout import record_episodes
from colav.evaluation.rollout import record_episode
from colav.policies import resolve
from colav.suites import case_env_kwargs, case_from_dict, find_case

_ARRAYS = ("t", "own", "actions", "rewards", "cte", "progress", "ship_pos", "ship_vel",
           "ship_heading", "ship_length", "ship_beam", "path", "circles", "obstacle_dist", "obs")

_CROSSING = case_from_dict({
    "suite": "test", "id": "two", "source": "hand-made",
    "targets": [{"course": 180.0, "speed_ratio": 1.0, "meet_time": 1.0},
                {"course": 270.0, "speed_ratio": 0.8, "meet_time": 1.3}]})


def _single(kwargs, policy, seeds, max_steps=None):
    env = ColavEnv(**kwargs)
    pol, name = resolve(policy)
    out = []
    for s in seeds:
        rec = record_episode(env, pol, seed=s, max_steps=max_steps, policy_name=name)
        rec.meta["scenario_params"] = dict(getattr(env.scenario, "last_params", {}) or {})
        out.append(rec)
    return out


def _equal(a, b):
    for k in _ARRAYS:
        x, y = getattr(a, k), getattr(b, k)
        assert x.shape == y.shape, k
        assert np.array_equal(x, y), k
    assert a.reward_terms.keys() == b.reward_terms.keys()
    for k in a.reward_terms:
        assert np.array_equal(a.reward_terms[k], b.reward_terms[k]), k
    assert a.meta == b.meta


@pytest.mark.parametrize("policy", ["hold_course", "starboard_early", "los", "los-path"])
def test_batched_records_equal_single_env(policy):
    kw = case_env_kwargs(_CROSSING, course_variation=3.0, range_variation=0.3)
    seeds = [0, 1, 5]
    got = record_episodes(kw, policy, seeds)
    ref = _single(kw, policy, seeds)
    assert [r.meta["seed"] for r in got] == seeds
    for a, b in zip(got, ref):
        _equal(a, b)
    # the variation drew different geometries: the members really differ
    assert len({r.meta["scenario_params"]["time_scale"] for r in got}) == 3


def test_batched_records_scenario_case_and_max_steps():
    kw = case_env_kwargs(find_case("thesis", "crossing_port"))
    got = record_episodes(kw, "stand_on_late_starboard", [3, 4], max_steps=60)
    ref = _single(kw, "stand_on_late_starboard", [3, 4], max_steps=60)
    for a, b in zip(got, ref):
        _equal(a, b)
        assert a.n_steps == 60 and a.outcome["truncated"]


def test_batched_records_shipped_agent():
    kw = case_env_kwargs(find_case("thesis", "head_on"))
    got = record_episodes(kw, "qualitative", [0, 1])
    ref = _single(kw, "qualitative", [0, 1])
    for a, b in zip(got, ref):
        _equal(a, b)
