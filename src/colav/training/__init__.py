"""Training with Stable-Baselines3 PPO (the ``train`` extra: torch, stable-baselines3, tqdm).

The only subpackage that imports torch/SB3. ``from colav.training import train`` without the
extra raises an ImportError that names the install command.
"""

from __future__ import annotations

try:
    import stable_baselines3  # noqa: F401
    import torch  # noqa: F401
except ImportError as exc:  # pragma: no cover - exercised only without the extra
    raise ImportError(
        "colav.training needs the train extra: pip install \"torch==2.13.0\" "
        "&& pip install \"colav-drl[train]\"") from exc

from colav.training.config import TrainConfig, load_hyperparams
from colav.training.ppo import resume, train

__all__ = ["TrainConfig", "load_hyperparams", "train", "resume"]
