"""Single-process throughput of the real-coastline scenarios (steps/s) and their reset time.

Usage: python benchmarks/coastal_throughput.py [--steps 20000] [--env colav/Froan-v0]
       [--policy los-path|los|random] [--no-traffic] [--all]

Counts every env.step through the full ``gym.make`` wrapper stack (auto-reset on episode end,
resets included in the wall time). Default policy: the LOS path follower with a 150 m look-ahead
(``los-path``), which sails through the Froan islands; the observation LOS (``los``, 3 km
look-ahead) grounds early in Froan and then mostly measures resets. Reset time is the mean of 20
seeded resets after the first (cached geometry). Target requirement: Froan >= 1,500 steps/s.
"per CPU-s" divides by the process CPU time: on a machine shared with other jobs it is the
figure that does not depend on the load (wall-clock steps/s drops when the core is shared).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import colav  # noqa: F401
from colav.policies import LOSPolicy, PathLOSPolicy


def run(env_id: str, steps: int, policy: str = "los-path", traffic: bool = True,
        seed: int = 0) -> dict:
    t_first = time.perf_counter()
    opts = {} if "Goteborg" in env_id else {"traffic": traffic}
    env = gym.make(env_id, scenario_options=opts)
    obs, _ = env.reset(seed=seed)
    first_ms = (time.perf_counter() - t_first) * 1e3
    rng = np.random.default_rng(seed)
    act = {"los-path": PathLOSPolicy(env).act, "los": LOSPolicy().act,
           "random": lambda o: rng.uniform(-1, 1, 2).astype(np.float32)}[policy]
    episodes = 0
    t0 = time.perf_counter()
    c0 = time.process_time()
    for _ in range(steps):
        obs, _, term, trunc, _ = env.step(act(obs))
        if term or trunc:
            episodes += 1
            obs, _ = env.reset()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    tr = time.perf_counter()
    for i in range(20):
        env.reset(seed=seed + 1000 + i)
    reset_ms = (time.perf_counter() - tr) / 20 * 1e3
    return {"env": env_id, "policy": policy, "traffic": traffic, "steps": steps,
            "steps_per_s": steps / wall, "steps_per_cpu_s": steps / cpu, "episodes": episodes, "reset_ms": reset_ms,
            "first_make_reset_ms": first_ms}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--env", default="colav/Froan-v0")
    ap.add_argument("--policy", default="los-path", choices=["los-path", "los", "random"])
    ap.add_argument("--no-traffic", action="store_true")
    ap.add_argument("--all", action="store_true", help="all four real-world envs")
    args = ap.parse_args()
    envs = (["colav/Froan-v0", "colav/OrlandAgdenes-v0", "colav/Trondheim-v0",
             "colav/GoteborgReplay-v0"] if args.all else [args.env])
    for env_id in envs:
        r = run(env_id, args.steps, args.policy, not args.no_traffic)
        print(f"{env_id:<26} {r['policy']:>8} traffic={'on ' if r['traffic'] else 'off'}: "
              f"{r['steps_per_s']:7.0f} steps/s ({r['steps_per_cpu_s']:.0f} per CPU-s) over "
              f"{r['steps']} steps ({r['episodes']} "
              f"episodes), reset {r['reset_ms']:.1f} ms, first make+reset "
              f"{r['first_make_reset_ms']:.0f} ms  [synthetic traffic]"
              if "Goteborg" not in env_id else
              f"{env_id:<26} {r['policy']:>8} (real AIS replay): {r['steps_per_s']:7.0f} "
              f"steps/s, reset {r['reset_ms']:.1f} ms")


if __name__ == "__main__":
    main()
