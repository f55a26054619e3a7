"""Evaluation: recorded episodes (:mod:`records`) and policy rollouts (:mod:`rollout`)."""

from colav.evaluation.records import EpisodeRecord
from colav.evaluation.rollout import record_episode

__all__ = ["EpisodeRecord", "record_episode"]
