"""Environment ids, registered with Gymnasium when :mod:`colav` is imported (idempotent)."""

from __future__ import annotations

ENV_IDS = {
    "colav/MovingObstacles-v0": {
        "entry_point": "colav.envs.colav_env:ColavEnv",
        "kwargs": {"scenario": "moving_obstacles"},
        "max_episode_steps": 2000,
    },
    # Training mixture: the training sea plus randomised encounters (colav.envs.curriculum).
    "colav/Curriculum-v0": {
        "entry_point": "colav.envs.colav_env:ColavEnv",
        "kwargs": {"scenario": "colav.envs.curriculum:CurriculumScenario",
                   "scenario_options": {}},
        "max_episode_steps": 2000,
    },
    # COLREG encounter scenarios (colav.envs.encounters, issue 5).
    **{f"colav/{cls}-v0": {
        "entry_point": "colav.envs.colav_env:ColavEnv",
        "kwargs": {"scenario": "colav.envs.encounters:EncounterScenario",
                   "scenario_options": {"encounter": enc}},
        "max_episode_steps": 1500,
    } for cls, enc in (("HeadOn", "head_on"), ("CrossingStarboard", "crossing_starboard"),
                       ("CrossingPort", "crossing_port"), ("Overtaking", "overtaking"),
                       ("Overtaken", "overtaken"))},
    # Real coastlines with synthetic traffic, and the Göteborg AIS replay (colav.envs.coastal).
    **{f"colav/{name}-v0": {
        "entry_point": "colav.envs.colav_env:ColavEnv",
        "kwargs": {"scenario": f"colav.envs.coastal:{cls}", "scenario_options": {}},
        "max_episode_steps": steps,
    } for name, cls, steps in (("Trondheim", "TrondheimScenario", 3000),
                               ("OrlandAgdenes", "OrlandAgdenesScenario", 4000),
                               ("Froan", "FroanScenario", 2500),
                               ("GoteborgReplay", "GoteborgReplayScenario", 1500))},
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
