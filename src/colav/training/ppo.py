"""``train(config, out_dir)`` and ``resume(run_dir)``: SB3 PPO on colav envs.

Run directory (self-describing)::

    RUN/config.json            full config: train config, hyperparameters, env config, reward
                               with its resolved options, seed, colav/SB3/torch versions, git
                               commit; make_env_from_config rebuilds the env from it alone
    RUN/monitor/*.monitor.csv  one SB3 Monitor CSV per env rank and run segment, with the
                               colav episode statistics as extra columns
    RUN/tb/                    TensorBoard logs (SB3 scalars + colav/* statistics)
    RUN/checkpoints/ckpt_<steps>.zip   every checkpoint_freq env steps (atomic writes)
    RUN/final_model.zip        the trained model
    RUN/train.log              one progress line per rollout
    RUN/timing.json            wall time split: env stepping vs learning
    RUN/discarded/attempt<k>/  monitor, TensorBoard and log files of an attempt that died
                               before its first checkpoint and was restarted
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
import platform
import shutil
import subprocess
import sys
import time
import warnings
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
from colav.training.callbacks import ColavCallback, checkpoints
from colav.training.config import (
    TrainConfig,
    _policy_kwargs,
    check_count,
    load_hyperparams,
)
from colav.training.vec_env import GroupedSubprocVecEnv


class RunFinishedError(RuntimeError):
    """:func:`resume` of a run whose final model already reached its total: nothing was
    written. Extend the run with a larger ``total_timesteps`` instead."""


class CheckpointWarning(UserWarning):
    """A checkpoint (or final model) of a run could not be read and was skipped."""


def _say(msg: str, run_dir: Path | None = None) -> None:
    """A message for the user: on stderr, and as a line of the run's train.log."""
    print(f"colav train: {msg}", file=sys.stderr, flush=True)
    if run_dir is not None and run_dir.is_dir():
        with open(run_dir / "train.log", "a", encoding="utf-8") as fh:
            fh.write(msg + "\n")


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
    kind = cfg.vec_env
    if kind in ("auto", "native"):
        from colav.training.sb3_vec import SB3ColavVecEnv

        return SB3ColavVecEnv(cfg.env_id, n_envs,
                              monitor_paths=[str(mon / f"rank{r}.s{segment}")
                                             for r in range(n_envs)],
                              reward=cfg.reward, **dict(cfg.env_kwargs))
    fns = [functools.partial(_make_env, cfg.env_id, cfg.reward, dict(cfg.env_kwargs),
                             str(mon / f"rank{r}.s{segment}")) for r in range(n_envs)]
    if kind == "grouped":
        return GroupedSubprocVecEnv(fns)
    if kind == "subproc":
        return SubprocVecEnv(fns, start_method="forkserver")
    if kind == "dummy":
        return DummyVecEnv(fns)
    raise ConfigError(f"vec_env must be 'auto', 'native', 'grouped', 'subproc' or 'dummy', "
                      f"got {cfg.vec_env!r}")


def _git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


_MAKE_KEYS = ("max_episode_steps", "disable_env_checker")  # gym.make's own keyword arguments


def _reward_options(reward_fn) -> dict:
    """The options of a reward design as resolved (every field, defaults included), such that
    ``make_reward(name, config=..., **options)`` rebuilds it; ``colreg`` is None when off."""
    out = {}
    for name in getattr(type(reward_fn), "options", ("config", "colreg")):
        if name == "config":
            continue
        value = getattr(reward_fn, name, None)
        if name == "colreg" and value is not None:
            value = value.cfg
        out[name] = None if value is None else to_dict(value)
    return out


