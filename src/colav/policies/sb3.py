"""A saved Stable-Baselines3 agent (``.zip``), acting deterministically.

Stable-Baselines3 (and with it torch) is imported when an :class:`SB3Policy` is built, never at
``import colav.policies``: loading a ``.zip`` needs the ``train`` extra, nothing else does.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


class SB3Policy:
    """A saved Stable-Baselines3 PPO agent; ``act`` is ``predict(obs, deterministic=True)``,
    clipped to ``[-1, 1]``. Batched.

    Parameters
    ----------
    path
        The ``.zip`` written by ``PPO.save`` (e.g. a run's ``final_model.zip``).
    """

    batched = True

    def __init__(self, path):
        try:
            from stable_baselines3 import PPO
        except ImportError:
            raise ImportError("loading an SB3 agent needs the train extra: "
                              'pip install "colav-drl[train]"') from None

        self.path = str(path)
        self.model = PPO.load(self.path, device="cpu")
        self.name = Path(self.path).stem

    def reset(self, env: Any = None) -> None:
        """Stateless (a feed-forward network): nothing to reset."""

    def act(self, obs) -> np.ndarray:
        """Action ``(2,)`` for one observation, ``(n, 2)`` for a batch ``(n, obs_dim)``."""
        x = np.asarray(obs, np.float32)
        action, _ = self.model.predict(x, deterministic=True)
        a = np.clip(np.asarray(action, np.float64), -1.0, 1.0)
        return a.reshape(x.shape[:-1] + (2,))
