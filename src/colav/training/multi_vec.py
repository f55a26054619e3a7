"""Parameter-shared multi-ship training: an SB3 ``VecEnv`` whose slots are learner seats.

:class:`MultiSeatVecEnv` steps ``M`` :class:`~colav.multi.core.MultiShipCore` scenes with
:meth:`~colav.multi.core.MultiShipCore.step_arrays` (arrays only, no dicts on the hot path);
slot ``r * L + k`` is learner seat ``k`` of scene ``r`` (``L`` learner seats per scene), so
``num_envs = M * L`` and one PPO policy acts for every seat (parameter sharing). A seat
observes exactly what the single-agent env would for that ship as own ship (the core's
promise), so the trained policy runs in ``colav/MovingObstacles-v0`` and ships as any agent.

Seats that end before their scene (``ended``):

* ``"mask"`` (default): the core's own episodes. A seat that terminates (collision, goal)
  reports ``done`` with ``terminal_observation`` and its statistics on that step, as a single
  env would; its ship stays stopped in the scene, which runs on until every seat has ended (or
  the step limit truncates them all). Until then the slot steps as a *ghost*: its action is
  ignored by the core, its reward is 0 and :attr:`MultiSeatVecEnv.valid` is False for it.
  :class:`MaskedRolloutBuffer` (PPO's ``rollout_buffer_class``) records that flag and leaves
  ghost transitions out of every minibatch, so no fake transition reaches the PPO loss; the
  ghost steps' values are never used for a real transition either (the seat's last real step
  is ``done``, which cuts the GAE recursion; the slot reports ``done`` again, without
  statistics, on the step its scene is reset). The statistics are then those of the
  natural per-seat episodes (tested: equal to stepping the core directly), at the price of
  the ghost steps' compute (the ghost share is logged, ``ghost_share``).
* ``"scene"``: the first seat to end ends the scene: the other seats are truncated
  (``TimeLimit.truncated``, so SB3 bootstraps their value from ``terminal_observation``) and
  the scene is reset. No ghosts, but a seat's episode is cut whenever another seat reaches its
  goal or collides, so per-seat goal rates and progress are biased low (measured in
  docs/training.md, "Multi-ship training").

Statistics per seat episode are those of :class:`~colav.training.sb3_vec.SB3ColavVecEnv`
(``episode`` r/l/t, the :data:`~colav.envs.wrappers.EPISODE_KEYS` from
:func:`colav.episode_stats.sample_statistics`, one Monitor CSV per slot), so the callbacks,
monitor files and ``colav plot training`` work unchanged. Scene ``r`` is seeded ``seed + r``
(:meth:`MultiSeatVecEnv.seed`) and then continues its own generator: same seed and actions,
same episodes bit for bit.

:func:`train_multi` / :func:`resume_multi` are ``colav train --multi-agent`` (and its
``--resume``): the PPO hyperparameters, checkpoints, ``config.json`` (with a ``multi`` section
that rebuilds the adapter), monitor files and ``final_model.zip`` of a single-agent run.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.monitor import ResultsWriter
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from colav.config import ConfigError
from colav.envs.wrappers import EPISODE_KEYS
from colav.rewards.base import TERM_NAMES
from colav.training.sb3_vec import episode_row

ENDED_MODES = ("mask", "scene")


@dataclass(frozen=True)
class MultiTrainConfig:
    """The multi-ship side of a parameter-shared run (``config.json`` section ``multi``).
    Source: colav choice (issue [2.6] part 2)."""

    scenario: str = "sea"
    """``colav.multi`` scenario: ``"sea"``, ``"case"`` or ``"coastal"`` [-]."""
    n_ships: int | None = 4
    """Seats per scene (sea default 4; None: the scenario's default) [-]."""
    roles: tuple[str, ...] | None = None
    """One role per seat (``"learner"``, ``"ais"`` or a policy name); None: all learners [-]."""
    scenes: int | None = None
    """Scenes M stepped side by side; None: the hyperparameter set's n_envs / learner seats
    (at least 1) [-]."""
    ended: str = "mask"
    """What a seat that ends before its scene does: ``"mask"`` or ``"scene"`` (module
    docstring) [-]."""
    suite: str | None = None
    case: str | None = None
    heading: float = 0.0
    area: str | None = None
    scenario_options: dict = field(default_factory=dict)
    """:class:`~colav.multi.scenes.SeaConfig` fields (sea), case variation or coastal options."""

    def __post_init__(self):
        if self.ended not in ENDED_MODES:
            raise ConfigError(f"multi.ended must be one of {', '.join(ENDED_MODES)}, got "
                              f"{self.ended!r}")
        if self.scenes is not None and (isinstance(self.scenes, bool) or
                                        not isinstance(self.scenes, int) or self.scenes < 1):
            raise ConfigError(f"multi.scenes must be a positive integer, got {self.scenes!r}")
        if self.roles is not None:
            object.__setattr__(self, "roles", tuple(self.roles))

    def core_kwargs(self) -> dict:
        """Keyword arguments of :class:`~colav.multi.core.MultiShipCore` (besides the env's)."""
        kw = {"scenario": self.scenario, "roles": None if self.roles is None else
              list(self.roles), "n_ships": self.n_ships,
              "scenario_options": dict(self.scenario_options)}
        if self.scenario == "case":
            kw.update(suite=self.suite, case=self.case, heading=self.heading)
        if self.scenario == "coastal":
            kw["area"] = self.area
        return kw


class MultiSeatVecEnv(VecEnv):
    """SB3 VecEnv over the learner seats of ``scenes`` multi-ship scenes (module docstring).

    Args:
        scenes: number of scenes M.
        core_kwargs: :class:`~colav.multi.core.MultiShipCore` arguments (scenario, roles,
            reward, n_ships, env overrides ...); ``judge`` defaults to False (training).
        ended: ``"mask"`` or ``"scene"``.
        monitor_paths: one Monitor file stem per slot, or one format string with ``{i}`` for
            the slot number (None: no CSV).
    """

    def __init__(self, scenes: int, core_kwargs: Mapping | None = None, ended: str = "mask",
                 monitor_paths: Sequence[str] | str | None = None):
        from colav.multi.core import MultiShipCore

        if ended not in ENDED_MODES:
            raise ConfigError(f"ended must be one of {', '.join(ENDED_MODES)}, got {ended!r}")
        if isinstance(scenes, bool) or not isinstance(scenes, int) or scenes < 1:
            raise ConfigError(f"scenes must be a positive integer, got {scenes!r}")
        kw = {"judge": False, **dict(core_kwargs or {})}
        self.cores = [MultiShipCore(**kw) for _ in range(scenes)]
        c0 = self.cores[0]
        self.template = c0.template
        self.ended = ended
        self.M, self.L = scenes, len(c0.learners)
        n = self.M * self.L
        super().__init__(n, c0.observation_space, c0.action_space)
        self._t0 = time.time()
        self._writers = None
        if isinstance(monitor_paths, str):
            monitor_paths = [monitor_paths.format(i=i) for i in range(n)]
        if monitor_paths is not None:
            if len(monitor_paths) != n:
                raise ValueError(f"monitor_paths needs one path per slot ({n})")
            self._writers = [ResultsWriter(p, header={"t_start": self._t0,
                                                      "env_id": "colav.multi"},
                                           extra_keys=EPISODE_KEYS) for p in monitor_paths]
        cap = int(c0.config.max_episode_steps) + 1
        self._buf = {k: np.zeros((n, cap)) for k in ("cte", "progress", "reward", *TERM_NAMES)}
        self._t = np.zeros(n, np.intp)
        self._live = np.zeros(n, bool)
        self._obs = np.zeros((n, *self.observation_space.shape), np.float32)
        self._scene_seeds: list[int | None] = [None] * self.M
        self._actions = None
        self.valid = np.ones(n, bool)
        """Which slots' transitions of the last step were real (False: a ghost step)."""
        self.real_steps = 0
        """Agent steps taken by live seats (ghost steps excluded) since construction."""
        self.ghost_steps = 0

    # -- seeding --------------------------------------------------------------------------------
    def seed(self, seed: int | None = None):
        """Scene ``r`` gets ``seed + r`` at the next :meth:`reset`; returns the scene seeds."""
        self._scene_seeds = [None if seed is None else int(seed) + r for r in range(self.M)]
        return list(self._scene_seeds)

    # -- samples --------------------------------------------------------------------------------
    def _record(self, slots: np.ndarray, seats: np.ndarray, info: dict, rewards=None) -> None:
        t = self._t[slots]
        b = self._buf
        b["cte"][slots, t] = info["cross_track_error"][seats]
        b["progress"][slots, t] = info["progress"][seats]
        if rewards is not None:
            b["reward"][slots, t - 1] = rewards[seats]
            terms = info["reward_terms"]
            for k in TERM_NAMES:
                b[k][slots, t - 1] = terms[k][seats]

    def _start_scene(self, r: int, seed) -> np.ndarray:
        obs, info = self.cores[r].reset(seed=seed)
        sl = np.arange(r * self.L, (r + 1) * self.L)
        self._t[sl] = 0
        self._live[sl] = True
        self._record(sl, np.arange(self.L), info)
        self._obs[sl] = obs
        return obs

    def _episode_info(self, i: int, collision: bool, reached: bool, truncated: bool) -> dict:
        ep, stats = episode_row(self._buf, i, int(self._t[i]), self._t0, collision, reached,
                                truncated)
        if self._writers is not None:
            self._writers[i].write_row({**ep, **stats})
        return {**stats, "episode": ep, "TimeLimit.truncated": bool(truncated)}

    # -- VecEnv ---------------------------------------------------------------------------------
    def reset(self):
        for r in range(self.M):
            self._start_scene(r, self._scene_seeds[r])
        self._scene_seeds = [None] * self.M
        self._reset_options()
        self.valid[:] = True
        return self._obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        L = self.L
        n = self.num_envs
        a = np.clip(np.asarray(self._actions, np.float64).reshape(n, -1), -1.0, 1.0)
        rew = np.zeros(n, np.float32)
        done = np.zeros(n, bool)
        infos: list[dict] = [{} for _ in range(n)]
        for r, core in enumerate(self.cores):
            base = r * L
            sl = np.arange(base, base + L)
            obs, rw, term, trunc, info = core.step_arrays(a[sl])
            live = self._live[sl].copy()
            self.valid[sl] = live
            lv = np.flatnonzero(live)
            self._t[sl[lv]] += 1
            self._record(sl[lv], lv, info, rw)
            rew[sl] = rw
            ended = term | trunc
            cut = np.zeros(L, bool)
            if self.ended == "scene" and ended.any():
                cut = live & ~ended
            self._obs[sl[live]] = obs[live]
            for k in np.flatnonzero(ended | cut):
                i = base + k
                out = self._episode_info(i, bool(info["collision"][k]),
                                         bool(info["reached_goal"][k]),
                                         bool((trunc[k] and not term[k]) or cut[k]))
                out["terminal_observation"] = obs[k].copy()
                infos[i] = out
                done[i] = True
            self._live[sl] = live & ~(ended | cut)
            if not self._live[sl].any():  # the scene is over: ghosts end too, then reset
                for k in np.flatnonzero(~live):
                    i = base + k
                    infos[i] = {"terminal_observation": self._obs[i].copy(), "ghost": True,
                                "TimeLimit.truncated": False}
                    done[i] = True
                self._start_scene(r, None)
        nreal = int(self.valid.sum())
        self.real_steps += nreal
        self.ghost_steps += n - nreal
        return self._obs.copy(), rew, done, infos

    @property
    def ghost_share(self) -> float:
        """Share of slot steps that were ghost steps so far [-]."""
        total = self.real_steps + self.ghost_steps
        return self.ghost_steps / total if total else 0.0

    def close(self) -> None:
        if self._writers is not None:
            for w in self._writers:
                w.close()
            self._writers = None

    # -- attribute access (the slots share one configuration) ---------------------------------
    def get_attr(self, attr_name, indices=None):
        return [getattr(self.template, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        raise AttributeError("the seats of a multi-ship vector env share one configuration; "
                             "make a new env to change it")

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return [getattr(self.template, method_name)(*method_args, **method_kwargs)
                for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]

    def get_images(self):
        return [None for _ in range(self.num_envs)]


class MaskedRolloutBuffer(RolloutBuffer):
    """PPO rollout buffer that leaves ghost transitions out of training.

    ``source`` (set after the model is built, not saved with it) is the env whose ``valid``
    flags mark the real transitions of its last step; without one every transition is real
    (plain :class:`~stable_baselines3.common.buffers.RolloutBuffer`). :meth:`get` draws
    minibatches from the real transitions only, with the same global-RNG permutation SB3
    uses, so a run stays deterministic.
    """

    source = None

    def reset(self) -> None:
        super().reset()
        self.mask = np.ones((self.buffer_size, self.n_envs), bool)

    def add(self, *args, **kwargs) -> None:
        src = self.source
        if src is not None:
            self.mask[self.pos] = src.valid
        super().add(*args, **kwargs)

    def get(self, batch_size: int | None = None):
        assert self.full, ""
        if not self.generator_ready:
            for name in ("observations", "actions", "values", "log_probs", "advantages",
                         "returns"):
                self.__dict__[name] = self.swap_and_flatten(self.__dict__[name])
            self.flat_mask = self.mask.swapaxes(0, 1).reshape(-1)
            self.generator_ready = True
        valid = np.flatnonzero(self.flat_mask)
        indices = valid[np.random.permutation(valid.size)]
        if batch_size is None:
            batch_size = valid.size
        for start in range(0, valid.size, batch_size):
            yield self._get_samples(indices[start:start + batch_size])


# -- runs --------------------------------------------------------------------------------------
def scene_count(multi: MultiTrainConfig, hp: dict, learners: int) -> int:
    """Scenes M: ``multi.scenes``, else the set's n_envs / learner seats (at least 1)."""
    if multi.scenes is not None:
        return int(multi.scenes)
    return max(1, int(hp.get("n_envs", 8)) // learners)


def make_multi_vec_env(cfg, multi: MultiTrainConfig, run_dir: Path, segment: int,
                       scenes: int) -> MultiSeatVecEnv:
    """The adapter of a run; slot i writes ``monitor/rank<i>.s<segment>.monitor.csv``."""
    mon = Path(run_dir) / "monitor"
    mon.mkdir(parents=True, exist_ok=True)
    kw = {**multi.core_kwargs(), "reward": cfg.reward, **dict(cfg.env_kwargs)}
    return MultiSeatVecEnv(scenes, kw, multi.ended,
                           monitor_paths=str(mon / ("rank{i}" + f".s{segment}")))


def _link(model, venv) -> None:
    buf = model.rollout_buffer
    if isinstance(buf, MaskedRolloutBuffer):
        buf.source = venv


def _log_ghosts(run_dir: Path, venv: MultiSeatVecEnv) -> None:
    from colav.training.ppo import _say

    _say(f"multi-agent: {venv.real_steps} real agent steps, {venv.ghost_steps} ghost steps "
         f"(ghost_share {venv.ghost_share:.3f}, ended={venv.ended})", run_dir)


def _fit_multi(cfg, multi: MultiTrainConfig, hp: dict, run_dir: Path, scenes: int) -> Path:
    import torch
    from stable_baselines3.common.utils import set_random_seed

    from colav.training.ppo import learn_from_start, new_model

    torch.set_num_threads(cfg.torch_threads)
    set_random_seed(cfg.seed)
    venv = make_multi_vec_env(cfg, multi, run_dir, 0, scenes)
    venv.seed(cfg.seed)
    try:
        model = new_model(cfg, hp, venv, run_dir, rollout_buffer_class=MaskedRolloutBuffer)
        _link(model, venv)
        learn_from_start(model, cfg, run_dir)
        _log_ghosts(run_dir, venv)
    finally:
        venv.close()
    return run_dir


def train_multi(cfg, multi: MultiTrainConfig, out_dir) -> Path:
    """Train one PPO policy for every learner seat (``colav train --multi-agent``).

    ``cfg`` is the run's :class:`~colav.training.config.TrainConfig`: its ``env_id`` is the
    single-agent env the policy runs in (the hyperparameter key and the env that
    ``config.json`` rebuilds), its ``env_kwargs`` go to every scene's env as well; its
    ``n_envs`` is ignored and recorded as the slot count M x learners. Total steps are agent
    steps (every slot step, ghosts included), rounded up to whole PPO updates.
    """
    from colav.training.config import load_hyperparams
    from colav.training.ppo import (
        _full_config,
        _rounding_note,
        _say,
        _set_aside,
        _update_size,
        _whole_updates,
        check_new_run,
        requested_steps,
    )

    run_dir = Path(out_dir)
    restart = check_new_run(cfg, run_dir)
    hp = load_hyperparams(cfg.hyperparams, cfg.env_id)
    probe = MultiSeatVecEnv(1, {**multi.core_kwargs(), "reward": cfg.reward,
                                **dict(cfg.env_kwargs)}, multi.ended)
    if probe.observation_space != probe.template.observation_space:
        raise ConfigError("multi-agent seats observe another space than the env")
    scenes = scene_count(multi, hp, probe.L)
    multi = dataclasses.replace(multi, scenes=scenes)
    n_envs = scenes * probe.L
    requested, what = requested_steps(cfg, hp)
    total = _whole_updates(requested, _update_size(hp, n_envs))
    cfg = dataclasses.replace(cfg, n_envs=n_envs, total_timesteps=total, vec_env="multi")
    full = _full_config(dataclasses.replace(cfg, vec_env="auto"), hp)
    full["train"] = dataclasses.asdict(cfg)
    full["multi"] = {**dataclasses.asdict(multi), "learners": probe.L,
                     "roles_resolved": list(probe.cores[0].roles)}
    if restart:
        aside = _set_aside(run_dir)
        _say(f"{run_dir} holds a run that stopped before its first checkpoint: restarting it"
             + (f"; its partial files are in {aside}" if aside else ""), run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    if total != requested:
        _say(_rounding_note(what, requested, total, hp, n_envs), run_dir)
    (run_dir / "config.json").write_text(json.dumps(full, indent=2, default=str))
    return _fit_multi(cfg, multi, hp, run_dir, scenes)


def _load_multi(run_dir: Path):
    from colav.training.config import TrainConfig

    full = json.loads((run_dir / "config.json").read_text())
    if "multi" not in full:
        raise ConfigError(f"{run_dir}/config.json: no 'multi' section (not a multi-agent "
                          f"run; resume it without --multi-agent)")
    m = {k: v for k, v in full["multi"].items() if k not in ("learners", "roles_resolved")}
    return full, TrainConfig(**full["train"]), MultiTrainConfig(**m)


def resume_multi(run_dir, total_timesteps: int | None = None) -> Path:
    """Continue a multi-agent run from its newest readable model (as
    :func:`colav.training.resume`: policy, optimizer state and step counter; a larger
    ``total_timesteps`` extends it; a finished run raises
    :class:`~colav.training.ppo.RunFinishedError`; a run with no model restarts from
    scratch). The scenes are re-seeded ``seed + steps + r`` at the resume step."""
    from colav.training.config import check_count
    from colav.training.ppo import (
        RunFinishedError,
        _newest_model,
        _say,
        _set_aside,
        _update_size,
        _whole_updates,
        continue_training,
    )

    run_dir = Path(run_dir)
    if not (run_dir / "config.json").exists():
        raise FileNotFoundError(f"{run_dir} is not a colav run directory (no config.json)")
    if total_timesteps is not None:
        check_count("total_timesteps (--steps)", total_timesteps)
    full, cfg, multi = _load_multi(run_dir)
    hp = full["hyperparams"]
    n_envs = int(cfg.n_envs)
    update = _update_size(hp, n_envs)
    total = int(cfg.total_timesteps)
    wanted = None if total_timesteps is None else _whole_updates(total_timesteps, update)
    if wanted is not None and wanted < total:
        raise ConfigError(f"--steps {total_timesteps} is below the run's total {total}; a run "
                          f"can only be extended")
    total = total if wanted is None else wanted
    start, model = _newest_model(run_dir)
    if model is None:
        aside = _set_aside(run_dir, models=True)
        _say(f"{run_dir} has no model to continue: restarting it from scratch"
             + (f"; its earlier files are in {aside}" if aside else ""), run_dir)
        cfg = dataclasses.replace(cfg, total_timesteps=total)
        full["train"] = dataclasses.asdict(cfg)
        (run_dir / "config.json").write_text(json.dumps(full, indent=2, default=str))
        return _fit_multi(cfg, multi, hp, run_dir, int(multi.scenes))
    steps = int(model.num_timesteps)
    if start.name == "final_model.zip" and steps >= total:
        raise RunFinishedError(f"{run_dir} is finished: final_model.zip holds {steps} steps "
                               f"(total {total}); nothing written. Extend it with --steps N, "
                               f"N above {steps}")
    if steps >= total:
        total = steps + update
    if total != int(cfg.total_timesteps):
        cfg = dataclasses.replace(cfg, total_timesteps=total)
        full["train"] = dataclasses.asdict(cfg)
        (run_dir / "config.json").write_text(json.dumps(full, indent=2, default=str))
    continue_training(model, cfg, run_dir, total, steps, start.name,
                      lambda segment: make_multi_vec_env(cfg, multi, run_dir, segment,
                                                         int(multi.scenes)),
                      link=_link, after=lambda venv: _log_ghosts(run_dir, venv))
    return run_dir


def is_multi_run(run_dir) -> bool:
    """Whether ``run_dir``'s config.json has a ``multi`` section (a multi-agent run)."""
    path = Path(run_dir) / "config.json"
    try:
        return "multi" in json.loads(path.read_text())
    except (OSError, ValueError):
        return False


__all__ = ["ENDED_MODES", "MaskedRolloutBuffer", "MultiSeatVecEnv", "MultiTrainConfig",
           "is_multi_run", "make_multi_vec_env", "resume_multi", "scene_count", "train_multi"]
