"""Scripted policies that act on the standard observation (no gym import, no torch).

:class:`LOSPolicy` is the line-of-sight path follower used as the no-collision-avoidance
baseline: full thrust and a proportional yaw command on the heading error to the look-ahead
point (observation index 4, ``psi~ / pi``).
"""

from __future__ import annotations

import math

import numpy as np


class LOSPolicy:
    """``a = [thrust, clip(gain * psi~, -1, 1)]`` with psi~ in radians (positive = to starboard)."""

    def __init__(self, gain: float = 3.0, thrust: float = 1.0):
        self.gain, self.thrust = float(gain), float(thrust)

    def act(self, obs) -> np.ndarray:
        psi_tilde = float(obs[4]) * math.pi
        return np.array([self.thrust, min(max(self.gain * psi_tilde, -1.0), 1.0)], np.float32)

    __call__ = act
