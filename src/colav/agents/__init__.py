"""Shipped trained agents, evaluated with numpy only (no torch needed for inference).

``colav.load_agent("qualitative" | "risk")`` returns a :class:`NumpyPolicy` whose
``act(obs)`` gives the deterministic PPO action (the Gaussian mean, clipped to [-1, 1]) for the
34-feature colav observation. Each agent lives in ``colav/agents/files/<name>/`` as
``policy.npz`` (layer weights) and ``agent.json`` (training command, config, package version,
evaluation results).
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import numpy as np

AGENT_DIR = Path(str(resources.files("colav.agents"))) / "files"


class NumpyPolicy:
    """A tanh MLP policy head evaluated with numpy: ``a = clip(W_L h_{L-1} + b_L, -1, 1)``,
    ``h_k = tanh(W_k h_{k-1} + b_k)``, ``h_0 = obs``."""

    def __init__(self, weights: list[np.ndarray], biases: list[np.ndarray], meta: dict | None = None,
                 low: float = -1.0, high: float = 1.0):
        if len(weights) != len(biases) or not weights:
            raise ValueError("weights and biases must be non-empty lists of equal length")
        self.weights = [np.asarray(w, np.float64) for w in weights]
        self.biases = [np.asarray(b, np.float64) for b in biases]
        self.meta = meta or {}
        self.low, self.high = low, high
        self.obs_dim = self.weights[0].shape[1]

    def act(self, obs) -> np.ndarray:
        x = np.asarray(obs, np.float64)
        if x.shape[-1] != self.obs_dim:
            raise ValueError(f"observation must have {self.obs_dim} features, got {x.shape}")
        for w, b in zip(self.weights[:-1], self.biases[:-1]):
            x = np.tanh(x @ w.T + b)
        a = x @ self.weights[-1].T + self.biases[-1]
        return np.clip(a, self.low, self.high).astype(np.float32)

    __call__ = act

    def save(self, directory) -> Path:
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        arrays = {f"w{k}": w for k, w in enumerate(self.weights)}
        arrays.update({f"b{k}": b for k, b in enumerate(self.biases)})
        np.savez_compressed(d / "policy.npz", **arrays)
        (d / "agent.json").write_text(json.dumps(self.meta, indent=2, default=str))
        return d

    @classmethod
    def load(cls, directory) -> NumpyPolicy:
        d = Path(directory)
        if not (d / "policy.npz").exists():
            raise FileNotFoundError(f"no policy.npz in {d}")
        with np.load(d / "policy.npz") as data:
            n = len([k for k in data.files if k.startswith("w")])
            weights = [data[f"w{k}"] for k in range(n)]
            biases = [data[f"b{k}"] for k in range(n)]
        meta = json.loads((d / "agent.json").read_text()) if (d / "agent.json").exists() else {}
        return cls(weights, biases, meta)


def available_agents() -> list[str]:
    return sorted(p.name for p in AGENT_DIR.glob("*") if (p / "policy.npz").exists())


def load_agent(name: str) -> NumpyPolicy:
    """Shipped agent by name ("qualitative" or "risk"), or a directory holding policy.npz."""
    path = Path(name)
    if (path / "policy.npz").exists():
        return NumpyPolicy.load(path)
    if (AGENT_DIR / name / "policy.npz").exists():
        return NumpyPolicy.load(AGENT_DIR / name)
    raise FileNotFoundError(f"unknown agent {name!r}; shipped agents: "
                            f"{', '.join(available_agents()) or 'none'}")
