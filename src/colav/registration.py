"""Environment ids, registered with Gymnasium when :mod:`colav` is imported (idempotent).

Each id is :class:`colav.envs.colav_env.ColavEnv` on one scenario name
(:data:`colav.envs.scenarios.SCENARIOS`). The name fixes what makes the id (an encounter id fixes
``encounter``); ``gym.make(id, scenario_options={...})`` adds to that, and every other keyword
of ``gym.make`` goes to :class:`~colav.envs.colav_env.ColavEnv`.

The step limit is the env's own (``EnvConfig.max_episode_steps``, by default the scenario's),
so the ids register no Gymnasium ``TimeLimit`` (``env.spec.max_episode_steps`` is None): one
limit, which ``config={"max_episode_steps": N}`` changes and which the env enforces itself,
``step()`` after it included. :func:`max_episode_steps` gives an id's default.
"""

from __future__ import annotations

ENTRY_POINT = "colav.envs.colav_env:ColavEnv"

SCENARIO_OF = {
    "colav/MovingObstacles-v0": "moving_obstacles",
    # Training mixture: the training sea plus randomised encounters (colav.envs.curriculum).
    "colav/Curriculum-v0": "curriculum",
    # COLREG encounter scenarios (colav.envs.encounters).
    "colav/HeadOn-v0": "head_on",
    "colav/CrossingStarboard-v0": "crossing_starboard",
    "colav/CrossingPort-v0": "crossing_port",
    "colav/Overtaking-v0": "overtaking",
    "colav/Overtaken-v0": "overtaken",
    # Real coastlines with synthetic traffic, and the Göteborg AIS replay (colav.envs.coastal).
    "colav/Trondheim-v0": "trondheim",
    "colav/OrlandAgdenes-v0": "orland_agdenes",
    "colav/Froan-v0": "froan",
    "colav/GoteborgReplay-v0": "goteborg_replay",
}
"""Scenario name of each registered env id."""

ENV_IDS = {env_id: {"entry_point": ENTRY_POINT, "kwargs": {"scenario": name}}
           for env_id, name in SCENARIO_OF.items()}
"""Registered env ids with their Gymnasium entry point and keyword arguments."""


def max_episode_steps(env_id: str) -> int:
    """Default step limit of a registered id (its scenario class's ``max_episode_steps``)."""
    from colav.envs.colav_env import DEFAULT_MAX_EPISODE_STEPS
    from colav.envs.scenarios import scenario_class

    cls, _ = scenario_class(SCENARIO_OF[env_id])
    return int(getattr(cls, "max_episode_steps", DEFAULT_MAX_EPISODE_STEPS))


def register_envs() -> None:
    try:
        import gymnasium as gym
    except ImportError:  # the core works without gymnasium
        return
    for env_id, spec in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=spec["entry_point"],
                         kwargs=dict(spec["kwargs"]), max_episode_steps=None)
