"""Gymnasium environments (the only subpackage of the core that imports gymnasium)."""

from colav.envs.colav_env import ColavEnv, EnvConfig
from colav.envs.scenarios import SCENARIOS, MovingObstaclesScenario, TrafficConfig

__all__ = ["ColavEnv", "EnvConfig", "SCENARIOS", "MovingObstaclesScenario", "TrafficConfig"]
