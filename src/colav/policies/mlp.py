"""A tanh MLP policy evaluated with numpy: the form the shipped agents take (no torch needed).

:class:`NumpyPolicy` gives the deterministic PPO action (the Gaussian mean, clipped to the action
bounds) of an exported actor network. It is batched. ``save`` / ``load`` use a directory with
``policy.npz`` (layer weights ``w0, b0, w1, ...``) and ``agent.json`` (metadata); the shipped
agents and :func:`colav.agents.load_agent` use that layout.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np


class NumpyPolicy:
    """``a = clip(W_L h_{L-1} + b_L, low, high)``, ``h_k = tanh(W_k h_{k-1} + b_k)``,
    ``h_0 = obs``.

    Parameters
    ----------
    weights, biases
        Layer matrices ``(out, in)`` and vectors ``(out,)``, input layer first.
    meta
        Metadata (training command, config, results), saved as ``agent.json``.
    low, high
        Action bounds.
    """

    batched = True

    def __init__(self, weights: list[np.ndarray], biases: list[np.ndarray],
                 meta: dict | None = None, low: float = -1.0, high: float = 1.0):
        if len(weights) != len(biases) or not weights:
            raise ValueError("weights and biases must be non-empty lists of equal length")
        self.weights = [np.asarray(w, np.float64) for w in weights]
        self.biases = [np.asarray(b, np.float64) for b in biases]
        self.meta = meta or {}
        self.low, self.high = low, high
        self.obs_dim = self.weights[0].shape[1]

    def reset(self, env: Any = None) -> None:
        """Stateless (a feed-forward network): nothing to reset."""

    def act(self, obs) -> np.ndarray:
        """Action ``(2,)`` for one observation, ``(n, 2)`` for a batch ``(n, obs_dim)``."""
        x = np.asarray(obs, np.float64)
        if x.shape[-1] != self.obs_dim:
            raise ValueError(f"observation must have {self.obs_dim} features, got {x.shape}")
        for w, b in zip(self.weights[:-1], self.biases[:-1]):
            x = np.tanh(x @ w.T + b)
        a = x @ self.weights[-1].T + self.biases[-1]
        return np.clip(a, self.low, self.high).astype(np.float32)

    __call__ = act

    def save(self, directory) -> Path:
        """Write ``policy.npz`` and ``agent.json`` into ``directory``; return it."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        arrays = {f"w{k}": w for k, w in enumerate(self.weights)}
        arrays.update({f"b{k}": b for k, b in enumerate(self.biases)})
        np.savez_compressed(d / "policy.npz", **arrays)
        (d / "agent.json").write_text(json.dumps(self.meta, indent=2, default=str))
        return d

    @classmethod
    def load(cls, directory) -> NumpyPolicy:
        """Read a directory written by :meth:`save`."""
        d = Path(directory)
        if not (d / "policy.npz").exists():
            raise FileNotFoundError(f"no policy.npz in {d}")
        with np.load(d / "policy.npz") as data:
            n = len([k for k in data.files if k.startswith("w")])
            weights = [data[f"w{k}"] for k in range(n)]
            biases = [data[f"b{k}"] for k in range(n)]
        meta = json.loads((d / "agent.json").read_text()) if (d / "agent.json").exists() else {}
        return cls(weights, biases, meta)
