"""Shipped trained agents, evaluated with numpy only (no torch needed for inference).

``colav.load_agent("qualitative" | "risk")`` returns a :class:`NumpyPolicy` whose
``act(obs)`` gives the deterministic PPO action (the Gaussian mean, clipped to [-1, 1]) for the
34-feature colav observation. Each agent lives in ``colav/agents/files/<name>/`` as
``policy.npz`` (layer weights) and ``agent.json`` (training command, config, package version,
evaluation results). :class:`NumpyPolicy` itself lives in :mod:`colav.policies.mlp` (re-exported
here); :func:`colav.policies.resolve` knows the shipped agents by name.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from colav.policies.mlp import NumpyPolicy

AGENT_DIR = Path(str(resources.files("colav.agents"))) / "files"

__all__ = ["AGENT_DIR", "NumpyPolicy", "available_agents", "load_agent"]


def available_agents() -> list[str]:
    """Names of the shipped agents (directories of :data:`AGENT_DIR` with a ``policy.npz``)."""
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
