"""colav.training.multi_vec: parameter-shared multi-ship training (issue [2.6], part 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from colav.config import ConfigError  # noqa: E402
from colav.envs.wrappers import EPISODE_KEYS  # noqa: E402
from colav.multi.core import MultiShipCore  # noqa: E402
from colav.training.multi_vec import (  # noqa: E402
    MaskedRolloutBuffer,
    MultiSeatVecEnv,
    MultiTrainConfig,
)

FULL = np.array([1.0, 0.0])
# three ships close to a small crossing area: ship 0 of seed 3 reaches its goal after 39
# steps at full thrust, the others sail on (a seat that ends before its scene)
SHORT = {"n_ships": 3, "scenario_options": {"start_distance": (150.0, 600.0),
                                            "after_meeting": 100.0}}


def _actions(n, steps, seed=0):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1.0, 1.0, (steps, n, 2))
    a[..., 0] = np.abs(a[..., 0])  # mostly ahead: the ships move
    return a


def test_spaces_shapes_dtypes_and_done_infos():
    venv = MultiSeatVecEnv(2, SHORT)
    assert venv.num_envs == 6 and venv.M == 2 and venv.L == 3
    assert venv.observation_space == venv.template.observation_space
    assert venv.action_space == venv.template.action_space
    venv.seed(3)
    obs = venv.reset()
    assert obs.shape == (6, *venv.observation_space.shape) and obs.dtype == np.float32
    dones_seen = 0
    for _ in range(45):
        obs, rew, done, infos = venv.step(np.tile(FULL, (6, 1)))
        assert obs.shape == (6, 34) and obs.dtype == np.float32
        assert rew.shape == (6,) and rew.dtype == np.float32
        assert done.shape == (6,) and done.dtype == bool
        assert isinstance(infos, list) and len(infos) == 6
        assert np.all(np.isfinite(obs)) and venv.observation_space.contains(obs[0])
        for i in np.flatnonzero(done):
            dones_seen += 1
            assert infos[i]["terminal_observation"].shape == (34,)
            assert "TimeLimit.truncated" in infos[i]
            assert set(EPISODE_KEYS) <= set(infos[i])
            assert set(infos[i]["episode"]) == {"r", "l", "t"}
    assert dones_seen >= 1  # seat 0 of scene 0 (seed 3) reached its goal
    # action outside the box is clipped (as SB3's own policies clip), not an error
    venv.step(np.full((6, 2), 5.0))


def test_slot_equals_the_cores_seat_for_a_fixed_action_sequence():
    acts = _actions(6, 30, seed=1)
    venv = MultiSeatVecEnv(2, SHORT)
    venv.seed(10)
    vobs = [venv.reset()]
    vrew = []
    for a in acts:
        o, r, d, _ = venv.step(a)
        vobs.append(o)
        vrew.append(r)
    for r, seed in enumerate((10, 11)):  # scene r is seeded seed + r
        core = MultiShipCore(judge=False, **SHORT)
        o, _ = core.reset(seed=seed)
        assert np.array_equal(vobs[0][3 * r:3 * r + 3], o)
        for t, a in enumerate(acts):
            o, rw, *_ = core.step_arrays(a[3 * r:3 * r + 3])
            assert np.array_equal(vobs[t + 1][3 * r:3 * r + 3], o)
            assert np.array_equal(vrew[t][3 * r:3 * r + 3], rw.astype(np.float32))


def test_same_seed_same_steps_other_seed_other_steps():
    acts = _actions(8, 25, seed=2)

    def run(seed):
        venv = MultiSeatVecEnv(2, {"n_ships": 4})
        venv.seed(seed)
        out = [venv.reset()]
        for a in acts:
            out.append(venv.step(a)[0])
        return np.stack(out)

    a, b, c = run(4), run(4), run(5)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def _play(ended, steps, seed=3):
    venv = MultiSeatVecEnv(1, SHORT, ended=ended)
    venv.seed(seed)
    venv.reset()
    log = []
    for _ in range(steps):
        obs, rew, done, infos = venv.step(np.tile(FULL, (3, 1)))
        log.append((obs, rew, done, infos, venv.valid.copy()))
    return venv, log


def test_mask_mode_gives_the_cores_own_episodes_with_ghost_steps():
    venv, log = _play("mask", 60)
    core = MultiShipCore(judge=False, **SHORT)
    core.reset(seed=3)
    sums = np.zeros(3)
    ends = {}
    for t in range(60):
        _, rw, te, tr, info = core.step_arrays(np.tile(FULL, (3, 1)))
        sums += rw
        for k in np.flatnonzero(te | tr):
            ends[k] = (t + 1, sums[k], bool(info["reached_goal"][k]),
                           float(info["progress"][k]))
    assert ends[0][0] == 39 and ends[0][2]  # seat 0: its goal at step 39
    assert 1 not in ends and 2 not in ends  # the others still sail at step 60
    ep = log[38][3][0]
    assert log[38][2][0] and ep["episode"]["l"] == 39 and ep["reached_goal"] == 1
    assert ep["episode"]["r"] == pytest.approx(ends[0][1], abs=1e-5)
    assert ep["TimeLimit.truncated"] is False and ep["progress"] == ends[0][3]
    # afterwards slot 0 is a ghost: not valid, reward 0, not done; the others stay real
    for obs, rew, done, infos, valid in log[39:]:
        assert not valid[0] and valid[1] and valid[2]
        assert rew[0] == 0.0 and not done.any() and infos[0] == {}
    assert venv.ghost_steps == 60 - 39
    assert venv.real_steps == 3 * 60 - venv.ghost_steps
    assert venv.ghost_share == pytest.approx(21 / 180)


def test_mask_mode_ends_ghosts_when_the_scene_resets():
    venv = MultiSeatVecEnv(1, {"n_ships": 2, "max_episode_steps": 4})
    venv.seed(0)
    venv.reset()
    core = venv.cores[0]
    venv.step(np.tile(FULL, (2, 1)))
    # seat 0 ends early (as a goal would, by hand), seat 1 runs to the step limit of 4
    core.active[core.learner_members[0]] = False
    venv._live[0] = False
    out = [venv.step(np.tile(FULL, (2, 1))) for _ in range(3)]
    obs, rew, done, infos = out[-1]
    assert done.tolist() == [True, True]
    assert infos[0] == {"terminal_observation": infos[0]["terminal_observation"],
                        "ghost": True, "TimeLimit.truncated": False}
    assert infos[1]["TimeLimit.truncated"] is True and infos[1]["episode"]["l"] == 4
    assert venv.valid.tolist() == [False, True]
    assert venv._live.all() and venv._t.tolist() == [0, 0]  # a new scene


def test_scene_mode_truncates_the_others_and_resets():
    venv, log = _play("scene", 40)
    obs, rew, done, infos, valid = log[38]
    assert done.tolist() == [True, True, True] and valid.all()
    assert infos[0]["reached_goal"] == 1 and infos[0]["TimeLimit.truncated"] is False
    for k in (1, 2):
        assert infos[k]["TimeLimit.truncated"] is True and infos[k]["collision"] == 0
        assert infos[k]["episode"]["l"] == 39 and infos[k]["reached_goal"] == 0
    # the scene was reset: the next observations are the core's new episode's
    core = MultiShipCore(judge=False, **SHORT)
    core.reset(seed=3)
    for _ in range(39):
        core.step_arrays(np.tile(FULL, (3, 1)))
    o, _ = core.reset()
    assert np.array_equal(obs, o)
    assert venv.ghost_steps == 0


def test_masked_buffer_trains_on_real_transitions_only():
    import gymnasium as gym

    n_steps, n_envs = 4, 3
    obs_space = gym.spaces.Box(-1e9, 1e9, (1,), np.float32)
    act_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    buf = MaskedRolloutBuffer(n_steps, obs_space, act_space, device="cpu", n_envs=n_envs)

    class Src:
        valid = np.ones(n_envs, bool)

    buf.source = Src
    import torch

    for t in range(n_steps):
        Src.valid = np.array([True, t < 2, t != 3])
        obs = np.array([[100 * t + e] for e in range(n_envs)], np.float32)
        buf.add(obs, np.zeros((n_envs, 2)), np.zeros(n_envs), np.zeros(n_envs, bool),
                torch.zeros(n_envs), torch.zeros(n_envs))
    buf.compute_returns_and_advantage(torch.zeros(n_envs), np.zeros(n_envs, bool))
    seen = [float(v) for b in buf.get(batch_size=2) for v in b.observations[:, 0]]
    expect = [100 * t + e for t in range(n_steps) for e in range(n_envs)
              if (e == 0) or (e == 1 and t < 2) or (e == 2 and t != 3)]
    assert sorted(seen) == sorted(expect) and len(seen) == 4 + 2 + 3


def test_multi_config_is_checked():
    with pytest.raises(ConfigError, match="ended"):
        MultiTrainConfig(ended="drop")
    with pytest.raises(ConfigError, match="scenes"):
        MultiTrainConfig(scenes=0)
    with pytest.raises(ConfigError, match="ended"):
        MultiSeatVecEnv(1, ended="x")
    with pytest.raises(ConfigError, match="learner"):
        MultiSeatVecEnv(1, {"n_ships": 2, "roles": ["hold_course", "hold_course"]})


def test_fixed_roles_leave_fewer_slots():
    venv = MultiSeatVecEnv(2, {"n_ships": 3, "roles": ["learner", "hold_course", "learner"]})
    assert venv.L == 2 and venv.num_envs == 4
    venv.seed(0)
    assert venv.reset().shape == (4, 34)


@pytest.mark.slow
def test_multi_agent_train_writes_checkpoints_resumes_and_ships(tmp_path):
    import argparse

    from colav.commands.train import add_parser
    from colav.training.multi_vec import resume_multi
    from colav.training.ship import ship

    parser = argparse.ArgumentParser()
    add_parser(parser.add_subparsers())
    run = tmp_path / "m"
    args = parser.parse_args(["train", "--multi-agent", "--ships", "2", "--scenes", "2",
                              "--hyperparams", "thesis-batched", "--steps", "300",
                              "--checkpoint-freq", "256", "--no-progress", "--out", str(run)])
    assert args.func(args) == 0
    full = json.loads((run / "config.json").read_text())
    assert full["multi"]["scenes"] == 2 and full["multi"]["learners"] == 2
    assert full["train"]["n_envs"] == 4 and full["train"]["total_timesteps"] == 512
    assert full["hyperparams"]["n_steps"] == 128
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == ["ckpt_256.zip",
                                                                        "ckpt_512.zip"]
    assert len(list((run / "monitor").glob("rank*.s0.monitor.csv"))) == 4
    from stable_baselines3 import PPO

    m = PPO.load(run / "final_model.zip", device="cpu")
    assert m.num_timesteps == 512 and m.rollout_buffer_class is MaskedRolloutBuffer
    # resume extends the run by one update of 4 x 128 slot steps
    resume_multi(run, 1000)
    m = PPO.load(run / "final_model.zip", device="cpu")
    assert m.num_timesteps == 1024
    assert len(list((run / "monitor").glob("rank*.s1.monitor.csv"))) == 4
    assert "resumed from final_model.zip at 512 steps" in (run / "train.log").read_text()
    from colav.training.ppo import RunFinishedError

    with pytest.raises(RunFinishedError):
        resume_multi(run)
    # the policy runs in the single-agent env and ships as a policy.npz agent
    from colav.agents import load_agent
    from colav.training.ppo import make_env_from_config

    env = make_env_from_config(run)
    obs, _ = env.reset(seed=0)
    agent_dir = ship(run, "multi_test", to=tmp_path / "agents")
    assert (agent_dir / "policy.npz").exists()
    pol = load_agent(str(agent_dir))
    a = pol.act(obs)
    assert a.shape == (2,) and np.all(np.abs(a) <= 1.0)
    env.step(a)


def test_cli_options_make_the_multi_config():
    import argparse

    from colav.commands.train import _multi_config, add_parser

    parser = argparse.ArgumentParser()
    add_parser(parser.add_subparsers())

    def cfg(*extra):
        return _multi_config(parser.parse_args(["train", "--multi-agent", "--out", "x",
                                                *extra]))

    assert cfg() == MultiTrainConfig(n_ships=4)
    c = cfg("--roles", "learner, hold_course,learner", "--scenes", "3", "--ended", "scene")
    assert c.n_ships == 3 and c.roles == ("learner", "hold_course", "learner")
    assert c.scenes == 3 and c.ended == "scene"
    assert cfg("--roles", "learner", "--ships", "2").roles == ("learner", "learner")
    c = cfg("--multi-options", '{"offset_std": 100.0}')
    assert c.core_kwargs()["scenario_options"] == {"offset_std": 100.0}
    with pytest.raises(ConfigError, match="--multi-options"):
        cfg("--multi-options", "{bad")
    with pytest.raises(ConfigError, match="--ships"):
        cfg("--multi-scenario", "coastal", "--roles", "learner")
