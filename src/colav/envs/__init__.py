"""Gymnasium environments (the only subpackage of the core that imports gymnasium)."""

from colav.envs.colav_env import ColavEnv, EnvConfig, make_from_config
from colav.envs.scenarios import SCENARIOS, MovingObstaclesScenario, TrafficConfig

__all__ = ["ColavEnv", "EnvConfig", "SCENARIOS", "MovingObstaclesScenario", "TrafficConfig",
           "make_from_config"]
