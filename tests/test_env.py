"""Env contract tests, parametrised over the registry (HighwayEnv/Gymnasium style)."""

from __future__ import annotations

import multiprocessing as mp
import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import colav
from colav.config import ConfigError
from colav.envs.colav_env import ColavEnv

ENV_IDS = list(colav.ENV_IDS)


def rollout(env, seed, n=300, action_seed=123):
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs.copy()]
    rewards = []
    for _ in range(n):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        out.append(obs.copy())
        rewards.append(r)
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs.copy())
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_check_env(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=False)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_sb3_check_env(env_id):
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    env = gym.make(env_id)
    sb3.check_env(env.unwrapped, warn=True)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_identical_rollouts(env_id):
    a_obs, a_rew = rollout(gym.make(env_id), seed=7)
    b_obs, b_rew = rollout(gym.make(env_id), seed=7)
    assert np.array_equal(a_obs, b_obs)
    assert np.array_equal(a_rew, b_rew)
    # A different seed gives a different episode (the first observations may coincide when
    # the randomised traffic starts beyond sensor range, so compare the worlds and rollouts).
    a_env, c_env = gym.make(env_id), gym.make(env_id)
    a_env.reset(seed=7)
    c_env.reset(seed=8)
    wa, wc = a_env.unwrapped.world, c_env.unwrapped.world
    differs = (wa.own != wc.own or len(wa.ships) != len(wc.ships)
               or not np.array_equal(wa.ships.p0, wc.ships.p0)
               or not np.array_equal(wa.path.x_table, wc.path.x_table))
    assert differs


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_observation_inside_space_and_named(env_id):
    env = gym.make(env_id)
    obs, _ = rollout(env, seed=3, n=400)
    space = env.observation_space
    assert obs.dtype == np.float32
    assert all(space.contains(o) for o in obs)
    names = env.unwrapped.feature_names
    assert len(names) == space.shape[0] == 34
    assert names[:6] == ("surge", "sway", "yaw_rate", "cross_track_error", "heading_error",
                         "lookahead_heading_error")
    assert names[-1] == "lambda"


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_pickle_roundtrip_continues_identically(env_id):
    env = gym.make(env_id)
    env.reset(seed=11)
    for _ in range(20):
        env.step(np.array([1.0, 0.2], np.float32))
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(30):
        o1, r1, *_ = env.step(np.array([0.8, -0.3], np.float32))
        o2, r2, *_ = clone.step(np.array([0.8, -0.3], np.float32))
        assert np.array_equal(o1, o2) and r1 == r2


def _subprocess_rollout(env_id, queue):
    import colav  # noqa: F401

    obs, rew = rollout(gym.make(env_id), seed=5, n=50)
    queue.put((obs, rew))


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_runs_in_spawned_subprocess(env_id):
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_subprocess_rollout, args=(env_id, q))
    p.start()
    obs, rew = q.get(timeout=120)
    p.join(timeout=60)
    assert p.exitcode == 0
    ref_obs, ref_rew = rollout(gym.make(env_id), seed=5, n=50)
    assert np.array_equal(obs, ref_obs) and np.array_equal(rew, ref_rew)


@pytest.mark.parametrize("bad", [[np.nan, 0.0], [0.0, np.inf], [1.5, 0.0], [0.0, -1.01],
                                 [1.0], [[1.0, 0.0]]])
def test_bad_action_raises_and_keeps_state(bad):
    env = gym.make("colav/MovingObstacles-v0")
    env.reset(seed=0)
    env.step(np.array([1.0, 0.0], np.float32))
    before = env.unwrapped.world.own
    t_before = env.unwrapped.world.time
    with pytest.raises(ValueError):
        env.step(np.array(bad, dtype=np.float64))
    assert env.unwrapped.world.own == before
    assert env.unwrapped.world.time == t_before
    # Still usable, and identical to an env that never saw the bad action.
    ref = gym.make("colav/MovingObstacles-v0")
    ref.reset(seed=0)
    ref.step(np.array([1.0, 0.0], np.float32))
    o1, *_ = env.step(np.array([0.5, 0.5], np.float32))
    o2, *_ = ref.step(np.array([0.5, 0.5], np.float32))
    assert np.array_equal(o1, o2)


def test_unknown_override_key_lists_valid_keys():
    with pytest.raises(ConfigError) as exc:
        gym.make("colav/MovingObstacles-v0", sensr={"n_rays": 90})
    assert "sensor" in str(exc.value) and "valid keys" in str(exc.value)
    with pytest.raises(ConfigError) as exc:
        gym.make("colav/MovingObstacles-v0", sensor={"n_rayz": 90})
    assert "n_rays" in str(exc.value)


def test_override_changes_observation_size():
    env = gym.make("colav/MovingObstacles-v0", sensor={"n_sectors": 5})
    obs, _ = env.reset(seed=0)
    assert obs.shape == (6 + 3 * 5 + 1,)


def test_info_keys_and_termination_labels():
    env = gym.make("colav/MovingObstacles-v0")
    _, info = env.reset(seed=2)
    for key in ("collision", "progress", "cross_track_error", "goal_distance", "reward_terms"):
        assert key in info
    assert env.unwrapped.config.max_episode_steps == 2000   # the env's own step limit


def test_collision_terminates_and_is_geometric():
    """Drive straight into a circle placed on the own ship's bow: collision must terminate."""
    env = ColavEnv()
    env.reset(seed=0)
    w = env.world
    from colav.world.obstacles import StaticCircles, TargetShips

    w.ships = TargetShips.empty()
    ahead = (w.own.x + 200.0 * np.cos(w.own.psi), w.own.y + 200.0 * np.sin(w.own.psi))
    w.circles = StaticCircles(np.array([ahead]), np.array([50.0]))
    hit = False
    for _ in range(200):
        _, r, term, trunc, info = env.step(np.array([1.0, 0.0], np.float32))
        if term:
            hit = info["collision"]
            break
    assert hit
    assert r == env.config.reward.r_collision
    # The hull centre is still outside the circle (hull contact, not centre contact).
    d = np.hypot(w.own.x - ahead[0], w.own.y - ahead[1])
    assert 50.0 - 1e-6 < d <= 50.0 + env.config.vessel.hull_length


def test_goal_reached_terminates_with_los():
    from colav.policies import LOSPolicy

    env = ColavEnv(traffic={"n_static": 0, "n_moving": 0, "start_heading_spread": 0.0})
    obs, _ = env.reset(seed=4)
    pol = LOSPolicy()
    for _ in range(2000):
        obs, r, term, trunc, info = env.step(pol.act(obs))
        if term:
            break
    assert info["reached_goal"] and not info["collision"]
    assert info["goal_distance"] <= env.config.goal_radius
    assert info["progress"] > 0.95


def test_reset_is_fast_enough_to_matter():
    """Functional check of reset (no timing assertion: speed claims come from benchmarks/)."""
    env = gym.make("colav/MovingObstacles-v0")
    obs, info = env.reset(seed=0)
    w = env.unwrapped.world
    assert len(w.circles) == 10 and len(w.ships) == 17
    assert w.path.length > 5000
    assert not info["collision"]