def _full_config(cfg: TrainConfig, hp: dict) -> dict:
    env = gym.make(cfg.env_id, reward=cfg.reward, **cfg.env_kwargs)
    env_cfg = env.unwrapped.config
    fields = {f.name for f in dataclasses.fields(env_cfg)}
    # What gym.make needs besides the env config and the reward (scenario options, say).
    passthrough = {k: v for k, v in cfg.env_kwargs.items()
                   if str(k).partition(".")[0] not in fields
                   and k not in ("config", "reward_options", *_MAKE_KEYS)}
    env_section = {"id": cfg.env_id, "max_episode_steps": env.spec.max_episode_steps,
                   "kwargs": passthrough}
    if "disable_env_checker" in cfg.env_kwargs:
        env_section["disable_env_checker"] = cfg.env_kwargs["disable_env_checker"]
    reward_fn = env.unwrapped.reward_fn
    reward = {"name": cfg.reward, "config": to_dict(reward_fn.config),
              **_reward_options(reward_fn)}
    env_dict = to_dict(env_cfg)
    dump = None
    if callable(getattr(env.unwrapped, "config_dict", None)):  # the env's own complete dump
        try:
            dump = env.unwrapped.config_dict()
        except ConfigError:  # a scenario without a typed config: the sections below suffice
            dump = None
    env.close()
    return {
        "train": dataclasses.asdict(cfg),
        "hyperparams": hp,
        "env": env_section,
        **({"env_dump": dump} if dump is not None else {}),
        "env_config": env_dict,
        "reward": reward,
        "versions": {"colav": colav.__version__, "stable_baselines3": stable_baselines3.__version__,
                     "torch": torch.__version__, "numpy": np.__version__,
                     "python": platform.python_version()},
        "git_commit": _git_commit(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }


def make_env_from_config(full, **make_kwargs) -> gym.Env:
    """The env of a training run rebuilt from its ``config.json`` alone: ``full`` is the loaded
    dict, the file or the run directory. It uses the resolved env config, the reward name with
    its resolved options (the COLREG term included) and the step limit that the run recorded,
    so code defaults that changed since do not change the env; when the env dumped its own
    complete config (``ColavEnv.config_dict``, key ``env_dump``) that is used. A run written
    before these were recorded is rebuilt from its ``env_kwargs``. ``make_kwargs`` go to
    ``gym.make`` (e.g. ``render_mode``)."""
    if not isinstance(full, dict):
        path = Path(full)
        full = json.loads((path / "config.json" if path.is_dir() else path).read_text())
    tr = full["train"]
    if "env_dump" in full:
        try:
            from colav.envs.colav_env import make_from_config
        except ImportError:
            make_from_config = None
        if make_from_config is not None and set(make_kwargs) <= {"render_mode"}:
            env = make_from_config(full["env_dump"], **make_kwargs)
            limit = full.get("env", {}).get("max_episode_steps")
            if limit is None or env.spec is None or env.spec.max_episode_steps == limit:
                return env
            env.close()  # the dump does not carry this run's step limit: the sections below do
    if "env" not in full:  # written before the env section and resolved reward options
        return gym.make(tr["env_id"], reward=tr["reward"], **{**tr["env_kwargs"], **make_kwargs})
    env, reward = full["env"], full["reward"]
    extra = {k: env[k] for k in _MAKE_KEYS if env.get(k) is not None}
    options = {k: v for k, v in reward.items() if k not in ("name", "config")}
    kwargs = {**env["kwargs"], **extra, **make_kwargs}
    return gym.make(env["id"], reward=reward["name"], config=full["env_config"],
                    reward_options=options, **kwargs)


def _learn(model, cb: ColavCallback, total: int, run_dir: Path, reset: bool) -> Path:
    t0 = time.perf_counter()
    start = 0 if reset else int(model.num_timesteps)
    model.learn(total_timesteps=total if reset else max(0, total - model.num_timesteps),
                callback=cb, reset_num_timesteps=reset, tb_log_name="ppo",
                progress_bar=False)
    wall = time.perf_counter() - t0
    if int(model.num_timesteps) <= start:  # never replace a final model by an unchanged one
        raise RuntimeError(f"{run_dir}: no training step was done (at {start} steps, total "
                           f"{total}); final_model.zip left as it is")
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


def _update_size(hp: dict, n_envs: int) -> int:
    """Env steps of one PPO update: n_steps (SB3's default 2048) x n_envs."""
    return int(hp.get("n_steps", 2048)) * int(n_envs)


def _whole_updates(steps: int, update: int) -> int:
    """``steps`` rounded up to a whole number of PPO updates of ``update`` env steps."""
    return -(-int(steps) // update) * update


def _rounding_note(what: str, steps: int, total: int, hp: dict, n_envs: int) -> str:
    n = total // _update_size(hp, n_envs)
    return (f"{what} {steps} rounded up to {total} = {n} PPO update{'s' * (n != 1)} of "
            f"{_update_size(hp, n_envs)} env steps (n_steps {hp.get('n_steps', 2048)} x "
            f"{n_envs} envs; PPO only trains on whole rollouts); config.json records {total}")


def _models_in(run_dir: Path) -> str | None:
    """What of a trained model ``run_dir`` holds ("final_model.zip", "3 checkpoints"), or None."""
    found = []
    if (run_dir / "final_model.zip").exists():
        found.append("final_model.zip")
    n = len(checkpoints(run_dir))
    if n:
        found.append(f"{n} checkpoint{'s' * (n != 1)}")
    return " and ".join(found) or None


def _set_aside(run_dir: Path, models: bool = False) -> Path | None:
    """Move the monitor, TensorBoard, log and timing files of a run attempt that left no
    readable model (and with ``models`` its unreadable model files) to
    ``run_dir/discarded/attempt<k>``, so that a restart does not mix them in; that folder."""
    names = ("monitor", "tb", "train.log", "timing.json")
    names += ("final_model.zip", "checkpoints") if models else ()
    names = [n for n in names if (run_dir / n).exists()]
    if not names:
        return None
    k = 1
    while (run_dir / "discarded" / f"attempt{k}").exists():
        k += 1
    dest = run_dir / "discarded" / f"attempt{k}"
    dest.mkdir(parents=True)
    for n in names:
        shutil.move(str(run_dir / n), str(dest / n))
    return dest


def _fit_new(cfg: TrainConfig, hp: dict, run_dir: Path) -> Path:
    """Build a fresh model (warm starts included) and train it from step 0 to the total."""
    torch.set_num_threads(cfg.torch_threads)
    set_random_seed(cfg.seed)
    venv = make_vec_env(cfg, int(cfg.n_envs), run_dir, segment=0)
    try:
        model = new_model(cfg, hp, venv, run_dir)
        learn_from_start(model, cfg, run_dir)
    finally:
        venv.close()
    return run_dir


def new_model(cfg: TrainConfig, hp: dict, venv, run_dir: Path, **ppo_kwargs) -> PPO:
    """A fresh PPO model of the hyperparameters ``hp`` on ``venv`` (CPU, TensorBoard log in
    ``run_dir/tb``), with the warm start of ``cfg`` applied; ``ppo_kwargs`` go to PPO as well
    (e.g. ``rollout_buffer_class``)."""
    kwargs = {k: hp[k] for k in _PPO_KEYS if k in hp}
    policy_kwargs = _policy_kwargs(hp["policy_kwargs"]) if "policy_kwargs" in hp else None
    model = PPO(hp.get("policy", "MlpPolicy"), venv, seed=cfg.seed, device="cpu",
                tensorboard_log=str(run_dir / "tb"), policy_kwargs=policy_kwargs,
                verbose=0, **kwargs, **ppo_kwargs)
    if cfg.init_policy is not None:
        warm_start(model, cfg.init_policy, cfg.init_log_std, cfg.init_thrust_scale)
    if cfg.init_model is not None:
        warm_start_model(model, cfg.init_model)
    return model


def learn_from_start(model: PPO, cfg: TrainConfig, run_dir: Path) -> None:
    """Train ``model`` from step 0 to ``cfg.total_timesteps`` with the run's callback
    (checkpoints, statistics, progress, stop rule)."""
    cb = ColavCallback(run_dir, int(cfg.total_timesteps), cfg.checkpoint_freq,
                       cfg.progress_bar, cfg.stop_rule, cfg.stop_window, cfg.plateau_tol)
    _learn(model, cb, int(cfg.total_timesteps), run_dir, reset=True)


def check_new_run(cfg: TrainConfig, run_dir: Path) -> bool:
    """Refuse what a new run cannot start from (two warm starts, a missing ``init_model``, a
    directory that holds a model: :func:`resume` continues it), before anything is written;
    returns whether ``run_dir`` holds a run that died before its first checkpoint."""
    if cfg.init_policy is not None and cfg.init_model is not None:
        raise ConfigError("init_policy and init_model are exclusive: give one warm start")
    if cfg.init_model is not None:
        _init_model_path(cfg.init_model)
    restart = (run_dir / "config.json").exists()
    if restart and _models_in(run_dir):
        raise FileExistsError(f"{run_dir} already holds a run ({_models_in(run_dir)}); "
                              f"continue it with resume() / colav train --resume {run_dir}, "
                              f"or choose another --out")
    return restart


def requested_steps(cfg: TrainConfig, hp: dict) -> tuple[int, str]:
    """The total steps asked for (``cfg.total_timesteps``, else the hyperparameter set's
    ``n_timesteps``) and what asked for it, for the rounding note."""
    if cfg.total_timesteps is not None:
        return int(cfg.total_timesteps), "total_timesteps (--steps)"
    raw = hp.get("n_timesteps", 1_000_000)
    return (check_count("n_timesteps of the hyperparameter set",
                        int(raw) if float(raw).is_integer() else raw),
            "the hyperparameter set's n_timesteps")


def train(cfg: TrainConfig, out_dir) -> Path:
    """Train a PPO agent; returns the run directory.

    ``total_timesteps`` is rounded up to whole PPO updates (n_steps x n_envs env steps, the
    only unit PPO trains in), with a message; config.json records the rounded total, which the
    final model reaches exactly. Refuses a directory that holds a model (a final model or a
    checkpoint: :func:`resume` continues it); a run that died before its first checkpoint is
    restarted from scratch, its partial files moved to ``discarded/attempt<k>``.
    """
    run_dir = Path(out_dir)
    restart = check_new_run(cfg, run_dir)
    hp = load_hyperparams(cfg.hyperparams, cfg.env_id)
    n_envs = check_count("n_envs", cfg.n_envs or hp.get("n_envs", 8))
    requested, what = requested_steps(cfg, hp)
    total = _whole_updates(requested, _update_size(hp, n_envs))
    cfg = dataclasses.replace(cfg, n_envs=n_envs, total_timesteps=total)
    full = _full_config(cfg, hp)  # builds the env once: a bad env config fails here
    if restart:
        aside = _set_aside(run_dir)
        _say(f"{run_dir} holds a run that stopped before its first checkpoint (no model to "
             f"continue): restarting it from scratch with this config"
             + (f"; its partial files are in {aside}" if aside else ""), run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    if total != requested:
        _say(_rounding_note(what, requested, total, hp, n_envs), run_dir)
    (run_dir / "config.json").write_text(json.dumps(full, indent=2, default=str))
    return _fit_new(cfg, hp, run_dir)


def _load(path: Path, bad: list) -> PPO | None:
    """The PPO model in ``path``, or None (and ``(path, error)`` appended to ``bad``)."""
    try:
        return PPO.load(path, device="cpu")
    except Exception as exc:  # noqa: BLE001 - a torn or foreign file fails in many ways
        bad.append((path, f"{type(exc).__name__}: {exc}"))
        return None


def _newest_model(run_dir: Path) -> tuple[Path | None, PPO | None]:
    """The readable model with the most steps among the checkpoints and the final model (the
    final model on a tie: a checkpoint at the total predates the last update); every
    unreadable file skipped is named in a :class:`CheckpointWarning`."""
    bad: list = []
    best: tuple[Path | None, PPO | None] = (None, None)
    final = run_dir / "final_model.zip"
    fmodel = _load(final, bad) if final.exists() else None
    floor = int(fmodel.num_timesteps) if fmodel is not None else -1
    for steps, path in reversed(checkpoints(run_dir)):
        if steps <= floor:
            break
        model = _load(path, bad)
        if model is not None:
            best = (path, model)
            break
    if best[1] is None and fmodel is not None:
        best = (final, fmodel)
    for path, err in bad:
        then = (f"resuming from {best[0].name}, the newest readable model" if best[1] is not None
                else "no readable model is left")
        msg = f"{path} is unreadable ({err}); skipped it, {then}"
        warnings.warn(msg, CheckpointWarning, stacklevel=3)
        _say(f"warning: {msg}", run_dir)
    return best


def _stopped_by_rule_at(run_dir: Path, steps: int) -> bool:
    path = run_dir / "timing.json"
    try:
        seg = json.loads(path.read_text())["segments"][-1]
    except (OSError, ValueError, KeyError, IndexError):
        return False
    return bool(seg.get("stopped_by_rule")) and int(seg.get("steps_end", -1)) == steps


def resume(run_dir, total_timesteps: int | None = None) -> Path:
    """Continue the run in ``run_dir`` from its newest readable model to its total_timesteps.

    The newest of its checkpoints and its final model is loaded (policy, optimizer state and
    step counter); an unreadable one is skipped with a :class:`CheckpointWarning` naming it.
    Training steps after a checkpoint (at most one checkpoint interval) are redone; from a
    checkpoint written during a rollout the run ends at the first whole PPO update at or
    above the total (up to one update more). A larger ``total_timesteps`` (rounded up to whole
    updates, written to its config.json) extends the run, from its final model when it is
    finished; the env workers are re-seeded at the resume step, so an extended run is not
    bit-identical to one started with the larger budget.

    A finished run (its final model at the total, or stopped by the stopping rule) is never
    overwritten: :class:`RunFinishedError`, nothing written, unless ``total_timesteps`` is above
    the final model's steps. A run with no readable model (it died before its first
    checkpoint) restarts from scratch with its config.json, its partial files moved to
    ``discarded/attempt<k>``.
    """
    run_dir = Path(run_dir)
    cfg_path = run_dir / "config.json"
    if not cfg_path.exists():
        raise FileNotFoundError(f"{run_dir} is not a colav run directory (no config.json)")
    if total_timesteps is not None:
        check_count("total_timesteps (--steps)", total_timesteps)
    full = json.loads(cfg_path.read_text())
    cfg = TrainConfig(**full["train"])
    hp = full["hyperparams"]
    n_envs = int(cfg.n_envs)
    update = _update_size(hp, n_envs)
    total = int(cfg.total_timesteps)
    wanted = None if total_timesteps is None else _whole_updates(total_timesteps, update)
    start, model = _newest_model(run_dir)
    if model is None:
        if wanted is not None:
            total = wanted
        unreadable = _models_in(run_dir)
        aside = _set_aside(run_dir, models=True)
        why = (f"none of its models ({unreadable}) is readable" if unreadable else
               f"it stopped before its first checkpoint, at {cfg.checkpoint_freq} steps")
        _say(f"{run_dir} has no model to continue ({why}): restarting it from scratch with "
             f"its config.json" + (f"; its earlier files are in {aside}" if aside else ""),
             run_dir)
        if wanted is not None and wanted != total_timesteps:
            _say(_rounding_note("--steps", total_timesteps, wanted, hp, n_envs), run_dir)
        cfg = dataclasses.replace(cfg, total_timesteps=total)
        full["train"] = dataclasses.asdict(cfg)
        cfg_path.write_text(json.dumps(full, indent=2, default=str))
        return _fit_new(cfg, hp, run_dir)
    steps = int(model.num_timesteps)
    if wanted is not None and total_timesteps < total:
        raise ConfigError(f"--steps {total_timesteps} is below the run's total {total}; a run "
                          f"can only be extended")
    if start.name == "final_model.zip":
        stopped = _stopped_by_rule_at(run_dir, steps)
        if wanted is None and (steps >= total or stopped):
            why = "stopped by the stopping rule" if stopped else f"its total is {total}"
            raise RunFinishedError(
                f"{run_dir} is finished: final_model.zip holds {steps} steps ({why}); nothing "
                f"to resume, nothing written. To train it further, extend it: colav train "
                f"--resume {run_dir} --steps N with N above {steps}")
        if wanted is not None and wanted <= steps:
            raise RunFinishedError(
                f"{run_dir} is finished: final_model.zip holds {steps} steps, and --steps "
                f"{total_timesteps} (in whole updates of {update}: {wanted}) is not above "
                f"that; nothing written")
    if wanted is not None:
        if wanted != total_timesteps:
            _say(_rounding_note("--steps", total_timesteps, wanted, hp, n_envs), run_dir)
        total = wanted
    elif steps >= total:
        # A checkpoint at the total is written before the last update, and there is no final
        # model: the run died in that update. Redo it: one more rollout and update.
        total = steps + update
        _say(f"{start.name} is at the run's total but predates its last PPO update and there "
             f"is no final model (the run died in that update): training one more update, to "
             f"{total} steps; config.json records {total}", run_dir)
    if total != int(cfg.total_timesteps):
        cfg = dataclasses.replace(cfg, total_timesteps=total)
        full["train"] = dataclasses.asdict(cfg)
        cfg_path.write_text(json.dumps(full, indent=2, default=str))
    end = steps + _whole_updates(total - steps, update)
    if end != total:
        _say(f"training goes on in whole PPO updates of {update} env steps from {start.name} "
             f"at {steps} steps, so it ends at {end} steps (total {total})", run_dir)
    continue_training(model, cfg, run_dir, total, steps, start.name,
                      lambda segment: make_vec_env(cfg, n_envs, run_dir, segment=segment))
    return run_dir


def continue_training(model: PPO, cfg: TrainConfig, run_dir: Path, total: int, steps: int,
                      start_name: str, make_venv, link=None, after=None) -> None:
    """Go on training a loaded ``model`` from ``steps`` to ``total`` on a new vec env
    ``make_venv(segment)`` (its Monitor files the next segment), seeded ``seed + steps``;
    ``link(model, venv)`` is called once it is set, ``after(venv)`` once training is done."""
    segment = len(list((run_dir / "monitor").glob("rank0.s*.monitor.csv")))
    torch.set_num_threads(cfg.torch_threads)
    set_random_seed(cfg.seed + steps)
    venv = make_venv(segment)
    venv.seed(cfg.seed + steps)
    model.set_env(venv)
    if link is not None:
        link(model, venv)
    model.tensorboard_log = str(run_dir / "tb")
    cb = ColavCallback(run_dir, total, cfg.checkpoint_freq, cfg.progress_bar,
                       cfg.stop_rule, cfg.stop_window, cfg.plateau_tol)
    with open(run_dir / "train.log", "a", encoding="utf-8") as fh:
        fh.write(f"resumed from {start_name} at {steps} steps\n")
    try:
        _learn(model, cb, total, run_dir, reset=False)
        if after is not None:
            after(venv)
    finally:
        venv.close()
