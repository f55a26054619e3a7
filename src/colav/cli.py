"""The ``colav`` command line. Thin: parses arguments and calls library functions."""

from __future__ import annotations

import argparse
import sys

import colav


def _cmd_info(args) -> int:
    import gymnasium as gym

    print(f"colav {colav.__version__}")
    print("Frame: x north, y east [m]; heading clockwise from north; bearings + to starboard.")
    print("Registered environments:")
    for env_id in colav.ENV_IDS:
        env = gym.make(env_id)
        print(f"  {env_id}: obs {env.observation_space.shape}, action {env.action_space.shape}")
        env.close()
    return 0


def _cmd_rollout(args) -> int:
    import gymnasium as gym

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


def _cmd_plot(args) -> int:
    if args.what == "rewards":
        from colav.plotting.reward_figures import write_all

        for path in write_all(args.out):
            print(path)
        return 0
    raise SystemExit(f"unknown plot {args.what!r}")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="colav",
        description="colav: COLREG-compliant collision avoidance for autonomous surface vessels "
                    "with deep reinforcement learning (CyberShip II dynamics, 180-ray "
                    "rangefinder suite, thesis reward designs).",
        epilog="Frame: x north, y east (m); heading clockwise from north; bearings positive to "
               "starboard. Run 'colav COMMAND --help' for a command's options.",
    )
    p.add_argument("--version", action="version", version=f"colav {colav.__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    s = sub.add_parser("info", help="show the version, conventions and registered envs")
    s.set_defaults(func=_cmd_info)
    s = sub.add_parser("rollout", help="run the LOS path-follower baseline in an env and "
                                       "print each episode's outcome")
    s.add_argument("--env", default="colav/MovingObstacles-v0", help="registered env id")
    s.add_argument("--episodes", type=int, default=3, help="number of episodes (default 3)")
    s.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    s.set_defaults(func=_cmd_rollout)
    s = sub.add_parser("plot", help="write figures (PNG): 'rewards' reproduces the thesis "
                                    "reward figures 3.4.1b-3.5.5 (needs the render extra)")
    s.add_argument("what", choices=["rewards"], help="which figure set")
    s.add_argument("--out", default="figures/rewards", help="output directory "
                                                            "(default figures/rewards)")
    s.set_defaults(func=_cmd_plot)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
