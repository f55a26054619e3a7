"""Reward designs, selectable by name (``reward=`` argument of the colav envs).

``"path"`` (path following only), ``"qualitative"`` (thesis §3.4) and ``"risk"`` (thesis §3.5);
see docs/rewards.md.
"""

from colav.rewards.base import (
    REWARDS,
    BatchTerms,
    BatchTransition,
    RewardConfig,
    RewardDesign,
    RewardTerms,
    Transition,
    batch_transition_from,
    make_reward,
    path_reward,
)
from colav.rewards.qualitative import QualitativeConfig, QualitativeReward
from colav.rewards.risk import RiskConfig, RiskReward

REWARDS["qualitative"] = QualitativeReward
REWARDS["risk"] = RiskReward

__all__ = ["REWARDS", "BatchTerms", "BatchTransition", "QualitativeConfig", "QualitativeReward",
           "RewardConfig", "RewardDesign", "RewardTerms", "RiskConfig", "RiskReward", "Transition",
           "batch_transition_from", "make_reward", "path_reward"]
