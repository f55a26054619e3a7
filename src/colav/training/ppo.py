"""``train(config, out_dir)`` and ``resume(run_dir)``: SB3 PPO on colav envs.

Run directory (self-describing)::

    RUN/config.json            full config: train config, hyperparameters, env config, reward,
                               seed, colav/SB3/torch versions, git commit
    RUN/monitor/*.monitor.csv  one SB3 Monitor CSV per env rank and run segment, with the
                               colav episode statistics as extra columns
    RUN/tb/                    TensorBoard logs (SB3 scalars + colav/* statistics)
    RUN/checkpoints/ckpt_<steps>.zip   every checkpoint_freq env steps (atomic writes)
    RUN/final_model.zip        the trained model
    RUN/train.log              one progress line per rollout
    RUN/timing.json            wall time split: env stepping vs learning
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import platform
import subprocess
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import stable_baselines3
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

import colav
from colav.config import ConfigError, to_dict
from colav.envs.wrappers import EPISODE_KEYS, EpisodeStats
from colav.training.callbacks import ColavCallback, latest_checkpoint
from colav.training.config import TrainConfig, _policy_kwargs, load_hyperparams
from colav.training.vec_env import GroupedSubprocVecEnv

_PPO_KEYS = ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "learning_rate",
             "ent_coef", "vf_coef", "clip_range", "max_grad_norm", "use_sde", "sde_sample_freq")


def _make_env(env_id: str, reward: str, env_kwargs: dict, monitor_path: str):
    import colav  # noqa: F401  (registers envs in subprocesses)

    env = gym.make(env_id, reward=reward, **env_kwargs)
    env = EpisodeStats(env)
    return Monitor(env, monitor_path, info_keywords=EPISODE_KEYS)


def make_vec_env(cfg: TrainConfig, n_envs: int, run_dir: Path, segment: int):
    """Vectorised env; rank r writes monitor/rank<r>.s<segment>.monitor.csv."""
    mon = run_dir / "monitor"
    mon.mkdir(parents=True, exist_ok=True)
    fns = [functools.partial(_make_env, cfg.env_id, cfg.reward, dict(cfg.env_kwargs),
                             str(mon / f"rank{r}.s{segment}")) for r in range(n_envs)]
    kind = cfg.vec_env
    if kind == "auto":
        kind = "grouped" if (os.cpu_count() or 1) > 1 and n_envs > 1 else "dummy"
    if kind == "grouped":
        return GroupedSubprocVecEnv(fns)
    if kind == "subproc":
        return SubprocVecEnv(fns, start_method="forkserver")
    if kind == "dummy":
        return DummyVecEnv(fns)
    raise ConfigError(f"vec_env must be 'auto', 'grouped', 'subproc' or 'dummy', "
                      f"got {cfg.vec_env!r}")


def _git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _full_config(cfg: TrainConfig, hp: dict) -> dict:
    env = gym.make(cfg.env_id, reward=cfg.reward, **cfg.env_kwargs)
    env_cfg = to_dict(env.unwrapped.config)
    reward_fn = env.unwrapped.reward_fn
    reward_cfg = {k: to_dict(v) for k, v in vars(reward_fn).items()
                  if dataclasses.is_dataclass(v)}
    env.close()
    return {
        "train": dataclasses.asdict(cfg),
        "hyperparams": hp,
        "env_config": env_cfg,
        "reward": {"name": cfg.reward, **reward_cfg},
        "versions": {"colav": colav.__version__, "stable_baselines3": stable_baselines3.__version__,
                     "torch": torch.__version__, "numpy": np.__version__,
                     "python": platform.python_version()},
        "git_commit": _git_commit(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }


def _learn(model, cb: ColavCallback, total: int, run_dir: Path, reset: bool) -> Path:
    t0 = time.perf_counter()
    model.learn(total_timesteps=total if reset else max(0, total - model.num_timesteps),
                callback=cb, reset_num_timesteps=reset, tb_log_name="ppo",
                progress_bar=False)
    wall = time.perf_counter() - t0
    final = run_dir / "final_model.zip"
    tmp = run_dir / ".final_model.tmp.zip"
    model.save(tmp)
    os.replace(tmp, final)
    timing_path = run_dir / "timing.json"
    timing = json.loads(timing_path.read_text()) if timing_path.exists() else {"segments": []}
    timing["segments"].append({"wall_s": wall, "env_s": cb.t_collect, "learn_s": cb.t_learn,
                               "steps_end": int(model.num_timesteps),
                               "episodes": cb.n_episodes,
                               "stopped_by_rule": cb.stopped_by_rule})
    timing_path.write_text(json.dumps(timing, indent=2))
    return final


def warm_start(model: PPO, init_policy: str, log_std: float,
               thrust_scale: float = 1.0) -> None:
    """Copy the actor weights of a :class:`colav.agents.NumpyPolicy` into ``model``'s policy.

    ``init_policy`` is a shipped agent name or a directory with ``policy.npz``. The layer
    shapes must match the model's (``policy_net`` Linear layers, then ``action_net``); the
    critic keeps its fresh initialisation and ``log_std`` is set to ``log_std``. The thrust
    output (row 0 of the action head) is multiplied by ``thrust_scale``.
    """
    import torch.nn as nn

    from colav.agents import load_agent

    agent = load_agent(init_policy)
    pol = model.policy
    layers = [m for m in pol.mlp_extractor.policy_net if isinstance(m, nn.Linear)]
    layers.append(pol.action_net)
    if len(layers) != len(agent.weights):
        raise ConfigError(f"init_policy {init_policy!r} has {len(agent.weights)} layers, the "
                          f"model's actor {len(layers)}")
    with torch.no_grad():
        for layer, w, b in zip(layers, agent.weights, agent.biases):
            if tuple(layer.weight.shape) != w.shape:
                raise ConfigError(f"init_policy {init_policy!r}: layer shape {w.shape} does not "
                                  f"match the model's {tuple(layer.weight.shape)}")
            layer.weight.copy_(torch.as_tensor(w, dtype=layer.weight.dtype))
            layer.bias.copy_(torch.as_tensor(b, dtype=layer.bias.dtype))
        pol.action_net.weight[0].mul_(float(thrust_scale))
        pol.action_net.bias[0].mul_(float(thrust_scale))
        pol.log_std.fill_(float(log_std))


def _init_model_path(init_model: str) -> Path:
    """``init_model`` as a Path; :class:`~colav.config.ConfigError` if it is not a file."""
    path = Path(init_model)
    if not path.is_file():
        raise ConfigError(f"init_model {init_model!r}: no such file (expected an SB3 PPO .zip, "
                          f"e.g. RUN/final_model.zip or RUN/checkpoints/ckpt_N.zip)")
    return path


def warm_start_model(model: PPO, init_model: str) -> None:
    """Copy the whole policy (actor, critic, action log std) of the SB3 PPO checkpoint
    ``init_model`` into ``model``; the optimizer keeps its fresh state.

    Raises :class:`~colav.config.ConfigError` when the file is missing or its network does not
    match the model's (e.g. another ``policy_kwargs``).
    """
    src = PPO.load(_init_model_path(init_model), device="cpu").policy.state_dict()
    dst = model.policy.state_dict()
    diff = sorted(k for k in set(src) | set(dst)
                  if k not in src or k not in dst or src[k].shape != dst[k].shape)
    if diff:
        raise ConfigError(f"init_model {init_model!r}: network does not match the model's "
                          f"(parameters {', '.join(diff[:6])})")
    model.policy.load_state_dict(src)


def train(cfg: TrainConfig, out_dir) -> Path:
    """Train a PPO agent; returns the run directory. Refuses to overwrite an existing run."""
    run_dir = Path(out_dir)
    if cfg.init_policy is not None and cfg.init_model is not None:
        raise ConfigError("init_policy and init_model are exclusive: give one warm start")
    if cfg.init_model is not None:
        _init_model_path(cfg.init_model)  # fail before anything is written
    if (run_dir / "config.json").exists():
        raise FileExistsError(f"{run_dir} already holds a run; use resume() / --resume, or "
                              f"choose another --out")
    run_dir.mkdir(parents=True, exist_ok=True)
    hp = load_hyperparams(cfg.hyperparams, cfg.env_id)
    n_envs = int(cfg.n_envs or hp.get("n_envs", 8))
    total = int(cfg.total_timesteps or hp.get("n_timesteps", 1_000_000))
    cfg = dataclasses.replace(cfg, n_envs=n_envs, total_timesteps=total)
    full = _full_config(cfg, hp)
    (run_dir / "config.json").write_text(json.dumps(full, indent=2, default=str))
    torch.set_num_threads(cfg.torch_threads)
    set_random_seed(cfg.seed)
    venv = make_vec_env(cfg, n_envs, run_dir, segment=0)
    kwargs = {k: hp[k] for k in _PPO_KEYS if k in hp}
    policy_kwargs = _policy_kwargs(hp["policy_kwargs"]) if "policy_kwargs" in hp else None
    model = PPO(hp.get("policy", "MlpPolicy"), venv, seed=cfg.seed, device="cpu",
                tensorboard_log=str(run_dir / "tb"), policy_kwargs=policy_kwargs, verbose=0,
                **kwargs)
    if cfg.init_policy is not None:
        warm_start(model, cfg.init_policy, cfg.init_log_std, cfg.init_thrust_scale)
    if cfg.init_model is not None:
        warm_start_model(model, cfg.init_model)
    cb = ColavCallback(run_dir, total, cfg.checkpoint_freq, cfg.progress_bar, cfg.stop_rule,
                       cfg.stop_window, cfg.plateau_tol)
    try:
        _learn(model, cb, total, run_dir, reset=True)
    finally:
        venv.close()
    return run_dir


def resume(run_dir, total_timesteps: int | None = None) -> Path:
    """Continue the run in ``run_dir`` from its latest checkpoint to its total_timesteps.

    The checkpoint restores the policy, the optimizer state and the step counter. Training
    steps after that checkpoint (at most one checkpoint interval) are redone. A larger
    ``total_timesteps`` extends the run (written to its config.json); the env workers are
    re-seeded at the resume step, so an extended run is not bit-identical to one started
    with the larger budget.
    """
    run_dir = Path(run_dir)
    cfg_path = run_dir / "config.json"
    if not cfg_path.exists():
        raise FileNotFoundError(f"{run_dir} is not a colav run directory (no config.json)")
    full = json.loads(cfg_path.read_text())
    tc = dict(full["train"])
    if total_timesteps is not None:
        if int(total_timesteps) < int(tc["total_timesteps"]):
            raise ConfigError(f"--steps {total_timesteps} is below the run's total "
                              f"{tc['total_timesteps']}; a run can only be extended")
        tc["total_timesteps"] = int(total_timesteps)
        full["train"] = tc
        cfg_path.write_text(json.dumps(full, indent=2, default=str))
    cfg = TrainConfig(**tc)
    ckpt = latest_checkpoint(run_dir)
    if ckpt is None:
        raise FileNotFoundError(f"{run_dir}: no checkpoint to resume from; start a new run")
    segment = len(list((run_dir / "monitor").glob("rank0.s*.monitor.csv")))
    torch.set_num_threads(cfg.torch_threads)
    model = PPO.load(ckpt, device="cpu")
    set_random_seed(cfg.seed + model.num_timesteps)
    venv = make_vec_env(cfg, int(cfg.n_envs), run_dir, segment=segment)
    venv.seed(cfg.seed + model.num_timesteps)
    model.set_env(venv)
    model.tensorboard_log = str(run_dir / "tb")
    cb = ColavCallback(run_dir, int(cfg.total_timesteps), cfg.checkpoint_freq, cfg.progress_bar,
                       cfg.stop_rule, cfg.stop_window, cfg.plateau_tol)
    with open(run_dir / "train.log", "a", encoding="utf-8") as fh:
        fh.write(f"resumed from {ckpt.name} at {model.num_timesteps} steps\n")
    try:
        _learn(model, cb, int(cfg.total_timesteps), run_dir, reset=False)
    finally:
        venv.close()
    return run_dir
