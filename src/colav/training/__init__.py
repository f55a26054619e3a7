"""Training with Stable-Baselines3 PPO (the ``train`` extra: torch, stable-baselines3, tqdm).

The only subpackage that imports torch/SB3. Its names load lazily: ``import colav.training``
(and the light submodules such as :mod:`colav.training.rllib`'s command-line options) costs
nothing; ``from colav.training import train`` without the extra raises an ImportError that
names the install command.
"""

from __future__ import annotations

from typing import Any

__all__ = ["TrainConfig", "load_hyperparams", "train", "resume"]

_SOURCES = {"TrainConfig": "colav.training.config", "load_hyperparams": "colav.training.config",
            "train": "colav.training.ppo", "resume": "colav.training.ppo"}


def __getattr__(name: str) -> Any:
    if name not in _SOURCES:
        raise AttributeError(f"module 'colav.training' has no attribute {name!r}")
    try:
        import stable_baselines3  # noqa: F401
        import torch  # noqa: F401
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise ImportError(
            "colav.training needs the train extra: pip install \"torch==2.13.0\" "
            "&& pip install \"colav-drl[train]\"") from exc
    import importlib

    value = getattr(importlib.import_module(_SOURCES[name]), name)
    globals()[name] = value
    return value
