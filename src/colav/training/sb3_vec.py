"""SB3 ``VecEnv`` adapter over colav's native vector env (the training default).

:class:`SB3ColavVecEnv` runs a :class:`~colav.envs.vector_env.ColavVectorEnv` in same-step
autoreset mode and gives SB3 what its ``DummyVecEnv`` + ``Monitor`` + colav's
:class:`~colav.envs.wrappers.EpisodeStats` stack gave it: on the step that ends an episode the
member's info holds ``terminal_observation``, ``TimeLimit.truncated``, ``episode`` (``r``, ``l``,
``t``) and the :data:`~colav.envs.wrappers.EPISODE_KEYS` statistics, computed by the one
statistics definition (:func:`colav.episode_stats.sample_statistics`) from per-member sample
buffers, and the episode is written to ``<monitor_dir>/rank<i>.s<segment>.monitor.csv`` in SB3's
Monitor format. Member ``i`` is seeded ``seed + i`` (SB3's convention), so a run with the
adapter plays the episodes of a ``DummyVecEnv`` of single envs with the same seeds.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np
from stable_baselines3.common.monitor import ResultsWriter
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from colav.envs.vector_env import ColavVectorEnv
from colav.envs.wrappers import EPISODE_KEYS
from colav.episode_stats import sample_statistics
from colav.rewards.base import TERM_NAMES


class SB3ColavVecEnv(VecEnv):
    """SB3 VecEnv over ``num_envs`` members of ``env_id`` stepped by the batched core.

    Args:
        env_id: registered colav id.
        num_envs: members.
        monitor_paths: one Monitor file stem per member (``None``: no CSV).
        env_kwargs: ``gym.make`` keyword arguments (reward, config, ...).
    """

    def __init__(self, env_id: str, num_envs: int, monitor_paths: Sequence[str] | None = None,
                 **env_kwargs):
        import gymnasium as gym

        venv = gym.make_vec(env_id, num_envs=num_envs, autoreset_mode="same_step", **env_kwargs)
        self.venv: ColavVectorEnv = venv
        venv.track_distance = True
        self.env_id = env_id
        super().__init__(num_envs, venv.single_observation_space, venv.single_action_space)
        self._t0 = time.time()
        self._writers = None
        if monitor_paths is not None:
            if len(monitor_paths) != num_envs:
                raise ValueError("monitor_paths needs one path per member")
            self._writers = [ResultsWriter(p, header={"t_start": self._t0, "env_id": env_id},
                                           extra_keys=EPISODE_KEYS) for p in monitor_paths]
        cap = int(venv.config.max_episode_steps) + 1
        self._buf = {k: np.zeros((num_envs, cap)) for k in
                     ("cte", "progress", "dist", "reward", *TERM_NAMES)}
        self._t = np.zeros(num_envs, np.intp)
        self._actions = None

    # -- samples --------------------------------------------------------------------------------
    def _record(self, rows: np.ndarray, info: dict, dist: np.ndarray, rewards=None) -> None:
        t = self._t[rows]
        b = self._buf
        b["cte"][rows, t] = info["cross_track_error"][rows]
        b["progress"][rows, t] = info["progress"][rows]
        b["dist"][rows, t] = dist
        if rewards is not None:
            b["reward"][rows, t - 1] = rewards[rows]
            terms = info["reward_terms"]
            for k in TERM_NAMES:
                b[k][rows, t - 1] = terms[k][rows]

    def _start(self, rows: np.ndarray, info: dict) -> None:
        self._t[rows] = 0
        self._record(rows, info, info["obstacle_distance"][rows])

    # -- VecEnv ---------------------------------------------------------------------------------
    def reset(self):
        seeds = self._seeds
        seed = None if all(s is None for s in seeds) else list(seeds)
        obs, info = self.venv.reset(seed=seed)
        self._reset_seeds()
        self._reset_options()
        self._start(np.arange(self.num_envs), info)
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        venv = self.venv
        n = self.num_envs
        obs, rew, term, trunc, info = venv.step(self._actions)
        done = term | trunc
        all_rows = np.arange(n)
        self._t += 1
        ended = np.flatnonzero(done)
        final = info.get("final_info")
        # this step's samples (for ended members the final state's, taken before the reset)
        self._record(all_rows, info, info["obstacle_distance"], rew)
        infos = [{} for _ in range(n)]
        for i in ended:
            fi = final[i]
            ep, stats = episode_row(self._buf, i, int(self._t[i]), self._t0,
                                    fi["collision"], fi["reached_goal"],
                                    bool(trunc[i] and not term[i]), with_distance=True)
            out = dict(fi)
            out.update(stats)
            out["episode"] = ep
            out["terminal_observation"] = info["final_obs"][i]
            out["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
            infos[i] = out
            if self._writers is not None:
                self._writers[i].write_row({**ep, **stats})
        if ended.size:
            # the new episodes' first samples (the reset observation's)
            self._t[ended] = 0
            d = np.zeros(n)
            d[ended] = venv.last_reset_distance
            self._record(ended, venv.last_reset_info, d[ended])
        return obs, rew.astype(np.float32), done, infos

    def close(self) -> None:
        self.venv.close()
        if self._writers is not None:
            for w in self._writers:
                w.close()

    # -- attribute access (the members share one configuration) --------------------------------
    def get_attr(self, attr_name, indices=None):
        return [getattr(self.venv.template, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        raise AttributeError("the members of a colav vector env share one configuration; make "
                             "a new env to change it")

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return [getattr(self.venv.template, method_name)(*method_args, **method_kwargs)
                for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]

    def get_images(self):
        return [None for _ in range(self.num_envs)]


def episode_row(b: dict, i: int, t: int, t0: float, collision, reached, truncated: bool,
                with_distance: bool = False) -> tuple[dict, dict]:
    """Monitor's ``episode`` entry (``r``, ``l``, ``t``) and the episode statistics (the
    :class:`~colav.episode_stats.EpisodeStats` keys) of slot ``i``'s episode of ``t`` steps,
    from the per-step buffers ``b`` (``cte``, ``progress``, ``reward``, the reward terms and,
    ``with_distance``, ``dist``: the obstacle distance of every step; else the statistic is
    computed without it)."""
    st = sample_statistics(cte=b["cte"][i, :t + 1], progress=b["progress"][i, :t + 1],
                           rewards=b["reward"][i, :t],
                           reward_terms={k: b[k][i, :t] for k in TERM_NAMES},
                           collision=collision, reached_goal=reached, truncated=truncated,
                           **({"obstacle_dist": b["dist"][i, :t + 1]} if with_distance else {}))
    ep = {"r": round(float(np.sum(b["reward"][i, :t])), 6), "l": t,
          "t": round(time.time() - t0, 6)}
    d = st["min_obstacle_distance"]
    stats = {"collision": int(st["collision"]), "reached_goal": int(st["reached_goal"]),
             "progress": st["progress"], "mean_abs_cte": st["mean_abs_cte"],
             "min_obstacle_distance": d if math.isfinite(d) else -1.0,
             **{f"r_{k}": st[f"r_{k}"] for k in TERM_NAMES}}
    return ep, stats
