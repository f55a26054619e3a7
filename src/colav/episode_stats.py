"""Per-episode statistics from per-sample arrays: the one definition (numpy only).

:func:`sample_statistics` is used by :class:`colav.evaluation.records.EpisodeRecord` (and so
by ``colav evaluate``, the COLREG harness and the reward landscape) and, step by step, by the
training monitor :class:`colav.envs.wrappers.EpisodeStats`; it imports nothing from colav, so
the envs do not depend on the evaluation package.
"""

from __future__ import annotations

import numpy as np


def is_success(reached_goal, collision):
    """Success: the goal was reached without a collision (both can happen on the same step).
    Works on scalars (returns a bool) and on arrays (elementwise)."""
    ok = np.logical_and(np.asarray(reached_goal, bool), np.logical_not(np.asarray(collision,
                                                                                  bool)))
    return bool(ok) if ok.ndim == 0 else ok


def sample_statistics(*, cte, progress, rewards, reward_terms, collision: bool,
                      reached_goal: bool, truncated: bool = False, grounding: bool = False,
                      obstacle_dist=None, ship_dist=None) -> dict:
    """The per-episode statistics from an episode's per-sample arrays: the one definition.

    ``cte``, ``progress``, ``obstacle_dist`` and ``ship_dist`` hold the T+1 samples (sample 0
    after reset, then one after every step), ``rewards`` and every ``reward_terms[name]`` the T
    steps. Returns:

    * ``collision``, ``reached_goal``, ``truncated``, ``grounding`` (collision with land),
      ``ship_collision`` (any other collision) and ``success`` (:func:`is_success`);
    * ``steps`` (T), ``progress`` (the final sample's);
    * ``mean_abs_cte`` and ``max_abs_cte``: mean and max of |cross-track error| over all T+1
      samples, the reset sample included [m];
    * ``return`` (sum of the rewards) and ``r_<name>`` (sum of each reward term);
    * ``min_obstacle_distance``: smallest own-ship-centre to obstacle-boundary distance over the
      samples [m] (inf if there are no obstacles, NaN if not recorded);
    * ``min_ship_distance``: smallest centre-to-centre distance to a target ship [m] (inf if
      there are none, NaN if not given).
    """
    cte = np.abs(np.asarray(cte, float))
    rewards = np.asarray(rewards, float)
    collision, grounding = bool(collision), bool(grounding) and bool(collision)
    out = {
        "collision": collision,
        "reached_goal": bool(reached_goal),
        "success": is_success(reached_goal, collision),
        "truncated": bool(truncated),
        "grounding": grounding,
        "ship_collision": collision and not grounding,
        "steps": len(rewards),
        "progress": float(np.asarray(progress, float)[-1]),
        "mean_abs_cte": float(np.mean(cte)),
        "max_abs_cte": float(np.max(cte)),
        "return": float(np.sum(rewards)),
        "min_obstacle_distance": _min_or_nan(obstacle_dist),
        "min_ship_distance": _min_or_nan(ship_dist),
    }
    for name, values in reward_terms.items():
        out[f"r_{name}"] = float(np.sum(np.asarray(values, float)))
    return out


def _min_or_nan(values) -> float:
    if values is None:
        return float("nan")
    return float(np.min(np.asarray(values, float)))
