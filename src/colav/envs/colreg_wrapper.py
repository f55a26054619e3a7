"""``ColregInfoWrapper``: the COLREG judge online, so that training can log compliance.

Wraps any env built on :class:`~colav.envs.colav_env.ColavEnv` (it does not change the env).
Every ``reset``/``step`` adds ``info["colreg"]``:

* ``"encounters"``: a live status per target ship within ``r_stage2`` (latched situation,
  range, bearing, DCPA/TCPA, stage, collision/near-miss so far), from
  :class:`colav.colregs.judge.OnlineJudge`;
* at the end of an episode (terminated or truncated) also ``"verdicts"`` (the full verdicts as
  flat dicts, equal to :func:`colav.colregs.judge_episode` on the recorded episode) and the
  summary ``"compliance"`` (fraction of verdicts that comply), ``"thesis_pass"`` (fraction)
  and ``"min_score"`` (smallest COLREG score; NaN if no encounter).

With ``verdicts_every=N`` the full verdicts are also computed every N steps (costs O(steps)).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from colav.colregs.judge import OnlineJudge


class ColregInfoWrapper(gym.Wrapper):
    def __init__(self, env, preset: str = "colav", verdicts_every: int | None = None):
        super().__init__(env)
        self.preset = preset
        self.verdicts_every = verdicts_every
        self.judge = None
        self._steps = 0

    def _sample(self):
        w = self.env.unwrapped.world
        s = w.ships
        return self.judge.update(w.time, tuple(w.own), s.position, s.velocity, s.heading)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        w = self.env.unwrapped.world
        self.judge = OnlineJudge(self.preset, w.hull_length, w.hull_beam, w.ships.lengths,
                                 w.ships.beams)
        self._steps = 0
        info["colreg"] = {"encounters": self._sample()}
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        colreg = {"encounters": self._sample()}
        every = self.verdicts_every
        if terminated or truncated or (every and self._steps % every == 0):
            verdicts = [v for v in self.judge.verdicts() if v.applicable]
            colreg["verdicts"] = [v.as_dict() for v in verdicts]
            colreg["compliance"] = (float(np.mean([v.compliant for v in verdicts]))
                                    if verdicts else math.nan)
            colreg["thesis_pass"] = (float(np.mean([v.thesis_pass for v in verdicts]))
                                     if verdicts else math.nan)
            colreg["min_score"] = (float(min(v.colreg_score for v in verdicts))
                                   if verdicts else math.nan)
        info["colreg"] = colreg
        return obs, reward, terminated, truncated, info
