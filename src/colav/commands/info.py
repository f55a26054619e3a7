"""``colav info``: version, conventions and registered environments."""

from __future__ import annotations

import argparse


def _run(args) -> int:
    import gymnasium as gym

    import colav

    print(f"colav {colav.__version__}")
    print("Frame: x north, y east [m]; heading clockwise from north; bearings + to starboard.")
    print("Registered environments:")
    for env_id in colav.ENV_IDS:
        env = gym.make(env_id)
        print(f"  {env_id}: obs {env.observation_space.shape}, action {env.action_space.shape}")
        env.close()
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("info", help="show the version, conventions and registered envs")
    p.set_defaults(func=_run)
