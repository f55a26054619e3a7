"""Line-of-sight (LOS) path followers: the baselines without collision avoidance.

* :class:`LOSPolicy` (name ``los``) acts on the observation only: full thrust and a proportional
  yaw command on the heading error to the env's look-ahead point (observation index 4,
  ``psi~ / pi``; the env's look-ahead is 3 km). Batched.
* :class:`PathLOSPolicy` (name ``los-path``) is a classic LOS path follower with a short
  look-ahead that reads the reference path from the env it was reset in (privileged: a guidance
  baseline, not an agent); it checks that a scenario's path is feasible. Not batched.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from colav.geometry import wrap_angle


class LOSPolicy:
    """``a = [thrust, clip(gain * psi~, -1, 1)]`` with psi~ in radians (positive = to starboard).

    Parameters
    ----------
    gain
        Yaw command per radian of heading error.
    thrust
        Constant surge command in ``[-1, 1]``.
    """

    batched = True

    def __init__(self, gain: float = 3.0, thrust: float = 1.0):
        self.gain, self.thrust = float(gain), float(thrust)

    def reset(self, env: Any = None) -> None:
        """Stateless: nothing to reset."""

    def act(self, obs) -> np.ndarray:
        """Action ``(2,)`` for one observation, ``(n, 2)`` for a batch ``(n, obs_dim)``."""
        x = np.asarray(obs)
        if x.ndim == 1:
            psi_tilde = float(x[4]) * math.pi
            return np.array([self.thrust, min(max(self.gain * psi_tilde, -1.0), 1.0)],
                            np.float32)
        yaw = np.clip(self.gain * (x[..., 4].astype(np.float64) * math.pi), -1.0, 1.0)
        return np.stack([np.full_like(yaw, self.thrust), yaw], axis=-1).astype(np.float32)

    __call__ = act


class PathLOSPolicy:
    """Line-of-sight path follower with look-ahead ``lookahead`` [m] on the env's path.

    ``psi_d = atan2(p(s + lookahead) - p_own)``; yaw command ``clip(gain * (psi_d - psi) -
    damping * r, -1, 1)``, full thrust. The env comes from :meth:`reset` (or the constructor,
    for stepping an env by hand).

    Parameters
    ----------
    env
        The env whose path to follow; ``reset(env)`` replaces it.
    lookahead
        Look-ahead distance along the path [m].
    gain, damping
        Yaw command per radian of heading error and per rad/s of yaw rate.
    thrust
        Constant surge command in ``[-1, 1]``.
    """

    batched = False

    def __init__(self, env: Any = None, lookahead: float = 150.0, gain: float = 3.0,
                 damping: float = 4.0, thrust: float = 1.0):
        self.env, self.lookahead, self.gain = env, float(lookahead), float(gain)
        self.damping, self.thrust = float(damping), float(thrust)

    def reset(self, env: Any) -> None:
        """Follow the path of ``env`` from now on."""
        self.env = env

    def bind(self, env: Any) -> PathLOSPolicy:
        """``reset(env)`` that returns the policy (for chaining)."""
        self.reset(env)
        return self

    def act(self, obs) -> np.ndarray:
        if self.env is None:
            raise RuntimeError("PathLOSPolicy reads the env's path: call reset(env) first")
        base = self.env.unwrapped
        w, nav = base.world, base.nav
        xl, yl = w.path.position(nav.s + self.lookahead)
        o = w.own
        err = wrap_angle(math.atan2(yl - o.y, xl - o.x) - o.psi)
        yaw = min(max(self.gain * err - self.damping * o.r, -1.0), 1.0)
        return np.array([self.thrust, yaw], np.float32)

    __call__ = act
