"""Export an SB3 PPO MlpPolicy (separate tanh actor MLP) to a :class:`colav.agents.NumpyPolicy`."""

from __future__ import annotations

from pathlib import Path

import torch.nn as nn
from stable_baselines3 import PPO

from colav.agents import NumpyPolicy


def to_numpy_policy(model: PPO, meta: dict | None = None) -> NumpyPolicy:
    """Weights of ``policy_net`` (Linear/Tanh layers) and ``action_net`` of ``model``."""
    policy = model.policy
    layers = list(policy.mlp_extractor.policy_net)
    weights, biases = [], []
    for layer in layers:
        if isinstance(layer, nn.Linear):
            weights.append(layer.weight.detach().cpu().numpy().copy())
            biases.append(layer.bias.detach().cpu().numpy().copy())
        elif not isinstance(layer, nn.Tanh):
            raise ValueError(f"only Linear/Tanh actor layers can be exported, found {layer}")
    weights.append(policy.action_net.weight.detach().cpu().numpy().copy())
    biases.append(policy.action_net.bias.detach().cpu().numpy().copy())
    low, high = float(model.action_space.low.min()), float(model.action_space.high.max())
    return NumpyPolicy(weights, biases, meta, low, high)


def export_model(model_zip, out_dir, meta: dict | None = None) -> Path:
    """Load ``model_zip`` and save its numpy policy (``policy.npz`` + ``agent.json``) in out_dir."""
    model = PPO.load(model_zip, device="cpu")
    return to_numpy_policy(model, meta).save(out_dir)
