"""Reward designs, selectable by name (``reward=`` argument of the colav envs)."""

from colav.rewards.base import (
    REWARDS,
    RewardConfig,
    RewardDesign,
    RewardTerms,
    Transition,
    make_reward,
    path_reward,
)

__all__ = ["REWARDS", "RewardConfig", "RewardDesign", "RewardTerms", "Transition",
           "make_reward", "path_reward"]
