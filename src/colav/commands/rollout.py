"""``colav rollout``: the LOS path-follower baseline in an env, one line per episode."""

from __future__ import annotations

import argparse


def _run(args) -> int:
    import gymnasium as gym

    import colav  # noqa: F401
    from colav.policies import LOSPolicy

    env = gym.make(args.env)
    policy = LOSPolicy()
    for ep in range(args.episodes):
        obs, info = env.reset(seed=args.seed + ep)
        total, steps, done = 0.0, 0, False
        while not done:
            obs, r, term, trunc, info = env.step(policy.act(obs))
            total += r
            steps += 1
            done = term or trunc
        outcome = "collision" if info["collision"] else (
            "goal" if info["reached_goal"] else "time limit")
        print(f"episode {ep} (seed {args.seed + ep}): {steps} steps, return {total:.1f}, "
              f"progress {info['progress']:.2f}, {outcome}")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("rollout", help="run the LOS path-follower baseline in an env and print "
                                       "each episode's outcome")
    p.add_argument("--env", default="colav/MovingObstacles-v0", help="registered env id")
    p.add_argument("--episodes", type=int, default=3, help="number of episodes (default 3)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    p.set_defaults(func=_run)
