"""The native vector env (issue [2.3]): every member equals the single env, bit for bit.

For every registered id, ``gym.make_vec(id, num_envs=N)`` seeded ``s`` is stepped side by side
with N single envs seeded ``s + i`` and given the same actions; every observation, reward,
termination, truncation and info value must be identical (``np.array_equal`` / ``==``), across
autoresets (a short step limit makes every member end and restart within the test).
"""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest

import colav  # noqa: F401
from colav.envs.vector_env import ColavVectorEnv
from colav.registration import env_ids

INFO_KEYS = ("collision", "reached_goal", "progress", "cross_track_error", "goal_distance",
             "time")


def _compare(vinfo, i, info):
    for k in INFO_KEYS:
        assert vinfo[k][i] == info[k], (k, i, vinfo[k][i], info[k])
    for k, v in info["reward_terms"].items():
        assert vinfo["reward_terms"][k][i] == v, (k, i)


def _lockstep(env_id, n, steps, seed, limit, mode="next_step", **kw):
    cfg = {"max_episode_steps": limit}
    venv = gym.make_vec(env_id, num_envs=n, config=cfg, autoreset_mode=mode, **kw)
    assert isinstance(venv, ColavVectorEnv)
    singles = [gym.make(env_id, config=cfg, **kw) for _ in range(n)]
    vobs, vinfo = venv.reset(seed=seed)
    for i, env in enumerate(singles):
        obs, info = env.reset(seed=seed + i)
        assert np.array_equal(vobs[i], obs)
        _compare(vinfo, i, info)
    rng = np.random.default_rng(seed)
    pending = np.zeros(n, bool)
    ends = 0
    for _ in range(steps):
        a = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        a[:, 0] = np.abs(a[:, 0])  # mostly forward, so that ships and land are met
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(a)
        for i, env in enumerate(singles):
            if pending[i]:  # next-step autoreset: this step restarts member i
                obs, info = env.reset()
                r, term, trunc = 0.0, False, False
            else:
                obs, r, term, trunc, info = env.step(a[i])
                if mode == "same_step" and (term or trunc):
                    assert np.array_equal(vinfo["final_obs"][i], obs)
                    _compare({k: np.array([vinfo["final_info"][i][k]]) for k in INFO_KEYS}
                             | {"reward_terms": {k: np.array([v]) for k, v in
                                                 vinfo["final_info"][i]["reward_terms"].items()}},
                             0, info)
                    ends += 1
                    obs, info = env.reset()
            assert np.array_equal(vobs[i], obs), (env_id, i)
            assert vrew[i] == r and vterm[i] == term and vtrunc[i] == trunc, (env_id, i)
            if mode != "same_step" or not (term or trunc):
                _compare(vinfo, i, info)
        if mode == "next_step":
            ends += int(pending.sum())
            pending = vterm | vtrunc
    venv.close()
    return ends


@pytest.mark.parametrize("env_id", env_ids())
def test_members_equal_single_envs(env_id):
    n = 3
    ends = _lockstep(env_id, n, steps=45, seed=11, limit=20)
    assert ends >= n  # every member ended and restarted at least once


def test_same_step_autoreset_equal_single_envs():
    assert _lockstep("colav/MovingObstacles-v0", 3, steps=30, seed=5, limit=12,
                     mode="same_step") >= 3
    assert _lockstep("colav/Froan-v0", 2, steps=20, seed=5, limit=9, mode="same_step") >= 2


def test_risk_and_colreg_term_members_equal_single_envs():
    _lockstep("colav/Curriculum-v0", 4, steps=40, seed=3, limit=300, reward="risk")
    _lockstep("colav/HeadOn-v0", 3, steps=40, seed=3, limit=300,
              reward_options={"colreg": {}})


def test_make_vec_modes_and_seeding():
    a = gym.make_vec("colav/HeadOn-v0", num_envs=2)
    b = gym.make_vec("colav/HeadOn-v0", num_envs=2, vectorization_mode="vector_entry_point")
    assert isinstance(a, ColavVectorEnv) and isinstance(b, ColavVectorEnv)
    oa, _ = a.reset(seed=7)
    ob, _ = b.reset(seed=[7, 8])
    assert np.array_equal(oa, ob)
    assert not np.array_equal(oa[0], oa[1])  # members are different episodes
    assert a.observation_space.shape == (2, 34) and a.action_space.shape == (2, 2)
    assert a.metadata["autoreset_mode"].name == "NEXT_STEP"


def test_bad_action_names_the_member_and_changes_nothing():
    venv = gym.make_vec("colav/MovingObstacles-v0", num_envs=4)
    venv.reset(seed=0)
    x0 = venv.sim.X.copy()
    a = np.zeros((4, 2))
    a[2, 1] = 1.5
    with pytest.raises(ValueError, match="env member 2"):
        venv.step(a)
    a[2, 1] = np.nan
    with pytest.raises(ValueError, match="env member 2"):
        venv.step(a)
    with pytest.raises(ValueError, match=r"\(4, 2\)"):
        venv.step(np.zeros((3, 2)))
    assert np.array_equal(venv.sim.X, x0)


def test_pickle_round_trip_continues_identically():
    venv = gym.make_vec("colav/Froan-v0", num_envs=2)
    venv.reset(seed=1)
    a = np.tile([0.8, 0.1], (2, 1))
    for _ in range(5):
        venv.step(a)
    clone = pickle.loads(pickle.dumps(venv))
    for _ in range(5):
        o1, r1, *_ = venv.step(a)
        o2, r2, *_ = clone.step(a)
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2)


def test_reset_mask_resets_only_masked_members():
    venv = gym.make_vec("colav/MovingObstacles-v0", num_envs=3)
    venv.reset(seed=0)
    for _ in range(3):
        venv.step(np.tile([1.0, 0.0], (3, 1)))
    before = venv.sim.X.copy()
    obs, info = venv.reset(seed=[None, 100, None], options={"reset_mask": [False, True, False]})
    single = gym.make("colav/MovingObstacles-v0")
    o1, _ = single.reset(seed=100)
    assert np.array_equal(obs[1], o1)
    assert np.array_equal(venv.sim.X[:, [0, 2]], before[:, [0, 2]])
    assert list(info["_progress"]) == [False, True, False]


def test_vector_api_conventions_and_determinism():
    """What Gymnasium's VectorEnv contract asks (there is no vector env checker in Gymnasium
    1.x): batched spaces contain what reset/step return, dtypes and shapes, info masks, and the
    same seed gives the same rollout."""
    runs = []
    for _ in range(2):
        venv = gym.make_vec("colav/Curriculum-v0", num_envs=5, config={"max_episode_steps": 15})
        venv.action_space.seed(3)
        obs, info = venv.reset(seed=42)
        assert obs.dtype == np.float32 and venv.observation_space.contains(obs)
        out = [obs]
        for _ in range(20):
            obs, rew, term, trunc, info = venv.step(venv.action_space.sample())
            assert venv.observation_space.contains(obs)
            assert rew.shape == (5,) and rew.dtype == np.float64
            assert term.dtype == bool and trunc.dtype == bool and term.shape == (5,)
            for k in INFO_KEYS:
                assert info[k].shape == (5,) and info["_" + k].all()
            out.append(obs)
        runs.append(np.array(out))
    assert np.array_equal(runs[0], runs[1])
