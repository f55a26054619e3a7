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
``mean_abs_cte``            mean |cross-track error| over the T+1 samples [m]
``min_obstacle_distance``   smallest own-ship-centre to obstacle distance [m]
``r_<term>``                episode sum of each reward term (path, static, dynamic,
                            existence, collision, colreg: ``rewards.base.TERM_NAMES``)
==========================  =====================================================
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from colav.episode_stats import sample_statistics
from colav.rewards.base import TERM_NAMES

EPISODE_KEYS = ("collision", "reached_goal", "progress", "mean_abs_cte",
                "min_obstacle_distance") + tuple(f"r_{t}" for t in TERM_NAMES)


class EpisodeStats(gym.Wrapper):
    """Adds the :data:`EPISODE_KEYS` statistics to the final ``info`` of each episode.

    It keeps the per-sample quantities an :class:`~colav.evaluation.records.EpisodeRecord`
    holds (|CTE| and obstacle distance after the reset and every step, the reward terms of every
    step) and computes the statistics with the records' own
    :func:`~colav.evaluation.records.sample_statistics`, so the monitor CSV and ``colav
    evaluate`` give the same numbers for the same episode. Formatting for the CSV: collision and
    reached_goal as 0 / 1, ``min_obstacle_distance`` -1 when there is no obstacle.
    """

    _ROW0 = np.zeros(1, np.intp)

    def _distance(self) -> float:
        """The env's own obstacle distance of its member 0 (the core's measure, as the vector
        env and the records use)."""
        return float(self.env.unwrapped.sim.min_obstacle_distance(self._ROW0)[0])

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._cte, self._progress = [info["cross_track_error"]], [info["progress"]]
        self._rewards = []
        self._dist = [self._distance()]
        self._terms = {k: [] for k in TERM_NAMES}
        return obs, info

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        self._cte.append(info["cross_track_error"])
        self._progress.append(info["progress"])
        self._rewards.append(r)
        self._dist.append(self._distance())
        terms = info["reward_terms"]
        for k in TERM_NAMES:
            self._terms[k].append(terms[k])
        if term or trunc:
            st = sample_statistics(cte=self._cte, progress=self._progress,
                                   rewards=self._rewards, reward_terms=self._terms,
                                   collision=info["collision"],
                                   reached_goal=info["reached_goal"],
                                   truncated=trunc and not term,
                                   obstacle_dist=self._dist)
            info = dict(info)
            info["collision"] = int(st["collision"])
            info["reached_goal"] = int(st["reached_goal"])
            info["progress"] = st["progress"]
            info["mean_abs_cte"] = st["mean_abs_cte"]
            d = st["min_obstacle_distance"]
            info["min_obstacle_distance"] = d if math.isfinite(d) else -1.0
            for k in TERM_NAMES:
                info[f"r_{k}"] = st[f"r_{k}"]
        return obs, r, term, trunc, info
