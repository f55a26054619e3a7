"""Environment ids, registered with Gymnasium when :mod:`colav` is imported (idempotent)."""

from __future__ import annotations

ENV_IDS = {
    "colav/MovingObstacles-v0": {
        "entry_point": "colav.envs.colav_env:ColavEnv",
        "kwargs": {"scenario": "moving_obstacles"},
        "max_episode_steps": 2000,
    },
}


def register_envs() -> None:
    try:
        import gymnasium as gym
    except ImportError:  # the core works without gymnasium
        return
    for env_id, spec in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=spec["entry_point"],
                         kwargs=dict(spec["kwargs"]),
                         max_episode_steps=spec["max_episode_steps"])
