"""Single-process throughput of colav/MovingObstacles-v0 (steps/s), random and LOS actions.

Usage: python benchmarks/env_throughput.py [--steps 20000] [--seed 0] [--profile]

Counts every env.step (auto-reset on episode end, resets included in the wall time) through the
full ``gym.make`` wrapper stack, and separately reports the mean reset time.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import gymnasium as gym
import numpy as np

import colav  # noqa: F401  (registers the envs)
from colav.policies import LOSPolicy


def run(policy: str, steps: int, seed: int, env_id: str = "colav/MovingObstacles-v0",
        **env_kwargs) -> dict:
    env = gym.make(env_id, **env_kwargs)
    rng = np.random.default_rng(seed)
    los = LOSPolicy()
    obs, _ = env.reset(seed=seed)
    reset_times = []
    episodes = 0
    t0 = time.perf_counter()
    for _ in range(steps):
        if policy == "random":
            a = rng.uniform(-1.0, 1.0, 2).astype(np.float32)
        else:
            a = los.act(obs)
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            episodes += 1
            tr = time.perf_counter()
            obs, _ = env.reset()
            reset_times.append(time.perf_counter() - tr)
    wall = time.perf_counter() - t0
    tr = time.perf_counter()
    for i in range(20):
        env.reset(seed=seed + 1000 + i)
    reset_ms = (time.perf_counter() - tr) / 20 * 1e3
    return {"policy": policy, "steps": steps, "steps_per_s": steps / wall,
            "episodes": episodes, "reset_ms": reset_ms}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--env", default="colav/MovingObstacles-v0")
    ap.add_argument("--profile", action="store_true", help="print a cProfile breakdown")
    args = ap.parse_args()
    for policy in ("random", "los"):
        if args.profile:
            prof = cProfile.Profile()
            prof.enable()
        res = run(policy, args.steps, args.seed, args.env)
        print(f"{args.env} {policy:>6}: {res['steps_per_s']:8.0f} steps/s over {res['steps']} "
              f"steps ({res['episodes']} episodes), reset {res['reset_ms']:.1f} ms")
        if args.profile:
            prof.disable()
            pstats.Stats(prof).sort_stats("tottime").print_stats(15)


if __name__ == "__main__":
    main()
