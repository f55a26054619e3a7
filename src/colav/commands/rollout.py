"""``colav rollout``: run a policy (default: the LOS baseline) in an env, one line per episode."""

from __future__ import annotations

import argparse


def _run(args) -> int:
    import gymnasium as gym

    import colav  # noqa: F401
    from colav.evaluation.rollout import record_episode
    from colav.policies import resolve

    env = gym.make(args.env)
    policy, name = resolve(args.policy)
    for ep in range(args.episodes):
        rec = record_episode(env, policy, seed=args.seed + ep, policy_name=name)
        o = rec.outcome
        outcome = "collision" if o["collision"] else (
            "goal" if o["reached_goal"] else "time limit")
        print(f"episode {ep} (seed {args.seed + ep}): {o['steps']} steps, return "
              f"{o['return']:.1f}, progress {o['progress']:.2f}, {outcome}")
    env.close()
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    from colav.policies.registry import policy_argument, policy_help

    p = sub.add_parser("rollout", help="run a policy (default the LOS path-follower baseline) in "
                                       "an env and print each episode's outcome")
    p.add_argument("--env", default="colav/MovingObstacles-v0", help="registered env id")
    p.add_argument("--policy", default="los", type=policy_argument,
                   help=f"{policy_help()} (default los)")
    p.add_argument("--episodes", type=int, default=3, help="number of episodes (default 3)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    p.set_defaults(func=_run)
