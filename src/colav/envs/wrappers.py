"""Gymnasium wrappers for colav envs.

:class:`EpisodeStats` accumulates per-episode statistics and puts them, flat, into the ``info``
of the final step, where SB3's ``Monitor(info_keywords=EPISODE_KEYS)`` writes them to the
monitor CSV:

==========================  =====================================================
key                         meaning
==========================  =====================================================
``collision``               1 if the episode ended in a collision, else 0
``reached_goal``            1 if the goal was reached, else 0
``progress``                final path progress in [0, 1]
``mean_abs_cte``            mean absolute cross-track error over the episode [m]
``min_obstacle_distance``   smallest own-ship-centre to obstacle distance [m]
``r_<term>``                episode sum of each reward term (path, static, dynamic,
                            existence, collision, colreg: ``rewards.base.TERM_NAMES``)
==========================  =====================================================
"""

from __future__ import annotations

import math

import gymnasium as gym

from colav.rewards.base import TERM_NAMES
EPISODE_KEYS = ("collision", "reached_goal", "progress", "mean_abs_cte",
                "min_obstacle_distance") + tuple(f"r_{t}" for t in TERM_NAMES)


class EpisodeStats(gym.Wrapper):
    """Adds the :data:`EPISODE_KEYS` statistics to the final ``info`` of each episode."""

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._n = 0
        self._abs_cte = abs(info["cross_track_error"])
        self._min_d = self.env.unwrapped.world.min_obstacle_distance()
        self._terms = dict.fromkeys(TERM_NAMES, 0.0)
        return obs, info

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        self._n += 1
        self._abs_cte += abs(info["cross_track_error"])
        d = self.env.unwrapped.world.min_obstacle_distance()
        if d < self._min_d:
            self._min_d = d
        terms = info["reward_terms"]
        for k in TERM_NAMES:
            self._terms[k] += terms[k]
        if term or trunc:
            info = dict(info)
            info["collision"] = int(info["collision"])
            info["reached_goal"] = int(info["reached_goal"])
            info["mean_abs_cte"] = self._abs_cte / (self._n + 1)
            info["min_obstacle_distance"] = self._min_d if math.isfinite(self._min_d) else -1.0
            for k in TERM_NAMES:
                info[f"r_{k}"] = self._terms[k]
        return obs, r, term, trunc, info
