"""Throughput of the multi-ship env (``colav.multi``), agent-steps per second.

Usage:
    python benchmarks/multi_throughput.py                       # N = 2, 4, 8, 16, 32
    python benchmarks/multi_throughput.py --n 16 --seconds 20 --api arrays
    python benchmarks/multi_throughput.py --gate                # only N = 16, checked

Each figure steps one env of N ships on the multi-ship training sea (``scenario="sea"``, every
ship a learner, judging on) for ``--seconds`` after a warm-up, in one process, resetting when
an episode ends (resets and the end-of-episode judging are in the wall time), and prints
agent-steps/s (live agents stepped / wall time) and per CPU-second (process CPU time, the
figure that does not depend on other load on the machine). ``--api dict`` (default) steps the
PettingZoo dict API (``env.step({agent: action})``), ``--api arrays`` the array core
(``MultiShipCore.step_arrays``, what a vector adapter uses). Policies: ``los`` (default: the
batched observation LOS policy, :class:`colav.policies.LOSPolicy`, full thrust along each
ship's own path, so the ships meet in the crossing area and sense each other), ``random``
(uniform actions) or ``fixed`` (thrust 0.8, yaw 0).

Gate (issue [2.6]): >= 20,000 agent-steps/s at N = 16, one process.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

GATE_N, GATE_RATE = 16, 20_000


def measure(n: int, seconds: float, api: str = "dict", policy: str = "los", seed: int = 0,
            warmup: int = 20, judge: bool = True) -> dict:
    from colav.multi import parallel_env
    from colav.policies import LOSPolicy

    env = parallel_env(n_ships=n, judge=judge)
    core = env.core
    rng = np.random.default_rng(seed)
    los = LOSPolicy()

    def act(obs):
        if policy == "random":
            return rng.uniform(-1.0, 1.0, (len(obs), 2))
        if policy == "fixed":
            return np.tile([0.8, 0.0], (len(obs), 1))
        return los.act(obs)

    episodes = 0
    if api == "dict":
        obs_d, _ = env.reset(seed=seed)

        def step():
            nonlocal obs_d, episodes
            live = env.agents
            a = act(np.stack([obs_d[k] for k in live]))
            obs_d, *_ = env.step(dict(zip(live, a)))
            if not env.agents:
                episodes += 1
                obs_d, _ = env.reset()
            return len(live)
    else:
        obs, _ = core.reset(seed=seed)

        def step():
            nonlocal obs, episodes
            live = int(core.active[core.learner_members].sum())
            obs, *_ = core.step_arrays(act(obs))
            if core._over:
                episodes += 1
                obs, _ = core.reset()
            return live

    for _ in range(warmup):
        step()
    agent_steps = 0
    t0, c0 = time.perf_counter(), time.process_time()
    while time.perf_counter() - t0 < seconds:
        agent_steps += step()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return {"n": n, "api": api, "policy": policy, "judge": judge, "agent_steps": agent_steps,
            "rate": agent_steps / wall, "cpu_rate": agent_steps / cpu, "episodes": episodes}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, nargs="+", default=[2, 4, 8, 16, 32])
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--api", choices=("dict", "arrays"), default="dict")
    p.add_argument("--policy", choices=("los", "random", "fixed"), default="los")
    p.add_argument("--no-judge", action="store_true", help="judging off (judge=False, as for "
                   "training)")
    p.add_argument("--gate", action="store_true", help=f"only N = {GATE_N}; exit 1 below "
                   f"{GATE_RATE:,} agent-steps/s")
    args = p.parse_args(argv)
    ns = [GATE_N] if args.gate else args.n
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print("| N ships | API | policy | judge | agent-steps/s | per CPU-s | episodes ended |")
    print("|---|---|---|---|---|---|---|")
    ok = True
    for n in ns:
        r = measure(n, args.seconds, args.api, args.policy, judge=not args.no_judge)
        print(f"| {n} | {r['api']} | {r['policy']} | {'on' if r['judge'] else 'off'} | "
              f"{r['rate']:,.0f} | {r['cpu_rate']:,.0f} | "
              f"{r['episodes']} |", flush=True)
        if n == GATE_N:
            ok = r["cpu_rate"] >= GATE_RATE
    print(f"load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    if args.gate:
        print(f"gate (>= {GATE_RATE:,} agent-steps per CPU-second at N = {GATE_N}): "
              f"{'pass' if ok else 'FAIL'}")
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
